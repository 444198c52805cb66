//! The README's column table of the designs table agrees with the columns the code declares
//! (`whipple::analysis::RESULT_COLUMNS`): every result column is listed once, with its type, unit and
//! when it is present, and nothing else is listed.

use whipple::analysis::{Presence, RESULT_COLUMNS};

use crate::support::root;

/// The rows of the README's column table under `### The tables`: (names, type, unit, meaning).
fn readme_columns() -> Vec<(Vec<String>, String, String, String)> {
    let text = std::fs::read_to_string(root().join("README.md")).unwrap();
    let start = text
        .find("### The tables")
        .expect("README has `### The tables`");
    let rest = &text[start..];
    let table = rest
        .lines()
        .skip_while(|l| !l.starts_with("| column |"))
        .skip(2)
        .take_while(|l| l.starts_with('|'));
    let mut rows = Vec::new();
    for line in table {
        // `\|` is a pipe inside a cell.
        let cells: Vec<String> = line
            .replace("\\|", "\u{1}")
            .trim()
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().replace('\u{1}', "|"))
            .collect();
        assert_eq!(cells.len(), 4, "README column row `{line}`");
        let names = cells[0]
            .split(", ")
            .filter_map(|n| n.strip_prefix('`')?.strip_suffix('`'))
            .map(str::to_string)
            .collect();
        rows.push((names, cells[1].clone(), cells[2].clone(), cells[3].clone()));
    }
    rows
}

#[test]
fn the_readme_column_table_matches_the_declared_columns() {
    let rows = readme_columns();
    assert!(!rows.is_empty());
    let fixed = ["design", "status", "reason"];
    let mut seen = Vec::new();
    for (names, ty, unit, meaning) in &rows {
        for n in names {
            if fixed.contains(&n.as_str()) {
                continue;
            }
            let c = RESULT_COLUMNS
                .iter()
                .find(|c| c.name == n)
                .unwrap_or_else(|| panic!("README lists `{n}`, which is not a result column"));
            assert_eq!(ty, c.value_type.as_str(), "type of `{n}` in the README");
            assert_eq!(unit, c.unit, "unit of `{n}` in the README");
            let note = match c.presence {
                Presence::Always => None,
                Presence::Margins => Some("with `margins = true`"),
                Presence::DoubleRoots => Some("with `double_roots = true`"),
                Presence::Control => Some("with `control`"),
                Presence::ControlTorque => Some("with `control.lean_acceleration_torque = true`"),
                Presence::Simulate => Some("with `simulate`"),
                Presence::Nonlinear => Some("with `nonlinear`"),
                Presence::Basin => Some("with `basin`"),
            };
            for other in [
                "with `margins = true`",
                "with `double_roots = true`",
                "with `control`",
                "with `control.lean_acceleration_torque = true`",
                "with `simulate`",
                "with `nonlinear`",
                "with `basin`",
            ] {
                assert_eq!(
                    meaning.contains(other),
                    note == Some(other),
                    "README says of `{n}` {:?}; the code: present {:?}",
                    meaning,
                    c.presence
                );
            }
            assert!(!seen.contains(n), "README lists `{n}` twice");
            seen.push(n.clone());
        }
    }
    for c in RESULT_COLUMNS {
        assert!(
            seen.iter().any(|n| n == c.name),
            "the README's column table lacks `{}`",
            c.name
        );
    }
    // The order of the README is the table's order.
    let order: Vec<&str> = RESULT_COLUMNS.iter().map(|c| c.name).collect();
    assert_eq!(seen, order, "README column order");
}

/// A command of the README: what it runs, and for a ```text block that shows a command's output,
/// the lines it shows.
#[derive(Debug)]
struct Example {
    /// The README's line of the command (1-based), for messages.
    line: usize,
    /// The shell command, `whipple …`.
    command: String,
    /// The output lines shown under a `$ whipple …` line of a ```text block (`…` lines left out),
    /// `None` for a command of a ```sh block.
    shown: Option<Vec<String>>,
}

