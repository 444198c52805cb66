//! Exact stable speed intervals and the weave and capsize speeds, from the characteristic polynomial
//! in v ([`CharPoly`]); double-root speeds ([`double_roots`]) and stability margins ([`margins`])
//! (`DESIGN.md` §3).
//!
//! det(M0 s² + v C1 s + g K0 + v² K2) = a4 s⁴ + a3 s³ + a2 s² + a1 s + a0, with
//! a4 = det M0, a3 = A v, a2 = c0 + c2 v², a1 = v (d0 + d2 v²), a0 = e0 + e2 v² + e4 v⁴.
//! With a4 > 0 the bicycle is stable at v exactly when (Routh–Hurwitz) a3, a2, a1, a0 > 0 and
//! Δ3 = a3 a2 a1 − a4 a1² − a3² a0 > 0, where Δ3 = v² (h0 + h1 v² + h2 v⁴).
//! Every condition is therefore a polynomial of degree ≤ 2 in u = v² (times a power of v), whose roots
//! come in closed form: the stable set is found exactly, with no speed grid, as JBike6's `JBvcrit` did
//! with its interval calculus.

mod bounded;
mod conditions;
mod double_roots;
mod extremes;
mod margins;
mod sensitivity;

pub use crate::charpoly::CharPoly;
pub use bounded::{BoundedInterval, bounded_intervals};
pub use double_roots::{DoubleRoot, DoubleRoots, double_roots};
pub use extremes::{Extreme, ExtremeKind, max_stability};
pub use margins::{
    MarginOptions, Margins, largest_real_part, margins, margins_with_bounded, weave_frequency,
};
pub use sensitivity::{COLUMN_PREFIXES, SensParam, Sensitivities, Sensitivity, sensitivities};

use crate::poly::quadratic_roots;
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
    StableSummary::of(&buf[..count.min(MAX_INTERVALS)], count)
}

impl StableSummary {
    /// The summary of a list of stable intervals (`count` of them; `intervals` may hold fewer).
    pub fn of(intervals: &[Interval], count: usize) -> StableSummary {
        // The same expression for every caller, so the width is bit-identical.
        let width = intervals.iter().map(|i| i.to - i.from).sum();
        StableSummary {
            first: intervals.first().copied(),
            count,
            width,
        }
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
