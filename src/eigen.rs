//! Eigenvalues and eigenvectors at a speed, and mode labels tracked over speed.
//!
//! The eigenvalues are the roots of the characteristic quartic
//! det(M0 s² + v C1 s + g K0 + v² K2) = a4 s⁴ + a3 s³ + a2 s² + a1 s + a0 (`DESIGN.md` §3), found in closed
//! form (Ferrari's resolvent cubic) and polished by Newton's method on the quartic itself, so simple
//! eigenvalues are accurate to a few units in the last place. No iterative eigen-solver is involved, so
//! nothing can fail to converge. Eigenvectors are the null vectors of the 2×2 complex matrix
//! M0 s² + v C1 s + g K0 + v² K2, in state order [φ, δ, φ̇, δ̇], scaled so the component of largest
//! magnitude is exactly 1 (as JBike6 prints them).

use crate::linear::Matrices;
use crate::stability::CharPoly;
use nalgebra::Complex;
use serde::Serialize;

/// A complex number (rad/s for eigenvalues: real part the growth rate 1/s, imaginary part the frequency).
pub type C64 = Complex<f64>;

/// The eigenvalues at speed `v` (m/s) of the bicycle with characteristic polynomial `cp`,
/// complex pairs adjacent (positive imaginary part first), otherwise in descending real part.
pub fn eigenvalues(cp: &CharPoly, v: f64) -> [C64; 4] {
    let mut r = quartic_roots(cp.coefficients(v));
    sort_roots(&mut r);
    r
}

/// Orders roots by descending real part, a conjugate pair with the positive imaginary part first.
fn sort_roots(r: &mut [C64; 4]) {
    r.sort_by(|x, y| y.re.total_cmp(&x.re).then(y.im.total_cmp(&x.im)));
}

/// The roots of `a[4] s⁴ + a[3] s³ + a[2] s² + a[1] s + a[0]` (`a[4] ≠ 0`).
///
/// Real roots have an imaginary part of exactly zero and complex roots come in exact conjugate pairs.
pub fn quartic_roots(a: [f64; 5]) -> [C64; 4] {
    let inv = 1.0 / a[4];
    let (b, c, d, e) = (a[3] * inv, a[2] * inv, a[1] * inv, a[0] * inv);
    // Depressed quartic y⁴ + p y² + q y + r = 0 with s = y − b/4.
    let b4 = 0.25 * b;
    let b4s = b4 * b4;
    let p = c - 6.0 * b4s;
    let q = d - 2.0 * c * b4 + 8.0 * b4s * b4;
    let r = e - d * b4 + c * b4s - 3.0 * b4s * b4s;

    let mut roots = [C64::new(0.0, 0.0); 4];
    // Resolvent: (y² + m)² = (2m − p) y² − q y + (m² − r) is a perfect square when
    // 8m³ − 4p m² − 8r m + 4pr − q² = 0; its largest root has 2m − p ≥ 0.
    let m = largest_cubic_root(-0.5 * p, -r, 0.5 * p * r - 0.125 * q * q);
    let alpha2 = 2.0 * m - p;
    let scale = p.abs().max(r.abs().sqrt()).max(f64::MIN_POSITIVE);
    if alpha2 > 1e-12 * scale {
        let alpha = alpha2.sqrt();
        let k = q / (2.0 * alpha);
        let (r1, r2) = quadratic_complex(-alpha, m + k);
        let (r3, r4) = quadratic_complex(alpha, m - k);
        roots = [r1, r2, r3, r4];
    } else {
        // q ≈ 0: biquadratic y⁴ + p y² + r = 0.
        let (z1, z2) = quadratic_complex(p, r);
        let mut i = 0;
        for z in [z1, z2] {
            let w = z.sqrt();
            roots[i] = w;
            roots[i + 1] = -w;
            i += 2;
        }
    }
    for x in roots.iter_mut() {
        *x -= b4;
    }
    polish(&a, &mut roots);
    roots
}

