//! Hostile input (issue 11, "Nothing lost, nothing hangs"): a JBini expression nested deep enough to
//! overflow a recursive reader, names and descriptions that JBini must quote, files that never end
//! (`/dev/zero`) or never arrive (a FIFO), and names with control characters.

use crate::support::{ok, root, whipple};
use std::path::PathBuf;
use std::process::Output;
use std::sync::mpsc;
use std::time::Duration;
use whipple::bike::Bike;
use whipple::bike::jbini::Precision;

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("whipple-hostile-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(args: &[&str]) -> Output {
    whipple().args(args).output().unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The benchmark bike as a JBini file with its `mrider = …;` line replaced by `line`.
fn jbini_with(line: &str) -> String {
    let bike = Bike::load(root().join("bikes/benchmark.toml")).unwrap();
    let text = bike.to_jbini_string(Precision::Full);
    let old = text
        .lines()
        .find(|l| l.starts_with("mrider = "))
        .unwrap()
        .to_string();
    text.replace(&old, line)
}

/// Runs `f` on another thread and fails, instead of hanging, when it takes more than a minute.
fn within_a_minute<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(Duration::from_secs(60))
        .unwrap_or_else(|_| panic!("{what} hangs"))
}

#[test]
fn deeply_nested_jbini_expressions_are_an_error_not_a_stack_overflow() {
    let dir = scratch("nested");
    let nested = format!("mrider = {}85{};", "(".repeat(17_500), ")".repeat(17_500));
    let path = dir.join("JBiniNested.m");
    std::fs::write(&path, jbini_with(&nested)).unwrap();
    let line = jbini_with(&nested)
        .lines()
        .position(|l| l.starts_with("mrider = "))
        .unwrap()
        + 1;
    let e = Bike::load(&path).unwrap_err().to_string();
    let at = format!("{}:{line}", path.display());
    assert!(e.contains(&at), "{e}");
    assert!(
        e.contains("the value of `mrider` nests parentheses deeper than 256 levels"),
        "{e}"
    );
    let out = run(&["analyze", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains(&at) && err.contains("`mrider` nests parentheses"),
        "{err}"
    );
    // Long chains of signs and powers are read, not recursed into.
    for line in [
        format!("mrider = {}85;", "-".repeat(26_000)),
        format!("mrider = 85{};", "^1".repeat(26_000)),
    ] {
        std::fs::write(&path, jbini_with(&line)).unwrap();
        let bike = Bike::load(&path).unwrap();
        let plain = Bike::from_jbini_str(&jbini_with("mrider = 85;"), &path).unwrap();
        assert_eq!(
            bike.benchmark().mB.to_bits(),
            plain.benchmark().mB.to_bits()
        );
        ok(run(&["analyze", path.to_str().unwrap()]));
    }
    let _ = std::fs::remove_dir_all(dir);
}

/// Names and descriptions with every character a JBini string must quote.
fn awkward_text() -> impl proptest::strategy::Strategy<Value = String> {
    proptest::string::string_regex("[a-zA-Z0-9 '%\"é漢🚲;,.=()\\[\\]{}\\\\\t…-]{0,40}").unwrap()
}

#[test]
fn jbini_files_read_back_any_name_and_description() {
    use proptest::prelude::*;
    let base = Bike::load(root().join("bikes/schwinn-crown.toml")).unwrap();
    let plain = Bike::from_jbini_str(&base.to_jbini_string(Precision::Full), "JBiniX.m").unwrap();
    let bits = |b: &Bike| b.benchmark().to_array().map(f64::to_bits);
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases: 256,
        ..ProptestConfig::default()
    });
    runner
        .run(&(awkward_text(), awkward_text()), |(name, about)| {
            let mut bike = base.clone();
            bike.name = name.clone();
            bike.about = Some(about.clone());
            let text = bike.to_jbini_string(Precision::Full);
            let back = Bike::from_jbini_str(&text, "JBiniX.m")
                .map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
            prop_assert_eq!(&back.name, &name);
            prop_assert_eq!(back.about.as_deref(), Some(about.as_str()));
            prop_assert_eq!(bits(&back), bits(&plain));
            Ok(())
        })
        .unwrap();

    // Through the command line: TOML → JBini → benchmark TOML keeps the name and every bit.
    let dir = scratch("names");
    let name = "Jim's commuter, 30% lighter fork: \"it''s\" 'é' %% '";
    let mut bike = base.clone();
    bike.name = name.to_string();
    let toml = dir.join("jim.toml");
    std::fs::write(&toml, bike.to_toml_string()).unwrap();
    let m = dir.join("JBiniJim.m");
    let b = dir.join("jim-benchmark.toml");
    for (from, to, out) in [(&toml, "jbini", &m), (&m, "benchmark", &b)] {
        ok(run(&[
            "convert",
            from.to_str().unwrap(),
            "--to",
            to,
            "--out",
            out.to_str().unwrap(),
        ]));
    }
    let back = Bike::load(&b).unwrap();
    assert_eq!(back.name, name);
    assert_eq!(bits(&back), bits(&plain));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn devices_fifos_directories_and_huge_files_are_refused() {
    let dir = scratch("files");
    let fifo = dir.join("fifo.toml");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    let huge = dir.join("huge.toml");
    std::fs::File::create(&huge)
        .unwrap()
        .set_len(whipple::doc::MAX_FILE_BYTES + 1)
        .unwrap();
    let mut cases: Vec<(PathBuf, &str)> = vec![
        (
            PathBuf::from("/dev/zero"),
            "it is a character device, not a regular file",
        ),
        (dir.clone(), "it is a directory, not a regular file"),
        (huge.clone(), "larger than 64 MB"),
    ];
    if made.is_ok_and(|s| s.success()) {
        cases.push((
            fifo.clone(),
            "it is a FIFO (named pipe), not a regular file",
        ));
    } else {
        eprintln!("mkfifo failed: the FIFO case is skipped");
    }
    for (path, why) in cases {
        let p = path.clone();
        let e = within_a_minute("Bike::load", move || {
            whipple::doc::error_chain(&Bike::load(&p).unwrap_err())
        });
        assert!(
            e.contains(&path.display().to_string()) && e.contains(why),
            "{e}"
        );
        let p = path.clone();
        let e = within_a_minute("Rider::load", move || {
            whipple::doc::error_chain(&whipple::bike::Rider::load(&p).unwrap_err())
        });
        assert!(e.contains(why), "{e}");
        let p = path.clone();
        let out = within_a_minute("whipple analyze", move || {
            run(&["analyze", p.to_str().unwrap()])
        });
        assert_eq!(out.status.code(), Some(2));
        assert!(stderr(&out).contains(why), "{}", stderr(&out));
        // A study whose bike is this file, and the study file itself.
        let study = dir.join("s.toml");
        std::fs::write(
            &study,
            format!(
                "name = \"s\"\nbike = {:?}\n[[axis]]\nparam = \"mB\"\nvalues = [80.0]\n",
                path.display().to_string()
            ),
        )
        .unwrap();
        let s = study.clone();
        let out = within_a_minute("whipple check", move || {
            run(&["check", s.to_str().unwrap()])
        });
        assert_eq!(out.status.code(), Some(2));
        assert!(
            stderr(&out).contains(&format!("cannot read the bike file {}", path.display()))
                && stderr(&out).contains(why),
            "{}",
            stderr(&out)
        );
        let p = path.clone();
        let out = within_a_minute("whipple check", move || {
            run(&["check", p.to_str().unwrap()])
        });
        assert_eq!(out.status.code(), Some(2));
        assert!(stderr(&out).contains(why), "{}", stderr(&out));
    }
    let _ = std::fs::remove_dir_all(dir);
}

