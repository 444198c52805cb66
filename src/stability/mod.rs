//! Exact stable speed intervals and the weave and capsize speeds, from the characteristic polynomial
//! in v ([`CharPoly`]); double-root speeds ([`double_roots`]) and stability margins ([`margins`])
//! (the README's "What `whipple analyze` prints").
//!
//! det(M0 s² + v C1 s + g K0 + v² K2) = a4 s⁴ + a3 s³ + a2 s² + a1 s + a0, with
//! a4 = det M0, a3 = A v, a2 = c0 + c2 v², a1 = v (d0 + d2 v²), a0 = e0 + e2 v² + e4 v⁴.
//! With a4 > 0 the bicycle is stable at v exactly when (Routh–Hurwitz) a3, a2, a1, a0 > 0 and
//! Δ3 = a3 a2 a1 − a4 a1² − a3² a0 > 0, where Δ3 = v² (h0 + h1 v² + h2 v⁴).
//! Every condition is therefore a polynomial of degree ≤ 2 in u = v² (times a power of v), whose roots
//! come in closed form: the stable set is found exactly, with no speed grid, as JBike6's `JBvcrit` did
//! with its interval calculus.

mod bounded;
mod certify;
mod conditions;
mod double_roots;
mod extremes;
mod margins;
mod sensitivity;

pub use crate::charpoly::CharPoly;
pub use bounded::{BoundedInterval, bounded_intervals};
pub use certify::{Certified, Conditions, Decider, Decision, Discriminants, Shifted};
pub use double_roots::{DoubleRoot, DoubleRoots, double_roots};
pub use extremes::{Extreme, ExtremeKind, largest_real_part, max_stability};
pub use margins::{MarginOptions, Margins, margins, margins_with_bounded, weave_frequency};
pub use sensitivity::{COLUMN_PREFIXES, SensParam, Sensitivities, Sensitivity, sensitivities};

use crate::poly::quadratic_roots;
use serde::Serialize;

impl CharPoly {
    /// Whether every eigenvalue has a negative real part at speed `v` (m/s), certified: a sign
    /// the rounding bounds leave open is decided exactly, and a condition exactly zero (neutral) is
    /// not stable.
    pub fn is_stable(&self, v: f64) -> bool {
        let mut d = Decider::new(self);
        self.a4 > 0.0 && failing(&mut d, v) == 0
    }
}

/// Which stability conditions fail (are not certainly positive) at speed `v`, as a mask of the
/// condition bits.
#[inline]
fn failing(d: &mut Decider, v: f64) -> u8 {
    if v == 0.0 {
        // a3, a1 and Δ3 vanish at v = 0 for every design.
        return A3 | A1 | D3;
    }
    if let Some(f) = d.cp().failing_fast(v) {
        return f;
    }
    let ok = d.positive(&Conditions(v));
    let mut f = 0;
    for (bit, ok) in [A3, A2, A1, A0, D3].into_iter().zip(ok) {
        if !ok {
            f |= bit;
        }
    }
    f
}

