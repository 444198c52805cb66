//! What a study's `[analysis] simulate` computes per design: the uncontrolled bicycle's recovery
//! from a kick (the seed's case C, no input), x(t) = exp(A t) x₀ at one speed, over a duration T.
//!
//! - `peak`: the largest |φ(t)| on [0, T];
//! - `halving_time`: the time after which |φ| stays at or below half the peak **for ever**, where
//!   that time is within T; `None` otherwise: an unstable bicycle's lean never stays halved (its
//!   growing weave may pass near zero at T, which says nothing), nor does one whose lean is still
//!   above half the peak after T;
//! - `final_lean`: φ(T);
//! - `decays`: `halving_time` is there: the lean recovers within T.
//!
//! "For ever" is proved, not guessed: for a stable A, V = xᵀ Q x with Aᵀ Q + Q A = −I never grows,
//! and |φ| ≤ √(V (Q⁻¹)₁₁); the response is simulated on, one duration at a time (at most
//! [`MAX_WINDOWS`]), until that bound is at most half the peak, and the last crossing of half the
//! peak before it is the halving time.
//!
//! Each value is exact to rounding, not read off samples: the samples t_k = k·T/n (one step
//! exp(A dt), anchored to exp(A t_k) x₀ every [`ANCHOR`] steps, dt ≤ 1/(2‖A‖∞)) only bracket the
//! extrema of φ (sign changes of φ̇) and the last crossing of half the peak; each is then solved on
//! its step from the Taylor series x(t_k + τ) = Σ Aʲ x_k τʲ/j!, which converges fast there
//! (‖A τ‖ ≤ 1/2), by safeguarded Newton steps.

use super::{Output, state_space};
use crate::charpoly::CharPoly;
use crate::charpoly::MAX_SPEED;
use crate::linear::Matrices;
use nalgebra::{Matrix4, Vector4};

/// The most samples of one kick response (then dt grows past 1/(2‖A‖∞) and the series takes more
/// terms).
const MAX_STEPS: usize = 1 << 18;

/// The fewest samples.
const MIN_STEPS: usize = 1000;

/// Steps between two direct evaluations of exp(A t) x₀.
const ANCHOR: usize = 256;

/// The longest duration (s).
pub const MAX_DURATION: f64 = 1000.0;

/// `[analysis] simulate = { speed, initial, duration }`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KickSpec {
    /// The speed v (m/s).
    pub speed: f64,
    /// The initial state [φ, δ, φ̇, δ̇] (rad, rad/s), not all zero.
    pub initial: [f64; 4],
    /// The duration T (s), in (0, [`MAX_DURATION`]].
    pub duration: f64,
}

/// The kick response of one design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kick {
    /// max |φ(t)| on [0, T] (rad).
    pub peak: f64,
    /// Where the peak is reached (s).
    pub peak_time: f64,
    /// The time after which |φ| ≤ peak/2 for ever (s), where it is within T.
    pub halving_time: Option<f64>,
    /// φ(T) (rad).
    pub final_lean: f64,
    /// Whether the lean has halved for ever within T.
    pub decays: bool,
}

/// What a kick response cannot give.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum KickError {
    /// The response overflows f64.
    #[error("the response overflows f64 within {0} s")]
    Overflow(f64),
}

/// The Taylor series of x(t_k + τ) on one step: x_k's Krylov terms Aʲ x_k / j!.
struct Series {
    terms: Vec<Vector4<f64>>,
}

impl Series {
    fn new(a: &Matrix4<f64>, x: Vector4<f64>, dt: f64) -> Series {
        let scale = x.amax().max(f64::MIN_POSITIVE);
        let mut terms = vec![x];
        let mut t = x;
        for j in 1..200 {
            t = a * t / j as f64;
            terms.push(t);
            if t.amax() * dt.powi(j) < 1e-18 * scale {
                break;
            }
        }
        Series { terms }
    }

    /// Component `i` of x(t_k + τ) and its derivative in τ (Horner for both).
    fn at(&self, i: usize, tau: f64) -> (f64, f64) {
        let (mut v, mut d) = (0.0, 0.0);
        for t in self.terms.iter().rev() {
            d = d * tau + v;
            v = v * tau + t[i];
        }
        (v, d)
    }
}

