//! Real-root isolation by Descartes' rule of signs on Bernstein coefficients, with subdivision
//! (the Vincent–Collins–Akritas method in the Bernstein basis): the polynomial is written in the
//! Bernstein basis of the interval; the number of sign changes of those coefficients bounds the
//! number of roots inside (and has its parity), so an interval with no change has no root, one with
//! one change has exactly one, and any other is split in two. The halves' coefficients come from the
//! interval's own by de Casteljau's algorithm, or afresh from the monomial ones (a Taylor shift)
//! where they have become small beside those last computed afresh, so their rounding stays small
//! beside their size. Each isolated root is then refined on the polynomial itself. No derivative
//! cascade, nothing allocates (the recursion is on the call stack, at most 140 deep): a polynomial
//! of degree 15 with two roots in range costs a few splits instead of the roots of fourteen
//! derivatives.

use super::{CAPACITY, Poly, Roots, refine_bracketed_from};

/// The most splits of one interval: enough to reach a width of 1e-14 relative around a root 10⁻²⁰
/// of the range from an end at 0 (double roots at speeds of 1e-8 m/s on a range of 1e4 m/s).
const MAX_DEPTH: usize = 140;

/// The most splits of one isolation in all. Where rounding noise dominates the coefficients over a
/// wide stretch (a bike with `IBxx = 1e60`: the polynomial's terms span 60 decades), every half
/// keeps sign changes and the splits multiply, each path down to [`MIN_WIDTH`]: `whipple analyze`
/// ran for minutes. Past this budget the intervals left are leaves, a root reported where the
/// polynomial changes sign across one; a real design needs a few dozen splits.
const MAX_SPLITS: usize = 1 << 16;

/// Subdivision stops at this width relative to the interval's distance from 0 (the precision of its
/// numbers, so roots near 0 are separated as finely as any): the rest is a root cluster or a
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

/// The coefficients of a subinterval are computed afresh from the monomial ones once their largest
/// has fallen below this fraction of the last fresh interval's largest.
const REFRESH: f64 = 1.0 / 64.0;

/// The largest absolute value of the coefficients.
fn size(b: &[f64]) -> f64 {
    b.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// The Bernstein coefficients of the two halves of an interval from the interval's own (degree `n`),
/// by de Casteljau's algorithm at ½.
fn split(b: &Bern, n: usize) -> (Bern, Bern) {
    let (mut left, mut right) = ([0.0; CAPACITY], [0.0; CAPACITY]);
    // After round k, w[..=n − k] holds the k-th column of the triangle; the left half's coefficients
    // are its first entries, the right half's its last.
    let mut w = *b;
    for k in 0..=n {
        left[k] = w[0];
        right[n - k] = w[n - k];
        for i in 0..n - k {
            w[i] = 0.5 * (w[i] + w[i + 1]);
        }
    }
    (left, right)
}

/// Whether coefficients obtained by de Casteljau's algorithm prove their interval free of roots
/// without being computed afresh: all of one sign and none below 1e-6 of `fresh` (the size of the
/// last fresh interval's coefficients, beside which their rounding is some 1e-15), so no rounding
/// can have hidden a sign change.
fn surely_rootless(b: &[f64], fresh: f64) -> bool {
    let floor = 1e-6 * fresh;
    (b.iter().all(|&x| x > floor) || b.iter().all(|&x| x < -floor)) && floor > 0.0
}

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
        let mut job = Job {
            p: self,
            n,
            ratio,
            rel,
            roots,
            splits: 0,
        };
        let bern = self.bernstein(lo, hi, ratio);
        job.isolate(lo, hi, &bern, size(&bern[..=n]), 0);
        let mut roots = job.roots;
        if self.eval(hi) == 0.0 {
            roots.push(hi);
        }
        roots.sort_dedup();
        roots
    }
}

/// One isolation: the polynomial, its degree, the conversion table, where to stop, the roots so far.
struct Job<'a> {
    p: &'a Poly,
    n: usize,
    ratio: &'a [[f64; CAPACITY]; CAPACITY],
    rel: f64,
    roots: Roots,
    /// The splits so far (at most [`MAX_SPLITS`]).
    splits: usize,
}

