//! The control view (`whipple control`, `whipple::control`): poles against the reference eigenvalues,
//! transfer functions against C (sI − A)⁻¹ B + D computed by nalgebra, the steer-torque-to-lean zeros
//! against the Rosenbrock system matrix and a companion matrix, the weave period and phase lag against
//! the seed's appendix and an independent eigenvector.

use crate::support::{list, reference, root, whipple};
use nalgebra::{Complex, DMatrix, DVector};
use whipple::bike::Benchmark;
use whipple::control::{self, C64, Input, Output};
use whipple::linear::Matrices;

fn bench() -> Matrices {
    Matrices::from_benchmark(&Benchmark::meijaard2007())
}

const INPUTS: [Input; 3] = [Input::LeanTorque, Input::SteerTorque, Input::SteerAngle];
const OUTPUTS: [Output; 4] = [
    Output::Lean,
    Output::Steer,
    Output::LeanRate,
    Output::SteerRate,
];

#[test]
fn poles_are_the_reference_eigenvalues() {
    let r = reference("benchmark.toml");
    let m = bench();
    let t = &r["computed_hp"]["eigenvalues"];
    let speeds = list(&t["v"]);
    let (wr, wi) = (list(&t["weave_re"]), list(&t["weave_im"]));
    let (capsize, castor) = (list(&t["capsize"]), list(&t["castering"]));
    for (k, &v) in speeds.iter().enumerate() {
        let want: Vec<C64> = if k == 0 {
            list(&t["v0_real"])
                .iter()
                .map(|&x| C64::new(x, 0.0))
                .collect()
        } else {
            vec![
                C64::new(wr[k], wi[k]),
                C64::new(wr[k], -wi[k]),
                C64::new(capsize[k], 0.0),
                C64::new(castor[k], 0.0),
            ]
        };
        for input in [Input::LeanTorque, Input::SteerTorque] {
            for output in OUTPUTS {
                let tf = control::transfer_function(&m, v, input, output).unwrap();
                assert_eq!(tf.poles.len(), 4);
                assert_eq!(tf.denominator.len(), 5);
                for w in &want {
                    let d = tf
                        .poles
                        .iter()
                        .map(|p| (p - w).norm())
                        .fold(f64::INFINITY, f64::min);
                    assert!(d < 1e-12, "v = {v}: {w} is {d:e} from {:?}", tf.poles);
                }
            }
        }
    }
}

/// A few deterministic pseudo-random numbers in [−1, 1).
fn randoms(n: usize) -> Vec<f64> {
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
        .collect()
}

fn cmat(rows: &[Vec<f64>]) -> DMatrix<Complex<f64>> {
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| {
        Complex::new(rows[i][j], 0.0)
    })
}

