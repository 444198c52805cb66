//! Time responses of the nonlinear bicycle: its state integrated by the adaptive Dormand–Prince
//! 8(5,3) method of `ode_solvers` (`Dop853`, error control on every component, dense output at the
//! sample step), with the same inputs as the linear responses of `control::simulate` (initial
//! state, step or impulse torques, a steer-torque state feedback).
//!
//! A fall ends a run: the roll reaching ±π/2, a wheel's normal force becoming negative (it would
//! lift off the ground), or a configuration where the front wheel cannot touch the ground. The
//! right-hand side is not defined past a fall, so there it is NaN: the integrator rejects every
//! step that reaches past it and shrinks its step onto the boundary until the step underflows,
//! which gives the time of the fall to a few units in the last place. No sample past it is kept, so
//! no sample is NaN.

use super::{Lost, Torques, Whipple, combine};
use crate::control::simulate::{Simulation, Torque};
use crate::nonlinear::{FRONT_WHEEL, REAR_WHEEL};
use ode_solvers::dop_shared::IntegrationError;
use ode_solvers::{Dop853, SVector, System};
use std::cell::Cell;
use std::f64::consts::FRAC_PI_2;

/// The integrated state: x, y (m, the rear contact point), yaw, roll, steer, the rear and the
/// front wheel's angles (rad, relative to their frames), roll rate, steer rate (rad/s), speed of
/// the rear contact point (m/s).
pub type State = SVector<f64, 10>;

/// Indices into [`State`].
pub mod index {
    /// x (m).
    pub const X: usize = 0;
    /// y (m).
    pub const Y: usize = 1;
    /// Yaw ψ (rad).
    pub const YAW: usize = 2;
    /// Roll φ (rad).
    pub const ROLL: usize = 3;
    /// Steer δ (rad).
    pub const STEER: usize = 4;
    /// The rear wheel's angle relative to the rear frame (rad).
    pub const REAR_WHEEL: usize = 5;
    /// The front wheel's angle relative to the front frame (rad).
    pub const FRONT_WHEEL: usize = 6;
    /// φ̇ (rad/s).
    pub const ROLL_RATE: usize = 7;
    /// δ̇ (rad/s).
    pub const STEER_RATE: usize = 8;
    /// The rear contact's speed v (m/s).
    pub const SPEED: usize = 9;
}

/// Why a run ended before its duration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Fall {
    /// |φ| reached π/2.
    #[error("the roll reached ±π/2")]
    Roll,
    /// The rear wheel's normal force became negative.
    #[error("the rear wheel left the ground (its normal force became negative)")]
    RearLifts,
    /// The front wheel's normal force became negative.
    #[error("the front wheel left the ground (its normal force became negative)")]
    FrontLifts,
    /// No motion of the model there.
    #[error("{0}")]
    Lost(#[from] Lost),
}

/// What a nonlinear run cannot do.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NonlinearRunError {
    /// A number that must be finite is not, or a time that must be positive is not.
    #[error("{name} = {value}: it must be a finite number{rule}")]
    Invalid {
        /// What it is.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The rest of the rule.
        rule: &'static str,
    },
    /// Case A (a given steer angle) has no nonlinear counterpart here.
    #[error(
        "a given steer angle (case A) is a linear idealization (a steer step makes the steer rate an impulse); the nonlinear model takes a steer torque or a gain (case B) instead"
    )]
    CaseA,
    /// The initial state is past a fall.
    #[error("the initial state has no motion: {0}")]
    Start(Fall),
    /// The integrator gave up.
    #[error("the integrator stopped at t = {time} s: {reason}")]
    Integrator {
        /// Where.
        time: f64,
        /// Why.
        reason: String,
    },
    /// Too many samples.
    #[error("duration {duration} s at step {step} s gives more than {MAX_SAMPLES} samples")]
    TooManySamples {
        /// T.
        duration: f64,
        /// DT.
        step: f64,
    },
}

/// The most samples of one nonlinear run.
pub const MAX_SAMPLES: f64 = 1e7;

/// The integrator's tolerances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative.
    pub rtol: f64,
    /// Absolute.
    pub atol: f64,
}

impl Tolerances {
    /// The default of `whipple simulate --model nonlinear`: energy is kept to ~1e-11 over 10 s.
    pub const FINE: Tolerances = Tolerances {
        rtol: 1e-12,
        atol: 1e-12,
    };
    /// The studies' (a verdict on recovering, not a table of states).
    pub const STUDY: Tolerances = Tolerances {
        rtol: 1e-9,
        atol: 1e-9,
    };
}

/// The inputs acting during a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    /// A constant lean torque (N m).
    pub lean: f64,
    /// A constant steer torque (N m).
    pub steer: f64,
    /// The steer-torque feedback T_δ = −K [φ, δ, φ̇, δ̇].
    pub gain: [f64; 4],
}

