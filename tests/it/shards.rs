//! Beyond one machine: the dataset layout (parts written once and renamed into place), shards
//! (`--shard K/N`, `--shard auto`) merged by `whipple merge` byte-identical to one machine, shards
//! killed and rerun, missing, duplicated or foreign shards named, pilots (`--limit`), the progress
//! log's JSON lines and the manifest's sessions.

use std::path::{Path, PathBuf};

use crate::support::{
    benchmark_study, csv_maps, ok, read, run_study, run_unchecked, stderr, whipple,
};

/// The grid of `tests/data/studies/grid.toml` (36 designs, 12 invalid, chunks of 5, an eigenvalue
/// table, every format), in parts of 2 chunks (4 parts), `extra` added to `[output]`.
fn grid(dir: &Path, name: &str, extra: &str) -> PathBuf {
    benchmark_study(
        dir,
        name,
        &format!(
            r#"
[[axis]]
param = "c"
linspace = {{ from = -0.02, to = 0.1, count = 4 }}

[[axis]]
param = "lam_deg"
values = [0.0, 18.0, 30.0]

[[axis]]
param = "mH"
range = {{ from = -1.0, to = 5.0, step = 3.0 }}

[analysis]
speeds = {{ from = 0.0, to = 10.0 }}
margins = true
double_roots = true
eigenvalues = {{ count = 2 }}

[output]
formats = ["arrow", "csv", "parquet"]
part_designs = 10
{extra}

[run]
chunk = 5
"#
        ),
    )
}

const TABLES: [&str; 6] = crate::support::TABLES;

/// Every file under `dir/designs` and `dir/eigenvalues` (the parts), relative, with its bytes.
fn parts(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for t in ["designs", "eigenvalues"] {
        let Ok(entries) = std::fs::read_dir(dir.join(t)) else {
            continue;
        };
        for e in entries {
            let e = e.unwrap();
            out.push((
                format!("{t}/{}", e.file_name().to_string_lossy()),
                read(&e.path()),
            ));
        }
    }
    out.sort();
    out
}

fn merge(out: &Path, dirs: &[&Path]) -> std::process::Output {
    whipple().arg("merge").arg(out).args(dirs).output().unwrap()
}

fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&read(&dir.join("manifest.json"))).unwrap()
}

#[test]
fn shards_in_one_folder_or_many_merge_to_the_tables_of_one_machine() {
    let dir = tempfile::tempdir().unwrap();
    let study = grid(dir.path(), "g", "");
    let one = dir.path().join("one");
    run_study(&study, &one, &["--quiet"]);
    for n in [1u64, 2, 3, 7] {
        // One shared folder.
        let shared = dir.path().join(format!("shared{n}"));
        for k in 0..n {
            run_study(
                &study,
                &shared,
                &["--quiet", "--shard", &format!("{k}/{n}")],
            );
        }
        ok(merge(&shared, &[&shared]));
        // Again: up to date, though the shards inside are gone into the single tables.
        assert!(stderr(&ok(merge(&shared, &[]))).contains("up to date"));
        // Separate folders, merged into a new one.
        let folders: Vec<PathBuf> = (0..n)
            .map(|k| {
                let d = dir.path().join(format!("sep{n}-{k}"));
                run_study(&study, &d, &["--quiet", "--shard", &format!("{k}/{n}")]);
                d
            })
            .collect();
        let merged = dir.path().join(format!("merged{n}"));
        let refs: Vec<&Path> = folders.iter().map(PathBuf::as_path).collect();
        ok(merge(&merged, &refs));
        for out in [&shared, &merged] {
            for t in TABLES {
                assert!(read(&one.join(t)) == read(&out.join(t)), "{n} shards: {t}");
            }
            let (a, b) = (manifest(&one), manifest(out));
            for key in [
                "designs",
                "status",
                "eigenvalue_rows",
                "tables",
                "table_files",
                "layout",
            ] {
                assert_eq!(a[key], b[key], "{n} shards: {key}");
            }
            assert_eq!(b["shards"].as_array().unwrap().len() as u64, n);
            // A shared folder keeps only the single tables, as one machine's.
            assert!(!out.join("designs").exists() && !out.join("shards").exists());
            // The merged folder is complete results: a rerun is up to date, --verify passes.
            let again = run_study(&study, out, &[]);
            assert!(stderr(&again).contains("up to date"), "{}", stderr(&again));
            ok(whipple()
                .args(["run", "--verify", "--out"])
                .arg(out)
                .arg(&study)
                .output()
                .unwrap());
        }
        // The shards' own folders are left as they were.
        assert!(
            folders[0]
                .join(format!("shards/shard-0-of-{n}.json"))
                .exists()
        );
    }
}

