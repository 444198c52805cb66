//! The nonlinear model linearized at upright, straight-ahead motion by automatic differentiation
//! (the Jacobian of its right-hand side from [`crate::dual::Dual`] numbers, no finite differences),
//! its eigenvalues, and their comparison with the linear engine's: the check of the seed's appendix
//! ("Eigenvalues from non-linear equations"), which used finite differences and found differences up
//! to 1.5e-5 1/s near the capsize speed.

use super::{Lost, Whipple};
use crate::charpoly::CharPoly;
use crate::poly::{C64, quartic_roots, sort_roots};

/// The state matrix of (φ, δ, φ̇, δ̇) of the nonlinear model linearized at upright, straight-ahead
/// motion at speed `v` (m/s).
pub fn state_matrix(model: &Whipple, v: f64) -> Result<[[f64; 4]; 4], Lost> {
    let [a, b] = model.upright_jacobian(v)?;
    Ok([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0], a, b])
}

/// The eigenvalues of [`state_matrix`] (1/s): the roots of its characteristic quartic
/// det(s² I − s B − A), A and B the Jacobian's blocks, in closed form as the linear engine finds
/// its own, sorted as [`sort_roots`] does.
pub fn eigenvalues(model: &Whipple, v: f64) -> Result<[C64; 4], Lost> {
    let [j0, j1] = model.upright_jacobian(v)?;
    let a = [[j0[0], j0[1]], [j1[0], j1[1]]];
    let b = [[j0[2], j0[3]], [j1[2], j1[3]]];
    let coefficients = [
        a[0][0] * a[1][1] - a[0][1] * a[1][0],
        a[0][0] * b[1][1] + a[1][1] * b[0][0] - b[0][1] * a[1][0] - a[0][1] * b[1][0],
        b[0][0] * b[1][1] - a[0][0] - a[1][1] - b[0][1] * b[1][0],
        -(b[0][0] + b[1][1]),
        1.0,
    ];
    let mut roots = quartic_roots(coefficients);
    sort_roots(&mut roots);
    Ok(roots)
}

/// The largest distance between two sets of four eigenvalues, paired so that it is least (over
/// the 24 pairings), each distance divided by `scale(the linear eigenvalue)`; NaN where an
/// eigenvalue of either set is NaN (which no pairing brings close, and which `f64::max` would
/// otherwise drop, calling the sets equal).
pub fn distance(a: &[C64; 4], b: &[C64; 4], scale: impl Fn(C64) -> f64) -> f64 {
    if a.iter().chain(b).any(|z| z.re.is_nan() || z.im.is_nan()) {
        return f64::NAN;
    }
    let mut best = f64::INFINITY;
    let mut perm = [0usize, 1, 2, 3];
    permutations(&mut perm, 0, &mut |p| {
        let d = (0..4)
            .map(|i| (a[i] - b[p[i]]).norm() / scale(b[p[i]]))
            .fold(0.0f64, f64::max);
        best = best.min(d);
    });
    best
}

fn permutations(p: &mut [usize; 4], k: usize, f: &mut impl FnMut(&[usize; 4])) {
    if k == 4 {
        f(p);
        return;
    }
    for i in k..4 {
        p.swap(k, i);
        permutations(p, k + 1, f);
        p.swap(k, i);
    }
}

/// One speed of the check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Compared {
    /// The speed v (m/s).
    pub speed: f64,
    /// The nonlinear model's linearized eigenvalues (1/s).
    pub nonlinear: [C64; 4],
    /// The linear engine's (1/s).
    pub linear: [C64; 4],
    /// Their largest difference, paired as [`distance`] pairs them (1/s).
    pub difference: f64,
}

/// Where [`compare`] stopped: the speed at which the nonlinear model has no motion, and why.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("the nonlinear model at {speed} m/s")]
pub struct LostAt {
    /// The speed (m/s).
    pub speed: f64,
    /// Why.
    #[source]
    pub reason: Lost,
}

/// The check at each of `speeds`: both methods' eigenvalues and their difference.
///
/// # Errors
/// [`LostAt`] at the first speed where the nonlinear model has no motion.
pub fn compare(model: &Whipple, cp: &CharPoly, speeds: &[f64]) -> Result<Vec<Compared>, LostAt> {
    speeds
        .iter()
        .map(|&v| {
            let nonlinear = eigenvalues(model, v).map_err(|reason| LostAt { speed: v, reason })?;
            let linear = cp.eigenvalues(v);
            Ok(Compared {
                speed: v,
                nonlinear,
                linear,
                difference: distance(&nonlinear, &linear, |_| 1.0),
            })
        })
        .collect()
}

/// The speed of `rows` with the largest difference, a NaN difference counting as the largest (the
/// first such); `None` for no rows.
pub fn largest(rows: &[Compared]) -> Option<&Compared> {
    let mut worst: Option<&Compared> = None;
    for r in rows {
        let larger = match worst {
            None => true,
            Some(w) => {
                !w.difference.is_nan() && (r.difference.is_nan() || r.difference > w.difference)
            }
        };
        if larger {
            worst = Some(r);
        }
    }
    worst
}
