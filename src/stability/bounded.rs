//! The bounded-growth set, exactly: the speeds where every eigenvalue in the right half plane has
//! |λ| ≤ r (the seed's rideability semicircle, r = 4 1/s by default; the README's "What `whipple
//! analyze` prints").
//!
//! The set can change only where an eigenvalue crosses the imaginary axis (a0 = 0: a real root
//! through 0; Δ3 = 0: a pair), or crosses the circle |λ| = r in the right half plane: a real root at
//! s = r, a root of p(r, v) (a quartic in v), or a pair at s = r e^{±iθ}, a root of one polynomial
//! in u = v² of degree ≤ 6: with bₖ = aₖ rᵏ and D = b4 − b0,
//! F = (b4 + b0)((b3 − b1)² − 2D²) − (b3² − b1²) D + 2 b2 D² (the resultant in cos θ of the real and
//! imaginary parts of p(r e^{iθ}) = 0, divided by sin θ). Every such speed is found by closed forms
//! and root isolation; the pieces between them are classified at their midpoints.

use serde::Serialize;

use super::EndKind;
use super::double_roots::u_range;
use crate::charpoly::CharPoly;
use crate::poly::{C64, Poly, quadratic_roots, quartic_roots_unpolished};

/// One interval of speeds with bounded growth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoundedInterval {
    /// Lower end (m/s).
    pub from: f64,
    /// Upper end (m/s).
    pub to: f64,
    /// What bounds the interval below.
    pub from_kind: EndKind,
    /// What bounds the interval above.
    pub to_kind: EndKind,
}

// What vanishes at a knot.
const WEAVE: u8 = 1;
const CAPSIZE: u8 = 2;
const RADIUS_REAL: u8 = 4;
const RADIUS_PAIR: u8 = 8;

/// The most knots: 2 ends, 4 roots of a0, 5 of Δ3, 4 of p(r, v), 12 of F.
const MAX_KNOTS: usize = 28;

struct Knots {
    v: [f64; MAX_KNOTS],
    mask: [u8; MAX_KNOTS],
    n: usize,
    lo: f64,
    hi: f64,
}

impl Knots {
    fn push(&mut self, v: f64, mask: u8) {
        if !(v.is_finite() && v >= self.lo && v <= self.hi) {
            return;
        }
        if let Some(i) = self.v[..self.n].iter().position(|&x| x == v) {
            self.mask[i] |= mask;
        } else if self.n < MAX_KNOTS {
            self.v[self.n] = v;
            self.mask[self.n] = mask;
            self.n += 1;
        }
    }

    fn push_u(&mut self, u: f64, mask: u8) {
        if u >= 0.0 && u.is_finite() {
            let r = u.sqrt();
            self.push(r, mask);
            self.push(-r, mask);
        }
    }
}

/// Whether the growth is bounded for these eigenvalues: every one with Re > 0 has |λ| ≤ radius.
pub(super) fn bounded_at(e: &[C64; 4], radius: f64) -> bool {
    e.iter().all(|z| z.re <= 0.0 || z.norm() <= radius)
}

/// What the coefficients alone decide, without the roots: not bounded where a real root lies beyond
/// `radius` (p(radius) has the sign opposite to p(+∞)), bounded where every root is in the open left
/// half plane (Liénard–Chipart: every coefficient of one sign and a3 a2 a1 − a4 a1² − a0 a3² > 0),
/// `None` otherwise. Between knots neither test is near its boundary.
fn decided(a: &[f64; 5], radius: f64) -> Option<bool> {
    let sign = if a[4] < 0.0 { -1.0 } else { 1.0 };
    let b = a.map(|x| sign * x);
    let at_radius = (((b[4] * radius + b[3]) * radius + b[2]) * radius + b[1]) * radius + b[0];
    if at_radius < 0.0 {
        return Some(false);
    }
    let hurwitz = b[3] * b[2] * b[1] - b[4] * b[1] * b[1] - b[0] * b[3] * b[3];
    (b.iter().all(|&x| x > 0.0) && hurwitz > 0.0).then_some(true)
}

