//! `max_stability`, exactly: the minimum over a speed range of the largest real part of the
//! eigenvalues, from a complete list of candidate speeds (the README's "What `whipple analyze`
//! prints").
//!
//! f(v) = max Re λᵢ(v) is continuous and piecewise analytic, so its minimum over [lo, hi] is reached at
//! a range end, or where f is not differentiable, or where it is smooth and stationary:
//!
//! - **range ends** `lo`, `hi` (and v = 0, where the eigenvalues change from λ to −λ̄ as v → −v);
//! - **double roots**: where two real eigenvalues meet (the branches are not analytic there);
//! - **kinks**, where two eigenvalues that are not conjugates have equal real parts: a real eigenvalue
//!   equal to the real part of a pair (2λₖ − λᵢ − λⱼ = 0: in the depressed quartic
//!   t⁴ + p t² + q t + r, a six-term condition of degree 6 in u = v²), or two pairs
//!   with equal real parts (then both equal the mean of the roots and q = 0, in closed form);
//! - **smooth minima of a real eigenvalue**: dλ/dv = 0, i.e. ∂p/∂v = 0 at a root, the resultant of
//!   the depressed quartic and a cubic K(t), of degree 6 in u;
//! - **smooth minima of a pair's real part**: with y = (λ₁ + λ₂)(λ₃ + λ₄), a root of the resolvent
//!   cubic, λ₁ + λ₂ or λ₃ + λ₄ is stationary in v exactly when y′² − β² v y′ + β² y = 0
//!   (β = a3 / (a4 v), ′ = d/dv), a condition of degree 15 in u.
//!
//! Each condition is a polynomial whose real roots are isolated (Descartes' rule on Bernstein
//! coefficients, no sampling); each is a necessary condition, so extra roots only cost an
//! evaluation. The range ends, double roots and kinks cut the range into pieces on each of which one
//! branch is the largest; the two stationarity conditions are built and isolated only on the pieces
//! where a branch of their kind (real, or a pair) is the largest, found by one unpolished solve at
//! each piece's midpoint. Kinks and real stationary points are polished by Newton's method on their two
//! equations in (σ, v); the candidates are ranked by an unpolished eigenvalue solve and the best few
//! re-evaluated polished. Where two pairs nearly collide the pair condition's roots cluster and lose
//! accuracy; f then falls at one candidate and rises at the next, and the minimum between them is
//! found by golden-section search in that bracket (the property test's 30 000 random designs found
//! one such design; it is pinned in `tests/it/margins.rs`).

use serde::Serialize;

use super::DoubleRoot;
use super::conditions::Depressed;
use super::double_roots::u_range;
use crate::charpoly::CharPoly;
use crate::poly::{C64, Poly, quartic_roots_unpolished};

/// Where `max_stability` is reached: which kind of candidate speed won.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ExtremeKind {
    /// An end of the speed range (or v = 0).
    Range,
    /// A double-root speed.
    DoubleRoot,
    /// Two eigenvalues that are not conjugates have equal real parts (a corner of f).
    Kink,
    /// A smooth minimum of one eigenvalue's real part.
    Smooth,
}

impl ExtremeKind {
    /// The label as written in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            ExtremeKind::Range => "range",
            ExtremeKind::DoubleRoot => "double_root",
            ExtremeKind::Kink => "kink",
            ExtremeKind::Smooth => "smooth",
        }
    }
}

/// The minimum of the largest real part over a speed range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extreme {
    /// min over [lo, hi] of max Re λ (1/s).
    pub value: f64,
    /// Where it is reached (m/s).
    pub speed: f64,
    /// Which kind of candidate it is.
    pub kind: ExtremeKind,
}

/// The most candidate speeds: 3 ends, 12 double roots, 12 + 3 kinks, 12 + 30 stationary points.
const MAX_CANDIDATES: usize = 80;

struct Candidates {
    v: [f64; MAX_CANDIDATES],
    kind: [ExtremeKind; MAX_CANDIDATES],
    n: usize,
    lo: f64,
    hi: f64,
}

