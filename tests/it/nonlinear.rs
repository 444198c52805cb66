//! The nonlinear Whipple bicycle against published numbers and the linear engine.

use crate::support::{list, ok, reference, root, whipple};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::f64::consts::PI;
use whipple::benchmark::Benchmark;
use whipple::bike::{Bike, Rider, validate_benchmark};
use whipple::charpoly::CharPoly;
use whipple::dual::Tangent;
use whipple::grid;
use whipple::linear::Matrices;
use whipple::nonlinear::linearize::{self, distance};
use whipple::nonlinear::vec3::V3;
use whipple::nonlinear::{REAR_WHEEL, Torques, Whipple, combine};
use whipple::stability::{self, EndKind};

fn model(name: &str) -> (Whipple, Benchmark) {
    let b = Bike::load(root().join("bikes").join(name))
        .unwrap()
        .benchmark();
    (Whipple::new(&b), b)
}

/// Basu-Mandal et al. (2007), Table 1: the nine second derivatives of the benchmark bicycle at
/// their tabulated state, to 1e-11.
#[test]
fn basu_mandal_table_one() {
    let r = reference("basu_mandal.toml");
    let t = &r["table1"];
    let (q, qd, qdd) = (list(&t["q"]), list(&t["qd"]), list(&t["qdd"]));
    let (model, b) = model("benchmark.toml");
    // Basu-Mandal's coordinates → ours (the reference file's conversions).
    let roll = PI / 2.0 - q[4];
    let steer = -q[6];
    let pitch_table = PI - q[5];
    let (roll_rate, steer_rate) = (-qd[4], -qd[6]);
    let speed = -b.rR * (-qd[5] + -qd[7]);
    let u = [roll_rate, steer_rate, speed];
    let none = Torques {
        lean: 0.0,
        steer: 0.0,
    };
    let m = model.motion(roll, steer, u, none).unwrap();
    assert!(
        (m.pitch - pitch_table).abs() < 1e-12,
        "pitch {} vs {pitch_table}",
        m.pitch
    );
    // Dependent rates: yaw, pitch, wheels.
    assert!(
        (m.rates[0] - -qd[3]).abs() < 1e-12,
        "yaw rate {}",
        m.rates[0]
    );
    assert!(
        (m.rates[1] - -qd[5]).abs() < 1e-12,
        "pitch rate {}",
        m.rates[1]
    );
    assert!(
        (m.spin[0] - -qd[7]).abs() < 1e-12,
        "rear spin {}",
        m.spin[0]
    );
    assert!(
        (m.spin[1] - -qd[8]).abs() < 1e-11,
        "front spin {}",
        m.spin[1]
    );
    // Second derivatives: the rates' time derivatives, by a tangent evaluation moving at the
    // state's rates and accelerations.
    let tan = |x: f64, d: f64| Tangent::new(x, d);
    let mt = model
        .motion(
            tan(roll, roll_rate),
            tan(steer, steer_rate),
            [
                tan(roll_rate, m.accel[0]),
                tan(steer_rate, m.accel[1]),
                tan(speed, m.accel[2]),
            ],
            Torques {
                lean: tan(0.0, 0.0),
                steer: tan(0.0, 0.0),
            },
        )
        .unwrap();
    let yaw_acc = mt.rates[0].d;
    let pitch_acc = mt.rates[1].d;
    // The rear wheel centre's acceleration: its velocity (Y's axes) moving at the same rates, plus
    // Y's turning; Y is the ground frame at yaw 0. Basu-Mandal's axes are (−x, y, −z).
    let (_, _, part) = model
        .partials(tan(roll, roll_rate), tan(steer, steer_rate))
        .unwrap();
    let ut = [
        tan(roll_rate, m.accel[0]),
        tan(steer_rate, m.accel[1]),
        tan(speed, m.accel[2]),
    ];
    let v = combine(&part.linear[REAR_WHEEL], &ut);
    let vv = V3(v.0.map(|x| x.v));
    let yaw = V3::new(0.0, 0.0, m.rates[0]);
    let a = V3(v.0.map(|x| x.d)) + yaw.cross(vv);
    assert_eq!(q[3], 0.0, "Table 1's yaw is 0: Y is the ground frame");
    let ours = [
        -a.0[0],
        a.0[1],
        -a.0[2],
        -yaw_acc,
        -m.accel[0],
        -pitch_acc,
        -m.accel[1],
        -mt.spin[0].d,
        -mt.spin[1].d,
    ];
    for i in 0..9 {
        eprintln!("{i}: {:e}", ours[i] - qdd[i]);
        assert!(
            (ours[i] - qdd[i]).abs() < 1e-11,
            "coordinate {i}: {} vs Table 1 {}",
            ours[i],
            qdd[i]
        );
    }
}

