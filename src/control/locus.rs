//! The root locus of a proportional feedback u = −k·y from the output of a transfer function to its
//! input (the seed's example: the lean angle fed back to the steer torque, MATLAB's `rlocus`): the
//! closed-loop poles are the roots of den(s) + k·num(s), an exact polynomial whose roots come in
//! closed form (the quartic of [`crate::poly`] for the torque inputs, a quadratic for case A).
//!
//! At k = 0 they are the open-loop poles; as |k| → ∞ as many branches as the numerator's degree end
//! at the zeros and the others leave for infinity. [`gains`] gives k log-spaced on both signs;
//! [`root_locus`] follows the branches along a list of gains (each gain's roots matched to the
//! previous gain's by the nearest assignment), so a branch can be drawn as a line.

use super::{C64, TransferFunction, roots_of};
use crate::poly::{quartic_roots, sort_roots};

/// The closed-loop characteristic polynomial den(s) + k·num(s), ascending coefficients.
pub fn closed_loop_polynomial(tf: &TransferFunction, k: f64) -> Vec<f64> {
    let n = tf.denominator.len().max(tf.numerator.len());
    (0..n)
        .map(|i| {
            let d = tf.denominator.get(i).copied().unwrap_or(0.0);
            let u = tf.numerator.get(i).copied().unwrap_or(0.0);
            k.mul_add(u, d)
        })
        .collect()
}

/// The closed-loop poles of u = −k·y: the roots of den(s) + k·num(s) (as many as its degree: a
/// gain that cancels the leading coefficient loses a root to infinity).
pub fn closed_loop_poles(tf: &TransferFunction, k: f64) -> Vec<C64> {
    let p = closed_loop_polynomial(tf, k);
    let high = p.iter().rposition(|&c| c != 0.0);
    match high {
        Some(4) => {
            let mut r = quartic_roots([p[0], p[1], p[2], p[3], p[4]]);
            sort_roots(&mut r);
            r.to_vec()
        }
        Some(h) if h <= 2 => roots_of(&p),
        Some(_) => {
            // Degree 3 (a rate output whose leading term cancels): a root at infinity, the others of
            // the cubic as the quartic's roots of s·p(s) less the one at 0.
            let mut r = quartic_roots([0.0, p[0], p[1], p[2], p[3]]);
            sort_roots(&mut r);
            let zero = r
                .iter()
                .enumerate()
                .min_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
                .map_or(0, |(i, _)| i);
            r.iter()
                .enumerate()
                .filter(|&(i, _)| i != zero)
                .map(|(_, z)| *z)
                .collect()
        }
        None => Vec::new(),
    }
}

/// `count` gains log-spaced from `k_min` to `k_max` in magnitude (both positive), on both signs:
/// −k_max … −k_min, then k_min … k_max; 0 is not among them (its poles are the open loop's).
pub fn gains(k_min: f64, k_max: f64, count: usize) -> Vec<f64> {
    let n = count.max(2);
    let (a, b) = (k_min.ln(), k_max.ln());
    let pos: Vec<f64> = (0..n)
        .map(|i| (a + (b - a) * (i as f64 / (n - 1) as f64)).exp())
        .collect();
    pos.iter()
        .rev()
        .map(|k| -k)
        .chain(pos.iter().copied())
        .collect()
}

/// One branch's closed-loop poles along a list of gains.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// The pole at each gain of the list.
    pub poles: Vec<C64>,
}

