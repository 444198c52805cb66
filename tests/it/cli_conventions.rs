//! The command line's conventions (issue 27): short flags, shell completions, the man page,
//! `--format json` of `check` and `run`, `-` for standard input, `--set NAME=VALUE` (equal to editing
//! the bike file), and `check` printing one size line per file, close to what `run` writes.

use crate::support::{ok, root, stderr, whipple};
use std::io::Write as _;
use std::path::Path;
use std::process::{Output, Stdio};

/// `whipple ARGS…` in the repository root.
fn run(args: &[&str]) -> Output {
    whipple().args(args).current_dir(root()).output().unwrap()
}

/// `whipple ARGS…` in the repository root with `input` on standard input.
fn piped(args: &[&str], input: &[u8]) -> Output {
    let mut child = whipple()
        .args(args)
        .current_dir(root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // A command that fails before reading closes its end: a broken pipe here is no failure.
    let _ = child.stdin.take().unwrap().write_all(input);
    child.wait_with_output().unwrap()
}

fn text(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}\nstderr: {}", text(o), stderr(o)))
}

/// A refusal: exit status 2, a message on stderr with every one of `words`, no panic and no Rust
/// Debug text.
#[track_caller]
fn refused(o: &Output, words: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.starts_with("error: "), "{err}");
    for w in words {
        assert!(err.contains(w), "`{w}` not in: {err}");
    }
    for bad in ["panicked", "RUST_BACKTRACE", "Some(", "Err(", "{ "] {
        assert!(!err.contains(bad), "`{bad}` in: {err}");
    }
}

#[test]
fn completions_for_every_shell_name_the_commands_and_flags() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let o = ok(run(&["completions", shell]));
        let script = text(&o);
        // Fish names the long flags without their dashes (`-l threads`).
        for word in [
            "whipple",
            "analyze",
            "check",
            "completions",
            "format",
            "threads",
        ] {
            assert!(script.contains(word), "{shell}: no `{word}`");
        }
    }
    refused(&run(&["completions", "tcsh"]), &["tcsh"]);
}

#[test]
fn the_man_pages_are_roff_of_the_whole_tree() {
    let top = text(&ok(run(&["man"])));
    assert!(top.contains(".TH whipple 1"), "{top}");
    for c in ["analyze", "run", "check", "plot", "completions", "man"] {
        assert!(top.contains(&format!("whipple\\-{c}(1)")), "{c}: {top}");
    }
    let page = text(&ok(run(&["man", "plot", "eig"])));
    assert!(page.contains(".TH whipple-plot-eig 1"), "{page}");
    assert!(page.contains("\\-\\-set"), "{page}");
    assert!(page.contains("PDF"), "{page}");
    refused(&run(&["man", "nope"]), &["nope", "analyze"]);
    refused(&run(&["man", "analyze", "x"]), &["no commands"]);
    let dir = tempfile::tempdir().unwrap();
    ok(run(&["man", "--dir", dir.path().to_str().unwrap()]));
    for page in ["whipple.1", "whipple-run.1", "whipple-plot-eig.1"] {
        assert!(dir.path().join(page).is_file(), "{page}");
    }
}

#[test]
fn short_flags_are_the_long_ones() {
    let long = run(&[
        "analyze",
        "bikes/benchmark.toml",
        "--speeds",
        "0:5",
        "--format",
        "json",
    ]);
    let short = run(&["analyze", "bikes/benchmark.toml", "-s", "0:5", "-f", "json"]);
    assert_eq!(json(&ok(long)), json(&ok(short)));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.csv");
    ok(run(&[
        "eig",
        "bikes/benchmark.toml",
        "-s",
        "0:2:3",
        "-f",
        "csv",
        "-o",
        out.to_str().unwrap(),
    ]));
    assert!(std::fs::read_to_string(&out).unwrap().starts_with("speed,"));
}

