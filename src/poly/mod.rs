//! Real polynomials and their real roots.
//!
//! This is whipple's replacement for JBike6's `JBpolyint`/`JBcombint` interval calculus: the conditions of
//! stability are polynomials in the speed, so the sets where they hold are unions of intervals whose ends
//! are real roots. The closed-form quadratic is the hot path of a sweep; [`Poly::real_roots`] is the
//! general finder (isolation by the roots of the derivative, then safeguarded Newton bisection), used
//! for the discriminant and other polynomials of higher degree. [`quartic_roots`] solves the characteristic
//! quartic in s in closed form.

mod isolate;
mod quartic;

pub use quartic::{C64, quartic_roots, quartic_roots_unpolished, sort_roots};

/// The most coefficients a [`Poly`] holds (degree ≤ 15): enough for every polynomial of the engine,
/// the largest being the degree-15 condition in u = v² of a stationary real part of a complex pair.
pub const CAPACITY: usize = 16;

/// A real polynomial `c[0] + c[1] x + … + c[n] xⁿ` (ascending coefficients) of degree below
/// [`CAPACITY`], held in a fixed array: nothing allocates, so the per-design polynomials of a sweep
/// (the discriminant, the margins' conditions) cost no heap traffic.
#[derive(Debug, Clone, Copy)]
pub struct Poly {
    c: [f64; CAPACITY],
    len: usize,
}

impl Default for Poly {
    fn default() -> Self {
        Poly {
            c: [0.0; CAPACITY],
            len: 0,
        }
    }
}

impl PartialEq for Poly {
    fn eq(&self, other: &Self) -> bool {
        self.coeffs() == other.coeffs()
    }
}

impl Poly {
    /// The polynomial with these ascending coefficients, trailing zeros removed.
    ///
    /// # Panics
    /// If the degree (after trimming) is [`CAPACITY`] or more: the engine's degrees are fixed by its
    /// formulas, so this is a bug, never an input.
    pub fn new(coeffs: &[f64]) -> Self {
        let mut len = coeffs.len();
        while len > 0 && coeffs[len - 1] == 0.0 {
            len -= 1;
        }
        assert!(
            len <= CAPACITY,
            "polynomial of degree {} exceeds the capacity",
            len - 1
        );
        let mut c = [0.0; CAPACITY];
        c[..len].copy_from_slice(&coeffs[..len]);
        Poly { c, len }
    }

    /// The polynomial with coefficients `c[..len]` (and zeros beyond), trailing zeros removed,
    /// without copying.
    #[inline]
    fn trimmed(c: [f64; CAPACITY], len: usize) -> Self {
        debug_assert!(c[len..].iter().all(|&x| x == 0.0));
        let mut p = Poly { c, len };
        p.trim();
        p
    }

    /// Drops the trailing zero coefficients from the length.
    #[inline]
    fn trim(&mut self) {
        while self.len > 0 && self.c[self.len - 1] == 0.0 {
            self.len -= 1;
        }
    }

    /// The constant polynomial `c`.
    pub fn constant(c: f64) -> Self {
        Poly::new(&[c])
    }

    /// The ascending coefficients, without trailing zeros.
    pub fn coeffs(&self) -> &[f64] {
        &self.c[..self.len]
    }

    /// The degree; the zero polynomial has degree 0 here (check [`Poly::is_zero`]).
    pub fn degree(&self) -> usize {
        self.len.saturating_sub(1)
    }

    /// Whether every coefficient is zero.
    pub fn is_zero(&self) -> bool {
        self.len == 0
    }