/// The linearization by dual numbers has the linear engine's eigenvalues (benchmark bicycle).
#[test]
fn upright_eigenvalues_equal_the_linear_engines() {
    let (model, b) = model("benchmark.toml");
    let cp = CharPoly::new(&Matrices::from_benchmark(&b));
    let mut worst = (0.0, 0.0);
    for i in 0..=1000 {
        let v = i as f64 * 0.01;
        let nl = linearize::eigenvalues(&model, v).unwrap();
        let d = distance(&nl, &cp.eigenvalues(v), |s| s.norm().max(1.0));
        if d > worst.0 {
            worst = (d, v);
        }
    }
    eprintln!("worst {worst:?}");
    assert!(
        worst.0 < 1e-10,
        "largest difference {:e} at {} m/s",
        worst.0,
        worst.1
    );
}

// ---------------------------------------------------------------------------------------------------
// The AD linearization against the linear engine, bike by bike, speed by speed.
// ---------------------------------------------------------------------------------------------------

/// The tolerance: relative to the eigenvalue, absolute below |λ| = 1 1/s.
const TOL: f64 = 1e-10;

/// The worst relative distance (as [`TOL`] measures it) between the nonlinear model's linearized
/// eigenvalues and the linear engine's over `speeds`, and its speed; a NaN distance (an eigenvalue
/// that is not a number) is the worst of all.
fn worst(b: &Benchmark, speeds: &[f64]) -> (f64, f64) {
    let model = Whipple::new(b);
    let cp = CharPoly::new(&Matrices::from_benchmark(b));
    let mut worst = (0.0f64, f64::NAN);
    for &v in speeds {
        let nl = linearize::eigenvalues(&model, v)
            .unwrap_or_else(|e| panic!("the nonlinear model at {v} m/s: {e}"));
        let d = distance(&nl, &cp.eigenvalues(v), |s| s.norm().max(1.0));
        if d.is_nan() || d > worst.0 {
            worst = (d, v);
            if d.is_nan() {
                break;
            }
        }
    }
    worst
}

/// 1001 speeds from 0 to 10 m/s.
fn speeds() -> Vec<f64> {
    grid::linspace(0.0, 10.0, 1001)
}

#[track_caller]
fn check_bike(label: &str, b: &Benchmark) -> (f64, f64) {
    let (d, v) = worst(b, &speeds());
    eprintln!("{label}: worst {d:e} at {v} m/s");
    assert!(d <= TOL, "{label}: difference {d:e} at {v} m/s");
    (d, v)
}

/// The shipped bikes, the two-mass-skate among them (wheels of radius zero).
///
/// Measured (relative, absolute below 1 1/s, over the 1001 speeds): benchmark 9.7e-15 at 4.7 m/s,
/// Schwinn Crown 6.5e-15 at 6.7 m/s, two-mass-skate 3.8e-14 at 9.93 m/s. The Schwinn Crown's
/// absolute difference (1/s, as the seed measured it; `whipple analyze bikes/schwinn-crown.toml
/// --nonlinear-check`): at most 4.3e-14 at these speeds (at 9.79 m/s, where the castor eigenvalue is
/// −30 1/s), at most 3.6e-14 at 2001 speeds from 7.9 to 8.1 m/s and 1.4e-14 at the capsize speed
/// 7.9807 m/s itself, where the seed's finite differences (ε = 1e-11) gave just under 1.5e-5.
#[test]
fn ad_eigenvalues_equal_the_linear_engines_on_the_shipped_bikes() {
    for name in ["benchmark.toml", "schwinn-crown.toml", "tms.toml"] {
        let (_, b) = model(name);
        check_bike(name, &b);
    }
}

/// BicycleParameters' measured bicycles (`tests/data/bicycleparameters/<Name>Benchmark.txt`; the
/// `Jason<Bike>` files are the rider alone, which is added to its bicycle as a second case).
#[test]
fn ad_eigenvalues_equal_the_linear_engines_on_bicycleparameters_bikes() {
    let dir = root().join("tests/data/bicycleparameters");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with("Benchmark.txt"))
        .collect();
    names.sort();
    let mut checked = 0;
    for name in &names {
        if let Some(bicycle) = name.strip_prefix("Jason") {
            let rider = Rider::load(dir.join(name)).unwrap();
            let bike = Bike::load(dir.join(bicycle)).unwrap().with_rider(&rider);
            check_bike(name, &bike.benchmark());
        } else {
            check_bike(name, &Bike::load(dir.join(name)).unwrap().benchmark());
        }
        checked += 1;
    }
    assert_eq!(checked, 15, "{names:?}");
}

