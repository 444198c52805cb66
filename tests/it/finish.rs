//! Nothing lost, nothing hangs: a run interrupted or failing at any of its write steps (chunks, log
//! lines, footers, the manifest, every move out of `partial/`) resumes to the same tables without
//! computing complete chunks again; `--fresh` and a stale or empty `partial/`; SIGINT and SIGTERM.

use std::path::Path;
use std::process::Output;

use crate::support::{TABLES, grid_study, ok, read, root, whipple};
use whipple::output::manifest::Manifest;
use whipple::run::{self, Fault, Options, Prepared, RunError};
use whipple::study::{Limits, Study};

fn manifest(out: &Path) -> serde_json::Value {
    serde_json::from_slice(&read(&out.join("manifest.json"))).unwrap()
}

/// `whipple run grid.toml --out OUT ARGS…`, in `cwd` (where an aborted run may leave a core file).
fn run_in(cwd: &Path, out: &Path, args: &[&str], abort_at: Option<u64>) -> Output {
    let mut cmd = whipple();
    cmd.current_dir(cwd)
        .arg("run")
        .arg(grid_study())
        .arg("--out")
        .arg(out)
        .args(args);
    if let Some(k) = abort_at {
        cmd.env("WHIPPLE_TEST_ABORT_AT_STEP", k.to_string());
    }
    cmd.output().unwrap()
}

/// The complete lines of `partial/progress.log`.
fn logged_chunks(out: &Path) -> u64 {
    std::fs::read_to_string(out.join("partial/progress.log"))
        .map(|t| t.matches('\n').count() as u64)
        .unwrap_or(0)
}

#[track_caller]
fn assert_same_tables(a: &Path, b: &Path) {
    for t in TABLES {
        assert!(read(&a.join(t)) == read(&b.join(t)), "{t} differs");
    }
}

/// Files and folders in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Runs the grid study in this process with `opts`.
fn run_lib(out: &Path, opts: Options) -> Result<Option<Manifest>, RunError> {
    let study = Study::load(grid_study(), Limits::default()).unwrap();
    // The folder's lock (`flock`) can be held for an instant by a child that another test is
    // spawning (forked, not yet exec'd, the descriptor still open): try again.
    let mut tries = 0;
    let prepared = loop {
        match run::prepare(&study, out, opts) {
            Err(RunError::Busy { .. }) if tries < 500 => {
                tries += 1;
                std::thread::sleep(std::time::Duration::from_millis(10));
            }
            other => break other?,
        }
    };
    match prepared {
        Prepared::Ready(plan) => plan.execute(&|_| {}).map(Some),
        Prepared::UpToDate(_) | Prepared::Completed(_) => Ok(None),
    }
}

#[test]
fn a_kill_at_every_write_step_resumes_to_identical_tables_without_recomputing() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    ok(run_in(dir.path(), &whole, &["--quiet"], None));
    let mut kills = 0;
    for k in 1.. {
        let out = dir.path().join(format!("k{k}"));
        let first = run_in(dir.path(), &out, &["--quiet"], Some(k));
        if first.status.success() {
            break; // past the last write step
        }
        assert_eq!(
            first.status.code(),
            None,
            "step {k}: not aborted: {first:?}"
        );
        kills += 1;
        let chunks = logged_chunks(&out);
        let finished =
            out.join("partial/manifest.json").exists() || out.join("manifest.json").exists();
        // The same command again: it resumes (never refuses), and computes no complete chunk.
        let again = ok(run_in(dir.path(), &out, &[], None));
        let stderr = String::from_utf8_lossy(&again.stderr);
        assert_same_tables(&whole, &out);
        assert!(!out.join("partial").exists(), "step {k}: partial/ left");
        assert_eq!(manifest(&out)["designs"], 36);
        // The lengths and SHA-256, kept up while a resumed run appends, are those of the tables.
        assert_eq!(
            manifest(&out)["table_files"],
            manifest(&whole)["table_files"],
            "step {k}"
        );
        if finished {
            assert!(
                stderr.contains("nothing was computed again") || stderr.contains("up to date"),
                "step {k}: {stderr}"
            );
            assert_eq!(manifest(&out)["resumed_chunks"], 0, "step {k}");
        } else {
            assert_eq!(
                manifest(&out)["resumed_chunks"],
                chunks,
                "step {k}: {stderr}"
            );
        }
    }
    // partial/, state.json, the log, 8 chunks and their log lines, 2 footers, the manifest, 6 tables
    // and the manifest moved, partial/ removed.
    assert_eq!(kills, 30);
}

