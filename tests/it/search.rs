//! `[search]`: Nelder–Mead from the best designs of a sample or grid. The trace improves
//! monotonically, its rows and its `best/` bikes are designs that `analyze` reproduces to the last
//! digit, it does not depend on the thread count, it survives a kill, and bad tables are errors.

use std::path::Path;

use crate::support::{benchmark_study, csv_maps, ok, read, run_study, whipple};

/// The benchmark bike over trail and tilt: a Sobol sample with a search for the widest stable speed
/// range and one for the lowest weave speed.
const BODY: &str = "[sample]\nmethod = \"sobol\"\ncount = 64\nseed = 3\n\
    [[axis]]\nparam = \"c\"\nuniform = { from = 0.0, to = 0.15 }\n\
    [[axis]]\nparam = \"lam_deg\"\nuniform = { from = 5.0, to = 30.0 }\n\
    [[axis]]\nparam = \"mH\"\nvalues = [4.0]\n\
    [analysis]\nmargins = true\n\
    [[search]]\nobjective = \"maximize stable_width\"\nstarts = 3\nbudget = 150\n\
    [[search]]\nobjective = \"minimize weave_speed\"\nstarts = 2\nbudget = 100\n";

fn run(study: &Path, out: &Path, args: &[&str]) -> String {
    String::from_utf8_lossy(&run_study(study, out, args).stderr).into_owned()
}

/// `analyze --format json` of a bike file: its margins (or speeds) by key.
fn analyzed(bike: &Path, key: &str) -> f64 {
    let out = ok(whipple()
        .arg("analyze")
        .arg(bike)
        .args(["--format", "json"])
        .output()
        .unwrap());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let found = v
        .get(key)
        .or_else(|| v["margins"].get(key))
        .or_else(|| v["critical_speeds"].get(key))
        .unwrap_or_else(|| panic!("no {key} in {v}"));
    found.as_f64().unwrap()
}

#[test]
fn a_search_improves_monotonically_and_its_rows_are_designs_analyze_reproduces() {
    let dir = tempfile::tempdir().unwrap();
    let s = benchmark_study(dir.path(), "s", BODY);
    let out = dir.path().join("out");
    let printed = run(&s, &out, &[]);
    assert!(
        printed.contains("search: maximize stable_width from 3 starts")
            && printed.contains("1. stable_width = "),
        "{printed}"
    );
    let trace = csv_maps(&out.join("search.csv"));
    let designs = csv_maps(&out.join("designs.csv"));
    let f = |r: &std::collections::HashMap<String, String>, k: &str| -> f64 {
        r[k].parse().unwrap_or(f64::NAN)
    };
    // Per search and start: the objective never gets worse; the start is the design it names.
    for w in trace.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if a["search"] == b["search"] && a["start"] == b["start"] {
            let (x, y) = (f(a, "objective"), f(b, "objective"));
            match a["search"].as_str() {
                "0" => assert!(y >= x, "{a:?} then {b:?}"),
                _ => assert!(y <= x, "{a:?} then {b:?}"),
            }
        }
    }
    let mut improved = 0;
    for (i, r) in trace.iter().enumerate() {
        if r["status"] == "start" {
            let d = &designs[r["start_design"].parse::<usize>().unwrap()];
            for k in ["c", "lam_deg", "mH"] {
                assert_eq!(r[k], d[k], "row {i}: {k}");
            }
            let col = if r["search"] == "0" {
                "stable_width"
            } else {
                "weave_speed"
            };
            assert_eq!(r["objective"], d[col], "row {i}");
        }
        improved += usize::from(r["status"] == "improved");
    }
    assert!(improved > 3, "the search never improved");
    // The starts are the best designs of the table, best first.
    let mut widths: Vec<f64> = designs.iter().map(|d| f(d, "stable_width")).collect();
    widths.sort_by(|a, b| b.total_cmp(a));
    let starts: Vec<f64> = trace
        .iter()
        .filter(|r| r["status"] == "start" && r["search"] == "0")
        .map(|r| f(r, "objective"))
        .collect();
    assert_eq!(starts, widths[..3]);
    // A row exported with `design` is the design analyze reproduces, to the last digit.
    let last = trace
        .iter()
        .rposition(|r| r["search"] == "0" && r["status"] != "start")
        .unwrap();
    let bike = dir.path().join("row.toml");
    ok(whipple()
        .arg("design")
        .arg(&out)
        .arg(format!("search:{last}"))
        .arg("--out")
        .arg(&bike)
        .output()
        .unwrap());
    assert_eq!(
        analyzed(&bike, "stable_width"),
        f(&trace[last], "objective"),
        "row {last}"
    );
    // And it is better than every design of the sample.
    assert!(f(&trace[last], "objective") >= widths[0]);
}

