//! A double-precision value with a rigorous bound on its rounding error ([`Ball`]): the first and
//! cheap stage of every certified sign of the engine (the second is [`crate::exact`]).
//!
//! A `Ball { v, r }` says: the exact value of the formula that computed `v`, evaluated in real
//! arithmetic on the same inputs, lies in `[v − r, v + r]`. Its value `v` is computed operation for
//! operation as the `f64` implementation of [`Real`] computes it, so a formula written once over
//! `Real` gives bit-identical numbers in `f64` and in `Ball`, and the ball only adds the radius.
//!
//! The radius is a running error bound (Higham, *Accuracy and Stability of Numerical Algorithms*,
//! 2002, §3.3): every operation adds the propagated radii of its operands and its own rounding, at
//! most u·|result| with u = 2⁻⁵³ (round to nearest); the compensated sums of [`Real::sum`] add
//! u·|s| + γ²ₙ₋₁·Σ|xᵢ| (Ogita, Rump & Oishi, *Accurate sum and dot product*, SIAM J. Sci. Comput.
//! 26, 2005, Prop. 4.5). Sine and cosine are taken as correct to 2 ulps (glibc's `sin` and `cos` are
//! documented to 1 ulp). The radius is computed in floating point from nonnegative terms only, so
//! its own roundings make it smaller than the real bound by at most a factor (1 − u)ᵏ for k
//! roundings along the way; [`Ball::sign`] enlarges it by 2⁻⁴⁰, which covers k ≤ 4000 (the
//! engine's formulas are under 100 operations deep), and decides nothing below 2⁻¹⁰⁰⁰ in
//! magnitude. A product or quotient below the normal range adds the smallest subnormal to its
//! radius (its rounding is absolute there); the radius's own terms are not guarded so (a term
//! below 2⁻¹⁰²² may lose a subnormal, far below any radius of the model's physical inputs). An
//! exact zero (an input 0, or a product by one) keeps radius 0, so a coefficient that is
//! structurally zero is certified zero; a product that underflows to 0 from nonzero factors is not
//! taken for one.

mod dd;
mod mag;

pub use dd::Dd;
pub use mag::{DEPTH, Mag, radius};

use std::cmp::Ordering;
use std::ops::{Add, Div, Mul, Neg, Sub};

use crate::dual::{Real, compensated};

/// Unit roundoff of `f64`: 2⁻⁵³.
const U: f64 = f64::EPSILON / 2.0;

/// The smallest positive subnormal.
const TINY: f64 = 5e-324;

/// The factor by which [`Ball::sign`] enlarges a radius computed in floating point (see the
/// module comment): 1 + 2⁻⁴⁰.
const SLACK: f64 = 1.0 + 1.0 / (1u64 << 40) as f64;

/// Below this magnitude (2⁻¹⁰⁰⁰) no sign is decided by a ball.
const SMALLEST: f64 = 9.332636185032189e-302;

/// A value and a rigorous bound on its distance from the exact value (see the module comment).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ball {
    /// The value, bit-identical to the `f64` evaluation of the same formula.
    pub v: f64,
    /// A bound on |v − exact| (to within the factor [`SLACK`]); `INFINITY` where nothing is known.
    pub r: f64,
}

impl Ball {
    /// An exact value.
    #[inline(always)]
    pub const fn exact(v: f64) -> Ball {
        Ball { v, r: 0.0 }
    }

    /// The sign of the exact value where the ball decides it: `Less`, `Greater`, or `Equal` for an
    /// exact zero (v = 0, r = 0); `None` where the ball contains zero and is not the point 0.
    #[inline]
    pub fn sign(self) -> Option<Ordering> {
        let r = self.r * SLACK;
        if self.v > r && self.v >= SMALLEST {
            Some(Ordering::Greater)
        } else if -self.v > r && -self.v >= SMALLEST {
            Some(Ordering::Less)
        } else if self.v == 0.0 && self.r == 0.0 {
            Some(Ordering::Equal)
        } else {
            None
        }
    }

    /// Whether the exact value is certainly > 0 (`Some(true)`), certainly ≤ 0 (`Some(false)`:
    /// negative or an exact zero), or not decided.
    #[inline]
    pub fn positive(self) -> Option<bool> {
        self.sign().map(|s| s == Ordering::Greater)
    }

