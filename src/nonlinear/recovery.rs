//! What a study's `[analysis] nonlinear` and `[analysis] basin` compute per design: whether the
//! nonlinear bicycle, kicked from upright straight running, recovers, and the largest kick it
//! recovers from, the question no linear tool can answer.
//!
//! A run *recovers* when it does not fall within its duration (`simulate.rs`: the roll reaching
//! ±π/2, a wheel leaving the ground, no contact) and its lean is back within the band: |φ| ≤
//! `band` × (the run's largest |φ|) at every sample of the last tenth of the duration (1000 samples
//! over the run). The band is relative so that the verdict does not depend on the kick's size where
//! the bicycle is linear: a small kick of a bicycle whose weave grows does not recover however
//! small the lean stays, and a large kick is judged by the same decay as a small one. The basin's kick
//! is found by bisection on the kick's size along one direction of the state: the largest size
//! tested that recovers, with one that does not within `tolerance` above it (or `max` itself where
//! that recovers), assuming, as bisection must, that the kicks it recovers from form an interval
//! from zero. Every reported size was simulated and recovered.

use super::Whipple;
use super::simulate::{End, Inputs, NonlinearRunError, State, Tolerances, index, integrate, start};
use crate::control::simulate::Simulation;

/// The samples of a study's run.
const SAMPLES: f64 = 1000.0;

/// The most bisection steps of a basin (the tolerance is checked to need fewer).
pub const MAX_BISECTIONS: u32 = 60;

/// `[analysis] nonlinear = { speed, initial, duration, band }`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecoverySpec {
    /// The speed v (m/s).
    pub speed: f64,
    /// The initial state [φ, δ, φ̇, δ̇] (rad, rad/s).
    pub initial: [f64; 4],
    /// The duration T (s).
    pub duration: f64,
    /// The band the lean must be back within over the last tenth of T, as a fraction of the run's
    /// largest |φ|.
    pub band: f64,
}

/// One design's nonlinear recovery.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Recovery {
    /// Not fallen, and back within the band.
    pub recovers: bool,
    /// The time of the fall (s), where it fell.
    pub fall_time: Option<f64>,
    /// max |φ| over the run (rad).
    pub max_lean: f64,
    /// The yaw at the end of the run (or at the fall) (rad): the heading change.
    pub heading_change: f64,
    /// φ at the end of the run (or at the fall) (rad).
    pub final_lean: f64,
}

/// The state of the run's start: `initial` at `speed`.
fn simulation(speed: f64, initial: [f64; 4], duration: f64) -> Simulation {
    Simulation {
        speed,
        initial,
        duration,
        step: duration / SAMPLES,
        ..Default::default()
    }
}

/// The recovery of `model` from `spec`'s kick; `None` where the run could not be made (a start
/// past a fall, the integrator giving up).
pub fn recovery(model: &Whipple, spec: &RecoverySpec) -> Option<Recovery> {
    let sim = simulation(spec.speed, spec.initial, spec.duration);
    let (y0, inputs): (State, Inputs) = match start(model, &sim) {
        Ok(s) => s,
        // A kick past a fall at once (a wheel's normal force negative from the start): it falls
        // at t = 0.
        Err(NonlinearRunError::Start(_)) => {
            return Some(Recovery {
                recovers: false,
                fall_time: Some(0.0),
                max_lean: spec.initial[0].abs(),
                heading_change: 0.0,
                final_lean: spec.initial[0],
            });
        }
        Err(_) => return None,
    };
    let run = integrate(model, y0, inputs, sim.duration, sim.step, Tolerances::STUDY).ok()?;
    let lean = |y: &State| y[index::ROLL];
    let max_lean = run
        .states
        .iter()
        .fold(lean(&run.last.1).abs(), |m, y| m.max(lean(y).abs()));
    let window = 0.9 * spec.duration;
    let (fall_time, recovers) = match run.end {
        End::Fell { time, .. } => (Some(time), false),
        End::Completed => (
            None,
            run.t
                .iter()
                .zip(&run.states)
                .filter(|(t, _)| **t >= window)
                .all(|(_, y)| lean(y).abs() <= spec.band * max_lean),
        ),
    };
    Some(Recovery {
        recovers,
        fall_time,
        max_lean,
        heading_change: run.last.1[index::YAW],
        final_lean: lean(&run.last.1),
    })
}

/// The state components a basin's kick may be along.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// φ (rad).
    Lean,
    /// δ (rad).
    Steer,
    /// φ̇ (rad/s).
    LeanRate,
    /// δ̇ (rad/s).
    SteerRate,
}

impl Direction {
    /// The names a study file gives them, and the directions.
    pub const NAMED: [(&'static str, Direction); 4] = [
        ("lean", Direction::Lean),
        ("steer", Direction::Steer),
        ("lean_rate", Direction::LeanRate),
        ("steer_rate", Direction::SteerRate),
    ];

    /// The component of [φ, δ, φ̇, δ̇].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The unit of a kick's size.
    pub fn unit(self) -> &'static str {
        match self {
            Direction::Lean | Direction::Steer => "rad",
            _ => "rad/s",
        }
    }

    /// The name.
    pub fn name(self) -> &'static str {
        Self::NAMED[self.index()].0
    }
}

/// `[analysis] basin = { speed, direction, max, tolerance, duration, band }`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BasinSpec {
    /// The speed v (m/s).
    pub speed: f64,
    /// The state component kicked.
    pub direction: Direction,
    /// The largest kick tried (the direction's unit).
    pub max: f64,
    /// The bisection's tolerance (the direction's unit).
    pub tolerance: f64,
    /// Each run's duration (s).
    pub duration: f64,
    /// The recovery band (a fraction of the largest |φ|).
    pub band: f64,
}

/// One design's basin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Basin {
    /// The largest kick size recovered from (0 where even the smallest tried is not).
    pub kick: f64,
    /// The kick's size was `max` itself (the basin may reach further).
    pub at_max: bool,
    /// Runs simulated.
    pub runs: u32,
}

/// The basin of `model` along `spec`'s direction; `None` where a run could not be made.
pub fn basin(model: &Whipple, spec: &BasinSpec) -> Option<Basin> {
    let mut runs = 0;
    let mut recovers = |size: f64| {
        runs += 1;
        let mut initial = [0.0; 4];
        initial[spec.direction.index()] = size;
        let r = RecoverySpec {
            speed: spec.speed,
            initial,
            duration: spec.duration,
            band: spec.band,
        };
        recovery(model, &r).map(|r| r.recovers)
    };
    if recovers(spec.max)? {
        return Some(Basin {
            kick: spec.max,
            at_max: true,
            runs,
        });
    }
    let (mut lo, mut hi) = (0.0, spec.max);
    if !recovers(spec.tolerance)? {
        hi = spec.tolerance;
    } else {
        lo = spec.tolerance;
    }
    let mut steps = 0;
    while hi - lo > spec.tolerance && steps < MAX_BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if recovers(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
        steps += 1;
    }
    Some(Basin {
        kick: lo,
        at_max: false,
        runs,
    })
}