#[test]
fn every_best_bike_reproduces_its_row_and_the_manifest() {
    let dir = tempfile::tempdir().unwrap();
    let s = benchmark_study(dir.path(), "s", BODY);
    let out = dir.path().join("out");
    run(&s, &out, &["--quiet"]);
    let m: serde_json::Value = serde_json::from_slice(&read(&out.join("manifest.json"))).unwrap();
    let trace = csv_maps(&out.join("search.csv"));
    let searches = m["searches"].as_array().unwrap();
    assert_eq!(searches.len(), 2);
    for (s, key) in searches.iter().zip(["stable_width", "weave_speed"]) {
        let best = s["best"].as_array().unwrap();
        assert!(!best.is_empty());
        for b in best {
            let file = out.join(b["file"].as_str().unwrap());
            assert!(
                file.starts_with(out.join("best").join(format!(
                    "{}-{key}",
                    if key == "stable_width" {
                        "maximize"
                    } else {
                        "minimize"
                    }
                ))),
                "{}",
                file.display()
            );
            let objective = b["objective"].as_f64().unwrap();
            assert_eq!(analyzed(&file, key), objective, "{}", file.display());
            let row = &trace[b["search_row"].as_u64().unwrap() as usize];
            assert_eq!(row["objective"].parse::<f64>().unwrap(), objective);
        }
        // Ranked, best first.
        let values: Vec<f64> = best
            .iter()
            .map(|b| b["objective"].as_f64().unwrap())
            .collect();
        let mut sorted = values.clone();
        if key == "stable_width" {
            sorted.sort_by(|a, b| b.total_cmp(a));
        } else {
            sorted.sort_by(f64::total_cmp);
        }
        assert_eq!(values, sorted);
    }
    assert!(
        m["tables"]
            .as_array()
            .unwrap()
            .iter()
            .any(|t| t == "search.arrow")
    );
    // The best designs are checked with the tables: by --verify, and by every rerun.
    let verify = ok(whipple()
        .arg("run")
        .arg(&s)
        .arg("--out")
        .arg(&out)
        .arg("--verify")
        .output()
        .unwrap());
    let listed = String::from_utf8_lossy(&verify.stdout);
    assert!(
        listed.contains("best/maximize-stable_width/1.toml: ok"),
        "{listed}"
    );
    std::fs::remove_file(out.join("best/minimize-weave_speed/1.toml")).unwrap();
    let rerun = whipple()
        .arg("run")
        .arg(&s)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&rerun.stderr);
    assert_eq!(rerun.status.code(), Some(2), "{err}");
    assert!(
        err.contains("best/minimize-weave_speed/1.toml is damaged (missing"),
        "{err}"
    );
    assert!(out.join("search.csv").exists(), "nothing is removed");
}

#[test]
fn the_search_is_the_same_on_one_and_two_threads_and_after_a_kill_while_searching() {
    let dir = tempfile::tempdir().unwrap();
    let s = benchmark_study(dir.path(), "s", BODY);
    let (a, b, c) = (
        dir.path().join("a"),
        dir.path().join("b"),
        dir.path().join("c"),
    );
    run(&s, &a, &["--quiet", "--threads", "1"]);
    run(&s, &b, &["--quiet", "--threads", "2"]);
    // Killed (SIGABRT, as a kill) at each write step in turn, then run again.
    let mut stopped_at_search = false;
    for k in 1..12 {
        let _ = std::fs::remove_dir_all(&c);
        let killed = whipple()
            .arg("run")
            .arg(&s)
            .arg("--out")
            .arg(&c)
            .arg("--quiet")
            .env("WHIPPLE_TEST_ABORT_AT_STEP", k.to_string())
            .output()
            .unwrap();
        if killed.status.success() {
            break;
        }
        // Every chunk done (the study has one), the search tables not yet written.
        let log = std::fs::read_to_string(c.join("partial/progress.log")).unwrap_or_default();
        stopped_at_search |= log.lines().count() == 1 && !c.join("partial/search.csv").exists();
        run(&s, &c, &["--quiet"]);
        for t in [
            "search.arrow",
            "search.csv",
            "designs.csv",
            "best/maximize-stable_width/1.toml",
        ] {
            assert!(
                read(&a.join(t)) == read(&c.join(t)),
                "{t} after a stop at step {k}"
            );
        }
        assert!(!c.join("partial").exists());
    }
    assert!(
        stopped_at_search,
        "no stop fell between the last chunk and the search"
    );
    for t in [
        "search.arrow",
        "search.csv",
        "best/minimize-weave_speed/1.toml",
    ] {
        assert!(read(&a.join(t)) == read(&b.join(t)), "{t}: threads differ");
    }
    // --fresh removes the best designs of the last run with the rest.
    run(&s, &a, &["--quiet", "--fresh"]);
    assert!(a.join("best/maximize-stable_width/1.toml").exists());
}