impl CharPoly {
    /// The failing conditions at `v` as [`Conditions::fast`] decides them, as a mask, without the
    /// arrays of the general path: the sweep's inner loop.
    #[inline]
    fn failing_fast(&self, v: f64) -> Option<u8> {
        if !self.settled {
            return None;
        }
        const BOUND: f64 = certify::SIZE_BOUND;
        let u = v * v;
        let mut f = 0;
        let mut check = |y: f64, m: f64, bit: u8| -> bool {
            let decided = y.abs() > BOUND * m && y.abs() >= 1e-290;
            if decided && y < 0.0 {
                f |= bit;
            }
            decided
        };
        let [c0, c2] = self.a2;
        let [d0, d2] = self.a1;
        let [e0, e2, e4] = self.a0;
        let [h0, h1, h2] = self.delta3;
        let a = self.a3 * v;
        let ok = check(a, a.abs(), A3)
            & check(c0 + u * c2, c0.abs() + u * c2.abs(), A2)
            & check(v * (d0 + u * d2), v.abs() * (d0.abs() + u * d2.abs()), A1)
            & check(
                e0 + u * (e2 + u * e4),
                e0.abs() + u * (e2.abs() + u * e4.abs()),
                A0,
            )
            & check(
                h0 + u * (h1 + u * h2),
                h0.abs() + u * (h1.abs() + u * h2.abs()),
                D3,
            );
        ok.then_some(f)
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
    /// A condition is exactly zero here without changing sign (an eigenvalue touches the imaginary
    /// axis): the speed is neutral, not stable, and the stable set is cut there.
    Neutral,
    /// A real eigenvalue crosses the bounded radius (bounded-growth intervals only).
    RadiusReal,
    /// A complex pair crosses the circle of the bounded radius (bounded-growth intervals only).
    RadiusPair,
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
            EndKind::Neutral => "neutral",
            EndKind::RadiusReal => "radius_real",
            EndKind::RadiusPair => "radius_pair",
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
    /// Conditions that vanish there without changing sign on either side: exactly zero at a
    /// double root (touching: the speed is neutral), or negative on a sliver below the resolution
    /// of `f64` (two roots that round to the same speed). The stable set is cut there.
    cut: [u8; 16],
    /// Of those, the touching ones.
    touch: [u8; 16],
    n: usize,
}

/// How the roots of a condition that is quadratic in u = v² were found.
enum Roots {
    /// Sign changes at these roots (`n` of them).
    Cross(usize, [f64; 2]),
    /// Exactly zero at this double root, without a sign change (zero discriminant).
    Touch(f64),
    /// Two roots that the closed form cannot tell apart: negative between them, on a sliver.
    Sliver(f64),
}

/// The real roots of a u² + b u + c (coefficients settled: each is exactly zero or of a certain
/// sign) given the certified sign of its discriminant.
#[inline]
fn quadratic_in_u(a: f64, b: f64, c: f64, disc: Option<std::cmp::Ordering>) -> Roots {
    use std::cmp::Ordering::*;
    if a == 0.0 {
        let (n, r) = quadratic_roots(a, b, c);
        return Roots::Cross(n, r);
    }
    match disc {
        Some(Less) => Roots::Cross(0, [0.0; 2]),
        Some(Equal) => Roots::Touch(-b / (2.0 * a)),
        _ => match quadratic_roots(a, b, c) {
            (2, r) => Roots::Cross(2, r),
            // The rounding bound did not decide the discriminant (`None`): as computed.
            (n, r) if disc.is_none() => Roots::Cross(n, r),
            _ => Roots::Sliver(-b / (2.0 * a)),
        },
    }
}

impl Breakpoints {
    #[inline]
    fn push(&mut self, v: f64, mask: u8, cut: u8, touch: u8) {
        for i in 0..self.n {
            if self.v[i] == v {
                self.mask[i] |= mask;
                self.cut[i] |= cut;
                self.touch[i] |= touch;
                return;
            }
        }
        if self.n < 16 {
            self.v[self.n] = v;
            self.mask[self.n] = mask;
            self.cut[self.n] = cut;
            self.touch[self.n] = touch;
            self.n += 1;
        }
    }

    /// Adds ±√u for a root u of a condition in u = v², where it falls in `[lo, hi]`.
    #[inline]
    fn push_u(&mut self, u: f64, (mask, cut, touch): (u8, u8, u8), lo: f64, hi: f64) {
        if u < 0.0 || !u.is_finite() {
            return;
        }
        let r = u.sqrt();
        for v in [r, -r] {
            if v >= lo && v <= hi {
                self.push(v, mask, cut, touch);
            }
        }
    }

    /// Adds the roots of a condition quadratic in u.
    #[inline]
    fn push_roots(&mut self, [a, b, c]: [f64; 3], roots: Roots, bit: u8, lo: f64, hi: f64) {
        match roots {
            Roots::Cross(n, r) => {
                for &u in &r[..n] {
                    self.push_u(polish_quadratic(a, b, c, u), (bit, 0, 0), lo, hi);
                }
            }
            Roots::Touch(u) => self.push_u(u, (0, bit, bit), lo, hi),
            Roots::Sliver(u) => self.push_u(u, (bit, bit, 0), lo, hi),
        }
    }

