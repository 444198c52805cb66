//! Eigenvalues and eigenvectors at a speed, and mode labels tracked over speed.
//!
//! The eigenvalues are the roots of the characteristic quartic
//! det(M0 s² + v C1 s + g K0 + v² K2) = a4 s⁴ + a3 s³ + a2 s² + a1 s + a0 (`DESIGN.md` §3), found in closed
//! form (Ferrari's resolvent cubic) and polished by Newton's method on the quartic itself, so simple
//! eigenvalues are accurate to a few units in the last place. No iterative eigen-solver is involved, so
//! nothing can fail to converge. Eigenvectors are the null vectors of the 2×2 complex matrix
//! M0 s² + v C1 s + g K0 + v² K2, in state order [φ, δ, φ̇, δ̇], scaled so the component of largest
//! magnitude is exactly 1 (as JBike6 prints them).

use crate::charpoly::CharPoly;
use crate::linear::Matrices;
use serde::Serialize;

pub use crate::poly::C64;

mod order;
mod stream;

pub use order::Speeds;
pub use stream::LabelStream;

/// The eigenvalues at speed `v` (m/s) of the bicycle with characteristic polynomial `cp`,
/// complex pairs adjacent (positive imaginary part first), otherwise in descending real part
/// ([`CharPoly::eigenvalues`]).
#[inline]
pub fn eigenvalues(cp: &CharPoly, v: f64) -> [C64; 4] {
    cp.eigenvalues(v)
}

/// The eigenvector of eigenvalue `s` at speed `v`, state order [φ, δ, φ̇, δ̇], scaled so its component
/// of largest magnitude is exactly 1.
pub fn eigenvector(m: &Matrices, v: f64, s: C64) -> [C64; 4] {
    let entry = |i: usize, j: usize| {
        s * s * m.M0[i][j] + s * (v * m.C1[i][j]) + (m.g * m.K0[i][j] + v * v * m.K2[i][j])
    };
    let (p11, p12, p21, p22) = (entry(0, 0), entry(0, 1), entry(1, 0), entry(1, 1));
    // The null vector of a singular 2×2 matrix is orthogonal to its rows; use the row of larger norm.
    let row1 = p11.norm_sqr() + p12.norm_sqr();
    let row2 = p21.norm_sqr() + p22.norm_sqr();
    let (x1, x2) = if row1 == 0.0 && row2 == 0.0 {
        (C64::new(1.0, 0.0), C64::new(0.0, 0.0))
    } else if row1 >= row2 {
        (-p12, p11)
    } else {
        (-p22, p21)
    };
    let state = [x1, x2, s * x1, s * x2];
    let big = state
        .iter()
        .copied()
        .max_by(|a, b| a.norm_sqr().total_cmp(&b.norm_sqr()))
        .unwrap_or(C64::new(1.0, 0.0));
    let mut out = state.map(|z| z / big);
    // The largest component is 1 exactly, not 1 ± rounding.
    for z in out.iter_mut() {
        if (z.re - 1.0).abs() < 1e-15 && z.im.abs() < 1e-15 {
            *z = C64::new(1.0, 0.0);
        }
    }
    out
}

/// The name of an eigenvalue branch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// The oscillatory lean–steer mode (a complex pair at normal speeds; below the weave bifurcation
    /// the two real "pendulum" eigenvalues that merge into it carry this label too).
    Weave,
    /// The slow, non-oscillatory lean mode that becomes unstable above the capsize speed.
    Capsize,
    /// The fast, strongly damped steer mode (castering).
    Castor,
}

impl Mode {
    /// The label as written in tables.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Weave => "weave",
            Mode::Capsize => "capsize",
            Mode::Castor => "castor",
        }
    }
}

/// The eigenvalues at one speed with their mode labels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelledEigenvalues {
    /// Speed v (m/s).
    pub speed: f64,
    /// The eigenvalues (1/s), in the order of `modes`.
    pub values: [C64; 4],
    /// The branch of each eigenvalue.
    pub modes: [Mode; 4],
}