#[test]
fn a_bad_search_is_an_error_naming_the_line_and_rule() {
    let dir = tempfile::tempdir().unwrap();
    let sample = "[sample]\nmethod = \"random\"\ncount = 8\n\
        [[axis]]\nparam = \"c\"\nuniform = { from = 0.0, to = 0.1 }\n";
    let cases = [
        (
            "objective = \"maximize stable_widht\"",
            "did you mean `stable_width`?",
        ),
        (
            "objective = \"maximize max_stability\"",
            "it needs `[analysis] margins = true`",
        ),
        (
            "objective = \"largest stable_width\"",
            "starts with `maximize` or `minimize`",
        ),
        (
            "objective = \"stable_width\"",
            "write `maximize NAME` or `minimize NAME`",
        ),
        (
            "objective = \"maximize stable_width\"\nstarts = 0",
            "from 1 to 10000",
        ),
        (
            "objective = \"maximize stable_width\"\nmethod = \"bfgs\"",
            "\"nelder-mead\"",
        ),
        (
            "objective = \"maximize stable_width\"\nbudgett = 4",
            "unknown key",
        ),
    ];
    for (search, rule) in cases {
        let path = benchmark_study(dir.path(), "bad", &format!("{sample}[search]\n{search}\n"));
        let out = whipple().arg("check").arg(&path).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{search}\n{err}");
        assert!(err.contains("bad.toml:"), "{err}");
        assert!(err.contains(rule), "wanted {rule:?} in\n{err}");
    }
    // Two searches of one objective.
    let twice = "[[search]]\nobjective = \"maximize stable_width\"\n\
        [[search]]\nobjective = \"maximize stable_width\"\n";
    let path = benchmark_study(dir.path(), "bad", &format!("{sample}{twice}"));
    let out = whipple().arg("check").arg(&path).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("the same objective as the search at line"),
        "{err}"
    );
    // Nothing continuous to search.
    let grid = "[[axis]]\nparam = \"c\"\nvalues = [0.0, 0.1]\n[search]\nobjective = \"maximize stable_width\"\n";
    let path = benchmark_study(dir.path(), "bad", grid);
    let out = whipple().arg("check").arg(&path).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("nothing to search"), "{err}");
}

#[test]
fn starts_read_from_a_csv_only_table_are_those_of_an_arrow_table() {
    let dir = tempfile::tempdir().unwrap();
    let arrow = benchmark_study(dir.path(), "a", BODY);
    let csv = benchmark_study(
        dir.path(),
        "c",
        &format!("{BODY}[output]\nformats = [\"csv\"]\n"),
    );
    let (a, c) = (dir.path().join("a"), dir.path().join("c"));
    run(&arrow, &a, &["--quiet"]);
    run(&csv, &c, &["--quiet"]);
    assert!(a.join("designs.arrow").exists() && !c.join("designs.arrow").exists());
    assert!(read(&a.join("search.csv")) == read(&c.join("search.csv")));
}

#[test]
fn an_axis_whose_first_parameter_is_fixed_starts_each_search_at_its_design() {
    // `xH` does not move on this axis, `c` does: the coordinate is c's. Before, every start began at
    // the axis's `from` end (0/0 read as 0) and the starts' traces were one.
    let dir = tempfile::tempdir().unwrap();
    let body = "[[axis]]\nparams = [\"xH\", \"c\"]\n\
        linspace = { from = [0.9, 0.0], to = [0.9, 0.16], count = 9 }\n\
        [search]\nobjective = \"maximize stable_width\"\nstarts = 3\nbudget = 200\n";
    let s = benchmark_study(dir.path(), "s", body);
    let out = dir.path().join("out");
    run(&s, &out, &["--quiet"]);
    let trace = csv_maps(&out.join("search.csv"));
    let of = |start: &str| -> Vec<String> {
        trace
            .iter()
            .filter(|r| r["start"] == start && r["status"] != "start")
            .map(|r| r["c"].clone())
            .collect()
    };
    assert_ne!(of("1"), of("2"), "two starts took the same steps");
    // Each start's first step is within a simplex step (0.05 of the axis: 0.008 m) of its design.
    for start in ["0", "1", "2"] {
        let first = trace.iter().find(|r| r["start"] == start).unwrap();
        let c0: f64 = first["c"].parse().unwrap();
        if let Some(next) = trace
            .iter()
            .find(|r| r["start"] == start && r["status"] == "improved")
        {
            let c1: f64 = next["c"].parse().unwrap();
            assert!((c1 - c0).abs() <= 0.016, "start {start}: {c0} then {c1}");
        }
    }
}

#[test]
fn optima_on_two_values_of_a_values_axis_are_two() {
    let dir = tempfile::tempdir().unwrap();
    let body = "[sample]\nmethod = \"random\"\ncount = 40\nseed = 1\n\
        [[axis]]\nparam = \"c\"\nuniform = { from = 0.02, to = 0.16 }\n\
        [[axis]]\nparam = \"lam_deg\"\nvalues = [10.0, 18.0]\n\
        [search]\nobjective = \"maximize stable_width\"\nstarts = 80\nbudget = 60\n";
    let s = benchmark_study(dir.path(), "s", body);
    let out = dir.path().join("out");
    run(&s, &out, &["--quiet"]);
    let m: serde_json::Value = serde_json::from_slice(&read(&out.join("manifest.json"))).unwrap();
    let tilts: Vec<f64> = m["searches"][0]["best"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["values"][1].as_f64().unwrap())
        .collect();
    assert!(tilts.contains(&10.0) && tilts.contains(&18.0), "{tilts:?}");
}