/// The roots of the monic quadratic `y² + bb y + cc`, real ones with zero imaginary part.
fn quadratic_complex(bb: f64, cc: f64) -> (C64, C64) {
    let disc = bb * bb - 4.0 * cc;
    if disc >= 0.0 {
        let qq = -0.5 * (bb + disc.sqrt().copysign(bb));
        if qq == 0.0 {
            return (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
        }
        (C64::new(qq, 0.0), C64::new(cc / qq, 0.0))
    } else {
        let re = -0.5 * bb;
        let im = 0.5 * (-disc).sqrt();
        (C64::new(re, im), C64::new(re, -im))
    }
}

/// The largest real root of the monic cubic `x³ + a x² + b x + c`.
fn largest_cubic_root(a: f64, b: f64, c: f64) -> f64 {
    let a3 = a / 3.0;
    let pp = b - a * a3;
    let qq = 2.0 * a3 * a3 * a3 - a3 * b + c;
    let disc = 0.25 * qq * qq + pp * pp * pp / 27.0;
    let t = if disc > 0.0 {
        let s = disc.sqrt();
        let big = -(0.5 * qq + s.copysign(qq)).cbrt();
        if big == 0.0 {
            0.0
        } else {
            big - pp / (3.0 * big)
        }
    } else if pp == 0.0 {
        0.0
    } else {
        let rad = (-pp / 3.0).sqrt();
        let cos_phi = (-0.5 * qq / (rad * rad * rad)).clamp(-1.0, 1.0);
        2.0 * rad * (cos_phi.acos() / 3.0).cos()
    };
    let mut x = t - a3;
    // Two Newton steps on the cubic itself, kept only where they improve the residual.
    for _ in 0..2 {
        let f = ((x + a) * x + b) * x + c;
        let df = (3.0 * x + 2.0 * a) * x + b;
        if df == 0.0 {
            break;
        }
        let nx = x - f / df;
        let nf = ((nx + a) * nx + b) * nx + c;
        if nf.abs() < f.abs() {
            x = nx;
        } else {
            break;
        }
    }
    x
}

/// The most Newton steps spent polishing one root (each is kept only while it lowers the residual).
const POLISH_STEPS: usize = 12;

/// Newton polishing of each root on the quartic itself; a step is kept only if it lowers the residual.
/// Real roots stay real and complex roots are re-paired as exact conjugates.
fn polish(a: &[f64; 5], roots: &mut [C64; 4]) {
    // Pair each root of negative imaginary part with its partner before polishing: the root of positive
    // imaginary part closest to its conjugate (the closed form gives exact conjugates).
    let mut partner = [None; 4];
    for i in 0..4 {
        if roots[i].im < 0.0 {
            let target = roots[i].conj();
            partner[i] = (0..4).filter(|&j| roots[j].im > 0.0).min_by(|&j, &k| {
                (roots[j] - target)
                    .norm()
                    .total_cmp(&(roots[k] - target).norm())
            });
        }
    }
    for x in roots.iter_mut() {
        if x.im < 0.0 {
            continue;
        }
        // A simple root needs one or two steps and then stops improving; near a double root Newton
        // only halves the error each step, so the closed form's sqrt(eps)-size error there needs more.
        for _ in 0..POLISH_STEPS {
            let (f, df) = eval_complex(a, *x);
            if f.norm_sqr() == 0.0 || df.norm_sqr() == 0.0 {
                break;
            }
            let mut nx = *x - f / df;
            if x.im == 0.0 {
                nx.im = 0.0;
            } else if nx.im < 0.0 {
                // Near a double real root a step can cross the real axis; the conjugate is an equally
                // good root and keeps this member of the pair in the upper half plane.
                nx = nx.conj();
            }
            let (nf, _) = eval_complex(a, nx);
            if nf.norm_sqr() < f.norm_sqr() {
                *x = nx;
            } else {
                break;
            }
        }
    }
    // Restore exact conjugates for the pairs (the negative member takes the polished positive one).
    for i in 0..4 {
        if let Some(j) = partner[i] {
            roots[i] = roots[j].conj();
        }
    }
}

/// The quartic and its derivative at a complex point.
fn eval_complex(a: &[f64; 5], x: C64) -> (C64, C64) {
    let mut p = C64::new(a[4], 0.0);
    let mut dp = C64::new(0.0, 0.0);
    for k in (0..4).rev() {
        dp = dp * x + p;
        p = p * x + a[k];
    }
    (p, dp)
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
fn reference_labels(values: &[C64; 4]) -> [Mode; 4] {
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

/// The permutations of four items, for matching eigenvalues between neighbouring speeds.
const PERMS: [[usize; 4]; 24] = [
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

fn carry_rec(
    cp: &CharPoly,
    v0: f64,
    prev: [C64; 4],
    prev_modes: [Mode; 4],
    v1: f64,
    next: [C64; 4],
    depth: u32,
) -> ([C64; 4], [Mode; 4]) {
    // Cost of each permutation: sum of squared distances; best and best with different labelling.
    let mut best = (f64::INFINITY, 0usize);
    let mut costs = [0.0; 24];
    for (k, perm) in PERMS.iter().enumerate() {
        let c: f64 = (0..4).map(|i| (next[perm[i]] - prev[i]).norm_sqr()).sum();
        costs[k] = c;
        if c < best.0 {
            best = (c, k);
        }
    }
    let labels_of = |k: usize| {
        let mut m = [Mode::Castor; 4];
        for i in 0..4 {
            m[PERMS[k][i]] = prev_modes[i];
        }
        m
    };
    let best_modes = labels_of(best.1);
    let rival = (0..24)
        .filter(|&k| labels_of(k) != best_modes)
        .map(|k| costs[k])
        .fold(f64::INFINITY, f64::min);
    let clear = rival > 4.0 * best.0 + 1e-24;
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
    let one_pair = |e: &[C64; 4]| e.iter().filter(|z| z.im > 0.0).count() == 1;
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
fn arrange(speed: f64, vals: [C64; 4], modes: [Mode; 4]) -> LabelledEigenvalues {
    let mut idx = [0usize, 1, 2, 3];
    idx.sort_by(|&i, &j| {
        modes[i]
            .cmp(&modes[j])
            .then(vals[j].im.total_cmp(&vals[i].im))
            .then(vals[j].re.total_cmp(&vals[i].re))
    });
    LabelledEigenvalues {
        speed,
        values: idx.map(|i| vals[i]),
        modes: idx.map(|i| modes[i]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_roots(expect: [C64; 4]) {
        // Build the monic quartic from its roots.
        let mut c = [
            C64::new(1.0, 0.0),
            C64::new(0.0, 0.0),
            C64::new(0.0, 0.0),
            C64::new(0.0, 0.0),
            C64::new(0.0, 0.0),
        ];
        // c holds descending coefficients of the product so far.
        let mut deg = 0;
        for r in expect {
            deg += 1;
            for k in (1..=deg).rev() {
                c[k] -= r * c[k - 1];
            }
        }
        let a = [c[4].re, c[3].re, c[2].re, c[1].re, c[0].re];
        let mut got = quartic_roots(a);
        let mut want = expect;
        sort_roots(&mut got);
        sort_roots(&mut want);
        for (g, w) in got.iter().zip(want) {
            assert!(
                (g - w).norm() < 1e-12 * (1.0 + w.norm()),
                "{got:?} vs {want:?}"
            );
        }
    }

    #[test]
    fn quartic_roots_of_known_products() {
        let c = |re, im| C64::new(re, im);
        check_roots([c(1.0, 0.0), c(2.0, 0.0), c(-3.0, 0.0), c(-24.0, 0.0)]);
        check_roots([c(0.4, 3.0), c(0.4, -3.0), c(-1.4, 0.0), c(-12.1, 0.0)]);
        check_roots([c(0.4, 3.0), c(0.4, -3.0), c(-1.0, 0.5), c(-1.0, -0.5)]);
        check_roots([c(0.0, 0.0), c(0.16, 0.0), c(-3.7, 10.9), c(-3.7, -10.9)]);
        check_roots([c(5.5, 0.0), c(-5.5, 0.0), c(3.1, 0.0), c(-3.1, 0.0)]);
        check_roots([c(0.0, 2.0), c(0.0, -2.0), c(0.0, 1.0), c(0.0, -1.0)]);
    }

    #[test]
    fn largest_cubic_root_three_real() {
        // (x - 1)(x - 2)(x + 3) = x³ - 7x + 6
        assert!((largest_cubic_root(0.0, -7.0, 6.0) - 2.0).abs() < 1e-14);
        // (x - 5)(x² + 1) = x³ - 5x² + x - 5
        assert!((largest_cubic_root(-5.0, 1.0, -5.0) - 5.0).abs() < 1e-14);
    }

    #[test]
    fn nearly_real_pair_keeps_exact_conjugates() {
        // The quartic of a design at a double-root speed, where the closed form gives a complex pair
        // with an imaginary part of about 1e-7: Newton polishing used to step the upper member across
        // the real axis, leaving two roots of negative imaginary part and no exact conjugates.
        let a = [
            -4532.558886137357,
            17133.366465461193,
            -16564.441470082063,
            582.9002142426056,
            220.59363274780304,
        ];
        let r = quartic_roots(a);
        for z in r {
            assert!(
                z.im == 0.0 || r.contains(&z.conj()),
                "{z} has no exact conjugate in {r:?}"
            );
            let (f, _) = eval_complex(&a, z);
            assert!(f.norm() < 1e-9, "|p({z})| = {}", f.norm());
        }
        assert_eq!(
            r.iter().filter(|z| z.im > 0.0).count(),
            r.iter().filter(|z| z.im < 0.0).count()
        );
    }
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