/// 200 random valid designs, drawn as `tests/it/properties.rs` draws them (a fixed seed), each at
/// the 1001 speeds.
///
/// Measured: the worst is 3.5e-12 at 4.94 m/s, 1.2e-5 m/s from a double root of that design
/// (4.940012 m/s), where two eigenvalues are within 0.005 1/s of each other and rounding moves
/// them by about ε/0.005; of the designs whose worst exceeds 1e-13, all but one are within 0.01
/// m/s of a double root (the other: 5.7e-13 at 5.05 m/s).
#[test]
fn ad_eigenvalues_equal_the_linear_engines_on_random_designs() {
    let mut runner = TestRunner::new_with_rng(
        Config::default(),
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    );
    let strategy = crate::properties::bike();
    let mut checked = 0;
    let mut drawn = 0;
    let mut all = (0.0f64, 0.0);
    while checked < 200 {
        drawn += 1;
        assert!(
            drawn < 1000,
            "only {checked} valid designs in {drawn} draws"
        );
        let b = strategy.new_tree(&mut runner).unwrap().current();
        if validate_benchmark(&b).is_err() {
            continue;
        }
        let (d, v) = worst(&b, &speeds());
        assert!(d <= TOL, "design {b:?}: difference {d:e} at {v} m/s");
        if d > all.0 {
            all = (d, v);
        }
        checked += 1;
    }
    eprintln!(
        "{checked} of {drawn} designs valid; worst {:e} at {} m/s",
        all.0, all.1
    );
}

/// The monic characteristic polynomial det(s I − A) of the nonlinear model's state matrix at `v`
/// (ascending powers of s), from A's blocks as `linearize::eigenvalues` forms it.
fn nonlinear_coefficients(model: &Whipple, v: f64) -> [f64; 5] {
    let a = linearize::state_matrix(model, v).unwrap();
    let (k, c) = (
        [[a[2][0], a[2][1]], [a[3][0], a[3][1]]],
        [[a[2][2], a[2][3]], [a[3][2], a[3][3]]],
    );
    [
        k[0][0] * k[1][1] - k[0][1] * k[1][0],
        k[0][0] * c[1][1] + k[1][1] * c[0][0] - c[0][1] * k[1][0] - k[0][1] * c[1][0],
        c[0][0] * c[1][1] - k[0][0] - k[1][1] - c[0][1] * c[1][0],
        -(c[0][0] + c[1][1]),
        1.0,
    ]
}

/// At and beside the speeds where the eigenvalues change character, which the engine gives exactly:
/// every end of a stable interval (weave, capsize and the other Hurwitz ends) and every double root,
/// each at the speed itself and ±1e-6 and ±1e-3 m/s, the eigenvalues to [`TOL`].
///
/// Except exactly at a double root, where the eigenvalues are ill-conditioned: a perturbation of
/// relative size ε of the quartic's coefficients moves a double root by about √ε of its size, so two
/// computations that agree to rounding (ε ≈ 1e-16) may differ there by 1e-8, and do: measured 6.4e-9
/// (benchmark, 0.684 m/s) and 1.0e-8 (two-mass-skate, 0.0095 m/s) relative, while the Schwinn
/// Crown's happened to agree to 2.5e-16. So at the double root the test compares what is
/// well-conditioned there, the characteristic polynomials' coefficients (monic; each term a_k s^k
/// against the largest at the eigenvalues' scale: measured at most 6.7e-16, asserted to 1e-14), and
/// holds the eigenvalues to 4√ε (6e-8) only. At ±1e-6 m/s, where the pair has split by about 1e-3,
/// they agree to 3e-13 (measured), within [`TOL`].
#[test]
fn ad_eigenvalues_agree_at_the_critical_speeds_and_double_roots() {
    let names = ["benchmark.toml", "schwinn-crown.toml", "tms.toml"];
    let offsets = [0.0, 1e-6, -1e-6, 1e-3, -1e-3];
    let mut doubles_seen = 0;
    for name in names {
        let (model, b) = model(name);
        let cp = CharPoly::new(&Matrices::from_benchmark(&b));
        let mut ends: Vec<(f64, &str)> = Vec::new();
        for i in stability::stable_intervals(&cp, 0.0, 10.0) {
            for (v, kind) in [(i.from, i.from_kind), (i.to, i.to_kind)] {
                if kind != EndKind::Range {
                    ends.push((v, kind.as_str()));
                }
            }
        }
        assert!(!ends.is_empty(), "{name}: no critical speed");
        for &(v0, kind) in &ends {
            for dv in offsets {
                let (d, _) = worst(&b, &[v0 + dv]);
                assert!(
                    d <= TOL,
                    "{name}: {kind} speed {v0} {dv:+e}: difference {d:e}"
                );
            }
        }
        for double in stability::double_roots(&cp, 0.0, 10.0).iter() {
            doubles_seen += 1;
            let v0 = double.speed;
            for dv in offsets {
                let (d, _) = worst(&b, &[v0 + dv]);
                if dv != 0.0 {
                    assert!(
                        d <= TOL,
                        "{name}: double root {v0} {dv:+e}: difference {d:e}"
                    );
                    continue;
                }
                let sqrt_eps = f64::EPSILON.sqrt();
                assert!(
                    d <= 4.0 * sqrt_eps,
                    "{name}: double root {v0}: difference {d:e}"
                );
                let lin = cp.coefficients(v0);
                let lin = lin.map(|x| x / lin[4]);
                let nl = nonlinear_coefficients(&model, v0);
                // The terms a_k s^k at the eigenvalues' scale r, which rounding is relative to.
                let r = cp
                    .eigenvalues(v0)
                    .iter()
                    .map(|z| z.norm())
                    .fold(1.0, f64::max);
                let term = |k: usize, a: f64| a.abs() * r.powi(k as i32);
                let scale = (0..5).map(|k| term(k, lin[k])).fold(0.0, f64::max);
                for k in 0..4 {
                    let e = term(k, nl[k] - lin[k]) / scale;
                    assert!(
                        e <= 1e-14,
                        "{name}: double root {v0}: a{k} = {} against {} ({e:e})",
                        nl[k],
                        lin[k]
                    );
                }
            }
        }
    }
    assert!(doubles_seen >= 3, "only {doubles_seen} double roots");
}