#[test]
fn a_failure_at_every_write_step_leaves_a_run_that_resumes_to_identical_tables() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    run_lib(&whole, Options::default()).unwrap().unwrap();
    for step in 1.. {
        let out = dir.path().join(format!("k{step}"));
        let fault = Some(Fault { step, abort: false });
        let Err(e) = run_lib(
            &out,
            Options {
                fault,
                ..Options::default()
            },
        ) else {
            break;
        };
        let injected = match &e {
            RunError::Fault { step: s, .. } => *s == step,
            RunError::Finishing { err, .. } => {
                matches!(**err, RunError::Fault { step: s, .. } if s == step)
            }
            _ => false,
        };
        assert!(injected, "step {step}: {e}");
        let chunks = logged_chunks(&out);
        let finished =
            out.join("partial/manifest.json").exists() || out.join("manifest.json").exists();
        match run_lib(&out, Options::default()).unwrap() {
            Some(m) => assert_eq!(m.resumed_chunks, chunks, "step {step}"),
            None => assert!(finished, "step {step}"),
        }
        assert_same_tables(&whole, &out);
        assert!(!out.join("partial").exists(), "step {step}: partial/ left");
    }
}

#[test]
fn a_manifest_that_cannot_be_written_keeps_every_chunk_and_the_rerun_computes_none() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    ok(run_in(dir.path(), &whole, &["--quiet"], None));
    // Stop the run just before its manifest (step 22: after the 8 chunks and the footers), then make
    // the manifest's write fail as a full disk would: an error of the operating system.
    let out = dir.path().join("out");
    let first = run_in(dir.path(), &out, &["--quiet"], Some(22));
    assert_eq!(first.status.code(), None);
    assert_eq!(logged_chunks(&out), 8);
    std::fs::create_dir(out.join("partial/manifest.json.tmp")).unwrap();
    let failed = run_in(dir.path(), &out, &["--quiet"], None);
    assert_eq!(failed.status.code(), Some(2));
    let err = String::from_utf8_lossy(&failed.stderr);
    assert!(
        err.contains("manifest.json.tmp")
            && err.contains("every chunk is complete and kept in")
            && err.contains("run the same command again"),
        "{err}"
    );
    // Nothing was moved: the tables are not in the results folder twice.
    assert_eq!(listing(&out), ["partial"]);
    for t in TABLES {
        assert!(out.join("partial").join(t).exists(), "{t}");
    }
    assert_eq!(logged_chunks(&out), 8);
    // Space is back: the same command finishes without computing a chunk.
    std::fs::remove_dir(out.join("partial/manifest.json.tmp")).unwrap();
    let again = ok(run_in(dir.path(), &out, &[], None));
    assert!(String::from_utf8_lossy(&again.stderr).contains("resuming: 8 of 8 chunks"));
    assert_same_tables(&whole, &out);
    assert_eq!(manifest(&out)["resumed_chunks"], 8);
    assert!(!out.join("partial").exists());
}

#[test]
fn an_empty_partial_folder_or_a_torn_state_file_starts_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    ok(run_in(dir.path(), &whole, &["--quiet"], None));
    for torn in [None, Some("{\"vers")] {
        let out = dir.path().join(format!("out{}", torn.is_some()));
        std::fs::create_dir_all(out.join("partial")).unwrap();
        if let Some(text) = torn {
            std::fs::write(out.join("partial/state.json.tmp"), text).unwrap();
        }
        ok(run_in(dir.path(), &out, &["--quiet"], None));
        assert_same_tables(&whole, &out);
        assert!(!out.join("partial").exists());
    }
    // Someone else's file in a partial/ without state.json is still refused.
    let out = dir.path().join("theirs");
    std::fs::create_dir_all(out.join("partial")).unwrap();
    std::fs::write(out.join("partial/notes.txt"), "mine").unwrap();
    let res = run_in(dir.path(), &out, &["--quiet"], None);
    assert_eq!(res.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&res.stderr).contains("partial/ folder without state.json"));
}

