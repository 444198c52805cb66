//! `whipple design`: a design of a finished run as a bike file, whose `whipple analyze` gives the
//! design's row of designs.csv to the last digit.

use crate::support::{ok, root, whipple};
use std::path::{Path, PathBuf};
use std::process::Output;
use whipple::bike::{Bike, Description};

/// The result columns compared with `analyze --format json`, and the JSON key of each.
const COLUMNS: [(&str, &str); 9] = [
    ("weave_speed", "weave_speed"),
    ("capsize_speed", "capsize_speed"),
    ("stable_width", "stable_width"),
    ("max_stability", "max_stability"),
    ("max_stability_speed", "max_stability_speed"),
    ("weave_frequency", "weave_frequency"),
    ("bounded_from", "bounded_from"),
    ("bounded_to", "bounded_to"),
    ("bounded_width", "bounded_width"),
];

/// Writes `body` as a study file `name.toml` in `dir` (after `name` and `bike`, an absolute path),
/// runs it into `dir/out` and returns that folder.
fn run_study(dir: &Path, name: &str, bike: &Path, body: &str) -> PathBuf {
    let study = dir.join(format!("{name}.toml"));
    let text = format!("name = \"{name}\"\nbike = {:?}\n{body}", bike.display());
    std::fs::write(&study, text).unwrap();
    let out = dir.join(name);
    crate::support::run_study(&study, &out, &["--quiet"]);
    out
}

fn design(results: &Path, args: &[&str]) -> Output {
    whipple()
        .arg("design")
        .arg(results)
        .args(args)
        .output()
        .unwrap()
}

/// The header and the rows of a CSV file.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

/// A value of `analyze --format json` as printed (`null` for none), read from the text exactly.
fn json_field(text: &str, key: &str) -> Option<f64> {
    let at = text
        .find(&format!("\"{key}\":"))
        .unwrap_or_else(|| panic!("{key}"))
        + key.len()
        + 3;
    let rest = text[at..].trim_start();
    let v = rest[..rest.find([',', '\n', '}']).unwrap()].trim();
    (v != "null").then(|| v.parse().unwrap())
}

fn cell(s: &str) -> Option<f64> {
    (!s.is_empty()).then(|| s.parse().unwrap())
}

/// Exports each of `indices` of `results` (default description), checks the file's name and format
/// and that `analyze` gives the row's results bit for bit; returns how many rows had a weave speed.
#[track_caller]
fn check_rows(results: &Path, dir: &Path, indices: &[usize], format: &str) -> usize {
    let (header, rows) = csv(&results.join("designs.csv"));
    let col = |name: &str| header.iter().position(|h| h == name);
    let study = results.file_name().unwrap().to_str().unwrap();
    let mut weaves = 0;
    for &i in indices {
        let row = &rows[i];
        assert_eq!(row[col("status").unwrap()], "ok", "{row:?}");
        let file = dir.join(format!("{study}-{i}.toml"));
        let out = ok(design(
            results,
            &[&i.to_string(), "--out", file.to_str().unwrap()],
        ));
        assert!(out.stdout.is_empty());
        let text = std::fs::read_to_string(&file).unwrap();
        // Standard output holds the same file.
        let stdout = ok(design(results, &[&i.to_string()])).stdout;
        assert_eq!(String::from_utf8(stdout).unwrap(), text);
        assert!(
            text.starts_with(&format!(
                "name = \"{study} design {i}\"\nformat = \"{format}\"\n"
            )),
            "{text}"
        );
        let json = ok(whipple()
            .arg("analyze")
            .arg(&file)
            .args(["--format", "json"])
            .output()
            .unwrap());
        let json = String::from_utf8(json.stdout).unwrap();
        for (column, key) in COLUMNS {
            let Some(c) = col(column) else { continue };
            let (table, analyzed) = (cell(&row[c]), json_field(&json, key));
            assert_eq!(
                table.map(f64::to_bits),
                analyzed.map(f64::to_bits),
                "design {i}, {column}: table {table:?}, analyze {analyzed:?}"
            );
        }
        if let Some(c) = col("double_root_speed") {
            let first = json
                .find("\"double_roots\": [\n    {")
                .map(|at| json_field(&json[at..], "speed").unwrap());
            assert_eq!(cell(&row[c]).map(f64::to_bits), first.map(f64::to_bits));
        }
        weaves += usize::from(cell(&row[col("weave_speed").unwrap()]).is_some());
    }
    weaves
}