impl Inputs {
    /// The torques at state `y`.
    pub fn at(&self, y: &State) -> Torques<f64> {
        use index::*;
        let x = [y[ROLL], y[STEER], y[ROLL_RATE], y[STEER_RATE]];
        let k = &self.gain;
        Torques {
            lean: self.lean,
            steer: self.steer - (k[0] * x[0] + k[1] * x[1] + k[2] * x[2] + k[3] * x[3]),
        }
    }
}

/// The state's rate of change, or the fall the state is past.
pub fn derivative(model: &Whipple, y: &State, inputs: &Inputs) -> Result<State, Fall> {
    use index::*;
    let (phi, delta) = (y[ROLL], y[STEER]);
    if !(phi.abs() < FRAC_PI_2) {
        return Err(Fall::Roll);
    }
    let u = [y[ROLL_RATE], y[STEER_RATE], y[SPEED]];
    let (m, normal) = model.normal_forces(phi, delta, u, inputs.at(y))?;
    if normal[0] < 0.0 {
        return Err(Fall::RearLifts);
    }
    if normal[1] < 0.0 {
        return Err(Fall::FrontLifts);
    }
    let (s, c) = y[YAW].sin_cos();
    let v = y[SPEED];
    Ok(State::from([
        v * c,
        v * s,
        m.rates[0],
        u[0],
        u[1],
        m.spin[0],
        m.spin[1],
        m.accel[0],
        m.accel[1],
        m.accel[2],
    ]))
}

struct Rhs<'a> {
    model: &'a Whipple,
    inputs: Inputs,
    fall: &'a Cell<Option<Fall>>,
}

impl System<f64, State> for Rhs<'_> {
    fn system(&self, _t: f64, y: &State, dy: &mut State) {
        match derivative(self.model, y, &self.inputs) {
            Ok(d) => *dy = d,
            Err(f) => {
                self.fall.set(Some(f));
                dy.fill(f64::NAN);
            }
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum End {
    /// It reached its duration.
    Completed,
    /// It fell at `time` (s).
    Fell {
        /// The time of the fall (s): the last instant of the motion.
        time: f64,
        /// Why.
        reason: Fall,
    },
}

/// A run: its samples at 0, DT, 2 DT, … (up to the duration or the fall), how it ended, and the
/// integrator's work.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// The sample times (s).
    pub t: Vec<f64>,
    /// The states there.
    pub states: Vec<State>,
    /// How it ended.
    pub end: End,
    /// The state at the fall (or at the end).
    pub last: (f64, State),
    /// Right-hand sides evaluated.
    pub evaluations: u32,
    /// Steps accepted.
    pub steps: u32,
    /// The inputs that acted.
    pub inputs: Inputs,
}

/// The initial state and the inputs of `sim` (the speed, the initial [φ, δ, φ̇, δ̇], torques and
/// gain), impulses applied as the jump of u they cause.
pub fn start(model: &Whipple, sim: &Simulation) -> Result<(State, Inputs), NonlinearRunError> {
    let bad = |name, value, rule| NonlinearRunError::Invalid { name, value, rule };
    if sim.steer_angle.is_some() {
        return Err(NonlinearRunError::CaseA);
    }
    let names = ["lean", "steer", "lean rate", "steer rate"];
    for (name, value) in names.into_iter().zip(sim.initial) {
        if !value.is_finite() {
            return Err(bad(name, value, ""));
        }
    }
    if !sim.speed.is_finite() {
        return Err(bad("speed", sim.speed, ""));
    }
    for (name, value) in [("duration", sim.duration), ("step", sim.step)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(bad(name, value, " greater than 0 s"));
        }
    }
    if sim.duration / sim.step + 1.0 > MAX_SAMPLES {
        return Err(NonlinearRunError::TooManySamples {
            duration: sim.duration,
            step: sim.step,
        });
    }
    let (mut lean, mut steer) = (0.0, 0.0);
    let (mut lean_j, mut steer_j) = (0.0, 0.0);
    for (torque, (step, jump)) in [
        (sim.lean_torque, (&mut lean, &mut lean_j)),
        (sim.steer_torque, (&mut steer, &mut steer_j)),
    ] {
        match torque {
            Some(Torque::Step(x)) => *step = x,
            Some(Torque::Impulse(x)) => *jump = x,
            None => {}
        }
    }
    let [phi, delta, phid, deltad] = sim.initial;
    let mut y = State::zeros();
    y[index::ROLL] = phi;
    y[index::STEER] = delta;
    y[index::ROLL_RATE] = phid;
    y[index::STEER_RATE] = deltad;
    y[index::SPEED] = sim.speed;
    if !(phi.abs() < FRAC_PI_2) {
        return Err(NonlinearRunError::Start(Fall::Roll));
    }
    if lean_j != 0.0 || steer_j != 0.0 {
        let du = model
            .impulse(phi, delta, lean_j, steer_j)
            .map_err(|e| NonlinearRunError::Start(e.into()))?;
        y[index::ROLL_RATE] += du[0];
        y[index::STEER_RATE] += du[1];
        y[index::SPEED] += du[2];
    }
    let inputs = Inputs {
        lean,
        steer,
        gain: sim.gain.unwrap_or([0.0; 4]),
    };
    derivative(model, &y, &inputs).map_err(NonlinearRunError::Start)?;
    Ok((y, inputs))
}

