//! Every long phase listens for signals (issue 26): a search, the plots after a run, a merge; and
//! the one-bike commands' `--out` is written whole or not at all (a kill leaves the old file).

use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

use crate::support::{benchmark_study, grid_study, root, run_study, stderr, whipple};

fn scratch(test: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("whipple-signals-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A study whose search runs for hours: every chunk is done in a moment, then the search.
fn endless_search(dir: &Path) -> std::path::PathBuf {
    benchmark_study(
        dir,
        "endless",
        r#"
[[axis]]
param = "c"
linspace = { from = 0.0, to = 0.1, count = 20 }

[[axis]]
param = "w"
linspace = { from = 0.9, to = 1.2, count = 20 }

[analysis]
speeds = { from = 0.0, to = 10.0 }
margins = true

[[search]]
objective = "maximize stable_width"
starts = 8
budget = 10_000_000
tolerance = 0.0
"#,
    )
}

#[test]
fn sigint_during_a_search_stops_it_with_exit_130_and_keeps_the_chunks() {
    let dir = scratch("search");
    let study = endless_search(&dir);
    let out = dir.join("out");
    let child = whipple()
        .arg("run")
        .arg(&study)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The chunks are done (400 designs) well before this; the search is not.
    std::thread::sleep(Duration::from_secs(3));
    let sent = std::process::Command::new("kill")
        .arg("-INT")
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(sent.success());
    let start = Instant::now();
    let done = child.wait_with_output().unwrap();
    assert!(
        start.elapsed() < Duration::from_secs(30),
        "the search went on"
    );
    let err = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(130), "{err}");
    assert!(
        err.contains("stopped while searching, after every chunk was complete")
            && err.contains("run the same command again to finish")
            && !err.contains("error:"),
        "{err}"
    );
    assert!(!out.join("manifest.json").exists());
    let log = std::fs::read_to_string(out.join("partial/progress.log")).unwrap();
    assert_eq!(log.lines().count(), 1, "every chunk logged: {log}");
}

#[test]
fn plots_and_merge_stop_at_the_next_safe_point() {
    let dir = scratch("plots-merge");
    // Two pictures: stopped after the first.
    let study = benchmark_study(
        &dir,
        "pictures",
        r#"
[[axis]]
param = "c"
linspace = { from = 0.0, to = 0.1, count = 4 }

[[axis]]
param = "w"
linspace = { from = 0.9, to = 1.2, count = 3 }

[analysis]
speeds = { from = 0.0, to = 10.0 }

[[plot]]
kind = "map"
x = "c"
y = "w"

[[plot]]
kind = "scatter"
x = "c"
y = "weave_speed"
"#,
    );
    let out = dir.join("out");
    run_study(&study, &out, &["--quiet"]);
    let calls = std::cell::Cell::new(0);
    let stop = || {
        calls.set(calls.get() + 1);
        calls.get() > 1
    };
    let all = whipple::plot::study::plot_study_dir(&out, None)
        .unwrap()
        .len();
    match whipple::plot::study::plot_study_dir_until(&out, None, &stop) {
        Err(whipple::plot::PlotError::Stopped { drawn }) => {
            assert!(drawn >= 1 && drawn < all, "{drawn} of {all}")
        }
        other => panic!("{other:?}"),
    }
    // A merge asked to stop at once merges nothing and the shards stay; then it merges.
    let sharded = dir.join("sharded");
    for k in 0..2 {
        run_study(
            &grid_study(),
            &sharded,
            &["--shard", &format!("{k}/2"), "--quiet"],
        );
    }
    let inv = whipple::run::Invocation::default();
    match whipple::run::merge_until(&sharded, &[], &inv, &|| true) {
        Err(e @ whipple::run::MergeError::Stopped { .. }) => {
            assert!(
                e.to_string().contains("run the same `whipple merge` again"),
                "{e}"
            )
        }
        other => panic!("{other:?}"),
    }
    assert!(!sharded.join("manifest.json").exists());
    let o = whipple().arg("merge").arg(&sharded).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(sharded.join("designs.csv").is_file());
}

#[test]
fn a_killed_one_bike_command_leaves_the_old_output() {
    let dir = scratch("staged");
    let bike = root().join("bikes/benchmark.toml");
    let out = dir.join("e.arrow");
    std::fs::write(&out, "the old table").unwrap();
    let mut child = whipple()
        .arg("eig")
        .arg(&bike)
        .args(["--speeds", "0:10:10000000", "--format", "arrow", "--out"])
        .arg(&out)
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    assert!(
        child.try_wait().unwrap().is_none(),
        "finished before the kill"
    );
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "the old table");
    // convert over its own input: the output is renamed over it once complete, so it is read whole
    // first and replaced, never truncated while read.
    let pad = dir.join("pad.toml");
    std::fs::copy(&bike, &pad).unwrap();
    let o = whipple()
        .arg("convert")
        .arg(&pad)
        .args(["--to", "jbike6", "--out"])
        .arg(&pad)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&pad).unwrap().contains("jbike6"));
    // A complete write replaces the file; no temporary file is left beside it.
    let o = whipple()
        .arg("eig")
        .arg(&bike)
        .args(["--speeds", "0:10:11", "--format", "csv", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&out).unwrap().starts_with("speed"));
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("-tmp"))
        .collect();
    // The killed eig's temporary file is the only one left (a SIGKILL cannot be cleaned up after).
    assert!(names.len() <= 1, "{names:?}");
}

#[test]
fn a_results_folder_removed_mid_run_stops_the_run_at_the_next_chunk() {
    let dir = scratch("vanished");
    let out = dir.join("out");
    let child = whipple()
        .arg("run")
        .arg(root().join("tests/data/studies/resume.toml"))
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--threads", "1"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let log = out.join("partial/progress.log");
    let start = Instant::now();
    while std::fs::read_to_string(&log).map_or(0, |t| t.lines().count()) < 2 {
        assert!(start.elapsed() < Duration::from_secs(300), "run too slow");
        std::thread::sleep(Duration::from_millis(2));
    }
    std::fs::remove_dir_all(&out).unwrap();
    let done = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(2), "{err}");
    assert!(
        err.contains("was removed while the run was writing into it"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written again where the folder was");
}