#[test]
fn the_dataset_layout_writes_parts_that_shards_write_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let study = grid(dir.path(), "d", "layout = \"dataset\"");
    let one = dir.path().join("one");
    let o = run_study(&study, &one, &[]);
    assert!(
        stderr(&o).contains("complete: 36 designs"),
        "{}",
        stderr(&o)
    );
    let whole = parts(&one);
    // 4 parts (first chunks 0, 2, 4, 6) × 2 tables × 3 formats, nothing else.
    assert_eq!(whole.len(), 24);
    assert!(
        whole
            .iter()
            .any(|(p, _)| p == "designs/part-00000006.parquet")
    );
    let m = manifest(&one);
    assert_eq!(m["layout"], "dataset");
    assert_eq!(m["part_chunks"], 2);
    assert_eq!(m["tables"].as_array().unwrap().len(), 24);
    assert!(!one.join("partial").exists());
    // The parts read back as the rows of a `files` run, in index order.
    let files = dir.path().join("files");
    run_study(&grid(dir.path(), "f", ""), &files, &["--quiet"]);
    let mut rows = Vec::new();
    for first in [0, 2, 4, 6] {
        rows.extend(csv_maps(&one.join(format!("designs/part-{first:08}.csv"))));
    }
    assert_eq!(rows, csv_maps(&files.join("designs.csv")));
    // Three shards in separate folders, merged into a fourth: the same parts.
    let folders: Vec<PathBuf> = (0..3)
        .map(|k| {
            let d = dir.path().join(format!("s{k}"));
            run_study(&study, &d, &["--quiet", "--shard", &format!("{k}/3")]);
            d
        })
        .collect();
    let merged = dir.path().join("merged");
    let refs: Vec<&Path> = folders.iter().map(PathBuf::as_path).collect();
    ok(merge(&merged, &refs));
    assert_eq!(parts(&merged), whole);
    assert_eq!(manifest(&merged)["table_files"], m["table_files"]);
    // Merging again is up to date.
    assert!(stderr(&ok(merge(&merged, &refs))).contains("up to date"));
    // A dataset has no single table to draw from: said so, exit status 2.
    let plot = whipple()
        .args(["plot", "study"])
        .arg(&one)
        .output()
        .unwrap();
    assert_eq!(plot.status.code(), Some(2));
    assert!(
        stderr(&plot).contains("dataset layout"),
        "{}",
        stderr(&plot)
    );
}

