//! The characteristic polynomial in v, exact stable speed intervals, weave and capsize speeds,
//! double-root speeds and stability margins (`DESIGN.md` §3).
//!
//! det(M0 s² + v C1 s + g K0 + v² K2) = a4 s⁴ + a3 s³ + a2 s² + a1 s + a0, with
//! a4 = det M0, a3 = A v, a2 = c0 + c2 v², a1 = v (d0 + d2 v²), a0 = e0 + e2 v² + e4 v⁴.
//! With a4 > 0 the bicycle is stable at v exactly when (Routh–Hurwitz) a3, a2, a1, a0 > 0 and
//! Δ3 = a3 a2 a1 − a4 a1² − a3² a0 > 0, where Δ3 = v² (h0 + h1 v² + h2 v⁴).
//! Every condition is therefore a polynomial of degree ≤ 2 in u = v² (times a power of v), whose roots
//! come in closed form: the stable set is found exactly, with no speed grid, as JBike6's `JBvcrit` did
//! with its interval calculus.

pub use crate::charpoly::CharPoly;
use crate::poly::{C64, Poly, quadratic_roots};
use serde::Serialize;

impl CharPoly {
    /// Which stability conditions fail (are ≤ 0) at speed `v`, as a [`Conditions`] mask.
    #[inline]
    fn failing(&self, v: f64) -> u8 {
        let u = v * v;
        let mut f = 0;
        if self.a3 * v <= 0.0 {
            f |= A3;
        }
        if self.a2[0] + u * self.a2[1] <= 0.0 {
            f |= A2;
        }
        if v * (self.a1[0] + u * self.a1[1]) <= 0.0 {
            f |= A1;
        }
        if self.a0[0] + u * (self.a0[1] + u * self.a0[2]) <= 0.0 {
            f |= A0;
        }
        if v == 0.0 || self.delta3[0] + u * (self.delta3[1] + u * self.delta3[2]) <= 0.0 {
            f |= D3;
        }
        f
    }

    /// Whether every eigenvalue has a negative real part at speed `v` (m/s).
    pub fn is_stable(&self, v: f64) -> bool {
        self.a4 > 0.0 && self.failing(v) == 0
    }
}

// Condition bits.
const A3: u8 = 1;
const A2: u8 = 2;
const A1: u8 = 4;
const A0: u8 = 8;
const D3: u8 = 16;

/// What bounds a stable interval at one of its ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EndKind {
    /// Δ3 changes sign: a complex pair (the weave) crosses the imaginary axis.
    Weave,
    /// a0 changes sign: a real eigenvalue (the capsize) crosses zero.
    Capsize,
    /// a1 changes sign.
    A1,
    /// a2 changes sign.
    A2,
    /// a3 changes sign (at v = 0).
    A3,
    /// The end of the requested speed range.
    Range,
}

impl EndKind {
    /// The label as written in tables and JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            EndKind::Weave => "weave",
            EndKind::Capsize => "capsize",
            EndKind::A1 => "a1",
            EndKind::A2 => "a2",
            EndKind::A3 => "a3",
            EndKind::Range => "range",
        }
    }

    /// The kind for a set of vanishing conditions, by priority Δ3, a0, a1, a2, a3.
    fn from_mask(mask: u8) -> Self {
        if mask & D3 != 0 {
            EndKind::Weave
        } else if mask & A0 != 0 {
            EndKind::Capsize
        } else if mask & A1 != 0 {
            EndKind::A1
        } else if mask & A2 != 0 {
            EndKind::A2
        } else if mask & A3 != 0 {
            EndKind::A3
        } else {
            EndKind::Range
        }
    }
}

/// One interval of speeds in which the bicycle is stable.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Interval {
    /// Lower end (m/s).
    pub from: f64,
    /// Upper end (m/s).
    pub to: f64,
    /// What bounds the interval below.
    pub from_kind: EndKind,
    /// What bounds the interval above.
    pub to_kind: EndKind,
}

