//! Time responses (`whipple simulate`, `whipple::control::simulate`): the initial-value response
//! against exp(A t) x₀ from an independent complex eigendecomposition, the weave's decay, period and
//! lean–steer phase lag measured from the simulated φ(t), δ(t), a step's final value against the DC
//! gain, case A's jumps against its transfer function, a feedback gain's closed loop, bad input.

#![allow(clippy::needless_range_loop)]

use crate::support::{ok, root, whipple};
use nalgebra::{Complex, DMatrix, DVector};
use whipple::bike::Benchmark;
use whipple::control::simulate::{Sample, Simulation, Torque};
use whipple::control::{self, DcGain, Input, Output};
use whipple::linear::Matrices;

fn bench() -> Matrices {
    Matrices::from_benchmark(&Benchmark::meijaard2007())
}

fn a_matrix(m: &Matrices, v: f64) -> DMatrix<f64> {
    let a = control::state_space(m, v, Output::Lean).A;
    DMatrix::from_fn(4, 4, |i, j| a[i][j])
}

/// exp(A t) x₀ = V e^{Λ t} V⁻¹ x₀: eigenvalues by nalgebra, each eigenvector the null vector of
/// A − λI (the last right singular vector of the complex SVD).
fn exp_by_eigen(a: &DMatrix<f64>, x0: &[f64; 4], t: f64) -> [f64; 4] {
    let ac = a.map(|x| Complex::new(x, 0.0));
    let lambdas = a.complex_eigenvalues();
    let mut v = DMatrix::<Complex<f64>>::zeros(4, 4);
    for (k, l) in lambdas.iter().enumerate() {
        let shifted = &ac - DMatrix::<Complex<f64>>::identity(4, 4) * *l;
        let svd = shifted.svd(false, true);
        let vt = svd.v_t.unwrap();
        let (imin, _) = svd
            .singular_values
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.partial_cmp(b.1).unwrap())
            .unwrap();
        for i in 0..4 {
            v[(i, k)] = vt[(imin, i)].conj();
        }
    }
    let x = DVector::from_iterator(4, x0.iter().map(|&x| Complex::new(x, 0.0)));
    let c = v.clone().lu().solve(&x).unwrap();
    let e = DVector::from_iterator(4, (0..4).map(|k| (lambdas[k] * t).exp() * c[k]));
    let out = v * e;
    [out[0].re, out[1].re, out[2].re, out[3].re]
}

fn kick(v: f64, duration: f64, step: f64) -> Simulation {
    Simulation {
        speed: v,
        initial: [0.0, 0.0, 0.5, 0.0],
        duration,
        step,
        ..Default::default()
    }
}

fn samples(sim: &Simulation) -> Vec<Sample> {
    sim.prepare(&bench()).unwrap().samples().unwrap()
}

#[test]
fn initial_value_response_is_the_matrix_exponential() {
    let m = bench();
    for v in [0.0, 1.0, 4.6, 5.5, 8.0] {
        let sim = kick(v, 10.0, 0.05);
        let a = a_matrix(&m, v);
        for s in samples(&sim) {
            let want = exp_by_eigen(&a, &sim.initial, s.t);
            let scale = want.iter().fold(1.0f64, |acc, x| acc.max(x.abs()));
            for i in 0..4 {
                assert!(
                    (s.x[i] - want[i]).abs() <= 1e-10 * scale,
                    "v={v} t={} x{i}: {} vs {}",
                    s.t,
                    s.x[i],
                    want[i]
                );
            }
        }
    }
}

/// The times where column `i` crosses 0 upwards, linearly interpolated, after `from`.
fn up_crossings(s: &[Sample], i: usize, from: f64) -> Vec<f64> {
    s.windows(2)
        .filter(|w| w[0].t >= from && w[0].x[i] < 0.0 && w[1].x[i] >= 0.0)
        .map(|w| w[0].t + (w[1].t - w[0].t) * (-w[0].x[i]) / (w[1].x[i] - w[0].x[i]))
        .collect()
}

