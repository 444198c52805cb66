//! Mode labels as a function of the design and the speed alone: the same label for an eigenvalue at a
//! speed whatever other speeds are asked for, in whatever order, on however many threads.
//!
//! Between two double-root speeds (the sign changes of the discriminant, [`double_roots`]) the four
//! eigenvalues are simple, so each is an analytic branch of the speed, and two real eigenvalues never
//! meet: sorted by value they keep their order. So within such an interval the real eigenvalues are
//! named by their rank, a lone complex pair by the interval's one pair name, and only two complex pairs
//! (which may pass each other in real or imaginary part) need following: along canonical speeds
//! ([`next_knot`]), refined by halving where the matching is not clear, which depend on the design
//! alone. The names of one interval follow from those of the interval below it at the double root
//! between them, where two real eigenvalues merge into a pair or a pair splits into two real ones:
//!
//! - Each eigenvalue carries one of four *slots*, two weave, a capsize and a castor; a complex pair
//!   carries two. At the lowest speeds (the interval above v = 0) the slots are given by rank: four
//!   real eigenvalues are weave, weave, capsize, castor from the largest down; one pair is the weave and
//!   the two real ones capsize then castor; of two pairs the one of larger frequency is the weave, the
//!   other holds capsize and castor.
//! - Two real eigenvalues that merge give their slots to the pair; a pair that splits gives its slots
//!   to the two real eigenvalues, the one earlier in the order weave, capsize, castor to the larger.
//! - A real eigenvalue is labelled by its slot; a pair by its two: `weave` (weave and weave),
//!   `capsize-castor`, and, where a weave eigenvalue merges with a capsize or a castor one,
//!   `weave-capsize` or `weave-castor`.
//!
//! At a speed within rounding of a double root ([`NEAR_BREAK`]), where the closed form puts the
//! eigenvalues on the other side of it, the labels of the interval on that side are used. Elsewhere,
//! where the closed form sees a nearly real pair as two close real eigenvalues or the reverse (it can
//! at thousands of m/s, where the small eigenvalues lose their digits next to the large ones), the
//! interval's own names are kept: the two close real eigenvalues take the pair's name, a pair the
//! name of the two real slots it sits between. Only where neither fits (four eigenvalues on the other
//! side, or not numbers) are labels given by rank, as at the lowest speeds.

use super::{C64, Mode, eigenvalues};
use crate::charpoly::{CharPoly, MAX_SPEED};
use crate::stability::double_roots;

/// What an eigenvalue branch holds: one of the four names a design starts with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Slot {
    Weave,
    Capsize,
    Castor,
}

impl Slot {
    fn mode(self) -> Mode {
        match self {
            Slot::Weave => Mode::Weave,
            Slot::Capsize => Mode::Capsize,
            Slot::Castor => Mode::Castor,
        }
    }
}

/// The two slots of a complex pair, in the order weave, capsize, castor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Pair(Slot, Slot);

impl Pair {
    fn new(a: Slot, b: Slot) -> Pair {
        Pair(a.min(b), a.max(b))
    }

    fn mode(self) -> Mode {
        match self {
            Pair(Slot::Weave, Slot::Weave) => Mode::Weave,
            Pair(Slot::Weave, Slot::Capsize) => Mode::WeaveCapsize,
            Pair(Slot::Weave, Slot::Castor) => Mode::WeaveCastor,
            Pair(Slot::Capsize, Slot::Capsize) => Mode::Capsize,
            Pair(Slot::Castor, Slot::Castor) => Mode::Castor,
            Pair(_, _) => Mode::CapsizeCastor,
        }
    }
}

/// A speed of a two-pair interval and the upper members (positive imaginary part) of its two pairs,
/// in the order of the interval's `pairs`.
#[derive(Debug, Clone, Copy)]
struct Knot {
    v: f64,
    z: [C64; 2],
}

/// The names of one interval between double roots.
#[derive(Debug, Clone)]
struct State {
    /// The real eigenvalues' slots, largest eigenvalue first.
    reals: Vec<Slot>,
    /// The complex pairs' slots.
    pairs: Vec<Pair>,
    /// With two pairs: the pairs followed from the interval's entry, speed ascending.
    knots: Vec<Knot>,
}

/// How near a double root (relative) a speed takes the labels of the interval on its other side where
/// its eigenvalues lie there: the closed form's real-or-complex decision near a double root errs over
/// a relative width of a few units of rounding times the root's condition.
const NEAR_BREAK: f64 = 1e-8;

