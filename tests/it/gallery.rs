//! Every picture of `results/gallery/` is made again, byte for byte, by what `results/gallery/README.md`
//! says makes it: a `whipple plot …` command, or a shipped study's run; and drawn as SVG, its text is
//! checked for collisions (`textboxes.rs`). The studies that
//! `tests/it/shipped.rs` runs for their findings check their pictures there
//! ([`check_study_pictures`]), so no study is run twice. The README's reproductions of published
//! figures are read back too: each number beside a source's is what whipple prints, and each source
//! number is the one its reference file records.

use crate::support::{ok, read, root, run_study, whipple};
use std::path::Path;

/// How a gallery picture is made.
#[derive(Debug, Clone, PartialEq)]
enum How {
    /// `whipple ARGS…` with `--out results/gallery/FILE`.
    Command(Vec<String>),
    /// A run of `studies/<study>.toml`, whose `<picture>` (under the results folder) it is.
    Study { study: String, picture: String },
}

/// The studies `tests/it/shipped.rs` runs; their pictures are checked there.
const RUN_BY_SHIPPED: [&str; 4] = [
    "two-mass-skate",
    "no-trail-no-gyro",
    "kick-recovery",
    "two-mass-skate-map",
];

/// The gallery README's rows: (file, how it is made).
fn rows() -> Vec<(String, How)> {
    let text = std::fs::read_to_string(root().join("results/gallery/README.md")).unwrap();
    let mut out = Vec::new();
    let mut last_study: Option<String> = None;
    for line in text.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = line.trim_matches('|').split(" | ").map(str::trim).collect();
        assert_eq!(cells.len(), 2, "gallery README row `{line}`");
        let file = cells[0].trim_matches('`').to_string();
        let quoted: Vec<&str> = cells[1].split('`').skip(1).step_by(2).collect();
        let how = if let Some(cmd) = quoted[0].strip_prefix("$R ") {
            if let Some(study) = cmd.strip_prefix("run studies/") {
                let study = study
                    .strip_suffix(".toml")
                    .expect("a study file")
                    .to_string();
                let prefix = format!("results/{study}/");
                let picture = quoted[1].strip_prefix(&prefix).expect("the run's folder");
                last_study = Some(study.clone());
                How::Study {
                    study,
                    picture: picture.to_string(),
                }
            } else {
                How::Command(cmd.split_whitespace().map(str::to_string).collect())
            }
        } else {
            assert!(cells[1].starts_with("the same run"), "row `{line}`");
            How::Study {
                study: last_study.clone().expect("a run above"),
                picture: quoted[0].to_string(),
            }
        };
        out.push((file, how));
    }
    assert!(!out.is_empty());
    out
}

#[track_caller]
fn same(made: &Path, file: &str) {
    let want = read(&root().join("results/gallery").join(file));
    let got = read(made);
    assert!(
        got == want,
        "results/gallery/{file} is not what its README line makes ({} bytes made, {} in the gallery): \
         draw it again with that line",
        got.len(),
        want.len()
    );
}

/// Checks the gallery pictures of the study `name` against its run in `out`, and the text of every
/// SVG picture of the run for collisions.
pub fn check_study_pictures(name: &str, out: &Path) {
    let mut svgs: Vec<std::path::PathBuf> = std::fs::read_dir(out.join("plots"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    svgs.sort();
    assert!(!svgs.is_empty(), "{name} drew no SVG");
    for svg in svgs {
        crate::textboxes::check_svg(&format!("{name}/{}", svg.display()), &svg);
    }
    let mut any = false;
    for (file, how) in rows() {
        if let How::Study { study, picture } = how
            && study == name
        {
            same(&out.join(picture), &file);
            any = true;
        }
    }
    assert!(any, "the gallery has no picture of {name}");
}

#[test]
fn every_gallery_picture_is_listed_once() {
    let listed: Vec<String> = rows().into_iter().map(|r| r.0).collect();
    let mut files: Vec<String> = std::fs::read_dir(root().join("results/gallery"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "README.md")
        .collect();
    files.sort();
    let mut sorted = listed.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), listed.len(), "a picture is listed twice");
    assert_eq!(sorted, files, "the gallery's files and its README's rows");
}

#[test]
fn the_command_pictures_are_made_again_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    for (file, how) in rows() {
        let How::Command(args) = how else { continue };
        let made = dir.path().join(&file);
        let gallery_out = format!("results/gallery/{file}");
        let args: Vec<String> = args
            .into_iter()
            .map(|a| {
                if a == gallery_out {
                    made.to_string_lossy().into_owned()
                } else {
                    a
                }
            })
            .collect();
        assert!(
            args.iter().any(|a| Path::new(a) == made),
            "`{file}`: its command does not write results/gallery/{file}"
        );
        ok(whipple().current_dir(root()).args(&args).output().unwrap());
        same(&made, &file);
        // The same picture as SVG, its text checked for collisions.
        let svg = made.with_extension("svg");
        let args: Vec<String> = args
            .into_iter()
            .map(|a| {
                if Path::new(&a) == made {
                    svg.to_string_lossy().into_owned()
                } else {
                    a
                }
            })
            .collect();
        ok(whipple().current_dir(root()).args(&args).output().unwrap());
        crate::textboxes::check_svg(&file, &svg);
    }
}

