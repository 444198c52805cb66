//! Studies through the binary: `whipple check` and `whipple run`, their tables, determinism over
//! thread counts, and resuming a run killed with SIGKILL.

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

use crate::support::{TABLES, ok, read, root, run_study as run, whipple};
use arrow_array::{Array, Float64Array, RecordBatch, StringArray, UInt64Array};
use whipple::bike::Bike;

/// A study of `tests/data/studies/`.
fn data(name: &str) -> PathBuf {
    root().join("tests/data/studies").join(name)
}

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn csv_rows(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(str::to_string).collect())
        .collect();
    (header, rows)
}

fn arrow(path: &Path) -> Vec<RecordBatch> {
    whipple::output::ipc::read_file(path).unwrap()
}

fn column<'a, T: 'static>(b: &'a RecordBatch, name: &str) -> &'a T {
    b.column_by_name(name)
        .unwrap_or_else(|| panic!("no column {name}"))
        .as_any()
        .downcast_ref::<T>()
        .unwrap()
}

fn manifest(out: &Path) -> serde_json::Value {
    serde_json::from_slice(&read(&out.join("manifest.json"))).unwrap()
}

#[test]
fn the_row_count_is_the_product_of_the_axis_lengths() {
    let dir = tmp();
    let out = dir.path().join("grid");
    run(&data("grid.toml"), &out, &["--quiet"]);
    let (header, rows) = csv_rows(&out.join("designs.csv"));
    assert_eq!(rows.len(), 4 * 3 * 3);
    assert_eq!(
        header[..6],
        ["design", "c", "lam_deg", "mH", "status", "reason"]
    );
    assert!(header.contains(&"max_stability".to_string()));
    // Dense indices in order, last axis fastest.
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[0], i.to_string());
    }
    assert_eq!(rows[1][3], "2.0");
    assert_eq!(rows[3][2], "18.0");
    assert_eq!(rows[35][1], "0.1");
    let batches = arrow(&out.join("designs.arrow"));
    let n: usize = batches.iter().map(RecordBatch::num_rows).sum();
    assert_eq!(n, 36);
    // 8 chunks of 5 designs in blocks of 1: one Arrow batch per block.
    assert_eq!(batches.len(), 36);
    let schema = batches[0].schema();
    assert_eq!(
        schema.field_with_name("weave_speed").unwrap().metadata()["unit"],
        "m/s"
    );
    assert_eq!(
        schema.field_with_name("lam_deg").unwrap().metadata()["unit"],
        "deg"
    );
    let study_text = std::fs::read_to_string(data("grid.toml")).unwrap();
    assert_eq!(schema.metadata()["whipple.study"], study_text);
    assert_eq!(
        schema.metadata()["whipple.version"],
        env!("CARGO_PKG_VERSION")
    );
    assert_eq!(schema.metadata().len(), 2);
    // Parquet holds the same rows.
    let file = std::fs::File::open(out.join("designs.parquet")).unwrap();
    let reader = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)
        .unwrap()
        .build()
        .unwrap();
    let pq: Vec<RecordBatch> = reader.map(Result::unwrap).collect();
    assert_eq!(pq.iter().map(RecordBatch::num_rows).sum::<usize>(), 36);
    // Eigenvalues: 4 rows per speed (2) per valid design (24).
    let (eh, erows) = csv_rows(&out.join("eigenvalues.csv"));
    assert_eq!(eh, ["design", "speed", "mode", "re", "im"]);
    assert_eq!(erows.len(), 24 * 2 * 4);
    let m = manifest(&out);
    assert_eq!(m["designs"], 36);
    assert_eq!(m["status"]["ok"], 24);
    assert_eq!(m["status"]["invalid"], 12);
    assert_eq!(m["status"]["failed"], 0);
    assert_eq!(m["eigenvalue_rows"], 192);
    assert_eq!(m["chunks"], 8);
    assert_eq!(m["tables"].as_array().unwrap().len(), 6);
    assert!(m["study"]["sha256"].as_str().unwrap().len() == 64);
    assert!(!out.join("partial").exists());
}

#[test]
fn an_invalid_design_is_a_row_and_the_run_succeeds() {
    let dir = tmp();
    let out = dir.path().join("grid");
    run(&data("grid.toml"), &out, &["--quiet"]);
    let (_, rows) = csv_rows(&out.join("designs.csv"));
    // Design 0 has mH = -1.
    assert_eq!(rows[0][3], "-1.0");
    assert_eq!(rows[0][4], "invalid");
    assert_eq!(rows[0][5], "parameter `mH` = -1: masses must be >= 0");
    assert!(rows[0][6..].iter().all(String::is_empty), "{:?}", rows[0]);
    assert_eq!(rows[1][4], "ok");
    assert_eq!(rows[1][5], "");
    let b = &arrow(&out.join("designs.arrow"))[0];
    assert!(column::<StringArray>(b, "reason").is_valid(0));
    assert!(column::<Float64Array>(b, "stable_width").is_null(0));
}

/// The weave and capsize speeds of `whipple analyze --format json` on a bike file, parsed from the
/// JSON text exactly (serde_json's own float parsing may be an ulp off).
fn analyze(bike: &Path) -> (Option<f64>, Option<f64>) {
    let out = ok(whipple()
        .arg("analyze")
        .arg(bike)
        .args(["--format", "json"])
        .output()
        .unwrap());
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    let field = |key: &str| {
        let at = text.find(&format!("\"{key}\":")).unwrap() + key.len() + 3;
        let rest = text[at..].trim_start();
        let end = rest.find([',', '\n', '}']).unwrap();
        let v = rest[..end].trim();
        (v != "null").then(|| v.parse::<f64>().unwrap())
    };
    (field("weave_speed"), field("capsize_speed"))
}