impl Candidates {
    fn push(&mut self, v: f64, kind: ExtremeKind) {
        let known = (0..self.n).any(|i| self.v[i] == v && self.kind[i] == kind);
        if v.is_finite() && v >= self.lo && v <= self.hi && self.n < MAX_CANDIDATES && !known {
            self.v[self.n] = v;
            self.kind[self.n] = kind;
            self.n += 1;
        }
    }

    /// Pushes ±√u for each root u of `poly` (a polynomial in u = v²) in `[ulo, uhi]` whose speed
    /// passes `keep`, each through `polish` (which may move it or keep it).
    fn push_roots_in_u(
        &mut self,
        poly: &Poly,
        (ulo, uhi): (f64, f64),
        kind: ExtremeKind,
        keep: impl Fn(f64) -> bool,
        mut polish: impl FnMut(f64) -> f64,
    ) {
        // To 1e-10 relative: kinks and real stationary points are polished on their own equations
        // next, and at a smooth minimum of a pair an error δ in v changes the value by O(δ²).
        for u in poly.real_roots_isolated_to(ulo, uhi, 1e-10) {
            let r = u.max(0.0).sqrt();
            for v in [r, -r] {
                if v >= self.lo && v <= self.hi && keep(v) {
                    self.push(polish(v), kind);
                }
                if r == 0.0 {
                    break;
                }
            }
        }
    }
}

/// The unpolished eigenvalues at the speeds where a polish solved and then kept its start (a
/// candidate off the largest real part, or a Newton's method that did not converge), so that the
/// candidate's rough value reuses them instead of solving again at the same speed.
struct Kept {
    v: [f64; KEPT],
    e: [[C64; 4]; KEPT],
    n: usize,
}

/// The most solves [`Kept`] holds (past them, candidates solve again).
const KEPT: usize = 8;

impl Kept {
    fn new() -> Kept {
        Kept {
            v: [0.0; KEPT],
            e: [[C64::new(0.0, 0.0); 4]; KEPT],
            n: 0,
        }
    }

    fn keep(&mut self, v: f64, e: [C64; 4]) -> f64 {
        if self.n < KEPT {
            (self.v[self.n], self.e[self.n]) = (v, e);
            self.n += 1;
        }
        v
    }

    /// The unpolished eigenvalues at `v`: those kept there, or solved.
    fn at(&self, cp: &CharPoly, v: f64) -> [C64; 4] {
        match (0..self.n).find(|&i| self.v[i].to_bits() == v.to_bits()) {
            Some(i) => self.e[i],
            None => quartic_roots_unpolished(cp.coefficients(v)),
        }
    }
}

const REAL: u8 = 1;
const PAIR: u8 = 2;

/// The pieces of the speed range between consecutive structural candidates (range ends, v = 0,
/// double roots, kinks), each with which kind of branch is the largest on it.
struct Pieces {
    /// (from, to, kinds) of each piece, ascending.
    v: [(f64, f64, u8); MAX_PIECES],
    n: usize,
}

/// The most pieces: between 3 ends, 12 double roots and 14 kinks.
const MAX_PIECES: usize = 32;