#[test]
fn the_study_pictures_are_made_again_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let mut studies: Vec<String> = rows()
        .into_iter()
        .filter_map(|(_, how)| match how {
            How::Study { study, .. } => Some(study),
            How::Command(_) => None,
        })
        .collect();
    studies.dedup();
    for study in studies {
        if RUN_BY_SHIPPED.contains(&study.as_str()) {
            continue;
        }
        let out = dir.path().join(&study);
        let file = root().join("studies").join(format!("{study}.toml"));
        run_study(&file, &out, &["--quiet"]);
        check_study_pictures(&study, &out);
    }
}

/// The heading of the gallery README's reproductions of published figures.
const REPRODUCTIONS: &str = "\n## Reproductions of published figures\n";

/// The header of every reproduction table.
const REPRODUCTION_HEADER: &str =
    "| quantity | source | whipple | whipple − source | source key | whipple key |";

/// The backquoted spans of a line.
fn quoted(line: &str) -> Vec<&str> {
    line.split('`').skip(1).step_by(2).collect()
}

/// A printed decimal (`-12.345`, no exponent) as (digits, decimals): the exact value digits × 10^-decimals.
fn decimal(s: &str) -> (i128, u32) {
    let (negative, body) = match s.strip_prefix('-') {
        Some(b) => (true, b),
        None => (false, s),
    };
    let (int, frac) = body.split_once('.').unwrap_or((body, ""));
    assert!(
        !int.is_empty()
            && int.len() + frac.len() <= 36
            && format!("{int}{frac}").bytes().all(|c| c.is_ascii_digit()),
        "`{s}` is not a printed decimal"
    );
    let digits: i128 = format!("{int}{frac}")
        .parse()
        .unwrap_or_else(|_| panic!("`{s}` is not a printed decimal"));
    (if negative { -digits } else { digits }, frac.len() as u32)
}

/// The exact difference a − b of two printed decimals, to two significant digits as the tables write
/// it (`-7.0e-15`; `0` when they are equal).
fn difference(a: &str, b: &str) -> String {
    let ((da, sa), (db, sb)) = (decimal(a), decimal(b));
    let scale = sa.max(sb);
    let scaled = |d: i128, s: u32| {
        d.checked_mul(10i128.pow(scale - s))
            .unwrap_or_else(|| panic!("`{a}` − `{b}` has too many digits"))
    };
    let d = scaled(da, sa) - scaled(db, sb);
    if d == 0 {
        return "0".to_string();
    }
    let d: f64 = format!("{d}e-{scale}").parse().unwrap();
    format!("{d:.1e}")
}

/// The steps of a key `a.b[2].c`: each name, with the index that follows it.
fn key_parts(path: &str) -> Vec<(&str, Option<usize>)> {
    path.split('.')
        .map(|part| match part.split_once('[') {
            Some((name, i)) => {
                let i = i.strip_suffix(']').and_then(|i| i.parse().ok());
                (name, Some(i.unwrap_or_else(|| panic!("key `{path}`"))))
            }
            None => (part, None),
        })
        .collect()
}