/// The weave at 4.6 m/s, measured from the simulated lean and steer: (period, phase lag in degrees,
/// decay rate from successive lean maxima).
fn measured_weave(from: f64) -> (f64, f64, f64) {
    let s = samples(&kick(4.6, 40.0, 1e-3));
    let phi = up_crossings(&s, 0, from);
    let delta = up_crossings(&s, 1, from);
    let period = (phi[phi.len() - 1] - phi[0]) / (phi.len() - 1) as f64;
    // The steer's first upward crossing after each lean one: its delay in degrees.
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
    let lag = lags.iter().sum::<f64>() / lags.len() as f64;
    // Lean maxima (parabola through the three samples around each).
    let peaks: Vec<(f64, f64)> = s
        .windows(3)
        .filter(|w| w[0].t >= from && w[1].x[0] > w[0].x[0] && w[1].x[0] >= w[2].x[0])
        .map(|w| {
            let (y0, y1, y2) = (w[0].x[0], w[1].x[0], w[2].x[0]);
            let d = 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2);
            (w[1].t + d * (w[1].t - w[0].t), y1 - 0.25 * (y0 - y2) * d)
        })
        .collect();
    let (p0, p1) = (peaks[0], peaks[peaks.len() - 1]);
    let decay = (p1.1 / p0.1).ln() / (p1.0 - p0.0);
    (period, lag, decay)
}

#[test]
fn the_weave_at_4_6_m_s_from_the_simulated_lean_and_steer() {
    let m = bench();
    let w = control::weave(&m, 4.6).unwrap();
    let (period, lag, decay) = measured_weave(15.0);
    eprintln!("measured: period {period} s, lag {lag} deg, decay {decay} 1/s; eigen: {w:?}");
    // The seed's appendix: period ≈ 1.62 s, steer lagging lean by about 14.9°.
    assert!((period - 1.622).abs() < 0.001, "period {period}");
    assert!((period - w.period).abs() < 1e-4, "{period} vs {}", w.period);
    assert!((lag - 14.9).abs() < 0.1, "lag {lag}");
    assert!(
        (lag - w.phase_lag.to_degrees()).abs() < 0.05,
        "{lag} vs {}",
        w.phase_lag.to_degrees()
    );
    // The frequency and the decay rate are the weave eigenvalue's imaginary and real parts.
    assert!((2.0 * std::f64::consts::PI / period - w.eigenvalue.im.abs()).abs() < 1e-4);
    assert!(
        (decay - w.eigenvalue.re).abs() < 2e-3,
        "decay {decay} vs {}",
        w.eigenvalue.re
    );
}

#[test]
fn a_step_torque_settles_at_the_dc_gain() {
    let m = bench();
    let v = 5.0;
    let sim = Simulation {
        speed: v,
        steer_torque: Some(Torque::Step(1.0)),
        duration: 80.0,
        step: 0.1,
        ..Default::default()
    };
    let last = *samples(&sim).last().unwrap();
    assert_eq!(last.t, 80.0);
    for (out, i) in [(Output::Lean, 0), (Output::Steer, 1)] {
        let tf = control::transfer_function(&m, v, Input::SteerTorque, out).unwrap();
        let DcGain::Finite(g) = tf.dc_gain() else {
            panic!()
        };
        assert!(
            (last.x[i] - g).abs() < 1e-8 * g.abs(),
            "{out:?}: {} vs {g}",
            last.x[i]
        );
    }
    // An impulse J is the jump B J of the initial state: the same as that initial state.
    let imp = Simulation {
        steer_torque: Some(Torque::Impulse(0.3)),
        duration: 5.0,
        ..sim.clone()
    };
    let b = control::state_space(&m, v, Output::Lean).B;
    let jump = Simulation {
        steer_torque: None,
        initial: [0.0, 0.0, 0.3 * b[2][1], 0.3 * b[3][1]],
        duration: 5.0,
        ..sim
    };
    assert_eq!(samples(&imp), samples(&jump));
}

