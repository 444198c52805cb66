//! The frequency response (`whipple control --bode`, `whipple::control::frequency`) against
//! C (iωI − A)⁻¹ B + D computed by nalgebra; the root locus (`whipple::control::locus`) against the
//! eigenvalues of A − B k C; `plot bode`, `plot root-locus`, `plot poles` and their refusals.

use crate::support::{root, stderr, whipple};
use nalgebra::{Complex, DMatrix};
use whipple::bike::Benchmark;
use whipple::control::{self, C64, Input, Output};
use whipple::linear::Matrices;

fn bench() -> Matrices {
    Matrices::from_benchmark(&Benchmark::meijaard2007())
}

const OUTPUTS: [Output; 4] = [
    Output::Lean,
    Output::Steer,
    Output::LeanRate,
    Output::SteerRate,
];

/// C (sI − A)⁻¹ B + D at `s` for input column `j`, by nalgebra's LU.
fn resolvent(ss: &control::StateSpace, j: usize, s: C64) -> C64 {
    let n = ss.A.len();
    let m = DMatrix::from_fn(n, n, |r, c| {
        let d = if r == c { s } else { Complex::new(0.0, 0.0) };
        d - Complex::new(ss.A[r][c], 0.0)
    });
    let b = DMatrix::from_fn(n, 1, |r, _| Complex::new(ss.B[r][j], 0.0));
    let x = m.lu().solve(&b).expect("s is not an eigenvalue");
    (0..n)
        .map(|r| x[(r, 0)] * ss.C[0][r])
        .fold(Complex::new(ss.D[0][j], 0.0), |a, b| a + b)
}

#[test]
fn bode_equals_the_resolvent() {
    let m = bench();
    let w = control::log_frequencies(0.01, 1000.0, 400).unwrap();
    for (input, j) in [(Input::LeanTorque, 0), (Input::SteerTorque, 1)] {
        for output in OUTPUTS {
            for v in [0.5, 1.0, 4.6, 6.0, 10.0] {
                let tf = control::transfer_function(&m, v, input, output).unwrap();
                let rows = control::frequency_response(&tf, &w).unwrap();
                for r in &rows {
                    let h = resolvent(&tf.state_space, j, C64::new(0.0, r.omega));
                    let db = 20.0 * h.norm().log10();
                    assert!(
                        (r.magnitude_db - db).abs() < 1e-10,
                        "{input:?}→{output:?} v={v} ω={}: {} dB against {db} dB",
                        r.omega,
                        r.magnitude_db
                    );
                    let turns = (r.phase_deg - h.arg().to_degrees()) / 360.0;
                    assert!(
                        (turns - turns.round()).abs() * 360.0 < 1e-10,
                        "{input:?}→{output:?} v={v} ω={}: {}° against {}°",
                        r.omega,
                        r.phase_deg,
                        h.arg().to_degrees()
                    );
                }
                assert!(rows[0].phase_deg > -180.0 && rows[0].phase_deg <= 180.0);
                for p in rows.windows(2) {
                    assert!(
                        (p[1].phase_deg - p[0].phase_deg).abs() < 180.0,
                        "{input:?}→{output:?} v={v}: a jump from {:?} to {:?}",
                        p[0],
                        p[1]
                    );
                }
            }
        }
    }
}

/// The eigenvalues of A − B k C (nalgebra's Schur form).
fn closed_loop_eigenvalues(ss: &control::StateSpace, j: usize, k: f64) -> Vec<C64> {
    let n = ss.A.len();
    let a = DMatrix::from_fn(n, n, |r, c| ss.A[r][c] - ss.B[r][j] * k * ss.C[0][c]);
    a.complex_eigenvalues().iter().copied().collect()
}

