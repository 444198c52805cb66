//! Forward-mode automatic differentiation: [`Dual`], a value with its gradient with respect to `N`
//! inputs, and [`Real`], the arithmetic that the matrices (`linear.rs`) and the characteristic
//! polynomial (`charpoly.rs`) are written in, so that the same formulas give the numbers (`f64`) and
//! their exact partial derivatives (`Dual<N>`).
//!
//! The `f64` implementation is the plain arithmetic, operation for operation, so the numbers are
//! bit-identical to formulas written for `f64` alone. Nothing allocates: a `Dual` is `Copy`.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// The arithmetic of the model's formulas, for `f64` and for [`Dual`].
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Mul<f64, Output = Self>
{
    /// A constant (zero derivative).
    fn cst(x: f64) -> Self;
    /// The value (for comparisons and branches).
    fn re(&self) -> f64;
    /// sin and cos.
    fn sin_cos(self) -> (Self, Self);
    /// The square.
    fn sq(self) -> Self;
    /// The sum of `terms`, compensated (Neumaier, with Knuth's branch-free TwoSum) in the value.
    fn sum<const K: usize>(terms: &[Self; K]) -> Self;
    /// The spin-momentum coefficient I/r of a wheel, zero by continuity when I = 0 (skates).
    fn spin_over_radius(i: Self, r: Self) -> Self;
}

/// The compensated sum of `terms` (see [`Real::sum`]).
#[inline(always)]
pub(crate) fn compensated<const K: usize>(terms: &[f64; K]) -> f64 {
    let mut s = 0.0;
    let mut c = 0.0;
    for &x in terms {
        let t = s + x;
        let z = t - s;
        c += (s - (t - z)) + (x - z);
        s = t;
    }
    s + c
}

impl Real for f64 {
    #[inline(always)]
    fn cst(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn re(&self) -> f64 {
        *self
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
    #[inline(always)]
    fn sq(self) -> Self {
        self.powi(2)
    }
    #[inline(always)]
    fn sum<const K: usize>(terms: &[Self; K]) -> Self {
        compensated(terms)
    }
    #[inline(always)]
    fn spin_over_radius(i: Self, r: Self) -> Self {
        if i == 0.0 { 0.0 } else { i / r }
    }
}

/// A value and its gradient with respect to `N` inputs (forward mode).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dual<const N: usize> {
    /// The value.
    pub v: f64,
    /// The partial derivatives of the value with respect to the inputs.
    pub d: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// Input number `k` with value `v` (gradient: the k-th unit vector).
    pub fn input(v: f64, k: usize) -> Self {
        let mut d = [0.0; N];
        d[k] = 1.0;
        Dual { v, d }
    }

    /// `a x + b y`, componentwise: the gradient part of the product and quotient rules.
    #[inline(always)]
    fn combine(a: f64, x: &[f64; N], b: f64, y: &[f64; N]) -> [f64; N] {
        std::array::from_fn(|k| a * x[k] + b * y[k])
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Dual {
            v: self.v + o.v,
            d: std::array::from_fn(|k| self.d[k] + o.d[k]),
        }
    }
}

impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Dual {
            v: self.v - o.v,
            d: std::array::from_fn(|k| self.d[k] - o.d[k]),
        }
    }
}

impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Dual {
            v: self.v * o.v,
            d: Self::combine(o.v, &self.d, self.v, &o.d),
        }
    }
}

impl<const N: usize> Mul<f64> for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: f64) -> Self {
        Dual {
            v: self.v * o,
            d: self.d.map(|x| x * o),
        }
    }
}

impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let q = self.v / o.v;
        Dual {
            v: q,
            d: Self::combine(1.0 / o.v, &self.d, -q / o.v, &o.d),
        }
    }
}

impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Dual {
            v: -self.v,
            d: self.d.map(|x| -x),
        }
    }
}

impl<const N: usize> Real for Dual<N> {
    fn cst(x: f64) -> Self {
        Dual { v: x, d: [0.0; N] }
    }
    fn re(&self) -> f64 {
        self.v
    }
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.v.sin_cos();
        (
            Dual {
                v: s,
                d: self.d.map(|x| c * x),
            },
            Dual {
                v: c,
                d: self.d.map(|x| -s * x),
            },
        )
    }
    fn sq(self) -> Self {
        Dual {
            v: self.v.powi(2),
            d: self.d.map(|x| 2.0 * self.v * x),
        }
    }
    fn sum<const K: usize>(terms: &[Self; K]) -> Self {
        Dual {
            v: compensated(&terms.map(|t| t.v)),
            d: std::array::from_fn(|k| terms.iter().map(|t| t.d[k]).sum()),
        }
    }
    /// I/r, with the derivative of I/r where r ≠ 0 even at I = 0 (the function is I/r there); a
    /// constant zero where both vanish.
    fn spin_over_radius(i: Self, r: Self) -> Self {
        if i.v == 0.0 && r.v == 0.0 {
            Self::cst(0.0)
        } else if i.v == 0.0 {
            Dual {
                v: 0.0,
                d: i.d.map(|x| x / r.v),
            }
        } else {
            i / r
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn product_quotient_and_trigonometry() {
        let x = Dual::<2>::input(0.7, 0);
        let y = Dual::<2>::input(-1.3, 1);
        let f = (x * y + x.sq()) / y - x.sin_cos().0 * 3.0;
        // f = x + x²/y − 3 sin x: ∂x = 1 + 2x/y − 3 cos x, ∂y = −x²/y².
        assert!((f.d[0] - (1.0 + 2.0 * 0.7 / -1.3 - 3.0 * 0.7f64.cos())).abs() < 1e-15);
        assert!((f.d[1] + 0.49 / 1.69).abs() < 1e-15);
        let s = Real::sum(&[x, y, -x]);
        assert_eq!((s.v, s.d), (-1.3, [0.0, 1.0]));
        let w = Real::spin_over_radius(Dual::<2>::input(0.0, 0), Dual::cst(0.5));
        assert_eq!((w.v, w.d), (0.0, [2.0, 0.0]));
    }
}
