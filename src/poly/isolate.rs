//! Real-root isolation by Descartes' rule of signs on Bernstein coefficients, with subdivision
//! (the Vincent–Collins–Akritas method in the Bernstein basis): the polynomial is written in the
//! Bernstein basis of the interval; the number of sign changes of those coefficients bounds the
//! number of roots inside (and has its parity), so an interval with no change has no root, one with
//! one change has exactly one, and any other is split in two, its halves' coefficients computed afresh. Each
//! isolated root is then refined on the polynomial itself. No derivative cascade, nothing allocates:
//! a polynomial of degree 15 with two roots in range costs a few splits instead of the roots of
//! fourteen derivatives.

use super::{CAPACITY, Poly, Roots, refine_bracketed_from};

/// The most intervals waiting on the subdivision stack.
const STACK: usize = 48;

/// Subdivision stops at this width (relative to the interval): the rest is a root cluster or a
/// double root, reported only where the polynomial changes sign across it.
const MIN_WIDTH: f64 = 1e-14;

type Bern = [f64; CAPACITY];

/// C(i, k) / C(n, k) for every degree n below [`CAPACITY`]: the monomial-to-Bernstein conversion.
static RATIOS: std::sync::LazyLock<[[[f64; CAPACITY]; CAPACITY]; CAPACITY]> =
    std::sync::LazyLock::new(|| {
        let mut all = [[[0.0; CAPACITY]; CAPACITY]; CAPACITY];
        for (n, ratio) in all.iter_mut().enumerate() {
            let mut binom_n = [1.0f64; CAPACITY];
            for k in 1..=n {
                binom_n[k] = binom_n[k - 1] * (n + 1 - k) as f64 / k as f64;
            }
            for (i, row) in ratio.iter_mut().enumerate().take(n + 1) {
                let mut binom_i = 1.0;
                for k in 0..=i {
                    row[k] = binom_i / binom_n[k];
                    binom_i = binom_i * (i - k) as f64 / (k + 1) as f64;
                }
            }
        }
        all
    });

/// Sign changes of the Bernstein coefficients, zeros skipped.
fn variations(b: &[f64]) -> usize {
    let mut last = 0.0f64;
    let mut n = 0;
    for &x in b {
        if x != 0.0 {
            if last != 0.0 && (x < 0.0) != (last < 0.0) {
                n += 1;
            }
            last = x;
        }
    }
    n
}

impl Poly {
    /// The Bernstein coefficients of the polynomial on `[a, b]`, computed afresh from the monomial
    /// ones (a Taylor shift to `a`, then scaling), so each has the accuracy of an evaluation near
    /// there rather than the rounding of a wider interval's coefficients.
    fn bernstein(&self, a: f64, b: f64, ratio: &[[f64; CAPACITY]; CAPACITY]) -> Bern {
        let n = self.degree();
        let h = b - a;
        let mut c = self.c;
        for k in 0..n {
            // c[i] += a c[i + 1] for i = n − 1 down to k.
            let mut carry = c[n];
            for x in c[k..n].iter_mut().rev() {
                *x += a * carry;
                carry = *x;
            }
        }
        let mut hk = 1.0;
        for x in c.iter_mut().take(n + 1) {
            *x *= hk;
            hk *= h;
        }
        // b_i = Σ_{k ≤ i} C(i, k) / C(n, k) c_k.
        let mut out: Bern = [0.0; CAPACITY];
        for ((bi, row), i) in out.iter_mut().zip(ratio).zip(0..n) {
            *bi = row[..=i].iter().zip(&c[..=i]).map(|(r, x)| r * x).sum();
        }
        // The end values by Horner, as the neighbouring interval computes its own (its Taylor
        // shift's constant term is the same Horner sum), so both agree on the sign at a split.
        out[n] = self.eval(b);
        out
    }

    /// The real roots in `[lo, hi]` at which the polynomial changes sign, ascending, refined to full
    /// precision: the same roots as [`Poly::real_roots`], isolated by Bernstein subdivision.
    pub fn real_roots_isolated(&self, lo: f64, hi: f64) -> Roots {
        self.real_roots_isolated_to(lo, hi, 0.0)
    }