    /// The radius relative to the value (infinite for a zero value with a radius).
    #[inline]
    pub fn relative_radius(self) -> f64 {
        if self.r == 0.0 {
            0.0
        } else {
            self.r / self.v.abs()
        }
    }
}

/// The rounding of a product or quotient z of nonzero x and y that fell below the normal range
/// (0 or subnormal): at most the smallest subnormal, which u·|z| does not cover; and a product that
/// underflowed to 0 is then not taken for an exact zero.
#[inline(always)]
fn underflow(z: f64, x: f64, y: f64) -> f64 {
    // Without branches (`&`, not `&&`): a branch here costs more than the rest of the product.
    // The bits 0 and 1 are the floats 0 and TINY.
    f64::from_bits(u64::from(
        (z.abs() < f64::MIN_POSITIVE) & (x != 0.0) & (y != 0.0),
    ))
}

impl Add for Ball {
    type Output = Ball;
    #[inline(always)]
    fn add(self, o: Ball) -> Ball {
        let v = self.v + o.v;
        Ball {
            v,
            r: self.r + o.r + U * v.abs(),
        }
    }
}

impl Sub for Ball {
    type Output = Ball;
    #[inline(always)]
    fn sub(self, o: Ball) -> Ball {
        let v = self.v - o.v;
        Ball {
            v,
            r: self.r + o.r + U * v.abs(),
        }
    }
}

impl Mul for Ball {
    type Output = Ball;
    #[inline(always)]
    fn mul(self, o: Ball) -> Ball {
        let v = self.v * o.v;
        Ball {
            v,
            r: self.v.abs() * o.r
                + (o.v.abs() + o.r) * self.r
                + U * v.abs()
                + underflow(v, self.v, o.v),
        }
    }
}

impl Mul<f64> for Ball {
    type Output = Ball;
    #[inline(always)]
    fn mul(self, o: f64) -> Ball {
        let v = self.v * o;
        Ball {
            v,
            r: o.abs() * self.r + U * v.abs() + underflow(v, self.v, o),
        }
    }
}

impl Div for Ball {
    type Output = Ball;
    #[inline(always)]
    fn div(self, o: Ball) -> Ball {
        let v = self.v / o.v;
        // |x̂/ŷ − x/y| ≤ (r_x + |x/y| r_y) / (|y| − r_y), then the quotient's own rounding.
        let room = (o.v.abs() - o.r) * (1.0 - 4.0 * U);
        let r = if room > 0.0 {
            (self.r + v.abs() * (1.0 + 2.0 * U) * o.r) / room
                + U * v.abs()
                + underflow(v, self.v, 1.0)
        } else {
            f64::INFINITY
        };
        Ball { v, r }
    }
}

impl Neg for Ball {
    type Output = Ball;
    #[inline(always)]
    fn neg(self) -> Ball {
        Ball {
            v: -self.v,
            r: self.r,
        }
    }
}