#[test]
fn case_a_jumps_as_its_transfer_function_says() {
    let m = bench();
    let (v, d0) = (4.6, 0.01);
    let sim = Simulation {
        speed: v,
        steer_angle: Some(d0),
        duration: 2.0,
        step: 1e-3,
        ..Default::default()
    };
    let s = samples(&sim);
    let tf = control::transfer_function(&m, v, Input::SteerAngle, Output::Lean).unwrap();
    let (n, d) = (&tf.numerator, &tf.denominator);
    // Initial value theorem for a step δ₀/s: φ(0⁺) = G(∞) δ₀, φ̇(0⁺) = (n₁ − G(∞) d₁)/d₂ δ₀.
    let g_inf = n[2] / d[2];
    assert!((s[0].x[0] - g_inf * d0).abs() < 1e-15);
    assert!((s[0].x[2] - (n[1] - g_inf * d[1]) / d[2] * d0).abs() < 1e-14);
    assert!(s.iter().all(|x| x.x[1] == d0 && x.x[3] == 0.0));
    // For t > 0 the lean equation holds with the steer held: residual by central differences.
    let (m11, c11, k11) = (d[2], d[1], d[0]);
    let k12 = -n[0];
    for k in (1..s.len() - 1).step_by(97) {
        let h = s[k + 1].t - s[k].t;
        let acc = (s[k + 1].x[2] - s[k - 1].x[2]) / (2.0 * h);
        let r = m11 * acc + c11 * s[k].x[2] + k11 * s[k].x[0] + k12 * d0;
        let size = (m11 * acc).abs() + (k11 * s[k].x[0]).abs() + (k12 * d0).abs();
        assert!(r.abs() < 1e-5 * size, "t={}: {r} of {size}", s[k].t);
    }
}

#[test]
fn a_gain_closes_the_loop() {
    let m = bench();
    let v = 3.0; // below the weave speed: the open loop is unstable
    let k = [-20.0, 10.0, -5.0, 0.5];
    let b = control::state_space(&m, v, Output::Lean).B;
    let mut a = a_matrix(&m, v);
    for i in 0..4 {
        for j in 0..4 {
            a[(i, j)] -= b[i][1] * k[j];
        }
    }
    let open = a_matrix(&m, v).complex_eigenvalues();
    assert!(open.iter().any(|l| l.re > 0.0));
    let closed = a.complex_eigenvalues();
    let slowest = closed.iter().map(|l| l.re).fold(f64::MIN, f64::max);
    let sim = Simulation {
        gain: Some(k),
        ..kick(v, 10.0, 0.01)
    };
    let s = samples(&sim);
    for x in s.iter().step_by(50) {
        let want = exp_by_eigen(&a, &sim.initial, x.t);
        for i in 0..4 {
            assert!((x.x[i] - want[i]).abs() <= 1e-10, "t={} {i}", x.t);
        }
        let kx: f64 = k.iter().zip(x.x).map(|(k, x)| k * x).sum();
        assert!((x.steer_torque + kx).abs() < 1e-12);
    }
    assert!(slowest < -0.5, "{closed:?}");
    assert!(s.last().unwrap().x.iter().all(|x| x.abs() < 1e-3));
}

#[test]
fn the_command_writes_the_table_and_refuses_bad_input() {
    let bike = root().join("bikes/benchmark.toml");
    let out = ok(whipple()
        .arg("simulate")
        .arg(&bike)
        .args([
            "--speed",
            "4.6",
            "--initial",
            "lean-rate=0.5",
            "--duration",
            "1",
        ])
        .args(["--step", "0.5"])
        .output()
        .unwrap());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "t,phi,delta,phidot,deltadot,T_delta");
    assert_eq!(lines[1], "0,0,0,0.5,0,0");
    assert_eq!(lines.len(), 4);
    let dir = tempfile::tempdir().unwrap();
    let arrow = dir.path().join("s.arrow");
    ok(whipple()
        .arg("simulate")
        .arg(&bike)
        .args([
            "--speed",
            "4.6",
            "--steer-angle",
            "step:0.01",
            "--duration",
            "1",
        ])
        .args(["--step", "0.1", "--format", "arrow", "--out"])
        .arg(&arrow)
        .output()
        .unwrap());
    let batches = whipple::output::ipc::read_file(&arrow).unwrap();
    let schema = batches[0].schema();
    assert_eq!(schema.field(0).metadata()["unit"], "s");
    assert_eq!(schema.field(3).metadata()["unit"], "rad/s");
    assert_eq!(schema.fields().len(), 5);
    assert_eq!(batches[0].num_rows(), 11);
    for (args, word) in [
        (&["--initial", "lean-rate=nan"][..], "--initial"),
        (&["--initial", "speed=1"][..], "unknown key"),
        (&["--duration", "0"][..], "--duration"),
        (&["--step", "-1"][..], "--step"),
        (&["--step", "1e-7"][..], "10000000"),
        (&["--torque", "steer=ramp:1"][..], "--torque"),
        (&["--gain", "1,2,3"][..], "--gain"),
        (
            &["--steer-angle", "step:0.1", "--gain", "1,2,3,4"][..],
            "case A",
        ),
    ] {
        let mut base = vec!["--speed", "4.6", "--duration", "10", "--step", "0.01"];
        for pair in args.chunks(2) {
            if let Some(i) = base.iter().position(|a| *a == pair[0]) {
                base[i + 1] = pair[1];
            } else {
                base.extend(pair);
            }
        }
        let o = whipple()
            .arg("simulate")
            .arg(&bike)
            .args(&base)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(word), "{args:?}: {err}");
    }
}