/// Speeds at which some stability condition changes sign, with the conditions that vanish there.
struct Breakpoints {
    v: [f64; 16],
    mask: [u8; 16],
    n: usize,
}

impl Breakpoints {
    #[inline]
    fn push(&mut self, v: f64, mask: u8) {
        for i in 0..self.n {
            if self.v[i] == v {
                self.mask[i] |= mask;
                return;
            }
        }
        if self.n < 16 {
            self.v[self.n] = v;
            self.mask[self.n] = mask;
            self.n += 1;
        }
    }

    /// Adds ±√u for a root u of a condition in u = v², where it falls in `[lo, hi]`.
    #[inline]
    fn push_u(&mut self, u: f64, mask: u8, lo: f64, hi: f64) {
        if u < 0.0 || !u.is_finite() {
            return;
        }
        let r = u.sqrt();
        for v in [r, -r] {
            if v >= lo && v <= hi {
                self.push(v, mask);
            }
        }
    }

    /// Every speed in `[lo, hi]` where a stability condition vanishes, ascending.
    fn of(cp: &CharPoly, lo: f64, hi: f64) -> Self {
        let mut b = Breakpoints {
            v: [0.0; 16],
            mask: [0; 16],
            n: 0,
        };
        if lo <= 0.0 && hi >= 0.0 {
            b.push(0.0, A3 | A1 | D3);
        }
        let [c0, c2] = cp.a2;
        if c2 != 0.0 {
            b.push_u(-c0 / c2, A2, lo, hi);
        }
        let [d0, d2] = cp.a1;
        if d2 != 0.0 {
            b.push_u(-d0 / d2, A1, lo, hi);
        }
        let [e0, e2, e4] = cp.a0;
        let (n, r) = quadratic_roots(e4, e2, e0);
        for &u in &r[..n] {
            b.push_u(polish_quadratic(e4, e2, e0, u), A0, lo, hi);
        }
        let [h0, h1, h2] = cp.delta3;
        let (n, r) = quadratic_roots(h2, h1, h0);
        for &u in &r[..n] {
            b.push_u(polish_quadratic(h2, h1, h0, u), D3, lo, hi);
        }
        // Insertion sort: at most 13 entries.
        for i in 1..b.n {
            let mut j = i;
            while j > 0 && b.v[j - 1] > b.v[j] {
                b.v.swap(j - 1, j);
                b.mask.swap(j - 1, j);
                j -= 1;
            }
        }
        b
    }
}

/// One Newton step on a x² + b x + c from a root computed in closed form, kept if it lowers the residual.
#[inline]
fn polish_quadratic(a: f64, b: f64, c: f64, x: f64) -> f64 {
    let f = (a * x + b) * x + c;
    let df = 2.0 * a * x + b;
    if df == 0.0 || f == 0.0 {
        return x;
    }
    let nx = x - f / df;
    if ((a * nx + b) * nx + c).abs() < f.abs() {
        nx
    } else {
        x
    }
}

