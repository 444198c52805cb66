//! Certified signs: every sign that decides a verdict (a Hurwitz condition at a speed, a
//! discriminant, a shifted Hurwitz condition for a margin) is evaluated first with the rounding
//! bounds of the coefficients ([`Ball`]); where the bound does not decide it, with the coefficients
//! in double-double ([`Dd`], from the design's inputs: [`CharPoly::source`]); and where that does
//! not either, exactly ([`crate::exact`]). A sign that comes out exactly zero is its own verdict:
//! neutral, never positive.
//!
//! Each decision is a [`Decision`]: a formula of the twelve coefficients (in
//! [`crate::charpoly::coefficients_of`] order), written once over [`Real`] so that the ball and the
//! exact evaluation compute the same thing.

use std::cmp::Ordering;

use serde::Serialize;

use crate::ball::{Ball, Dd};
use crate::charpoly::{CharPoly, SETTLED};
use crate::dual::Real;
use crate::exact::{self, Exact, Value};
use crate::linear::{exact_coefficients, precise_coefficients};

/// How the verdicts of a design were decided, from the most common to the least.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Certified {
    /// Every sign by the double-precision rounding bounds.
    #[default]
    Double,
    /// Some sign needed exact arithmetic (and was not zero).
    Exact,
    /// Some condition is exactly zero somewhere in the range (identically, at a touching point, or
    /// at a speed where it decides): those speeds are neutral, not stable.
    Neutral,
}

impl Certified {
    /// The value of the `certified` column: 0, 1, 2.
    pub fn code(self) -> u32 {
        self as u32
    }

    /// The name used in the manifest and JSON: `double`, `exact`, `neutral`.
    pub fn as_str(self) -> &'static str {
        match self {
            Certified::Double => "double",
            Certified::Exact => "exact",
            Certified::Neutral => "neutral",
        }
    }

    /// Every level, in order.
    pub const ALL: [Certified; 3] = [Certified::Double, Certified::Exact, Certified::Neutral];
}

/// A formula of the characteristic polynomial's coefficients whose signs are decided.
pub trait Decision<const N: usize> {
    /// The `N` values whose signs are wanted, from the coefficients `c` (in
    /// [`crate::charpoly::coefficients_of`] order).
    fn eval<T: Real>(&self, c: &[T; 12]) -> [T; N];

    /// The signs from the `f64` coefficients alone, where a cheap bound decides them all (`cp`'s
    /// coefficients settled: each within [`SETTLED`] of its exact value); `None` otherwise.
    fn fast(&self, _cp: &CharPoly) -> Option<[Ordering; N]> {
        None
    }
}

/// The factor of a value's size beyond which [`by_size`] decides its sign.
pub(super) const SIZE_BOUND: f64 = 2.0 * (SETTLED + 8.0 * f64::EPSILON);

/// The signs of values `y` with sizes `m` (the sums of their terms' magnitudes) computed in a few
/// roundings from coefficients each within [`SETTLED`] of its exact value: |y − exact| is at most
/// (SETTLED + γ₈)·m, so a value beyond twice that has its sign.
#[inline]
fn by_size<const N: usize>(y: [f64; N], m: [f64; N]) -> Option<[Ordering; N]> {
    const BOUND: f64 = SIZE_BOUND;
    let mut out = [Ordering::Equal; N];
    for k in 0..N {
        if !(y[k].abs() > BOUND * m[k] && y[k].abs() >= 1e-290) {
            return None;
        }
        out[k] = if y[k] > 0.0 {
            Ordering::Greater
        } else {
            Ordering::Less
        };
    }
    Some(out)
}

/// The five Hurwitz conditions at a speed v, as the stable set tests them: a3 = A v,
/// a2 = c0 + c2 u, a1 = v (d0 + d2 u), a0 = e0 + u (e2 + u e4) and Δ3 / v² = h0 + u (h1 + u h2),
/// u = v² (v = 0 is decided by its caller: Δ3 = 0 there).
pub struct Conditions(pub f64);

impl Decision<5> for Conditions {
    #[inline]
    fn fast(&self, cp: &CharPoly) -> Option<[Ordering; 5]> {
        if !cp.settled {
            return None;
        }
        let v = self.0;
        let u = v * v;
        let [_, a, c0, c2, d0, d2, e0, e2, e4, h0, h1, h2] = cp.values();
        let y = [
            a * v,
            c0 + u * c2,
            v * (d0 + u * d2),
            e0 + u * (e2 + u * e4),
            h0 + u * (h1 + u * h2),
        ];
        let m = [
            (a * v).abs(),
            c0.abs() + u * c2.abs(),
            v.abs() * (d0.abs() + u * d2.abs()),
            e0.abs() + u * (e2.abs() + u * e4.abs()),
            h0.abs() + u * (h1.abs() + u * h2.abs()),
        ];
        by_size(y, m)
    }