#[test]
fn transfer_functions_equal_the_state_space_resolvent() {
    let m = bench();
    let r = randoms(400);
    let mut checked = 0;
    for v in [0.0, 1.0, 4.6, 6.0, -2.5, 10.0] {
        for input in INPUTS {
            for output in OUTPUTS {
                let Ok(tf) = control::transfer_function(&m, v, input, output) else {
                    assert_eq!(input, Input::SteerAngle);
                    assert!(matches!(output, Output::Steer | Output::SteerRate));
                    continue;
                };
                let ss = &tf.state_space;
                let (a, b, c, d) = (cmat(&ss.A), cmat(&ss.B), cmat(&ss.C), cmat(&ss.D));
                let n = a.nrows();
                // The input direction: a torque's column, or case A's [δ, δ̇, δ̈] = [1, s, s²] δ.
                for k in 0..r.len() / 2 {
                    let s = Complex::new(10.0 * r[2 * k], 10.0 * r[2 * k + 1]);
                    let dir: DVector<Complex<f64>> = match input {
                        Input::LeanTorque => DVector::from_vec(vec![1.0.into(), 0.0.into()]),
                        Input::SteerTorque => DVector::from_vec(vec![0.0.into(), 1.0.into()]),
                        Input::SteerAngle => DVector::from_vec(vec![1.0.into(), s, s * s]),
                    };
                    let resolvent = DMatrix::<Complex<f64>>::identity(n, n) * s - &a;
                    let x = resolvent.lu().solve(&(&b * &dir)).unwrap();
                    let want = (&c * x + &d * &dir)[0];
                    let got = tf.eval(C64::new(s.re, s.im));
                    let err = ((got.re - want.re).powi(2) + (got.im - want.im).powi(2)).sqrt();
                    assert!(
                        err <= 1e-12 * want.norm(),
                        "{input:?}→{output:?} v={v} s={s}: {got} vs {want} (relative {:e})",
                        err / want.norm()
                    );
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 6 * 10 * 200);
}

/// The roots of a real polynomial (ascending coefficients, leading one non-zero) as the eigenvalues
/// of its companion matrix, by nalgebra.
fn companion_roots(p: &[f64]) -> Vec<Complex<f64>> {
    let n = p.len() - 1;
    let lead = p[n];
    let mut c = DMatrix::<f64>::zeros(n, n);
    for i in 1..n {
        c[(i, i - 1)] = 1.0;
    }
    for i in 0..n {
        c[(i, n - 1)] = -p[i] / lead;
    }
    c.complex_eigenvalues().iter().copied().collect()
}

#[test]
fn steer_torque_to_lean_zeros_at_1_4_6_and_6_m_s() {
    let m = bench();
    // The zeros whipple finds (stated in the README), both real and in the left half plane.
    let stated = [
        (1.0, [-1.7087166699837386, -12.892567884358105]),
        (4.6, [-12.606486634531512, -54.55942231544097]),
        (6.0, [-16.584519519682992, -71.02318780636807]),
    ];
    for (v, want) in stated {
        let tf = control::transfer_function(&m, v, Input::SteerTorque, Output::Lean).unwrap();
        assert!(tf.right_half_plane_zeros().is_empty(), "v = {v}");
        assert_eq!(tf.zeros.len(), 2);
        for (z, w) in tf.zeros.iter().zip(want) {
            assert!(
                z.im == 0.0 && (z.re - w).abs() <= 1e-13 * w.abs(),
                "v={v}: {z}"
            );
        }
        // The (lean, steer) entry of adj P(s) = −P₁₂(s), written here from the matrices, its roots by
        // nalgebra's eigenvalues of the companion matrix.
        let cofactor = [
            -(m.g * m.K0[0][1] + v * v * m.K2[0][1]),
            -v * m.C1[0][1],
            -m.M0[0][1],
        ];
        let mut roots: Vec<f64> = companion_roots(&cofactor).iter().map(|z| z.re).collect();
        roots.sort_by(|a, b| b.total_cmp(a));
        for (z, r) in tf.zeros.iter().zip(&roots) {
            assert!((z.re - r).abs() <= 1e-12 * r.abs(), "v={v}: {z} vs {r}");
        }
        // The transmission zeros: the Rosenbrock matrix [[zI − A, −b], [c, 0]] is singular there.
        let ss = &tf.state_space;
        for z in &tf.zeros {
            let mut rosen = DMatrix::<f64>::zeros(5, 5);
            for i in 0..4 {
                for j in 0..4 {
                    rosen[(i, j)] = if i == j { z.re } else { 0.0 } - ss.A[i][j];
                }
                rosen[(i, 4)] = -ss.B[i][1];
                rosen[(4, i)] = ss.C[0][i];
            }
            let sv = rosen.singular_values();
            let (lo, hi) = (sv.min(), sv.max());
            assert!(lo <= 1e-13 * hi, "v={v} z={z}: singular values {sv}");
        }
    }
    // The known right-half-plane zero: below v = sqrt(−g K0₁₂ / K2₁₂) (0.577 m/s) the numerator's
    // constant term changes sign and one zero is real and positive.
    let v0 = (-m.g * m.K0[0][1] / m.K2[0][1]).sqrt();
    assert!((v0 - 0.577).abs() < 1e-3, "{v0}");
    let slow = control::transfer_function(&m, 0.3, Input::SteerTorque, Output::Lean).unwrap();
    let rhp = slow.right_half_plane_zeros();
    assert!(rhp.len() == 1 && rhp[0].im == 0.0, "{:?}", slow.zeros);
    let fast = control::transfer_function(&m, 0.6, Input::SteerTorque, Output::Lean).unwrap();
    assert!(fast.right_half_plane_zeros().is_empty(), "{:?}", fast.zeros);
}

#[test]
fn case_a_is_the_lean_equation_with_the_steer_given() {
    let m = bench();
    for v in [1.0, 4.6, 6.0] {
        let a = control::transfer_function(&m, v, Input::SteerAngle, Output::Lean).unwrap();
        let b = control::transfer_function(&m, v, Input::SteerTorque, Output::Lean).unwrap();
        // φ/δ = −P₁₂/P₁₁: the same numerator as steer torque → lean, the pendulum as denominator.
        assert_eq!(a.numerator, b.numerator);
        assert_eq!(a.zeros, b.zeros);
        assert_eq!(a.denominator, vec![m.g * m.K0[0][0], 0.0, m.M0[0][0]]);
        // The benchmark's lean pendulum, speed-independent (C1₁₁ = K2₁₁ = 0): ±sqrt(−g K0₁₁/M0₁₁).
        let p = (-m.g * m.K0[0][0] / m.M0[0][0]).sqrt();
        assert!((p - 3.13466385808362).abs() < 1e-13, "{p}");
        assert_eq!(a.poles.len(), 2);
        assert!((a.poles[0].re - p).abs() < 1e-14 && (a.poles[1].re + p).abs() < 1e-14);
    }
}

#[test]
fn weave_period_and_phase_lag_at_4_6_m_s() {
    let m = bench();
    let w = control::weave(&m, 4.6).unwrap();
    let lag_deg = w.phase_lag.to_degrees();
    // The seed: period ≈ 1.62 s, the steer lagging the lean by about 14.9°.
    assert!((w.period - 1.62).abs() < 0.005, "{}", w.period);
    assert!((lag_deg - 14.9).abs() < 0.05, "{lag_deg}");
    // What whipple gets (stated in the README).
    assert!(
        (w.period - 1.6223707148547297).abs() < 1e-12,
        "{}",
        w.period
    );
    assert!((lag_deg - 14.897410929149645).abs() < 1e-9, "{lag_deg}");
    // The seed's own JBike6 eigenvector (rates, steer left positive): its steer negated, the lag is
    // the same to the digits it prints; and its eigenvalue is ours.
    let seed_lean_rate = C64::new(-0.66245155444642, -0.00840242722877);
    let seed_steer_rate = C64::new(0.79840624663021, -0.20159375336979);
    let seed_lag = -(-seed_steer_rate / seed_lean_rate).arg();
    assert!(
        (seed_lag - w.phase_lag).abs() < 1e-11,
        "{seed_lag} vs {}",
        w.phase_lag
    );
    assert!((w.eigenvalue - C64::new(-0.37796622627765, 3.87284191562967)).norm() < 1e-13);
    // Independently: the eigenvalue of A by nalgebra (Schur), its eigenvector the null vector of
    // A − λI by a complex SVD.
    let tf = control::transfer_function(&m, 4.6, Input::SteerTorque, Output::Lean).unwrap();
    let a = DMatrix::from_fn(4, 4, |i, j| tf.state_space.A[i][j]);
    let lambda = a
        .complex_eigenvalues()
        .iter()
        .copied()
        .filter(|z| z.im > 0.0)
        .min_by(|x, y| {
            let d = |z: &Complex<f64>| (z.re - w.eigenvalue.re).hypot(z.im - w.eigenvalue.im);
            d(x).total_cmp(&d(y))
        })
        .unwrap();
    assert!((lambda.im - w.eigenvalue.im).abs() < 1e-12 * lambda.im);
    let period = std::f64::consts::TAU / lambda.im;
    assert!((period - w.period).abs() < 1e-12 * period, "{period}");
    let shifted = cmat(&tf.state_space.A) - DMatrix::<Complex<f64>>::identity(4, 4) * lambda;
    let svd = shifted.svd(false, true);
    let k = svd.singular_values.imin();
    let x = svd.v_t.unwrap().row(k).map(|z| z.conj());
    let lag = -(x[1] / x[0]).arg();
    assert!(
        (lag - w.phase_lag).abs() < 1e-10,
        "{lag} vs {}",
        w.phase_lag
    );
}

fn run(args: &[&str]) -> std::process::Output {
    whipple()
        .arg("control")
        .arg(root().join("bikes/benchmark.toml"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn the_json_has_exactly_its_keys() {
    let out = run(&["--speed", "4.6", "--format", "json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let keys: Vec<&str> = j.as_object().unwrap().keys().map(String::as_str).collect();
    for key in [
        "A",
        "B",
        "C",
        "D",
        "numerator",
        "denominator",
        "poles",
        "zeros",
        "dc_gain",
        "right_half_plane_zeros",
        "weave_period",
        "weave_phase_lag_deg",
    ] {
        assert!(keys.contains(&key), "{key} missing from {keys:?}");
    }
    assert_eq!(j["A"].as_array().unwrap().len(), 4);
    assert_eq!(j["B"][0].as_array().unwrap().len(), 2);
    assert_eq!(j["denominator"].as_array().unwrap().len(), 5);
    let pole = &j["poles"][0];
    // (serde_json reads floats to within an ulp, not exactly.)
    assert!((pole["re"].as_f64().unwrap() + 0.377966226277663).abs() < 1e-15);
    assert!((pole["im"].as_f64().unwrap() - 3.8728419156297424).abs() < 1e-14);
    assert!((j["weave_phase_lag_deg"].as_f64().unwrap() - 14.9).abs() < 0.05);
    assert!(j["dc_gain"].is_number());
    // Below the weave's bifurcation: no weave keys; the RHP zero listed.
    let out = run(&["--speed", "0.3", "--format", "json"]);
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(j.get("weave_period").is_none() && j.get("weave_phase_lag_deg").is_none());
    assert_eq!(j["right_half_plane_zeros"].as_array().unwrap().len(), 1);
    // Text: the lines a reader looks for.
    let out = run(&["--speed", "4.6", "--input", "steer-angle"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("weave period = 1.6223707148547297 s"),
        "{text}"
    );
    assert!(text.contains("right-half-plane zeros = none"), "{text}");
    assert!(text.contains("state x = [phi, phidot], input u = [delta, deltadot, deltaddot]"));
}

#[test]
fn bad_input_is_exit_status_2() {
    for args in [
        &["--speed", "nan"][..],
        &["--speed", "inf"],
        &["--speed", "1e5"],
        &["--speed", "-10001"],
        &["--speed", "fast"],
        &[],
        &["--speed", "5", "--input", "yaw-torque"],
        &["--speed", "5", "--output", "yaw"],
        &[
            "--speed",
            "5",
            "--input",
            "steer-angle",
            "--output",
            "steer",
        ],
    ] {
        let out = run(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{err}");
        assert!(out.stdout.is_empty(), "{args:?}");
    }
    let out = run(&[
        "--speed",
        "5",
        "--input",
        "steer-angle",
        "--output",
        "steer-rate",
    ]);
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("the steer angle is the input of case A")
    );
    let out = run(&["--speed", "1e5"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("beyond the speed limit"));
}

#[test]
fn analyze_weave_at_prints_the_weave_of_control() {
    let bike = root().join("bikes/benchmark.toml");
    let out = whipple()
        .arg("analyze")
        .arg(&bike)
        .args(["--weave-at", "4.6", "--format", "json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let w = control::weave(&bench(), 4.6).unwrap();
    // (serde_json reads floats to within an ulp, not exactly.)
    let period = j["weave_at"]["weave_period"].as_f64().unwrap();
    let lag = j["weave_at"]["weave_phase_lag_deg"].as_f64().unwrap();
    assert!((period - w.period).abs() <= 1e-15 * w.period, "{period}");
    assert!((lag - w.phase_lag.to_degrees()).abs() <= 1e-13, "{lag}");
    // Without the flag, no such key (the output is as before); a bad speed is exit status 2.
    let plain = whipple()
        .arg("analyze")
        .arg(&bike)
        .args(["--format", "json"])
        .output()
        .unwrap();
    let j: serde_json::Value = serde_json::from_slice(&plain.stdout).unwrap();
    assert!(j.get("weave_at").is_none());
    let bad = whipple()
        .arg("analyze")
        .arg(&bike)
        .args(["--weave-at", "inf"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    let slow = whipple()
        .arg("analyze")
        .arg(&bike)
        .args(["--weave-at", "0.2"])
        .output()
        .unwrap();
    let text = String::from_utf8(slow.stdout).unwrap();
    assert!(text.contains("weave at 0.2 m/s: none"), "{text}");
}
