//! What a study's `[analysis] simulate` computes per design: the uncontrolled bicycle's recovery
//! from a kick (the seed's case C, no input), x(t) = exp(A t) x₀ at one speed over a duration T.
//!
//! - `peak`: the largest |φ(t)| on [0, T];
//! - `halving_time`: the time after which |φ| stays at or below half the peak up to T (the lean's
//!   envelope has halved); `None` where |φ(T)| is above half the peak;
//! - `final_lean`: φ(T);
//! - `decays`: the lean has halved within T and every eigenvalue at the speed has a negative real
//!   part, so the lean goes on to 0 (a design that halves its weave and then slowly capsizes does not
//!   recover).
//!
//! Each is exact to rounding, not read off samples: the samples t_k = k·T/n (one step exp(A dt),
//! anchored to exp(A t_k) x₀ every [`ANCHOR`] steps, dt ≤ 1/(2‖A‖∞)) only bracket the extrema of φ
//! (sign changes of φ̇) and the last crossing of half the peak; each is then solved on its step from
//! the Taylor series x(t_k + τ) = Σ Aʲ x_k τʲ/j!, which converges fast there (‖A τ‖ ≤ 1/2), by
//! safeguarded Newton steps.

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
    /// The time after which |φ| ≤ peak/2 up to T (s); `None` where |φ(T)| > peak/2.
    pub halving_time: Option<f64>,
    /// φ(T) (rad).
    pub final_lean: f64,
    /// Whether the lean has halved within T and every eigenvalue has a negative real part.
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
    let x0 = Vector4::from(spec.initial);
    let one = (a * dt).exp();
    let mut xs: Vec<Vector4<f64>> = Vec::with_capacity(n + 1);
    let mut x = x0;
    for k in 0..=n {
        if k > 0 {
            x = if k % ANCHOR == 0 || k == n {
                (a * (k as f64 * dt)).exp() * x0
            } else {
                one * x
            };
        }
        if !x.iter().all(|c| c.is_finite()) {
            return Err(KickError::Overflow(k as f64 * dt));
        }
        xs.push(x);
    }
    let series = |k: usize| Series::new(&a, xs[k], dt);
    // The extrema of φ: φ̇ changes sign on a step (one end may be zero).
    let mut extrema: Vec<(f64, f64)> = Vec::new(); // (t, φ)
    let (mut peak, mut peak_time) = (xs[0][0].abs(), 0.0);
    for k in 0..n {
        let (d0, d1) = (xs[k][2], xs[k + 1][2]);
        if d0 != 0.0 && d1 != 0.0 && (d0 > 0.0) == (d1 > 0.0) {
            continue;
        }
        if d1 == 0.0 && k + 1 < n {
            continue; // found as the start of the next step
        }
        let s = series(k);
        let tau = solve(|t| s.at(2, t), dt);
        let phi = s.at(0, tau).0;
        extrema.push((k as f64 * dt + tau, phi));
    }
    let last = xs[n][0];
    for &(t, phi) in extrema.iter().chain([(big_t, last)].iter()) {
        if phi.abs() > peak {
            (peak, peak_time) = (phi.abs(), t);
        }
    }
    let half = 0.5 * peak;
    let halving_time = if last.abs() > half {
        None
    } else {
        // The last point above half the peak, a sample or an extremum; the crossing follows it.
        let k_sample = (0..=n).rev().find(|&k| xs[k][0].abs() > half);
        let t_extremum = extrema.iter().rev().find(|e| e.1.abs() > half).map(|e| e.0);
        let t_sample = k_sample.map(|k| k as f64 * dt);
        let from = match (t_sample, t_extremum) {
            (Some(s), Some(e)) => s.max(e),
            (s, e) => s.or(e).unwrap_or(0.0),
        };
        let k = ((from / dt).floor() as usize).min(n - 1);
        let s = series(k);
        let start = from - k as f64 * dt;
        let sign = s.at(0, start).0.signum();
        // Up to the next extremum or the step's end, |φ| falls monotonically through half the peak.
        let end = extrema
            .iter()
            .map(|e| e.0 - k as f64 * dt)
            .find(|&t| t > start && t <= dt)
            .unwrap_or(dt);
        let g = |t: f64| {
            let (v, d) = s.at(0, start + t);
            (sign * v - half, sign * d)
        };
        Some(k as f64 * dt + start + solve(g, end - start))
    };
    let cp = CharPoly::new(m);
    let stable = cp.eigenvalues(spec.speed).iter().all(|z| z.re < 0.0);
    Ok(Kick {
        peak,
        peak_time,
        halving_time,
        final_lean: last,
        decays: halving_time.is_some() && stable,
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
        if let Some(th) = k.halving_time {
            assert!(
                (phi(th).abs() - 0.5 * k.peak).abs() <= 1e-11 * k.peak,
                "{k:?}"
            );
            assert!(phi(th - 1e-7).abs() > 0.5 * k.peak, "{k:?}");
            for &t in grid.iter().filter(|&&t| t > th) {
                assert!(
                    phi(t).abs() <= 0.5 * k.peak * (1.0 + 1e-12),
                    "t = {t}: {k:?}"
                );
            }
        } else {
            assert!(phi(spec.duration).abs() > 0.5 * k.peak);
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
            assert!(!k.decays, "{v}: {k:?}");
        }
        // A short duration, one step per sample count floor.
        let short = KickSpec {
            speed: 5.0,
            initial: [0.0, 0.01, 0.0, 0.0],
            duration: 0.05,
        };
        check(&m, &short);
    }
}