/// The speed (m/s) above which [`LabelMap::modes_between`] counts on the closed form seeing nearly
/// real pairs as two real eigenvalues and the reverse, far from any double root.
const LOST_PAIRS: f64 = 100.0;

/// The mode labels of one design at any speed ≥ 0 up to the speed it was made for.
#[derive(Debug, Clone)]
pub struct LabelMap {
    /// The double-root speeds in (0, [`MAX_SPEED`]], ascending.
    breaks: Vec<f64>,
    /// `states[j]`: the names between `breaks[j − 1]` and `breaks[j]` (from 0, up to any speed).
    states: Vec<State>,
}

/// The canonical speeds two pairs are followed along: 16 evenly spaced in every binade, 2^e (1 + k/16)
/// for e ≥ −30, and nothing else. The least of them above `v`.
fn next_knot(v: f64) -> f64 {
    const FIRST: f64 = 1.0 / (1u64 << 30) as f64;
    if v.is_nan() || v < FIRST {
        return FIRST;
    }
    if v >= f64::MAX / 2.0 {
        return f64::INFINITY;
    }
    let e = v.log2().floor() as i32;
    let base = 2f64.powi(e);
    let mut k = ((v / base - 1.0) * 16.0).floor().max(0.0);
    let mut next = base * (1.0 + k / 16.0);
    while next <= v {
        k += 1.0;
        next = base * (1.0 + k / 16.0);
    }
    next
}

fn real_count(values: &[C64; 4]) -> usize {
    values.iter().filter(|z| z.im == 0.0).count()
}

/// The members of positive imaginary part, at most two.
fn uppers(values: &[C64; 4]) -> Option<[C64; 2]> {
    let mut it = values.iter().filter(|z| z.im > 0.0);
    let (a, b) = (*it.next()?, *it.next()?);
    it.next().is_none().then_some([a, b])
}

/// The slots given by rank, as at the lowest speeds, for a structure of `nr` real eigenvalues.
fn by_rank(nr: usize, entry: f64, values: &[C64; 4]) -> State {
    let (reals, pairs) = match nr {
        4 => (
            vec![Slot::Weave, Slot::Weave, Slot::Capsize, Slot::Castor],
            vec![],
        ),
        2 => (
            vec![Slot::Capsize, Slot::Castor],
            vec![Pair(Slot::Weave, Slot::Weave)],
        ),
        _ => (
            vec![],
            vec![
                Pair(Slot::Weave, Slot::Weave),
                Pair(Slot::Capsize, Slot::Castor),
            ],
        ),
    };
    let mut state = State {
        reals,
        pairs,
        knots: Vec::new(),
    };
    if nr == 0
        && let Some([a, b]) = uppers(values)
    {
        // The pair of larger frequency (then larger real part) is the weave.
        let a_first = b.im.total_cmp(&a.im).then(b.re.total_cmp(&a.re)).is_le();
        let z = if a_first { [a, b] } else { [b, a] };
        state.knots.push(Knot { v: entry, z });
    }
    state
}

/// Whether carrying the pairs at `z0` to the members `z1` swaps them: by least squared distance,
/// halving the step from `v0` to `v1` until one matching costs less than a quarter of the other.
/// Each decision spends at most 64 eigenvalue evaluations (where the pairs coincide over a
/// whole step no halving is ever clear).
fn swaps(cp: &CharPoly, v0: f64, z0: [C64; 2], v1: f64, z1: [C64; 2]) -> bool {
    let mut budget = 64u32;
    swaps_within(cp, v0, z0, v1, z1, &mut budget)
}

fn swaps_within(
    cp: &CharPoly,
    v0: f64,
    z0: [C64; 2],
    v1: f64,
    z1: [C64; 2],
    budget: &mut u32,
) -> bool {
    let keep = (z1[0] - z0[0]).norm_sqr() + (z1[1] - z0[1]).norm_sqr();
    let swap = (z1[1] - z0[0]).norm_sqr() + (z1[0] - z0[1]).norm_sqr();
    let clear = swap > 4.0 * keep + 1e-300 || keep > 4.0 * swap + 1e-300;
    if clear || *budget == 0 || (v1 - v0).abs() <= 1e-12 * v1.abs().max(1e-6) {
        return swap < keep;
    }
    *budget -= 1;
    let vm = 0.5 * (v0 + v1);
    let Some(mut zm) = uppers(&eigenvalues(cp, vm)) else {
        return swap < keep;
    };
    if swaps_within(cp, v0, z0, vm, zm, budget) {
        zm.swap(0, 1);
    }
    swaps_within(cp, vm, zm, v1, z1, budget)
}