/// The label of a bounded-interval end from what vanishes there.
fn kind(mask: u8) -> EndKind {
    if mask & WEAVE != 0 {
        EndKind::Weave
    } else if mask & CAPSIZE != 0 {
        EndKind::Capsize
    } else if mask & RADIUS_REAL != 0 {
        EndKind::RadiusReal
    } else if mask & RADIUS_PAIR != 0 {
        EndKind::RadiusPair
    } else {
        EndKind::Range
    }
}

/// Calls `visit` with each bounded-growth interval in `[lo, hi]` (m/s), ascending. Allocates nothing.
pub(super) fn for_each_bounded(
    cp: &CharPoly,
    lo: f64,
    hi: f64,
    radius: f64,
    mut visit: impl FnMut(BoundedInterval),
) {
    if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) || !cp.a4.is_finite() || cp.a4 == 0.0 {
        return;
    }
    let mut k = Knots {
        v: [0.0; MAX_KNOTS],
        mask: [0; MAX_KNOTS],
        n: 0,
        lo,
        hi,
    };
    k.push(lo, 0);
    k.push(hi, 0);
    // Crossings of the imaginary axis.
    let [e0, e2, e4] = cp.a0;
    let (n, r) = quadratic_roots(e4, e2, e0);
    for &u in &r[..n] {
        k.push_u(u, CAPSIZE);
    }
    let [h0, h1, h2] = cp.delta3;
    let (n, r) = quadratic_roots(h2, h1, h0);
    for &u in &r[..n] {
        k.push_u(u, WEAVE);
    }
    k.push(0.0, WEAVE);
    // A real root at s = radius: p(radius, v) = 0, a polynomial in v.
    let [c0, c2] = cp.a2;
    let [d0, d2] = cp.a1;
    let (a4, a) = (cp.a4, cp.a3);
    let rr = radius;
    let (r2, r3, r4) = (rr * rr, rr * rr * rr, rr * rr * rr * rr);
    let at_radius = Poly::new(&[
        e0 + c0 * r2 + a4 * r4,
        d0 * rr + a * r3,
        e2 + c2 * r2,
        d2 * rr,
        e4,
    ]);
    for v in at_radius.real_roots_isolated(lo, hi) {
        k.push(v, RADIUS_REAL);
    }
    // A pair on the circle: F(u) = 0.
    let u = Poly::new(&[0.0, 1.0]);
    let b4 = Poly::constant(a4 * r4);
    let b0 = Poly::new(&[e0, e2, e4]);
    let b2 = Poly::new(&[c0 * r2, c2 * r2]);
    let w = Poly::new(&[a * r3 - d0 * rr, -d2 * rr]); // (b3 − b1) = v w
    let b1h = Poly::new(&[d0 * rr, d2 * rr]); // b1 = v b1h
    let dd = b4.sub(&b0);
    let dd2 = dd.mul(&dd);
    let f = b4
        .add(&b0)
        .mul(&u.mul(&w.mul(&w)).sub(&dd2.scale(2.0)))
        .sub(
            &u.mul(&Poly::constant(a * a * r4 * r2).sub(&b1h.mul(&b1h)))
                .mul(&dd),
        )
        .add(&b2.mul(&dd2).scale(2.0));
    let (ulo, uhi) = u_range(lo, hi);
    for root in f.real_roots_isolated(ulo, uhi) {
        k.push_u(root, RADIUS_PAIR);
    }
    // Sort, then classify the pieces.
    let n = k.n;
    if n < 2 {
        return; // lo or hi not finite
    }
    for i in 1..n {
        let mut j = i;
        while j > 0 && k.v[j - 1] > k.v[j] {
            k.v.swap(j - 1, j);
            k.mask.swap(j - 1, j);
            j -= 1;
        }
    }
    let mut open: Option<(f64, EndKind)> = None;
    for j in 0..n - 1 {
        let mid = 0.5 * (k.v[j] + k.v[j + 1]);
        let a = cp.coefficients(mid);
        let ok =
            decided(&a, radius).unwrap_or_else(|| bounded_at(&quartic_roots_unpolished(a), radius));
        match (open, ok) {
            (None, true) => {
                let from_kind = if j == 0 {
                    EndKind::Range
                } else {
                    kind(k.mask[j])
                };
                open = Some((k.v[j], from_kind));
            }
            (Some((from, from_kind)), false) => {
                visit(BoundedInterval {
                    from,
                    to: k.v[j],
                    from_kind,
                    to_kind: kind(k.mask[j]),
                });
                open = None;
            }
            _ => {}
        }
    }
    if let Some((from, from_kind)) = open {
        visit(BoundedInterval {
            from,
            to: k.v[n - 1],
            from_kind,
            to_kind: EndKind::Range,
        });
    }
}