#[test]
fn plot_simulate_draws_the_response() {
    let bike = root().join("bikes/benchmark.toml");
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "--speed",
        "4.6",
        "--initial",
        "lean-rate=0.5",
        "--duration",
        "10",
        "--step",
        "0.01",
        "--rates",
    ];
    for ext in ["png", "svg"] {
        let p = dir.path().join(format!("s.{ext}"));
        let o = ok(whipple()
            .args(["plot", "simulate"])
            .arg(&bike)
            .args(args)
            .arg("--out")
            .arg(&p)
            .output()
            .unwrap());
        assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("s.{ext}")));
        assert!(std::fs::metadata(&p).unwrap().len() > 1000);
    }
    let svg = std::fs::read_to_string(dir.path().join("s.svg")).unwrap();
    assert!(svg.contains("weave: period 1.6224 s, steer lags lean 14.9°"));
    let bad = dir.path().join("s.gif");
    let o = whipple()
        .args(["plot", "simulate"])
        .arg(&bike)
        .args(args)
        .arg("--out")
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(!bad.exists());
}

/// `whipple simulate ARGS` on the benchmark bike: (status, stdout, stderr).
fn simulate_cli(args: &[&str]) -> (Option<i32>, String, String) {
    let o = whipple()
        .arg("simulate")
        .arg(root().join("bikes/benchmark.toml"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8(o.stdout).unwrap(),
        String::from_utf8(o.stderr).unwrap(),
    )
}

/// The linear model's table is what it was before `--model` (SHA-256 of the CSV and JSON of the
/// seed's case over 2 s, written by the commit before it), and `--model linear` is the default.
#[test]
fn the_linear_table_is_unchanged() {
    use sha2::{Digest, Sha256};
    let base = [
        "--speed",
        "4.6",
        "--initial",
        "lean-rate=0.5",
        "--duration",
        "2",
        "--step",
        "0.01",
    ];
    for (extra, want) in [
        (
            &[][..],
            "5da2b4f7390fb22f93b0a1783184bf743fcda85c3faccf56cfafed105b63aaa3",
        ),
        (
            &["--model", "linear"][..],
            "5da2b4f7390fb22f93b0a1783184bf743fcda85c3faccf56cfafed105b63aaa3",
        ),
        (
            &["--format", "json"][..],
            "14f2fb46adfc1e6efaa387e80aede6a51659c79c365edf388291679946b6cc79",
        ),
    ] {
        let args: Vec<&str> = base.iter().chain(extra).copied().collect();
        let (code, out, err) = simulate_cli(&args);
        assert_eq!(code, Some(0), "{err}");
        let hash: String = Sha256::digest(out.as_bytes())
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        assert_eq!(hash, want, "{extra:?}");
    }
}

const NONLINEAR_HEADER: &str = "t,phi,delta,phidot,deltadot,T_delta,x,y,yaw,pitch,rear_wheel,\
front_wheel,speed,energy,holonomic_residual,nonholonomic_residual,normal_rear,normal_front";

/// `--model nonlinear`: the linear table's columns first, then the rest of the state and what a
/// sample reports beyond it, with units in the Arrow fields, the samples at the linear ones' times.
#[test]
fn the_nonlinear_table_has_the_linear_columns_first() {
    let args = [
        "--speed",
        "4.6",
        "--initial",
        "lean-rate=1e-3",
        "--duration",
        "2",
        "--step",
        "0.01",
    ];
    let (_, lin, _) = simulate_cli(&args);
    let nl_args: Vec<&str> = args
        .iter()
        .chain(&["--model", "nonlinear"])
        .copied()
        .collect();
    let (code, nl, err) = simulate_cli(&nl_args);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.is_empty(), "{err}");
    let nl_lines: Vec<&str> = nl.lines().collect();
    assert_eq!(nl_lines[0], NONLINEAR_HEADER);
    assert_eq!(nl_lines.len(), 202);
    // Each row: the same time as the linear row, φ within 1e-9 (O(kick³)), the speed 4.6 to 1e-6.
    for (l, n) in lin.lines().zip(&nl_lines).skip(1) {
        let l: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        let n: Vec<f64> = n.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(n.len(), 18);
        assert!(n.iter().all(|x| x.is_finite()));
        assert_eq!(l[0], n[0]);
        assert!((l[1] - n[1]).abs() < 1e-9, "{l:?} {n:?}");
        assert!((n[12] - 4.6).abs() < 1e-6 && n[14] < 1e-12 && n[15] < 1e-12);
    }
    // With a lean torque, T_phi follows T_delta as in the linear table.
    let (_, t, _) = simulate_cli(&[
        "--speed",
        "5",
        "--torque",
        "lean=step:0.1",
        "--duration",
        "0.1",
        "--step",
        "0.1",
        "--model",
        "nonlinear",
    ]);
    assert!(t.starts_with("t,phi,delta,phidot,deltadot,T_delta,T_phi,x,y,"));
    // Arrow: the units, and the model, the tolerances and the end in the schema.
    let dir = tempfile::tempdir().unwrap();
    let arrow = dir.path().join("nl.arrow");
    let path = arrow.to_str().unwrap();
    let a: Vec<&str> = nl_args
        .iter()
        .chain(&["--format", "arrow", "--out", path, "--rtol", "1e-10"])
        .copied()
        .collect();
    let (code, _, err) = simulate_cli(&a);
    assert_eq!(code, Some(0), "{err}");
    let batches = whipple::output::ipc::read_file(&arrow).unwrap();
    let schema = batches[0].schema();
    let units: Vec<&str> = schema
        .fields()
        .iter()
        .map(|f| f.metadata()["unit"].as_str())
        .collect();
    assert_eq!(
        units,
        [
            "s", "rad", "rad", "rad/s", "rad/s", "N m", "m", "m", "rad", "rad", "rad", "rad",
            "m/s", "J", "m", "m/s", "N", "N"
        ]
    );
    let meta = schema.metadata();
    assert_eq!(meta["model"], "nonlinear");
    assert_eq!(meta["end"], "completed");
    assert_eq!(meta["rtol"], "1e-10");
    assert_eq!(meta["atol"], "1e-12");
    assert_eq!(batches[0].num_rows(), 201);
}