/// Labels for eigenvalues at a speed where the structure is typical: a complex pair is the weave, of the
/// real ones the most negative is the castor and the other the capsize. With four real eigenvalues
/// (below the weave bifurcation) the two largest are the weave branches; with two pairs, the one with
/// the larger real part is the weave.
pub(crate) fn reference_labels(values: &[C64; 4]) -> [Mode; 4] {
    let complex: Vec<usize> = (0..4).filter(|&i| values[i].im != 0.0).collect();
    let mut idx: Vec<usize> = (0..4).collect();
    let mut modes = [Mode::Castor; 4];
    if complex.len() == 2 {
        for &i in &complex {
            modes[i] = Mode::Weave;
        }
        let mut real: Vec<usize> = idx.into_iter().filter(|i| !complex.contains(i)).collect();
        real.sort_by(|&i, &j| values[j].re.total_cmp(&values[i].re));
        modes[real[0]] = Mode::Capsize;
        modes[real[1]] = Mode::Castor;
    } else {
        idx.sort_by(|&i, &j| values[j].re.total_cmp(&values[i].re));
        modes[idx[0]] = Mode::Weave;
        modes[idx[1]] = Mode::Weave;
        modes[idx[2]] = Mode::Capsize;
        modes[idx[3]] = Mode::Castor;
    }
    modes
}

/// Whether the eigenvalues hold exactly one complex pair (what a reference speed needs).
pub(crate) fn one_pair(e: &[C64; 4]) -> bool {
    e.iter().filter(|z| z.im > 0.0).count() == 1
}

/// The permutations of four items, for matching eigenvalues between neighbouring speeds.
pub(crate) const PERMS: [[usize; 4]; 24] = [
    [0, 1, 2, 3],
    [0, 1, 3, 2],
    [0, 2, 1, 3],
    [0, 2, 3, 1],
    [0, 3, 1, 2],
    [0, 3, 2, 1],
    [1, 0, 2, 3],
    [1, 0, 3, 2],
    [1, 2, 0, 3],
    [1, 2, 3, 0],
    [1, 3, 0, 2],
    [1, 3, 2, 0],
    [2, 0, 1, 3],
    [2, 0, 3, 1],
    [2, 1, 0, 3],
    [2, 1, 3, 0],
    [2, 3, 0, 1],
    [2, 3, 1, 0],
    [3, 0, 1, 2],
    [3, 0, 2, 1],
    [3, 1, 0, 2],
    [3, 1, 2, 0],
    [3, 2, 0, 1],
    [3, 2, 1, 0],
];

/// The cost of matching `prev` to `next` by each of [`PERMS`]: the sum of the squared distances
/// between matched eigenvalues, added in order of `prev`.
pub(crate) fn match_costs(prev: &[C64; 4], next: &[C64; 4]) -> [f64; 24] {
    let mut d = [[0.0; 4]; 4];
    for (i, row) in d.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = (next[j] - prev[i]).norm_sqr();
        }
    }
    let mut costs = [0.0; 24];
    for (c, p) in costs.iter_mut().zip(&PERMS) {
        *c = d[0][p[0]] + d[1][p[1]] + d[2][p[2]] + d[3][p[3]];
    }
    costs
}

/// The first permutation of least cost: its index in [`PERMS`] and its cost.
pub(crate) fn best_match(costs: &[f64; 24]) -> (usize, f64) {
    let mut best = (0usize, f64::INFINITY);
    for (k, &c) in costs.iter().enumerate() {
        if c < best.1 {
            best = (k, c);
        }
    }
    best
}

/// The labels `prev_modes` carried to the eigenvalues matched by permutation `k` of [`PERMS`].
pub(crate) fn permuted(k: usize, prev_modes: &[Mode; 4]) -> [Mode; 4] {
    let mut m = [Mode::Castor; 4];
    for i in 0..4 {
        m[PERMS[k][i]] = prev_modes[i];
    }
    m
}