    /// The value at `x` (Horner).
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        self.coeffs().iter().rev().fold(0.0, |acc, &c| acc * x + c)
    }

    /// The value and the first derivative at `x`.
    pub fn eval_with_derivative(&self, x: f64) -> (f64, f64) {
        let mut p = 0.0;
        let mut dp = 0.0;
        for &c in self.coeffs().iter().rev() {
            dp = dp * x + p;
            p = p * x + c;
        }
        (p, dp)
    }

    /// The derivative.
    #[inline]
    pub fn derivative(&self) -> Poly {
        let mut c = [0.0; CAPACITY];
        for i in 1..self.len {
            c[i - 1] = self.c[i] * i as f64;
        }
        Poly::trimmed(c, self.len.saturating_sub(1))
    }

    /// The sum `self + other`.
    #[inline]
    pub fn add(&self, other: &Poly) -> Poly {
        // Every coefficient past `len` is zero, so all lanes are added at once.
        let mut c = self.c;
        for (x, y) in c.iter_mut().zip(&other.c) {
            *x += y;
        }
        Poly::trimmed(c, self.len.max(other.len))
    }

    /// The difference `self − other`.
    #[inline]
    pub fn sub(&self, other: &Poly) -> Poly {
        let mut c = self.c;
        for (x, y) in c.iter_mut().zip(&other.c) {
            *x -= y;
        }
        Poly::trimmed(c, self.len.max(other.len))
    }

    /// The product `self · other`.
    ///
    /// # Panics
    /// If the product's degree reaches [`CAPACITY`] (a bug of the caller's formula).
    #[inline]
    pub fn mul(&self, other: &Poly) -> Poly {
        let (m, k) = (self.len, other.len);
        if m == 0 || k == 0 {
            return Poly::default();
        }
        let n = m + k - 1;
        assert!(
            n <= CAPACITY,
            "product of degree {} exceeds the capacity",
            n - 1
        );
        let mut c = [0.0; CAPACITY];
        product_into(&mut c, &self.c, m, &other.c, k, 0);
        Poly::trimmed(c, n)
    }

    /// The product `x · self` (a shift of the coefficients: exactly what multiplying by the
    /// polynomial x gives).
    #[inline]
    pub fn times_x(&self) -> Poly {
        if self.len == 0 {
            return *self;
        }
        assert!(
            self.len < CAPACITY,
            "product of degree {} exceeds the capacity",
            self.len
        );
        let mut c = [0.0; CAPACITY];
        c[1..=self.len].copy_from_slice(&self.c[..self.len]);
        Poly::trimmed(c, self.len + 1)
    }

    /// `self += factor · a · b · xᵏ` in place, without forming the product: the discriminant and the
    /// determinants and resultants of the margins' conditions are sums of such products.
    ///
    /// # Panics
    /// If the result's degree reaches [`CAPACITY`] (a bug of the caller's formula).
    #[inline]
    pub fn add_product(&mut self, a: &Poly, b: &Poly, k: usize, factor: f64) {
        let (m, n) = (a.len, b.len);
        if m == 0 || n == 0 {
            return;
        }
        let len = m + n - 1 + k;
        assert!(
            len <= CAPACITY,
            "product of degree {} exceeds the capacity",
            len - 1
        );
        let mut x = [0.0; CAPACITY];
        for (x, &a) in x.iter_mut().zip(&a.c[..m]) {
            *x = factor * a;
        }
        product_into(&mut self.c, &x, m, &b.c, n, k);
        self.len = self.len.max(len);
        self.trim();
    }

    /// The product `k · self`.
    #[inline]
    pub fn scale(&self, k: f64) -> Poly {
        let mut c = self.c;
        for x in c.iter_mut().take(self.len) {
            *x *= k;
        }
        Poly::trimmed(c, self.len)
    }

    /// The polynomial `q(x) = p(x²)` in the variable x, from `p` in the variable u = x².
    pub fn of_square(&self) -> Poly {
        let mut c = [0.0; CAPACITY];
        for (i, &x) in self.coeffs().iter().enumerate() {
            c[2 * i] = x;
        }
        Poly::new(&c[..(2 * self.len).min(CAPACITY)])
    }

    /// The real roots in `[lo, hi]` at which the polynomial changes sign (roots of odd multiplicity),
    /// ascending, each refined to full double precision.
    ///
    /// Roots of even multiplicity (touch points) are reported only where the value there is exactly zero.
    /// The method isolates roots between consecutive real roots of the derivative (found recursively,
    /// on the stack), where the polynomial is monotone, and refines each bracket by Newton's method
    /// safeguarded by bisection, so no root in the interval is missed however close the roots are.
    pub fn real_roots(&self, lo: f64, hi: f64) -> Roots {
        let mut roots = Roots::default();
        if self.len <= 1 || lo > hi {
            return roots;
        }
        if self.len == 2 {
            let r = -self.c[0] / self.c[1];
            if (lo..=hi).contains(&r) {
                roots.push(r);
            }
            return roots;
        }
        let crit = self.derivative().real_roots(lo, hi);
        let mut knots = [0.0; CAPACITY + 1];
        let mut k = 0;
        knots[k] = lo;
        k += 1;
        for &x in crit.iter().filter(|&&x| x > lo && x < hi) {
            knots[k] = x;
            k += 1;
        }
        knots[k] = hi;
        k += 1;
        for pair in knots[..k].windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let (fa, fb) = (self.eval(a), self.eval(b));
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
                roots.push(refine_bracketed(self, a, b, fa));
            }
        }
        roots
    }

    /// A bound on the absolute value of every root (Cauchy), or 0 for constants.
    pub fn root_bound(&self) -> f64 {
        let n = self.len;
        if n <= 1 {
            return 0.0;
        }
        let lead = self.c[n - 1].abs();
        1.0 + self.c[..n - 1]
            .iter()
            .map(|c| c.abs() / lead)
            .fold(0.0, f64::max)
    }
}