/// The literal text of the number at `path` (`table.key`, `key[2]`) of a reference file, as the file
/// writes it (a float's digits, or a string's contents).
fn reference_literal(file: &str, path: &str) -> String {
    let full = root().join("tests/data/reference").join(file);
    let text = std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("{}: {e}", full.display()));
    let table = toml::de::DeTable::parse(&text).unwrap_or_else(|e| panic!("{file}: {e}"));
    let top = toml::de::DeValue::Table(table.into_inner());
    let mut v = &top;
    for (name, index) in key_parts(path) {
        v = v
            .get(name)
            .unwrap_or_else(|| panic!("{file} has no `{path}`"))
            .get_ref();
        if let Some(i) = index {
            v = v
                .get(i)
                .unwrap_or_else(|| panic!("{file} has no `{path}`"))
                .get_ref();
        }
    }
    match v {
        toml::de::DeValue::Float(f) => f.as_str().to_string(),
        toml::de::DeValue::Integer(i) => i.as_str().to_string(),
        toml::de::DeValue::String(s) => s.to_string(),
        other => panic!("{file} `{path}` is not a number: {other:?}"),
    }
}

/// whipple's JSON with every number as the string of its printed digits: serde_json (without its
/// `float_roundtrip` feature) may read a 17-digit number one unit in the last place off.
fn json_with_printed_numbers(text: &str) -> serde_json::Value {
    let mut quoted = String::with_capacity(text.len() + 64);
    let (mut in_string, mut escaped, mut in_number) = (false, false, false);
    for c in text.chars() {
        if in_number && !(c.is_ascii_digit() || "+-.eE".contains(c)) {
            quoted.push('"');
            in_number = false;
        }
        if in_string {
            if escaped {
                escaped = false;
            } else if c == '\\' {
                escaped = true;
            } else if c == '"' {
                in_string = false;
            }
        } else if c == '"' {
            in_string = true;
        } else if !in_number && (c == '-' || c.is_ascii_digit()) {
            quoted.push('"');
            in_number = true;
        }
        quoted.push(c);
    }
    if in_number {
        quoted.push('"');
    }
    serde_json::from_str(&quoted).unwrap_or_else(|e| panic!("not JSON: {e}"))
}

/// The value at `path` (`margins.weave_frequency`, `double_roots[0].speed`) of whipple's JSON.
fn json_at<'a>(json: &'a serde_json::Value, path: &str, cmd: &str) -> &'a serde_json::Value {
    let mut v = json;
    for (name, index) in key_parts(path) {
        v = v
            .get(name)
            .unwrap_or_else(|| panic!("`{cmd}` prints no `{path}`"));
        if let Some(i) = index {
            v = v
                .get(i)
                .unwrap_or_else(|| panic!("`{cmd}` prints no `{path}`"));
        }
    }
    v
}