    /// Every speed in `[lo, hi]` where a stability condition vanishes, ascending.
    fn of(cp: &CharPoly, lo: f64, hi: f64, d: &mut Decider) -> Self {
        let mut b = Breakpoints {
            v: [0.0; 16],
            mask: [0; 16],
            cut: [0; 16],
            touch: [0; 16],
            n: 0,
        };
        if lo <= 0.0 && hi >= 0.0 {
            b.push(0.0, A3 | A1 | D3, 0, 0);
        }
        let [c0, c2] = cp.a2;
        if c2 != 0.0 {
            b.push_u(-c0 / c2, (A2, 0, 0), lo, hi);
        }
        let [d0, d2] = cp.a1;
        if d2 != 0.0 {
            b.push_u(-d0 / d2, (A1, 0, 0), lo, hi);
        }
        let [e0, e2, e4] = cp.a0;
        let [h0, h1, h2] = cp.delta3;
        // The discriminants decide whether a0 and Δ3 have roots at all (only where quadratic).
        let disc = if e4 != 0.0 || h2 != 0.0 {
            d.signs(&Discriminants)
        } else {
            [None; 2]
        };
        b.push_roots(
            [e4, e2, e0],
            quadratic_in_u(e4, e2, e0, disc[0]),
            A0,
            lo,
            hi,
        );
        b.push_roots(
            [h2, h1, h0],
            quadratic_in_u(h2, h1, h0, disc[1]),
            D3,
            lo,
            hi,
        );
        if b.touch.iter().any(|&t| t != 0) {
            d.note(Certified::Neutral);
        }
        // Insertion sort: at most 13 entries.
        for i in 1..b.n {
            let mut j = i;
            while j > 0 && b.v[j - 1] > b.v[j] {
                b.v.swap(j - 1, j);
                b.mask.swap(j - 1, j);
                b.cut.swap(j - 1, j);
                b.touch.swap(j - 1, j);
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
/// labelled, until it returns `false`; returns how the verdicts were certified. Allocates nothing
/// unless a sign needs exact arithmetic.
///
/// Ends are roots of the Routh–Hurwitz conditions, in closed form; each piece between them is
/// classified by the certified signs of the conditions at its midpoint.
fn for_each_interval(
    cp: &CharPoly,
    lo: f64,
    hi: f64,
    mut visit: impl FnMut(Interval) -> bool,
) -> Certified {
    let mut d = Decider::new(cp);
    if cp.a4 <= 0.0 || lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
        return d.level;
    }
    let bp = Breakpoints::of(cp, lo, hi, &mut d);
    // Knots: lo, the interior breakpoints, hi; with the vanishing conditions at each.
    let mut knots = [0.0f64; 18];
    let mut masks = [0u8; 18];
    let mut cuts = [0u8; 18];
    let mut touches = [0u8; 18];
    let at = |v: f64, of: &[u8; 16]| {
        (0..bp.n)
            .filter(|&i| bp.v[i] == v)
            .map(|i| of[i])
            .fold(0, |a, b| a | b)
    };
    let mut k = 0;
    knots[k] = lo;
    masks[k] = at(lo, &bp.mask);
    touches[k] = at(lo, &bp.touch);
    k += 1;
    for i in 0..bp.n {
        if bp.v[i] > lo && bp.v[i] < hi {
            knots[k] = bp.v[i];
            masks[k] = bp.mask[i];
            cuts[k] = bp.cut[i];
            touches[k] = bp.touch[i];
            k += 1;
        }
    }
    knots[k] = hi;
    masks[k] = at(hi, &bp.mask);
    touches[k] = at(hi, &bp.touch);
    k += 1;
    // Classify each piece between knots by its midpoint.
    let mut open: Option<(f64, EndKind)> = None;
    let mut prev_fail = u8::MAX; // failing conditions of the previous piece
    for j in 0..k - 1 {
        let fail = failing(&mut d, 0.5 * (knots[j] + knots[j + 1]));
        let stable = fail == 0;
        // A stable piece after a stable one, across a knot where a condition vanishes without
        // changing sign: the knot is not stable, so the interval ends and another begins there.
        if let (Some((from, from_kind)), true) = (open, stable && cuts[j] != 0) {
            let kind = cut_kind(cuts[j], touches[j]);
            let more = visit(Interval {
                from,
                to: knots[j],
                from_kind,
                to_kind: kind,
            });
            if !more {
                return d.level;
            }
            open = Some((knots[j], kind));
        }
        match (open, stable) {
            (None, true) => {
                let outside = if j == 0 { u8::MAX } else { prev_fail };
                let kind = if j == 0 && masks[0] == 0 && touches[0] == 0 {
                    EndKind::Range
                } else {
                    knot_kind(masks[j], touches[j], outside)
                };
                open = Some((knots[j], kind));
            }
            (Some((from, from_kind)), false) => {
                let to_kind = knot_kind(masks[j], touches[j], fail);
                let more = visit(Interval {
                    from,
                    to: knots[j],
                    from_kind,
                    to_kind,
                });
                open = None;
                if !more {
                    return d.level;
                }
            }
            _ => {}
        }
        prev_fail = fail;
    }
    if let Some((from, from_kind)) = open {
        let to_kind = if masks[k - 1] == 0 && touches[k - 1] == 0 {
            EndKind::Range
        } else {
            knot_kind(masks[k - 1], touches[k - 1], u8::MAX)
        };
        visit(Interval {
            from,
            to: hi,
            from_kind,
            to_kind,
        });
    }
    d.level
}

/// The label of an interval end at a knot where conditions `vanishing` change sign and `touching`
/// touch zero, `failing_outside` failing on the unstable side: neutral where no condition that
/// fails outside changes sign there but one touches zero, else as [`end_kind`].
#[inline]
fn knot_kind(vanishing: u8, touching: u8, failing_outside: u8) -> EndKind {
    if touching != 0 && vanishing & failing_outside == 0 {
        EndKind::Neutral
    } else {
        end_kind(vanishing, failing_outside)
    }
}

/// The label of an end at a knot that cuts the stable set without a sign change: neutral where a
/// condition touches zero, else the condition that is negative on the sliver.
#[inline]
fn cut_kind(cut: u8, touch: u8) -> EndKind {
    if touch != 0 {
        EndKind::Neutral
    } else {
        EndKind::from_mask(cut)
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
    stable_set(cp, lo, hi).0
}

/// [`stable_intervals`], and how its verdicts were certified.
pub fn stable_set(cp: &CharPoly, lo: f64, hi: f64) -> (Vec<Interval>, Certified) {
    let mut out = Vec::new();
    let certified = for_each_interval(cp, lo, hi, |i| {
        out.push(i);
        true
    });
    (out, certified)
}

/// The most stable intervals a design can have: the conditions vanish at most 16 times, so there
/// are at most 17 pieces between the knots, each its own interval where the knots between them
/// cut the stable set (a condition touching zero).
const MAX_INTERVALS: usize = 17;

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
    /// How its verdicts were certified.
    pub certified: Certified,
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
    let certified = for_each_interval(cp, lo, hi, |i| {
        if count < MAX_INTERVALS {
            buf[count] = i;
        }
        count += 1;
        true
    });
    StableSummary::of(&buf[..count.min(MAX_INTERVALS)], count, certified)
}

impl StableSummary {
    /// The summary of a list of stable intervals (`count` of them; `intervals` may hold fewer),
    /// certified as `certified` says.
    pub fn of(intervals: &[Interval], count: usize, certified: Certified) -> StableSummary {
        // The same expression for every caller, so the width is bit-identical.
        let width = intervals.iter().map(|i| i.to - i.from).sum();
        StableSummary {
            first: intervals.first().copied(),
            count,
            width,
            certified,
        }
    }
}

/// The weave and capsize speeds (m/s) in `[lo, hi]` (the README's "What `whipple analyze` prints").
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
