//! Eigenvalues and eigenvectors at a speed, and mode labels tracked over speed.
//!
//! The eigenvalues are the roots of the characteristic quartic det(M0 s² + v C1 s + g K0 + v² K2) =
//! a4 s⁴ + a3 s³ + a2 s² + a1 s + a0 (the README's "What `whipple analyze` prints"), found in
//! closed form (Ferrari's resolvent cubic) and polished by Newton's method on the quartic itself,
//! so simple eigenvalues are accurate to a few units in the last place. No iterative eigen-solver
//! is involved, so nothing can fail to converge. Eigenvectors are the null vectors of the 2×2
//! complex matrix M0 s² + v C1 s + g K0 + v² K2, in state order [φ, δ, φ̇, δ̇], scaled so the
//! component of largest magnitude is exactly 1 (as JBike6 prints them).

use crate::charpoly::CharPoly;
use crate::linear::Matrices;
use serde::Serialize;

pub use crate::poly::C64;

mod labels;
mod stream;

pub use labels::LabelMap;
pub use stream::{LabelStream, Speeds};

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
    let mut out = state.map(|z| plus_zero(z / big));
    // The largest component is 1 exactly, not 1 ± rounding.
    for z in out.iter_mut() {
        if (z.re - 1.0).abs() < 1e-15 && z.im.abs() < 1e-15 {
            *z = C64::new(1.0, 0.0);
        }
    }
    out
}

/// The name of an eigenvalue branch ([`labels`] says how each is given).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Mode {
    /// The oscillatory lean–steer mode (a complex pair at normal speeds; below the weave bifurcation
    /// the two real "pendulum" eigenvalues that merge into it carry this label too).
    #[serde(rename = "weave")]
    Weave,
    /// The slow, non-oscillatory lean mode that becomes unstable above the capsize speed.
    #[serde(rename = "capsize")]
    Capsize,
    /// The fast, strongly damped steer mode (castering).
    #[serde(rename = "castor")]
    Castor,
    /// A complex pair made of the capsize and the castor eigenvalues where they merge (a second
    /// oscillatory mode, as in designs without trail or gyroscopic effects).
    #[serde(rename = "capsize-castor")]
    CapsizeCastor,
    /// A complex pair made of a weave and the capsize eigenvalue.
    #[serde(rename = "weave-capsize")]
    WeaveCapsize,
    /// A complex pair made of a weave and the castor eigenvalue.
    #[serde(rename = "weave-castor")]
    WeaveCastor,
}

impl Mode {
    /// Every mode, in the order rows and columns are arranged in.
    pub const ALL: [Mode; 6] = [
        Mode::Weave,
        Mode::Capsize,
        Mode::Castor,
        Mode::CapsizeCastor,
        Mode::WeaveCapsize,
        Mode::WeaveCastor,
    ];

    /// The label as written in tables.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Weave => "weave",
            Mode::Capsize => "capsize",
            Mode::Castor => "castor",
            Mode::CapsizeCastor => "capsize-castor",
            Mode::WeaveCapsize => "weave-capsize",
            Mode::WeaveCastor => "weave-castor",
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

/// The eigenvalues at each of `speeds` (m/s, any order) with their mode labels ([`LabelMap`]): each
/// speed's labels depend on the bicycle and that speed alone, never on the other speeds of the list.
///
/// Riding backwards mirrors riding forwards: p(s, −v) = p(−s, v), so the eigenvalues at −v are the
/// negatives of those at v, and each takes the label of its mirror image (the weave at −v is the
/// unstable pair −λ_weave(v)).
/// Within a speed the rows are ordered by mode ([`Mode::ALL`]; a pair's positive imaginary part
/// first).
pub fn labelled_table(m: &Matrices, speeds: &[f64]) -> Vec<LabelledEigenvalues> {
    let cp = CharPoly::new(m);
    let vmax = speeds
        .iter()
        .map(|v| v.abs())
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let map = LabelMap::new(&cp, vmax);
    speeds.iter().map(|&v| labelled_at(&cp, &map, v)).collect()
}

/// The labelled eigenvalues at speed `v` by the labels of `map`, mirrored for a negative speed.
pub(crate) fn labelled_at(cp: &CharPoly, map: &LabelMap, v: f64) -> LabelledEigenvalues {
    let values = eigenvalues(cp, v.abs());
    let modes = map.modes(cp, v.abs(), &values);
    let sign = if v < 0.0 { -1.0 } else { 1.0 };
    arrange(v + 0.0, values.map(|z| plus_zero(z * sign)), modes)
}

/// `z` with a zero part made +0 (a negative zero, as a root on an axis or a mirror image can have,
/// would print as `-0`).
fn plus_zero(z: C64) -> C64 {
    C64::new(z.re + 0.0, z.im + 0.0)
}

/// Orders one speed's eigenvalues by mode, as [`Mode::ALL`] lists them (positive imaginary part first
/// in a pair).
pub(crate) fn arrange(speed: f64, vals: [C64; 4], modes: [Mode; 4]) -> LabelledEigenvalues {
    let idx = arranged_labels(&vals, &modes).unwrap_or_else(|| sorted_labels(&vals, &modes));
    LabelledEigenvalues {
        speed,
        values: idx.map(|i| vals[i]),
        modes: idx.map(|i| modes[i]),
    }
}

/// The indices of one speed's eigenvalues in the order of [`Mode::ALL`] (positive imaginary part
/// first in a pair, then the larger real part; a stable sort).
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

/// The order [`arrange`]'s sort gives labels of two weaves, a capsize and a castor (as most speeds
/// have them), without sorting: the weaves by falling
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
        let m = Matrices::given([[1.0, 0.0], [0.0, 1.0]], z, z, z, 9.81);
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
        let mut perms = Vec::new();
        for a in 0..4 {
            for b in 0..4 {
                for c in 0..4 {
                    if a != b && a != c && b != c {
                        perms.push([a, b, c, 6 - a - b - c]);
                    }
                }
            }
        }
        assert_eq!(perms.len(), 24);
        for perm in &perms {
            let modes = perm.map(|i| reference[i]);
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