impl Pieces {
    fn of(cp: &CharPoly, c: &Candidates) -> Pieces {
        let mut s = [0.0; MAX_PIECES + 1];
        let n = c.n.min(MAX_PIECES + 1);
        s[..n].copy_from_slice(&c.v[..n]);
        let s = &mut s[..n];
        s.sort_by(f64::total_cmp);
        let mut p = Pieces {
            v: [(0.0, 0.0, 0); MAX_PIECES],
            n: 0,
        };
        for w in s.windows(2) {
            let (a, b) = (w[0], w[1]);
            if b <= a {
                continue;
            }
            let e = quartic_roots_unpolished(cp.coefficients(0.5 * (a + b)));
            let top = e.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
            // Both kinds where the largest is near a fold: a pair nearly real, or a real root
            // beside another, close beside the size of the roots. There a double root can be lost to
            // the discriminant's rounding (two small roots beside a large one), so the branch's kind
            // may change inside the piece.
            let near = 1e-4 * e.iter().map(|z| z.norm()).fold(f64::MIN_POSITIVE, f64::max);
            let mut kinds = 0;
            for z in e.iter().filter(|z| z.re >= top - 1e-9 * (1.0 + top.abs())) {
                let nearly_real = z.im.abs() <= 1e-6 * (1.0 + z.re.abs()) || z.im.abs() <= near;
                if z.im == 0.0 || nearly_real {
                    kinds |= REAL;
                }
                let beside = e
                    .iter()
                    .filter(|w| w.im == 0.0 && !std::ptr::eq(*w, z))
                    .any(|w| (w.re - z.re).abs() <= near);
                if z.im != 0.0 || (z.im == 0.0 && beside) {
                    kinds |= PAIR;
                }
            }
            if !top.is_finite() {
                kinds = REAL | PAIR;
            }
            p.v[p.n] = (a, b, kinds);
            p.n += 1;
        }
        p
    }

    fn any(&self, kind: u8) -> bool {
        self.v[..self.n].iter().any(|p| p.2 & kind != 0)
    }

    /// Pushes ±√u for each root u of `poly` (in u = v²) that falls in a piece of this kind, through
    /// `polish`; the roots are isolated only on the pieces' u-intervals.
    fn push_roots(
        &self,
        c: &mut Candidates,
        poly: &Poly,
        kind: u8,
        mut polish: impl FnMut(f64) -> f64,
    ) {
        // The pieces' u-intervals, merged.
        let mut u = [(0.0, 0.0); MAX_PIECES];
        let mut nu = 0;
        for &(a, b, k) in &self.v[..self.n] {
            if k & kind != 0 {
                u[nu] = u_range(a, b);
                nu += 1;
            }
        }
        let u = &mut u[..nu];
        u.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut merged = [(0.0, 0.0); MAX_PIECES];
        let mut nm = 0;
        for &(a, b) in u.iter() {
            if nm > 0 && a <= merged[nm - 1].1 {
                merged[nm - 1].1 = merged[nm - 1].1.max(b);
            } else {
                merged[nm] = (a, b);
                nm += 1;
            }
        }
        let inside = |v: f64| {
            self.v[..self.n]
                .iter()
                .any(|&(a, b, k)| k & kind != 0 && v >= a && v <= b)
        };
        for &range in &merged[..nm] {
            c.push_roots_in_u(poly, range, ExtremeKind::Smooth, inside, &mut polish);
        }
    }
}

/// The largest real part at a double root (speed `v`, double eigenvalue `s`): the larger of `s` and
/// the real parts of the other two roots, from the quotient p(s')/(s' − s)². The eigenvalue solver
/// cannot do better than about √eps at a double root; the polished double root is exact.
fn top_at_double_root(cp: &CharPoly, v: f64, s: f64) -> f64 {
    let a = cp.coefficients(v);
    let q2 = a[4];
    let q1 = a[3] + 2.0 * s * a[4];
    let q0 = a[2] + 2.0 * s * q1 - s * s * a[4];
    let disc = q1 * q1 - 4.0 * q2 * q0;
    let other = if disc < 0.0 {
        -0.5 * q1 / q2
    } else {
        (-q1 + disc.sqrt().copysign(q2)) / (2.0 * q2)
    };
    s.max(other)
}