const GRID: &str = "[[axis]]\nparam = \"c\"\nlinspace = { from = 0.04, to = 0.1, count = 3 }\n\
    [[axis]]\nparam = \"lam_deg\"\nvalues = [10.0, 18.0, 26.0]\n\
    [analysis]\nmargins = true\ndouble_roots = true\n";

#[test]
fn a_benchmark_design_gives_its_row_to_the_last_digit() {
    let dir = tempfile::tempdir().unwrap();
    let results = run_study(
        dir.path(),
        "grid3",
        &root().join("bikes/benchmark.toml"),
        GRID,
    );
    let weaves = check_rows(&results, dir.path(), &[0, 1, 4, 5, 7, 8], "benchmark");
    assert!(weaves >= 3, "only {weaves} designs with a weave speed");
    // The axis values are in the file, and the free text says where it comes from.
    let bike = Bike::load(dir.path().join("grid3-5.toml")).unwrap();
    let b = bike.benchmark();
    assert_eq!((b.c, b.lam), (0.07, 26.0_f64.to_radians()));
    assert!(
        bike.about
            .as_deref()
            .unwrap()
            .starts_with("Design 5 of the study `grid3`: c = 0.07, lam_deg = 26.0"),
        "{:?}",
        bike.about
    );
}

#[test]
fn a_jbike6_design_is_written_in_jbike6_with_its_set_values() {
    let dir = tempfile::tempdir().unwrap();
    let body = "[set]\ng = 9.80665\ntrail = 0.06\n\
        [[axis]]\nparam = \"head_angle_deg\"\nlinspace = { from = 66.0, to = 74.0, count = 5 }\n\
        [analysis]\nmargins = true\n";
    let results = run_study(
        dir.path(),
        "crown",
        &root().join("bikes/schwinn-crown.toml"),
        body,
    );
    let weaves = check_rows(&results, dir.path(), &[0, 2, 3, 4], "jbike6");
    assert!(weaves >= 2, "only {weaves} designs with a weave speed");
    let bike = Bike::load(dir.path().join("crown-3.toml")).unwrap();
    let Description::Jbike6(j) = &bike.description else {
        panic!("not jbike6")
    };
    assert_eq!((j.g, j.trail), (9.80665, 0.06));
    assert_eq!(j.head_angle, 72.0_f64.to_radians());
}

#[test]
fn every_target_format_reads_back_to_the_same_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let results = run_study(
        dir.path(),
        "grid3",
        &root().join("bikes/benchmark.toml"),
        GRID,
    );
    let crown = run_study(
        dir.path(),
        "crown",
        &root().join("bikes/schwinn-crown.toml"),
        "[[axis]]\nparam = \"head_angle_deg\"\nvalues = [68.0, 71.5]\n",
    );
    for (results, index) in [(&results, "7"), (&crown, "1")] {
        let own = Bike::parse(&ok(design(results, &[index])).stdout_text(), "own.toml").unwrap();
        for to in ["benchmark", "jbike6", "jbini", "bicycleparameters"] {
            let name = if to == "bicycleparameters" {
                "DesignBenchmark.txt"
            } else if to == "jbini" {
                "JBiniDesign.m"
            } else {
                "design.toml"
            };
            let text = ok(design(results, &[index, "--to", to])).stdout_text();
            let back = Bike::parse(&text, Path::new(name)).unwrap();
            let (a, b) = (own.benchmark().to_array(), back.benchmark().to_array());
            for (k, (x, y)) in a.iter().zip(b).enumerate() {
                // Exact within a description, to rounding across one.
                let same = own.format() == back.format();
                assert!(
                    if same {
                        x.to_bits() == y.to_bits()
                    } else {
                        (x - y).abs() <= 1e-15 * x.abs().max(1.0)
                    },
                    "{} design {index} --to {to}: parameter {k}: {x} vs {y}",
                    results.display()
                );
            }
        }
    }
}

