//! Forward-mode automatic differentiation: [`Dual`], a value with its gradient with respect to `N`
//! inputs, and [`Real`], the arithmetic that the matrices (`linear.rs`) and the characteristic
//! polynomial (`charpoly.rs`) are written in, so that the same formulas give the numbers (`f64`) and
//! their exact partial derivatives (`Dual<N>`); [`Smooth`] adds the square root, and [`Tangent`]
//! a time derivative over any of them, for the nonlinear model.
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

/// [`Real`] with the square root: the arithmetic of the nonlinear model (`crate::nonlinear`), whose
/// wheel contacts need it, for `f64`, [`Dual`] and [`Tangent`] over any of them.
pub trait Smooth: Real {
    /// The square root.
    fn sqrt(self) -> Self;
}

impl Smooth for f64 {
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
}

impl<const N: usize> Smooth for Dual<N> {
    #[inline(always)]
    fn sqrt(self) -> Self {
        let r = self.v.sqrt();
        Dual {
            v: r,
            d: self.d.map(|x| x / (2.0 * r)),
        }
    }
}

/// A value and its derivative along one direction (a time derivative, say), over any [`Smooth`]
/// type, so that it nests: `Tangent<Dual<4>>` is a time derivative whose value and derivative
/// both carry a gradient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tangent<T> {
    /// The value.
    pub v: T,
    /// The derivative along the direction.
    pub d: T,
}

impl<T: Smooth> Tangent<T> {
    /// `v` moving at rate `d`.
    #[inline(always)]
    pub fn new(v: T, d: T) -> Self {
        Tangent { v, d }
    }
}

impl<T: Smooth> Add for Tangent<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Tangent::new(self.v + o.v, self.d + o.d)
    }
}

impl<T: Smooth> Sub for Tangent<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Tangent::new(self.v - o.v, self.d - o.d)
    }
}

impl<T: Smooth> Mul for Tangent<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Tangent::new(self.v * o.v, self.d * o.v + self.v * o.d)
    }
}

impl<T: Smooth> Mul<f64> for Tangent<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: f64) -> Self {
        Tangent::new(self.v * o, self.d * o)
    }
}

impl<T: Smooth> Div for Tangent<T> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let q = self.v / o.v;
        Tangent::new(q, (self.d - q * o.d) / o.v)
    }
}

impl<T: Smooth> Neg for Tangent<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Tangent::new(-self.v, -self.d)
    }
}

impl<T: Smooth> Real for Tangent<T> {
    #[inline(always)]
    fn cst(x: f64) -> Self {
        Tangent::new(T::cst(x), T::cst(0.0))
    }
    #[inline(always)]
    fn re(&self) -> f64 {
        self.v.re()
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.v.sin_cos();
        (Tangent::new(s, c * self.d), Tangent::new(c, -(s * self.d)))
    }
    #[inline(always)]
    fn sq(self) -> Self {
        Tangent::new(self.v.sq(), self.v * self.d * 2.0)
    }
    fn sum<const K: usize>(terms: &[Self; K]) -> Self {
        Tangent::new(T::sum(&terms.map(|t| t.v)), T::sum(&terms.map(|t| t.d)))
    }
    /// I/r, zero by continuity (a constant) where both vanish.
    fn spin_over_radius(i: Self, r: Self) -> Self {
        if i.re() == 0.0 && r.re() == 0.0 {
            Self::cst(0.0)
        } else {
            i / r
        }
    }
}

impl<T: Smooth> Smooth for Tangent<T> {
    #[inline(always)]
    fn sqrt(self) -> Self {
        let r = self.v.sqrt();
        Tangent::new(r, self.d / (r * 2.0))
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

    #[test]
    fn tangents_nest_and_give_second_derivatives() {
        // f(t) = sqrt(1 + sin(t)²) at t = 0.4 moving at rate 1, with a gradient in t: the tangent's
        // derivative carries f'(t) and its gradient f''(t).
        let t = Tangent::new(Dual::<1>::input(0.4, 0), Dual::cst(1.0));
        let f = (Tangent::cst(1.0) + t.sin_cos().0.sq()).sqrt();
        let (s, c) = 0.4f64.sin_cos();
        let g = (1.0 + s * s).sqrt();
        let f1 = s * c / g;
        let f2 = ((c * c - s * s) * g - s * c * f1) / (g * g);
        assert!((f.v.v - g).abs() < 1e-15);
        assert!((f.d.v - f1).abs() < 1e-15 && (f.v.d[0] - f1).abs() < 1e-15);
        assert!((f.d.d[0] - f2).abs() < 1e-14, "{} vs {f2}", f.d.d[0]);
        let q = Tangent::new(3.0, 1.0) / Tangent::new(2.0, 0.5);
        assert_eq!((q.v, q.d), (1.5, (1.0 - 1.5 * 0.5) / 2.0));
    }
}
