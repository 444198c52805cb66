//! `whipple simulate --model nonlinear`: the nonlinear run and its table beyond the linear one's
//! columns (the rest of the state, energy, residuals, normal forces), its schema metadata, and what
//! a fall's note says.

use anyhow::{Result, anyhow};
use std::collections::HashMap;
use whipple::benchmark::Benchmark;
use whipple::control::simulate::Simulation;
use whipple::nonlinear::Whipple;
use whipple::nonlinear::simulate::{
    End, Fall, NonlinearRunError, Run, State, Tolerances, derived, index, simulate,
};

/// The nonlinear run of `sim` (checked as the linear one is) on the bike `b`, its errors naming the
/// flags (`initial`: the `--initial` pairs given).
pub fn run(
    b: &Benchmark,
    sim: &Simulation,
    tol: Tolerances,
    initial: &str,
) -> Result<(Whipple, Run)> {
    let model = Whipple::new(b);
    let run = simulate(&model, sim, tol).map_err(|e| match e {
        NonlinearRunError::Start(Fall::Roll) => anyhow!(
            "--initial lean={} with --model nonlinear: the lean must be within ±π/2 \
             (|lean| < {} rad); at ±π/2 the bike lies on the ground",
            sim.initial[0],
            std::f64::consts::FRAC_PI_2
        ),
        NonlinearRunError::Start(f) => anyhow!(
            "--initial {initial} --speed {} with --model nonlinear: the initial state (after any \
             impulse) must have a motion with both wheels on the ground; here {f}",
            sim.speed
        ),
        NonlinearRunError::Integrator { .. } => {
            anyhow!(
                "--rtol {:e} --atol {:e}: {e} (where the bike is about to fall with its wheels \
                 nearly flat, its speeds grow without bound and rounding may keep the \
                 integrator from these tolerances: a larger --rtol and --atol, e.g. 1e-9, \
                 reach the fall)",
                tol.rtol,
                tol.atol
            )
        }
        e => anyhow!("{e}"),
    })?;
    Ok((model, run))
}

/// What a run's end says: `None` where it completed, else the note of its fall (`what`: the
/// table, the response drawn).
pub fn fall_note(run: &Run, what: &str) -> Option<String> {
    let End::Fell { time, reason } = run.end else {
        return None;
    };
    let last = match run.t.last() {
        // As the table has it, less the rounding of k·DT (41 × 0.005 = 0.20500000000000002).
        Some(t) => format!(
            "its last sample before it, t = {} s",
            (t * 1e12).round() / 1e12
        ),
        None => "no sample".to_string(),
    };
    Some(format!(
        "the bike fell at t = {time:.4} s: {reason}; {what} ends at {last}"
    ))
}

/// The fall's reason in a few words, for a figure's label.
pub fn fall_short(reason: Fall) -> &'static str {
    match reason {
        Fall::Roll => "the roll reached ±π/2",
        Fall::RearLifts => "the rear wheel lifted",
        Fall::FrontLifts => "the front wheel lifted",
        Fall::Lost(_) => "no ground contact",
    }
}

/// The nonlinear table's columns after the linear ones: name, unit, description.
pub const COLUMNS: [(&str, &str, &str); 12] = [
    (
        "x",
        "m",
        "the rear contact point along the ground's x axis (forward at t = 0)",
    ),
    (
        "y",
        "m",
        "the rear contact point along the ground's y axis (right at t = 0)",
    ),
    (
        "yaw",
        "rad",
        "yaw: the heading of the rear wheel's line on the ground from x, positive to the right",
    ),
    (
        "pitch",
        "rad",
        "the rear frame's pitch, positive nose up (0 upright and straight ahead), from the front wheel on the ground",
    ),
    (
        "rear_wheel",
        "rad",
        "the rear wheel's angle relative to the rear frame",
    ),
    (
        "front_wheel",
        "rad",
        "the front wheel's angle relative to the front frame",
    ),
    (
        "speed",
        "m/s",
        "the rear contact point's speed along its line",
    ),
    (
        "energy",
        "J",
        "total energy: kinetic plus gravitational, zero height at the ground",
    ),
    (
        "holonomic_residual",
        "m",
        "the front contact point's distance from the ground (0 but for rounding)",
    ),
    (
        "nonholonomic_residual",
        "m/s",
        "the largest velocity component of a wheel's contact point that rolling without slip makes 0",
    ),
    (
        "normal_rear",
        "N",
        "the ground's normal force on the rear wheel, positive pushing up",
    ),
    (
        "normal_front",
        "N",
        "the ground's normal force on the front wheel, positive pushing up",
    ),
];

/// The nonlinear row of state `y` at `t` into `row` (the columns of `simulate::nonlinear_columns`; `lean`
/// whether the table has `T_phi`).
pub fn row(
    model: &Whipple,
    run: &Run,
    t: f64,
    y: &State,
    lean: bool,
    row: &mut Vec<f64>,
) -> Result<()> {
    use index::*;
    let d = derived(model, y, &run.inputs)
        .map_err(|e| anyhow!("the nonlinear state at t = {t} s has no motion: {e}"))?;
    row.clear();
    row.extend([
        t,
        y[ROLL],
        y[STEER],
        y[ROLL_RATE],
        y[STEER_RATE],
        d.torques.steer,
    ]);
    if lean {
        row.push(d.torques.lean);
    }
    row.extend([
        y[X],
        y[Y],
        y[YAW],
        d.pitch,
        y[REAR_WHEEL],
        y[FRONT_WHEEL],
        y[SPEED],
        d.energy,
        d.holonomic,
        d.nonholonomic,
        d.normal[0],
        d.normal[1],
    ]);
    for x in row.iter_mut() {
        *x += 0.0;
    }
    Ok(())
}

/// The nonlinear table's metadata beyond the linear one's: the model, the tolerances, how the run
/// ended (`completed`, or `fell` with `fall_time` in s and `fall_reason`).
pub fn metadata(run: &Run, tol: Tolerances) -> HashMap<String, String> {
    let mut m = HashMap::from([
        ("model".to_string(), "nonlinear".to_string()),
        ("integrator".to_string(), "DOP853 (ode_solvers)".to_string()),
        ("rtol".to_string(), format!("{:e}", tol.rtol)),
        ("atol".to_string(), format!("{:e}", tol.atol)),
    ]);
    match run.end {
        End::Completed => {
            m.insert("end".to_string(), "completed".to_string());
        }
        End::Fell { time, reason } => {
            m.insert("end".to_string(), "fell".to_string());
            m.insert("fall_time".to_string(), time.to_string());
            m.insert("fall_reason".to_string(), reason.to_string());
        }
    }
    m
}