/// Carries the labels `prev_modes` of eigenvalues `prev` (at speed `v0`) to speed `v1`, following the
/// branches continuously: the step is halved until the best matching of eigenvalues is unambiguous
/// between differently labelled branches (or a depth limit is reached).
fn carry_labels(
    cp: &CharPoly,
    v0: f64,
    prev: [C64; 4],
    prev_modes: [Mode; 4],
    v1: f64,
) -> ([C64; 4], [Mode; 4]) {
    let next = eigenvalues(cp, v1);
    carry_rec(cp, v0, prev, prev_modes, v1, next, 0)
}

/// How often a speed step may be halved while matching eigenvalues. Each halving doubles the work, so
/// the cap bounds it (2⁸ eigenvalue evaluations per step at worst) where branches coincide over a whole
/// step (degenerate designs), where no step is ever unambiguous.
const MAX_HALVINGS: u32 = 8;

/// The best matching of a step from `v0` to `v1` with these matching costs (as [`best_match`]), and
/// whether it holds whatever the labels it carries ([`carry_rec`] then stops at once): the step is
/// too short to halve, or every other permutation, not only those that label differently, costs
/// more than four times the best.
pub(crate) fn clear_for_any_labels(costs: &[f64; 24], v0: f64, v1: f64) -> (usize, bool) {
    // The least cost and the least of the others, in one pass (NaN costs count for neither, as in
    // `best_match` and `carry_rec`'s rival).
    let (mut k, mut best, mut second) = (0usize, f64::INFINITY, f64::INFINITY);
    for (j, &c) in costs.iter().enumerate() {
        if c < best {
            second = second.min(best);
            (k, best) = (j, c);
        } else {
            second = second.min(c);
        }
    }
    (k, second > 4.0 * best + 1e-24 || (v1 - v0).abs() < 1e-9)
}

/// [`clear_for_any_labels`] of the costs of matching `prev` to `next` ([`match_costs`]), the same
/// answer, but mostly without the 24 costs: every matching other than the identity (`PERMS[0]`)
/// moves at least two eigenvalues, each to another, so it costs at least the sum of the two least
/// row minima off the diagonal of the squared distances; where that bound is clear of four times
/// the identity's cost (with room for the rounding of the costs' sums), the identity is the best
/// matching and it holds whatever the labels. Elsewhere (eigenvalues that meet or cross) the costs
/// are computed.
pub(crate) fn clear_step(prev: &[C64; 4], next: &[C64; 4], v0: f64, v1: f64) -> (usize, bool) {
    let mut d = [[0.0; 4]; 4];
    for (i, row) in d.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = (next[j] - prev[i]).norm_sqr();
        }
    }
    // Summed as `match_costs` sums `PERMS[0]`, so that it is the same number.
    let identity = d[0][0] + d[1][1] + d[2][2] + d[3][3];
    let off = |i: usize| {
        let r = &d[i];
        match i {
            0 => r[1].min(r[2]).min(r[3]),
            1 => r[0].min(r[2]).min(r[3]),
            2 => r[0].min(r[1]).min(r[3]),
            _ => r[0].min(r[1]).min(r[2]),
        }
    };
    let m = [off(0), off(1), off(2), off(3)];
    let (lo, hi) = (m[0].min(m[1]), m[0].max(m[1]));
    let (lo2, hi2) = (m[2].min(m[3]), m[2].max(m[3]));
    let bound = lo.min(lo2) + lo.max(lo2).min(hi.min(hi2));
    // A cost is a sum of four non-negative terms, rounded three times: at least (1 − 4ε) times its
    // exact value; the bound's one sum is at most (1 + ε) times its own. NaN and infinite
    // distances fail the test and take the costs.
    let threshold = 4.0 * identity + 1e-24;
    if bound * (1.0 - 1e-15) > threshold {
        return (0, true);
    }
    clear_for_any_labels(&match_costs(prev, next), v0, v1)
}

