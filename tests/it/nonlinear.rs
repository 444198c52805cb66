//! The nonlinear Whipple bicycle against published numbers and the linear engine.

use crate::support::{list, reference, root};
use std::f64::consts::PI;
use whipple::bike::Bike;
use whipple::charpoly::CharPoly;
use whipple::dual::Tangent;
use whipple::linear::Matrices;
use whipple::nonlinear::linearize::{self, distance};
use whipple::nonlinear::vec3::V3;
use whipple::nonlinear::{REAR_WHEEL, Torques, Whipple, combine};

fn model(name: &str) -> (Whipple, whipple::benchmark::Benchmark) {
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

/// The seed's case (4.6 m/s, lean rate 0.5 rad/s, no torque, 10 s): energy conserved to 1e-9
/// relative, the constraints' residuals below 1e-12.
#[test]
fn energy_is_conserved_and_the_constraints_hold() {
    use whipple::control::simulate::Simulation;
    use whipple::nonlinear::simulate::{End, Tolerances, derived, simulate};
    let (model, _) = model("benchmark.toml");
    let sim = Simulation {
        speed: 4.6,
        initial: [0.0, 0.0, 0.5, 0.0],
        duration: 10.0,
        step: 0.01,
        ..Default::default()
    };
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