/// Calls `visit` with each stable speed interval within `[lo, hi]` (m/s), ascending, each end
/// labelled, until it returns `false`. Allocates nothing.
///
/// Ends are roots of the Routh–Hurwitz conditions, in closed form.
fn for_each_interval(cp: &CharPoly, lo: f64, hi: f64, mut visit: impl FnMut(Interval) -> bool) {
    if cp.a4 <= 0.0 || lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
        return;
    }
    let bp = Breakpoints::of(cp, lo, hi);
    // Knots: lo, the interior breakpoints, hi; with the vanishing conditions at each.
    let mut knots = [0.0f64; 18];
    let mut masks = [0u8; 18];
    let mut k = 0;
    knots[k] = lo;
    masks[k] = (0..bp.n)
        .filter(|&i| bp.v[i] == lo)
        .map(|i| bp.mask[i])
        .fold(0, |a, b| a | b);
    k += 1;
    for i in 0..bp.n {
        if bp.v[i] > lo && bp.v[i] < hi {
            knots[k] = bp.v[i];
            masks[k] = bp.mask[i];
            k += 1;
        }
    }
    knots[k] = hi;
    masks[k] = (0..bp.n)
        .filter(|&i| bp.v[i] == hi)
        .map(|i| bp.mask[i])
        .fold(0, |a, b| a | b);
    k += 1;
    // Classify each piece between knots by its midpoint.
    let mut open: Option<(f64, EndKind)> = None;
    let mut prev_fail = u8::MAX; // failing conditions of the previous piece
    for j in 0..k - 1 {
        let fail = cp.failing(0.5 * (knots[j] + knots[j + 1]));
        let stable = fail == 0;
        match (open, stable) {
            (None, true) => {
                let kind = if j == 0 && masks[0] == 0 {
                    EndKind::Range
                } else {
                    end_kind(masks[j], if j == 0 { u8::MAX } else { prev_fail })
                };
                open = Some((knots[j], kind));
            }
            (Some((from, from_kind)), false) => {
                let more = visit(Interval {
                    from,
                    to: knots[j],
                    from_kind,
                    to_kind: end_kind(masks[j], fail),
                });
                open = None;
                if !more {
                    return;
                }
            }
            _ => {}
        }
        prev_fail = fail;
    }
    if let Some((from, from_kind)) = open {
        let to_kind = if masks[k - 1] == 0 {
            EndKind::Range
        } else {
            end_kind(masks[k - 1], u8::MAX)
        };
        visit(Interval {
            from,
            to: hi,
            from_kind,
            to_kind,
        });
    }
}

/// The label of an interval end where conditions `vanishing` are zero and `failing_outside` fail on
/// the unstable side: the vanishing condition that fails outside, by priority.
#[inline]
fn end_kind(vanishing: u8, failing_outside: u8) -> EndKind {
    let both = vanishing & failing_outside;
    EndKind::from_mask(if both != 0 { both } else { vanishing })
}

/// The stable speed intervals within `[lo, hi]` (m/s), ascending, each end labelled by the condition
/// that changes sign there (or [`EndKind::Range`] where the interval is cut by the range).
pub fn stable_intervals(cp: &CharPoly, lo: f64, hi: f64) -> Vec<Interval> {
    let mut out = Vec::new();
    for_each_interval(cp, lo, hi, |i| {
        out.push(i);
        true
    });
    out
}

/// The most stable intervals a design can have: the conditions change sign at most 16 times, so there
/// are at most 17 pieces between the knots, of which at most 9 are stable and separated.
const MAX_INTERVALS: usize = 9;

/// What a sweep needs of the stable set in a speed range, without allocating: the first interval, the
/// number of intervals and their total length.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StableSummary {
    /// The first (lowest) stable interval, if any.
    pub first: Option<Interval>,
    /// The number of stable intervals.
    pub count: usize,
    /// The total length of the stable set (m/s); bit-identical to [`Margins::stable_width`].
    pub width: f64,
}

impl StableSummary {
    /// The weave and capsize speeds: the ends of the first interval where they are weave and capsize
    /// ends, as [`critical_speeds`] gives them.
    pub fn critical(&self) -> CriticalSpeeds {
        CriticalSpeeds::of_first(self.first.as_ref())
    }
}

/// The first stable interval, the number of intervals and the stable width within `[lo, hi]` (m/s):
/// the same intervals as [`stable_intervals`], found without allocating (the fast path of a sweep).
pub fn stable_summary(cp: &CharPoly, lo: f64, hi: f64) -> StableSummary {
    let mut buf = [Interval {
        from: 0.0,
        to: 0.0,
        from_kind: EndKind::Range,
        to_kind: EndKind::Range,
    }; MAX_INTERVALS];
    let mut count = 0;
    for_each_interval(cp, lo, hi, |i| {
        if count < MAX_INTERVALS {
            buf[count] = i;
        }
        count += 1;
        true
    });
    let stored = count.min(MAX_INTERVALS);
    // The same expression as in `margins`, so the width is bit-identical.
    let width = buf[..stored].iter().map(|i| i.to - i.from).sum();
    StableSummary {
        first: (count > 0).then_some(buf[0]),
        count,
        width,
    }
}

