//! [`Dd`]: a double-double value (about 106 bits) with a rigorous bound on its error, the middle
//! stage of the certified signs: where the `f64` bound of [`super::Ball`] leaves a sign open (a
//! design within 1e-13 or so of a stability boundary), the same formula in `Dd` decides it unless
//! the value is within about 1e-29 of its size of zero; only then does exact arithmetic
//! ([`crate::exact`]) run.
//!
//! The arithmetic is that of Joldes, Muller & Popescu, *Tight and rigorous error bounds for basic
//! building blocks of double-word arithmetic*, ACM TOMS 44 (2017): the error-free transforms
//! TwoSum, Fast2Sum and TwoProd (Dekker's, by Veltkamp's splitting: no fused multiply-add needed),
//! the accurate sum of two double-words (relative error ≤ 3u²), their product (≤ 5u²) and quotient
//! (≤ 15u² + 56u³), u = 2⁻⁵³. The radius adds each operation's bound, taken generously (8u², 8u²
//! and 32u²), to the propagated radii, and is itself enlarged as [`super::Ball`]'s is.
//! Sine and cosine are their Taylor series in this arithmetic with Lagrange's remainder.

use std::ops::{Add, Div, Mul, Neg, Sub};

use crate::dual::Real;

const U: f64 = f64::EPSILON / 2.0;
const U2: f64 = U * U;
const TINY: f64 = 5e-324;

/// Enlarges a radius computed in floating point so that it bounds the real one.
#[inline(always)]
fn up(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x * (1.0 + 8.0 * U) + TINY
    }
}

#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

#[inline(always)]
fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

#[inline(always)]
fn split(a: f64) -> (f64, f64) {
    let c = 134_217_729.0 * a; // 2^27 + 1
    let h = c - (c - a);
    (h, a - h)
}

/// a·b = p + e exactly (no overflow: |a|, |b| < 2^995).
#[inline(always)]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

/// A double-double value `hi + lo` (|lo| ≤ ulp(hi)/2) and a bound `r` on its distance from the
/// exact value of the formula that computed it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dd {
    /// The leading part.
    pub hi: f64,
    /// The trailing part.
    pub lo: f64,
    /// A bound on |hi + lo − exact|.
    pub r: f64,
}

impl Dd {
    /// An exact `f64`.
    #[inline(always)]
    pub const fn exact(x: f64) -> Dd {
        Dd {
            hi: x,
            lo: 0.0,
            r: 0.0,
        }
    }

    /// The magnitude, rounded up a little (|hi + lo| ≤ |hi| (1 + u)).
    #[inline(always)]
    fn abs(self) -> f64 {
        self.hi.abs() * (1.0 + 2.0 * U)
    }

    /// The sign of the exact value where decided (see [`super::Ball::sign`]).
    pub fn sign(self) -> Option<std::cmp::Ordering> {
        use std::cmp::Ordering::*;
        if self.hi == 0.0 {
            return (self.r == 0.0 && self.lo == 0.0).then_some(Equal);
        }
        // |hi + lo| ≥ |hi| (1 − u) > |hi| / 2.
        if self.r < 0.5 * self.hi.abs() {
            Some(if self.hi > 0.0 { Greater } else { Less })
        } else {
            None
        }
    }

    /// The value as an `f64` ball: the nearest `f64` and a bound that covers the rest.
    pub fn to_ball(self) -> super::Ball {
        super::Ball {
            v: self.hi,
            r: up(self.r + self.lo.abs()),
        }
    }
}

impl Add for Dd {
    type Output = Dd;
    #[inline]
    fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let (s, e) = fast_two_sum(s, e + t);
        let (hi, lo) = fast_two_sum(s, e + f);
        let exact_zero = self.hi == 0.0 && self.lo == 0.0 || o.hi == 0.0 && o.lo == 0.0;
        let rounding = if exact_zero {
            0.0
        } else {
            8.0 * U2 * hi.abs() + TINY
        };
        Dd {
            hi,
            lo,
            r: up(self.r + o.r + rounding),
        }
    }
}

