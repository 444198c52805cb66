//! What a user sees of a run while it goes and before it starts: `--version` with the git commit,
//! `--progress-every` lines on a piped standard error, and `whipple check`'s estimates.

use crate::support::{benchmark_study, ok, run_study, run_unchecked, stderr, whipple};

/// `whipple --version`: the version, and the commit (12 digits, `-dirty` when the work tree had
/// changes) when built inside a git checkout, as `build.rs` found it.
#[test]
fn version_names_the_git_commit_it_was_built_from() {
    let out = ok(whipple().arg("--version").output().unwrap());
    let line = String::from_utf8(out.stdout).unwrap();
    let line = line.trim_end();
    let version = env!("CARGO_PKG_VERSION");
    match whipple::output::manifest::GIT_COMMIT {
        Some(commit) => {
            let (hash, dirty) = commit.split_at(40);
            assert!(hash.bytes().all(|b| b.is_ascii_hexdigit()), "{commit}");
            assert!(dirty.is_empty() || dirty == "-dirty", "{commit}");
            assert_eq!(
                line,
                format!("whipple {version} (commit {}{dirty})", &hash[..12])
            );
        }
        None => assert_eq!(line, format!("whipple {version}")),
    }
    // A checkout with git: the build saw a commit.
    let git = std::process::Command::new("git")
        .args(["-C", env!("CARGO_MANIFEST_DIR"), "rev-parse", "HEAD"])
        .output();
    if let Ok(git) = git
        && git.status.success()
    {
        let head = String::from_utf8(git.stdout).unwrap();
        assert!(line.contains(&head.trim()[..12]), "{line} vs HEAD {head}");
    }
}

/// `h:mm:ss` as seconds.
fn clock(text: &str) -> u64 {
    let parts: Vec<&str> = text.split(':').collect();
    assert_eq!(parts.len(), 3, "{text}");
    assert!(parts[1].len() == 2 && parts[2].len() == 2, "{text}");
    let n: Vec<u64> = parts.iter().map(|p| p.parse().unwrap()).collect();
    assert!(n[1] < 60 && n[2] < 60, "{text}");
    n[0] * 3600 + n[1] * 60 + n[2]
}

/// One `progress:` line, parsed: (done, total, percent, rate, elapsed, ETA or None for `unknown`).
fn progress_line(line: &str) -> (u64, u64, f64, f64, u64, Option<u64>) {
    let rest = line.strip_prefix("progress: ").unwrap();
    let (done, rest) = rest.split_once(" of ").unwrap();
    let (total, rest) = rest.split_once(" designs (").unwrap();
    let (percent, rest) = rest.split_once("%), ").unwrap();
    let (rate, rest) = rest.split_once(" designs/s, elapsed ").unwrap();
    let (elapsed, eta) = rest.split_once(", ETA ").unwrap();
    (
        done.parse().unwrap(),
        total.parse().unwrap(),
        percent.parse().unwrap(),
        rate.parse().unwrap(),
        clock(elapsed),
        (eta != "unknown").then(|| clock(eta)),
    )
}

/// A study of 40 000 designs with margins, one thread: about a second in the tests' build (opt-level 2).
const SLOW: &str = r#"
[[axis]]
param = "c"
linspace = { from = 0.0, to = 0.2, count = 400 }
[[axis]]
param = "mH"
linspace = { from = 1.0, to = 7.0, count = 100 }
[analysis]
speeds = { from = 0.0, to = 10.0 }
margins = true
double_roots = true
[output]
formats = ["arrow"]
[run]
chunk = 1024
"#;

#[test]
fn a_piped_stderr_gets_a_progress_line_every_period_and_then_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let study = benchmark_study(dir.path(), "slow", SLOW);
    let out = dir.path().join("out");
    let o = run_study(
        &study,
        &out,
        &["--threads", "1", "--progress-every", "0.02"],
    );
    let err = stderr(&o);
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("progress: "))
        .collect();
    assert!(!lines.is_empty(), "no progress line:\n{err}");
    let mut last = 0;
    for l in &lines {
        let (done, total, percent, rate, _elapsed, _eta) = progress_line(l);
        assert_eq!(total, 40_000, "{l}");
        assert!(last <= done && done <= total, "{l}");
        last = done;
        let expect = done as f64 / total as f64 * 100.0;
        assert!((percent - expect).abs() <= 0.05 + 1e-9, "{l}");
        assert!(rate >= 0.0, "{l}");
    }
    // The summary line comes after the last progress line, and nothing follows it from the thread.
    let summary = err
        .lines()
        .position(|l| l.contains(": 40000 designs ("))
        .unwrap_or_else(|| panic!("no summary:\n{err}"));
    assert!(
        err.lines()
            .skip(summary)
            .all(|l| !l.starts_with("progress: ")),
        "{err}"
    );
    // --quiet: no line.
    let o = run_study(
        &study,
        &dir.path().join("quiet"),
        &["--threads", "1", "--progress-every", "0.02", "--quiet"],
    );
    assert!(!stderr(&o).contains("progress:"), "{}", stderr(&o));
}

#[test]
fn the_progress_period_must_be_a_positive_number_of_seconds() {
    let dir = tempfile::tempdir().unwrap();
    let study = benchmark_study(dir.path(), "slow", SLOW);
    for bad in ["0", "-2", "soon", "nan", "1e-300", "0.001"] {
        let o = run_unchecked(&study, &dir.path().join("out"), &["--progress-every", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
        assert!(stderr(&o).contains("--progress-every"), "{}", stderr(&o));
    }
    assert!(!dir.path().join("out").exists());
}

/// A number of `check`'s estimate lines: digits with spaces between thousands.
fn grouped_number(text: &str) -> u64 {
    text.replace(' ', "")
        .parse()
        .unwrap_or_else(|_| panic!("{text}"))
}

#[test]
fn check_estimates_time_sizes_and_free_space_for_each_study() {
    let dir = tempfile::tempdir().unwrap();
    let a = benchmark_study(dir.path(), "a", SLOW);
    let b = crate::support::grid_study();
    let o = ok(whipple()
        .arg("check")
        .arg(&a)
        .arg(&b)
        .arg("--out")
        .arg(dir.path().join("not/yet"))
        .output()
        .unwrap());
    let text = String::from_utf8(o.stdout).unwrap();
    let times: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix("  estimated time on this machine: "))
        .collect();
    assert_eq!(times.len(), 2, "{text}");
    for t in times {
        let (wall, rest) = t.split_once(" (").unwrap();
        assert!(
            wall == "under 1 s"
                || wall.ends_with(" s") && (wall.contains("min") || !wall.contains('h'))
                || wall.ends_with(" min"),
            "{t}"
        );
        let (rate, rest) = rest.split_once(" designs/s on ").unwrap();
        assert!(grouped_number(rate) > 0, "{t}");
        let (threads, rest) = rest.split_once(" threads, timed on ").unwrap();
        assert!(threads.parse::<u64>().unwrap() >= 1, "{t}");
        let timed = grouped_number(rest.strip_suffix(" designs)").unwrap());
        assert!((1..=40_000).contains(&timed), "{t}");
    }
    assert!(
        text.contains("  estimated size of designs.arrow: ≈ "),
        "{text}"
    );
    let free: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix("  free space on "))
        .collect();
    assert_eq!(free.len(), 2, "{text}");
    for f in free {
        let (disk, size) = f.split_once(": ").unwrap();
        assert_eq!(std::path::Path::new(disk), dir.path(), "{f}");
        let number: f64 = size.split(' ').next().unwrap().parse().unwrap();
        assert!(number >= 0.0, "{f}");
    }
}