/// The weave and capsize speeds (m/s) in `[lo, hi]` (`DESIGN.md` §3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CriticalSpeeds {
    /// Lower end of the first stable interval, where it is a weave (Δ3) end.
    pub weave: Option<f64>,
    /// Upper end of the first stable interval, where it is a capsize (a0) end.
    pub capsize: Option<f64>,
}

/// The weave and capsize speeds in `[lo, hi]` (m/s): the ends of the first stable interval where they
/// are weave and capsize ends. This is the fast path of a sweep: closed-form roots, no eigenvalues.
pub fn critical_speeds(cp: &CharPoly, lo: f64, hi: f64) -> CriticalSpeeds {
    let mut first = None;
    for_each_interval(cp, lo, hi, |i| {
        first = Some(i);
        false
    });
    match &first {
        Some(i) => critical_of(i),
        None => CriticalSpeeds {
            weave: None,
            capsize: None,
        },
    }
}

impl CriticalSpeeds {
    /// The weave and capsize speeds given the first stable interval (none without one).
    pub fn of_first(first: Option<&Interval>) -> CriticalSpeeds {
        match first {
            Some(i) => critical_of(i),
            None => CriticalSpeeds {
                weave: None,
                capsize: None,
            },
        }
    }
}

fn critical_of(i: &Interval) -> CriticalSpeeds {
    CriticalSpeeds {
        weave: (i.from_kind == EndKind::Weave).then_some(i.from),
        capsize: (i.to_kind == EndKind::Capsize).then_some(i.to),
    }
}

/// A speed at which two real eigenvalues meet (and become a complex pair, or back).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DoubleRoot {
    /// Speed v (m/s).
    pub speed: f64,
    /// The double (real) eigenvalue there (1/s).
    pub eigenvalue: f64,
}