/// The sizes of check's JSON `files` by path.
fn estimated(check: &serde_json::Value) -> Vec<(String, u64)> {
    check["studies"][0]["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            (
                f["path"].as_str().unwrap().to_string(),
                f["bytes"].as_u64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn check_and_run_print_json_and_the_estimates_are_close_to_the_files() {
    let dir = tempfile::tempdir().unwrap();
    for (study, designs) in [
        ("studies/smoke.toml", 300),
        ("studies/jbike6-batch.toml", 3045),
    ] {
        let out = dir.path().join(designs.to_string());
        let out = out.to_str().unwrap();
        // Text: the margins are exact (no scan), one size line per file.
        let t = text(&ok(run(&["check", study, "-o", out])));
        assert!(!t.contains("scan"), "{t}");
        let csv_lines = t.lines().filter(|l| l.contains("designs.csv")).count();
        assert_eq!(csv_lines, 2, "the output line and one size line: {t}");
        assert!(t.contains("  estimated size of designs.csv: ≈ "), "{t}");
        let check = json(&ok(run(&["check", study, "-o", out, "-f", "json"])));
        let s = &check["studies"][0];
        assert_eq!(s["ok"], true);
        assert_eq!(s["designs"].as_u64(), Some(designs));
        assert!(s["estimate"]["wall_seconds"].as_f64().unwrap() > 0.0);
        assert_eq!(s["chunks"].as_u64(), Some(1));
        assert_eq!(s["warnings"].as_array().map(Vec::len), Some(0));
        let r = json(&ok(run(&[
            "run", study, "-o", out, "-q", "-j", "2", "-f", "json",
        ])));
        assert_eq!(r["outcome"], "computed");
        assert_eq!(r["designs"].as_u64(), Some(designs));
        assert_eq!(r["designs_computed"].as_u64(), Some(designs));
        let counts: u64 = ["ok", "invalid", "failed", "excluded"]
            .iter()
            .map(|k| r[k].as_u64().unwrap())
            .sum();
        assert_eq!(counts, designs);
        assert!(r["wall_seconds"].as_f64().unwrap() > 0.0);
        assert!(r["command_seconds"].as_f64().unwrap() > 0.0);
        let files = r["files"].as_array().unwrap();
        assert!(!files.is_empty());
        for f in files {
            let path = Path::new(out).join(f["path"].as_str().unwrap());
            assert_eq!(
                std::fs::metadata(&path).unwrap().len(),
                f["bytes"].as_u64().unwrap(),
                "{}",
                path.display()
            );
        }
        for p in r["plots"].as_array().unwrap() {
            assert!(Path::new(out).join(p.as_str().unwrap()).is_file(), "{p}");
        }
        // CSV and Arrow within 10 % of what was written (the CSV measured, within 1 %).
        for (file, bytes) in estimated(&check) {
            let written = std::fs::metadata(Path::new(out).join(&file)).unwrap().len() as f64;
            let e = bytes as f64;
            let tolerance = if file.ends_with(".csv") {
                0.01
            } else if file.ends_with(".arrow") && file.starts_with("designs") {
                0.1
            } else {
                continue;
            };
            assert!(
                (e - written).abs() <= tolerance * written,
                "{study}: {file}: estimated {e}, written {written}"
            );
        }
        let again = json(&ok(run(&["run", study, "-o", out, "-q", "-f", "json"])));
        assert_eq!(again["outcome"], "up_to_date");
        assert_eq!(again["designs_computed"].as_u64(), Some(0));
    }
    // A study with errors: in the JSON, and exit status 2.
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "name = 1\n").unwrap();
    let o = run(&[
        "check",
        "studies/smoke.toml",
        bad.to_str().unwrap(),
        "-f",
        "json",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["studies"][0]["ok"], true);
    assert_eq!(v["studies"][1]["ok"], false);
    assert!(
        v["studies"][1]["error"]
            .as_str()
            .unwrap()
            .contains("bad.toml")
    );
    refused(
        &run(&["run", "studies/smoke.toml", "--verify", "-f", "json"]),
        &["--verify"],
    );
}

#[test]
fn a_dash_reads_the_bike_or_the_study_from_standard_input() {
    let bike = std::fs::read(root().join("bikes/benchmark.toml")).unwrap();
    let from_file = ok(run(&["analyze", "bikes/benchmark.toml", "-f", "json"]));
    let from_stdin = ok(piped(&["analyze", "-", "-f", "json"], &bike));
    assert_eq!(json(&from_file), json(&from_stdin));
    let eig = ok(piped(&["eig", "-", "-f", "csv"], &bike));
    assert_eq!(
        text(&eig),
        text(&ok(run(&["eig", "bikes/benchmark.toml", "-f", "csv"])))
    );
    // Another format, recognised by its content as for a file.
    let txt = text(&ok(run(&[
        "convert",
        "bikes/benchmark.toml",
        "--to",
        "bicycleparameters",
    ])));
    let weave = |o: &Output| json(o)["weave_speed"].as_f64().unwrap();
    assert_eq!(
        weave(&ok(piped(&["analyze", "-", "-f", "json"], txt.as_bytes()))),
        weave(&from_file)
    );
    // Errors name <stdin>.
    refused(
        &piped(&["analyze", "-"], b"format = \"benchmark\"\n"),
        &["<stdin>", "missing"],
    );
    refused(
        &piped(&["analyze", "-", "--rider", "-"], &bike),
        &["standard input"],
    );
    // A picture's default name.
    let dir = tempfile::tempdir().unwrap();
    let o = whipple()
        .args(["plot", "bike", "-"])
        .current_dir(dir.path())
        .stdin(std::fs::File::open(root().join("bikes/benchmark.toml")).unwrap())
        .output()
        .unwrap();
    ok(o);
    assert!(dir.path().join("stdin-bike.png").is_file());
    // A study: its bike relative to the current folder, the results folder as for a file.
    let study = std::fs::read_to_string(root().join("studies/smoke.toml"))
        .unwrap()
        .replace("../bikes/", "bikes/");
    let c = ok(piped(&["check", "-", "-f", "json"], study.as_bytes()));
    let v = json(&c);
    assert_eq!(v["studies"][0]["path"], "<stdin>");
    assert_eq!(v["studies"][0]["results_folder"], "results/smoke");
    let out = dir.path().join("smoke");
    let r = ok(piped(
        &["run", "-", "-q", "-f", "json", "-o", out.to_str().unwrap()],
        study.as_bytes(),
    ));
    assert_eq!(json(&r)["designs"].as_u64(), Some(300));
    refused(
        &piped(&["check", "-"], b"name = 1\n"),
        &["<stdin>:1", "must be a string"],
    );
}

/// `text` with the line of `key = …` set to `key = value`.
fn edited(text: &str, key: &str, value: &str) -> String {
    let mut found = false;
    let lines: Vec<String> = text
        .lines()
        .map(|l| {
            let k = l.split('=').next().unwrap().trim();
            // `lam_deg = 20` for `lam = 0.314…` (radians): a bike file may give either.
            if (k == key || Some(k) == key.strip_suffix("_deg")) && !found {
                found = true;
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(found, "no `{key}` line");
    lines.join("\n") + "\n"
}

/// An analyze printout without the line that says what --set changed.
fn without_set_line(t: &str) -> String {
    t.lines()
        .filter(|l| !l.starts_with("set = "))
        .map(|l| format!("{l}\n"))
        .collect()
}

#[test]
fn set_is_editing_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &[(&str, &str)]); 2] = [
        ("bikes/benchmark.toml", &[("c", "0.1"), ("lam_deg", "20")]),
        (
            "bikes/schwinn-crown.toml",
            &[
                ("head_angle_deg", "72"),
                ("trail", "0.05"),
                ("wheelbase", "1.1"),
            ],
        ),
    ];
    for (bike, sets) in cases {
        let mut body = std::fs::read_to_string(root().join(bike)).unwrap();
        let mut args = vec!["analyze", bike];
        let flags: Vec<String> = sets.iter().map(|(k, v)| format!("{k}={v}")).collect();
        for ((k, v), f) in sets.iter().zip(&flags) {
            body = edited(&body, k, v);
            args.extend(["--set", f.as_str()]);
        }
        let file = dir.path().join(Path::new(bike).file_name().unwrap());
        std::fs::write(&file, body).unwrap();
        let set = text(&ok(run(&args)));
        assert!(
            set.contains(&format!("set = {}", flags.join(", ").replace('=', " = "))),
            "{set}"
        );
        let file_out = text(&ok(run(&["analyze", file.to_str().unwrap()])));
        assert_eq!(without_set_line(&set), file_out, "{bike}");
        // JSON: the same but for the `set` key, which says what was changed.
        args.extend(["-f", "json"]);
        let mut v = json(&ok(run(&args)));
        let changed = v.as_object_mut().unwrap().remove("set").unwrap();
        assert_eq!(changed.as_object().unwrap().len(), sets.len());
        let plain = json(&ok(run(&["analyze", file.to_str().unwrap(), "-f", "json"])));
        assert_eq!(v, plain, "{bike}");
        // The eigenvalue table too.
        let mut eig = vec!["eig", bike, "-f", "csv"];
        for f in &flags {
            eig.extend(["--set", f.as_str()]);
        }
        assert_eq!(
            text(&ok(run(&eig))),
            text(&ok(run(&["eig", file.to_str().unwrap(), "-f", "csv"])))
        );
    }
    // Repeated: applied in order, the last wins.
    let twice = ok(run(&[
        "analyze",
        "bikes/benchmark.toml",
        "--set",
        "c=0.2",
        "--set",
        "c=0.1",
        "-f",
        "json",
    ]));
    assert_eq!(json(&twice)["set"]["c"].as_f64(), Some(0.1));
    // A picture's title says so.
    let svg = dir.path().join("e.svg");
    ok(run(&[
        "plot",
        "eig",
        "bikes/benchmark.toml",
        "--set",
        "c=0.1",
        "-o",
        svg.to_str().unwrap(),
    ]));
    assert!(
        std::fs::read_to_string(&svg)
            .unwrap()
            .contains("set c = 0.1")
    );
    // Bad names and values: the flag, the name, the value and the rule.
    refused(
        &run(&["analyze", "bikes/benchmark.toml", "--set", "cc=0.1"]),
        &["--set", "cc=0.1", "did you mean `c`"],
    );
    refused(
        &run(&[
            "control",
            "bikes/schwinn-crown.toml",
            "-s",
            "5",
            "--set",
            "nope=1",
        ]),
        &["--set", "nope", "jbike6", "head_angle"],
    );
    refused(
        &run(&[
            "simulate",
            "bikes/benchmark.toml",
            "-s",
            "5",
            "--duration",
            "1",
            "--step",
            "0.5",
            "--set",
            "c=x",
        ]),
        &["--set", "c=x", "not a number"],
    );
    refused(
        &run(&["eig", "bikes/benchmark.toml", "--set", "c"]),
        &["--set", "NAME=VALUE"],
    );
    refused(
        &run(&["analyze", "bikes/benchmark.toml", "--set", "mH=-1"]),
        &["mH", "--set"],
    );
}

/// Every error path a user meets prints one message with its causes: exit status 2, `error: …`, the
/// file it is about, and no Rust `Debug` text (`Os { code: 2, kind: NotFound … }`, `Some(…)`).
#[test]
fn every_error_path_prints_a_message_without_debug_text() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let missing = d.join("no/such/folder");
    let file = d.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let m = |name: &str| missing.join(name).display().to_string();
    let under_file = file.join("out").display().to_string();
    let bike = "bikes/benchmark.toml";
    let mut cases: Vec<(Vec<String>, String)> = Vec::new();
    let mut case = |args: &[&str], word: &str| {
        cases.push((
            args.iter().map(|s| s.to_string()).collect(),
            word.to_string(),
        ));
    };
    for ext in ["png", "svg", "pdf"] {
        let out = m(&format!("x.{ext}"));
        for kind in ["eig", "eig4", "bike", "nonlinear-check"] {
            case(&["plot", kind, bike, "--out", &out], "cannot write");
        }
        case(
            &["plot", "bode", bike, "-s", "4", "--out", &out],
            "cannot write",
        );
        case(
            &["plot", "root-locus", bike, "-s", "4", "--out", &out],
            "cannot write",
        );
        case(&["plot", "poles", bike, "--out", &out], "cannot write");
        let sim = [
            "plot",
            "simulate",
            bike,
            "-s",
            "4.6",
            "--initial",
            "lean-rate=0.5",
        ];
        let mut sim = sim.to_vec();
        sim.extend(["--duration", "2", "--step", "0.01", "--out", &out]);
        case(&sim, "cannot write");
    }
    for f in ["text", "csv", "json", "jbike6"] {
        case(
            &["eig", bike, "-f", f, "--out", &m("e.txt")],
            "no/such/folder",
        );
    }
    case(
        &["eig", bike, "-f", "arrow", "--out", &m("e.arrow")],
        "no/such/folder",
    );
    case(
        &["convert", bike, "--to", "jbini", "--out", &m("b.m")],
        "no/such/folder",
    );
    let sim = ["simulate", bike, "-s", "4.6", "--initial", "lean=0.1"];
    let mut sim = sim.to_vec();
    sim.extend(["--duration", "1", "--step", "0.1", "--out", &under_file]);
    case(&sim, "a-file");
    case(
        &["run", "studies/smoke.toml", "-q", "--out", &under_file],
        "a-file",
    );
    case(&["analyze", &m("bike.toml")], "cannot read the file");
    case(&["analyze", &d.display().to_string()], "directory");
    case(
        &["analyze", bike, "--rider", &m("r.txt")],
        "cannot read the rider file",
    );
    case(
        &[
            "plot",
            "eig",
            bike,
            "--font",
            &m("f.ttf"),
            "--out",
            &m("x.png"),
        ],
        "font",
    );
    case(&["check", &m("s.toml")], "cannot read the file");
    case(&["design", &m("run"), "0"], "no/such/folder");
    case(&["plot", "study", &m("run")], "no/such/folder");
    case(&["merge", &m("run")], "no/such/folder");
    let file_arg = file.display().to_string();
    case(&["merge", &file_arg], "merge into another folder");
    for (args, word) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = run(&args);
        let err = stderr(&o);
        let shown = format!("`whipple {}`:\n{err}", args.join(" "));
        assert_eq!(o.status.code(), Some(2), "{shown}");
        assert!(
            err.starts_with("error: ") && err.contains(word.as_str()),
            "{shown}"
        );
        for bad in [
            "Os {", "kind:", "Error {", "Some(", "Err(", "panicked", "{ code",
        ] {
            assert!(!err.contains(bad), "`{bad}` in {shown}");
        }
        // Each cause once: no `a: b: b`.
        let parts: Vec<&str> = err.trim().split(": ").collect();
        assert!(
            parts.windows(2).all(|w| w[0] != w[1]),
            "a cause twice in {shown}"
        );
    }
}

