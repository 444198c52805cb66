//! A results folder others can write to (issue 26, "Nothing lost, nothing deleted, nothing hangs
//! (2)"): a shard manifest naming files outside the folder, links planted in `partial/` and `best/`,
//! a FIFO or `/dev/zero` at `manifest.json`, `partial` a link to another folder. whipple never
//! deletes, writes or hangs on what such an entry points to: the run is refused with exit status 2
//! and a message naming the entry, and `--fresh` unlinks the entry itself.

use std::os::unix::fs::symlink;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::mpsc;
use std::time::Duration;

use crate::support::{
    benchmark_study, grid_study, read, run_study, run_unchecked, stderr, whipple,
};

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("whipple-folder-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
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

/// A run of the grid study stopped after its first chunk (the test hook), `partial/` left.
fn interrupted(out: &Path) {
    let o = whipple()
        .arg("run")
        .arg(grid_study())
        .arg("--out")
        .arg(out)
        .env("WHIPPLE_TEST_ABORT_AT_STEP", "6")
        .output()
        .unwrap();
    assert_ne!(o.status.code(), Some(0));
    assert!(out.join("partial/state.json").exists(), "{}", stderr(&o));
}

#[track_caller]
fn refused(o: &Output, entry: &str, what: &str) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains(entry) && e.contains(what), "{e}");
    assert!(!e.contains("panicked"), "{e}");
}

#[test]
fn merge_removes_only_part_files_a_shard_wrote() {
    let dir = scratch("merge");
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, "mine").unwrap();
    let outside = dir.join("outside.csv");
    std::fs::write(&outside, "mine too").unwrap();
    let study = benchmark_study(
        &dir,
        "sharded",
        r#"
[[axis]]
param = "c"
linspace = { from = 0.0, to = 0.1, count = 6 }

[analysis]
speeds = { from = 0.0, to = 10.0 }

[output]
formats = ["csv"]
part_designs = 2

[run]
chunk = 2
"#,
    );
    let out = dir.join("out");
    for k in 0..3 {
        run_study(&study, &out, &["--shard", &format!("{k}/3")]);
    }
    // A shard manifest that names files outside the folder, by `..`, absolutely, and as a link.
    let manifest = out.join("shards/shard-0-of-3.json");
    let mut m: serde_json::Value = serde_json::from_slice(&read(&manifest)).unwrap();
    let link = out.join("designs/part-99999999.csv");
    symlink(&outside, &link).unwrap();
    let files = m["table_files"].as_array_mut().unwrap();
    let like = files[0].clone();
    for path in [
        "../victim.txt".to_string(),
        victim.display().to_string(),
        "designs/part-99999999.csv".to_string(),
    ] {
        let mut t = like.clone();
        t["path"] = serde_json::Value::String(path);
        files.push(t);
    }
    std::fs::write(&manifest, serde_json::to_vec_pretty(&m).unwrap()).unwrap();
    let o = whipple().arg("merge").arg(&out).output().unwrap();
    // The planted link is refused before anything is read or removed.
    refused(&o, "part-99999999.csv", "symbolic link");
    std::fs::remove_file(&link).unwrap();
    let o = whipple().arg("merge").arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "mine");
    assert_eq!(std::fs::read_to_string(&outside).unwrap(), "mine too");
    assert!(out.join("designs.csv").is_file());
}

#[test]
fn a_link_in_partial_is_refused_on_resume_and_unlinked_by_fresh() {
    let dir = scratch("partial-link");
    let out = dir.join("out");
    interrupted(&out);
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, "mine").unwrap();
    let csv = out.join("partial/designs.csv");
    std::fs::remove_file(&csv).unwrap();
    symlink(&victim, &csv).unwrap();
    let o = run_unchecked(&grid_study(), &out, &[]);
    refused(&o, "partial/designs.csv", "symbolic link");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "mine");
    // --verify of a complete run with a table linked elsewhere: refused, not hashed.
    let o = run_unchecked(&grid_study(), &out, &["--fresh"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "mine");
    assert!(!out.join("designs.csv").is_symlink());
    std::fs::remove_file(out.join("designs.csv")).unwrap();
    symlink("/dev/zero", out.join("designs.csv")).unwrap();
    let o = within_a_minute("--verify of a table linked to /dev/zero", {
        let out = out.clone();
        move || run_unchecked(&grid_study(), &out, &["--verify"])
    });
    refused(&o, "designs.csv", "symbolic link (to /dev/zero)");
}