pub(crate) fn carry_rec(
    cp: &CharPoly,
    v0: f64,
    prev: [C64; 4],
    prev_modes: [Mode; 4],
    v1: f64,
    next: [C64; 4],
    depth: u32,
) -> ([C64; 4], [Mode; 4]) {
    // Cost of each permutation: sum of squared distances; best and best with different labelling.
    let costs = match_costs(&prev, &next);
    let best = best_match(&costs);
    let labels_of = |k: usize| permuted(k, &prev_modes);
    let best_modes = labels_of(best.0);
    let rival = (0..24)
        .filter(|&k| labels_of(k) != best_modes)
        .map(|k| costs[k])
        .fold(f64::INFINITY, f64::min);
    let clear = rival > 4.0 * best.1 + 1e-24;
    if clear || depth >= MAX_HALVINGS || (v1 - v0).abs() < 1e-9 {
        return (next, best_modes);
    }
    let vm = 0.5 * (v0 + v1);
    let mid = eigenvalues(cp, vm);
    let (mid, mid_modes) = carry_rec(cp, v0, prev, prev_modes, vm, mid, depth + 1);
    carry_rec(cp, vm, mid, mid_modes, v1, next, depth + 1)
}

/// The eigenvalues at each of `speeds` (m/s, any order) with mode labels that follow the branches
/// continuously from a reference speed, not by sorting at each speed.
///
/// Among the speeds ≥ 0 the reference is the one with exactly one complex pair nearest to the middle
/// of their range (failing that, the highest); labels are carried from it to every other speed with
/// step halving until the matching is unambiguous.
/// Riding backwards mirrors riding forwards: p(s, −v) = p(−s, v), so the eigenvalues at −v are the
/// negatives of those at v, and each takes the label of its mirror image (the weave at −v is the
/// unstable pair −λ_weave(v)). Labels are therefore not carried through v = 0, where the branches
/// would swap names.
/// Within a speed the rows are ordered weave (positive imaginary part first), capsize, castor.
pub fn labelled_table(m: &Matrices, speeds: &[f64]) -> Vec<LabelledEigenvalues> {
    let cp = CharPoly::new(m);
    // Label |v| once for every speed, then mirror the negative ones.
    let abs: Vec<f64> = speeds.iter().map(|v| v.abs()).collect();
    let labelled = label_speeds(&cp, &abs);
    speeds
        .iter()
        .zip(labelled)
        .map(|(&v, l)| {
            if v < 0.0 {
                arrange(v, l.values.map(|z| -z), l.modes)
            } else {
                arrange(v, l.values, l.modes)
            }
        })
        .collect()
}

/// Labels the eigenvalues at `speeds` (all ≥ 0 in practice, any order) by continuation from one
/// reference speed.
fn label_speeds(cp: &CharPoly, speeds: &[f64]) -> Vec<LabelledEigenvalues> {
    if speeds.is_empty() {
        return Vec::new();
    }
    let mut order: Vec<usize> = (0..speeds.len()).collect();
    order.sort_by(|&i, &j| speeds[i].total_cmp(&speeds[j]));
    let values: Vec<[C64; 4]> = order.iter().map(|&i| eigenvalues(cp, speeds[i])).collect();
    let lo = speeds[order[0]];
    let hi = speeds[order[order.len() - 1]];
    let centre = 0.5 * (lo + hi);
    let reference = (0..order.len())
        .filter(|&k| one_pair(&values[k]))
        .min_by(|&a, &b| {
            (speeds[order[a]] - centre)
                .abs()
                .total_cmp(&(speeds[order[b]] - centre).abs())
        })
        .unwrap_or(order.len() - 1);
    let mut labelled: Vec<Option<LabelledEigenvalues>> = vec![None; speeds.len()];
    let ref_modes = reference_labels(&values[reference]);
    let mut put = |k: usize, vals: [C64; 4], modes: [Mode; 4]| {
        labelled[order[k]] = Some(LabelledEigenvalues {
            speed: speeds[order[k]],
            values: vals,
            modes,
        });
    };
    put(reference, values[reference], ref_modes);
    for dir in [1isize, -1] {
        let (mut prev, mut prev_modes) = (values[reference], ref_modes);
        let mut k = reference as isize + dir;
        while k >= 0 && (k as usize) < order.len() {
            let ku = k as usize;
            let v0 = speeds[order[(k - dir) as usize]];
            let v1 = speeds[order[ku]];
            let (vals, modes) = carry_labels(cp, v0, prev, prev_modes, v1);
            put(ku, vals, modes);
            prev = vals;
            prev_modes = modes;
            k += dir;
        }
    }
    labelled
        .into_iter()
        .map(|x| x.expect("every speed labelled"))
        .collect()
}