fn opt(s: &str) -> Option<f64> {
    (!s.is_empty()).then(|| s.parse().unwrap())
}

#[track_caller]
fn check_rows_match_analyze(study: &str, base: &str, rows_to_check: &[usize]) {
    let dir = tmp();
    let out = dir.path().join("out");
    run(&data(study), &out, &["--quiet"]);
    let (header, rows) = csv_rows(&out.join("designs.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let status = col("status");
    let mut found_weave = false;
    for &i in rows_to_check {
        let row = &rows[i];
        assert_eq!(row[status], "ok", "{row:?}");
        // The same design as a bike file.
        let mut bike = Bike::load(root().join("bikes").join(base)).unwrap();
        if study == "jbike6.toml" {
            bike.set_param("g", 9.81).unwrap();
        }
        for (name, value) in header[1..status].iter().zip(&row[1..status]) {
            bike.set_param(name, value.parse().unwrap()).unwrap();
        }
        let path = dir.path().join(format!("design-{i}.toml"));
        bike.save(&path).unwrap();
        let (weave, capsize) = analyze(&path);
        let (w, c) = (
            opt(&row[col("weave_speed")]),
            opt(&row[col("capsize_speed")]),
        );
        assert_eq!(
            (w.map(f64::to_bits), c.map(f64::to_bits)),
            (weave.map(f64::to_bits), capsize.map(f64::to_bits)),
            "design {i}: table {w:?} {c:?}, analyze {weave:?} {capsize:?}"
        );
        found_weave |= w.is_some() && c.is_some();
    }
    assert!(found_weave, "no checked design has both speeds");
}

#[test]
fn a_grid_row_has_the_speeds_of_analyze_on_the_same_design_benchmark() {
    // Designs 26 (c = 0.06, lam = 30 deg, mH = 5), 34 (c = 0.1, lam = 30 deg, mH = 2) and 35.
    check_rows_match_analyze("grid.toml", "benchmark.toml", &[26, 34, 35]);
}

#[test]
fn a_grid_row_has_the_speeds_of_analyze_on_the_same_design_jbike6() {
    // Front bodies in (u, v) move with the head angle: converting after setting keeps that.
    check_rows_match_analyze("jbike6.toml", "schwinn-crown.toml", &[4, 5, 13, 14, 17]);
}

#[test]
fn tables_are_identical_on_one_and_two_threads() {
    let dir = tmp();
    let (a, b) = (dir.path().join("t1"), dir.path().join("t2"));
    run(&data("grid.toml"), &a, &["--quiet", "--threads", "1"]);
    run(&data("grid.toml"), &b, &["--quiet", "--threads", "2"]);
    for t in [
        "designs.arrow",
        "designs.csv",
        "designs.parquet",
        "eigenvalues.arrow",
        "eigenvalues.csv",
        "eigenvalues.parquet",
    ] {
        assert!(read(&a.join(t)) == read(&b.join(t)), "{t} differs");
    }
    assert_eq!(manifest(&a)["threads"], 1);
    assert_eq!(manifest(&b)["threads"], 2);
}

/// The values of every column of `batches`, one string per value (floats by their bits), to compare
/// tables across batch boundaries.
fn table_values(batches: &[RecordBatch]) -> Vec<Vec<String>> {
    use arrow_array::UInt32Array;
    let Some(first) = batches.first() else {
        return Vec::new();
    };
    let mut out = vec![Vec::new(); first.num_columns()];
    for b in batches {
        for (j, col) in b.columns().iter().enumerate() {
            let a = col.as_any();
            let v = &mut out[j];
            if let Some(x) = a.downcast_ref::<Float64Array>() {
                v.extend(x.iter().map(|x| format!("{:?}", x.map(f64::to_bits))));
            } else if let Some(x) = a.downcast_ref::<UInt64Array>() {
                v.extend(x.iter().map(|x| format!("{x:?}")));
            } else if let Some(x) = a.downcast_ref::<UInt32Array>() {
                v.extend(x.iter().map(|x| format!("{x:?}")));
            } else if let Some(x) = a.downcast_ref::<StringArray>() {
                v.extend(x.iter().map(|x| format!("{x:?}")));
            } else {
                panic!("column {j}: unexpected type {:?}", col.data_type());
            }
        }
    }
    out
}

#[test]
fn parquet_is_identical_on_one_and_three_threads_and_has_no_float_dictionaries() {
    // 2160 valid designs (9 of the 10 IRyy, IFyy pairs: only IRyy = -0.1 is invalid; those that break a
    // wheel's triangle inequality are valid, with a warning) × 12 speeds × 4 = 103 680 eigenvalue rows:
    // two row groups, the first ending inside a block of a chunk.
    let dir = tmp();
    let study = copy_study(dir.path(), "resume.toml", |t| {
        t.replace(
            "eigenvalues = { count = 2 }",
            "eigenvalues = { count = 12 }",
        )
    });
    let (a, b) = (dir.path().join("t1"), dir.path().join("t3"));
    run(&study, &a, &["--quiet", "--threads", "1"]);
    run(&study, &b, &["--quiet", "--threads", "3"]);
    for t in TABLES {
        assert!(read(&a.join(t)) == read(&b.join(t)), "{t} differs");
    }
    use parquet::basic::Encoding;
    use parquet::file::reader::{FileReader, SerializedFileReader};
    for (table, groups) in [
        ("designs", vec![2400]),
        ("eigenvalues", vec![65_536, 38_144]),
    ] {
        let path = a.join(format!("{table}.parquet"));
        let reader = SerializedFileReader::new(std::fs::File::open(&path).unwrap()).unwrap();
        let meta = reader.metadata();
        let rows: Vec<i64> = meta.row_groups().iter().map(|g| g.num_rows()).collect();
        assert_eq!(rows, groups, "{table}");
        let arrow_batches = arrow(&a.join(format!("{table}.arrow")));
        let schema = arrow_batches[0].schema();
        for g in meta.row_groups() {
            for (c, field) in g.columns().iter().zip(schema.fields()) {
                let dict = c.dictionary_page_offset().is_some()
                    || c.encodings().any(|e| {
                        matches!(e, Encoding::PLAIN_DICTIONARY | Encoding::RLE_DICTIONARY)
                    });
                // Floats and the design index: no dictionary; text and counts keep theirs.
                let want = !matches!(
                    field.data_type(),
                    arrow_schema::DataType::Float64 | arrow_schema::DataType::UInt64
                );
                assert_eq!(dict, want, "{table}.{}", field.name());
            }
        }
        // The Parquet table is the Arrow table: schema (with the study text), rows.
        let builder = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(
            std::fs::File::open(&path).unwrap(),
        )
        .unwrap();
        assert_eq!(builder.schema().fields(), schema.fields(), "{table}");
        assert_eq!(
            builder.schema().metadata()["whipple.study"],
            schema.metadata()["whipple.study"]
        );
        let pq: Vec<RecordBatch> = builder.build().unwrap().map(Result::unwrap).collect();
        assert!(
            table_values(&pq) == table_values(&arrow_batches),
            "{table} rows differ"
        );
    }
}

/// The number of complete chunks recorded in the progress log of a run in `out`.
fn logged_chunks(out: &Path) -> usize {
    std::fs::read_to_string(out.join("partial/progress.log"))
        .map(|t| t.matches('\n').count())
        .unwrap_or(0)
}

/// Starts a run and kills it with SIGKILL once at least `chunks` chunks are complete; returns whether
/// it was killed before finishing.
fn run_and_kill(study: &Path, out: &Path, chunks: usize) -> bool {
    let mut child = whipple()
        .arg("run")
        .arg(study)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            assert!(status.success());
            return false;
        }
        if logged_chunks(out) >= chunks {
            child.kill().unwrap(); // SIGKILL
            child.wait().unwrap();
            return true;
        }
        assert!(start.elapsed() < Duration::from_secs(300), "run too slow");
        std::thread::sleep(Duration::from_millis(2));
    }
}