/// Follows two pairs from the knot at the end of `knots` along the canonical speeds up to `to`.
fn follow(cp: &CharPoly, knots: &mut Vec<Knot>, to: f64) {
    let Some(&last) = knots.last() else { return };
    let (mut k, mut v) = (last, last.v);
    while v < to {
        v = next_knot(v);
        // Not two pairs at a canonical speed (within rounding of the interval's end): skipped.
        let Some(mut z) = uppers(&eigenvalues(cp, v)) else {
            continue;
        };
        if swaps(cp, k.v, k.z, v, z) {
            z.swap(0, 1);
        }
        k = Knot { v, z };
        knots.push(k);
    }
}

/// The upper members `u` of a two-pair state at speed `v`, in the order of its pairs.
fn ordered(cp: &CharPoly, knots: &[Knot], v: f64, u: [C64; 2]) -> [C64; 2] {
    let i = knots.partition_point(|k| k.v <= v).saturating_sub(1);
    match knots.get(i) {
        Some(k) if swaps(cp, k.v, k.z, v, u) => [u[1], u[0]],
        _ => u,
    }
}

/// The indices of the two eigenvalues farthest from `x` (the other two are those that meet there).
fn away_from(values: &[C64; 4], x: f64) -> [usize; 2] {
    let mut idx = [0usize, 1, 2, 3];
    idx.sort_by(|&i, &j| {
        let di = (values[i] - x).norm_sqr();
        let dj = (values[j] - x).norm_sqr();
        di.total_cmp(&dj)
    });
    [idx[2], idx[3]]
}

impl LabelMap {
    /// The labels of the design with characteristic polynomial `cp` at speeds up to `vmax` (m/s, at
    /// most [`MAX_SPEED`]; NaN stands for it); a larger `vmax` gives the same labels at the lower
    /// speeds.
    pub fn new(cp: &CharPoly, vmax: f64) -> LabelMap {
        let vmax = if vmax.is_nan() {
            MAX_SPEED
        } else {
            vmax.abs().min(MAX_SPEED)
        };
        let (breaks, xs): (Vec<f64>, Vec<f64>) = double_roots(cp, 0.0, MAX_SPEED)
            .iter()
            .filter(|d| d.speed > 0.0)
            .map(|d| (d.speed, d.eigenvalue))
            .unzip();
        // The upper end of interval j, where its two pairs need following to.
        let reach = next_knot(vmax);
        let end = |j: usize| breaks.get(j).copied().unwrap_or(f64::INFINITY).min(reach);
        // The structure of the lowest interval, away from v = 0 (where a design may be degenerate)
        // and from high speeds (where the closed form may see a nearly real pair as two reals).
        let nr0 = {
            let probe = breaks.first().map_or(1.0, |&b| (0.5 * b).min(1.0));
            real_count(&eigenvalues(cp, probe))
        };
        let mut states = Vec::with_capacity(breaks.len() + 1);
        let mut state = by_rank(nr0, 0.0, &eigenvalues(cp, 0.0));
        if nr0 == 0 && state.knots.is_empty() {
            // Not two pairs at v = 0 itself (a degenerate design there): from the first knot.
            let v = next_knot(0.0);
            state = by_rank(nr0, v, &eigenvalues(cp, v));
        }
        follow(cp, &mut state.knots, end(0));
        for j in 0..breaks.len() {
            let next = if breaks[j] < reach {
                let mut s = transition(cp, &state, breaks[j], xs[j]);
                follow(cp, &mut s.knots, end(j + 1));
                s
            } else {
                // Beyond the speeds asked for: never read.
                state.clone()
            };
            states.push(std::mem::replace(&mut state, next));
        }
        states.push(state);
        LabelMap { breaks, states }
    }

    /// The interval between double roots that holds speed `v` ≥ 0: the number of double roots below
    /// it.
    pub fn interval(&self, v: f64) -> usize {
        self.breaks.partition_point(|&b| b < v)
    }

    /// The length of the texts ([`Mode::as_str`]) of the four labels of interval `j`
    /// ([`Self::interval`]): those of every speed in it, except within rounding of a double root at its
    /// ends, where the eigenvalues may take the labels of the interval beyond.
    pub fn label_bytes(&self, j: usize) -> u64 {
        let s = &self.states[j.min(self.states.len() - 1)];
        let reals: usize = s.reals.iter().map(|r| r.mode().as_str().len()).sum();
        let pairs: usize = s.pairs.iter().map(|p| 2 * p.mode().as_str().len()).sum();
        (reals + pairs) as u64
    }

