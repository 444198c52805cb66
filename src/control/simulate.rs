//! Time responses of the linear model (the seed's three integration cases), exact for a linear
//! time-invariant system: with a constant input u over t > 0, z = [x; u] obeys ż = M z with
//! M = [[A, B], [0, 0]], so z(t) = exp(M t) z(0⁺); the matrix exponential is nalgebra's (scaling and
//! squaring with a Padé approximant). Nothing is integrated step by step.
//!
//! - Case C: no input, x(t) = exp(A t) x₀.
//! - Case B: a lean or steer torque, a step (constant from t = 0) or an impulse (the jump
//!   x(0⁺) = x₀ + B J of its size J in N m s), and a state feedback T_δ = −K x (the closed loop
//!   A − B_δ K) on top of it.
//! - Case A: the steer angle given, a step δ(t) = δ₀ for t > 0, and only the lean equation
//!   integrated (the state [φ, φ̇] of [`super::transfer_function`]'s case A). An ideal step in δ
//!   makes δ̇ an impulse and δ̈ its derivative: the lean jumps by −M0₁₂ δ₀ / M0₁₁ and the lean rate by
//!   −(v C1₁₂ + v C1₁₁ · (−M0₁₂ / M0₁₁)) δ₀ / M0₁₁ at t = 0, after which only the stiffness term
//!   −(g K0₁₂ + v² K2₁₂) δ₀ drives the lean.
//!
//! Samples are at t_k = k·DT, k = 0 … N, N = ⌊T/DT⌋ (T itself where DT divides it), the row at
//! t = 0 being the state just after any jump (0⁺). Each sample is exp(M t_k) z(0⁺) computed directly
//! every [`ANCHOR`] samples and by the one-step matrix exp(M DT) in between, so rounding cannot
//! accumulate over more than [`ANCHOR`] steps.

use super::{Output, case_a_state_space, state_space};
use crate::charpoly::MAX_SPEED;
use crate::linear::Matrices;
use nalgebra::{DMatrix, DVector};

/// The most samples of one response.
pub const MAX_SAMPLES: u64 = 10_000_000;

/// Samples between two direct evaluations of exp(M t).
pub const ANCHOR: u64 = 64;

/// A torque input of case B.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Torque {
    /// A step of this size (N m) at t = 0.
    Step(f64),
    /// An impulse of this size (N m s) at t = 0.
    Impulse(f64),
}

impl Torque {
    fn size(self) -> f64 {
        match self {
            Torque::Step(x) | Torque::Impulse(x) => x,
        }
    }
}

/// What to simulate.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Simulation {
    /// The forward speed v (m/s).
    pub speed: f64,
    /// The initial state [φ, δ, φ̇, δ̇] (rad, rad/s).
    pub initial: [f64; 4],
    /// A lean torque T_φ (case B).
    pub lean_torque: Option<Torque>,
    /// A steer torque T_δ (case B).
    pub steer_torque: Option<Torque>,
    /// A state feedback T_δ = −K x, K a 1×4 row over [φ, δ, φ̇, δ̇] (case B closed loop).
    pub gain: Option<[f64; 4]>,
    /// Case A: the steer angle δ₀ (rad) given as a step at t = 0.
    pub steer_angle: Option<f64>,
    /// The duration T (s).
    pub duration: f64,
    /// The sample step DT (s).
    pub step: f64,
}

/// Which of the seed's three cases a simulation is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    /// The steer angle given, the lean integrated.
    A,
    /// A steer or lean torque given (or a feedback), lean and steer integrated.
    B,
    /// No input.
    C,
}