/// Orders one speed's eigenvalues weave, capsize, castor (positive imaginary part first in a pair).
pub(crate) fn arrange(speed: f64, vals: [C64; 4], modes: [Mode; 4]) -> LabelledEigenvalues {
    let idx = arranged_labels(&vals, &modes).unwrap_or_else(|| sorted_labels(&vals, &modes));
    LabelledEigenvalues {
        speed,
        values: idx.map(|i| vals[i]),
        modes: idx.map(|i| modes[i]),
    }
}

/// The indices of one speed's eigenvalues in the order weave, capsize, castor (positive imaginary
/// part first in a pair, then the larger real part; a stable sort).
fn sorted_labels(vals: &[C64; 4], modes: &[Mode; 4]) -> [usize; 4] {
    let mut idx = [0usize, 1, 2, 3];
    idx.sort_by(|&i, &j| {
        modes[i]
            .cmp(&modes[j])
            .then(vals[j].im.total_cmp(&vals[i].im))
            .then(vals[j].re.total_cmp(&vals[i].re))
    });
    idx
}

/// The order [`arrange`]'s sort gives labels that are the reference's permuted (two weaves, a
/// capsize and a castor, as every labelled speed has them), without sorting: the weaves by falling
/// imaginary, then real part (the lower index first on ties, as the stable sort keeps them), then
/// the capsize and the castor. `None` for other labels.
fn arranged_labels(vals: &[C64; 4], modes: &[Mode; 4]) -> Option<[usize; 4]> {
    let (mut weave, mut w) = ([0usize; 2], 0);
    let (mut capsize, mut castor) = (None, None);
    for (i, m) in modes.iter().enumerate() {
        match m {
            Mode::Weave if w < 2 => {
                weave[w] = i;
                w += 1;
            }
            Mode::Capsize if capsize.is_none() => capsize = Some(i),
            Mode::Castor if castor.is_none() => castor = Some(i),
            _ => return None,
        }
    }
    let [a, b] = weave;
    let b_first = vals[a]
        .im
        .total_cmp(&vals[b].im)
        .then(vals[a].re.total_cmp(&vals[b].re))
        .is_lt();
    let (first, second) = if b_first { (b, a) } else { (a, b) };
    Some([first, second, capsize?, castor?])
}

#[cfg(test)]
mod labelling_tests {
    use super::*;
    use crate::bike::Benchmark;

    #[test]
    fn degenerate_matrices_label_in_bounded_time() {
        // Coinciding eigenvalues over every step: no matching is ever unambiguous.
        let z = [[0.0; 2]; 2];
        let m = Matrices {
            M0: [[1.0, 0.0], [0.0, 1.0]],
            C1: z,
            K0: z,
            K2: z,
            g: 9.81,
        };
        let speeds: Vec<f64> = (0..50).map(|i| i as f64 * 0.2).collect();
        let t = labelled_table(&m, &speeds);
        assert_eq!(t.len(), 50);
    }