    #[inline(always)]
    fn eval<T: Real>(&self, c: &[T; 12]) -> [T; 5] {
        let v = T::cst(self.0);
        let u = v * v;
        let [_, a, c0, c2, d0, d2, e0, e2, e4, h0, h1, h2] = *c;
        [
            a * v,
            c0 + u * c2,
            v * (d0 + u * d2),
            e0 + u * (e2 + u * e4),
            h0 + u * (h1 + u * h2),
        ]
    }
}

/// The discriminants b² − 4ac of the two conditions that are quadratic in u = v²: a0 (e4, e2, e0)
/// and Δ3 / v² (h2, h1, h0).
pub struct Discriminants;

impl Decision<2> for Discriminants {
    #[inline]
    fn fast(&self, cp: &CharPoly) -> Option<[Ordering; 2]> {
        if !cp.settled {
            return None;
        }
        let [_, _, _, _, _, _, e0, e2, e4, h0, h1, h2] = cp.values();
        by_size(
            [e2 * e2 - e4 * 4.0 * e0, h1 * h1 - h2 * 4.0 * h0],
            [
                e2 * e2 + (e4 * 4.0 * e0).abs(),
                h1 * h1 + (h2 * 4.0 * h0).abs(),
            ],
        )
    }

    #[inline(always)]
    fn eval<T: Real>(&self, c: &[T; 12]) -> [T; 2] {
        let [_, _, _, _, _, _, e0, e2, e4, h0, h1, h2] = *c;
        [e2 * e2 - e4 * 4.0 * e0, h1 * h1 - h2 * 4.0 * h0]
    }
}

/// The Hurwitz conditions of p(s + σ) at a speed v: every eigenvalue has a real part below σ
/// exactly when b4 = a4 > 0 and b3, b2, b1, b0 > 0 and b3 b2 b1 − b4 b1² − b3² b0 > 0, bₖ the
/// Taylor coefficients of p at σ. (a4, the first, is the caller's.)
pub struct Shifted {
    /// The speed (m/s).
    pub v: f64,
    /// The shift σ (1/s).
    pub sigma: f64,
}

impl Decision<6> for Shifted {
    fn eval<T: Real>(&self, c: &[T; 12]) -> [T; 6] {
        let v = T::cst(self.v);
        let s = T::cst(self.sigma);
        let u = v * v;
        let [a4, a, c0, c2, d0, d2, e0, e2, e4, _, _, _] = *c;
        let p = [
            e0 + u * (e2 + u * e4),
            v * (d0 + u * d2),
            c0 + u * c2,
            a * v,
            a4,
        ];
        // Taylor coefficients at σ by repeated synthetic division.
        let mut b = p;
        for k in 0..4 {
            for i in (k..4).rev() {
                b[i] = b[i] + s * b[i + 1];
            }
        }
        let [b0, b1, b2, b3, b4] = b;
        [
            b4,
            b3,
            b2,
            b1,
            b0,
            b3 * b2 * b1 - b4 * b1 * b1 - b3 * b3 * b0,
        ]
    }
}

/// Decides signs for one design: by the coefficients' rounding bounds, else exactly (the exact
/// coefficients computed once, on the first sign that needs them), and keeps the [`Certified`]
/// level of what it decided.
pub struct Decider<'a> {
    cp: &'a CharPoly,
    precise: Option<[Dd; 12]>,
    exact: Option<Option<[Value; 12]>>,
    /// How the decisions so far were made.
    pub level: Certified,
}

impl<'a> Decider<'a> {
    /// A decider for the design of `cp`.
    pub fn new(cp: &'a CharPoly) -> Self {
        Decider {
            cp,
            precise: None,
            exact: None,
            level: if cp.exact {
                Certified::Exact
            } else {
                Certified::Double
            },
        }
    }