/// Every `whipple …` command of the README's ```sh blocks (continuation lines joined, comments
/// stripped), and every ```text block that starts with `$ whipple …` (the command and the lines it
/// shows), in the README's order.
fn readme_examples(text: &str) -> Vec<Example> {
    let mut out = Vec::new();
    let mut lines = text.lines().enumerate();
    while let Some((_, l)) = lines.next() {
        let fence = l.trim_start();
        let Some(info) = fence.strip_prefix("```") else {
            continue;
        };
        let indent = l.len() - fence.len();
        let mut block = Vec::new();
        for (j, m) in lines.by_ref() {
            if m.trim_start().starts_with("```") {
                break;
            }
            block.push((j + 1, m.get(indent..).unwrap_or(m.trim_start()).to_string()));
        }
        match info.trim() {
            "sh" => {
                let mut k = 0;
                while k < block.len() {
                    let (line, mut command) = block[k].clone();
                    while command.ends_with('\\') && k + 1 < block.len() {
                        command.pop();
                        k += 1;
                        command.push_str(block[k].1.trim_start());
                    }
                    k += 1;
                    // A comment starts at ` # ` after the command (no command here quotes one).
                    let command = match command.find(" #") {
                        Some(c) => command[..c].trim_end().to_string(),
                        None => command.trim_end().to_string(),
                    };
                    if command.starts_with("whipple ") {
                        out.push(Example {
                            line,
                            command,
                            shown: None,
                        });
                    }
                }
            }
            "text" => {
                if let Some((line, first)) = block.first()
                    && let Some(command) = first.strip_prefix("$ ")
                    && command.starts_with("whipple ")
                {
                    let shown = block[1..]
                        .iter()
                        .map(|(_, s)| s.trim_end().to_string())
                        .filter(|s| !matches!(s.trim(), "…" | "..." | ""))
                        .collect();
                    out.push(Example {
                        line: *line,
                        command: command.to_string(),
                        shown: Some(shown),
                    });
                }
            }
            _ => {}
        }
    }
    out
}

#[test]
fn the_readme_finds_its_examples() {
    let text = "intro\n```sh\nwhipple run a.toml   # comment\ncargo test\nwhipple plot x \\\n  --out y.png\n```\n\
                ```text\n$ whipple analyze b.toml\nname = b\n…\nweave = 1\n```\n```text\nnot a command\n```\n";
    let ex = readme_examples(text);
    let got: Vec<(&str, Option<&Vec<String>>)> = ex
        .iter()
        .map(|e| (e.command.as_str(), e.shown.as_ref()))
        .collect();
    let shown = vec!["name = b".to_string(), "weave = 1".to_string()];
    assert_eq!(
        got,
        vec![
            ("whipple run a.toml", None),
            ("whipple plot x --out y.png", None),
            ("whipple analyze b.toml", Some(&shown)),
        ]
    );
    assert_eq!((ex[0].line, ex[2].line), (3, 9));
}

/// Every command the README shows runs as written from the repository root and exits 0, in the
/// README's order (a later one may read what an earlier one wrote), and where the README shows a
/// command's output, the lines it shows are the output's, in order. The commands run in a scratch
/// folder that holds the repository's `bikes`, `studies` and `tests` (as links), so what they write
/// (`results/…`, pictures) goes there, not into the checkout.
#[test]
fn the_readme_commands_run_as_written() {
    let text = std::fs::read_to_string(root().join("README.md")).unwrap();
    let examples = readme_examples(&text);
    assert!(
        examples.len() >= 20,
        "only {} README examples found",
        examples.len()
    );
    let dir = tempfile::tempdir().unwrap();
    for d in ["bikes", "studies", "tests"] {
        std::os::unix::fs::symlink(root().join(d), dir.path().join(d)).unwrap();
    }
    std::fs::create_dir(dir.path().join("results")).unwrap();
    std::os::unix::fs::symlink(
        root().join("results/gallery"),
        dir.path().join("results/gallery"),
    )
    .unwrap();
    let bin = std::path::Path::new(env!("CARGO_BIN_EXE_whipple"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut failed = Vec::new();
    for e in &examples {
        let out = std::process::Command::new("sh")
            .arg("-c")
            .arg(&e.command)
            .current_dir(dir.path())
            .env("PATH", &path)
            .stdin(std::process::Stdio::null())
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        if !out.status.success() {
            failed.push(format!(
                "README.md:{}: `{}` exited {:?}: {}",
                e.line,
                e.command,
                out.status.code(),
                String::from_utf8_lossy(&out.stderr).trim()
            ));
            continue;
        }
        if let Some(shown) = &e.shown {
            let mut got = stdout.lines().map(str::trim_end);
            for s in shown {
                if !got.any(|g| g == s) {
                    failed.push(format!(
                        "README.md:{}: `{}` does not print `{s}` (in this order); it prints:\n{stdout}",
                        e.line, e.command
                    ));
                    break;
                }
            }
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}