/// The root of `f` on [0, h] where f(0) and f(h) differ in sign (or one is zero): Newton steps kept
/// inside the shrinking bracket, bisection where a step would leave it.
fn solve(f: impl Fn(f64) -> (f64, f64), h: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, h);
    let f_lo = f(lo).0;
    if f_lo == 0.0 {
        return lo;
    }
    if f(hi).0 == 0.0 {
        return hi;
    }
    let mut t = 0.5 * h;
    for _ in 0..100 {
        let (v, d) = f(t);
        if v == 0.0 {
            return t;
        }
        if (v > 0.0) == (f_lo > 0.0) {
            lo = t;
        } else {
            hi = t;
        }
        let next = t - v / d;
        let next = if next > lo && next < hi && d != 0.0 {
            next
        } else {
            0.5 * (lo + hi)
        };
        if (next - t).abs() <= 4.0 * f64::EPSILON * t.abs().max(h) || hi - lo <= f64::EPSILON * h {
            return next;
        }
        t = next;
    }
    t
}

/// max |φ(t)| over t ≥ the state's time, for a stable A: with Aᵀ Q + Q A = −I (Q positive definite),
/// V = xᵀ Q x never grows along the motion, and |φ|² ≤ V (Q⁻¹)₁₁ wherever xᵀ Q x = V.
struct Lyapunov {
    q: Matrix4<f64>,
    q_inv_11: f64,
}

impl Lyapunov {
    /// `None` where A is not stable enough for a positive definite Q in floating point.
    fn new(a: &Matrix4<f64>) -> Option<Lyapunov> {
        // (I ⊗ Aᵀ + Aᵀ ⊗ I) vec Q = −vec I, column-major vec.
        let at = a.transpose();
        let mut k = nalgebra::SMatrix::<f64, 16, 16>::zeros();
        for i in 0..4 {
            for j in 0..4 {
                for l in 0..4 {
                    // (Aᵀ Q)[i][j] = Σ_l Aᵀ[i][l] Q[l][j]; (Q A)[i][j] = Σ_l Q[i][l] A[l][j].
                    k[(i + 4 * j, l + 4 * j)] += at[(i, l)];
                    k[(i + 4 * j, i + 4 * l)] += a[(l, j)];
                }
            }
        }
        let rhs = nalgebra::SVector::<f64, 16>::from_fn(|r, _| if r % 5 == 0 { -1.0 } else { 0.0 });
        let v = k.lu().solve(&rhs)?;
        let q = Matrix4::from_fn(|i, j| 0.5 * (v[i + 4 * j] + v[j + 4 * i]));
        q.cholesky()?;
        let q_inv_11 = q.try_inverse()?[(0, 0)];
        (q_inv_11 > 0.0 && q_inv_11.is_finite()).then_some(Lyapunov { q, q_inv_11 })
    }

    fn bound(&self, x: &Vector4<f64>) -> f64 {
        (x.dot(&(self.q * x)).max(0.0) * self.q_inv_11).sqrt()
    }
}

/// Windows of one duration simulated past T to find where |φ| stays below half the peak.
const MAX_WINDOWS: usize = 20;

/// An extremum of φ: on step `k`, at `tau` into it, of value `phi`.
#[derive(Debug, Clone, Copy)]
struct Extremum {
    k: usize,
    tau: f64,
    phi: f64,
}

/// The sampled response: the states at t_k = k·dt and the extrema of φ, in time order.
struct Sampled {
    a: Matrix4<f64>,
    one: Matrix4<f64>,
    x0: Vector4<f64>,
    dt: f64,
    xs: Vec<Vector4<f64>>,
    extrema: Vec<Extremum>,
}

impl Sampled {
    /// Extends the samples by `n` steps, with the extrema of φ on them (φ̇ changes sign on a step).
    fn extend(&mut self, n: usize) -> Result<(), KickError> {
        let start = self.xs.len();
        for k in start..start + n {
            let t = k as f64 * self.dt;
            let x = if k == 0 {
                self.x0
            } else if k % ANCHOR == 0 || k == start + n - 1 {
                (self.a * t).exp() * self.x0
            } else {
                self.one * self.xs[k - 1]
            };
            if !x.iter().all(|c| c.is_finite()) {
                return Err(KickError::Overflow(t));
            }
            self.xs.push(x);
        }
        for k in start.saturating_sub(1)..self.xs.len() - 1 {
            let (d0, d1) = (self.xs[k][2], self.xs[k + 1][2]);
            if d0 != 0.0 && d1 != 0.0 && (d0 > 0.0) == (d1 > 0.0) {
                continue;
            }
            if d1 == 0.0 && k + 2 < self.xs.len() {
                continue; // found as the start of the next step
            }
            let s = self.series(k);
            let tau = solve(|t| s.at(2, t), self.dt);
            let phi = s.at(0, tau).0;
            self.extrema.push(Extremum { k, tau, phi });
        }
        Ok(())
    }