#[test]
fn partial_as_a_link_to_a_folder_is_refused_and_its_files_kept() {
    let dir = scratch("partial-folder");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let elsewhere = dir.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    // Files at whipple's names in the folder the link points to.
    for f in ["state.json", "designs.csv", "manifest.json"] {
        std::fs::write(elsewhere.join(f), "not whipple's").unwrap();
    }
    symlink(&elsewhere, out.join("partial")).unwrap();
    let o = run_unchecked(&grid_study(), &out, &[]);
    refused(&o, "partial", "symbolic link");
    let o = run_unchecked(&grid_study(), &out, &["--fresh"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for f in ["state.json", "designs.csv", "manifest.json"] {
        assert_eq!(
            std::fs::read_to_string(elsewhere.join(f)).unwrap(),
            "not whipple's"
        );
    }
    assert!(!out.join("partial").exists());
    // A rerun is up to date, not "partial: Not a directory".
    let o = run_unchecked(&grid_study(), &out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn fresh_never_deletes_through_a_linked_best_folder() {
    let dir = scratch("best-link");
    let out = dir.join("out");
    run_study(&grid_study(), &out, &[]);
    let elsewhere = dir.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    std::fs::write(elsewhere.join("1.toml"), "a bike of mine").unwrap();
    std::fs::create_dir_all(out.join("best")).unwrap();
    symlink(&elsewhere, out.join("best/maximize-weave_speed")).unwrap();
    let o = run_unchecked(&grid_study(), &out, &["--fresh"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(elsewhere.join("1.toml")).unwrap(),
        "a bike of mine"
    );
}

#[test]
fn a_fifo_or_a_device_at_manifest_json_is_refused_without_hanging() {
    let dir = scratch("fifo");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let fifo = out.join("manifest.json");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    let o = within_a_minute("run with a FIFO manifest.json", {
        let out = out.clone();
        move || run_unchecked(&grid_study(), &out, &[])
    });
    refused(&o, "manifest.json", "a FIFO");
    let o = within_a_minute("merge with a FIFO manifest.json", {
        let out = out.clone();
        move || whipple().arg("merge").arg(&out).output().unwrap()
    });
    refused(&o, "manifest.json", "a FIFO");
    std::fs::remove_file(&fifo).unwrap();
    symlink("/dev/zero", &fifo).unwrap();
    let o = within_a_minute("run with manifest.json linked to /dev/zero", {
        let out = out.clone();
        move || run_unchecked(&grid_study(), &out, &[])
    });
    refused(&o, "manifest.json", "symbolic link (to /dev/zero)");
    let o = within_a_minute("design from a manifest.json linked to /dev/zero", {
        let out = out.clone();
        move || {
            whipple()
                .args(["design"])
                .arg(&out)
                .arg("0")
                .output()
                .unwrap()
        }
    });
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn a_results_folder_inside_another_runs_partial_folder_is_refused() {
    let dir = scratch("nested");
    let out = dir.join("out");
    interrupted(&out);
    let before = std::fs::read(out.join("partial/state.json")).unwrap();
    let other = benchmark_study(
        &dir,
        "other",
        "[[axis]]\nparam = \"c\"\nvalues = [0.0, 0.1]\n[analysis]\nspeeds = { from = 0.0, to = 10.0 }\n",
    );
    for inner in ["partial", "shards"] {
        let o = run_unchecked(&other, &out.join(inner), &["--fresh"]);
        refused(
            &o,
            "is inside the results folder",
            &format!("its {inner}/ folder"),
        );
    }
    let o = whipple()
        .arg("merge")
        .arg(out.join("partial"))
        .output()
        .unwrap();
    refused(&o, "is inside the results folder", "its partial/ folder");
    assert_eq!(
        std::fs::read(out.join("partial/state.json")).unwrap(),
        before
    );
    // The interrupted run resumes to its own complete tables.
    let o = run_unchecked(&grid_study(), &out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn bytes_changed_in_partial_before_a_resume_are_found_and_computed_again() {
    let dir = scratch("tampered");
    let whole = dir.join("whole");
    run_study(&grid_study(), &whole, &["--quiet"]);
    let out = dir.join("out");
    interrupted(&out);
    // One byte of a kept chunk, changed in place: the length is right, the bytes are not.
    let csv = out.join("partial/designs.csv");
    let mut bytes = std::fs::read(&csv).unwrap();
    let at = bytes.len() - 3;
    bytes[at] = if bytes[at] == b'7' { b'8' } else { b'7' };
    std::fs::write(&csv, &bytes).unwrap();
    let o = run_unchecked(&grid_study(), &out, &[]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{e}");
    assert!(
        e.contains("partial/designs.csv changed since chunk") && e.contains("from the start"),
        "{e}"
    );
    for t in crate::support::TABLES {
        assert!(read(&whole.join(t)) == read(&out.join(t)), "{t} differs");
    }
    let o = run_unchecked(&grid_study(), &out, &["--verify"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}