impl Real for Ball {
    #[inline(always)]
    fn cst(x: f64) -> Self {
        Ball::exact(x)
    }
    #[inline(always)]
    fn re(&self) -> f64 {
        self.v
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = f64::sin_cos(self.v);
        if self.v == 0.0 && self.r == 0.0 {
            // sin 0 = 0 and cos 0 = 1 exactly (and so does libm).
            return (Ball::exact(s), Ball::exact(c));
        }
        // Both are 1-Lipschitz; 2 ulps (≤ 4u relative) for the library's own rounding.
        (
            Ball {
                v: s,
                r: self.r + 4.0 * U * s.abs() + TINY,
            },
            Ball {
                v: c,
                r: self.r + 4.0 * U * c.abs() + TINY,
            },
        )
    }
    #[inline(always)]
    fn sq(self) -> Self {
        let v = self.v.powi(2);
        Ball {
            v,
            r: (2.0 * self.v.abs() + self.r) * self.r + U * v + underflow(v, self.v, self.v),
        }
    }
    #[inline(always)]
    fn sum<const K: usize>(terms: &[Self; K]) -> Self {
        let v = compensated(&terms.map(|t| t.v));
        let (mut radii, mut size) = (0.0, 0.0);
        for t in terms {
            radii += t.r;
            size += t.v.abs();
        }
        // γ²ₖ₋₁ with γₖ = k u / (1 − k u) ≤ 1.01 k u for the few terms here.
        let gamma = 1.01 * K as f64 * U;
        Ball {
            v,
            r: radii + 2.0 * U * v.abs() + 2.0 * gamma * gamma * size,
        }
    }
    #[inline(always)]
    fn spin_over_radius(i: Self, r: Self) -> Self {
        if i.v == 0.0 {
            // The f64 arithmetic gives 0; exact where I is exactly 0 (skates).
            let radius = if i.r == 0.0 {
                0.0
            } else {
                (i / r).r.max(i.r / r.v.abs())
            };
            Ball { v: 0.0, r: radius }
        } else {
            i / r
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact rational arithmetic as the reference: each operation's result with its bound must
    /// contain the exact value of the same expression.
    #[test]
    fn the_radius_contains_the_exact_value() {
        use num_rational::BigRational;
        let q = |x: f64| BigRational::from_float(x).unwrap();
        let contains = |b: Ball, exact: &BigRational| {
            let lo = q(b.v) - q(b.r);
            let hi = q(b.v) + q(b.r);
            &lo <= exact && exact <= &hi
        };
        let mut state = 0x9e3779b97f4a7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let m = (state >> 11) as f64 / (1u64 << 53) as f64;
            let e = ((state & 0xff) as i32 % 40) - 20;
            (m - 0.5) * 2f64.powi(e)
        };
        for _ in 0..20_000 {
            let (a, b, c) = (next(), next(), next());
            let (ba, bb, bc) = (Ball::exact(a), Ball::exact(b), Ball::exact(c));
            let (qa, qb, qc) = (q(a), q(b), q(c));
            let x = ba * bb - bc;
            assert!(contains(x, &(qa.clone() * qb.clone() - qc.clone())));
            let y = (ba + bc) * (bb - ba) + bc.sq();
            let ey =
                (qa.clone() + qc.clone()) * (qb.clone() - qa.clone()) + qc.clone() * qc.clone();
            assert!(contains(y, &ey));
            if b != 0.0 {
                let z = (x + ba) / bb;
                let ez = (qa.clone() * qb.clone() - qc.clone() + qa.clone()) / qb.clone();
                assert!(contains(z, &ez), "{z:?}");
            }
            let s = Ball::sum(&[ba, -bb, bc * 3.0, ba * bb]);
            let es = qa.clone() - qb.clone() + qc.clone() * q(3.0) + qa * qb;
            assert!(contains(s, &es));
            // The values are the f64 arithmetic's, bit for bit.
            assert_eq!(s.v, <f64 as Real>::sum(&[a, -b, c * 3.0, a * b]));
        }
    }

    #[test]
    fn exact_zeros_stay_exact_and_signs_are_decided_only_outside_the_radius() {
        let z = Ball::exact(0.0) * Ball { v: 3.0, r: 1e-10 } + Ball::exact(0.0);
        assert_eq!(z.sign(), Some(Ordering::Equal));
        let (s, c) = Ball::exact(0.0).sin_cos();
        assert_eq!((s.sign(), c.r), (Some(Ordering::Equal), 0.0));
        // Zero in real arithmetic, and 0.0 in floating point, but only exact arithmetic can say so.
        let cancelled = Ball::exact(0.1) * Ball::exact(0.3) - Ball::exact(0.3) * Ball::exact(0.1);
        assert_eq!((cancelled.v, cancelled.sign()), (0.0, None));
        // 0.1 · 3 − 0.3 of the f64 inputs is 2.8e-17 (exact arithmetic's test says so too); the
        // ball, 5.6e-17 ± 1.7e-17, decides it.
        let small = Ball::exact(0.1) * Ball::exact(3.0) - Ball::exact(0.3);
        assert_eq!(small.sign(), Some(Ordering::Greater));
        assert_eq!(
            (Ball::exact(0.1) * Ball::exact(3.0) - Ball::exact(0.30000000000000004)).sign(),
            None
        );
        assert_eq!(Ball { v: 1.0, r: 0.5 }.sign(), Some(Ordering::Greater));
        assert_eq!(Ball { v: -1.0, r: 1.0 }.sign(), None);
        assert_eq!(
            (Ball::exact(1.0) / Ball { v: 0.5, r: 0.5 }).r,
            f64::INFINITY
        );
    }
}
