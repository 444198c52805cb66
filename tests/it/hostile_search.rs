//! A hostile pass over samples, constraints and searches: a results folder with a `best/` folder
//! that whipple did not write, an objective on a derived quantity that the table does not hold or
//! that excluded designs have, and a search with no design to start from.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::support::{ok, root, whipple};

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("whipple-hsearch-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn study_file(dir: &Path, name: &str, body: &str) -> PathBuf {
    let bike = root().join("bikes/benchmark.toml");
    let path = dir.join(format!("{name}.toml"));
    let text = format!("name = \"{name}\"\nbike = \"{}\"\n{body}", bike.display());
    std::fs::write(&path, text).unwrap();
    path
}

fn run(study: &Path, out: &Path, args: &[&str]) -> Output {
    whipple()
        .arg("run")
        .arg(study)
        .arg("--out")
        .arg(out)
        .args(args)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const SEARCH: &str = "[[axis]]\nparam = \"c\"\nlinspace = { from = 0.02, to = 0.12, count = 5 }\n\
    [search]\nobjective = \"maximize stable_width\"\nstarts = 2\nbudget = 40\n";

/// A `best/` folder of the user's in a results folder: before, the run computed everything and then
/// failed at its very end, on every rerun, with a message about disk space. Now it is refused
/// before anything is computed, the user's files are left, and `--fresh` does not delete a `.toml`
/// file that whipple did not write.
#[test]
fn a_best_folder_that_whipple_did_not_write_is_refused_before_the_run_and_kept() {
    let dir = scratch("stray-best");
    let study = study_file(&dir, "stray", SEARCH);
    let out = dir.join("out");
    std::fs::create_dir_all(out.join("best")).unwrap();
    std::fs::write(out.join("best/notes.txt"), "mine").unwrap();
    std::fs::write(out.join("best/mine.toml"), "x = 1").unwrap();
    for args in [&[][..], &["--fresh"][..]] {
        let o = run(&study, &out, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("best/"), "{e}");
        assert!(e.contains("notes.txt") && e.contains("mine.toml"), "{e}");
        assert!(!e.contains("disk"), "{e}");
        assert!(!out.join("partial").exists(), "{args:?}: computed before refusing");
        assert_eq!(std::fs::read(out.join("best/notes.txt")).unwrap(), b"mine");
        assert_eq!(std::fs::read(out.join("best/mine.toml")).unwrap(), b"x = 1");
    }
    // Moved away, the run completes; `--fresh` then removes whipple's best designs only.
    std::fs::remove_dir_all(out.join("best")).unwrap();
    ok(run(&study, &out, &[]));
    assert!(out.join("best/1.toml").exists());
    std::fs::write(out.join("best/mine.toml"), "x = 1").unwrap();
    let o = run(&study, &out, &["--fresh"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("mine.toml"), "{}", stderr(&o));
    assert!(!out.join("best/1.toml").exists());
    assert_eq!(std::fs::read(out.join("best/mine.toml")).unwrap(), b"x = 1");
}
