//! The weave period and the lean–steer phase lag at a speed, from the weave eigenvalue and its
//! eigenvector (the seed's appendix "Calculation of weave frequency and steer-lean phase lag from
//! eigenvalues and eigenvectors").
//!
//! For the weave eigenvalue λ = α + iω (ω > 0) with eigenvector x, the motion Re(x e^{λt}) has each
//! coordinate |x_k| e^{αt} cos(ωt + arg x_k): the period is 2π/ω and the steer angle's phase
//! relative to the lean angle's is arg(δ/φ) of the eigenvector (the rates have the same ratio). The
//! phase lag is its negative, −arg(δ/φ) in (−π, π]: **positive when the steer lags the lean**, in the
//! benchmark convention (lean and steer right positive; the seed's JBike6 numbers have the steer's
//! sign flipped, which it undoes by hand).

use crate::eigen::{self, C64, Mode};
use crate::linear::Matrices;

/// The weave at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weave {
    /// The weave eigenvalue with positive imaginary part (1/s).
    pub eigenvalue: C64,
    /// Its eigenvector, [φ, δ, φ̇, δ̇], largest component 1 ([`eigen::eigenvector`]).
    pub eigenvector: [C64; 4],
    /// The period 2π/Im λ (s).
    pub period: f64,
    /// The phase lag of the steer behind the lean, −arg(δ/φ) (rad, in (−π, π]; positive: the steer
    /// lags).
    pub phase_lag: f64,
}

/// The weave at speed `v` (m/s): `None` where no eigenvalue pair is labelled weave with a non-zero
/// imaginary part (below the weave's bifurcation the two weave eigenvalues are real, and a pair made
/// of other branches is not the weave), or where the eigenvector's lean component is zero.
pub fn weave(m: &Matrices, v: f64) -> Option<Weave> {
    let row = eigen::labelled_table(m, &[v]).pop()?;
    let lambda = (0..4)
        .filter(|&k| row.modes[k] == Mode::Weave)
        .map(|k| row.values[k])
        .find(|z| z.im > 0.0)?;
    let x = eigen::eigenvector(m, v, lambda);
    if x[0] == C64::new(0.0, 0.0) {
        return None;
    }
    let ratio = x[1] / x[0];
    Some(Weave {
        eigenvalue: lambda,
        eigenvector: x,
        period: std::f64::consts::TAU / lambda.im,
        phase_lag: -ratio.arg() + 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::benchmark::Benchmark;

    #[test]
    fn none_below_the_weave_bifurcation() {
        let m = Matrices::from_benchmark(&Benchmark::meijaard2007());
        assert!(weave(&m, 0.0).is_none());
        assert!(weave(&m, 0.5).is_none());
        let w = weave(&m, 4.6).unwrap();
        assert!(w.eigenvalue.im > 0.0 && w.period > 0.0);
        // Backwards: the mirror image, a growing weave of the same period.
        let b = weave(&m, -4.6).unwrap();
        assert!(
            (b.period - w.period).abs() < 1e-12 * w.period,
            "{b:?} {w:?}"
        );
    }
}
