//! Nothing at the edges of the inputs hangs, aborts or says something false: a study axis of 10⁹ or
//! 10¹⁰ values, a bike diagram of absurd sizes, ranges with steps below rounding, a results folder
//! that is a file.

use crate::support::{root, whipple};
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Runs `cmd` to its end, failing the test if it is still running after `secs` (a hang, not a timing).
#[track_caller]
fn within(mut cmd: Command, secs: u64) -> Output {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(secs) {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("{cmd:?} still running after {secs} s");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    child.wait_with_output().unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A study of the benchmark bike over trail (`count` values), steer-axis tilt and mH, plotted at
/// `c = at`.
fn long_study(dir: &Path, count: u64, at: f64) -> std::path::PathBuf {
    let bike = root().join("bikes/benchmark.toml");
    let text = format!(
        "name = \"long\"\nbike = {:?}\n\
         [[axis]]\nparam = \"c\"\nlinspace = {{ from = 0.0, to = 0.2, count = {count} }}\n\
         [[axis]]\nparam = \"lam_deg\"\nvalues = [0.0, 9.0]\n\
         [[axis]]\nparam = \"mH\"\nvalues = [2.0, 3.0]\n\
         [[plot]]\nkind = \"map\"\nx = \"lam_deg\"\ny = \"mH\"\nat = {{ c = {at:?} }}\n",
        bike.to_str().unwrap()
    );
    let path = dir.join(format!("long-{count}-{at}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn an_axis_of_ten_billion_values_is_refused_by_the_design_limit_not_aborted() {
    let dir = tempfile::tempdir().unwrap();
    let study = long_study(dir.path(), 10_000_000_000, 0.1);
    for cmd in ["check", "run"] {
        let mut c = whipple();
        c.arg(cmd).arg(&study).args(["--max-designs", "1000"]);
        if cmd == "run" {
            c.arg("--out").arg(dir.path().join("out"));
        }
        let out = within(c, 20);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{cmd}: {err}");
        assert!(
            err.contains("40000000000 designs, above the limit of 1000"),
            "{cmd}: {err}"
        );
    }
}

#[test]
fn an_axis_of_a_billion_values_is_checked_without_listing_them() {
    let dir = tempfile::tempdir().unwrap();
    let mut c = whipple();
    c.arg("check")
        .arg(long_study(dir.path(), 1_000_000_000, 0.1))
        .args(["--max-designs", "10000000000"]);
    let out = within(c, 20);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("plots       1"));
    // A plot's `at` off the axis still names the nearest value, found by index.
    let mut c = whipple();
    c.arg("check")
        .arg(long_study(dir.path(), 1_000_000_000, 0.3))
        .args(["--max-designs", "10000000000"]);
    let out = within(c, 20);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("not a value of the axis of `c` (the nearest is 0.2; the axis: 0, ")
            && err.contains("0.2 (1000000000 values))"),
        "{err}"
    );
}

#[test]
fn a_bike_of_absurd_sizes_is_drawn_out_of_scale_and_said_so() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("bikes/benchmark.toml")).unwrap();
    let mut huge = String::new();
    for line in text.lines() {
        let line = match line.split_whitespace().next() {
            Some("mB") => "mB = 1e50",
            Some("rR") => "rR = 1e30",
            Some("IBxx") => "IBxx = 1e40",
            _ => line,
        };
        huge.push_str(line);
        huge.push('\n');
    }
    let bike = dir.path().join("huge.toml");
    std::fs::write(&bike, huge).unwrap();
    let png = dir.path().join("huge.png");
    let mut c = whipple();
    c.args(["plot", "bike"]).arg(&bike).arg("--out").arg(&png);
    let out = within(c, 60);
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("warning: drawn out of scale, at 10.2 m (10 wheelbases): the rear wheel's radius (1.000e30 m)"),
        "{err}"
    );
    assert!(image::open(&png).unwrap().width() == 1200);
}

/// `whipple check` of a study over trail by `range = { from = 0.0, to = 0.2, step = STEP }`.
fn check_range(step: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let bike = root().join("bikes/benchmark.toml");
    let study = dir.path().join("r.toml");
    let text = format!(
        "name = \"r\"\nbike = {:?}\n[[axis]]\nparam = \"c\"\n\
         range = {{ from = 0.0, to = 0.2, step = {step} }}\n",
        bike.to_str().unwrap()
    );
    std::fs::write(&study, text).unwrap();
    let out = whipple().arg("check").arg(&study).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    stderr(&out)
}

#[test]
fn a_step_below_rounding_says_so_with_a_short_count() {
    let err = check_range("1e-300");
    assert!(
        err.contains(
            "`axis[0].range.step` = 1e-300: the step is below the rounding of the values \
             (0.2 + step rounds to 0.2, so values would repeat); the range would have about \
             2.000e299 values"
        ),
        "{err}"
    );
    let err = check_range("5e-324");
    assert!(
        err.contains("the step is below the rounding of the values")
            && err.contains("more values than a float can count")
            && !err.contains("goes away"),
        "{err}"
    );
    // A step of the wrong sign does go away from `to`, written short.
    let err = check_range("-1e-300");
    assert!(
        err.contains("empty range: the step -1e-300 goes away from `to`"),
        "{err}"
    );
}

#[test]
fn a_results_folder_that_is_a_file_is_named_as_such() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("results");
    std::fs::write(&file, "not a folder").unwrap();
    for out in [file.clone(), file.join("smoke")] {
        let o = whipple()
            .arg("run")
            .arg(root().join("studies/smoke.toml"))
            .arg("--out")
            .arg(&out)
            .arg("--quiet")
            .output()
            .unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains(&format!(
                "error: {}: the output of `run` (--out) must be a folder, and this is a file",
                file.display()
            )) && !err.contains("os error"),
            "{err}"
        );
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a folder");
}