/// The bounded-growth intervals in `[lo, hi]` (m/s), ascending, each end labelled.
pub fn bounded_intervals(cp: &CharPoly, lo: f64, hi: f64, radius: f64) -> Vec<BoundedInterval> {
    let mut out = Vec::new();
    for_each_bounded(cp, lo, hi, radius, |i| out.push(i));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::poly::quartic_roots;

    /// The coefficients (ascending) of `lead · ∏ (s − rₖ)`.
    fn from_roots(lead: f64, r: [C64; 4]) -> [f64; 5] {
        let mut c = [
            C64::new(lead, 0.0),
            C64::new(0.0, 0.0),
            C64::new(0.0, 0.0),
            C64::new(0.0, 0.0),
            C64::new(0.0, 0.0),
        ];
        // c holds descending coefficients while multiplying.
        for (n, z) in r.iter().enumerate() {
            for k in (1..=n + 1).rev() {
                c[k] -= *z * c[k - 1];
            }
        }
        [c[4].re, c[3].re, c[2].re, c[1].re, c[0].re]
    }

    /// A fixed xorshift sequence, uniform in [0, 1).
    fn unit(s: &mut u64) -> f64 {
        *s ^= *s << 13;
        *s ^= *s >> 7;
        *s ^= *s << 17;
        (*s >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn what_the_coefficients_decide_is_what_the_roots_say() {
        let mut s = 0x2545_f491_4f6c_dd1du64;
        let (mut decided_true, mut decided_false) = (0, 0);
        for case in 0..20_000 {
            let radius = 0.5 + 8.0 * unit(&mut s);
            let mut x = || 40.0 * unit(&mut s) - 20.0;
            let roots = match case % 3 {
                0 => {
                    let (a, b, c, d) = (x(), x().abs(), x(), x().abs());
                    [
                        C64::new(a, b),
                        C64::new(a, -b),
                        C64::new(c, d),
                        C64::new(c, -d),
                    ]
                }
                1 => {
                    let (a, b) = (x(), x().abs());
                    [
                        C64::new(a, b),
                        C64::new(a, -b),
                        C64::new(x(), 0.0),
                        C64::new(x(), 0.0),
                    ]
                }
                _ => {
                    let r = [x(), x(), x(), x()];
                    r.map(|r| C64::new(r, 0.0))
                }
            };
            let sign = if unit(&mut s) < 0.5 { -1.0 } else { 1.0 };
            let lead = sign * (0.01 + 100.0 * unit(&mut s));
            let a = from_roots(lead, roots);
            let exact = bounded_at(&roots, radius);
            // Away from the boundaries only (a root within 1e-6 of the axis or the circle).
            let near = roots
                .iter()
                .any(|z| z.re.abs() < 1e-6 || (z.re > 0.0 && (z.norm() - radius).abs() < 1e-6));
            if near {
                continue;
            }
            assert_eq!(
                bounded_at(&quartic_roots(a), radius),
                exact,
                "roots {roots:?}"
            );
            if let Some(b) = decided(&a, radius) {
                assert_eq!(b, exact, "roots {roots:?}, radius {radius}");
                if b {
                    decided_true += 1
                } else {
                    decided_false += 1
                }
            }
        }
        // Both shortcuts are taken, often.
        assert!(
            decided_true > 1000 && decided_false > 1000,
            "{decided_true} {decided_false}"
        );
    }
}