    fn series(&self, k: usize) -> Series {
        Series::new(&self.a, self.xs[k], self.dt)
    }

    /// The last time |φ| = `half` after the last sample or extremum where |φ| > `half` (0 if none).
    fn last_crossing(&self, half: f64) -> f64 {
        let dt = self.dt;
        let sample = (0..self.xs.len())
            .rev()
            .find(|&k| self.xs[k][0].abs() > half);
        let extremum = self.extrema.iter().rev().find(|e| e.phi.abs() > half);
        // The last point above `half`, as (step, time into it).
        let (k, start) = match (sample, extremum) {
            (Some(ks), Some(e)) if e.k >= ks => (e.k, e.tau),
            (Some(ks), _) => (ks, 0.0),
            (None, Some(e)) => (e.k, e.tau),
            (None, None) => return 0.0,
        };
        if k + 1 >= self.xs.len() {
            return k as f64 * dt + start;
        }
        let s = self.series(k);
        let sign = s.at(0, start).0.signum();
        // Up to the step's next extremum or its end, |φ| falls monotonically through `half`.
        let end = self
            .extrema
            .iter()
            .filter(|e| e.k == k && e.tau > start)
            .map(|e| e.tau)
            .fold(dt, f64::min);
        let g = |t: f64| {
            let (v, d) = s.at(0, start + t);
            (sign * v - half, sign * d)
        };
        k as f64 * dt + start + solve(g, end - start)
    }
}