#[test]
fn fresh_removes_only_whipples_files_in_partial() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // An interrupted run (killed after 3 chunks), and a file of the user's in its partial/.
    let first = run_in(dir.path(), &out, &["--quiet"], Some(10));
    assert_eq!(first.status.code(), None);
    std::fs::write(out.join("partial/notes.txt"), "mine").unwrap();
    std::fs::write(out.join("notes.txt"), "mine too").unwrap();
    ok(run_in(dir.path(), &out, &["--quiet", "--fresh"], None));
    assert_eq!(manifest(&out)["resumed_chunks"], 0);
    assert_eq!(read(&out.join("partial/notes.txt")), b"mine");
    assert_eq!(listing(&out.join("partial")), ["notes.txt"]);
    assert_eq!(read(&out.join("notes.txt")), b"mine too");
    // And again, over complete results.
    ok(run_in(dir.path(), &out, &["--quiet", "--fresh"], None));
    assert_eq!(listing(&out.join("partial")), ["notes.txt"]);
}

#[test]
fn a_stale_partial_folder_beside_a_complete_manifest_is_removed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // Killed at the last step, the removal of partial/ (step 30): the results are complete.
    let first = run_in(dir.path(), &out, &["--quiet"], Some(30));
    assert_eq!(first.status.code(), None);
    assert!(out.join("manifest.json").exists() && out.join("partial/state.json").exists());
    let again = ok(run_in(dir.path(), &out, &[], None));
    assert!(String::from_utf8_lossy(&again.stderr).contains("up to date"));
    assert!(!out.join("partial").exists());
}

/// Starts `tests/data/studies/resume.toml` (60 chunks), sends `signal` once 2 chunks are logged, and
/// returns the run's output, or None if it finished first.
fn run_and_signal(cwd: &Path, out: &Path, signal: &str) -> Option<Output> {
    use std::time::{Duration, Instant};
    let child = whipple()
        .current_dir(cwd)
        .arg("run")
        .arg(root().join("tests/data/studies/resume.toml"))
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while logged_chunks(out) < 2 {
        assert!(start.elapsed() < Duration::from_secs(300), "run too slow");
        std::thread::sleep(Duration::from_millis(2));
    }
    let sent = std::process::Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(sent.success());
    let done = child.wait_with_output().unwrap();
    (!done.status.success()).then_some(done)
}

#[test]
fn sigint_and_sigterm_stop_after_a_complete_chunk_and_say_how_to_resume() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    ok(run_in_study(dir.path(), &whole));
    for signal in ["INT", "TERM"] {
        let out = dir.path().join(signal);
        let stopped = run_and_signal(dir.path(), &out, signal).expect("finished before the signal");
        assert_eq!(stopped.status.code(), Some(130), "{stopped:?}");
        let err = String::from_utf8_lossy(&stopped.stderr);
        let chunks = logged_chunks(&out);
        assert!(
            err.contains(&format!("interrupted: stopped after {chunks} of 60 chunks"))
                && err.contains("run the same command again to resume")
                && !err.contains("error:"),
            "{err}"
        );
        ok(run_in_study(dir.path(), &out));
        assert_same_tables(&whole, &out);
        assert_eq!(manifest(&out)["resumed_chunks"], chunks);
    }
}

/// `whipple run resume.toml --out OUT --quiet`.
fn run_in_study(cwd: &Path, out: &Path) -> Output {
    whipple()
        .current_dir(cwd)
        .arg("run")
        .arg(root().join("tests/data/studies/resume.toml"))
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .output()
        .unwrap()
}