    #[test]
    fn arranging_without_a_sort_is_the_sort() {
        let w = [
            C64::new(-1.0, 2.0),
            C64::new(-1.0, -2.0),
            C64::new(0.5, 0.0),
            C64::new(-0.0, 0.0),
            C64::new(0.0, 0.0),
            C64::new(-3.0, 0.0),
        ];
        let reference = [Mode::Weave, Mode::Weave, Mode::Capsize, Mode::Castor];
        for (k, perm) in PERMS.iter().enumerate() {
            let modes = permuted(k, &reference);
            for a in 0..w.len() {
                for b in 0..w.len() {
                    for c in 0..w.len() {
                        let vals = [w[a], w[b], w[c], w[(a + b + c) % w.len()]];
                        let fast = arranged_labels(&vals, &modes).expect("the reference's labels");
                        assert_eq!(fast, sorted_labels(&vals, &modes), "{perm:?} {vals:?}");
                    }
                }
            }
        }
        let odd = [Mode::Weave, Mode::Capsize, Mode::Capsize, Mode::Castor];
        assert!(arranged_labels(&[C64::new(1.0, 0.0); 4], &odd).is_none());
        assert!(arranged_labels(&[C64::new(1.0, 0.0); 4], &[Mode::Weave; 4]).is_none());
    }

    /// The bound of `clear_step` decides as the 24 costs do, on steps near and far from meeting
    /// eigenvalues and on values that are not numbers.
    #[test]
    fn clear_step_is_the_costs_decision() {
        let m = Matrices::from_benchmark(&Benchmark::meijaard2007());
        let cp = CharPoly::new(&m);
        let mut checked = 0;
        for i in 0..20_000 {
            let v0 = i as f64 * 5e-4;
            for h in [1e-9, 1e-6, 1e-4, 1e-2, 0.3] {
                let (a, b) = (eigenvalues(&cp, v0), eigenvalues(&cp, v0 + h));
                let want = clear_for_any_labels(&match_costs(&a, &b), v0, v0 + h);
                assert_eq!(clear_step(&a, &b, v0, v0 + h), want, "{v0} + {h}");
                let swapped = [b[1], b[0], b[3], b[2]];
                let want = clear_for_any_labels(&match_costs(&a, &swapped), v0, v0 + h);
                assert_eq!(clear_step(&a, &swapped, v0, v0 + h), want, "{v0} + {h}");
                checked += 1;
            }
        }
        assert_eq!(checked, 100_000);
        let z = C64::new(0.0, 0.0);
        for bad in [f64::NAN, f64::INFINITY, -f64::INFINITY, 1e300] {
            for k in 0..4 {
                let mut a = [
                    C64::new(1.0, 0.0),
                    C64::new(2.0, 0.0),
                    z,
                    C64::new(-5.0, 1.0),
                ];
                let b = a;
                a[k].re = bad;
                for (p, q) in [(a, b), (b, a), (a, a)] {
                    let want = clear_for_any_labels(&match_costs(&p, &q), 1.0, 1.1);
                    assert_eq!(clear_step(&p, &q, 1.0, 1.1), want, "{p:?} {q:?}");
                }
            }
        }
    }

    #[test]
    fn backwards_mirrors_forwards() {
        let m = Matrices::from_benchmark(&Benchmark::meijaard2007());
        let t = labelled_table(&m, &[-5.0, 5.0]);
        for k in 0..4 {
            assert_eq!(t[0].modes[k], t[1].modes[k]);
        }
        let weave_back: Vec<C64> = (0..4)
            .filter(|&k| t[0].modes[k] == Mode::Weave)
            .map(|k| t[0].values[k])
            .collect();
        assert!(
            weave_back.iter().all(|z| z.im != 0.0 && z.re > 0.0),
            "{weave_back:?}"
        );
    }
}