/// The minimum over `[lo, hi]` of the largest real part of the eigenvalues, and where it is reached,
/// given the double roots in the range.
pub fn max_stability(cp: &CharPoly, lo: f64, hi: f64, double_roots: &[DoubleRoot]) -> Extreme {
    let mut c = Candidates {
        v: [0.0; MAX_CANDIDATES],
        kind: [ExtremeKind::Range; MAX_CANDIDATES],
        n: 0,
        lo,
        hi,
    };
    c.push(lo, ExtremeKind::Range);
    c.push(hi, ExtremeKind::Range);
    c.push(0.0, ExtremeKind::Range);
    for d in double_roots {
        c.push(d.speed, ExtremeKind::DoubleRoot);
    }
    let mut kept = Kept::new();
    if cp.a4 > 0.0 && cp.a4.is_finite() {
        let d = Depressed::of(cp);
        // Two pairs with equal real parts: q = v q̂(u) = 0.
        let [q0, q1] = [d.qh.coeffs().first(), d.qh.coeffs().get(1)].map(|x| x.copied());
        if let (Some(q0), Some(q1)) = (q0, q1)
            && q1 != 0.0
        {
            let u = -q0 / q1;
            if u >= 0.0 {
                let v = polish_pairs_kink(cp, u.sqrt());
                c.push(v, ExtremeKind::Kink);
                c.push(-v, ExtremeKind::Kink);
            }
        }
        c.push_roots_in_u(
            &d.kink_poly(),
            u_range(lo, hi),
            ExtremeKind::Kink,
            |_| true,
            |v| polish_kink(cp, v, &mut kept),
        );
        // The structural candidates so far cut the range into pieces on each of which one branch is
        // the largest (its identity changes only at a kink or a double root); a smooth minimum of a
        // real eigenvalue is looked for only on the pieces where a real one is the largest, of a
        // pair only where a pair is.
        let pieces = Pieces::of(cp, &c);
        if pieces.any(REAL) {
            let poly = d.stationary_real_poly();
            pieces.push_roots(&mut c, &poly, REAL, |v| {
                polish_stationary_real(cp, v, &mut kept)
            });
        }
        if pieces.any(PAIR) {
            let poly = d.stationary_pair_poly();
            pieces.push_roots(&mut c, &poly, PAIR, |v| v);
        }
    }
    // The unpolished largest real part and its slopes at each candidate. At a double root the value
    // is in closed form from the polished double root (no solve); the slope is infinite on the real
    // side of a double root, so its one-sided slopes are taken just beside it, `beside[i]` away, and
    // only when the safety net below needs them (`None` for the other candidates).
    let mut rough = [(0.0, 0.0, 0.0); MAX_CANDIDATES];
    let mut beside = [None; MAX_CANDIDATES];
    for (((r, b), &v), &kind) in rough
        .iter_mut()
        .zip(beside.iter_mut())
        .zip(&c.v[..c.n])
        .zip(&c.kind[..c.n])
    {
        let double = double_roots.iter().find(|d| d.speed == v);
        match (kind, double) {
            (ExtremeKind::DoubleRoot, Some(dr)) => {
                *b = Some((1e-7 * (1.0 + v.abs())).min(1e-6 * (hi - lo)));
                *r = (top_at_double_root(cp, v, dr.eigenvalue), f64::NAN, f64::NAN);
            }
            _ => *r = rough_top_of(cp, v, kept.at(cp, v)),
        }
    }
    let mut order: [usize; MAX_CANDIDATES] = std::array::from_fn(|i| i);
    order[..c.n].sort_by(|&i, &j| c.v[i].total_cmp(&c.v[j]));
    // A safety net for the roots of the condition polynomials, which lose accuracy where two pairs
    // nearly collide (an exceptional point nearby, the conditions' roots clustered): f decreasing at
    // one candidate and increasing at the next means a minimum between them that the list missed; it
    // is found by golden-section search in that bracket, to 1e-12 m/s.
    let mut repaired = [(0.0, 0.0); 8];
    let mut nrep = 0;
    // Slopes within rounding of zero (at a stationary candidate) count as zero.
    let flat = |x: f64, s: f64| s.abs() <= 1e-9 * (1.0 + x.abs());
    for w in order[..c.n].windows(2) {
        let (i, j) = (w[0], w[1]);
        // A double root's slope is solved for (once) only if the other test passes.
        let mut slope = |k: usize, right: bool| {
            let r = &mut rough[k];
            match (beside[k], right) {
                (Some(d), true) if r.2.is_nan() => r.2 = rough_top(cp, c.v[k] + d).2,
                (Some(d), false) if r.1.is_nan() => r.1 = rough_top(cp, c.v[k] - d).1,
                _ => {}
            }
            (if right { r.2 } else { r.1 }, r.0)
        };
        // f falls just after candidate i (`true`), or rises just before candidate j (`false`).
        let mut test = |right: bool| {
            let (s, x) = slope(if right { i } else { j }, right);
            if right {
                s < 0.0 && !flat(x, s)
            } else {
                s > 0.0 && !flat(x, s)
            }
        };
        let first = beside[i].is_none();
        let both = test(first) && test(!first);
        if both && c.v[j] > c.v[i] && nrep < repaired.len() {
            repaired[nrep] = golden_min(cp, c.v[i], c.v[j]);
            nrep += 1;
        }
    }
    let best_rough = rough[..c.n]
        .iter()
        .map(|r| r.0)
        .chain(repaired[..nrep].iter().map(|r| r.0))
        .filter(|x| !x.is_nan())
        .fold(f64::INFINITY, f64::min);
    // Rank by the unpolished value, then settle the near-ties polished. The closed form loses
    // digits exactly where candidates sit (two pairs with equal real parts make its resolvent
    // degenerate), so the band is wide.
    let tol = 1e-5 * (1.0 + best_rough.abs());
    let mut best = Extreme {
        value: f64::INFINITY,
        speed: lo,
        kind: ExtremeKind::Range,
    };
    let mut consider = |x: f64, v: f64, kind: ExtremeKind| {
        if x < best.value || (x == best.value && v < best.speed) {
            best = Extreme {
                value: x,
                speed: v,
                kind,
            };
        }
    };
    for (i, r) in rough[..c.n].iter().enumerate() {
        if r.0.is_nan() || r.0 > best_rough + tol {
            continue;
        }
        // At a double root the rough value is already the closed form from the polished root.
        let x = if beside[i].is_some() {
            r.0
        } else {
            largest_real_part(cp, c.v[i])
        };
        consider(x, c.v[i], c.kind[i]);
    }
    for &(x, v) in &repaired[..nrep] {
        consider(x, v, ExtremeKind::Smooth);
    }
    if best.kind == ExtremeKind::Smooth {
        best = polish_smooth(cp, best, lo, hi);
    }
    if !best.value.is_finite() {
        best.value = largest_real_part(cp, lo);
    }
    best
}