#[test]
fn merge_names_missing_duplicated_and_foreign_shards() {
    let dir = tempfile::tempdir().unwrap();
    let study = grid(dir.path(), "g", "");
    let shard = |k: u64, n: u64| {
        let d = dir.path().join(format!("s{k}of{n}"));
        run_study(&study, &d, &["--quiet", "--shard", &format!("{k}/{n}")]);
        d
    };
    let (a, b, c) = (shard(0, 3), shard(1, 3), shard(2, 3));
    let missing = merge(&dir.path().join("m1"), &[&a, &c]);
    assert_eq!(missing.status.code(), Some(2));
    let e = stderr(&missing);
    assert!(
        e.contains("1 of 4 parts are missing")
            && e.contains("shard 1/3")
            && e.contains("--shard 1/3"),
        "{e}"
    );
    // A copy of a shard's folder given too.
    let copy = dir.path().join("copy");
    std::fs::create_dir_all(copy.join("shards")).unwrap();
    for sub in ["shards", "designs", "eigenvalues"] {
        std::fs::create_dir_all(copy.join(sub)).unwrap();
        for f in std::fs::read_dir(b.join(sub)).unwrap() {
            let f = f.unwrap();
            std::fs::copy(f.path(), copy.join(sub).join(f.file_name())).unwrap();
        }
    }
    let twice = merge(&dir.path().join("m2"), &[&a, &b, &c, &copy]);
    assert_eq!(twice.status.code(), Some(2));
    let e = stderr(&twice);
    assert!(
        e.contains("given more than once") && e.contains("shard-1-of-3.json"),
        "{e}"
    );
    // A shard of another study.
    let other = benchmark_study(
        dir.path(),
        "other",
        &std::fs::read_to_string(&study)
            .unwrap()
            .split_once('\n')
            .unwrap()
            .1
            .split_once('\n')
            .unwrap()
            .1
            .replace("count = 4", "count = 5"),
    );
    let foreign = dir.path().join("foreign");
    run_study(&other, &foreign, &["--quiet", "--shard", "1/3"]);
    let mixed = merge(&dir.path().join("m3"), &[&a, &foreign, &c]);
    assert_eq!(mixed.status.code(), Some(2));
    assert!(
        stderr(&mixed).contains("is a shard of another run"),
        "{}",
        stderr(&mixed)
    );
    // Nor may a shard of another study write into a folder that holds this one's.
    let into = run_unchecked(&other, &a, &["--shard", "1/3"]);
    assert_eq!(into.status.code(), Some(2));
    assert!(
        stderr(&into).contains("choose another folder"),
        "{}",
        stderr(&into)
    );
    // A folder without shards, and an unfinished shard.
    let none = merge(&dir.path().join("m4"), &[dir.path()]);
    assert_eq!(none.status.code(), Some(2));
    assert!(
        stderr(&none).contains("no finished shard"),
        "{}",
        stderr(&none)
    );
    // Nothing was written by the refused merges.
    for m in ["m1", "m2", "m3", "m4"] {
        assert!(!dir.path().join(m).join("manifest.json").exists(), "{m}");
    }
    // A part changed in place (same length): named by its SHA-256, nothing written.
    let part = copy.join("designs/part-00000002.csv");
    let mut bytes = read(&part);
    let last = bytes.len() - 2;
    bytes[last] = if bytes[last] == b'1' { b'2' } else { b'1' };
    std::fs::write(&part, bytes).unwrap();
    let changed = merge(&dir.path().join("m6"), &[&a, &copy, &c]);
    assert_eq!(changed.status.code(), Some(2));
    let e = stderr(&changed);
    assert!(
        e.contains("part-00000002.csv") && e.contains("SHA-256"),
        "{e}"
    );
    assert!(!dir.path().join("m6/manifest.json").exists());
    // OUT a file; a folder that is not there (and OUT is not made).
    let file = dir.path().join("file");
    std::fs::write(&file, "x").unwrap();
    let o = merge(&file, &[&a, &b, &c]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("must be a folder"), "{}", stderr(&o));
    let o = merge(&dir.path().join("m7"), &[&a, &dir.path().join("nosuch")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nosuch") && !dir.path().join("m7").exists());
    // A shard killed in its run: named as unfinished where it is.
    let killed = dir.path().join("killed");
    let k = whipple()
        .args(["run", "--quiet", "--shard", "1/3", "--out"])
        .arg(&killed)
        .arg(&study)
        .env("WHIPPLE_TEST_ABORT_AT_STEP", "5")
        .output()
        .unwrap();
    assert_eq!(k.status.code(), None);
    let run_a = |d: &Path| run_study(&study, d, &["--quiet", "--shard", "0/3"]);
    run_a(&killed);
    let o = merge(&dir.path().join("m8"), &[&killed, &c]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("unfinished") && stderr(&o).contains("shard-1-of-3"),
        "{}",
        stderr(&o)
    );
    // With every shard, the merge goes through.
    ok(merge(&dir.path().join("m5"), &[&a, &b, &c]));
}

#[test]
fn a_shard_killed_at_any_write_step_reruns_to_the_same_parts() {
    let dir = tempfile::tempdir().unwrap();
    let study = grid(dir.path(), "g", "");
    let whole = dir.path().join("whole");
    run_study(&study, &whole, &["--quiet", "--shard", "1/2"]);
    let want = parts(&whole);
    let mut kills = 0;
    for k in 1.. {
        let out = dir.path().join(format!("k{k}"));
        let first = whipple()
            .current_dir(dir.path())
            .args(["run", "--quiet", "--shard", "1/2", "--out"])
            .arg(&out)
            .arg(&study)
            .env("WHIPPLE_TEST_ABORT_AT_STEP", k.to_string())
            .output()
            .unwrap();
        if first.status.success() {
            break;
        }
        assert_eq!(first.status.code(), None, "step {k}: not aborted");
        kills += 1;
        let logged = std::fs::read_to_string(out.join("partial/shard-1-of-2/progress.log"))
            .is_ok_and(|t| t.contains('\n'))
            && !out.join("shards/shard-1-of-2.json").exists();
        run_study(&study, &out, &["--quiet", "--shard", "1/2"]);
        assert_eq!(parts(&out), want, "step {k}");
        // Its own bookkeeping is gone; `partial/` itself, shared by shards, may stay (empty).
        assert!(
            !out.join("partial/shard-1-of-2").exists(),
            "step {k}: partial/ left"
        );
        assert!(
            std::fs::read_dir(out.join("partial")).map_or(true, |mut d| d.next().is_none()),
            "step {k}"
        );
        let m: serde_json::Value =
            serde_json::from_slice(&read(&out.join("shards/shard-1-of-2.json"))).unwrap();
        assert_eq!(
            m["table_files"],
            serde_json::from_slice::<serde_json::Value>(&read(
                &whole.join("shards/shard-1-of-2.json")
            ))
            .unwrap()["table_files"]
        );
        assert_eq!(m["sessions"], if logged { 2 } else { 1 }, "step {k}");
    }
    // partial/, state.json, the log; per part (2): opening, 2 chunks, 2 footers, the rename, its
    // line; the shard's manifest, partial/ removed.
    assert_eq!(kills, 19);
}

#[test]
fn a_dataset_run_resumes_with_its_finished_parts_and_no_copy() {
    let dir = tempfile::tempdir().unwrap();
    let study = grid(dir.path(), "d", "layout = \"dataset\"");
    let whole = dir.path().join("whole");
    run_study(&study, &whole, &["--quiet"]);
    // Killed in its third part: steps 1–3 are partial/, state.json and the log; each part opens
    // its files, writes 2 chunks and 2 footers, is renamed and logged (7 steps); step 19 is the
    // third part's first chunk.
    let out = dir.path().join("out");
    let killed = whipple()
        .args(["run", "--quiet", "--out"])
        .arg(&out)
        .arg(&study)
        .env("WHIPPLE_TEST_ABORT_AT_STEP", "19")
        .output()
        .unwrap();
    assert_eq!(killed.status.code(), None);
    // Two parts are final, the third is a temporary file only; nothing else holds the rows.
    let done: Vec<String> = parts(&out).into_iter().map(|(p, _)| p).collect();
    assert!(
        done.contains(&"designs/part-00000002.parquet".to_string()),
        "{done:?}"
    );
    assert!(done.iter().any(|p| p.ends_with(".run.tmp")), "{done:?}");
    let partial: Vec<String> = std::fs::read_dir(out.join("partial"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        partial
            .iter()
            .all(|f| f == "state.json" || f == "progress.log"),
        "{partial:?}"
    );
    let again = run_study(&study, &out, &[]);
    assert!(
        stderr(&again).contains("resuming: 4 of 8 chunks"),
        "{}",
        stderr(&again)
    );
    assert_eq!(parts(&out), parts(&whole));
    let m = manifest(&out);
    assert_eq!(m["resumed_chunks"], 4);
    assert_eq!(m["sessions"], 2);
    assert!(m["cpu_seconds"].as_f64().unwrap() > 0.0);
}

#[test]
fn shard_auto_reads_the_scheduler_and_the_threads_follow_slurm() {
    let dir = tempfile::tempdir().unwrap();
    let study = grid(dir.path(), "g", "");
    let out = dir.path().join("out");
    for id in ["4", "5"] {
        let o = whipple()
            .args(["run", "--quiet", "--shard", "auto", "--out"])
            .arg(&out)
            .arg(&study)
            .env("SLURM_ARRAY_TASK_ID", id)
            .env("SLURM_ARRAY_TASK_MIN", "4")
            .env("SLURM_ARRAY_TASK_MAX", "5")
            .env("SLURM_ARRAY_TASK_COUNT", "2")
            .env("SLURM_CPUS_PER_TASK", "1")
            .output()
            .unwrap();
        ok(o);
    }
    let m: serde_json::Value =
        serde_json::from_slice(&read(&out.join("shards/shard-1-of-2.json"))).unwrap();
    assert_eq!(m["threads"], 1);
    assert_eq!(m["shard"]["parts"], serde_json::json!([1, 3]));
    assert!(m["command"].as_array().unwrap().iter().any(|a| a == "auto"));
    // Kubernetes: the index with the count.
    let k8s = dir.path().join("k8s");
    ok(whipple()
        .args([
            "run",
            "--quiet",
            "--shard",
            "auto",
            "--shard-count",
            "2",
            "--out",
        ])
        .arg(&k8s)
        .arg(&study)
        .env("JOB_COMPLETION_INDEX", "0")
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap());
    assert!(k8s.join("shards/shard-0-of-2.json").exists());
    // Bad shards are errors that say the rule, exit status 2.
    for args in [
        vec!["--shard", "2/2"],
        vec!["--shard", "auto"],
        vec!["--shard", "a/b"],
    ] {
        let o = whipple()
            .arg("run")
            .args(&args)
            .arg(&study)
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env_remove("JOB_COMPLETION_INDEX")
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains("--shard"), "{}", stderr(&o));
    }
}

#[test]
fn a_pilot_computes_evenly_spread_designs_of_the_study() {
    let dir = tempfile::tempdir().unwrap();
    let study = grid(dir.path(), "g", "");
    let full = dir.path().join("full");
    run_study(&study, &full, &["--quiet"]);
    let pilot = dir.path().join("pilot");
    let o = run_study(&study, &pilot, &["--limit", "7"]);
    assert!(
        stderr(&o).contains("pilot of 7 of the study's 36 designs"),
        "{}",
        stderr(&o)
    );
    let all = csv_maps(&full.join("designs.csv"));
    let rows = csv_maps(&pilot.join("designs.csv"));
    assert_eq!(rows.len(), 7);
    for (j, r) in rows.iter().enumerate() {
        let index = j * 36 / 7;
        assert_eq!(r["design"], index.to_string());
        assert_eq!(r, &all[index], "row {j}");
    }
    let m = manifest(&pilot);
    assert_eq!(m["pilot"], serde_json::json!({"designs": 7, "of": 36}));
    // A pilot's design exports as the study's design of that index.
    let d = ok(whipple()
        .args(["design"])
        .arg(&pilot)
        .arg("30")
        .output()
        .unwrap());
    let e = ok(whipple()
        .args(["design"])
        .arg(&full)
        .arg("30")
        .output()
        .unwrap());
    assert_eq!(d.stdout, e.stdout);
    // The default folder is the study's name with the pilot's size.
    let o = ok(whipple()
        .current_dir(dir.path())
        .args(["run", "--quiet", "--limit", "3"])
        .arg(&study)
        .output()
        .unwrap());
    drop(o);
    assert!(dir.path().join("results/g-pilot-3/manifest.json").exists());
}

#[test]
fn the_progress_log_is_one_json_object_per_line() {
    let dir = tempfile::tempdir().unwrap();
    let study = grid(dir.path(), "g", "");
    let out = dir.path().join("out");
    let killed = whipple()
        .args(["run", "--quiet", "--out"])
        .arg(&out)
        .arg(&study)
        .env("WHIPPLE_TEST_ABORT_AT_STEP", "10")
        .output()
        .unwrap();
    assert_eq!(killed.status.code(), None);
    let log = std::fs::read_to_string(out.join("partial/progress.log")).unwrap();
    assert!(!log.is_empty());
    for (c, line) in log.lines().enumerate() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        assert_eq!(v["chunk"], c);
        for key in [
            "designs_arrow_bytes",
            "designs_csv_bytes",
            "eigenvalues_arrow_bytes",
            "eigenvalues_csv_bytes",
            "eigenvalue_rows",
            "session",
            "wall_seconds",
            "cpu_seconds",
        ] {
            assert!(v[key].is_number(), "{key}: {line}");
        }
        assert!(v["status"]["ok"].is_number(), "{line}");
    }
}

#[test]
fn the_layout_follows_the_design_count_and_refuses_what_it_cannot_hold() {
    use whipple::output::Layout;
    use whipple::study::{Limits, Study};
    let dir = tempfile::tempdir().unwrap();
    let big = benchmark_study(
        dir.path(),
        "big",
        "[[axis]]\nparam = \"c\"\nlinspace = { from = 0.0, to = 0.1, count = 10001 }\n\n\
         [[axis]]\nparam = \"w\"\nlinspace = { from = 0.9, to = 1.1, count = 10000 }\n",
    );
    let s = Study::load(
        &big,
        Limits {
            max_designs: u64::MAX,
        },
    )
    .unwrap();
    assert_eq!(s.layout, Layout::Dataset);
    assert_eq!(s.part_chunks, 128);
    let small = grid(dir.path(), "g", "");
    assert_eq!(
        Study::load(&small, Limits::default()).unwrap().layout,
        Layout::Files
    );
    let plot = grid(
        dir.path(),
        "p",
        "layout = \"dataset\"\n\n[[plot]]\nkind = \"map\"\nx = \"c\"\ny = \"lam_deg\"\nz = \"weave_speed\"\nat = { mH = 2.0 }",
    );
    let e = Study::load(&plot, Limits::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("output.layout") && e.contains("[[plot]]"), "{e}");
    for bad in ["layout = \"folders\"", "part_designs = 0"] {
        let s = grid(dir.path(), "b", bad).with_extension("toml");
        let text = std::fs::read_to_string(&s)
            .unwrap()
            .replace("part_designs = 10\n", "");
        std::fs::write(&s, text).unwrap();
        let e = Study::load(&s, Limits::default()).unwrap_err().to_string();
        assert!(e.contains("output."), "{bad}: {e}");
    }
}

#[test]
fn the_space_check_of_a_shard_counts_only_its_parts() {
    let dir = tempfile::tempdir().unwrap();
    // 10^8 designs with an eigenvalue table of 1 000 speeds: petabytes in all, more than any disk.
    let study = benchmark_study(
        dir.path(),
        "huge",
        "[[axis]]\nparam = \"c\"\nlinspace = { from = 0.0, to = 0.1, count = 10000 }\n\n\
         [[axis]]\nparam = \"w\"\nlinspace = { from = 0.9, to = 1.1, count = 10000 }\n\n\
         [analysis]\nspeeds = { from = 0.0, to = 10.0 }\neigenvalues = { count = 1000 }\n\n\
         [output]\nformats = [\"parquet\"]\nlayout = \"dataset\"\n",
    );
    let whole = run_unchecked(&study, &dir.path().join("whole"), &["--quiet"]);
    assert_eq!(whole.status.code(), Some(2));
    assert!(
        stderr(&whole).contains("the run needs about"),
        "{}",
        stderr(&whole)
    );
    // A shard beyond the parts has none: nothing to write, so it runs (and says why it is empty).
    let out = dir.path().join("shard");
    let empty = run_study(&study, &out, &["--shard", "99999999/100000000"]);
    assert!(stderr(&empty).contains("have none"), "{}", stderr(&empty));
    let m: serde_json::Value =
        serde_json::from_slice(&read(&out.join("shards/shard-99999999-of-100000000.json")))
            .unwrap();
    assert_eq!(m["designs"], 0);
}

#[test]
fn a_shard_never_removes_a_folder_another_shard_may_be_writing_into() {
    // Shard 0 has made `designs/` and is about to open its first part there when shard 1 starts in
    // the same folder: shard 1's start (here stopped right after it, at its first write step past
    // preparing) must leave the empty folder alone, or shard 0's part cannot be created.
    let dir = tempfile::tempdir().unwrap();
    let study = grid(dir.path(), "g", "");
    let out = dir.path().join("shared");
    for d in ["designs", "eigenvalues", "shards", "partial/shard-0-of-2"] {
        std::fs::create_dir_all(out.join(d)).unwrap();
    }
    let o = whipple()
        .args(["run", "--quiet", "--shard", "1/2", "--out"])
        .arg(&out)
        .arg(&study)
        .env("WHIPPLE_TEST_ABORT_AT_STEP", "3")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), None);
    for d in ["designs", "eigenvalues", "shards", "partial/shard-0-of-2"] {
        assert!(out.join(d).is_dir(), "{d} was removed");
    }
    // And a fresh shard 1 does not remove them either.
    run_study(&study, &out, &["--quiet", "--shard", "1/2", "--fresh"]);
    assert!(out.join("partial/shard-0-of-2").is_dir());
}
