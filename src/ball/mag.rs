//! [`Mag`]: the a-priori rounding bound of a formula, the cheap way to certify where the formula is
//! far from cancelling. Evaluated on the absolute values of the inputs, every subtraction an
//! addition, `Mag` gives the size S of each value the formula computes; the `f64` evaluation of the
//! same formula then differs from the exact value by at most γ_D·S, where D bounds the number of
//! roundings along any path through the formula (Higham, *Accuracy and Stability of Numerical
//! Algorithms*, 2002, Lemma 3.3 and §3.1), compensated sums counted as plain ones (their error is
//! smaller) and sine and cosine as four (2 ulps). [`radius`] is that bound, for D = [`DEPTH`], with
//! the roundings of the size's own computation.
//!
//! A quotient's size is the dividend's size over the divisor's magnitude, a bound only where the
//! divisor is an input or a sum of nonnegative inputs: so it is for every divisor of Appendix A
//! (w, the front assembly's mass, the wheel radii), the only formulas `Mag` is used for.

use std::ops::{Add, Div, Mul, Neg, Sub};

use crate::dual::Real;

/// The most roundings along any path through the formulas sized with [`Mag`]: Appendix A's
/// matrices (at most about 30, the mass matrix's M0₂₂) and the characteristic polynomial's
/// coefficients from them (5 more).
pub const DEPTH: u32 = 64;

/// The size of a value: an upper bound of the magnitudes of its terms (see the module comment).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mag(pub f64);

/// The rounding bound of a value of size `size` computed by a formula of at most [`DEPTH`]
/// roundings: γ_D (1 + γ_D) S, γ_D = D u / (1 − D u), the last factor for the roundings of S.
#[inline(always)]
pub fn radius(size: f64) -> f64 {
    const U: f64 = f64::EPSILON / 2.0;
    const G: f64 = DEPTH as f64 * U / (1.0 - DEPTH as f64 * U);
    size * (G * (1.0 + G))
}

impl Add for Mag {
    type Output = Mag;
    #[inline(always)]
    fn add(self, o: Mag) -> Mag {
        Mag(self.0 + o.0)
    }
}

impl Sub for Mag {
    type Output = Mag;
    /// The size of a difference is the sum of the sizes.
    #[allow(clippy::suspicious_arithmetic_impl)]
    #[inline(always)]
    fn sub(self, o: Mag) -> Mag {
        Mag(self.0 + o.0)
    }
}

impl Mul for Mag {
    type Output = Mag;
    #[inline(always)]
    fn mul(self, o: Mag) -> Mag {
        Mag(self.0 * o.0)
    }
}

impl Mul<f64> for Mag {
    type Output = Mag;
    #[inline(always)]
    fn mul(self, o: f64) -> Mag {
        Mag(self.0 * o.abs())
    }
}

impl Div for Mag {
    type Output = Mag;
    #[inline(always)]
    fn div(self, o: Mag) -> Mag {
        Mag(self.0 / o.0)
    }
}

impl Neg for Mag {
    type Output = Mag;
    #[inline(always)]
    fn neg(self) -> Mag {
        self
    }
}

impl Real for Mag {
    #[inline(always)]
    fn cst(x: f64) -> Self {
        Mag(x.abs())
    }
    /// The size, for the formulas' branches: they test masses (nonnegative), whose size is their
    /// value.
    #[inline(always)]
    fn re(&self) -> f64 {
        self.0
    }
    /// |sin λ| and |cos λ| from |λ| (sine is odd, cosine even).
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.0.sin_cos();
        (Mag(s.abs()), Mag(c.abs()))
    }
    #[inline(always)]
    fn sq(self) -> Self {
        Mag(self.0 * self.0)
    }
    #[inline(always)]
    fn sum<const K: usize>(terms: &[Self; K]) -> Self {
        Mag(terms.iter().map(|t| t.0).sum())
    }
    #[inline(always)]
    fn spin_over_radius(i: Self, r: Self) -> Self {
        if i.0 == 0.0 { Mag(0.0) } else { i / r }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bike::Benchmark;
    use crate::charpoly::base_coefficients_of;
    use crate::exact::{Exact, scope};
    use crate::linear::appendix_a;

    /// The a-priori bound against the error of the f64 formulas, measured in exact arithmetic
    /// (`crate::exact`, with the exact sine and cosine) over random designs around the benchmark
    /// bicycle, skates and zero-trail ones.
    #[test]
    fn the_bound_holds_for_the_matrices_and_the_coefficients() {
        let mut state = 0x0123_4567_89ab_cdefu64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut worst: f64 = 0.0;
        for n in 0..200 {
            let mut a = Benchmark::meijaard2007().to_array();
            for (k, x) in a.iter_mut().enumerate() {
                if k != 3 {
                    *x *= 0.5 + next();
                }
                // Every third design without trail or spin, every fifth with a vertical axis.
                if (k == 1 || k == 7 || k == 25) && n % 3 == 0 || k == 2 && n % 5 == 0 {
                    *x = 0.0;
                }
            }
            let (m, g) = appendix_a(&a);
            let (s, gs) = appendix_a(&a.map(|x| Mag(x.abs())));
            let c = base_coefficients_of(&m, g);
            let cs = base_coefficients_of(&s, gs);
            let errors = scope(|| {
                let (e, ge) = appendix_a(&a.map(Exact::of));
                let exact = base_coefficients_of(&e, ge);
                std::array::from_fn::<_, 9, _>(|k| (Exact::of(c[k]) - exact[k]).value())
            })
            .unwrap();
            for (k, (err, size)) in errors.iter().zip(cs).enumerate() {
                let err = err.to_f64().abs();
                let bound = radius(size.0);
                assert!(
                    err <= bound,
                    "design {n}, coefficient {k}: error {err:e}, bound {bound:e}"
                );
                if bound > 0.0 {
                    worst = worst.max(err / bound);
                }
            }
        }
        // The bound is rigorous, not tight: the worst error seen is a part of it.
        assert!(worst < 0.5 && worst > 0.0, "{worst}");
    }
}
