//! A study's `[analysis] nonlinear` and `basin` columns against simulations run here.

use crate::support::{benchmark_study, csv_maps, root, run_study, run_unchecked, stderr};
use whipple::bike::Bike;
use whipple::control::simulate::Simulation;
use whipple::nonlinear::Whipple;
use whipple::nonlinear::simulate::{End, Tolerances, index, simulate};

/// The recovery rule computed here from a run's samples: not fallen, and |lean| within a tenth of
/// its largest over the last tenth of the run.
fn recovers(model: &Whipple, speed: f64, lean_rate: f64) -> bool {
    let sim = Simulation {
        speed,
        initial: [0.0, 0.0, lean_rate, 0.0],
        duration: 10.0,
        step: 0.01,
        ..Default::default()
    };
    let Ok(run) = simulate(model, &sim, Tolerances::STUDY) else {
        return false;
    };
    if run.end != End::Completed {
        return false;
    }
    let lean: Vec<f64> = run.states.iter().map(|y| y[index::ROLL].abs()).collect();
    let peak = lean.iter().copied().fold(0.0, f64::max);
    run.t
        .iter()
        .zip(&lean)
        .filter(|(t, _)| **t >= 9.0)
        .all(|(_, l)| *l <= 0.1 * peak)
}

#[test]
fn recovery_and_basin_columns_are_true_of_their_designs() {
    let dir = tempfile::tempdir().unwrap();
    let study = benchmark_study(
        dir.path(),
        "basin",
        r#"
[[axis]]
param = "c"
values = [0.08, 0.12]
[analysis]
nonlinear = { speed = 4.6, initial = { lean_rate = 0.5 }, duration = 10 }
basin = { speed = 4.6, direction = "lean_rate", tolerance = 0.01 }
[output]
formats = ["csv"]
"#,
    );
    let out = dir.path().join("out");
    run_study(&study, &out, &["--quiet"]);
    let rows = csv_maps(&out.join("designs.csv"));
    let base = Bike::load(root().join("bikes/benchmark.toml")).unwrap();
    for row in &rows {
        let c: f64 = row["c"].parse().unwrap();
        let mut b = base.benchmark();
        b.c = c;
        let model = Whipple::new(&b);
        let recovered = recovers(&model, 4.6, 0.5);
        assert_eq!(
            row["nonlinear_recovers"],
            if recovered { "1" } else { "0" },
            "c = {c}"
        );
        let kick: f64 = row["basin_kick"].parse().unwrap();
        if kick > 0.0 {
            assert!(
                recovers(&model, 4.6, kick),
                "c = {c}: the basin's kick {kick} must recover"
            );
        }
        assert!(
            !recovers(&model, 4.6, kick + 0.01),
            "c = {c}: {kick} + tolerance must not"
        );
    }
    // The benchmark bicycle is self-stable at 4.6 m/s: it recovers, from kicks up to about 2.4
    // rad/s; with 0.12 m of trail its weave speed is 4.70 m/s, so it does not, from any kick.
    assert_eq!(rows[0]["nonlinear_recovers"], "1");
    assert!(rows[0]["basin_kick"].parse::<f64>().unwrap() > 1.0);
    assert_eq!(rows[1]["nonlinear_recovers"], "0");
    assert_eq!(rows[1]["basin_kick"], "0.0");
}

#[test]
fn bad_nonlinear_keys_are_named() {
    let dir = tempfile::tempdir().unwrap();
    for (body, needle) in [
        (
            "nonlinear = { speed = 4.6, initial = { lean_rate = 0.5 }, duration = 10, band = 2 }",
            "band",
        ),
        (
            "nonlinear = { speed = 4.6, initial = { lean = 2 }, duration = 10 }",
            "initial lean",
        ),
        (
            "nonlinear = { speed = 4.6, initial = { lean_rate = 0.5 } }",
            "duration",
        ),
        ("basin = { speed = 4.6, direction = \"yaw\" }", "direction"),
        (
            "basin = { speed = 4.6, direction = \"lean\", max = 2 }",
            "max",
        ),
        ("basin = { speed = 4.6, tolerance = 20 }", "tolerance"),
    ] {
        let study = benchmark_study(dir.path(), "bad", &format!("[analysis]\n{body}\n"));
        let o = run_unchecked(&study, &dir.path().join("out"), &[]);
        assert_eq!(o.status.code(), Some(2), "{body}");
        let e = stderr(&o);
        assert!(
            e.contains("bad.toml:4") && e.contains(needle),
            "{body}: {e}"
        );
        assert!(!e.contains("panicked"), "{e}");
    }
}