    /// Every label a speed from `lo` to `hi` (0 ≤ `lo` ≤ `hi`) can take: those of the intervals
    /// between double roots there and of their neighbours, in the order of [`Mode::ALL`]; above
    /// [`LOST_PAIRS`] also the pair names of two neighbouring real slots, which a nearly real pair the
    /// closed form sees as such takes (`assign_across`).
    pub fn modes_between(&self, lo: f64, hi: f64) -> Vec<Mode> {
        let (a, b) = (self.interval(lo).saturating_sub(1), self.interval(hi) + 1);
        let mut modes: Vec<Mode> = Vec::new();
        for s in &self.states[a..=b.min(self.states.len() - 1)] {
            modes.extend(s.reals.iter().map(|r| r.mode()));
            modes.extend(s.pairs.iter().map(|p| p.mode()));
            if hi > LOST_PAIRS {
                modes.extend(s.reals.windows(2).map(|w| Pair::new(w[0], w[1]).mode()));
            }
        }
        modes.sort();
        modes.dedup();
        modes
    }

    /// The labels of `values`, the eigenvalues at speed `v` ≥ 0 as [`eigenvalues`] gives them.
    pub fn modes(&self, cp: &CharPoly, v: f64, values: &[C64; 4]) -> [Mode; 4] {
        let nr = real_count(values);
        let j = self.interval(v);
        let fits = |j: usize| self.states[j].reals.len() == nr;
        // Within rounding of a double root the eigenvalues may lie on its other side; farther off,
        // a structure other than the interval's is the closed form losing a nearly real pair (at
        // high speeds), and the interval's own names are kept (`assign_across`).
        let near = |d: f64, b: f64| d <= NEAR_BREAK * b.max(1e-3);
        let below = j
            .checked_sub(1)
            .map(|i| (v - self.breaks[i], i))
            .filter(|&(d, i)| near(d, self.breaks[i]));
        let above = self
            .breaks
            .get(j)
            .map(|&b| (b - v, j + 1))
            .filter(|&(d, i)| near(d, self.breaks[i - 1]));
        let neighbours = match (below, above) {
            (Some(a), Some(b)) if b.0 < a.0 => [Some(b), Some(a)],
            (a, b) => [a, b],
        };
        let chosen = std::iter::once(j)
            .chain(neighbours.iter().flatten().map(|&(_, i)| i))
            .find(|&i| fits(i));
        match chosen {
            Some(j) => assign(cp, &self.states[j], v, values),
            None => assign_across(cp, &self.states[j.min(self.states.len() - 1)], v, values)
                .unwrap_or_else(|| assign(cp, &by_rank(nr, v, values), v, values)),
        }
    }
}

/// The labels of `values` at speed `v` by the names of `state`.
fn assign(cp: &CharPoly, state: &State, v: f64, values: &[C64; 4]) -> [Mode; 4] {
    let mut modes = [Mode::Castor; 4];
    // Real eigenvalues by rank, largest first (ties by index).
    let mut reals: Vec<usize> = (0..4).filter(|&i| values[i].im == 0.0).collect();
    reals.sort_by(|&i, &j| values[j].re.total_cmp(&values[i].re));
    for (&i, slot) in reals.iter().zip(&state.reals) {
        modes[i] = slot.mode();
    }
    // A pair's members take its one name (the member of negative imaginary part is the exact
    // conjugate of one of positive part).
    match (state.pairs.as_slice(), uppers(values)) {
        ([p, q], Some(u)) => {
            let [a, _] = ordered(cp, &state.knots, v, u);
            for (i, z) in values.iter().enumerate() {
                if z.im != 0.0 {
                    let w = if z.im > 0.0 { *z } else { z.conj() };
                    modes[i] = if w == a { p.mode() } else { q.mode() };
                }
            }
        }
        (pairs, _) => {
            let mode = pairs.first().map_or(Mode::Weave, |p| p.mode());
            for (i, z) in values.iter().enumerate() {
                if z.im != 0.0 {
                    modes[i] = mode;
                }
            }
        }
    }
    modes
}

