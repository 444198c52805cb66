//! A study's `[analysis] control` and `[analysis] simulate` columns: each design's row against
//! `whipple control` and `whipple simulate` of the same design exported by `whipple design`, and the
//! errors of bad keys.

use crate::support::{benchmark_study, csv_maps, ok, run_study, run_unchecked, stderr, whipple};
use std::path::Path;

const BODY: &str = r#"
[[axis]]
param = "c"
values = [0.0, 0.02, 0.08, 0.2]

[[axis]]
param = "lam_deg"
values = [18.0, 30.0]

[analysis]
control = { speed = 4.6, input = "steer-torque", output = "lean", lean_acceleration_torque = true }
simulate = { speed = 4.6, initial = { lean_rate = 0.5 }, duration = 10.0 }
"#;

fn f(row: &std::collections::HashMap<String, String>, key: &str) -> Option<f64> {
    let s = &row[key];
    (!s.is_empty()).then(|| s.parse().unwrap())
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = ok(whipple().args(args).output().unwrap());
    serde_json::from_slice(&o.stdout).unwrap()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1e-300)
}

#[test]
fn the_columns_are_those_of_control_and_simulate_for_each_design() {
    let dir = tempfile::tempdir().unwrap();
    let study = benchmark_study(dir.path(), "ctl", BODY);
    let out = dir.path().join("out");
    run_study(&study, &out, &["--quiet"]);
    let rows = csv_maps(&out.join("designs.csv"));
    assert_eq!(rows.len(), 8);
    let mut decays = 0;
    for row in &rows {
        assert_eq!(row["status"], "ok");
        let i = &row["design"];
        let bike = dir.path().join(format!("d{i}.toml"));
        let o = out.to_str().unwrap();
        ok(whipple()
            .args(["design", o, i, "--out", bike.to_str().unwrap()])
            .output()
            .unwrap());
        let b = bike.to_str().unwrap();
        let c = json(&["control", b, "--speed", "4.6", "--format", "json"]);
        let rhp = c["right_half_plane_zeros"].as_array().unwrap().len() as f64;
        assert_eq!(f(row, "rhp_zeros"), Some(rhp), "design {i}");
        let real: Vec<f64> = c["zeros"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|z| z["im"].as_f64() == Some(0.0))
            .map(|z| z["re"].as_f64().unwrap())
            .collect();
        let largest = real.iter().copied().reduce(f64::max);
        // serde_json reads a float to within an ulp or so (without its `float_roundtrip`).
        let same = |a: Option<f64>, b: Option<f64>, what: &str| match (a, b) {
            (Some(a), Some(b)) => assert!(close(a, b, 1e-14), "design {i} {what}: {a} {b}"),
            (a, b) => assert_eq!(a, b, "design {i} {what}"),
        };
        same(f(row, "largest_real_zero"), largest, "largest real zero");
        same(f(row, "dc_gain"), c["dc_gain"].as_f64(), "dc gain");
        same(f(row, "weave_period"), c["weave_period"].as_f64(), "period");
        let lag = c["weave_phase_lag_deg"].as_f64().map(f64::to_radians);
        same(f(row, "weave_phase_lag"), lag, "phase lag");
        // The torque's step leans the bike at 1 rad/s² at once: φ̈(0⁺) of `simulate`'s response,
        // by a difference of its first lean rates.
        let t = f(row, "lean_acceleration_torque").unwrap();
        let torque = format!("steer=step:{t}");
        let s = simulate(
            b,
            &["--torque", &torque, "--duration", "1e-6", "--step", "1e-8"],
        );
        let phidot = (s[1][3] - s[0][3]) / (s[1][0] - s[0][0]);
        assert!(close(phidot, 1.0, 1e-4), "design {i}: {phidot}");
        // The kick: a fine `simulate` table of the same response.
        let s = simulate(
            b,
            &[
                "--initial",
                "lean-rate=0.5",
                "--duration",
                "10",
                "--step",
                "0.0005",
            ],
        );
        let peak = s.iter().map(|r| r[1].abs()).fold(0.0, f64::max);
        let want_peak = f(row, "lean_peak").unwrap();
        assert!(peak <= want_peak * (1.0 + 1e-12) && close(peak, want_peak, 1e-6));
        let last = s.last().unwrap();
        assert_eq!(last[0], 10.0);
        assert!(
            close(f(row, "final_lean").unwrap(), last[1], 1e-9),
            "design {i}"
        );
        let above = s
            .iter()
            .rev()
            .find(|r| r[1].abs() > 0.5 * want_peak)
            .unwrap()[0];
        let d = f(row, "lean_decays").unwrap();
        let analyze = json(&["analyze", b, "--format", "json"]);
        let stable_at = analyze["stable_intervals"]
            .as_array()
            .unwrap()
            .iter()
            .any(|iv| iv["from"].as_f64().unwrap() < 4.6 && iv["to"].as_f64().unwrap() > 4.6);
        match f(row, "lean_halving_time") {
            Some(th) => {
                assert!(stable_at && d == 1.0, "design {i}");
                assert!(
                    th >= above && th <= above + 0.0005,
                    "design {i}: {th} {above}"
                );
            }
            None => {
                assert_eq!(d, 0.0, "design {i}");
                // Unstable at 4.6 m/s, or above half the peak after 10 s.
                let on = simulate(
                    b,
                    &[
                        "--initial",
                        "lean-rate=0.5",
                        "--duration",
                        "200",
                        "--step",
                        "0.01",
                    ],
                );
                let after = on
                    .iter()
                    .any(|r| r[0] >= 10.0 && r[1].abs() > 0.5 * want_peak);
                assert!(!stable_at || after, "design {i}");
            }
        }
        decays += d as u32;
    }
    // The benchmark bike's neighbours recover; a vertical steer axis with trail 0 does not.
    assert!(decays > 0 && decays < 8, "{decays}");
}