/// The double-root (bifurcation) speeds in `[lo, hi]` (m/s), ascending, with their double eigenvalue.
///
/// They are the sign changes of the discriminant of the quartic (a polynomial in v², degree ≤ 6),
/// each polished by Newton's method on the pair of equations p(s, v) = ∂p/∂s(s, v) = 0.
pub fn double_roots(cp: &CharPoly, lo: f64, hi: f64) -> Vec<DoubleRoot> {
    if lo.is_nan() || hi.is_nan() || lo > hi {
        return Vec::new();
    }
    let disc = cp.discriminant_in_u();
    let (ulo, uhi) = if lo <= 0.0 && hi >= 0.0 {
        (0.0, lo.abs().max(hi.abs()).powi(2))
    } else {
        let (a, b) = (lo.abs(), hi.abs());
        (a.min(b).powi(2), a.max(b).powi(2))
    };
    let mut out = Vec::new();
    for u in disc.real_roots(ulo, uhi) {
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
    out.sort_by(|a, b| a.speed.total_cmp(&b.speed));
    out
}

/// Newton's method on p(s, v) = ∂p/∂s(s, v) = 0 from speed `v0`, starting at the mean of the two
/// closest real (or nearly real) eigenvalues there.
fn polish_double_root(cp: &CharPoly, v0: f64) -> Option<DoubleRoot> {
    let e = cp.eigenvalues(v0);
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
    let dpolys: Vec<Poly> = polys.iter().map(|p| p.derivative()).collect();
    for _ in 0..50 {
        let a: Vec<f64> = polys.iter().map(|p| p.eval(v)).collect();
        let da: Vec<f64> = dpolys.iter().map(|p| p.eval(v)).collect();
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
        s += ds;
        v += dv;
        if ds.abs() <= 1e-16 * (1.0 + s.abs()) && dv.abs() <= 1e-16 * (1.0 + v.abs()) {
            break;
        }
    }
    // Accept only a solution. At a genuine double root the system is regular and Newton converges to
    // rounding level; a sign change of the discriminant that is rounding noise (three eigenvalues close
    // together, a complex pair passing a real one, where the discriminant nearly touches zero) leaves
    // Newton stalled far from p = ∂p/∂s = 0, and is no double root.
    let (p, ps, size, dsize) = double_root_residuals(cp, s, v);
    let solved = p.abs() <= 1e4 * f64::EPSILON * size && ps.abs() <= 1e4 * f64::EPSILON * dsize;
    (solved && v.is_finite() && s.is_finite() && (v - v0).abs() < 1e-3 * (1.0 + v0.abs()))
        .then_some(DoubleRoot {
            speed: v,
            eigenvalue: s,
        })
}

/// p(s, v) and ∂p/∂s(s, v) for real s, with their rounding sizes: the sums of the absolute values of
/// every monomial in s and v of each (the coefficients of p are themselves sums of terms in v).
fn double_root_residuals(cp: &CharPoly, s: f64, v: f64) -> (f64, f64, f64, f64) {
    let u = v * v;
    let a = cp.coefficients(v);
    let asize = [
        cp.a0[0].abs() + u * (cp.a0[1].abs() + u * cp.a0[2].abs()),
        v.abs() * (cp.a1[0].abs() + u * cp.a1[1].abs()),
        cp.a2[0].abs() + u * cp.a2[1].abs(),
        (cp.a3 * v).abs(),
        cp.a4.abs(),
    ];
    let (mut p, mut ps, mut size, mut dsize) = (0.0, 0.0, 0.0, 0.0);
    for k in (0..5).rev() {
        ps = ps * s + p;
        dsize = dsize * s.abs() + size;
        p = p * s + a[k];
        size = size * s.abs() + asize[k];
    }
    (p, ps, size, dsize)
}

/// Options for [`margins`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarginOptions {
    /// Speeds scanned for the minimum of the largest real part and for the bounded-growth set.
    pub scan: usize,
    /// Radius of the rideability semicircle (1/s): the seed's bounded-growth criterion uses 4.
    pub bounded_radius: f64,
}

impl Default for MarginOptions {
    fn default() -> Self {
        MarginOptions {
            scan: 200,
            bounded_radius: 4.0,
        }
    }
}

/// Stability margins over a speed range (`DESIGN.md` §3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Margins {
    /// Total length of the stable set in the range (m/s).
    pub stable_width: f64,
    /// The minimum over the range of the largest real part of the eigenvalues (1/s).
    pub max_stability: f64,
    /// The speed where `max_stability` is reached (m/s).
    pub max_stability_speed: f64,
    /// |Im λ| of the weave pair at the weave speed (rad/s); None without a weave speed.
    pub weave_frequency: Option<f64>,
    /// The first interval of speeds where every eigenvalue in the right half plane has
    /// |λ| ≤ the bounded radius (m/s); None if there is none.
    pub bounded: Option<(f64, f64)>,
}