#[test]
fn a_rider_is_exported_combined_with_the_rear_frame() {
    let dir = tempfile::tempdir().unwrap();
    let data = root().join("tests/data/bicycleparameters");
    let body = format!(
        "rider = {:?}\n[[axis]]\nparam = \"c\"\nvalues = [0.06, 0.08]\n[analysis]\nmargins = true\n",
        data.join("JasonBrowserBenchmark.txt").display()
    );
    let results = run_study(
        dir.path(),
        "ridden",
        &data.join("BrowserBenchmark.txt"),
        &body,
    );
    check_rows(&results, dir.path(), &[0, 1], "benchmark");
    let bare = Bike::load(data.join("BrowserBenchmark.txt")).unwrap();
    let exported = Bike::load(dir.path().join("ridden-1.toml")).unwrap();
    assert!(
        exported.benchmark().mB > bare.benchmark().mB + 70.0,
        "the rider's 72 kg are in mB"
    );
    // A manifest of an earlier whipple, without the rider's text: the file on disk, with a note.
    let manifest = results.join("manifest.json");
    let mut m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&manifest).unwrap()).unwrap();
    m.as_object_mut().unwrap().remove("rider");
    std::fs::write(&manifest, serde_json::to_string(&m).unwrap()).unwrap();
    let out = ok(design(&results, &["1"]));
    assert!(
        out.stderr_text()
            .contains("manifest.json records no rider file"),
        "{}",
        out.stderr_text()
    );
    assert_eq!(
        out.stdout_text(),
        std::fs::read_to_string(dir.path().join("ridden-1.toml")).unwrap()
    );
}

#[test]
fn the_recorded_bike_is_used_not_the_file_as_it_is_now() {
    let dir = tempfile::tempdir().unwrap();
    let bike = dir.path().join("bike.toml");
    std::fs::copy(root().join("bikes/benchmark.toml"), &bike).unwrap();
    let results = run_study(dir.path(), "grid3", &bike, GRID);
    let before = ok(design(&results, &["4"])).stdout_text();
    // The bike file changes after the run (and then disappears): the design does not.
    let changed = std::fs::read_to_string(&bike)
        .unwrap()
        .replace("w = 1.02", "w = 1.2");
    assert_ne!(changed, std::fs::read_to_string(&bike).unwrap());
    std::fs::write(&bike, changed).unwrap();
    assert_eq!(ok(design(&results, &["4"])).stdout_text(), before);
    std::fs::remove_file(&bike).unwrap();
    assert_eq!(ok(design(&results, &["4"])).stdout_text(), before);
    check_rows(&results, dir.path(), &[4], "benchmark");
}

#[track_caller]
fn refused(results: &Path, args: &[&str], parts: &[&str]) {
    let out = design(results, args);
    let err = out.stderr_text();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(out.stdout.is_empty(), "{args:?}");
    assert!(!err.contains("panicked"), "{err}");
    for p in parts {
        assert!(err.contains(p), "{args:?}: `{p}` not in {err}");
    }
}

#[test]
fn bad_input_is_a_clear_error_with_exit_status_2() {
    let dir = tempfile::tempdir().unwrap();
    let results = run_study(
        dir.path(),
        "grid3",
        &root().join("bikes/benchmark.toml"),
        GRID,
    );
    let folder = results.display().to_string();
    refused(
        &results,
        &["9"],
        &[&folder, "design 9 is out of range", "the run has 9 designs"],
    );
    refused(&results, &["18446744073709551615"], &["out of range"]);
    refused(&results, &["-1"], &["must be a design index"]);
    refused(&results, &["x"], &["must be a design index"]);
    refused(&results, &["search:0"], &[&folder, "no search table"]);
    refused(
        &results,
        &["0", "--to", "yaml"],
        &[
            "invalid value 'yaml'",
            "benchmark, jbike6, jbini, bicycleparameters",
        ],
    );
    refused(
        &results,
        &["0", "--precision", "jbike6"],
        &["applies only to `--to jbini`"],
    );
    let missing = dir.path().join("nowhere");
    refused(&missing, &["0"], &["nowhere: no such results folder"]);
    // Not a finished run: an empty folder, one with only partial/, a file.
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    refused(
        &empty,
        &["0"],
        &[
            "empty: not the results of a finished run",
            "no manifest.json",
        ],
    );
    std::fs::create_dir(empty.join("partial")).unwrap();
    refused(&empty, &["0"], &["unfinished run in partial/"]);
    refused(&dir.path().join("grid3.toml"), &["0"], &["not a folder"]);
    // A manifest that is not whipple's.
    std::fs::write(empty.join("manifest.json"), "{\"tool\": 1}").unwrap();
    refused(&empty, &["0"], &["manifest.json: not a whipple manifest"]);
}

/// The text of a command's output streams.
trait Text {
    fn stdout_text(&self) -> String;
    fn stderr_text(&self) -> String;
}

impl Text for Output {
    fn stdout_text(&self) -> String {
        String::from_utf8_lossy(&self.stdout).into_owned()
    }
    fn stderr_text(&self) -> String {
        String::from_utf8_lossy(&self.stderr).into_owned()
    }
}