    /// [`Poly::real_roots_isolated`] with each root refined only until a Newton step moves it by
    /// less than `rel` (relative; 0: to rounding), for callers that polish the roots themselves.
    pub fn real_roots_isolated_to(&self, lo: f64, hi: f64, rel: f64) -> Roots {
        let mut roots = Roots::default();
        if self.len <= 1 || lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
            return roots;
        }
        // A factor xᵏ (the conditions in u often have one): the root 0 apart, the rest from p / xᵏ.
        let zeros = self.c[..self.len].iter().take_while(|&&x| x == 0.0).count();
        if zeros > 0 {
            let mut c = [0.0; CAPACITY];
            c[..self.len - zeros].copy_from_slice(&self.c[zeros..self.len]);
            let mut roots = Poly::trimmed(c, self.len - zeros).real_roots_isolated_to(lo, hi, rel);
            // Reported as an exact zero, whatever its multiplicity (as the derivative cascade does).
            if lo <= 0.0 && hi >= 0.0 {
                roots.push(0.0);
                roots.sort_dedup();
            }
            return roots;
        }
        let n = self.degree();
        if self.eval(lo) == 0.0 {
            roots.push(lo);
        }
        // C(i, k) / C(n, k), the same for every subinterval.
        let ratio = &RATIOS[n];
        let min_width = MIN_WIDTH * (hi - lo);
        let mut stack = [(0.0, 0.0); STACK];
        stack[0] = (lo, hi);
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (a, b) = stack[top];
            let bern = self.bernstein(a, b, ratio);
            let v = variations(&bern[..=n]);
            if v == 0 {
                continue;
            }
            // The signs just inside the ends: the first and last nonzero coefficients (an end that
            // is itself a root has a zero there).
            let inner = &bern[..=n];
            let fa = inner.iter().copied().find(|&x| x != 0.0).unwrap_or(0.0);
            let fb = inner
                .iter()
                .rev()
                .copied()
                .find(|&x| x != 0.0)
                .unwrap_or(0.0);
            if v == 1 || b - a <= min_width || top + 2 > STACK {
                if (fa < 0.0) != (fb < 0.0) {
                    roots.push(refine_from(self, a, b, fa, rel));
                }
                continue;
            }
            let m = 0.5 * (a + b);
            if self.eval(m) == 0.0 {
                // A root exactly at the split point, which neither half counts.
                roots.push(m);
            }
            // Depth first, the left half taken first.
            stack[top] = (m, b);
            stack[top + 1] = (a, m);
            top += 2;
        }
        if self.eval(hi) == 0.0 {
            roots.push(hi);
        }
        roots.sort_dedup();
        roots
    }
}

/// The root in `[a, b]` (one sign change; `fa` has the sign just inside `a`), from the
/// secant point of the end values (inside the bracket), by safeguarded Newton.
fn refine_from(p: &Poly, a: f64, b: f64, fa: f64, rel: f64) -> f64 {
    let (pa, pb) = (p.eval(a), p.eval(b));
    let x0 = if pa != 0.0 && pb != 0.0 && (pa < 0.0) != (pb < 0.0) {
        let x = a - pa * (b - a) / (pb - pa);
        if x > a && x < b { x } else { 0.5 * (a + b) }
    } else {
        0.5 * (a + b)
    };
    refine_bracketed_from(p, a, b, fa, x0, rel.max(2.0 * f64::EPSILON))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from_roots(r: &[f64]) -> Poly {
        r.iter()
            .fold(Poly::constant(1.0), |p, &x| p.mul(&Poly::new(&[-x, 1.0])))
    }

    #[test]
    fn the_same_roots_as_the_derivative_cascade() {
        let cases: Vec<(Poly, f64, f64)> = vec![
            (
                from_roots(&[1.0, 1.000001, -2.0, 3.0]).mul(&Poly::new(&[1.0, 0.0, 1.0])),
                -10.0,
                10.0,
            ),
            (from_roots(&[0.5, 2.0, 7.0, 7.5, 9.0, 20.0]), 0.0, 100.0),
            (from_roots(&[1e-3, 5.0, 1e4, 3e7]), 0.0, 1e8),
            (from_roots(&[0.0, 0.35, 5.0]), 0.0, 10.0),
            (Poly::new(&[1.0, 0.0, 1.0]), -5.0, 5.0),
            (
                from_roots(&[
                    0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.1, 1.2, 1.3, 1.4, 1.5,
                ]),
                0.0,
                2.0,
            ),
        ];
        for (p, lo, hi) in cases {
            let a = p.real_roots(lo, hi);
            let b = p.real_roots_isolated(lo, hi);
            assert_eq!(a.len(), b.len(), "{:?} vs {:?}", &a[..], &b[..]);
            // Close roots (1 and 1.000001; fourteen 0.1 apart) are ill-conditioned in the monomial
            // basis: both methods get them to about 1e-8.
            let tol = 1e-7;
            for (x, y) in a.iter().zip(b.iter()) {
                assert!(
                    (x - y).abs() <= tol * (1.0 + x.abs()),
                    "{:?} vs {:?}",
                    &a[..],
                    &b[..]
                );
            }
        }
    }
}