impl Job<'_> {
    /// The roots in `[a, b]`, whose Bernstein coefficients are `bern`; `fresh` is the size of the
    /// coefficients of the last interval computed afresh, `depth` the number of splits so far.
    fn isolate(&mut self, a: f64, b: f64, bern: &Bern, fresh: f64, depth: usize) {
        let n = self.n;
        let inner = &bern[..=n];
        let v = variations(inner);
        if v == 0 {
            return;
        }
        // The signs just inside the ends: the first and last nonzero coefficients (an end that is
        // itself a root has a zero there).
        let fa = inner.iter().copied().find(|&x| x != 0.0).unwrap_or(0.0);
        let fb = inner
            .iter()
            .rev()
            .copied()
            .find(|&x| x != 0.0)
            .unwrap_or(0.0);
        if v == 1
            || b - a <= MIN_WIDTH * a.abs().max(b.abs())
            || depth >= MAX_DEPTH
            || self.splits >= MAX_SPLITS
        {
            if (fa < 0.0) != (fb < 0.0) {
                let ends = (inner[0], inner[n]);
                self.roots
                    .push(refine_from(self.p, (a, b), ends, fa, self.rel));
            }
            return;
        }
        self.splits += 1;
        let m = 0.5 * (a + b);
        // The halves' coefficients by de Casteljau's algorithm (exact in exact arithmetic, its
        // rounding a few units of the parent's largest coefficient), computed afresh instead where
        // they have become small beside those of the last fresh interval: near a root, or after many
        // splits of a wide range over which the polynomial spans many decades; but not a half that
        // they already prove rootless (all of one sign, well clear of zero).
        // Both halves take one value at the split point, the polynomial's own (Horner), as a fresh
        // half has it: a root within rounding of m then changes sign in exactly one half, whichever
        // way each half's coefficients were computed.
        let pm = self.p.eval(m);
        let (mut left, mut right) = split(bern, n);
        (left[n], right[0]) = (pm, pm);
        let (mut lf, mut rf) = (fresh, fresh);
        if size(&left[..=n]) < REFRESH * fresh && !surely_rootless(&left[..=n], fresh) {
            left = self.p.bernstein(a, m, self.ratio);
            lf = size(&left[..=n]);
            left[n] = pm;
        }
        if size(&right[..=n]) < REFRESH * fresh && !surely_rootless(&right[..=n], fresh) {
            right = self.p.bernstein(m, b, self.ratio);
            rf = size(&right[..=n]);
            right[0] = pm;
        }
        if pm == 0.0 {
            // A root exactly at the split point, which neither half counts.
            self.roots.push(m);
        }
        // Depth first, the left half first, so the roots come ascending.
        self.isolate(a, m, &left, lf, depth + 1);
        self.isolate(m, b, &right, rf, depth + 1);
    }
}

/// The root in `[a, b]` (one sign change; `fa` has the sign just inside `a`), from the
/// secant point of the end values (inside the bracket), by safeguarded Newton.
fn refine_from(p: &Poly, (a, b): (f64, f64), (pa, pb): (f64, f64), fa: f64, rel: f64) -> f64 {
    // The end coefficients are the polynomial's values there, as Horner gives them (the Taylor
    // shift's constant term, or the split point's value), so they need no evaluation.
    debug_assert!(pa.to_bits() == p.eval(a).to_bits() && pb.to_bits() == p.eval(b).to_bits());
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
    fn a_root_within_rounding_of_a_split_point_is_kept() {
        // A root at 0.5 + 1.2e-15, where [0, 1] is first split: a half computed by de Casteljau and
        // a half computed afresh once disagreed on the sign at 0.5 and both lost it.
        let p = Poly::new(&[
            -0.0023579384766977095,
            0.0178515178699181,
            -0.04362954210691427,
            0.034716520547737814,
        ]);
        assert_eq!(p.real_roots(0.0, 1.0).len(), 3);
        assert_eq!(p.real_roots_isolated(0.0, 1.0).len(), 3);
    }

    #[test]
    fn close_roots_near_zero_are_separated_on_a_wide_range() {
        // Double roots at speeds of 1e-8 m/s on a range of 1e4 m/s: u = 1.4e-16 and 1.9e-16 in [0, 1e8].
        let p = from_roots(&[1.4e-16, 1.9e-16, 50.0]);
        let r = p.real_roots_isolated(0.0, 1e8);
        assert_eq!(r.len(), 3, "{:?}", &r[..]);
        assert!((r[0] - 1.4e-16).abs() <= 1e-28 && (r[1] - 1.9e-16).abs() <= 1e-28);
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