/// A model with no motion: with no wheelbase the front contact's height does not change with the
/// pitch, so no pitch is found; `compare` names the speed.
#[test]
fn the_check_names_the_speed_where_the_model_has_no_motion() {
    let (_, mut b) = model("benchmark.toml");
    b.w = 0.0;
    b.c = 0.0;
    b.rF = b.rR;
    let cp = CharPoly::new(&Matrices::from_benchmark(&b));
    let e = linearize::compare(&Whipple::new(&b), &cp, &[2.5, 3.0]).unwrap_err();
    assert_eq!(e.speed, 2.5);
    assert_eq!(e.to_string(), "the nonlinear model at 2.5 m/s");
}

// ---------------------------------------------------------------------------------------------------
// Through the binary: `analyze --nonlinear-check` and `plot nonlinear-check`.
// ---------------------------------------------------------------------------------------------------

/// `analyze --nonlinear-check`: the JSON key beside the others, and the text line.
#[test]
fn analyze_prints_the_nonlinear_check() {
    let bike = root().join("bikes/schwinn-crown.toml");
    let o = ok(whipple()
        .arg("analyze")
        .arg(&bike)
        .args(["--nonlinear-check", "--format", "json"])
        .output()
        .unwrap());
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let c = &json["nonlinear_check"];
    let d = c["max_difference"].as_f64().unwrap();
    let v = c["speed"].as_f64().unwrap();
    assert!(d > 0.0 && d < 1e-12, "{c}");
    assert!((0.0..=10.0).contains(&v), "{c}");
    assert_eq!(c["speeds"], 1001);
    assert!(json["weave_speed"].is_f64(), "the other keys stay");
    // Without the flag, no key.
    let o = ok(whipple()
        .arg("analyze")
        .arg(&bike)
        .args(["--format", "json"])
        .output()
        .unwrap());
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(json.get("nonlinear_check").is_none());
    // Text, with a COUNT: used, and no note that it is not.
    let o = ok(whipple()
        .arg("analyze")
        .arg(&bike)
        .args(["--nonlinear-check", "--speeds", "7:9:11"])
        .output()
        .unwrap());
    let text = String::from_utf8_lossy(&o.stdout);
    let line = text
        .lines()
        .find(|l| l.starts_with("nonlinear check: largest eigenvalue difference "))
        .unwrap_or_else(|| panic!("{text}"));
    assert!(
        line.contains(" 1/s at ") && line.contains(" m/s over 11 speeds"),
        "{line}"
    );
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// `plot nonlinear-check` writes an SVG whose texts do not collide, a PNG of the paper style's size,
/// and refuses bad input with exit status 2, a message that says what is wrong, and no file.
#[test]
fn plot_nonlinear_check_draws_and_refuses_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let crown = root().join("bikes/schwinn-crown.toml");
    let svg = dir.path().join("crown.svg");
    let o = ok(whipple()
        .args(["plot", "nonlinear-check"])
        .arg(&crown)
        .arg("--out")
        .arg(&svg)
        .output()
        .unwrap());
    assert_eq!(
        String::from_utf8_lossy(&o.stdout).trim(),
        svg.display().to_string()
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<svg") || text.starts_with("<?xml"),
        "not an SVG"
    );
    for want in [
        "Re λ against speed",
        "log10 |Δλ| (1/s)",
        "linear: weave",
        "capsize 7.9807 m/s",
    ] {
        assert!(text.contains(want), "the SVG lacks `{want}`");
    }
    crate::textboxes::check_svg("plot nonlinear-check", &svg);
    let png = dir.path().join("bench.png");
    ok(whipple()
        .args(["plot", "nonlinear-check"])
        .arg(root().join("bikes/benchmark.toml"))
        .args(["--style", "paper", "--speeds", "0:10:101", "--out"])
        .arg(&png)
        .output()
        .unwrap());
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (2100, 1575), "7 in at 300 dpi");
    let bad: [(&[&str], &str); 4] = [
        (&["--out", "x.bmp"], "unsupported picture format"),
        (&["--speeds", "5:1:10", "--out", "x.png"], "need MIN < MAX"),
        (
            &["--size", "50x40mm", "--out", "x.png"],
            "too small for this figure",
        ),
        (
            &["--set", "nosuch=1", "--out", "x.png"],
            "unknown parameter",
        ),
    ];
    for (args, want) in bad {
        let o = whipple()
            .args(["plot", "nonlinear-check"])
            .arg(&crown)
            .args(args)
            .current_dir(dir.path())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!dir.path().join("x.png").exists() && !dir.path().join("x.bmp").exists());
    }
    let o = whipple()
        .args(["plot", "nonlinear-check", "no-such-bike.toml"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no-such-bike.toml"));
}

/// The seed's case (4.6 m/s, lean rate 0.5 rad/s, no torque, 10 s): energy conserved to 1e-9
/// relative, the constraints' residuals below 1e-12.
#[test]
fn energy_is_conserved_and_the_constraints_hold() {
    use whipple::nonlinear::simulate::{End, Tolerances, derived, simulate};
    let (model, _) = model("benchmark.toml");
    let sim = kicked(4.6, 0.5, 10.0, 0.01);
    let run = simulate(&model, &sim, Tolerances::FINE).unwrap();
    assert_eq!(run.end, End::Completed);
    assert_eq!(run.t.len(), 1001);
    let e0 = derived(&model, &run.states[0], &run.inputs).unwrap().energy;
    let mut worst = [0.0f64; 3];
    for y in &run.states {
        let d = derived(&model, y, &run.inputs).unwrap();
        worst[0] = worst[0].max(((d.energy - e0) / e0).abs());
        worst[1] = worst[1].max(d.holonomic);
        worst[2] = worst[2].max(d.nonholonomic);
    }
    eprintln!(
        "energy {:e}, holonomic {:e}, nonholonomic {:e}, {} evaluations, {} steps",
        worst[0], worst[1], worst[2], run.evaluations, run.steps
    );
    assert!(
        worst[0] < 1e-9 && worst[1] < 1e-12 && worst[2] < 1e-12,
        "{worst:?}"
    );
}

/// The seed's case (4.6 m/s, lean rate 0.5 rad/s, 10 s) against an independent integration of an
/// independent derivation: sympy's `KanesMethod` in Moore's (2012) coordinates, lambdified with
/// NumPy, integrated by SciPy's DOP853 at rtol = atol = 1e-12 (`benches/python/whipple_sympy.py`,
/// whose derivation reproduces Basu-Mandal's Table 1 to 1.1e-12). Its state at t = 10 s, to the
/// digits it printed.
#[test]
fn the_seed_case_ends_where_an_independent_sympy_model_does() {
    use whipple::nonlinear::simulate::{Tolerances, index, simulate};
    let (model, b) = model("benchmark.toml");
    let sim = kicked(4.6, 0.5, 10.0, 0.01);
    let run = simulate(&model, &sim, Tolerances::FINE).unwrap();
    let (t, y) = run.last;
    assert_eq!(t, 10.0);
    // Moore's q4 (roll), q7 (steer), q3 (yaw), q1, q2 (rear contact), u4 (roll rate), u7 (steer
    // rate) are ours; his u6 (rear wheel rate) is −(v/rR + θ̇).
    let sympy = [
        (index::ROLL, 1.964643255245e-3, "roll"),
        (index::STEER, 2.208916927710e-3, "steer"),
        (index::YAW, 0.2368300432424, "yaw"),
        (index::X, 45.04940452604, "x"),
        (index::Y, 10.26032017326, "y"),
        (index::ROLL_RATE, 7.324866275662e-4, "roll rate"),
        (index::STEER_RATE, 3.295530777415e-3, "steer rate"),
    ];
    for (i, value, name) in sympy {
        assert!(
            (y[i] - value).abs() < 1e-9,
            "{name}: {} against sympy's {value}",
            y[i]
        );
    }
    let m = model
        .motion(
            y[index::ROLL],
            y[index::STEER],
            [y[index::ROLL_RATE], y[index::STEER_RATE], y[index::SPEED]],
            Torques {
                lean: 0.0,
                steer: 0.0,
            },
        )
        .unwrap();
    let u6 = -(y[index::SPEED] / b.rR + m.rates[1]);
    assert!((u6 - -15.40819585662).abs() < 1e-8, "rear wheel rate {u6}");
}

// Time responses against the linear engine, a fall, a steady turn.

use whipple::control::simulate::{Sample, Simulation, Torque};
use whipple::nonlinear::simulate::{End, Fall, Tolerances, derivative, derived, index, simulate};

/// The seed's kind of case: a lean rate `kick` (rad/s) at speed `v`, no input.
fn kicked(v: f64, kick: f64, duration: f64, step: f64) -> Simulation {
    Simulation {
        speed: v,
        initial: [0.0, 0.0, kick, 0.0],
        duration,
        step,
        ..Default::default()
    }
}

/// A small lean-rate kick at 4.6 m/s: the nonlinear lean is the linear one to third order in the
/// kick, not second: the bicycle is symmetric (φ, δ → −φ, −δ), so φ is odd in the kick; the
/// speed, even, changes at second order and acts back on φ at third. Measured over 10 s (tolerances
/// 1e-14 and 1e-16, so that the integrator's error is far below the difference at 1e-4):
/// max |φ_nl − φ_lin| = C₃ kick³ with C₃ = 0.16134 (for kicks 1e-2, 1e-3, 1e-4, within 0.02 %),
/// so the ratio from 1e-3 to 1e-4 is 1000, not 100; the bound C kick² holds with C = 2e-4 for
/// kicks up to 1e-3. The speed's change is 0.35174 kick² (m/s).
#[test]
fn a_small_kick_gives_the_linear_response_to_third_order() {
    let (model, b) = model("benchmark.toml");
    let m = Matrices::from_benchmark(&b);
    let tol = Tolerances {
        rtol: 1e-14,
        atol: 1e-16,
    };
    let kicks = [1e-2, 1e-3, 1e-4];
    let mut lean = Vec::new();
    let mut speed = Vec::new();
    for kick in kicks {
        let sim = kicked(4.6, kick, 10.0, 0.01);
        let lin = sim.prepare(&m).unwrap().samples().unwrap();
        let run = simulate(&model, &sim, tol).unwrap();
        assert_eq!(run.end, End::Completed);
        let nl = run.samples();
        assert_eq!(nl.len(), lin.len());
        let mut worst = 0.0f64;
        for (a, b) in lin.iter().zip(&nl) {
            assert_eq!(a.t, b.t, "the samples' times are the linear ones");
            worst = worst.max((a.x[0] - b.x[0]).abs());
        }
        lean.push(worst);
        let dv = run
            .states
            .iter()
            .map(|y| (y[index::SPEED] - 4.6).abs())
            .fold(0.0, f64::max);
        speed.push(dv);
    }
    eprintln!("max |dphi| {lean:?}, max |dv| {speed:?}");
    for (k, (d, dv)) in kicks.iter().zip(lean.iter().zip(&speed)) {
        let c3 = d / k.powi(3);
        assert!((c3 - 0.16134).abs() < 1e-4, "kick {k}: C3 = {c3}");
        let c2 = dv / k.powi(2);
        assert!((c2 - 0.35174).abs() < 1e-4, "kick {k}: speed C2 = {c2}");
    }
    let ratio = lean[1] / lean[2];
    assert!((ratio / 1000.0 - 1.0).abs() < 0.01, "ratio {ratio}");
    for (k, d) in kicks.iter().zip(&lean).skip(1) {
        assert!(*d <= 2e-4 * k * k, "kick {k}: {d} > 2e-4 kick²");
    }
    assert!((speed[1] / speed[2] / 100.0 - 1.0).abs() < 0.01);
}

/// The times where column `i` crosses 0 upwards, linearly interpolated, after `from`.
fn up_crossings(s: &[Sample], i: usize, from: f64) -> Vec<f64> {
    s.windows(2)
        .filter(|w| w[0].t >= from && w[0].x[i] < 0.0 && w[1].x[i] >= 0.0)
        .map(|w| w[0].t + (w[1].t - w[0].t) * (-w[0].x[i]) / (w[1].x[i] - w[0].x[i]))
        .collect()
}

/// The weave's period (s) and the steer's lag behind the lean (degrees), measured from the zero
/// crossings after `from` (as `tests/it/simulate.rs` measures the linear one).
fn weave_of(s: &[Sample], from: f64) -> (f64, f64) {
    let phi = up_crossings(s, 0, from);
    let delta = up_crossings(s, 1, from);
    let period = (phi[phi.len() - 1] - phi[0]) / (phi.len() - 1) as f64;
    let lags: Vec<f64> = phi
        .iter()
        .filter_map(|&tp| {
            delta
                .iter()
                .find(|&&td| td > tp)
                .map(|td| (td - tp) / period * 360.0)
        })
        .filter(|l| *l < 180.0)
        .collect();
    (period, lags.iter().sum::<f64>() / lags.len() as f64)
}

/// The seed's 4.6 m/s example: the linear weave's period 1.6224 s and lag 14.90°, and the nonlinear
/// response to a small kick (1e-3 rad/s, 40 s at DT = 1 ms, crossings after 15 s) has them: its
/// measured period 1.6223876 s is the linear response's measured one less 5.5e-8 s (and the
/// eigenvalue's 1.6223707 s to 2e-5 s, the measurement's own bias), its lag the linear one's to
/// 2e-6°. The period falls as the kick squared, 0.055 s per (rad/s)²: by 5.5e-6 s at 1e-2,
/// 5.5e-4 s at 0.1, and at the seed's own kick, 0.5 rad/s, the nonlinear weave is 1.6088 s and
/// its lag 14.64°.
#[test]
fn the_weave_of_a_small_kick_at_4_6_m_s_is_the_linear_ones() {
    let (model, b) = model("benchmark.toml");
    let m = Matrices::from_benchmark(&b);
    let w = whipple::control::weave(&m, 4.6).unwrap();
    assert!((w.period - 1.6224).abs() < 5e-5, "{}", w.period);
    assert!((w.phase_lag.to_degrees() - 14.897).abs() < 1e-3);
    let sim = kicked(4.6, 1e-3, 40.0, 1e-3);
    let lin = sim.prepare(&m).unwrap().samples().unwrap();
    let nl = simulate(&model, &sim, Tolerances::FINE).unwrap().samples();
    let (p_lin, lag_lin) = weave_of(&lin, 15.0);
    let (p_nl, lag_nl) = weave_of(&nl, 15.0);
    eprintln!("linear {p_lin} s {lag_lin}°, nonlinear {p_nl} s {lag_nl}°, eigen {w:?}");
    assert!((p_nl - 1.6224).abs() < 1e-4, "period {p_nl}");
    assert!((p_nl - w.period).abs() < 1e-4);
    assert!(
        (p_nl - p_lin + 5.5e-8).abs() < 5e-9,
        "{p_nl} vs {p_lin}: {:e}",
        p_nl - p_lin
    );
    assert!((lag_nl - w.phase_lag.to_degrees()).abs() < 0.05);
    assert!((lag_nl - lag_lin).abs() < 1e-4, "{lag_nl} vs {lag_lin}");
    let seed = simulate(&model, &kicked(4.6, 0.5, 40.0, 1e-3), Tolerances::FINE).unwrap();
    let (p, lag) = weave_of(&seed.samples(), 15.0);
    eprintln!("at the seed's kick: {p} s, {lag}°");
    assert!((p - 1.6088).abs() < 1e-3 && (lag - 14.64).abs() < 0.05);
}

/// A lean-rate kick of 1 rad/s at 2 m/s (below the weave speed) makes the benchmark bicycle fall:
/// the steer whips to 0.5 rad at 1.4 rad/s and the rear wheel's normal force reaches 0 at
/// t = 0.51417 s, the roll only 0.518 rad (not π/2). The run ends there: the samples stop at the
/// last one before, none NaN, and the rear normal force is 0 at the fall's state (to 1e-9 N) and
/// reaches 0 there by the samples' extrapolation.
#[test]
fn a_kick_at_2_m_s_lifts_the_rear_wheel() {
    let (model, _) = model("benchmark.toml");
    let sim = kicked(2.0, 1.0, 10.0, 0.01);
    let run = simulate(&model, &sim, Tolerances::FINE).unwrap();
    let End::Fell { time, reason } = run.end else {
        panic!("{:?}", run.end)
    };
    assert_eq!(reason, Fall::RearLifts);
    assert!((time - 0.51417).abs() < 1e-5, "fell at {time}");
    assert_eq!(run.last.0, time);
    let t_last = *run.t.last().unwrap();
    assert!(t_last < time && time - t_last < sim.step, "{t_last} {time}");
    assert_eq!(run.t.len(), 52);
    let mut normal = Vec::new();
    for y in &run.states {
        assert!(y.iter().all(|x| x.is_finite()));
        let d = derived(&model, y, &run.inputs).unwrap();
        assert!(d.energy.is_finite() && d.normal.iter().all(|n| *n > 0.0));
        normal.push(d.normal[0]);
    }
    let at_fall = derived(&model, &run.last.1, &run.inputs).unwrap();
    assert!(at_fall.normal[0].abs() < 1e-9 && at_fall.normal[1] > 0.0);
    assert!(run.last.1[index::ROLL].abs() < 0.52);
    // The last two samples' rear normal force, extrapolated, reaches 0 within 2 ms of the fall.
    let (n1, n2) = (normal[normal.len() - 2], normal[normal.len() - 1]);
    let zero = t_last + n2 / (n1 - n2) * sim.step;
    assert!(
        (zero - time).abs() < 2e-3,
        "extrapolated {zero}, fell {time}"
    );
    // The integrator's step shrank onto the boundary: a step further has no motion.
    let rate = derivative(&model, &run.last.1, &run.inputs).unwrap();
    let past = run.last.1 + rate * 1e-9;
    assert_eq!(
        derivative(&model, &past, &run.inputs).unwrap_err(),
        Fall::RearLifts
    );
}

/// The roll φ held, at speed v: the steer δ and steer torque T_δ of a steady turn, by Newton's
/// method on (φ̈, δ̈) = 0 at u = (0, 0, v), the Jacobian by dual numbers.
fn steady_turn(model: &Whipple, phi: f64, v: f64) -> (f64, f64) {
    use whipple::dual::{Dual, Real};
    let c = <Dual<2> as Real>::cst;
    let mut x = [0.0f64, 0.0];
    for _ in 0..20 {
        let m = model
            .motion(
                c(phi),
                Dual::input(x[0], 0),
                [c(0.0), c(0.0), c(v)],
                Torques {
                    lean: c(0.0),
                    steer: Dual::input(x[1], 1),
                },
            )
            .unwrap();
        let (f, j) = ([m.accel[0].v, m.accel[1].v], [m.accel[0].d, m.accel[1].d]);
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let dx = [
            (j[1][1] * f[0] - j[0][1] * f[1]) / det,
            (j[0][0] * f[1] - j[1][0] * f[0]) / det,
        ];
        x = [x[0] - dx[0], x[1] - dx[1]];
        if dx.iter().all(|d| d.abs() < 1e-15) {
            break;
        }
    }
    (x[0], x[1])
}

/// A steady turn of the benchmark bicycle at 5 m/s, rolled 0.1 rad to the right: Newton's method
/// gives the steer 0.04209208911 rad and the steer torque −0.08701790851 N m that hold it (the
/// speed's acceleration is then 0 by itself: the energy is constant when the configuration is and
/// no torque does work), a yaw rate of 0.19733526850 rad/s, a radius of 25.3376 m. Simulated for
/// 10 s with that constant torque, roll, steer and speed stay within 1e-12 of it (measured 7e-16,
/// 6e-16, 0), the yaw rate is constant to 1e-12 and the rear contact stays on its circle to 1e-9 m.
/// Basu-Mandal et al. (2007) publish no digits of their circular motions beyond Table 1 (their
/// tabulated state is not steady), so this checks the model against itself.
#[test]
fn a_steady_turn_found_by_newton_stays_steady() {
    let (model, b) = model("benchmark.toml");
    let (phi, v) = (0.1, 5.0);
    let (delta, torque) = steady_turn(&model, phi, v);
    eprintln!("steady turn: delta {delta}, T_delta {torque}");
    let held = Torques {
        lean: 0.0,
        steer: torque,
    };
    let (m, normal) = model
        .normal_forces(phi, delta, [0.0, 0.0, v], held)
        .unwrap();
    for a in m.accel {
        assert!(a.abs() < 1e-14, "{:?}", m.accel);
    }
    assert!((delta - 0.04209208911).abs() < 1e-10);
    assert!((torque - -0.08701790851).abs() < 1e-10);
    let yaw_rate = m.rates[0];
    assert!((yaw_rate - 0.19733526850).abs() < 1e-10, "{yaw_rate}");
    assert!((v / yaw_rate - 25.3376).abs() < 1e-4);
    // Nothing accelerates vertically: the normal forces carry the weight.
    let weight = (b.mR + b.mB + b.mH + b.mF) * b.g;
    assert!((normal[0] + normal[1] - weight).abs() < 1e-12 * weight);
    let sim = Simulation {
        speed: v,
        initial: [phi, delta, 0.0, 0.0],
        steer_torque: Some(Torque::Step(torque)),
        duration: 10.0,
        step: 0.01,
        ..Default::default()
    };
    let run = simulate(&model, &sim, Tolerances::FINE).unwrap();
    assert_eq!(run.end, End::Completed);
    assert_eq!(run.t.len(), 1001);
    let radius = v / yaw_rate;
    let mut drift = [0.0f64; 5];
    for (t, y) in run.t.iter().zip(&run.states) {
        use index::*;
        let rate = derivative(&model, y, &run.inputs).unwrap();
        let (s, c) = y[YAW].sin_cos();
        // The circle's centre, right of the rear contact's heading.
        let centre = [y[X] - radius * s, y[Y] + radius * c];
        let worst = [
            (y[ROLL] - phi).abs(),
            (y[STEER] - delta).abs(),
            (y[SPEED] - v).abs(),
            (rate[YAW] - yaw_rate)
                .abs()
                .max((y[YAW] - yaw_rate * t).abs()),
            centre[0].abs().max((centre[1] - radius).abs()),
        ];
        for (d, w) in drift.iter_mut().zip(worst) {
            *d = d.max(w);
        }
    }
    eprintln!("drift: roll, steer, speed, yaw rate, centre {drift:?}");
    assert!(drift[..4].iter().all(|d| *d < 1e-12), "{drift:?}");
    assert!(drift[4] < 1e-9, "{drift:?}");
}