/// A smooth minimum from a root of a condition polynomial, refined by the secant method on the slope
/// of the largest real part (where the pair condition's roots cluster they can be off by more than
/// the O(δ²) the value tolerates); a step is kept only while the polished value goes down.
fn polish_smooth(cp: &CharPoly, mut best: Extreme, lo: f64, hi: f64) -> Extreme {
    let mut v0 = best.speed;
    let mut g0 = rough_top(cp, v0).2;
    let mut v1 = v0 + 1e-7 * (1.0 + v0.abs()) * if g0 > 0.0 { -1.0 } else { 1.0 };
    for _ in 0..8 {
        if !(lo..=hi).contains(&v1) {
            break;
        }
        let g1 = rough_top(cp, v1).2;
        let x = largest_real_part(cp, v1);
        if x < best.value {
            best.value = x;
            best.speed = v1;
        }
        if g1 == g0 || !g1.is_finite() {
            break;
        }
        let next = v1 - g1 * (v1 - v0) / (g1 - g0);
        if (next - v1).abs() <= 1e-14 * (1.0 + v1.abs())
            || (next - best.speed).abs() > 1e-3 * (1.0 + v1.abs())
        {
            break;
        }
        (v0, g0, v1) = (v1, g1, next);
    }
    best
}

/// The unpolished largest real part at `v` and its one-sided slopes there, (f, f′(v−), f′(v+)), with
/// d Re λ / dv = Re(−(∂p/∂v)/(∂p/∂s)): where branches tie (a kink) the left slope is the smaller of
/// theirs and the right slope the larger.
fn rough_top(cp: &CharPoly, v: f64) -> (f64, f64, f64) {
    rough_top_of(cp, v, quartic_roots_unpolished(cp.coefficients(v)))
}