/// What a simulation cannot do.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulateError {
    /// The speed is out of range.
    #[error(
        "speed = {0} m/s: the speed must be a finite number within ±{MAX_SPEED} m/s, where the exact results are checked"
    )]
    Speed(f64),
    /// A number that must be finite is not.
    #[error("{name} = {value}: it must be a finite number")]
    NotFinite {
        /// What it is.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The duration or the step is not positive.
    #[error("{name} = {value} s: it must be a finite number greater than 0")]
    NotPositive {
        /// `duration` or `step`.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// Too many samples.
    #[error(
        "duration {duration} s at step {step} s gives {count} samples: at most {MAX_SAMPLES} are written"
    )]
    TooManySamples {
        /// T.
        duration: f64,
        /// DT.
        step: f64,
        /// ⌊T/DT⌋ + 1.
        count: f64,
    },
    /// Case A takes the steer angle as its input: no steer torque, feedback or initial steer.
    #[error(
        "a given steer angle (case A) with {0}: the steer is the input of case A; give a steer torque or a gain (case B) instead"
    )]
    CaseAConflict(&'static str),
    /// The lean equation has no inertia.
    #[error("M0[1][1] = 0: the lean equation of case A has no acceleration term")]
    NoLeanInertia,
    /// The response overflowed.
    #[error("the response overflows f64 within {0} s: give a shorter duration")]
    Overflow(f64),
}

/// One sample of a response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// t (s).
    pub t: f64,
    /// [φ, δ, φ̇, δ̇] (rad, rad/s); in case A, δ is the given steer angle and δ̇ = 0 for t > 0.
    pub x: [f64; 4],
    /// The lean torque T_φ (N m; the step's size, 0 for an impulse, which acts at t = 0 alone).
    pub lean_torque: f64,
    /// The steer torque T_δ (N m): the step's size less K x.
    pub steer_torque: f64,
}

/// A prepared response: the augmented matrix and the state just after t = 0.
#[derive(Debug, Clone)]
pub struct Response {
    /// The case.
    pub case: Case,
    /// The number of samples.
    pub count: u64,
    step: f64,
    m: DMatrix<f64>,
    z0: DVector<f64>,
    one_step: DMatrix<f64>,
    sim: Simulation,
}

fn finite(name: &'static str, value: f64) -> Result<(), SimulateError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(SimulateError::NotFinite { name, value })
    }
}

/// The number of samples ⌊T/DT⌋ + 1 (T/DT within a few ulps of an integer counts as it).
fn sample_count(duration: f64, step: f64) -> Result<u64, SimulateError> {
    for (name, value) in [("duration", duration), ("step", step)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(SimulateError::NotPositive { name, value });
        }
    }
    let ratio = duration / step;
    let n = (ratio * (1.0 + 4.0 * f64::EPSILON)).floor() + 1.0;
    if n > MAX_SAMPLES as f64 {
        return Err(SimulateError::TooManySamples {
            duration,
            step,
            count: n,
        });
    }
    Ok(n as u64)
}