fn has_raw_control(bytes: &[u8]) -> bool {
    bytes
        .iter()
        .any(|&b| (b < 0x20 && b != b'\n' && b != b'\t') || b == 0x7f)
}

/// The checks of XML well-formedness that a name can break: every `&` starts an entity or a
/// character reference, and no `<` starts anything but a tag, a comment or a declaration.
fn assert_well_formed_text(xml: &str) {
    for (i, _) in xml.match_indices('&') {
        let rest = &xml[i + 1..];
        let ok = ["amp;", "lt;", "gt;", "quot;", "apos;"]
            .iter()
            .any(|e| rest.starts_with(e))
            || (rest.starts_with('#') && rest[1..].find(';').is_some_and(|n| n < 10));
        assert!(
            ok,
            "a raw `&` at byte {i}: {}",
            &xml[i..(i + 20).min(xml.len())]
        );
    }
    for (i, _) in xml.match_indices('<') {
        let rest = &xml[i + 1..];
        let ok = rest.starts_with(['/', '?', '!'])
            || rest.starts_with(|c: char| c.is_ascii_alphabetic());
        let tag = rest.split(['>', ' ']).next().unwrap_or("");
        assert!(
            ok && tag != "b",
            "a raw `<` at byte {i}: {}",
            &xml[i..(i + 20).min(xml.len())]
        );
    }
}

#[test]
fn control_characters_in_names_are_shown_not_sent() {
    let dir = scratch("controls");
    let mut bike = Bike::load(root().join("bikes/benchmark.toml")).unwrap();
    bike.name = "evil \u{1b}[2J\u{7} <b>&amp; bike\u{ffff}".to_string();
    let path = dir.join("evil.toml");
    std::fs::write(&path, bike.to_toml_string()).unwrap();
    let out = ok(run(&["analyze", path.to_str().unwrap()]));
    assert!(!has_raw_control(&out.stdout) && !has_raw_control(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("name = evil \\x1b[2J\\x07 <b>&amp; bike"),
        "{text}"
    );

    let study = dir.join("s.toml");
    std::fs::write(
        &study,
        "name = \"s\"\ndescription = \"a \\u001b[31m red\\u0007 one\"\nbike = \"evil.toml\"\n\
         [[axis]]\nparam = \"mB\"\nvalues = [80.0, 90.0]\n",
    )
    .unwrap();
    let out = ok(run(&["check", study.to_str().unwrap()]));
    assert!(!has_raw_control(&out.stdout) && !has_raw_control(&out.stderr));

    // An error that quotes a line with control characters.
    let m = dir.join("JBiniEvil.m");
    std::fs::write(&m, jbini_with("mrider = 85 \u{1b}[2J;")).unwrap();
    let out = run(&["analyze", m.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(!has_raw_control(&out.stderr), "{}", stderr(&out));

    {
        let svg = dir.join("x.svg");
        ok(run(&[
            "plot",
            "eig",
            path.to_str().unwrap(),
            "--out",
            svg.to_str().unwrap(),
        ]));
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(!has_raw_control(text.as_bytes()));
        assert!(!text.contains('\u{ffff}'));
        assert!(
            text.contains("evil \\x1b[2J\\x07 &lt;b&gt;&amp;amp; bike\u{fffd}"),
            "{text}"
        );
        assert_well_formed_text(&text);
    }
    let _ = std::fs::remove_dir_all(dir);
}