/// [`rough_top`] from the unpolished eigenvalues `e` at `v`.
fn rough_top_of(cp: &CharPoly, v: f64, e: [C64; 4]) -> (f64, f64, f64) {
    let top = e.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    let [a, da, _] = coefficient_derivatives(cp, v);
    let (mut left, mut right) = (f64::INFINITY, f64::NEG_INFINITY);
    for z in e
        .iter()
        .filter(|z| z.im >= 0.0 && z.re >= top - 1e-8 * (1.0 + top.abs()))
    {
        let (mut ps, mut pv, mut zk) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0), C64::new(1.0, 0.0));
        for k in 0..5 {
            pv += zk * da[k];
            if k < 4 {
                ps += zk * (a[k + 1] * (k + 1) as f64);
            }
            zk *= z;
        }
        let slope = (-pv / ps).re;
        left = left.min(slope);
        right = right.max(slope);
    }
    (top, left, right)
}

/// The minimum of the polished largest real part in `[a, b]` by golden-section search, with where.
fn golden_min(cp: &CharPoly, mut a: f64, mut b: f64) -> (f64, f64) {
    let f = |v: f64| largest_real_part(cp, v);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    while b - a > 1e-12 * (1.0 + a.abs().max(b.abs())) {
        if f1 < f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = f(x2);
        }
    }
    if f1 < f2 { (f1, x1) } else { (f2, x2) }
}

/// Taylor coefficients at σ: `[p(σ), p′(σ), p″(σ)/2, …]` of the quartic with coefficients `a`.
fn shift(a: &[f64; 5], s: f64) -> [f64; 5] {
    let mut b = *a;
    for k in 0..4 {
        for i in (k..4).rev() {
            b[i] += s * b[i + 1];
        }
    }
    b
}

/// The coefficients a(v), a′(v) and a″(v) of the quartic in s.
fn coefficient_derivatives(cp: &CharPoly, v: f64) -> [[f64; 5]; 3] {
    let u = v * v;
    let [_, e2, e4] = cp.a0;
    let [d0, d2] = cp.a1;
    let c2 = cp.a2[1];
    [
        cp.coefficients(v),
        [
            v * (2.0 * e2 + 4.0 * e4 * u),
            d0 + 3.0 * d2 * u,
            2.0 * c2 * v,
            cp.a3,
            0.0,
        ],
        [2.0 * e2 + 12.0 * e4 * u, 6.0 * d2 * v, 2.0 * c2, 0.0, 0.0],
    ]
}

/// Newton's method on two equations in (σ, v) from (σ0, v0); the converged speed, or `v0` if it does
/// not converge near it. `eqs(σ, v)` gives the two values and their Jacobian rows.
fn newton2(mut s: f64, v0: f64, eqs: impl Fn(f64, f64) -> ([f64; 2], [[f64; 2]; 2])) -> f64 {
    let mut v = v0;
    for _ in 0..30 {
        let ([f, g], [[fs, fv], [gs, gv]]) = eqs(s, v);
        let det = fs * gv - fv * gs;
        if det == 0.0 || !det.is_finite() {
            return v0;
        }
        let ds = -(f * gv - fv * g) / det;
        let dv = -(fs * g - f * gs) / det;
        s += ds;
        v += dv;
        if !v.is_finite() || (v - v0).abs() > 1e-3 * (1.0 + v0.abs()) {
            return v0;
        }
        if dv.abs() <= 4.0 * f64::EPSILON * (1.0 + v.abs())
            && ds.abs() <= 4.0 * f64::EPSILON * (1.0 + s.abs())
        {
            break;
        }
    }
    v
}