/// Integrates from `y0` under `inputs` for `duration` seconds, samples every `step`.
pub fn integrate(
    model: &Whipple,
    y0: State,
    inputs: Inputs,
    duration: f64,
    step: f64,
    tol: Tolerances,
) -> Result<Run, NonlinearRunError> {
    let fall = Cell::new(None);
    let rhs = Rhs {
        model,
        inputs,
        fall: &fall,
    };
    let mut solver = Dop853::new(rhs, 0.0, duration, step, y0, tol.rtol, tol.atol);
    let result = solver.integrate();
    let (t, states) = solver.results().get();
    let (mut t, mut states) = (t.clone(), states.clone());
    let (end, last, stats) = match result {
        Ok(stats) => {
            // The dense output holds T itself where DT divides it; the end state is the last.
            let last = (duration, *states.last().unwrap_or(&y0));
            (End::Completed, last, Work::from(stats))
        }
        Err(IntegrationError::StepSizeUnderflow { x }) => {
            let reason = fall.get().unwrap_or(Fall::Roll);
            // Keep the samples up to the fall; the last accepted state is the fall's.
            let keep = t.iter().take_while(|&&ti| ti <= x).count();
            t.truncate(keep);
            states.truncate(keep);
            let last = (x, *states.last().unwrap_or(&y0));
            (End::Fell { time: x, reason }, last, Work::default())
        }
        Err(e) => {
            return Err(NonlinearRunError::Integrator {
                time: t.last().copied().unwrap_or(0.0),
                reason: e.to_string(),
            });
        }
    };
    Ok(Run {
        t,
        states,
        end,
        last,
        evaluations: stats.evaluations,
        steps: stats.steps,
        inputs,
    })
}

/// The integrator's counts.
#[derive(Debug, Clone, Copy, Default)]
struct Work {
    evaluations: u32,
    steps: u32,
}

impl From<ode_solvers::dop_shared::Stats> for Work {
    fn from(s: ode_solvers::dop_shared::Stats) -> Self {
        Work {
            evaluations: s.num_eval,
            steps: s.accepted_steps,
        }
    }
}

/// Simulates `sim` on the nonlinear bicycle.
pub fn simulate(
    model: &Whipple,
    sim: &Simulation,
    tol: Tolerances,
) -> Result<Run, NonlinearRunError> {
    let (y0, inputs) = start(model, sim)?;
    integrate(model, y0, inputs, sim.duration, sim.step, tol)
}

/// The quantities a sample reports beyond the state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Derived {
    /// The rear frame's pitch (rad).
    pub pitch: f64,
    /// Total energy, kinetic plus gravitational (J).
    pub energy: f64,
    /// |height of the front contact point| (m): the holonomic constraint's residual.
    pub holonomic: f64,
    /// The largest velocity component (m/s) of a wheel's material contact point that rolling
    /// without slip makes zero (all three; across its line and vertical for a skate).
    pub nonholonomic: f64,
    /// The normal forces on the rear and the front wheel (N).
    pub normal: [f64; 2],
    /// The torques acting (N m).
    pub torques: Torques<f64>,
}

/// What a sample reports beyond its state.
pub fn derived(model: &Whipple, y: &State, inputs: &Inputs) -> Result<Derived, Lost> {
    let (phi, delta) = (y[index::ROLL], y[index::STEER]);
    let u = [y[index::ROLL_RATE], y[index::STEER_RATE], y[index::SPEED]];
    let torques = inputs.at(y);
    let (m, normal) = model.normal_forces(phi, delta, u, torques)?;
    let (_, pose, part) = model.partials(phi, delta)?;
    let g = &model.geometry;
    let energy = model.energy(phi, delta, u)?;
    // The material contact points' velocities: the wheel centre's plus ω × (centre → contact).
    let residual = |body: usize, arm: super::vec3::V3<f64>, radius: f64, axle: [f64; 3]| {
        let v = combine(&part.linear[body], &u) + combine(&part.angular[body], &u).cross(arm);
        if radius > 0.0 {
            v.re().iter().fold(0.0f64, |a, x| a.max(x.abs()))
        } else {
            let lateral = axle[0] * v.0[0] + axle[1] * v.0[1];
            let norm = axle[0].hypot(axle[1]);
            (lateral / norm).abs().max(v.0[2].abs())
        }
    };
    let rear = residual(
        REAR_WHEEL,
        pose.rear_down * g.r_r,
        g.r_r,
        pose.rear_axle.re(),
    );
    let front = residual(
        FRONT_WHEEL,
        pose.front_down * g.r_f,
        g.r_f,
        pose.front_axle.re(),
    );
    Ok(Derived {
        pitch: m.pitch,
        energy,
        holonomic: pose.front_contact.0[2].abs(),
        nonholonomic: rear.max(front),
        normal,
        torques,
    })
}