fn dmatrix(rows: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

impl Simulation {
    /// The case.
    pub fn case(&self) -> Case {
        if self.steer_angle.is_some() {
            Case::A
        } else if self.lean_torque.is_some() || self.steer_torque.is_some() || self.gain.is_some() {
            Case::B
        } else {
            Case::C
        }
    }

    /// Checks the simulation and prepares its response for the bicycle with matrices `mats`.
    pub fn prepare(&self, mats: &Matrices) -> Result<Response, SimulateError> {
        let v = self.speed;
        if !v.is_finite() || v.abs() > MAX_SPEED {
            return Err(SimulateError::Speed(v));
        }
        let names = [
            "initial lean",
            "initial steer",
            "initial lean-rate",
            "initial steer-rate",
        ];
        for (name, x) in names.into_iter().zip(self.initial) {
            finite(name, x)?;
        }
        for (name, t) in [
            ("lean torque", self.lean_torque),
            ("steer torque", self.steer_torque),
        ] {
            if let Some(t) = t {
                finite(name, t.size())?;
            }
        }
        for k in self.gain.iter().flatten() {
            finite("gain", *k)?;
        }
        if let Some(d) = self.steer_angle {
            finite("steer angle", d)?;
        }
        let count = sample_count(self.duration, self.step)?;
        let case = self.case();
        let (m, z0) = if case == Case::A {
            self.case_a(mats)?
        } else {
            self.case_b(mats)
        };
        let one_step = (&m * self.step).exp();
        Ok(Response {
            case,
            count,
            step: self.step,
            m,
            z0,
            one_step,
            sim: self.clone(),
        })
    }

    fn case_b(&self, mats: &Matrices) -> (DMatrix<f64>, DVector<f64>) {
        let ss = state_space(mats, self.speed, Output::Lean);
        let mut a = dmatrix(&ss.A);
        let b = dmatrix(&ss.B);
        if let Some(k) = self.gain {
            for i in 0..4 {
                for j in 0..4 {
                    a[(i, j)] -= b[(i, 1)] * k[j];
                }
            }
        }
        let part = |t: Option<Torque>, step: bool| match t {
            Some(Torque::Step(x)) if step => x,
            Some(Torque::Impulse(x)) if !step => x,
            _ => 0.0,
        };
        let u_step = [part(self.lean_torque, true), part(self.steer_torque, true)];
        let u_imp = [
            part(self.lean_torque, false),
            part(self.steer_torque, false),
        ];
        let mut m = DMatrix::zeros(5, 5);
        let mut z0 = DVector::zeros(5);
        for i in 0..4 {
            for j in 0..4 {
                m[(i, j)] = a[(i, j)];
            }
            m[(i, 4)] = b[(i, 0)] * u_step[0] + b[(i, 1)] * u_step[1];
            z0[i] = self.initial[i] + b[(i, 0)] * u_imp[0] + b[(i, 1)] * u_imp[1];
        }
        z0[4] = 1.0;
        (m, z0)
    }

    fn case_a(&self, mats: &Matrices) -> Result<(DMatrix<f64>, DVector<f64>), SimulateError> {
        let conflict = [
            (self.steer_torque.is_some(), "a steer torque"),
            (self.gain.is_some(), "a gain"),
            (self.lean_torque.is_some(), "a lean torque"),
            (self.initial[1] != 0.0, "an initial steer"),
            (self.initial[3] != 0.0, "an initial steer-rate"),
        ];
        if let Some((_, what)) = conflict.iter().find(|c| c.0) {
            return Err(SimulateError::CaseAConflict(what));
        }
        let d0 = self.steer_angle.unwrap_or(0.0);
        let v = self.speed;
        let m11 = mats.M0[0][0];
        if m11 == 0.0 {
            return Err(SimulateError::NoLeanInertia);
        }
        let ss = case_a_state_space(mats, v, Output::Lean);
        // The jumps of an ideal step: φ by a = −M0₁₂ δ₀/M0₁₁, φ̇ by b = −(v C1₁₂ δ₀ + v C1₁₁ a)/M0₁₁.
        let a = -mats.M0[0][1] * d0 / m11;
        let b = -(v * mats.C1[0][1] * d0 + v * mats.C1[0][0] * a) / m11;
        let mut m = DMatrix::zeros(3, 3);
        for i in 0..2 {
            for j in 0..2 {
                m[(i, j)] = ss.A[i][j];
            }
            m[(i, 2)] = ss.B[i][0] * d0;
        }
        let z0 = DVector::from_vec(vec![self.initial[0] + a, self.initial[2] + b, 1.0]);
        Ok((m, z0))
    }
}

impl Response {
    /// The augmented state z(t) = exp(M t) z(0⁺) at one time, computed directly.
    fn direct(&self, t: f64) -> DVector<f64> {
        (&self.m * t).exp() * &self.z0
    }

    fn sample(&self, t: f64, z: &DVector<f64>) -> Sample {
        let s = &self.sim;
        match self.case {
            Case::A => Sample {
                t,
                x: [z[0], s.steer_angle.unwrap_or(0.0), z[1], 0.0],
                lean_torque: 0.0,
                steer_torque: 0.0,
            },
            _ => {
                let x = [z[0], z[1], z[2], z[3]];
                let step = |t: Option<Torque>| match t {
                    Some(Torque::Step(u)) => u,
                    _ => 0.0,
                };
                let kx = s
                    .gain
                    .map_or(0.0, |k| k.iter().zip(x).map(|(k, x)| k * x).sum());
                Sample {
                    t,
                    x,
                    lean_torque: step(s.lean_torque),
                    steer_torque: step(s.steer_torque) - kx + 0.0,
                }
            }
        }
    }

    /// Calls `f` with each sample in order, stopping at its first error.
    pub fn for_each<E>(
        &self,
        mut f: impl FnMut(&Sample) -> Result<(), E>,
    ) -> Result<(), ResponseError<E>> {
        let mut z = self.z0.clone();
        for k in 0..self.count {
            let t = k as f64 * self.step;
            if k % ANCHOR == 0 {
                if k > 0 {
                    z = self.direct(t);
                }
            } else {
                z = &self.one_step * &z;
            }
            if z.iter().any(|x| !x.is_finite()) {
                return Err(ResponseError::Simulate(SimulateError::Overflow(t)));
            }
            f(&self.sample(t, &z)).map_err(ResponseError::Sink)?;
        }
        Ok(())
    }

    /// Every sample (for tests and plots; a long response is better taken by [`Response::for_each`]).
    pub fn samples(&self) -> Result<Vec<Sample>, SimulateError> {
        let mut out = Vec::with_capacity(self.count as usize);
        self.for_each(|s| -> Result<(), std::convert::Infallible> {
            out.push(*s);
            Ok(())
        })
        .map_err(|e| match e {
            ResponseError::Simulate(e) => e,
            ResponseError::Sink(never) => match never {},
        })?;
        Ok(out)
    }
}

/// An error of [`Response::for_each`]: the simulation's or the callback's.
#[derive(Debug)]
pub enum ResponseError<E> {
    /// The response overflowed.
    Simulate(SimulateError),
    /// The callback's error.
    Sink(E),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::benchmark::Benchmark;

    fn bench() -> Matrices {
        Matrices::from_benchmark(&Benchmark::meijaard2007())
    }

    #[test]
    fn sample_counts_and_bad_input() {
        assert_eq!(sample_count(10.0, 0.01), Ok(1001));
        assert_eq!(sample_count(1.0, 0.3), Ok(4));
        assert_eq!(sample_count(0.999_999_9, 1e-7), Ok(10_000_000));
        assert!(sample_count(1.0, 1e-7).is_err());
        assert!(matches!(
            sample_count(10.0, 1e-7),
            Err(SimulateError::TooManySamples { .. })
        ));
        for (t, dt) in [
            (0.0, 0.1),
            (-1.0, 0.1),
            (1.0, 0.0),
            (f64::NAN, 0.1),
            (1.0, f64::INFINITY),
        ] {
            assert!(matches!(
                sample_count(t, dt),
                Err(SimulateError::NotPositive { .. })
            ));
        }
    }

    #[test]
    fn anchored_samples_equal_direct_ones() {
        let m = bench();
        let sim = Simulation {
            speed: 4.6,
            initial: [0.0, 0.0, 0.5, 0.0],
            steer_torque: Some(Torque::Step(1.0)),
            duration: 5.0,
            step: 0.01,
            ..Default::default()
        };
        let r = sim.prepare(&m).unwrap();
        let s = r.samples().unwrap();
        assert_eq!(s.len(), 501);
        for k in [0, 1, 63, 64, 65, 200, 500] {
            let z = r.direct(s[k].t);
            for i in 0..4 {
                assert!((z[i] - s[k].x[i]).abs() <= 1e-12, "{k} {i}");
            }
        }
    }

    #[test]
    fn case_a_conflicts() {
        let sim = Simulation {
            speed: 4.6,
            steer_angle: Some(0.01),
            gain: Some([1.0; 4]),
            duration: 1.0,
            step: 0.1,
            ..Default::default()
        };
        assert!(matches!(
            sim.prepare(&bench()),
            Err(SimulateError::CaseAConflict("a gain"))
        ));
    }
}