    /// The characteristic polynomial it decides for.
    pub fn cp(&self) -> &'a CharPoly {
        self.cp
    }

    /// Raises the level to at least `l`.
    pub fn note(&mut self, l: Certified) {
        self.level = self.level.max(l);
    }

    /// The signs of `d`'s values: `Equal` for an exact zero; `None` only where exact arithmetic
    /// is not possible (see [`exact_coefficients`]) or the precision cap of [`Value::sign`] is hit.
    pub fn signs<const N: usize, D: Decision<N>>(&mut self, d: &D) -> [Option<Ordering>; N] {
        if let Some(s) = d.fast(self.cp) {
            return s.map(Some);
        }
        let mut out = d.eval(&self.cp.balls()).map(Ball::sign);
        if out.iter().all(Option::is_some) {
            return out;
        }
        let cp = self.cp;
        let precise = self
            .precise
            .get_or_insert_with(|| precise_coefficients(&cp.source));
        for (o, x) in out.iter_mut().zip(d.eval(precise)) {
            if o.is_none() {
                *o = x.sign();
            }
        }
        if out.iter().all(Option::is_some) {
            return out;
        }
        self.note(Certified::Exact);
        let coefficients = self
            .exact
            .get_or_insert_with(|| exact_coefficients(&cp.source).ok());
        let Some(c) = coefficients.as_ref() else {
            return out;
        };
        let values = exact::scope(|| d.eval(&c.each_ref().map(Exact::import)).map(Exact::value));
        if let Ok(values) = values {
            for (o, x) in out.iter_mut().zip(&values) {
                if o.is_none() {
                    *o = x.sign();
                }
            }
        }
        out
    }

    /// Whether each of `d`'s values is certainly positive; an exact zero is not (and makes the
    /// level [`Certified::Neutral`]), nor is a sign that cannot be decided.
    pub fn positive<const N: usize, D: Decision<N>>(&mut self, d: &D) -> [bool; N] {
        let signs = self.signs(d);
        signs.map(|s| {
            if s != Some(Ordering::Greater) && s != Some(Ordering::Less) {
                self.note(Certified::Neutral);
            }
            s == Some(Ordering::Greater)
        })
    }

    /// Whether every eigenvalue at speed `v` has a real part below `sigma`, certified.
    pub fn all_below(&mut self, v: f64, sigma: f64) -> bool {
        self.positive(&Shifted { v, sigma }).iter().all(|&x| x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bike::Benchmark;
    use crate::linear::Matrices;

    #[test]
    fn the_benchmark_bicycle_is_decided_in_double_precision() {
        let cp = CharPoly::new(&Matrices::from_benchmark(&Benchmark::meijaard2007()));
        let mut d = Decider::new(&cp);
        // Stable at 5 m/s, not at 3 or 7 (weave 4.29, capsize 6.02 m/s).
        assert_eq!(d.positive(&Conditions(5.0)), [true; 5]);
        assert!(!d.positive(&Conditions(3.0)).iter().all(|&x| x));
        assert!(!d.positive(&Conditions(7.0)).iter().all(|&x| x));
        // Its eigenvalues at 4.72 m/s are all below −0.51 1/s and not all below −0.52.
        assert!(d.all_below(4.723720014700227, -0.5107));
        assert!(!d.all_below(4.723720014700227, -0.5108));
        assert_eq!(d.level, Certified::Double);
    }

    /// A Hurwitz determinant that touches zero at 2 m/s without changing sign: Δ3/v² = (v² − 4)²,
    /// the other conditions positive for v > 0. The bike is neutral at 2 m/s, so the stable set is
    /// cut there, both ends `neutral`, and the width is unchanged.
    #[test]
    fn a_condition_touching_zero_cuts_the_stable_set() {
        use crate::charpoly::Source;
        use crate::stability::{EndKind, stable_set, stable_summary};
        let e = Ball::exact;
        // a4 = 1, a3 = v, a2 = 10, a1 = v, a0 = 1; Δ3 / v² = 16 − 8 u + u².
        let base = [1.0, 1.0, 10.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0].map(e);
        let h = [16.0, -8.0, 1.0].map(e);
        let z = [[0.0; 2]; 2];
        let cp = CharPoly::from_balls(&base, &h, Source::Matrices([z; 4], 9.81), false);
        let (intervals, certified) = stable_set(&cp, 0.0, 10.0);
        assert_eq!(certified, Certified::Neutral);
        assert_eq!(intervals.len(), 2, "{intervals:?}");
        assert_eq!(
            (intervals[0].to, intervals[0].to_kind),
            (2.0, EndKind::Neutral)
        );
        assert_eq!(
            (intervals[1].from, intervals[1].from_kind),
            (2.0, EndKind::Neutral)
        );
        assert_eq!(
            (intervals[1].to, intervals[1].to_kind),
            (10.0, EndKind::Range)
        );
        let s = stable_summary(&cp, 0.0, 10.0);
        assert_eq!(
            (s.count, s.width, s.certified),
            (2, 10.0, Certified::Neutral)
        );
        // The first interval ends neutral: no capsize speed.
        assert_eq!(s.critical().capsize, None);
        assert!(!cp.is_stable(2.0) && cp.is_stable(1.9) && cp.is_stable(2.1));
        // The same with Δ3 / v² = (u − 4)² + 1e-300 (no real root): one interval, not neutral.
        let h = [16.0 + 1e-14, -8.0, 1.0].map(e);
        let cp = CharPoly::from_balls(&base, &h, Source::Matrices([z; 4], 9.81), false);
        let (intervals, certified) = stable_set(&cp, 0.0, 10.0);
        assert_eq!(
            (intervals.len(), certified),
            (1, Certified::Double),
            "{intervals:?}"
        );
    }
}
