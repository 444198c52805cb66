//! Double-root (bifurcation) speeds: the sign changes of the quartic's discriminant in u = v², each
//! polished by Newton's method on p(s, v) = ∂p/∂s(s, v) = 0.

use serde::Serialize;

use crate::charpoly::CharPoly;
use crate::poly::{Poly, quartic_roots_unpolished};

/// A speed at which two real eigenvalues meet (and become a complex pair, or back).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DoubleRoot {
    /// Speed v (m/s).
    pub speed: f64,
    /// The double (real) eigenvalue there (1/s).
    pub eigenvalue: f64,
}

/// The most double roots: the discriminant has degree ≤ 6 in u = v², so ≤ 12 speeds.
const MAX_DOUBLE_ROOTS: usize = 12;

/// The double roots of one design, ascending, in a fixed array (nothing allocates).
#[derive(Debug, Clone, Copy)]
pub struct DoubleRoots {
    v: [DoubleRoot; MAX_DOUBLE_ROOTS],
    n: usize,
}

impl DoubleRoots {
    fn push(&mut self, d: DoubleRoot) {
        if self.n < MAX_DOUBLE_ROOTS {
            self.v[self.n] = d;
            self.n += 1;
        }
    }
}

impl std::ops::Deref for DoubleRoots {
    type Target = [DoubleRoot];
    fn deref(&self) -> &[DoubleRoot] {
        &self.v[..self.n]
    }
}

/// The double-root (bifurcation) speeds in `[lo, hi]` (m/s), ascending, with their double eigenvalue.
///
/// They are the sign changes of the discriminant of the quartic (a polynomial in v², degree ≤ 6,
/// its roots isolated on Bernstein coefficients), each polished by Newton's method on the pair of
/// equations p(s, v) = ∂p/∂s(s, v) = 0.
pub fn double_roots(cp: &CharPoly, lo: f64, hi: f64) -> DoubleRoots {
    let mut out = DoubleRoots {
        v: [DoubleRoot {
            speed: 0.0,
            eigenvalue: 0.0,
        }; MAX_DOUBLE_ROOTS],
        n: 0,
    };
    if lo.is_nan() || hi.is_nan() || lo > hi {
        return out;
    }
    let disc = cp.discriminant_in_u();
    let (ulo, uhi) = u_range(lo, hi);
    // To 1e-10 relative: each root is the start of the polish next.
    for u in disc.real_roots_isolated_to(ulo, uhi, 1e-10) {
        let r = u.max(0.0).sqrt();
        for v0 in [r, -r] {
            if v0 < lo || v0 > hi {
                continue;
            }
            if let Some(d) = polish_double_root(cp, v0)
                && d.speed >= lo
                && d.speed <= hi
                && !out.iter().any(|o: &DoubleRoot| o.speed == d.speed)
            {
                out.push(d);
            }
            if r == 0.0 {
                break;
            }
        }
    }
    out.v[..out.n].sort_by(|a, b| a.speed.total_cmp(&b.speed));
    out
}

/// Newton's method on p(s, v) = ∂p/∂s(s, v) = 0 from speed `v0`, starting at the mean of the two
/// closest real (or nearly real) eigenvalues there.
fn polish_double_root(cp: &CharPoly, v0: f64) -> Option<DoubleRoot> {
    // Only the start of the polish: the closed form without its own polish.
    let e = quartic_roots_unpolished(cp.coefficients(v0));
    let mut best: Option<(f64, f64)> = None;
    for i in 0..4 {
        for j in i + 1..4 {
            let (x, y) = (e[i], e[j]);
            // Candidate pairs: two real roots, or a conjugate pair.
            let ok =
                (x.im == 0.0 && y.im == 0.0) || (x - y.conj()).norm() <= 1e-9 * (1.0 + x.norm());
            if ok {
                let d = (x - y).norm();
                if best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, 0.5 * (x.re + y.re)));
                }
            }
        }
    }
    let (_, mut s) = best?;
    let mut v = v0;
    let polys = cp.coefficient_polys();
    let dpolys: [Poly; 5] = std::array::from_fn(|k| polys[k].derivative());
    // Until the step reaches rounding, or stops shrinking once small (the noise floor of p and ∂p/∂s
    // near a double root, about 1e-11 relative in v: below it the iterates only wander).
    let mut last = f64::INFINITY;
    for _ in 0..50 {
        let a: [f64; 5] = std::array::from_fn(|k| polys[k].eval(v));
        let da: [f64; 5] = std::array::from_fn(|k| dpolys[k].eval(v));
        let p = (((a[4] * s + a[3]) * s + a[2]) * s + a[1]) * s + a[0];
        let ps = ((4.0 * a[4] * s + 3.0 * a[3]) * s + 2.0 * a[2]) * s + a[1];
        let pss = (12.0 * a[4] * s + 6.0 * a[3]) * s + 2.0 * a[2];
        let pv = (((da[4] * s + da[3]) * s + da[2]) * s + da[1]) * s + da[0];
        let psv = (3.0 * da[3] * s + 2.0 * da[2]) * s + da[1];
        // [[ps, pv], [pss, psv]] [ds, dv] = -[p, ps]
        let det = ps * psv - pv * pss;
        if det == 0.0 || !det.is_finite() {
            break;
        }
        let ds = (-p * psv + pv * ps) / det;
        let dv = (-ps * ps + pss * p) / det;
        let step = (ds / (1.0 + s.abs()))
            .abs()
            .max((dv / (1.0 + v.abs())).abs());
        if step >= last && step <= 1e-8 {
            break;
        }
        s += ds;
        v += dv;
        last = step;
        if step <= 4.0 * f64::EPSILON {
            break;
        }
    }
    // Accept only a solution. At a genuine double root the system is regular and Newton converges to
    // rounding level; a sign change of the discriminant that is rounding noise (three eigenvalues close
    // together, a complex pair passing a real one, where the discriminant nearly touches zero) leaves
    // Newton stalled far from p = ∂p/∂s = 0, and is no double root.
    let ([p, ps], [size, dsize]) = cp.eval_with_size(s, v);
    let solved = p.abs() <= 1e4 * f64::EPSILON * size && ps.abs() <= 1e4 * f64::EPSILON * dsize;
    (solved && v.is_finite() && s.is_finite() && (v - v0).abs() < 1e-3 * (1.0 + v0.abs()))
        .then_some(DoubleRoot {
            speed: v,
            eigenvalue: s,
        })
}

/// The interval of u = v² for v in [lo, hi].
pub(super) fn u_range(lo: f64, hi: f64) -> (f64, f64) {
    if lo <= 0.0 && hi >= 0.0 {
        (0.0, lo.abs().max(hi.abs()).powi(2))
    } else {
        let (a, b) = (lo.abs(), hi.abs());
        (a.min(b).powi(2), a.max(b).powi(2))
    }
}