/// The README's reproductions of published figures: every picture they show is in the gallery, every
/// command they show is the gallery table's; in every table each *whipple* cell is what the command
/// of the "whipple's numbers" line above it prints at its *whipple key*, digit for digit, each
/// *source* cell is the literal its reference file records at its *source key*, and each difference
/// is the exact one of the two, to two significant digits. A source cell without a key holds no number.
#[test]
fn the_reproduction_tables_hold_what_the_sources_and_whipple_print() {
    let text = std::fs::read_to_string(root().join("results/gallery/README.md")).unwrap();
    let (table, section) = text
        .split_once(REPRODUCTIONS)
        .expect("the gallery README has its reproductions of published figures");
    // The commands of the gallery's table, which the reproductions show.
    let commands: Vec<&str> = table
        .lines()
        .filter(|l| l.starts_with("| `"))
        .flat_map(quoted)
        .filter(|q| q.starts_with("$R "))
        .collect();
    let files: Vec<String> = rows().into_iter().map(|r| r.0).collect();
    let mut numbers: Option<(String, serde_json::Value)> = None;
    let (mut tables, mut checked) = (0, 0);
    let mut rows_here = 0;
    for line in section.lines() {
        assert!(
            !line.starts_with("| `"),
            "a reproduction row starts like a picture row of the gallery's table: `{line}`"
        );
        if line.starts_with("### ") {
            assert!(
                numbers.is_none() || rows_here > 0,
                "a `whipple's numbers` line without a table"
            );
            numbers = None;
            rows_here = 0;
        }
        if let Some(rest) = line
            .strip_prefix("Picture: ")
            .or_else(|| line.strip_prefix("Pictures: "))
        {
            let shown: Vec<&str> = quoted(rest)
                .into_iter()
                .filter(|q| q.starts_with("$R "))
                .collect();
            assert!(!shown.is_empty(), "`{line}` shows no command");
            for cmd in shown {
                assert!(
                    commands.contains(&cmd),
                    "`{cmd}` is not a command of the gallery's table"
                );
            }
        }
        if let Some(rest) = line.strip_prefix("![") {
            let file = rest
                .split_once("](")
                .and_then(|(_, f)| f.strip_suffix(')'))
                .unwrap_or_else(|| panic!("picture link `{line}`"));
            assert!(
                files.iter().any(|f| f == file),
                "`{file}` is not a gallery picture"
            );
        }
        if let Some(rest) = line.strip_prefix("whipple's numbers: `") {
            assert!(
                numbers.is_none() || rows_here > 0,
                "a `whipple's numbers` line without a table"
            );
            let cmd = rest.split('`').next().unwrap();
            let args = cmd
                .strip_prefix("$R ")
                .unwrap_or_else(|| panic!("`{cmd}` is not a whipple command"));
            let out = ok(whipple()
                .current_dir(root())
                .args(args.split_whitespace())
                .output()
                .unwrap());
            let json = json_with_printed_numbers(&String::from_utf8(out.stdout).unwrap());
            numbers = Some((cmd.to_string(), json));
            tables += 1;
            rows_here = 0;
            continue;
        }
        if line.starts_with("| quantity ") {
            assert_eq!(line, REPRODUCTION_HEADER, "a reproduction table's header");
            continue;
        }
        if !line.starts_with("| ") {
            continue;
        }
        let (cmd, json) = numbers
            .as_ref()
            .unwrap_or_else(|| panic!("the row `{line}` has no `whipple's numbers` line above it"));
        let cells: Vec<&str> = line
            .trim()
            .trim_matches('|')
            .split('|')
            .map(str::trim)
            .collect();
        let [quantity, source, mine, diff, source_key, whipple_key] = cells[..] else {
            panic!("the row `{line}` has not 6 cells");
        };
        assert!(
            cells.iter().all(|c| !c.starts_with('`')),
            "a cell starts with a backquote: `{line}`"
        );
        // whipple's number, with the digits it prints (JSON null: "none").
        let value = json_at(json, whipple_key, cmd);
        let printed = match value {
            serde_json::Value::Null => "none".to_string(),
            v => {
                let x: f64 = v
                    .as_str()
                    .and_then(|t| t.parse().ok())
                    .unwrap_or_else(|| panic!("`{cmd}` `{whipple_key}` is {v}"));
                format!("{x}")
            }
        };
        assert_eq!(
            mine, printed,
            "{quantity}: the table's whipple number and what `{cmd}` prints at `{whipple_key}`"
        );
        // The source's number, as its reference file records it.
        if source_key == "—" {
            assert!(
                !source.contains(|c: char| c.is_ascii_digit()),
                "{quantity}: a source number `{source}` without a reference key"
            );
            assert_eq!(
                diff, "—",
                "{quantity}: a difference without a source number"
            );
        } else {
            let (file, path) = source_key
                .split_once(": ")
                .unwrap_or_else(|| panic!("{quantity}: source key `{source_key}`"));
            let literal = reference_literal(file, path);
            assert_eq!(
                source, literal,
                "{quantity}: the table's source number and {file}'s `{path}`"
            );
            let want = if printed == "none" {
                "—".to_string()
            } else {
                difference(mine, source)
            };
            assert_eq!(diff, want, "{quantity}: whipple − source");
        }
        checked += 1;
        rows_here += 1;
    }
    assert!(
        numbers.is_none() || rows_here > 0,
        "a `whipple's numbers` line without a table"
    );
    assert!(tables > 0 && checked > 0, "the reproductions have no table");
}