/// `whipple simulate BIKE ARGS… --format csv` as rows of numbers.
fn simulate(bike: &str, args: &[&str]) -> Vec<Vec<f64>> {
    let o = ok(whipple()
        .args(["simulate", bike, "--speed", "4.6", "--format", "csv"])
        .args(args)
        .output()
        .unwrap());
    let text = String::from_utf8(o.stdout).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[..5], ["t", "phi", "delta", "phidot", "deltadot"]);
    lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

#[test]
fn the_dc_gain_carries_the_unit_of_its_output_over_its_input() {
    let dir = tempfile::tempdir().unwrap();
    let body = "[[axis]]\nparam = \"c\"\nvalues = [0.08]\n[analysis]\ncontrol = { speed = 5.0, input = \"steer-angle\", output = \"lean-rate\" }\n";
    let study = benchmark_study(dir.path(), "unit", body);
    let out = dir.path().join("out");
    run_study(&study, &out, &["--quiet"]);
    let file = std::fs::File::open(out.join("designs.arrow")).unwrap();
    let reader = arrow_ipc::reader::FileReader::try_new(file, None).unwrap();
    let schema = reader.schema();
    let unit = schema.field_with_name("dc_gain").unwrap().metadata()["unit"].clone();
    assert_eq!(unit, "(rad/s)/rad");
    assert!(schema.field_with_name("lean_acceleration_torque").is_err());
    assert!(schema.field_with_name("lean_peak").is_err());
}

fn refused(dir: &Path, analysis: &str, want: &[&str]) {
    let study = benchmark_study(
        dir,
        "bad",
        &format!("[[axis]]\nparam = \"c\"\nvalues = [0.08]\n[analysis]\n{analysis}\n"),
    );
    let o = run_unchecked(&study, &dir.join("out"), &["--quiet"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{analysis}: {err}");
    assert!(err.contains("bad.toml:7"), "{analysis}: {err}");
    for w in want {
        assert!(err.contains(w), "{analysis}: `{w}` not in {err}");
    }
    assert!(!dir.join("out").exists());
}

#[test]
fn bad_control_and_simulate_keys_are_refused_with_the_rule() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    refused(
        d,
        "control = { speed = 4.6, input = \"steer\" }",
        &["input", "\"steer-torque\""],
    );
    refused(
        d,
        "control = { speed = 4.6, input = \"steer-angle\", output = \"steer\" }",
        &["case A"],
    );
    refused(d, "control = { speed = 1e5 }", &["10000"]);
    refused(d, "control = { input = \"lean-torque\" }", &["speed"]);
    refused(
        d,
        "control = { speed = 4.6, outptu = \"lean\" }",
        &["outptu", "output"],
    );
    refused(
        d,
        "simulate = { speed = 4.6, initial = { lean = 0.0 }, duration = 10 }",
        &["all zero"],
    );
    refused(
        d,
        "simulate = { speed = 4.6, initial = { lean_rate = 0.5 }, duration = 0 }",
        &["duration", "greater than 0"],
    );
    refused(
        d,
        "simulate = { speed = 4.6, initial = { lean_rate = 0.5, lean-rate = 0.5 }, duration = 1 }",
        &["twice"],
    );
    refused(
        d,
        "simulate = { speed = 4.6, initial = { yaw = 0.5 }, duration = 1 }",
        &["yaw"],
    );
}