/// A reader that stops early (`| head -c1`) ends every output format quietly with exit status 0.
#[test]
fn a_closed_pipe_ends_every_format_quietly() {
    use std::io::Read as _;
    let bike = "bikes/benchmark.toml";
    let many = "0:10:200001";
    let eig = |more: &[&'static str]| [&["eig", bike, "-s", many][..], more].concat();
    let sim = ["simulate", bike, "-s", "4.6", "--initial", "lean-rate=0.5"];
    let sim = |more: &[&'static str]| {
        [&sim[..], &["--duration", "200", "--step", "0.001"], more].concat()
    };
    let arrow = ["-f", "arrow", "-o", "/dev/stdout"];
    let cases: Vec<Vec<&str>> = vec![
        eig(&[]),
        eig(&["-f", "csv"]),
        eig(&["-f", "json"]),
        eig(&["-f", "jbike6"]),
        eig(&arrow),
        eig(&["--vectors", "-f", "arrow", "-o", "/dev/stdout"]),
        sim(&[]),
        sim(&arrow),
        vec![
            "control",
            bike,
            "-s",
            "5",
            "--bode",
            "0.1:100:200000",
            "-f",
            "csv",
        ],
    ];
    for args in cases {
        let mut child = whipple()
            .args(&args)
            .current_dir(root())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut first = [0u8; 1];
        child.stdout.take().unwrap().read_exact(&mut first).unwrap();
        // The pipe's read end is closed here, with most of the output not yet written.
        let o = child.wait_with_output().unwrap();
        let err = stderr(&o);
        assert_eq!(
            o.status.code(),
            Some(0),
            "`whipple {}`: {err}",
            args.join(" ")
        );
        assert!(err.is_empty(), "`whipple {}`: {err}", args.join(" "));
    }
}

/// `check --format json` of a study with several errors lists each of them, with its line, beside
/// the line that counts them; a missing file is one error with its cause once.
#[test]
fn check_json_lists_every_error_of_a_study() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    let bike = root().join("bikes/benchmark.toml");
    let text = format!(
        "nam = \"x\"\nbike = {:?}\n[[axis]]\nparam = \"c\"\nvalues = [\"a\"]\n",
        bike.display().to_string()
    );
    std::fs::write(&bad, text).unwrap();
    let missing = dir.path().join("missing.toml");
    let o = run(&[
        "check",
        "-f",
        "json",
        bad.to_str().unwrap(),
        missing.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let j = json(&o);
    let studies = j["studies"].as_array().unwrap();
    let errors: Vec<&str> = studies[0]["errors"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_str().unwrap())
        .collect();
    assert_eq!(errors.len(), 2, "{errors:?}");
    assert!(
        errors[0].contains("bad.toml:1: unknown key `nam`"),
        "{errors:?}"
    );
    assert!(
        errors[1].contains("bad.toml:5: key `axis[0].values`"),
        "{errors:?}"
    );
    assert!(studies[0]["error"].as_str().unwrap().ends_with("2 errors"));
    let gone = studies[1]["error"].as_str().unwrap();
    assert!(
        gone.ends_with("cannot read the file: No such file or directory (os error 2)"),
        "{gone}"
    );
    assert_eq!(gone.matches("No such file").count(), 1, "{gone}");
}