/// The closed-loop poles at each of `gains` (ascending within each sign: the list of [`gains`] or
/// one of its halves), followed as branches: the poles of each gain are matched to those of the
/// previous gain by the assignment of least total distance. Each sign starts from the open-loop
/// poles (k = 0), so the positive half is matched from them and the negative half from them too.
pub fn root_locus(tf: &TransferFunction, gains: &[f64]) -> (Vec<Branch>, Vec<Branch>) {
    let start: Vec<C64> = closed_loop_poles(tf, 0.0);
    let follow = |ks: &mut dyn Iterator<Item = f64>| -> Vec<Branch> {
        let mut branches: Vec<Branch> = start.iter().map(|p| Branch { poles: vec![*p] }).collect();
        for k in ks {
            let roots = closed_loop_poles(tf, k);
            let prev: Vec<C64> = branches.iter().map(|b| *b.poles.last().unwrap()).collect();
            let order = nearest_assignment(&prev, &roots);
            for (b, j) in branches.iter_mut().zip(order) {
                // A root lost to infinity (degree dropped) ends its branch where it was.
                let z = j.map_or(*b.poles.last().unwrap(), |j| roots[j]);
                b.poles.push(z);
            }
        }
        branches
    };
    let mut neg = gains
        .iter()
        .copied()
        .filter(|k| *k < 0.0)
        .collect::<Vec<_>>();
    neg.sort_by(|a, b| b.total_cmp(a));
    let pos: Vec<f64> = gains.iter().copied().filter(|k| *k > 0.0).collect();
    (follow(&mut pos.into_iter()), follow(&mut neg.into_iter()))
}

/// For each of `prev`, the index of the root of `next` it moves to (all permutations tried: at most
/// 4! of them), `None` for those left without one.
fn nearest_assignment(prev: &[C64], next: &[C64]) -> Vec<Option<usize>> {
    let n = prev.len();
    let mut best: (f64, Vec<Option<usize>>) = (f64::INFINITY, vec![None; n]);
    let mut perm: Vec<Option<usize>> = (0..n).map(|i| (i < next.len()).then_some(i)).collect();
    permute(&mut perm, 0, &mut |p| {
        let cost: f64 = p
            .iter()
            .zip(prev)
            .map(|(j, z)| j.map_or(0.0, |j| (next[j] - z).norm_sqr()))
            .sum();
        if cost < best.0 {
            best = (cost, p.to_vec());
        }
    });
    best.1
}

fn permute(p: &mut [Option<usize>], k: usize, f: &mut dyn FnMut(&[Option<usize>])) {
    if k == p.len() {
        f(p);
        return;
    }
    for i in k..p.len() {
        p.swap(k, i);
        permute(p, k + 1, f);
        p.swap(k, i);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::benchmark::Benchmark;
    use crate::control::{Input, Output, eval_poly, transfer_function};
    use crate::linear::Matrices;

    #[test]
    fn the_poles_solve_the_closed_loop_polynomial() {
        let m = Matrices::from_benchmark(&Benchmark::meijaard2007());
        for (input, output) in [
            (Input::SteerTorque, Output::Lean),
            (Input::SteerTorque, Output::SteerRate),
            (Input::SteerAngle, Output::Lean),
        ] {
            let tf = transfer_function(&m, 4.6, input, output).unwrap();
            for k in [-30.0, -1.0, 0.0, 0.5, 12.0, 1e3] {
                let p = closed_loop_polynomial(&tf, k);
                let size: f64 = p.iter().map(|c| c.abs()).sum();
                for z in closed_loop_poles(&tf, k) {
                    let r = eval_poly(&p, z).norm();
                    assert!(r < 1e-11 * size * (1.0 + z.norm()).powi(4), "{k}: {z} {r}");
                }
            }
        }
    }

    #[test]
    fn branches_start_at_the_poles() {
        let m = Matrices::from_benchmark(&Benchmark::meijaard2007());
        let tf = transfer_function(&m, 1.0, Input::SteerTorque, Output::Lean).unwrap();
        let (pos, neg) = root_locus(&tf, &gains(1e-3, 1e3, 50));
        assert_eq!(pos.len(), 4);
        assert_eq!(neg.len(), 4);
        for b in pos.iter().chain(&neg) {
            assert_eq!(b.poles.len(), 51);
            assert!((b.poles[1] - b.poles[0]).norm() < 0.05);
        }
    }
}