/// The real roots of a [`Poly`], ascending, in a fixed array (at most its degree).
#[derive(Debug, Clone, Copy, Default)]
pub struct Roots {
    v: [f64; CAPACITY],
    len: usize,
}

impl Roots {
    fn sort_dedup(&mut self) {
        let v = &mut self.v[..self.len];
        v.sort_by(f64::total_cmp);
        let mut k = 0;
        for i in 0..self.len {
            if k == 0 || self.v[i] != self.v[k - 1] {
                self.v[k] = self.v[i];
                k += 1;
            }
        }
        self.len = k;
    }

    fn push(&mut self, x: f64) {
        // A polynomial of degree n changes sign at most n times; the guard only keeps a rounding
        // accident from writing past the end.
        if self.len < CAPACITY {
            self.v[self.len] = x;
            self.len += 1;
        }
    }
}

impl std::ops::Deref for Roots {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.v[..self.len]
    }
}

impl IntoIterator for Roots {
    type Item = f64;
    type IntoIter = std::iter::Take<std::array::IntoIter<f64, CAPACITY>>;
    fn into_iter(self) -> Self::IntoIter {
        self.v.into_iter().take(self.len)
    }
}

/// `c[t + k] += Σᵢ a[i] b[t − i]` over `a[..m]` and `b[..n]`, each coefficient's terms added in
/// ascending i (as the schoolbook loop over i adds them, so the bits are the same), two coefficients
/// at a time held in registers: the schoolbook loop re-reads each coefficient right after storing it
/// at an offset, which stalls on store forwarding, and one sum at a time waits on each addition.
#[inline]
fn product_into(
    c: &mut [f64; CAPACITY],
    a: &[f64; CAPACITY],
    m: usize,
    b: &[f64; CAPACITY],
    n: usize,
    k: usize,
) {
    // Every index is below CAPACITY: the masks only spare the bounds checks.
    const W: usize = CAPACITY - 1;
    let len = m + n - 1;
    let mut s = 0;
    // Two coefficients at a time, two independent sums: the one term only the first has before
    // the terms both have (side by side, ascending i), the one only the second has after them.
    while s + 1 < len {
        let (lo0, hi0) = (s.saturating_sub(n - 1), s.min(m - 1));
        let (lo1, hi1) = ((s + 1).saturating_sub(n - 1), (s + 1).min(m - 1));
        let (mut x0, mut x1) = (c[(s + k) & W], c[(s + k + 1) & W]);
        if lo0 < lo1 {
            x0 += a[lo0 & W] * b[(s - lo0) & W];
        }
        for i in lo1..hi0 + 1 {
            let (ai, j) = (a[i & W], (s - i) & W);
            x0 += ai * b[j];
            x1 += ai * b[(j + 1) & W];
        }
        if hi1 > hi0 {
            x1 += a[hi1 & W] * b[(s + 1 - hi1) & W];
        }
        (c[(s + k) & W], c[(s + k + 1) & W]) = (x0, x1);
        s += 2;
    }
    if s < len {
        let mut acc = c[(s + k) & W];
        for i in s.saturating_sub(n - 1)..s.min(m - 1) + 1 {
            acc += a[i & W] * b[(s - i) & W];
        }
        c[(s + k) & W] = acc;
    }
}