#[test]
fn a_run_killed_at_several_points_resumes_to_identical_tables() {
    let dir = tmp();
    let whole = dir.path().join("whole");
    run(&data("resume.toml"), &whole, &["--quiet"]);
    let cut = dir.path().join("cut");
    let mut kills = 0;
    for chunks in [1, 9, 25, 44] {
        if run_and_kill(&data("resume.toml"), &cut, chunks) {
            kills += 1;
            assert!(!cut.join("manifest.json").exists());
        }
    }
    assert!(kills >= 2, "the run finished before it could be killed");
    // Resume: the message says so, and the tables are those of the uninterrupted run.
    let interrupted = cut.join("partial").exists();
    let out = run(&data("resume.toml"), &cut, &[]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    if interrupted {
        assert!(stderr.contains("resuming"), "{stderr}");
    }
    for t in TABLES {
        assert!(read(&whole.join(t)) == read(&cut.join(t)), "{t} differs");
    }
    let m = manifest(&cut);
    assert!(m["resumed_chunks"].as_u64().unwrap() > 0);
    assert_eq!(m["status"], manifest(&whole)["status"]);
    assert_eq!(m["designs"], 2400);
}

#[test]
fn a_run_cut_mid_write_resumes_after_the_last_complete_chunk() {
    // Simulate a kill in the middle of writing chunk 2: cut the partial files to somewhere inside it,
    // and leave half a line in the progress log.
    let dir = tmp();
    let whole = dir.path().join("whole");
    run(&data("resume.toml"), &whole, &["--quiet"]);
    let cut = dir.path().join("cut");
    assert!(
        run_and_kill(&data("resume.toml"), &cut, 3),
        "finished before it could be killed"
    );
    let partial = cut.join("partial");
    let log = std::fs::read_to_string(partial.join("progress.log")).unwrap();
    let lines: Vec<&str> = log.lines().collect();
    let keep = &lines[..2];
    let line: serde_json::Value = serde_json::from_str(lines[2]).unwrap();
    let next: Vec<u64> = [
        "chunk",
        "designs_arrow_bytes",
        "designs_csv_bytes",
        "eigenvalues_arrow_bytes",
        "eigenvalues_csv_bytes",
    ]
    .map(|k| line[k].as_u64().unwrap())
    .to_vec();
    std::fs::write(
        partial.join("progress.log"),
        format!("{}\n{}", keep.join("\n"), &lines[2][..3]),
    )
    .unwrap();
    for (file, len) in [
        ("designs.arrow", next[1] - 7),
        ("designs.csv", next[2] - 3),
        ("eigenvalues.arrow", next[3] - 100),
        ("eigenvalues.csv", next[4] - 1),
    ] {
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(partial.join(file))
            .unwrap();
        f.set_len(len).unwrap();
    }
    run(&data("resume.toml"), &cut, &["--quiet"]);
    for t in TABLES {
        assert!(read(&whole.join(t)) == read(&cut.join(t)), "{t} differs");
    }
    assert_eq!(manifest(&cut)["resumed_chunks"], 2);
}

fn copy_study(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(data(name)).unwrap();
    let bike = root().join("bikes/benchmark.toml");
    let text = text.replace("../../../bikes/benchmark.toml", bike.to_str().unwrap());
    let path = dir.join(name);
    std::fs::write(&path, edit(text)).unwrap();
    path
}

#[test]
fn a_changed_study_is_refused_until_fresh() {
    let dir = tmp();
    let study = copy_study(dir.path(), "resume.toml", |t| t);
    let out = dir.path().join("out");
    let killed = run_and_kill(&study, &out, 2);
    std::fs::write(
        &study,
        std::fs::read_to_string(&study)
            .unwrap()
            .replace("count = 12", "count = 11"),
    )
    .unwrap();
    let res = whipple()
        .arg("run")
        .arg(&study)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(res.status.code(), Some(2));
    let err = String::from_utf8_lossy(&res.stderr);
    let what = if killed {
        "an interrupted run of another study file"
    } else {
        "the complete results of study `resume`"
    };
    assert!(err.contains(what) && err.contains("--fresh"), "{err}");
    run(&study, &out, &["--quiet", "--fresh"]);
    assert_eq!(manifest(&out)["designs"], 20 * 11 * 10);
}

#[test]
fn a_completed_run_is_up_to_date_and_left_alone() {
    let dir = tmp();
    let out = dir.path().join("grid");
    run(&data("grid.toml"), &out, &["--quiet"]);
    let before = read(&out.join("manifest.json"));
    let again = run(&data("grid.toml"), &out, &[]);
    assert!(String::from_utf8_lossy(&again.stderr).contains("up to date"));
    assert_eq!(read(&out.join("manifest.json")), before);
    // Another study into the same folder is refused.
    let res = whipple()
        .arg("run")
        .arg(data("jbike6.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(res.status.code(), Some(2));
    let err = String::from_utf8_lossy(&res.stderr);
    assert!(err.contains("complete results of study `grid`"), "{err}");
    // A removed table of the same study is computed again.
    std::fs::remove_file(out.join("designs.csv")).unwrap();
    run(&data("grid.toml"), &out, &["--quiet"]);
    assert!(out.join("designs.csv").exists());
}

#[test]
fn the_design_index_column_is_dense_in_arrow() {
    let dir = tmp();
    let out = dir.path().join("j");
    run(&data("jbike6.toml"), &out, &["--quiet"]);
    let batches = arrow(&out.join("designs.arrow"));
    let mut next = 0;
    for b in &batches {
        let d = column::<UInt64Array>(b, "design");
        for i in 0..d.len() {
            assert_eq!(d.value(i), next);
            next += 1;
        }
        // Speeds-only studies have no margin or double-root columns.
        assert!(b.column_by_name("max_stability").is_none());
        assert!(b.column_by_name("double_root_speed").is_none());
        assert!(b.column_by_name("weave_frequency").is_some());
    }
    assert_eq!(next, 18);
    assert!(!out.join("designs.parquet").exists());
}

// ---- `whipple check` ----

/// Writes a study file (with `bike` pointing at the benchmark bike) and runs `whipple check` on it.
fn check_text(
    body: &str,
    extra: &[&str],
) -> (Option<i32>, String, String, PathBuf, tempfile::TempDir) {
    let dir = tmp();
    let bike = root().join("bikes/benchmark.toml");
    let text = format!("name = \"t\"\nbike = {:?}\n{body}", bike.to_str().unwrap());
    let path = dir.path().join("study.toml");
    std::fs::write(&path, text).unwrap();
    let out = whipple()
        .arg("check")
        .arg(&path)
        .args(extra)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).to_string(),
        String::from_utf8_lossy(&out.stderr).to_string(),
        path,
        dir,
    )
}

/// `check` must fail with a message at `line` (1-based, counting the two lines of the header) that
/// contains every part.
#[track_caller]
fn rejects(body: &str, line: usize, parts: &[&str]) {
    rejects_with(body, &[], line, parts);
}

#[track_caller]
fn rejects_with(body: &str, extra: &[&str], line: usize, parts: &[&str]) {
    let (code, _, err, path, _dir) = check_text(body, extra);
    assert_eq!(code, Some(2), "accepted:\n{body}\nstderr: {err}");
    let at = format!("{}:{line}: ", path.display());
    assert!(err.contains(&at), "expected {at:?} in\n{err}");
    for p in parts {
        assert!(err.contains(p), "expected {p:?} in\n{err}");
    }
    assert!(!err.contains("panicked"), "{err}");
}

const AXIS: &str = "[[axis]]\nparam = \"c\"\nlinspace = { from = 0.0, to = 0.1, count = 3 }\n";

#[test]
fn check_prints_the_design_count_axes_and_first_and_last_designs() {
    let (code, out, err, _, _dir) = check_text(
        &format!(
            "{AXIS}[[axis]]\nparam = \"lam_deg\"\nrange = {{ from = 0.0, to = 30.0, step = 10.0 }}\n"
        ),
        &[],
    );
    assert_eq!(code, Some(0), "{err}");
    for part in [
        "designs     3 × 4 = 12",
        "c       [m]",
        "linspace",
        "0 … 0.1",
        "lam_deg [deg]",
        "design 0: c = 0, lam_deg = 0 (valid)",
        "design 11: c = 0.1, lam_deg = 30 (valid)",
        // One size line per file (the CSV measured on the timed designs).
        "estimated size of designs.arrow: ≈",
        "estimated size of designs.csv: ≈",
        "chunks      1 of 65536 designs",
    ] {
        assert!(out.contains(part), "expected {part:?} in\n{out}");
    }
}

#[test]
fn check_shipped_studies() {
    let studies: Vec<PathBuf> = std::fs::read_dir(root().join("studies"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    assert!(studies.len() >= 5);
    let out = ok(whipple().arg("check").args(&studies).output().unwrap());
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.matches(": ok\n").count(), studies.len());
}

#[test]
fn check_rejects_an_unknown_top_level_key() {
    rejects(
        &format!("axes = 3\n{AXIS}"),
        3,
        &["unknown key `axes`", "did you mean `axis`?"],
    );
    rejects(
        &format!("descripton = \"x\"\n{AXIS}"),
        3,
        &["did you mean `description`?"],
    );
}

#[test]
fn check_rejects_an_unknown_key_in_a_table() {
    rejects(
        &format!("{AXIS}[analysis]\nmargin = true\n"),
        7,
        &["unknown key `analysis.margin`", "did you mean `margins`?"],
    );
    rejects(
        "[[axis]]\nparam = \"c\"\nlinspace = { from = 0.0, to = 0.1, cont = 3 }\n",
        5,
        &[
            "unknown key `axis[0].linspace.cont`",
            "did you mean `count`?",
        ],
    );
}

#[test]
fn check_rejects_an_unknown_parameter_with_a_suggestion() {
    rejects(
        "[[axis]]\nparam = \"IBxy\"\nvalues = [1.0]\n",
        4,
        &[
            "key `axis[0].param` = \"IBxy\"",
            "unknown parameter",
            "did you mean `IBxz`?",
        ],
    );
    rejects(
        "[set]\nmh = 3.0\n",
        4,
        &["key `set.mh`", "did you mean `mH`?"],
    );
}

#[test]
fn check_rejects_an_empty_linspace() {
    rejects(
        "[[axis]]\nparam = \"c\"\nlinspace = { from = 0.1, to = 0.1, count = 5 }\n",
        5,
        &["axis[0].linspace", "empty range", "equal"],
    );
    rejects(
        "[[axis]]\nparam = \"c\"\nlinspace = { from = 0.0, to = 0.1, count = 1 }\n",
        5,
        &["axis[0].linspace.count", "at least 2"],
    );
}

#[test]
fn check_rejects_a_zero_step() {
    rejects(
        "[[axis]]\nparam = \"c\"\nrange = { from = 0.0, to = 0.1, step = 0.0 }\n",
        5,
        &["axis[0].range.step", "= 0.0", "must not be 0"],
    );
}

#[test]
fn check_rejects_a_range_going_the_wrong_way() {
    rejects(
        "[[axis]]\nparam = \"c\"\nrange = { from = 0.1, to = 0.0, step = 0.01 }\n",
        5,
        &["axis[0].range", "empty range", "sign"],
    );
}

#[test]
fn check_rejects_duplicate_axes() {
    rejects(
        &format!("{AXIS}[[axis]]\nparam = \"c\"\nvalues = [0.1]\n"),
        7,
        &[
            "axis[1].param",
            "duplicate",
            "already varied by axis[0] (line 3)",
        ],
    );
    // The same parameter in degrees and radians.
    rejects(
        "[[axis]]\nparam = \"lam\"\nvalues = [0.1]\n[[axis]]\nparam = \"lam_deg\"\nvalues = [5.0]\n",
        7,
        &["duplicate", "the same parameter as `lam`"],
    );
    rejects(
        &format!("[set]\nc = 0.05\n{AXIS}"),
        6,
        &["duplicate", "set in [set] (line 4)"],
    );
}

#[test]
fn check_rejects_a_study_above_max_designs() {
    rejects_with(
        &format!(
            "{AXIS}[[axis]]\nparam = \"w\"\nlinspace = {{ from = 1.0, to = 1.1, count = 4 }}\n"
        ),
        &["--max-designs", "10"],
        3,
        &["3 × 4 = 12 designs", "limit of 10", "--max-designs"],
    );
    rejects(
        "[[axis]]\nparam = \"c\"\nlinspace = { from = 0.0, to = 0.1, count = 100000 }\n\
         [[axis]]\nparam = \"w\"\nlinspace = { from = 1.0, to = 1.1, count = 100000 }\n",
        3,
        &[
            "100000 × 100000 = 10000000000 designs",
            "limit of 1000000000",
        ],
    );
}

#[test]
fn check_rejects_malformed_axes() {
    rejects(
        "[[axis]]\nparam = \"c\"\n",
        3,
        &["missing key `axis[0].values`"],
    );
    rejects(
        "[[axis]]\nparam = \"c\"\nvalues = [0.1]\nrange = { from = 0.0, to = 0.1, step = 0.05 }\n",
        6,
        &["not both `values` and `range`"],
    );
    rejects("[[axis]]\nparam = \"c\"\nvalues = []\n", 5, &["empty"]);
    rejects(
        "[[axis]]\nparams = [\"IRyy\", \"IFyy\"]\nvalues = [[0.1, 0.2], [0.3]]\n",
        5,
        &["element 1 has 1 numbers", "each must have 2"],
    );
    rejects(
        "[[axis]]\nparam = \"c\"\nlogspace = { from = -0.1, to = 0.1, count = 3 }\n",
        5,
        &["same sign"],
    );
    rejects("[axis]\nparam = \"c\"\n", 3, &["[[axis]]"]);
}

#[test]
fn check_rejects_bad_analysis_and_output() {
    rejects(
        &format!("{AXIS}[analysis]\nspeeds = {{ from = 5.0, to = 1.0 }}\n"),
        7,
        &["analysis.speeds", "below"],
    );
    rejects(
        &format!("{AXIS}[output]\nformats = [\"arow\"]\n"),
        7,
        &["unknown format \"arow\"", "did you mean \"arrow\"?"],
    );
    rejects(
        &format!("{AXIS}[analysis]\neigenvalues = {{ count = -1 }}\n"),
        7,
        &["analysis.eigenvalues.count"],
    );
    rejects(&format!("{AXIS}[run]\nchunk = 0\n"), 7, &["run.chunk"]);
}

#[test]
fn check_rejects_a_missing_bike_file_and_a_bad_name() {
    let dir = tmp();
    let path = dir.path().join("s.toml");
    std::fs::write(&path, format!("name = \"s\"\nbike = \"nope.toml\"\n{AXIS}")).unwrap();
    let out = whipple().arg("check").arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!("{}:2: key `bike`", path.display()))
            && err.contains("cannot read the bike file"),
        "{err}"
    );
    std::fs::write(&path, "name = \"../x\"\nbike = \"b.toml\"\n").unwrap();
    let out = whipple().arg("check").arg(&path).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(":1: key `name`") && err.contains("folder name"),
        "{err}"
    );
}

