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
//!
//! The samples are at t_k = k·DT, as the linear responses' are: ode_solvers' dense output adds DT
//! up (k rounding errors by the k-th sample) and gives the sample at T from whichever step took the
//! one before it (an extrapolation where that step ends before T), so the sample at T is the
//! accepted state there and every other is moved onto k·DT by its rate ([`MAX_STEP`] says why the
//! steps are bounded).

use super::{Lost, Torques, Whipple, combine};
use crate::control::simulate::{Sample, Simulation, Torque};
use crate::nonlinear::{FRONT_WHEEL, REAR_WHEEL};
use ode_solvers::dop_shared::{IntegrationError, OutputType};
use ode_solvers::{Dop853, SVector, System};
use std::cell::{Cell, RefCell};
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
    if phi.is_nan() || phi.abs() >= FRAC_PI_2 {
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
    track: &'a Track,
}

/// One evaluation of the right-hand side: its time and state, whether it had a motion, and the
/// fall where a finite state had none.
#[derive(Clone, Copy)]
struct Eval {
    t: f64,
    y: State,
    ok: bool,
    fall: Option<Fall>,
}

/// What the right-hand side saw: its evaluations since the last accepted step, the last accepted
/// state, the fall an accepted step reached past, the counts.
struct Track {
    log: RefCell<Vec<Eval>>,
    accepted: Cell<(f64, State)>,
    past: Cell<Option<Fall>>,
    evaluations: Cell<u32>,
    steps: Cell<u32>,
}

impl Track {
    /// The fall of the evaluations since the last accepted step: the last of a finite state (a
    /// stage after a NaN one is NaN itself, and a roll of NaN is no fall to the roll).
    fn fall(&self) -> Option<Fall> {
        self.log.borrow().iter().rev().find_map(|e| e.fall)
    }
}

impl System<f64, State> for Rhs<'_> {
    fn system(&self, t: f64, y: &State, dy: &mut State) {
        let tr = self.track;
        tr.evaluations.set(tr.evaluations.get().saturating_add(1));
        let (ok, fall) = match derivative(self.model, y, &self.inputs) {
            Ok(d) => {
                *dy = d;
                (true, None)
            }
            Err(f) => {
                dy.fill(f64::NAN);
                (false, y.iter().all(|x| x.is_finite()).then_some(f))
            }
        };
        tr.log.borrow_mut().push(Eval { t, y: *y, ok, fall });
    }

    /// Called after each accepted step ending at `x`. The integrator has evaluated its end there
    /// (the FSAL stage: the accepted state) and then three stages inside it for the dense output.
    /// A NaN of a rejected step is no fall; one at the accepted state or at those stages is (the
    /// step reached past a boundary, and its samples would be NaN): the run stops, its last state
    /// the previous step's.
    fn solout(&mut self, x: f64, _y: &State, _dy: &State) -> bool {
        let tr = self.track;
        tr.steps.set(tr.steps.get().saturating_add(1));
        let mut log = tr.log.borrow_mut();
        let end = log.iter().rposition(|e| e.t == x);
        if let Some(i) = end {
            if log[i..].iter().all(|e| e.ok) {
                tr.accepted.set((x, log[i].y));
            } else {
                let fall = log[i..].iter().find_map(|e| e.fall).unwrap_or(Fall::Roll);
                tr.past.set(Some(fall));
                return true;
            }
        }
        log.clear();
        false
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
    /// The last accepted state of the integrator and its time: at the fall (the last instant
    /// with a motion, to a few units in the last place), or at the duration itself.
    pub last: (f64, State),
    /// Right-hand sides evaluated.
    pub evaluations: u32,
    /// Steps accepted.
    pub steps: u32,
    /// The inputs that acted.
    pub inputs: Inputs,
}