/// Refines the root of `p` in the bracket `[a, b]` (sign change, `fa = p(a)`), where `p` is monotone:
/// Newton's method, falling back to bisection when a step leaves the bracket, until it stops moving
/// or the bracket is a few units in the last place wide.
fn refine_bracketed(p: &Poly, a: f64, b: f64, fa: f64) -> f64 {
    refine_bracketed_from(p, a, b, fa, 0.5 * (a + b), 0.0)
}

/// [`refine_bracketed`] from the starting point `x` in the bracket; with `early` > 0, it also stops
/// once a Newton step moves the root by no more than `early` relative (for callers that polish the
/// roots on their own equations next).
fn refine_bracketed_from(p: &Poly, mut a: f64, mut b: f64, fa: f64, mut x: f64, early: f64) -> f64 {
    let neg_at_a = fa < 0.0;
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
        if newton == x {
            // Newton's fixed point: the root to rounding. (x is now an end of the bracket, so the
            // test below would bisect away from it.)
            return x;
        }
        let next = if dfx != 0.0 && newton > a && newton < b {
            newton
        } else {
            0.5 * (a + b)
        };
        if next == x
            || b - a <= f64::EPSILON * a.abs().max(b.abs())
            || (early > 0.0 && (next - x).abs() <= early * next.abs())
        {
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
    fn products_have_the_bits_of_the_schoolbook_loop() {
        // The schoolbook loop over i, then j: each coefficient's terms in ascending i.
        fn schoolbook(c: &mut [f64; CAPACITY], a: &[f64], b: &[f64], k: usize) {
            for (i, x) in a.iter().enumerate() {
                for (j, y) in b.iter().enumerate() {
                    c[i + j + k] += x * y;
                }
            }
        }
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            // Mixed signs and magnitudes, and exact zeros, whose signs the sums must keep.
            let x = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            match state % 7 {
                0 => 0.0,
                1 => -0.0,
                2 => x * 1e12,
                _ => x,
            }
        };
        for _ in 0..20_000 {
            let m = 1 + (next().to_bits() % 8) as usize;
            let n = 1 + (next().to_bits() % 8) as usize;
            let k = (next().to_bits() % (CAPACITY - m - n + 2) as u64) as usize;
            let (mut a, mut b, mut c) = ([0.0; CAPACITY], [0.0; CAPACITY], [0.0; CAPACITY]);
            a[..m].iter_mut().for_each(|x| *x = next());
            b[..n].iter_mut().for_each(|x| *x = next());
            c.iter_mut().for_each(|x| *x = next());
            let mut want = c;
            schoolbook(&mut want, &a[..m], &b[..n], k);
            product_into(&mut c, &a, m, &b, n, k);
            assert_eq!(
                c.map(f64::to_bits),
                want.map(f64::to_bits),
                "m {m} n {n} k {k}"
            );
        }
    }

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
            p = p.mul(&Poly::new(&[-r, 1.0]));
        }
        p = p.mul(&Poly::new(&[1.0, 0.0, 1.0]));
        let roots = p.real_roots(-10.0, 10.0);
        let expect = [-2.0, 1.0, 1.000001, 3.0];
        assert_eq!(roots.len(), 4, "{:?}", &roots[..]);
        // The close pair is ill-conditioned in the monomial basis (|p'| ≈ 1e-5 there against rounding
        // of about 1e-14 in p), so it is good to about 1e-9; the separated roots to full precision.
        for ((r, e), tol) in roots.iter().zip(expect).zip([1e-13, 1e-8, 1e-8, 1e-13]) {
            assert!((r - e).abs() < tol, "{r} vs {e}");
        }
        assert!(roots[1] < roots[2]);
        assert!(p.real_roots(1.5, 2.5).is_empty());
    }

    #[test]
    fn arithmetic() {
        let p = Poly::new(&[1.0, 2.0, 3.0, 0.0]);
        assert_eq!(p.degree(), 2);
        assert_eq!(p.eval(2.0), 17.0);
        assert_eq!(p.derivative(), Poly::new(&[2.0, 6.0]));
        assert_eq!(p.of_square(), Poly::new(&[1.0, 0.0, 2.0, 0.0, 3.0]));
        assert_eq!(p.add(&Poly::new(&[-1.0])), Poly::new(&[0.0, 2.0, 3.0]));
        assert_eq!(p.eval_with_derivative(2.0), (17.0, 14.0));
        assert!(p.root_bound() >= 1.0);
    }
}