impl Neg for Dd {
    type Output = Dd;
    #[inline]
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
            r: self.r,
        }
    }
}

impl Sub for Dd {
    type Output = Dd;
    #[inline]
    fn sub(self, o: Dd) -> Dd {
        self + -o
    }
}

impl Mul for Dd {
    type Output = Dd;
    #[inline]
    fn mul(self, o: Dd) -> Dd {
        let (ch, cl1) = two_prod(self.hi, o.hi);
        let cl2 = self.hi * o.lo + self.lo * o.hi;
        let (hi, lo) = fast_two_sum(ch, cl1 + cl2);
        let zero = |d: &Dd| d.hi == 0.0 && d.lo == 0.0;
        let rounding = if zero(&self) || zero(&o) {
            0.0
        } else {
            8.0 * U2 * hi.abs() + 4.0 * TINY
        };
        Dd {
            hi,
            lo,
            r: up(self.abs() * o.r + o.abs() * self.r + self.r * o.r + rounding),
        }
    }
}

impl Mul<f64> for Dd {
    type Output = Dd;
    #[inline]
    fn mul(self, o: f64) -> Dd {
        self * Dd::exact(o)
    }
}

impl Div for Dd {
    type Output = Dd;
    #[inline]
    fn div(self, o: Dd) -> Dd {
        // DWDivDW2 of Joldes et al., with DWTimesFP1 for y·th.
        let th = self.hi / o.hi;
        let (ch, cl1) = two_prod(o.hi, th);
        let (t, tl1) = fast_two_sum(ch, o.lo * th);
        let (rh, rl) = fast_two_sum(t, tl1 + cl1);
        let (ph, pl) = two_sum(self.hi, -rh);
        let dh = pl - rl;
        let dl = dh + self.lo;
        let d = ph + dl;
        let tl = d / o.hi;
        let (hi, lo) = fast_two_sum(th, tl);
        let room = (o.abs() * (1.0 - 4.0 * U) - o.r) * (1.0 - 4.0 * U);
        let q = hi.abs() * (1.0 + 4.0 * U);
        let r = if room > 0.0 && o.hi != 0.0 {
            let rounding = if self.hi == 0.0 && self.lo == 0.0 {
                0.0
            } else {
                32.0 * U2 * q + 4.0 * TINY
            };
            up((self.r + q * o.r) / room + rounding)
        } else {
            f64::INFINITY
        };
        Dd { hi, lo, r }
    }
}

/// The Taylor series of sin (odd = true) or cos at an exact `x`, with Lagrange's remainder.
fn series(x: f64, odd: bool) -> Dd {
    let mut term = if odd { Dd::exact(x) } else { Dd::exact(1.0) };
    let mut n = u32::from(odd);
    let mut sum = term;
    // |x|ⁿ/n!, rounded up, for the remainder.
    loop {
        let next = term * Dd::exact(x) * Dd::exact(x) / Dd::exact(f64::from((n + 1) * (n + 2)));
        n += 2;
        let magnitude = next.abs() + next.r;
        if magnitude < 1e-40 * (1.0 + sum.abs()) || n > 400 {
            // Lagrange: the remainder after degree n − 1 is at most |x|ⁿ/n!, the term just made.
            sum.r = up(sum.r + 2.0 * magnitude);
            return sum;
        }
        sum = if (n / 2) % 2 == 1 {
            sum - next
        } else {
            sum + next
        };
        term = next;
    }
}