/// A fall is a result: at 2 m/s a lean-rate kick of 1 rad/s lifts the rear wheel at t = 0.51417 s;
/// the table stops at its last sample before (t = 0.51), nothing in it NaN, status 0, and stderr
/// and the Arrow schema say where and why.
#[test]
fn a_fall_ends_the_nonlinear_table() {
    let args = [
        "--speed",
        "2",
        "--initial",
        "lean-rate=1",
        "--duration",
        "10",
        "--step",
        "0.01",
        "--model",
        "nonlinear",
    ];
    let (code, out, err) = simulate_cli(&args);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("note: the bike fell at t = 0.5142 s: the rear wheel left the ground")
            && err.contains("the table ends at its last sample before it, t = 0.51 s"),
        "{err}"
    );
    let rows: Vec<Vec<f64>> = out
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 52);
    assert_eq!(rows.last().unwrap()[0], 0.51);
    assert!(rows.iter().flatten().all(|x| x.is_finite()));
    // The rear normal force falls to 0 over the last samples.
    let n = rows.last().unwrap()[16];
    assert!(n > 0.0 && n < 0.15 * rows[0][16], "{n}");
    // JSON: the same rows, an array.
    let json: Vec<&str> = args.iter().chain(&["--format", "json"]).copied().collect();
    let (code, out, err) = simulate_cli(&json);
    assert_eq!(code, Some(0));
    assert!(err.contains("fell at t = 0.5142 s"));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v.as_array().unwrap().len(), 52);
    assert_eq!(v[51]["t"], 0.51);
    let dir = tempfile::tempdir().unwrap();
    let arrow = dir.path().join("fall.arrow");
    let path = arrow.to_str().unwrap();
    let a: Vec<&str> = args
        .iter()
        .chain(&["--format", "arrow", "--out", path])
        .copied()
        .collect();
    assert_eq!(simulate_cli(&a).0, Some(0));
    let batches = whipple::output::ipc::read_file(&arrow).unwrap();
    let meta = batches[0].schema().metadata().clone();
    assert_eq!(meta["end"], "fell");
    let time: f64 = meta["fall_time"].parse().unwrap();
    assert!((time - 0.51417).abs() < 1e-5, "{time}");
    assert!(meta["fall_reason"].contains("rear wheel"));
    assert_eq!(batches.iter().map(|b| b.num_rows()).sum::<usize>(), 52);
}