fn nearest(z: C64, among: &[C64]) -> f64 {
    among
        .iter()
        .map(|p| (p - z).norm())
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn closed_loop_poles_are_the_eigenvalues_of_a_minus_bkc() {
    let m = bench();
    for (input, j) in [(Input::LeanTorque, 0), (Input::SteerTorque, 1)] {
        for output in OUTPUTS {
            for v in [1.0, 4.6, 6.0] {
                let tf = control::transfer_function(&m, v, input, output).unwrap();
                for k in [-50.0, -2.0, -0.1, 0.0, 0.3, 5.0, 80.0] {
                    let got = control::closed_loop_poles(&tf, k);
                    let want = closed_loop_eigenvalues(&tf.state_space, j, k);
                    assert_eq!(got.len(), 4);
                    for (a, b) in [(&got, &want), (&want, &got)] {
                        for z in a.iter() {
                            let d = nearest(*z, b);
                            assert!(
                                d < 1e-9 * (1.0 + z.norm()),
                                "{input:?}→{output:?} v={v} k={k}: {z} is {d:e} from {b:?}"
                            );
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn the_locus_starts_at_the_poles_and_ends_at_the_zeros() {
    let m = bench();
    for v in [1.0, 6.0] {
        let tf = control::transfer_function(&m, v, Input::SteerTorque, Output::Lean).unwrap();
        assert_eq!(tf.zeros.len(), 2);
        let ks = control::gains(1e-9, 1e9, 200);
        let (pos, neg) = control::root_locus(&tf, &ks);
        for branches in [&pos, &neg] {
            // k → 0: every branch starts within 1e-6 of its own open-loop pole.
            for (b, p) in branches.iter().zip(&tf.poles) {
                assert_eq!(b.poles[0], *p);
                assert!(
                    (b.poles[1] - p).norm() < 1e-6,
                    "v={v}: {:?} from {p}",
                    b.poles[1]
                );
            }
            // k → ∞: two branches end at the zeros, the other two far away.
            let ends: Vec<C64> = branches.iter().map(|b| *b.poles.last().unwrap()).collect();
            // The distance shrinks as 1/k: within 1e-4 relative at k = 1e9, and 500 times
            // closer than at k ≈ 3·10⁴.
            let mid: Vec<C64> = branches.iter().map(|b| b.poles[150]).collect();
            for z in &tf.zeros {
                let d = nearest(*z, &ends);
                assert!(
                    d < 1e-4 * (1.0 + z.norm()),
                    "v={v}: zero {z}, ends {ends:?}"
                );
                assert!(d < 2e-3 * nearest(*z, &mid), "v={v}: zero {z}");
            }
            assert_eq!(
                ends.iter().filter(|e| e.norm() > 100.0).count(),
                2,
                "{ends:?}"
            );
        }
    }
}

#[test]
fn bode_table_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let bike = root().join("bikes/benchmark.toml");
    let csv = dir.path().join("bode.csv");
    let out = whipple()
        .arg("control")
        .arg(&bike)
        .args([
            "--speed",
            "4.6",
            "--bode",
            "0.1:100:31",
            "--format",
            "csv",
            "--out",
        ])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("omega,magnitude_db,phase_deg"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 31);
    let tf = control::transfer_function(&bench(), 4.6, Input::SteerTorque, Output::Lean).unwrap();
    let w = control::log_frequencies(0.1, 100.0, 31).unwrap();
    let want = control::frequency_response(&tf, &w).unwrap();
    for (r, w) in rows.iter().zip(&want) {
        assert_eq!(r, &vec![w.omega, w.magnitude_db, w.phase_deg]);
    }
    let json = whipple()
        .arg("control")
        .arg(&bike)
        .args(["--speed", "4.6", "--bode", "1:10:3", "--format", "json"])
        .output()
        .unwrap();
    assert!(json.status.success(), "{}", stderr(&json));
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(v.as_array().unwrap().len(), 3);
    assert_eq!(v[2]["omega"], 10.0);
    assert!(v[0]["magnitude_db"].is_f64() && v[0]["phase_deg"].is_f64());
    let arrow = dir.path().join("bode.arrow");
    let a = whipple()
        .arg("control")
        .arg(&bike)
        .args([
            "--speed", "4.6", "--bode", "1:10:3", "--format", "arrow", "--out",
        ])
        .arg(&arrow)
        .output()
        .unwrap();
    assert!(a.status.success(), "{}", stderr(&a));
    assert!(std::fs::read(&arrow).unwrap().starts_with(b"ARROW1"));
}

#[test]
fn bad_frequency_lists_exit_2_with_the_rule() {
    let bike = root().join("bikes/benchmark.toml");
    for (list, rule) in [
        ("0:10:5", "above 0"),
        ("-1:10:5", "above 0"),
        ("2:1:5", "need FROM < TO"),
        ("1:1:5", "need FROM < TO"),
        ("1:10:0", "between 1 and"),
        ("1:10", "FROM:TO:COUNT"),
        ("a:10:3", "not a number"),
    ] {
        let out = whipple()
            .arg("control")
            .arg(&bike)
            .args(["--speed", "4.6", "--bode", list])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{list}");
        let e = stderr(&out);
        assert!(e.contains(rule) && e.contains("--bode"), "{list}: {e}");
    }
    for args in [
        &["--input", "wheel-torque"][..],
        &["--output", "yaw"][..],
        &["--format", "csv"][..],
        &["--format", "arrow", "--bode", "1:10:3"][..],
    ] {
        let out = whipple()
            .arg("control")
            .arg(&bike)
            .args(["--speed", "4.6"])
            .args(args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(!stderr(&out).is_empty());
    }
}

#[test]
fn plot_poles_zeros_are_the_control_views() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("poles.svg");
    let (info, data) = whipple::plot::control::poles(
        &bench(),
        "benchmark",
        (0.0, 10.0, 11),
        &whipple::plot::control::ControlOptions::default(),
        &out,
    )
    .unwrap();
    assert_eq!(info.format, whipple::plot::Format::Svg);
    assert_eq!(data.speeds.len(), 11);
    let bike = root().join("bikes/benchmark.toml");
    for (k, &v) in data.speeds.iter().enumerate() {
        let json = whipple()
            .arg("control")
            .arg(&bike)
            .args(["--speed", &v.to_string(), "--format", "json"])
            .output()
            .unwrap();
        assert!(json.status.success(), "{}", stderr(&json));
        let r: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
        let zeros: Vec<C64> = r["zeros"]
            .as_array()
            .unwrap()
            .iter()
            .map(|z| C64::new(z["re"].as_f64().unwrap(), z["im"].as_f64().unwrap()))
            .collect();
        // Equal to the printed digits (serde_json's reader may round the last bit differently).
        assert_eq!(data.zeros[k].len(), zeros.len(), "v = {v}");
        for (a, b) in data.zeros[k].iter().zip(&zeros) {
            assert!(
                (a - b).norm() <= 1e-15 * a.norm(),
                "v = {v}: {a} against {b}"
            );
        }
        // The poles drawn are the eigenvalues drawn.
        for p in &data.poles[k] {
            assert!(nearest(*p, &data.eigenvalues[k].0) < 1e-12, "v = {v}: {p}");
        }
    }
}

#[test]
fn control_pictures_are_drawn_and_bad_input_exits_2() {
    let bike = root().join("bikes/benchmark.toml");
    let dir = tempfile::tempdir().unwrap();
    {
        for (what, args) in [
            (
                "bode",
                &["--speed", "1", "--speed", "4.6", "--speed", "6"][..],
            ),
            ("root-locus", &["--speed", "1", "--speed", "6"][..]),
            ("poles", &["--speeds", "0:10:21"][..]),
        ] {
            let out = dir.path().join(format!("{what}.png"));
            let o = whipple()
                .args(["plot", what])
                .arg(&bike)
                .args(args)
                .arg("--out")
                .arg(&out)
                .output()
                .unwrap();
            assert!(o.status.success(), "{what}: {}", stderr(&o));
            assert!(
                std::fs::read(&out).unwrap().starts_with(b"\x89PNG"),
                "{what}"
            );
        }
    }
    for (args, rule) in [
        (
            &["bode", "--speed", "1", "--frequencies", "0:10:5"][..],
            "above 0",
        ),
        (
            &["bode", "--speed", "1", "--frequencies", "5:1:5"][..],
            "need FROM < TO",
        ),
        (&["bode"][..], "--speed"),
        (
            &["root-locus", "--speed", "1", "--output", "yaw"][..],
            "yaw",
        ),
        (
            &["root-locus", "--speed", "1", "--input", "pedal"][..],
            "pedal",
        ),
        (&["poles", "--speeds", "5:5:1"][..], "speed range"),
        (
            &[
                "root-locus",
                "--speed",
                "1",
                "--input",
                "steer-angle",
                "--output",
                "steer",
            ][..],
            "case A",
        ),
    ] {
        let out = dir.path().join("bad.png");
        let o = whipple()
            .args(["plot", args[0]])
            .arg(&bike)
            .args(&args[1..])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(rule), "{args:?}: {}", stderr(&o));
        assert!(!out.exists(), "{args:?}");
    }
}