/// The largest real part of the eigenvalues at `v` (1/s).
pub fn largest_real_part(cp: &CharPoly, v: f64) -> f64 {
    cp.eigenvalues(v)
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The weave frequency (rad/s) at a weave speed `v`: there Δ3 = 0 and the quartic has the factor
/// s² + a1/a3, so the weave pair is ±i √(a1/a3).
pub fn weave_frequency(cp: &CharPoly, v: f64) -> f64 {
    let u = v * v;
    ((cp.a1[0] + u * cp.a1[1]) / cp.a3).max(0.0).sqrt()
}

/// Whether the growth is bounded at `v`: every eigenvalue with positive real part has |λ| ≤ radius.
fn bounded_at(e: &[C64; 4], radius: f64) -> bool {
    e.iter().all(|z| z.re <= 0.0 || z.norm() <= radius)
}

/// The stability margins over `[lo, hi]` (m/s), given the stable intervals and weave speed there.
///
/// `max_stability` is found by a scan of `opts.scan` speeds refined by golden-section search to
/// 1e-12 m/s around the best scan point. The bounded set's ends are found among the stability
/// boundaries (exact), the speeds where a real eigenvalue equals the radius (roots of p(radius, v),
/// exact), and sign changes seen by the scan, refined by bisection to 1e-12 m/s.
pub fn margins(
    cp: &CharPoly,
    lo: f64,
    hi: f64,
    intervals: &[Interval],
    weave: Option<f64>,
    opts: MarginOptions,
) -> Margins {
    let stable_width = intervals.iter().map(|i| i.to - i.from).sum();
    let n = opts.scan.max(2);
    let speeds = crate::grid::linspace(lo, hi, n);
    let eig: Vec<[C64; 4]> = speeds.iter().map(|&v| cp.eigenvalues(v)).collect();
    let maxre = |e: &[C64; 4]| e.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);

    // Minimum of the largest real part.
    let (ibest, _) =
        eig.iter()
            .map(maxre)
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |(bi, bv), (i, x)| if x < bv { (i, x) } else { (bi, bv) },
            );
    let (mut a, mut b) = (
        speeds[ibest.saturating_sub(1)],
        speeds[(ibest + 1).min(n - 1)],
    );
    let f = |v: f64| largest_real_part(cp, v);
    let invphi = (5f64.sqrt() - 1.0) / 2.0;
    let mut x1 = b - invphi * (b - a);
    let mut x2 = a + invphi * (b - a);
    let (mut f1, mut f2) = (f(x1), f(x2));
    while b - a > 1e-12 * (1.0 + a.abs().max(b.abs())) {
        if f1 < f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - invphi * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + invphi * (b - a);
            f2 = f(x2);
        }
    }
    let mut best = (speeds[ibest], maxre(&eig[ibest]));
    for v in [0.5 * (a + b), lo, hi] {
        let x = f(v);
        if x < best.1 {
            best = (v, x);
        }
    }

    // Bounded growth set: candidate knots, then classify the pieces between them.
    let radius = opts.bounded_radius;
    let mut knots: Vec<f64> = vec![lo, hi];
    for i in intervals {
        knots.push(i.from);
        knots.push(i.to);
    }
    let polys = cp.coefficient_polys();
    let at_radius = (0..5).fold(Poly::default(), |acc, k| {
        acc.add(&polys[k].scale(radius.powi(k as i32)))
    });
    knots.extend(at_radius.real_roots(lo, hi));
    let bnd = |v: f64| bounded_at(&cp.eigenvalues(v), radius);
    for w in 0..n - 1 {
        let (ba, bb) = (bounded_at(&eig[w], radius), bounded_at(&eig[w + 1], radius));
        if ba != bb {
            let (mut x, mut y) = (speeds[w], speeds[w + 1]);
            while y - x > 1e-12 * (1.0 + x.abs().max(y.abs())) {
                let m = 0.5 * (x + y);
                if bnd(m) == ba { x = m } else { y = m }
            }
            knots.push(0.5 * (x + y));
        }
    }
    knots.sort_by(f64::total_cmp);
    knots.dedup();
    let mut bounded = None;
    let mut start: Option<f64> = None;
    for w in knots.windows(2) {
        let ok = bnd(0.5 * (w[0] + w[1]));
        match (start, ok) {
            (None, true) => start = Some(w[0]),
            (Some(s), false) => {
                bounded = Some((s, w[0]));
                break;
            }
            _ => {}
        }
    }
    if bounded.is_none()
        && let Some(s) = start
    {
        bounded = Some((s, hi));
    }
    Margins {
        stable_width,
        max_stability: best.1,
        max_stability_speed: best.0,
        weave_frequency: weave.map(|v| weave_frequency(cp, v)),
        bounded,
    }
}