/// What the nonlinear model cannot take, and the tolerances with the linear one: status 2, the
/// flag, its value and the rule named, nothing written.
#[test]
fn the_nonlinear_model_refuses_bad_input() {
    let base = ["--speed", "4.6", "--duration", "1", "--step", "0.1"];
    for (args, words) in [
        (
            &["--model", "nonlinear", "--steer-angle", "step:0.1"][..],
            &["--steer-angle step:0.1", "case A", "steer torque"][..],
        ),
        (
            &["--rtol", "1e-9"][..],
            &["--rtol 1e-9", "linear model is exact", "--model nonlinear"][..],
        ),
        (
            &["--model", "linear", "--atol", "1e-9"][..],
            &["--atol 1e-9", "--model nonlinear"][..],
        ),
        (
            &["--model", "nonlinear", "--initial", "lean=1.6"][..],
            &["--initial lean=1.6", "±π/2"][..],
        ),
        (
            &["--model", "nonlinear", "--initial", "lean-rate=20"][..],
            &["--initial lean-rate=20", "rear wheel left the ground"][..],
        ),
        (
            &["--model", "nonlinear", "--rtol", "0"][..],
            &["--rtol", "greater than 0"][..],
        ),
        (
            &["--model", "nonlinear", "--atol", "nan"][..],
            &["--atol"][..],
        ),
        (&["--model", "quadratic"][..], &["--model"][..]),
    ] {
        let all: Vec<&str> = base.iter().chain(args).copied().collect();
        let (code, out, err) = simulate_cli(&all);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}");
        for w in words {
            assert!(err.contains(w), "{args:?}: `{w}` not in {err}");
        }
    }
}

#[test]
fn plot_simulate_overlays_the_models_and_marks_a_fall() {
    let bike = root().join("bikes/benchmark.toml");
    let dir = tempfile::tempdir().unwrap();
    let plot = |args: &[&str], name: &str| {
        let p = dir.path().join(name);
        let o = whipple()
            .args(["plot", "simulate"])
            .arg(&bike)
            .args(args)
            .arg("--out")
            .arg(&p)
            .output()
            .unwrap();
        (o, p)
    };
    let small = [
        "--speed",
        "4.6",
        "--initial",
        "lean-rate=0.5",
        "--duration",
        "10",
        "--step",
        "0.01",
    ];
    for model in ["nonlinear", "both"] {
        let args: Vec<&str> = small.iter().chain(&["--model", model]).copied().collect();
        let (o, p) = plot(&args, &format!("{model}.svg"));
        let o = ok(o);
        assert!(o.stderr.is_empty());
        let svg = std::fs::read_to_string(&p).unwrap();
        assert!(svg.contains("weave: period 1.6224 s"));
        assert!(!svg.contains("fell at"));
        if model == "both" {
            assert!(svg.contains("linear model") && svg.contains("nonlinear model"));
            assert!(svg.contains("linear (solid) and nonlinear (dashed) models"));
        } else {
            assert!(svg.contains("nonlinear model,"));
        }
    }
    let fall = [
        "--speed",
        "2",
        "--initial",
        "lean-rate=1",
        "--duration",
        "2",
        "--step",
        "0.01",
        "--model",
        "both",
        "--rates",
    ];
    let (o, p) = plot(&fall, "fall.svg");
    let o = ok(o);
    assert!(String::from_utf8_lossy(&o.stderr).contains("the bike fell at t = 0.5142 s"));
    let svg = std::fs::read_to_string(&p).unwrap();
    assert!(
        svg.contains("fell at t = 0.514 s"),
        "the fall's legend entry"
    );
    assert!(
        svg.contains("fall: the rear wheel lifted"),
        "the fall's label"
    );
    assert!(!svg.contains("NaN"));
    let (o, p) = plot(&fall, "fall.png");
    ok(o);
    assert!(std::fs::metadata(&p).unwrap().len() > 1000);
    // The tolerances are the nonlinear model's.
    let lin: Vec<&str> = small.iter().chain(&["--rtol", "1e-9"]).copied().collect();
    let (o, p) = plot(&lin, "lin.png");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--rtol 1e-9"));
    assert!(!p.exists());
}