#[test]
fn check_rejects_toml_syntax_errors() {
    rejects(&format!("{AXIS}[analysis\n"), 6, &["TOML syntax error"]);
}

#[test]
fn run_refuses_a_bad_study_with_exit_status_2() {
    let (_, _, _, path, _dir) = check_text("[[axis]]\nparam = \"cc\"\nvalues = [1.0]\n", &[]);
    let out = whipple()
        .arg("run")
        .arg(&path)
        .arg("--out")
        .arg(path.with_extension("out"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("did you mean `c`?"));
    assert!(!path.with_extension("out").exists());
}

#[test]
fn a_damaged_interrupted_run_is_computed_again() {
    let dir = tmp();
    let whole = dir.path().join("whole");
    run(&data("grid.toml"), &whole, &["--quiet"]);
    // Fake an interrupted run whose Arrow file was damaged (say, by a power loss).
    let cut = dir.path().join("cut");
    run(&data("grid.toml"), &cut, &["--quiet"]);
    let partial = cut.join("partial");
    std::fs::create_dir_all(&partial).unwrap();
    let m = manifest(&cut);
    let state = serde_json::json!({
        "version": m["version"],
        "study_sha256": m["study"]["sha256"],
        "bike_sha256": m["bike"]["sha256"],
        "designs": 36,
        "chunk": 5,
    });
    std::fs::write(partial.join("state.json"), state.to_string()).unwrap();
    std::fs::write(
        partial.join("progress.log"),
        "0 2000 100 100 100 5 0 0 40\n",
    )
    .unwrap();
    for t in TABLES {
        std::fs::rename(cut.join(t), partial.join(t)).unwrap();
    }
    std::fs::remove_file(cut.join("manifest.json")).unwrap();
    std::fs::write(partial.join("designs.arrow"), vec![7u8; 4000]).unwrap();
    let out = run(&data("grid.toml"), &cut, &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cannot be resumed"), "{err}");
    for t in TABLES {
        assert!(read(&whole.join(t)) == read(&cut.join(t)), "{t} differs");
    }
    assert_eq!(manifest(&cut)["resumed_chunks"], 0);
}

#[test]
fn check_checks_the_plot_tables() {
    let plot = "[[plot]]\nkind = \"map\"\nx = \"c\"\ny = \"lam_deg\"\n";
    let axes = format!("{AXIS}[[axis]]\nparam = \"lam_deg\"\nvalues = [10.0, 20.0]\n");
    let (code, out, err, _, _dir) = check_text(&format!("{axes}{plot}"), &[]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("plots       1"), "{out}");
    rejects(
        &format!("{axes}{}", plot.replace("lam_deg", "lam_dg")),
        12,
        &["plot[0].y", "did you mean `lam_deg`?"],
    );
}

#[test]
fn a_study_takes_a_jbini_bike_and_gives_the_same_rows_as_its_toml_original() {
    // The study's `bike =` is read by content like every other bike file: a full-precision JBini copy
    // of the Schwinn Crown gives the same rows, byte for byte, as the TOML original.
    let dir = tmp();
    let jbini = dir.path().join("JBiniSchwinn_Crown.m");
    ok(whipple()
        .arg("convert")
        .arg(root().join("bikes/schwinn-crown.toml"))
        .args(["--to", "jbini", "--out"])
        .arg(&jbini)
        .output()
        .unwrap());
    let original = data("jbike6.toml");
    let text = std::fs::read_to_string(&original).unwrap();
    let copy = dir.path().join("jbike6-jbini.toml");
    std::fs::write(
        &copy,
        text.replace(
            "bike = \"../../../bikes/schwinn-crown.toml\"",
            "bike = \"JBiniSchwinn_Crown.m\"",
        ),
    )
    .unwrap();
    run(&original, &dir.path().join("a"), &["--quiet"]);
    run(&copy, &dir.path().join("b"), &["--quiet"]);
    let a = read(&dir.path().join("a/designs.csv"));
    assert_eq!(a, read(&dir.path().join("b/designs.csv")));
    assert_eq!(csv_rows(&dir.path().join("a/designs.csv")).1.len(), 18);
}

#[test]
fn a_run_draws_the_studys_plots_from_its_table() {
    let dir = tmp();
    let text = std::fs::read_to_string(data("grid.toml")).unwrap().replace(
        "bike = \"../../../bikes/benchmark.toml\"",
        &format!(
            "bike = {:?}",
            root().join("bikes/benchmark.toml").display().to_string()
        ),
    ) + "\n[[plot]]\nkind = \"map\"\nx = \"c\"\ny = \"lam_deg\"\nat = { mH = 5.0 }\nformats = [\"svg\"]\n";
    let study = dir.path().join("grid-plot.toml");
    std::fs::write(&study, text).unwrap();
    let out = dir.path().join("out");
    let result = whipple()
        .arg("run")
        .arg(&study)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap();
    // The tables are written before the pictures, whatever happens to the pictures.
    assert!(out.join("designs.arrow").exists() && out.join("manifest.json").exists());
    ok(result);
    let svg =
        std::fs::read_to_string(out.join("plots/map-stable_width-c-lam_deg-mH-5.svg")).unwrap();
    assert!(
        svg.contains("grid") && svg.contains("<text"),
        "{}",
        &svg[..svg.len().min(400)]
    );
}

// ---- Every error of a study file ----

/// The `error:` lines of `check`'s stderr, without the prefix and with `path` shortened to `study`.
fn error_lines(err: &str, path: &Path) -> Vec<String> {
    err.lines()
        .map(|l| {
            let l = l.strip_prefix("error: ").unwrap_or_else(|| panic!("{l:?}"));
            l.replace(&path.display().to_string(), "study")
        })
        .collect()
}

/// A study file whose sections are out of the order in which they are parsed, with an error in
/// each of three of them.
const THREE_ERRORS: &str = "[analysis]\nspeeds = { from = 5.0, to = 1.0 }\n\
     [[axis]]\nparam = \"c\"\nrange = { from = 0.1, to = 0.0, step = 0.01 }\n\
     [output]\nformats = [\"arow\"]\n";

#[test]
fn check_reports_every_independent_error_in_line_order() {
    let (code, out, err, path, _dir) = check_text(THREE_ERRORS, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(out.is_empty(), "{out}");
    assert_eq!(
        error_lines(&err, &path),
        [
            "study:4: key `analysis.speeds` = (a table): `from` must be below `to` (m/s)",
            "study:7: key `axis[0].range` = (a table): empty range: the \
             step 0.01 goes away from `to`; its sign must be that of `to` - `from`",
            "study:9: key `output.formats` = [\"arow\"]: unknown format \"arow\" (expected \"arrow\", \
             \"csv\" or \"parquet\"); did you mean \"arrow\"?",
            "study: 3 errors",
        ]
    );
    // The library's view: one error holding the three, in the same order.
    let e = whipple::study::Study::load(&path, whipple::study::Limits::default()).unwrap_err();
    assert_eq!(e.count(), 3);
    let lines: Vec<Option<usize>> = e
        .errors()
        .iter()
        .map(|e| match e {
            whipple::study::StudyError::Doc(d) => d.location().line,
            other => panic!("{other}"),
        })
        .collect();
    assert_eq!(lines, [Some(4), Some(7), Some(9)]);
    assert_eq!(
        e.count_line(),
        Some(format!("{}: 3 errors", path.display()))
    );
    assert!(e.to_string().ends_with(": 3 errors"), "{e}");
}

#[test]
fn an_unknown_top_level_key_and_a_bad_value_elsewhere_are_both_reported() {
    let (code, _, err, path, _dir) =
        check_text(&format!("sweeps = 3\n{AXIS}[run]\nchunk = 0\n"), &[]);
    assert_eq!(code, Some(2));
    let lines = error_lines(&err, &path);
    assert_eq!(lines.len(), 3, "{err}");
    assert!(
        lines[0].starts_with("study:3: unknown key `sweeps`"),
        "{err}"
    );
    assert!(
        lines[1].starts_with("study:8: key `run.chunk` = 0"),
        "{err}"
    );
    assert_eq!(lines[2], "study: 2 errors");
}

#[test]
fn two_bad_axes_give_two_errors() {
    let (code, _, err, path, _dir) = check_text(
        "[[axis]]\nparam = \"cc\"\nvalues = [0.1]\n\
         [[axis]]\nparam = \"w\"\nlinspace = { from = 1.0, to = 1.0, count = 3 }\n\
         [[axis]]\nparam = \"lam_deg\"\nvalues = [10.0, 20.0]\n",
        &[],
    );
    assert_eq!(code, Some(2));
    let lines = error_lines(&err, &path);
    assert_eq!(lines.len(), 3, "{err}");
    assert!(
        lines[0].starts_with("study:4: key `axis[0].param` = \"cc\"")
            && lines[0].ends_with("did you mean `c`?"),
        "{err}"
    );
    assert!(
        lines[1].starts_with("study:8: key `axis[1].linspace`") && lines[1].contains("empty range"),
        "{err}"
    );
    assert_eq!(lines[2], "study: 2 errors");
    // Within one axis, a misspelt parameter and a bad grid are two errors too; a misspelt key is
    // its only one (the grid it names would be reported missing).
    let (_, _, err, path, _dir) = check_text(
        "[[axis]]\nparam = \"cc\"\nvalues = []\n[[axis]]\nparam = \"w\"\nlinspac = { from = 1.0, to = 1.1, count = 3 }\n",
        &[],
    );
    let lines = error_lines(&err, &path);
    assert_eq!(lines.len(), 4, "{err}");
    assert!(lines[0].contains("axis[0].param"), "{err}");
    assert!(
        lines[1].contains("axis[0].values") && lines[1].contains("empty"),
        "{err}"
    );
    assert!(
        lines[2].starts_with("study:8: unknown key `axis[1].linspac`; did you mean `linspace`?"),
        "{err}"
    );
}

#[test]
fn a_failed_bike_skips_the_sections_that_need_it() {
    let dir = tmp();
    let path = dir.path().join("s.toml");
    // Every parameter name here is wrong, but nothing can say so without the bike; the plot needs
    // the axes' parameters. The grids and [analysis] need no bike.
    let body = "name = \"s\"\nbike = \"nope.toml\"\n[set]\nmh = 3.0\n\
        [[axis]]\nparam = \"cc\"\nvalues = [0.1, 0.2]\n[[axis]]\nparam = \"ww\"\nvalues = [1.0, 1.1]\n\
        [[plot]]\nkind = \"map\"\nx = \"cc\"\ny = \"ww\"\nz = \"nope\"\n";
    std::fs::write(&path, body).unwrap();
    let out = whipple().arg("check").arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        error_lines(&err, &path),
        [format!(
            "study:2: key `bike` = \"nope.toml\": cannot read the bike file {}: No such file or \
             directory (os error 2)",
            dir.path().join("nope.toml").display()
        )],
        "one error, and no count line"
    );
    // A bad bike file (not only a missing one) does the same; an error that needs no bike is
    // still found.
    std::fs::write(
        dir.path().join("nope.toml"),
        "format = \"benchmark\"\nname = \"b\"\n",
    )
    .unwrap();
    std::fs::write(&path, format!("{body}[analysis]\nmargins = \"yes\"\n")).unwrap();
    let out = whipple().arg("check").arg(&path).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    let lines = error_lines(&err, &path);
    assert_eq!(lines.len(), 3, "{err}");
    assert!(lines[0].starts_with("study:2: bike `") && lines[0].contains("missing key `w`"));
    assert!(
        lines[1].starts_with("study:17: key `analysis.margins`"),
        "{err}"
    );
    assert_eq!(lines[2], "study: 2 errors");
}

#[test]
fn a_misspelt_key_is_not_also_missing() {
    let dir = tmp();
    let path = dir.path().join("s.toml");
    let bike = root().join("bikes/benchmark.toml");
    std::fs::write(
        &path,
        format!(
            "nme = \"s\"\nbike = {:?}\n[run]\nchunk = 0\n",
            bike.display().to_string()
        ),
    )
    .unwrap();
    let out = whipple().arg("check").arg(&path).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    let lines = error_lines(&err, &path);
    assert_eq!(lines.len(), 3, "{err}");
    assert_eq!(lines[0], "study:1: unknown key `nme`; did you mean `name`?");
    assert!(
        lines[1].starts_with("study:4: key `run.chunk` = 0"),
        "{err}"
    );
    assert!(!err.contains("missing key `name`"), "{err}");
}

#[test]
fn errors_are_capped_at_twenty_and_counted() {
    let axes: String = (0..25)
        .map(|i| format!("[[axis]]\nparam = \"nope{i}\"\nvalues = [1.0]\n"))
        .collect();
    let (code, _, err, path, _dir) = check_text(&axes, &[]);
    assert_eq!(code, Some(2));
    let lines = error_lines(&err, &path);
    assert_eq!(lines.len(), 21, "{err}");
    assert!(
        lines[0].starts_with("study:4: key `axis[0].param` = \"nope0\""),
        "{err}"
    );
    assert!(lines[19].contains("axis[19].param"), "{err}");
    assert_eq!(lines[20], "study: 25 errors (the first 20 are shown)");
    assert_eq!(whipple::study::MAX_ERRORS, 20);
}

#[test]
fn run_prints_every_error_and_the_count_and_exits_2() {
    let (_, _, _, path, _dir) = check_text(THREE_ERRORS, &[]);
    let out_dir = path.with_extension("out");
    let out = whipple()
        .arg("run")
        .arg(&path)
        .arg("--out")
        .arg(&out_dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    let lines = error_lines(&err, &path);
    assert_eq!(lines.len(), 4, "{err}");
    assert_eq!(lines[3], "study: 3 errors");
    assert!(!out_dir.exists());
}

#[test]
fn check_of_several_studies_gives_each_files_errors_then_the_count_of_bad_files() {
    let (_, _, _, three, _dir3) = check_text(THREE_ERRORS, &[]);
    let (_, _, _, one, _dir1) = check_text("[[axis]]\nparam = \"cc\"\nvalues = [1.0]\n", &[]);
    let (_, _, _, good, _dirg) = check_text(AXIS, &[]);
    let out = whipple()
        .arg("check")
        .args([&three, &good, &one])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stdout).contains(": ok\n"));
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 6, "{err}");
    assert_eq!(lines[3], format!("error: {}: 3 errors", three.display()));
    assert!(
        lines[4].starts_with(&format!("error: {}:4: ", one.display())),
        "{err}"
    );
    assert_eq!(lines[5], "error: 2 of 3 studies have errors");
    assert!(!err.contains("the study has an error"), "{err}");
}

