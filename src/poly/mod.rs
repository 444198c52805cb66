//! Real polynomials and their real roots.
//!
//! This is whipple's replacement for JBike6's `JBpolyint`/`JBcombint` interval calculus: the conditions of
//! stability are polynomials in the speed, so the sets where they hold are unions of intervals whose ends
//! are real roots. The closed-form quadratic is the hot path of a sweep; [`Poly::real_roots`] is the
//! general finder (isolation by the roots of the derivative, then safeguarded Newton bisection), used
//! for the discriminant and other polynomials of higher degree. [`quartic_roots`] solves the characteristic
//! quartic in s in closed form.

mod quartic;

pub use quartic::{C64, quartic_roots, sort_roots};

/// A real polynomial `c[0] + c[1] x + … + c[n] xⁿ` (ascending coefficients).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Poly(pub Vec<f64>);

impl Poly {
    /// The polynomial with these ascending coefficients, trailing zeros removed.
    pub fn new(mut coeffs: Vec<f64>) -> Self {
        while coeffs.last() == Some(&0.0) {
            coeffs.pop();
        }
        Poly(coeffs)
    }

    /// The constant polynomial `c`.
    pub fn constant(c: f64) -> Self {
        Poly::new(vec![c])
    }

    /// The degree; the zero polynomial has degree 0 here (check [`Poly::is_zero`]).
    pub fn degree(&self) -> usize {
        self.0.len().saturating_sub(1)
    }

    /// Whether every coefficient is zero.
    pub fn is_zero(&self) -> bool {
        self.0.iter().all(|&c| c == 0.0)
    }

    /// The value at `x` (Horner).
    pub fn eval(&self, x: f64) -> f64 {
        self.0.iter().rev().fold(0.0, |acc, &c| acc * x + c)
    }

    /// The value and the first derivative at `x`.
    pub fn eval_with_derivative(&self, x: f64) -> (f64, f64) {
        let mut p = 0.0;
        let mut dp = 0.0;
        for &c in self.0.iter().rev() {
            dp = dp * x + p;
            p = p * x + c;
        }
        (p, dp)
    }

    /// The derivative.
    pub fn derivative(&self) -> Poly {
        Poly::new(
            self.0
                .iter()
                .enumerate()
                .skip(1)
                .map(|(i, &c)| c * i as f64)
                .collect(),
        )
    }

    /// The sum `self + other`.
    pub fn add(&self, other: &Poly) -> Poly {
        let n = self.0.len().max(other.0.len());
        Poly::new(
            (0..n)
                .map(|i| self.0.get(i).unwrap_or(&0.0) + other.0.get(i).unwrap_or(&0.0))
                .collect(),
        )
    }

    /// The product `self · other`.
    pub fn mul(&self, other: &Poly) -> Poly {
        if self.0.is_empty() || other.0.is_empty() {
            return Poly::default();
        }
        let mut out = vec![0.0; self.0.len() + other.0.len() - 1];
        for (i, &a) in self.0.iter().enumerate() {
            for (j, &b) in other.0.iter().enumerate() {
                out[i + j] += a * b;
            }
        }
        Poly::new(out)
    }

    /// The product `k · self`.
    pub fn scale(&self, k: f64) -> Poly {
        Poly::new(self.0.iter().map(|&c| c * k).collect())
    }

    /// The polynomial `q(x) = p(x²)` in the variable x, from `p` in the variable u = x².
    pub fn of_square(&self) -> Poly {
        let mut out = vec![0.0; 2 * self.0.len()];
        for (i, &c) in self.0.iter().enumerate() {
            out[2 * i] = c;
        }
        Poly::new(out)
    }

    /// The real roots in `[lo, hi]` at which the polynomial changes sign (roots of odd multiplicity),
    /// ascending, each refined to full double precision.
    ///
    /// Roots of even multiplicity (touch points) are reported only where the value there is exactly zero.
    /// The method isolates roots between consecutive real roots of the derivative (found recursively),
    /// where the polynomial is monotone, and refines each bracket by Newton's method safeguarded by
    /// bisection, so no root in the interval is missed however close the roots are.
    pub fn real_roots(&self, lo: f64, hi: f64) -> Vec<f64> {
        let p = Poly::new(self.0.clone());
        if p.0.len() <= 1 || lo > hi {
            return Vec::new();
        }
        if p.0.len() == 2 {
            let r = -p.0[0] / p.0[1];
            return if (lo..=hi).contains(&r) {
                vec![r]
            } else {
                Vec::new()
            };
        }
        let crit = p.derivative().real_roots(lo, hi);
        let mut knots = Vec::with_capacity(crit.len() + 2);
        knots.push(lo);
        knots.extend(crit.into_iter().filter(|&x| x > lo && x < hi));
        knots.push(hi);
        let mut roots: Vec<f64> = Vec::new();
        for pair in knots.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let (fa, fb) = (p.eval(a), p.eval(b));
            if fa == 0.0 {
                if roots.last() != Some(&a) {
                    roots.push(a);
                }
                continue;
            }
            if fb == 0.0 {
                roots.push(b);
                continue;
            }
            if (fa < 0.0) != (fb < 0.0) {
                roots.push(refine_bracketed(&p, a, b, fa));
            }
        }
        roots
    }

    /// A bound on the absolute value of every root (Cauchy), or 0 for constants.
    pub fn root_bound(&self) -> f64 {
        let p = Poly::new(self.0.clone());
        let n = p.0.len();
        if n <= 1 {
            return 0.0;
        }
        let lead = p.0[n - 1].abs();
        1.0 + p.0[..n - 1]
            .iter()
            .map(|c| c.abs() / lead)
            .fold(0.0, f64::max)
    }
}

