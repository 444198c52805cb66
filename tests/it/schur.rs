//! The independent eigenvalue computation the property tests compare the engine with.
//!
//! The eigenvalues of the 4×4 state matrix
//!
//!     A(v) = [[0, I], [−M0⁻¹ (g K0 + v² K2), −M0⁻¹ v C1]]
//!
//! by nalgebra's real Schur decomposition. It shares nothing with the engine beyond the matrices M0,
//! C1, K0, K2 (which `tests/it/benchmark.rs` checks against the published values): no characteristic
//! polynomial, no Routh–Hurwitz conditions, no closed-form quartic.
//!
//! Only `Schur::try_new` with an iteration cap is used: the uncapped `Schur::new` (and the matrix's own
//! `complex_eigenvalues`) iterate forever on some inputs.

use nalgebra::{Matrix2, Matrix4, Schur};
use whipple::eigen::C64;
use whipple::linear::Matrices;

/// The state matrix A(v) of the first-order form of the equations, state order [φ, δ, φ̇, δ̇].
pub fn state_matrix(m: &Matrices, v: f64) -> Option<Matrix4<f64>> {
    let mm = Matrix2::new(m.M0[0][0], m.M0[0][1], m.M0[1][0], m.M0[1][1]);
    let minv = mm.try_inverse()?;
    let k = Matrix2::new(
        m.g * m.K0[0][0] + v * v * m.K2[0][0],
        m.g * m.K0[0][1] + v * v * m.K2[0][1],
        m.g * m.K0[1][0] + v * v * m.K2[1][0],
        m.g * m.K0[1][1] + v * v * m.K2[1][1],
    );
    let c = Matrix2::new(
        v * m.C1[0][0],
        v * m.C1[0][1],
        v * m.C1[1][0],
        v * m.C1[1][1],
    );
    let lower_left = -(minv * k);
    let lower_right = -(minv * c);
    let mut a = Matrix4::zeros();
    a[(0, 2)] = 1.0;
    a[(1, 3)] = 1.0;
    for i in 0..2 {
        for j in 0..2 {
            a[(2 + i, j)] = lower_left[(i, j)];
            a[(2 + i, 2 + j)] = lower_right[(i, j)];
        }
    }
    Some(a)
}

/// The eigenvalues of A(v) and the max-norm of A(v), from the capped real Schur decomposition;
/// `None` where M0 is singular or the decomposition does not converge.
pub fn schur(m: &Matrices, v: f64) -> Option<([C64; 4], f64)> {
    let a = state_matrix(m, v)?;
    let norm = a.amax();
    let s = Schur::try_new(a, 1e-14, 10_000)?;
    let e = s.complex_eigenvalues();
    let out = [e[0], e[1], e[2], e[3]];
    out.iter()
        .all(|z| z.re.is_finite() && z.im.is_finite())
        .then_some((out, norm))
}

/// The largest real part of `e`.
pub fn max_re(e: &[C64; 4]) -> f64 {
    e.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max)
}