impl Run {
    /// The samples as the linear responses give them: t, [φ, δ, φ̇, δ̇] and the torques acting.
    pub fn samples(&self) -> Vec<Sample> {
        use index::*;
        self.t
            .iter()
            .zip(&self.states)
            .map(|(&t, y)| {
                let torques = self.inputs.at(y);
                Sample {
                    t,
                    x: [y[ROLL], y[STEER], y[ROLL_RATE], y[STEER_RATE]],
                    lean_torque: torques.lean,
                    steer_torque: torques.steer,
                }
            })
            .collect()
    }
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
    if phi.is_nan() || phi.abs() >= FRAC_PI_2 {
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
    let track = Track {
        log: RefCell::new(Vec::new()),
        accepted: Cell::new((0.0, y0)),
        past: Cell::new(None),
        evaluations: Cell::new(0),
        steps: Cell::new(0),
    };
    let rhs = Rhs {
        model,
        inputs,
        track: &track,
    };
    // ode_solvers' defaults (Hairer's: safety 0.9, no PI term, step factors 1/0.333 to 6, 10^5
    // steps, a stiffness test every 1000), and steps of at most MAX_STEP.
    let mut solver = Dop853::from_param(
        rhs,
        0.0,
        duration,
        step,
        y0,
        tol.rtol,
        tol.atol,
        0.9,
        0.0,
        0.333,
        6.0,
        MAX_STEP.min(duration),
        0.0,
        100_000,
        1000,
        OutputType::Dense,
    );
    let result = solver.integrate();
    let (t, states) = solver.results().get();
    let (mut t, mut states) = (t.clone(), states.clone());
    let last = track.accepted.get();
    let end = match result {
        // An accepted step that reached past a fall: the fall is within it, after the last
        // accepted state (found only to within that step; the stages' NaNs make this rare).
        Ok(_) => match track.past.get() {
            Some(reason) => End::Fell {
                time: last.0,
                reason,
            },
            None => End::Completed,
        },
        // The step shrank onto a boundary where the right-hand side stops: a fall. Without a NaN
        // since the last accepted step it is the integrator's own limit (a tolerance too fine for
        // f64), not a fall.
        Err(IntegrationError::StepSizeUnderflow { x }) => match track.fall() {
            Some(reason) => End::Fell { time: x, reason },
            None => {
                return Err(NonlinearRunError::Integrator {
                    time: x,
                    reason:
                        "the step size underflowed without a fall (are the tolerances too fine \
                             for f64?)"
                            .to_string(),
                });
            }
        },
        Err(e) => {
            return Err(NonlinearRunError::Integrator {
                time: last.0,
                reason: e.to_string(),
            });
        }
    };
    match end {
        End::Fell { time, .. } => {
            // Keep the samples up to the last accepted state, the fall's.
            let keep = t.iter().take_while(|&&ti| ti <= time).count();
            t.truncate(keep);
            states.truncate(keep);
        }
        End::Completed => {
            // ode_solvers pushes the sample at T by its dense output of the step where the one
            // before T was taken, which may end before T (an extrapolation; a whole run's, for
            // DT = T): the sample at T is the accepted state there.
            if let (Some(tl), Some(yl)) = (t.last_mut(), states.last_mut())
                && (*tl - duration).abs() <= ENDPOINT
            {
                *tl = last.0;
                *yl = last.1;
            }
        }
    }
    on_grid(&mut t, &mut states, step);
    Ok(Run {
        t,
        states,
        end,
        last,
        evaluations: track.evaluations.get(),
        steps: track.steps.get(),
        inputs,
    })
}

/// The longest step (s). The dense output between a step's ends is not error-controlled: in a
/// quiescent motion (a steady turn) DOP853 takes steps of 0.5 s whose ends are right to 1e-14
/// while its samples inside are off by 4e-8 rad; with steps of at most 0.1 s they are right to
/// 1e-15, at about twice the evaluations of the seed's weave.
pub const MAX_STEP: f64 = 0.1;

/// How near T ode_solvers takes a dense-output time for T itself (s).
const ENDPOINT: f64 = 1e-9;

/// Moves the samples from the times of ode_solvers' dense output, DT added up (k DT off by up to
/// k rounding errors), onto t_k = k DT, the linear responses' times: each state moved by the
/// difference times its rate from its neighbours (an error of the difference squared).
fn on_grid(t: &mut [f64], states: &mut [State], step: f64) {
    let n = t.len();
    if n < 2 {
        return;
    }
    let rate = |k: usize| {
        let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
        (states[b] - states[a]) / (t[b] - t[a])
    };
    let moved: Vec<(f64, State)> = (0..n)
        .map(|k| {
            let tk = k as f64 * step;
            (tk, states[k] + rate(k) * (tk - t[k]))
        })
        .collect();
    for (k, (tk, y)) in moved.into_iter().enumerate() {
        t[k] = tk;
        states[k] = y;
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