/// The labels of `values` at speed `v` by the names of `state` where the closed form sees one pair of
/// it on the other side of the real axis (a nearly real pair as two close real eigenvalues, or two
/// close real ones as a pair, at high speeds or near a double root lost to rounding): the two close
/// real eigenvalues take the name of the state's pair, or the pair nearest the axis takes the name of
/// the two real slots it sits between. `None` for other differences.
fn assign_across(cp: &CharPoly, state: &State, v: f64, values: &[C64; 4]) -> Option<[Mode; 4]> {
    let mut reals: Vec<usize> = (0..4).filter(|&i| values[i].im == 0.0).collect();
    reals.sort_by(|&i, &j| values[j].re.total_cmp(&values[i].re));
    let mut modes = [Mode::Castor; 4];
    let complex: Vec<usize> = (0..4).filter(|&i| values[i].im != 0.0).collect();
    if reals.len() == state.reals.len() + 2 {
        // The closest neighbours among the real ones are the state's pair.
        let k = (0..reals.len() - 1).min_by(|&a, &b| {
            let gap = |a: usize| values[reals[a]].re - values[reals[a + 1]].re;
            gap(a).total_cmp(&gap(b))
        })?;
        let split = [reals[k], reals[k + 1]];
        let mid = C64::new(0.5 * (values[split[0]].re + values[split[1]].re), 0.0);
        let (name, other) = match state.pairs.as_slice() {
            [p] => (p.mode(), None),
            [p, q] => {
                let u = C64::new(values[complex[0]].re, values[complex[0]].im.abs());
                let [a, _] = ordered(cp, &state.knots, v, [u, mid]);
                if a == mid {
                    (p.mode(), Some(q.mode()))
                } else {
                    (q.mode(), Some(p.mode()))
                }
            }
            _ => return None,
        };
        for i in split {
            modes[i] = name;
        }
        for &i in &complex {
            modes[i] = other?;
        }
        let rest = reals.iter().filter(|i| !split.contains(i));
        for (&i, slot) in rest.zip(&state.reals) {
            modes[i] = slot.mode();
        }
        return Some(modes);
    }
    if reals.len() + 2 == state.reals.len() {
        // The pair nearest the real axis is two of the state's real eigenvalues.
        let near = *complex
            .iter()
            .min_by(|&&i, &&j| values[i].im.abs().total_cmp(&values[j].im.abs()))?;
        let re = values[near].re;
        let p = reals.iter().filter(|&&i| values[i].re > re).count();
        let name = Pair::new(state.reals[p], state.reals[p + 1]).mode();
        let mut slots = state.reals.clone();
        slots.drain(p..p + 2);
        for &i in &complex {
            let same = values[i].re == re && values[i].im.abs() == values[near].im.abs();
            modes[i] = if same {
                name
            } else {
                state.pairs.first()?.mode()
            };
        }
        for (&i, slot) in reals.iter().zip(&slots) {
            modes[i] = slot.mode();
        }
        return Some(modes);
    }
    None
}