/// Refines the root of `p` in the bracket `[a, b]` (sign change, `fa = p(a)`), where `p` is monotone.
fn refine_bracketed(p: &Poly, mut a: f64, mut b: f64, fa: f64) -> f64 {
    let neg_at_a = fa < 0.0;
    let mut x = 0.5 * (a + b);
    for _ in 0..200 {
        let (fx, dfx) = p.eval_with_derivative(x);
        if fx == 0.0 {
            return x;
        }
        if (fx < 0.0) == neg_at_a {
            a = x;
        } else {
            b = x;
        }
        let newton = x - fx / dfx;
        let next = if dfx != 0.0 && newton > a && newton < b {
            newton
        } else {
            0.5 * (a + b)
        };
        if next == x || b - a <= f64::EPSILON * a.abs().max(b.abs()) {
            return next;
        }
        x = next;
    }
    x
}

/// The real roots of `a x² + b x + c`, ascending, by the cancellation-free formula.
///
/// Returns the number of roots (0, 1 or 2) and the roots. A degenerate quadratic (a = 0) is solved as
/// linear; the zero polynomial has no roots. A double root counts once.
#[inline]
pub fn quadratic_roots(a: f64, b: f64, c: f64) -> (usize, [f64; 2]) {
    if a == 0.0 {
        if b == 0.0 {
            return (0, [0.0; 2]);
        }
        return (1, [-c / b, 0.0]);
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return (0, [0.0; 2]);
    }
    if disc == 0.0 {
        return (1, [-b / (2.0 * a), 0.0]);
    }
    let q = -0.5 * (b + disc.sqrt().copysign(b));
    let (r1, r2) = if q == 0.0 {
        // b = 0 and c = 0 would give disc = 0; here b = 0, so q = 0 only if disc = 0.
        (0.0, 0.0)
    } else {
        (q / a, c / q)
    };
    if r1 < r2 {
        (2, [r1, r2])
    } else {
        (2, [r2, r1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_without_cancellation() {
        let (n, r) = quadratic_roots(1.0, -1e8, 1.0);
        assert_eq!(n, 2);
        assert!((r[0] - 1e-8).abs() < 1e-22);
        assert!((r[1] - 1e8).abs() < 1e-6);
        assert_eq!(quadratic_roots(0.0, 2.0, -4.0), (1, [2.0, 0.0]));
        assert_eq!(quadratic_roots(1.0, 0.0, 1.0).0, 0);
        assert_eq!(quadratic_roots(0.0, 0.0, 1.0).0, 0);
    }

    #[test]
    fn real_roots_of_a_product_of_close_factors() {
        // (x - 1)(x - 1.000001)(x + 2)(x - 3)(x² + 1)
        let mut p = Poly::constant(1.0);
        for r in [1.0, 1.000001, -2.0, 3.0] {
            p = p.mul(&Poly::new(vec![-r, 1.0]));
        }
        p = p.mul(&Poly::new(vec![1.0, 0.0, 1.0]));
        let roots = p.real_roots(-10.0, 10.0);
        let expect = [-2.0, 1.0, 1.000001, 3.0];
        assert_eq!(roots.len(), 4, "{roots:?}");
        // The close pair is ill-conditioned in the monomial basis (|p'| ≈ 1e-5 there against rounding
        // of about 1e-14 in p), so it is good to about 1e-9; the separated roots to full precision.
        for ((r, e), tol) in roots.iter().zip(expect).zip([1e-13, 1e-8, 1e-8, 1e-13]) {
            assert!((r - e).abs() < tol, "{r} vs {e}");
        }
        assert!(roots[1] < roots[2]);
        assert_eq!(p.real_roots(1.5, 2.5), Vec::<f64>::new());
    }

    #[test]
    fn arithmetic() {
        let p = Poly::new(vec![1.0, 2.0, 3.0, 0.0]);
        assert_eq!(p.degree(), 2);
        assert_eq!(p.eval(2.0), 17.0);
        assert_eq!(p.derivative(), Poly::new(vec![2.0, 6.0]));
        assert_eq!(p.of_square(), Poly::new(vec![1.0, 0.0, 2.0, 0.0, 3.0]));
        assert_eq!(
            p.add(&Poly::new(vec![-1.0])),
            Poly::new(vec![0.0, 2.0, 3.0])
        );
        assert_eq!(p.eval_with_derivative(2.0), (17.0, 14.0));
        assert!(p.root_bound() >= 1.0);
    }
}