impl Real for Dd {
    fn cst(x: f64) -> Self {
        Dd::exact(x)
    }
    fn re(&self) -> f64 {
        self.hi
    }
    fn sin_cos(self) -> (Self, Self) {
        if self.hi == 0.0 && self.lo == 0.0 && self.r == 0.0 {
            return (Dd::exact(0.0), Dd::exact(1.0));
        }
        // The angle is an input (an f64); sin and cos are 1-Lipschitz for a radius.
        let x = self.hi;
        let (mut s, mut c) = (series(x, true), series(x, false));
        s.r = up(s.r + self.r + self.lo.abs());
        c.r = up(c.r + self.r + self.lo.abs());
        (s, c)
    }
    fn sq(self) -> Self {
        self * self
    }
    fn sum<const K: usize>(terms: &[Self; K]) -> Self {
        terms
            .iter()
            .copied()
            .reduce(|a, b| a + b)
            .unwrap_or(Dd::exact(0.0))
    }
    fn spin_over_radius(i: Self, r: Self) -> Self {
        if i.hi == 0.0 && i.lo == 0.0 && i.r == 0.0 {
            Dd::exact(0.0)
        } else {
            i / r
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_rational::BigRational;
    use num_traits::{Signed, ToPrimitive};

    fn q(x: f64) -> BigRational {
        BigRational::from_float(x).unwrap()
    }

    fn contains(d: Dd, exact: &BigRational) -> bool {
        let mid = q(d.hi) + q(d.lo);
        let r = q(d.r);
        &(mid.clone() - r.clone()) <= exact && exact <= &(mid + r)
    }

    #[test]
    fn the_radius_contains_the_exact_value_and_is_near_u_squared() {
        let mut state = 0x2545f4914f6cdd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let m = (state >> 11) as f64 / (1u64 << 53) as f64;
            let e = ((state & 0xff) as i32 % 30) - 15;
            (m - 0.5) * 2f64.powi(e)
        };
        for _ in 0..20_000 {
            let (a, b, c) = (next(), next(), next());
            let (da, db, dc) = (Dd::exact(a), Dd::exact(b), Dd::exact(c));
            let x = (da * db - dc) / (da + dc) + db * 3.0;
            let ex = (q(a) * q(b) - q(c)) / (q(a) + q(c)) + q(b) * q(3.0);
            assert!(contains(x, &ex), "{x:?}");
            let size = ((q(a) * q(b)).abs() + q(c).abs()).to_f64().unwrap() / (a + c).abs()
                + (3.0 * b).abs();
            assert!(x.r < 1e-28 * size, "{x:?} {size}");
        }
    }

    #[test]
    fn sine_and_cosine_to_double_double() {
        for x in [0.3, -0.015028279463494217, 1.2, 1e-9] {
            let (s, c) = Dd::exact(x).sin_cos();
            assert!(s.r < 1e-28 && c.r < 1e-28, "{s:?} {c:?}");
            assert!((s.hi - x.sin()).abs() <= 2.0 * f64::EPSILON * x.sin().abs());
            // s² + c² − 1 within the radii.
            let one = s * s + c * c - Dd::exact(1.0);
            assert!(one.hi.abs() <= one.r + 1e-30 && one.r < 1e-27, "{one:?}");
        }
        assert_eq!(Dd::exact(0.0).sin_cos(), (Dd::exact(0.0), Dd::exact(1.0)));
    }

    #[test]
    fn exact_zeros_stay_exact() {
        let z = Dd::exact(0.0) * Dd::exact(0.7)
            + Dd::exact(0.0)
                * Dd {
                    hi: 2.0,
                    lo: 0.0,
                    r: 1e-20,
                };
        assert_eq!(z.sign(), Some(std::cmp::Ordering::Equal));
        let d = Dd::exact(0.1) * Dd::exact(3.0) - Dd::exact(0.3);
        // 0.1·3 − 0.3 of the f64 values is 2.7755575615628914e-17 exactly.
        assert_eq!(d.sign(), Some(std::cmp::Ordering::Greater));
        assert!((d.hi - 2.7755575615628914e-17).abs() < 1e-32);
    }
}