/// The names of the interval above the double root at speed `b`, where the double eigenvalue is `x`,
/// from those of the interval below (`prev`).
///
/// The discriminant changes sign there, so four or no real eigenvalues become two; from two, the
/// eigenvalues away from x say which: real ones stay (a pair splits: four), a pair stays (the two
/// real ones merge: none).
fn transition(cp: &CharPoly, prev: &State, b: f64, x: f64) -> State {
    let values = eigenvalues(cp, b);
    let others = away_from(&values, x);
    let n = prev.reals.len();
    let nr = match n {
        2 if others.iter().all(|&i| values[i].im == 0.0) => 4,
        2 => 0,
        _ => 2,
    };
    // The other real eigenvalues above x: where the two that meet sit among the real ones.
    let above = |pool: &[usize]| {
        pool.iter()
            .filter(|&&i| values[i].im == 0.0 && values[i].re > x)
            .count()
    };
    if nr + 2 == n {
        // Two real eigenvalues merge into a pair.
        let p = if n == 4 { above(&others).min(2) } else { 0 };
        let mut reals = prev.reals.clone();
        let (hi, lo) = (reals[p], reals[p + 1]);
        reals.drain(p..p + 2);
        let new = Pair::new(hi, lo);
        let mut state = State {
            reals,
            pairs: prev.pairs.clone(),
            knots: Vec::new(),
        };
        state.pairs.push(new);
        if state.pairs.len() == 2 {
            // The pair there before is the complex one away from x; the new one starts on the axis.
            let old = others
                .iter()
                .map(|&i| values[i])
                .filter(|z| z.im != 0.0)
                .map(|z| C64::new(z.re, z.im.abs()))
                .next();
            if let Some(old) = old {
                state.knots.push(Knot {
                    v: b,
                    z: [old, C64::new(x, 0.0)],
                });
            } else {
                return by_rank(nr, b, &values);
            }
        }
        return state;
    }
    if nr == n + 2 && !prev.pairs.is_empty() {
        // A pair splits into two real eigenvalues: with two pairs, the one that reaches x.
        let k = if prev.pairs.len() == 2 {
            let far = others
                .iter()
                .map(|&i| values[i])
                .find(|z| z.im != 0.0)
                .map(|z| C64::new(z.re, z.im.abs()));
            match far {
                Some(far) => {
                    let [a, _] = ordered(cp, &prev.knots, b, [far, C64::new(x, 0.0)]);
                    if a == far { 1 } else { 0 }
                }
                None => return by_rank(nr, b, &values),
            }
        } else {
            0
        };
        let split = prev.pairs[k];
        let mut pairs = prev.pairs.clone();
        pairs.remove(k);
        let p = above(&others).min(n);
        let mut reals = prev.reals.clone();
        reals.splice(p..p, [split.0, split.1]);
        return State {
            reals,
            pairs,
            knots: Vec::new(),
        };
    }
    by_rank(nr, b, &values)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bike::Benchmark;
    use crate::linear::Matrices;

    /// Zero trail and no gyroscopic effect, the front frame at (xH, zH) with mass mH, tilt in degrees.
    fn zero_trail(m_h: f64, x_h: f64, z_h: f64, lam_deg: f64) -> CharPoly {
        let mut b = Benchmark::meijaard2007();
        (b.c, b.IRyy, b.IFyy, b.lam, b.mH, b.xH, b.zH) =
            (0.0, 0.0, 0.0, lam_deg.to_radians(), m_h, x_h, z_h);
        CharPoly::new(&Matrices::from_benchmark(&b))
    }

    #[test]
    fn canonical_knots() {
        assert_eq!(next_knot(0.0), 1.0 / (1u64 << 30) as f64);
        assert_eq!(next_knot(1.0), 1.0625);
        assert_eq!(next_knot(1.9999), 2.0);
        assert_eq!(next_knot(2.0), 2.125);
        assert_eq!(next_knot(f64::INFINITY), f64::INFINITY);
        assert_eq!(next_knot(f64::MAX), f64::INFINITY);
        assert_eq!(next_knot(f64::NAN), 1.0 / (1u64 << 30) as f64);
    }

    /// At thousands of m/s the closed form alone sees the stable capsize-castor pair of this design
    /// as two real eigenvalues at some speeds (the solver's cluster refinement now keeps it a pair,
    /// so the unpolished roots stand in for a solver that splits it); they keep the pair's name,
    /// never capsize and castor.
    #[test]
    fn a_pair_the_closed_form_splits_at_high_speed_keeps_its_name() {
        use crate::poly::{quartic_roots_unpolished, sort_roots};
        let cp = zero_trail(
            11.65718947735042,
            1.0637946183986826,
            -1.2093864244174979,
            -2.8890501916196123,
        );
        let map = LabelMap::new(&cp, MAX_SPEED);
        let mut split = 0;
        for i in 0..=4000 {
            let v = 6000.0 + i as f64;
            assert_eq!(real_count(&eigenvalues(&cp, v)), 0, "{v} m/s");
            let mut e = quartic_roots_unpolished(cp.coefficients(v));
            sort_roots(&mut e);
            split += usize::from(real_count(&e) == 2);
            let modes = map.modes(&cp, v, &e);
            assert!(
                modes
                    .iter()
                    .all(|m| matches!(m, Mode::Weave | Mode::CapsizeCastor)),
                "{v} m/s: {modes:?} for {e:?}"
            );
        }
        assert!(split > 0, "the closed form never split the pair: no test");
        // Every label of those speeds is in the labels the list can take.
        let can = map.modes_between(6000.0, 10_000.0);
        assert!(can.contains(&Mode::CapsizeCastor) && can.contains(&Mode::Weave));
    }

    /// Matrices whose two pairs coincide at every speed: the work per decision stays bounded.
    #[test]
    fn coinciding_pairs_cost_bounded_work() {
        let i = [[1.0, 0.0], [0.0, 1.0]];
        let cp = CharPoly::new(&Matrices::given(i, i, i, i, 9.81));
        let map = LabelMap::new(&cp, MAX_SPEED);
        for v in [0.0, 1.0, 10.0, 1e4] {
            let e = eigenvalues(&cp, v);
            let _ = map.modes(&cp, v, &e);
        }
    }
}
