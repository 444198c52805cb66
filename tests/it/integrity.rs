//! Nothing lost: complete results are checked against their manifest (each table's length on every
//! rerun, its SHA-256 with `run --verify`), a damaged table is named and nothing is removed; a run
//! whose tables cannot fit the free disk space is refused before it writes anything.

use std::path::{Path, PathBuf};
use std::process::Output;

use sha2::{Digest, Sha256};

use crate::support::{TABLES, grid_study, ok, root, run_unchecked as run, stderr};

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// A complete run of the grid study in a fresh folder.
fn complete() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    ok(run(&grid_study(), &out, &["--quiet"]));
    (dir, out)
}

fn listing(dir: &Path) -> Vec<(String, u64)> {
    let mut v: Vec<(String, u64)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                e.metadata().unwrap().len(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn the_manifest_records_each_tables_length_and_sha256() {
    let (_dir, out) = complete();
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
    // The existing key stays as it was.
    assert_eq!(m["tables"].as_array().unwrap().len(), 6);
    let files = m["table_files"].as_array().unwrap();
    let names: Vec<&str> = files.iter().map(|f| f["path"].as_str().unwrap()).collect();
    assert_eq!(names, TABLES);
    for f in files {
        let bytes = std::fs::read(out.join(f["path"].as_str().unwrap())).unwrap();
        assert_eq!(f["bytes"].as_u64().unwrap(), bytes.len() as u64);
        assert_eq!(f["sha256"].as_str().unwrap(), hex(&bytes), "{f}");
    }
}

#[test]
fn an_intact_run_verifies_ok() {
    let (_dir, out) = complete();
    let v = ok(run(&grid_study(), &out, &["--verify"]));
    let text = stdout(&v);
    for t in TABLES {
        assert!(text.contains(&format!("{t}: ok")), "{text}");
    }
    assert!(!text.contains("damaged"), "{text}");
}

#[test]
fn a_cut_table_is_named_on_the_rerun_and_nothing_is_removed() {
    let (_dir, out) = complete();
    let f = std::fs::OpenOptions::new()
        .write(true)
        .open(out.join("designs.arrow"))
        .unwrap();
    f.set_len(100).unwrap();
    drop(f);
    let before = listing(&out);
    let again = run(&grid_study(), &out, &[]);
    assert_eq!(again.status.code(), Some(2), "{again:?}");
    let e = stderr(&again);
    assert!(e.contains("designs.arrow is damaged"), "{e}");
    assert!(e.contains("100 bytes"), "{e}");
    assert!(e.contains("--fresh"), "{e}");
    assert!(!e.contains("up to date"), "{e}");
    assert_eq!(listing(&out), before);
    // --verify says the same.
    let v = run(&grid_study(), &out, &["--verify"]);
    assert_eq!(v.status.code(), Some(2), "{v:?}");
    assert!(stdout(&v).contains("designs.arrow: damaged"), "{v:?}");
    assert!(stdout(&v).contains("designs.csv: ok"), "{v:?}");
    // --fresh computes them again.
    ok(run(&grid_study(), &out, &["--quiet", "--fresh"]));
    ok(run(&grid_study(), &out, &["--verify"]));
}

#[test]
fn garbage_inside_a_table_of_the_same_length_is_found_by_verify() {
    use std::io::{Seek, SeekFrom, Write};
    let (_dir, out) = complete();
    let path = out.join("designs.arrow");
    let len = std::fs::metadata(&path).unwrap().len();
    assert!(len > 4096 + 1000);
    let mut f = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
    f.seek(SeekFrom::Start(1000)).unwrap();
    f.write_all(&[0x5a; 4096]).unwrap();
    drop(f);
    assert_eq!(std::fs::metadata(&path).unwrap().len(), len);
    // The cheap check of a rerun sees nothing (the lengths are right) ...
    ok(run(&grid_study(), &out, &[]));
    // ... the SHA-256 does.
    let v = run(&grid_study(), &out, &["--verify"]);
    assert_eq!(v.status.code(), Some(2), "{v:?}");
    let text = stdout(&v);
    assert!(
        text.contains("designs.arrow: damaged: its SHA-256"),
        "{text}"
    );
    for t in &TABLES[1..] {
        assert!(text.contains(&format!("{t}: ok")), "{text}");
    }
    assert!(stderr(&v).contains("--fresh"), "{v:?}");
    assert_eq!(std::fs::metadata(&path).unwrap().len(), len);
}

#[test]
fn verify_without_complete_results_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let v = run(&grid_study(), &out, &["--verify"]);
    assert_eq!(v.status.code(), Some(2), "{v:?}");
    assert!(stderr(&v).contains("nothing to verify"), "{v:?}");
    assert!(!out.join("partial").exists());
}

/// A study of three axes of `counts` values with eigenvalues at `speeds` speeds, every format.
fn study_of(dir: &Path, counts: [u64; 3], speeds: u64) -> PathBuf {
    let bike = root().join("bikes/benchmark.toml");
    let text = format!(
        "name = \"huge\"\nbike = {bike:?}\n\
         [[axis]]\nparam = \"c\"\nlinspace = {{ from = 0.0, to = 0.2, count = {} }}\n\
         [[axis]]\nparam = \"lam_deg\"\nlinspace = {{ from = 0.0, to = 40.0, count = {} }}\n\
         [[axis]]\nparam = \"mH\"\nlinspace = {{ from = 1.0, to = 10.0, count = {} }}\n\
         [analysis]\nspeeds = {{ from = 0.0, to = 10.0 }}\neigenvalues = {{ count = {} }}\n\
         [output]\nformats = [\"arrow\", \"csv\", \"parquet\"]\n",
        counts[0], counts[1], counts[2], speeds
    );
    let path = dir.join("huge.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_run_that_cannot_fit_the_disk_is_refused_before_it_writes() {
    let dir = tempfile::tempdir().unwrap();
    let study = study_of(dir.path(), [1000, 1000, 1000], 100);
    let out = dir.path().join("out");
    let r = run(&study, &out, &["--max-designs", "1000000000"]);
    assert_eq!(r.status.code(), Some(2), "{r:?}");
    let e = stderr(&r);
    assert!(e.contains("the run needs about"), "{e}");
    // 10^9 designs, 4 · 10^11 eigenvalue rows: tens of terabytes.
    assert!(e.contains(" TB (") || e.contains(" PB ("), "{e}");
    assert!(e.contains("free"), "{e}");
    assert!(e.contains("--no-space-check"), "{e}");
    assert!(!out.exists(), "the refused run wrote {}", out.display());
}

#[test]
fn no_space_check_is_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let study = study_of(dir.path(), [2, 2, 2], 2);
    let out = dir.path().join("out");
    ok(run(&study, &out, &["--quiet", "--no-space-check"]));
    assert!(out.join("manifest.json").exists());
}

#[test]
fn the_estimate_of_all_tables_covers_the_eigenvalue_tables() {
    use whipple::study::{Limits, Study};
    let dir = tempfile::tempdir().unwrap();
    let study = Study::load(study_of(dir.path(), [8, 8, 8], 4), Limits::default()).unwrap();
    let sizes = whipple::run::expected_table_sizes(&study);
    let names: Vec<&str> = sizes.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, TABLES);
    // Arrow closely: within a factor of two of what a run writes.
    let out = dir.path().join("out");
    ok(run(&dir.path().join("huge.toml"), &out, &["--quiet"]));
    for (name, estimate) in &sizes {
        if name.ends_with(".arrow") {
            let real = std::fs::metadata(out.join(name)).unwrap().len();
            assert!(
                *estimate <= 2 * real && real <= 2 * *estimate,
                "{name}: estimate {estimate}, written {real}"
            );
        }
    }
}