/// Designs whose equations overflow double precision, or whose det M0 cancels to rounding, are
/// invalid rows naming the parameter, as `analyze` refuses the same bike (issue 11, item 6).
#[test]
fn overflowing_designs_are_invalid_rows_naming_the_parameter() {
    let dir = tmp();
    let study = dir.path().join("overflow.toml");
    let bike = root().join("bikes/benchmark.toml");
    std::fs::write(
        &study,
        format!(
            "name = \"overflow\"\nbike = {:?}\n[[axis]]\nparam = \"mB\"\nvalues = [85.0, 1e23]\n\
             [[axis]]\nparam = \"IBxx\"\nvalues = [9.2, 1e200]\n",
            bike.display().to_string()
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    run(&study, &out, &["--quiet"]);
    let (_, rows) = csv_rows(&out.join("designs.csv"));
    let status: Vec<&str> = rows.iter().map(|r| r[3].as_str()).collect();
    assert_eq!(status, ["ok", "invalid", "invalid", "invalid"], "{rows:?}");
    assert!(
        rows[1][4].contains("IBxx = 1e200 too large"),
        "{}",
        rows[1][4]
    );
    assert!(
        rows[2][4].contains("det M0 = 0 is zero to rounding"),
        "{}",
        rows[2][4]
    );
    assert!(rows[2][4].contains("mB = 1e23"), "{}", rows[2][4]);
    for (key, value, says) in [
        ("IBxx", "1e200", "IBxx = 1e200 too large"),
        ("g", "1e308", "g = 1e308 too large"),
        ("mB", "1e23", "det M0 = 0 is zero to rounding"),
    ] {
        let text = std::fs::read_to_string(&bike).unwrap();
        let line = text
            .lines()
            .find(|l| l.starts_with(&format!("{key} = ")))
            .unwrap();
        let file = dir.path().join(format!("{key}.toml"));
        std::fs::write(&file, text.replace(line, &format!("{key} = {value}"))).unwrap();
        for cmd in ["analyze", "eig"] {
            let out = whipple()
                .args([cmd, file.to_str().unwrap()])
                .output()
                .unwrap();
            assert_eq!(out.status.code(), Some(2), "{cmd} {key}");
            let err = String::from_utf8(out.stderr).unwrap();
            assert!(
                err.contains(says) && err.contains(&format!("parameter `{key}`")),
                "{err}"
            );
        }
    }
}