/// The kick response of the bicycle with matrices `m` as `spec` asks for it; `spec` is checked by
/// the study parser (speed within ±[`MAX_SPEED`], duration in (0, [`MAX_DURATION`]], an initial
/// state not all zero).
pub fn kick(m: &Matrices, spec: &KickSpec) -> Result<Kick, KickError> {
    debug_assert!(spec.speed.abs() <= MAX_SPEED && spec.duration > 0.0);
    let rows = state_space(m, spec.speed, Output::Lean).A;
    let a = Matrix4::from_fn(|i, j| rows[i][j]);
    let norm = (0..4)
        .map(|i| (0..4).map(|j| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let big_t = spec.duration;
    let n = ((2.0 * norm * big_t).ceil() as usize).clamp(MIN_STEPS, MAX_STEPS);
    let dt = big_t / n as f64;
    let mut r = Sampled {
        a,
        one: (a * dt).exp(),
        x0: Vector4::from(spec.initial),
        dt,
        xs: Vec::with_capacity(n + 1),
        extrema: Vec::new(),
    };
    r.extend(n + 1)?;
    let last = r.xs[n][0];
    let (mut peak, mut peak_time) = (r.xs[0][0].abs(), 0.0);
    let times = r.extrema.iter().map(|e| (e.k as f64 * dt + e.tau, e.phi));
    for (t, phi) in times.chain([(big_t, last)]) {
        if phi.abs() > peak {
            (peak, peak_time) = (phi.abs(), t);
        }
    }
    let stable = CharPoly::new(m)
        .eigenvalues(spec.speed)
        .iter()
        .all(|z| z.re < 0.0);
    let half = 0.5 * peak;
    // Only a stable bicycle's lean stays halved; simulate on until a Lyapunov bound says |φ| never
    // again exceeds half the peak, then take the last crossing.
    let mut halving_time = None;
    if let Some(lyap) = stable.then(|| Lyapunov::new(&a)).flatten() {
        for w in 0..MAX_WINDOWS {
            if lyap.bound(r.xs.last().expect("samples")) <= half {
                let t = r.last_crossing(half);
                halving_time = (t <= big_t).then_some(t);
                break;
            }
            if w + 1 < MAX_WINDOWS {
                r.extend(n)?;
            }
        }
    }
    Ok(Kick {
        peak,
        peak_time,
        halving_time,
        final_lean: last,
        decays: halving_time.is_some(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::benchmark::Benchmark;

    fn bench() -> Matrices {
        Matrices::from_benchmark(&Benchmark::meijaard2007())
    }

    /// x(t) = exp(A t) x₀ by one matrix exponential, independent of the stepping.
    fn direct(m: &Matrices, spec: &KickSpec, t: f64) -> Vector4<f64> {
        let rows = state_space(m, spec.speed, Output::Lean).A;
        let a = Matrix4::from_fn(|i, j| rows[i][j]);
        (a * t).exp() * Vector4::from(spec.initial)
    }

    fn check(m: &Matrices, spec: &KickSpec) -> Kick {
        let k = kick(m, spec).unwrap();
        let phi = |t: f64| direct(m, spec, t)[0];
        // The peak is an extremum of φ (or an end) and no finer sample exceeds it.
        let at_peak = direct(m, spec, k.peak_time);
        assert!((at_peak[0].abs() - k.peak).abs() <= 1e-12 * k.peak, "{k:?}");
        let n = 20_000;
        let grid: Vec<f64> = (0..=n)
            .map(|i| spec.duration * i as f64 / n as f64)
            .collect();
        let top = grid.iter().map(|&t| phi(t).abs()).fold(0.0, f64::max);
        assert!(
            top <= k.peak * (1.0 + 1e-12) && top >= k.peak * (1.0 - 1e-6),
            "{top} {k:?}"
        );
        assert!((phi(spec.duration) - k.final_lean).abs() <= 1e-12 * k.peak);
        let stable = CharPoly::new(m)
            .eigenvalues(spec.speed)
            .iter()
            .all(|z| z.re < 0.0);
        // On to 20 durations: where the lean has halved, it stays halved.
        let later: Vec<f64> = (0..=20 * n)
            .map(|i| spec.duration * i as f64 / n as f64)
            .collect();
        if let Some(th) = k.halving_time {
            assert!(stable && k.decays);
            let off = (phi(th).abs() - 0.5 * k.peak).abs();
            assert!(off <= 1e-11 * k.peak, "{k:?}");
            assert!(phi(th - 1e-7).abs() > 0.5 * k.peak, "{k:?}");
            for &t in later.iter().filter(|&&t| t > th) {
                let x = phi(t).abs();
                assert!(x <= 0.5 * k.peak * (1.0 + 1e-12), "t = {t}: {k:?}");
            }
        } else {
            assert!(!k.decays);
            // Unstable, or above half the peak somewhere after the duration.
            let above = later
                .iter()
                .any(|&t| t >= spec.duration && phi(t).abs() > 0.5 * k.peak);
            assert!(!stable || above, "{k:?}");
        }
        k
    }

    #[test]
    fn the_kick_at_the_seeds_speed_recovers() {
        let m = bench();
        let spec = KickSpec {
            speed: 4.6,
            initial: [0.0, 0.0, 0.5, 0.0],
            duration: 10.0,
        };
        let k = check(&m, &spec);
        assert!(k.decays && k.halving_time.is_some(), "{k:?}");
        // The weave's envelope e^{Re λ t} halves every ln 2 / |Re λ|; the first peak comes within a
        // quarter period, so the halving comes within about that time of it.
        let w = super::super::weave(&m, 4.6).unwrap();
        let th = k.halving_time.unwrap();
        let per_half = std::f64::consts::LN_2 / -w.eigenvalue.re;
        assert!(
            th > k.peak_time && th < k.peak_time + per_half + w.period,
            "{k:?} {per_half}"
        );
        // Starting from a lean instead: the bicycle falls further while the steer catches up, then
        // recovers.
        let lean = check(
            &m,
            &KickSpec {
                initial: [0.1, 0.0, 0.0, 0.0],
                ..spec
            },
        );
        assert!(
            lean.peak > 0.1 && lean.peak_time > 0.0 && lean.decays,
            "{lean:?}"
        );
    }

    #[test]
    fn below_the_weave_speed_and_above_the_capsize_speed_it_does_not() {
        let m = bench();
        for v in [2.0, 3.0, 8.0] {
            let spec = KickSpec {
                speed: v,
                initial: [0.0, 0.0, 0.5, 0.0],
                duration: 10.0,
            };
            let k = check(&m, &spec);
            assert!(!k.decays && k.halving_time.is_none(), "{v}: {k:?}");
        }
        // A growing weave that passes near zero at T: |φ(T)| is below half the peak, but the lean
        // has not halved.
        let spec = KickSpec {
            speed: 3.0,
            initial: [0.0, 0.0, 0.5, 0.0],
            duration: 10.0,
        };
        let t0 = (0..1000)
            .map(|i| 9.0 + i as f64 * 1e-3)
            .find(|&t| direct(&m, &spec, t)[0] * direct(&m, &spec, t + 1e-3)[0] <= 0.0)
            .unwrap();
        let near_zero = KickSpec {
            duration: t0,
            ..spec
        };
        let k = check(&m, &near_zero);
        assert!(
            k.final_lean.abs() < 0.5 * k.peak && k.halving_time.is_none(),
            "{k:?}"
        );
        // A short duration, one step per sample count floor.
        let short = KickSpec {
            speed: 5.0,
            initial: [0.0, 0.01, 0.0, 0.0],
            duration: 0.05,
        };
        check(&m, &short);
    }

    /// A(v) of the first-order equations, state [φ, δ, φ̇, δ̇], from M0, C1, K0, K2 alone (not by
    /// `state_space`).
    fn independent_a(m: &Matrices, v: f64) -> Matrix4<f64> {
        let m0 = nalgebra::Matrix2::from_fn(|i, j| m.M0[i][j]);
        let inv = m0.try_inverse().expect("M0 is invertible");
        let k = nalgebra::Matrix2::from_fn(|i, j| m.g * m.K0[i][j] + v * v * m.K2[i][j]);
        let c = nalgebra::Matrix2::from_fn(|i, j| v * m.C1[i][j]);
        let (stiff, damp) = (-(inv * k), -(inv * c));
        Matrix4::from_fn(|i, j| match (i, j) {
            (0, 2) | (1, 3) => 1.0,
            (2.., ..2) => stiff[(i - 2, j)],
            (2.., 2..) => damp[(i - 2, j - 2)],
            _ => 0.0,
        })
    }

    /// The peak of |φ| on [0, T] and the halving time by a dense evaluation independent of `kick`:
    /// φ(t) = (exp(A t) x₀)₀ by nalgebra's matrix exponential of [`independent_a`] on 4000 samples a
    /// duration over 20 durations; the peak by golden-section search on |φ| around the largest
    /// sample of [0, T]; the halving time by bisection, to adjacent doubles, of the last sample
    /// interval where |φ| falls through half the peak.
    fn dense_peak_and_halving(m: &Matrices, spec: &KickSpec) -> (f64, f64) {
        let a = independent_a(m, spec.speed);
        let x0 = Vector4::from(spec.initial);
        let phi = |t: f64| ((a * t).exp() * x0)[0].abs();
        let n = 4000;
        let dt = spec.duration / n as f64;
        let samples: Vec<f64> = (0..=20 * n).map(|i| phi(i as f64 * dt)).collect();
        let top = (0..=n).fold(0, |b, i| if samples[i] > samples[b] { i } else { b });
        let (mut lo, mut hi) = (
            top.saturating_sub(1) as f64 * dt,
            ((top + 1).min(n) as f64 * dt).min(spec.duration),
        );
        let g = (5f64.sqrt() - 1.0) / 2.0;
        for _ in 0..200 {
            let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
            if phi(x1) > phi(x2) { hi = x2 } else { lo = x1 }
        }
        let peak = samples[top].max(phi(lo)).max(phi(hi));
        let half = 0.5 * peak;
        let last = samples.iter().rposition(|&x| x > half).unwrap();
        assert!(last < 20 * n, "not halved within 20 durations");
        let (mut lo, mut hi) = (last as f64 * dt, (last + 1) as f64 * dt);
        loop {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if phi(mid) > half { lo = mid } else { hi = mid }
        }
        (peak, 0.5 * (lo + hi))
    }

    #[test]
    fn a_last_point_above_half_the_peak_on_a_sample_is_solved_on_its_own_step() {
        // Design 2118 of studies/kick-recovery.toml: the last sample above half the peak is at
        // t = 978·dt, which t/dt once rounded down into the step before (the halving time came out
        // as the sample's time, 9.78 s, about 7 ms early).
        let mut b = Benchmark::meijaard2007();
        b.c = 0.09491525423728814;
        b.lam = 10.983050847457626_f64.to_radians();
        let m = Matrices::from_benchmark(&b);
        let spec = KickSpec {
            speed: 4.6,
            initial: [0.0, 0.0, 0.5, 0.0],
            duration: 10.0,
        };
        let k = check(&m, &spec);
        let th = k.halving_time.unwrap();
        // The independent response: exp(A t) with ‖A‖ ≈ 20 and t ≤ 10 s is good to about
        // eps ‖A t‖ ≈ 4e-14 relative, so the peak is to 1e-13 relative; |φ| falls through half the
        // peak at 1.3 times itself per second, so the halving time is good to about 1e-13 s, and the
        // peak's tolerance moves it by less than 1e-13 s: the tolerance is 1e-12 s (seen: 2e-15
        // relative and 2e-14 s).
        let (peak, want) = dense_peak_and_halving(&m, &spec);
        assert!((k.peak - peak).abs() <= 1e-13 * peak, "{k:?}: peak {peak}");
        assert!((th - want).abs() <= 1e-12, "{k:?}: halving time {want}");
    }
}