/// A kink near `v0`: the speed where a real eigenvalue equals the real part of a pair, from
/// p(σ, v) = 0 and G = b1 b4 − b2 b3 = 0 (b the Taylor coefficients at σ: the cubic p(s)/(s − σ)
/// has a pair on the line Re s = σ).
fn polish_kink(cp: &CharPoly, v0: f64, kept: &mut Kept) -> f64 {
    let e = quartic_roots_unpolished(cp.coefficients(v0));
    let mut guess: Option<(f64, f64)> = None;
    for x in e.iter().filter(|z| z.im == 0.0) {
        for y in e.iter().filter(|z| z.im > 0.0) {
            let d = (x.re - y.re).abs();
            if guess.is_none_or(|(bd, _)| d < bd) {
                guess = Some((d, 0.5 * (x.re + y.re)));
            }
        }
    }
    let Some((_, s0)) = guess else {
        return kept.keep(v0, e);
    };
    let v = newton2(s0, v0, |s, v| {
        let [a, da, _] = coefficient_derivatives(cp, v);
        let b = shift(&a, s);
        let c = shift(&da, s);
        let g = b[1] * b[4] - b[2] * b[3];
        let gs = -2.0 * b[2] * b[4] - 3.0 * b[3] * b[3];
        let gv = c[1] * b[4] - c[2] * b[3] - b[2] * c[3];
        ([b[0], g], [[b[1], c[0]], [gs, gv]])
    });
    if v == v0 { kept.keep(v0, e) } else { v }
}

/// Two pairs with equal real parts near `v0`: there the cubic coefficient b1 of p(s + σ) vanishes at
/// the mean σ = −a3/(4 a4) of the roots; the closed form −q̂0/q̂1 loses digits to cancellation in its
/// coefficients, so b1 is evaluated from the quartic at each speed and its root refined by the
/// secant method.
fn polish_pairs_kink(cp: &CharPoly, v0: f64) -> f64 {
    let h = |v: f64| {
        let a = cp.coefficients(v);
        shift(&a, -a[3] / (4.0 * a[4]))[1]
    };
    let (mut x0, mut x1) = (v0, v0 * (1.0 + 1e-7) + 1e-12);
    let (mut h0, mut h1) = (h(x0), h(x1));
    for _ in 0..20 {
        if h1 == h0 || !h1.is_finite() {
            break;
        }
        let next = x1 - h1 * (x1 - x0) / (h1 - h0);
        if !next.is_finite() || (next - v0).abs() > 1e-3 * (1.0 + v0.abs()) {
            return v0;
        }
        (x0, h0) = (x1, h1);
        x1 = next;
        h1 = h(x1);
        if (x1 - x0).abs() <= 4.0 * f64::EPSILON * (1.0 + x1.abs()) {
            break;
        }
    }
    if h1.abs() <= h(v0).abs() { x1 } else { v0 }
}

/// A stationary real eigenvalue near `v0`: p(σ, v) = ∂p/∂v(σ, v) = 0.
fn polish_stationary_real(cp: &CharPoly, v0: f64, kept: &mut Kept) -> f64 {
    let [a, da, _] = coefficient_derivatives(cp, v0);
    let e = quartic_roots_unpolished(cp.coefficients(v0));
    let mut guess: Option<(f64, f64)> = None;
    for x in e.iter().filter(|z| z.im == 0.0) {
        let b = shift(&a, x.re);
        let c = shift(&da, x.re);
        let slope = (c[0] / b[1]).abs();
        if slope.is_finite() && guess.is_none_or(|(bs, _)| slope < bs) {
            guess = Some((slope, x.re));
        }
    }
    let Some((_, s0)) = guess else {
        return kept.keep(v0, e);
    };
    // A stationary eigenvalue clearly below the largest real part is no minimum of it (the largest is
    // another branch there, and f is not stationary): the candidate stays, for the bracket check,
    // but is not worth the polish.
    let top = e.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    if s0 < top - 1e-6 * (1.0 + top.abs()) {
        return kept.keep(v0, e);
    }
    let v = newton2(s0, v0, |s, v| {
        let [a, da, dda] = coefficient_derivatives(cp, v);
        let b = shift(&a, s);
        let c = shift(&da, s);
        let d = shift(&dda, s);
        ([b[0], c[0]], [[b[1], c[0]], [c[1], d[0]]])
    });
    if v == v0 { kept.keep(v0, e) } else { v }
}

/// The largest real part of the eigenvalues at `v` (1/s).
pub fn largest_real_part(cp: &CharPoly, v: f64) -> f64 {
    cp.eigenvalues(v)
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}
