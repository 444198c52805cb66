//! The frequency response of a transfer function (a Bode table): its magnitude in dB and its phase in
//! degrees at s = iω, from the exact numerator and denominator.
//!
//! The magnitude and the phase modulo 360° are those of num(iω)/den(iω) evaluated directly. The
//! phase is made continuous along frequency without relying on how densely it is sampled: the sum
//! arg(lead) + Σ arg(iω − zᵢ) − Σ arg(iω − pⱼ) over the zeros and poles is continuous in ω (each
//! factor's argument on the branch its path never crosses, so it jumps only where a root lies on
//! the imaginary axis at that very ω), and each
//! sample's direct phase is moved by the multiple of 360° that brings it nearest to that sum; the
//! whole curve is then moved by a multiple of 360° so that its first sample lies in (−180°, 180°].

use super::{C64, TransferFunction, eval_poly};

/// The most frequencies of one table.
pub const MAX_FREQUENCIES: usize = 1_000_000;

/// A list of frequencies that cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrequencyError {
    /// A bound is not a finite positive number (frequencies are log-spaced).
    #[error(
        "frequency {0} rad/s: frequencies are log-spaced, so both bounds must be finite and above 0"
    )]
    NotPositive(f64),
    /// FROM ≥ TO with more than one frequency, or FROM ≠ TO with one.
    #[error(
        "FROM = {from}, TO = {to}, COUNT = {count}: need FROM < TO with COUNT >= 2, or FROM = TO with COUNT = 1"
    )]
    Empty {
        /// The lowest frequency (rad/s).
        from: f64,
        /// The highest frequency (rad/s).
        to: f64,
        /// The number of frequencies.
        count: usize,
    },
    /// COUNT is 0 or above [`MAX_FREQUENCIES`].
    #[error("COUNT = {0}: the number of frequencies must be between 1 and {MAX_FREQUENCIES}")]
    Count(usize),
    /// The numerator is identically zero: no magnitude in dB, no phase.
    #[error("the transfer function is identically zero: it has no magnitude in dB and no phase")]
    Zero,
}

/// `count` frequencies from `from` to `to` (rad/s), evenly spaced in log ω, each computed from its
/// index (the ends exact).
pub fn log_frequencies(from: f64, to: f64, count: usize) -> Result<Vec<f64>, FrequencyError> {
    for w in [from, to] {
        if !(w.is_finite() && w > 0.0) {
            return Err(FrequencyError::NotPositive(w));
        }
    }
    if count == 0 || count > MAX_FREQUENCIES {
        return Err(FrequencyError::Count(count));
    }
    if from > to || (count == 1 && from != to) || (count > 1 && from == to) {
        return Err(FrequencyError::Empty { from, to, count });
    }
    if count == 1 {
        return Ok(vec![from]);
    }
    let (a, b) = (from.ln(), to.ln());
    let n = (count - 1) as f64;
    Ok((0..count)
        .map(|i| match i {
            0 => from,
            i if i == count - 1 => to,
            i => (a + (b - a) * (i as f64 / n)).exp(),
        })
        .collect())
}

/// One row of a Bode table.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FrequencyPoint {
    /// The frequency ω (rad/s).
    pub omega: f64,
    /// 20 log₁₀ |H(iω)| (dB).
    pub magnitude_db: f64,
    /// arg H(iω) (degrees), continuous along the table.
    pub phase_deg: f64,
}

/// The continuous phase (radians) of the factored form at s = iω.
fn factored_phase(tf: &TransferFunction, lead: f64, s: C64) -> f64 {
    let lead_arg = if lead < 0.0 {
        std::f64::consts::PI
    } else {
        0.0
    };
    let zeros: f64 = tf.zeros.iter().map(|z| factor_arg(s.im, *z)).sum();
    let poles: f64 = tf.poles.iter().map(|p| factor_arg(s.im, *p)).sum();
    lead_arg + zeros - poles
}

/// arg(iω − r), continuous in ω: for a root in the right half plane iω − r crosses the negative
/// real axis as ω passes Im r, so its argument is taken in (π/2, 3π/2) there instead of (−π, π].
fn factor_arg(omega: f64, r: C64) -> f64 {
    if r.re > 0.0 {
        std::f64::consts::PI - (omega - r.im).atan2(r.re)
    } else {
        (omega - r.im).atan2(-r.re)
    }
}

/// The magnitude (dB) and argument of H(iω) where num(iω) or den(iω) overflows (ω of 10⁹⁷ rad/s
/// and more): H(s) = s^(n−d) ñ(1/s)/d̃(1/s), with ñ, d̃ the reversed polynomials, whose values at
/// 1/s are of the order of their leading coefficients.
fn far(tf: &TransferFunction, omega: f64) -> (f64, f64) {
    let degree = |p: &[f64]| p.iter().rposition(|&c| c != 0.0).unwrap_or(0);
    let (n, d) = (degree(&tf.numerator), degree(&tf.denominator));
    let t = C64::new(0.0, -1.0 / omega);
    let rev = |p: &[f64], k: usize| {
        p[..=k]
            .iter()
            .fold(C64::new(0.0, 0.0), |acc, &c| acc * t + c)
    };
    let hr = rev(&tf.numerator, n) / rev(&tf.denominator, d);
    let k = n as f64 - d as f64;
    (
        20.0 * (k * omega.log10() + hr.norm().log10()),
        hr.arg() + k * std::f64::consts::FRAC_PI_2,
    )
}

fn leading(p: &[f64]) -> f64 {
    p.iter().rev().copied().find(|&c| c != 0.0).unwrap_or(0.0)
}

/// The frequency response of `tf` at the frequencies `omegas` (rad/s, ascending).
pub fn frequency_response(
    tf: &TransferFunction,
    omegas: &[f64],
) -> Result<Vec<FrequencyPoint>, FrequencyError> {
    let (ln, ld) = (leading(&tf.numerator), leading(&tf.denominator));
    if ln == 0.0 {
        return Err(FrequencyError::Zero);
    }
    let lead = ln / ld;
    let mut rows: Vec<FrequencyPoint> = omegas
        .iter()
        .map(|&omega| {
            let s = C64::new(0.0, omega);
            let h = eval_poly(&tf.numerator, s) / eval_poly(&tf.denominator, s);
            let (magnitude_db, direct) = if h.re.is_finite() && h.im.is_finite() && h.norm() > 0.0 {
                (20.0 * h.norm().log10(), h.arg())
            } else {
                far(tf, omega)
            };
            let smooth = factored_phase(tf, lead, s);
            let turns = ((smooth - direct) / std::f64::consts::TAU).round();
            FrequencyPoint {
                omega,
                magnitude_db,
                phase_deg: (direct + turns * std::f64::consts::TAU).to_degrees(),
            }
        })
        .collect();
    if let Some(first) = rows.first() {
        // The multiple of 360° that brings the first phase into (−180°, 180°].
        let shift = -360.0 * ((first.phase_deg - 180.0) / 360.0).ceil();
        for r in &mut rows {
            r.phase_deg += shift + 0.0;
        }
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::benchmark::Benchmark;
    use crate::control::{Input, Output, transfer_function};
    use crate::linear::Matrices;

    #[test]
    fn frequencies_where_the_polynomials_overflow_follow_the_asymptote() {
        // H(iω) ~ (num leading / den leading) (iω)^(n−d): at 10⁶ rad/s the direct evaluation, at
        // 10⁹⁷ and above (ω⁴ overflows) the reversed polynomials; the dB values lie on the line of
        // 20 (n − d) dB per decade through the first, and the phase is the limit's.
        let m = Matrices::from_benchmark(&Benchmark::meijaard2007());
        let tf = transfer_function(&m, 5.0, Input::SteerTorque, Output::Lean).unwrap();
        let degree = |p: &[f64]| p.iter().rposition(|&c| c != 0.0).unwrap() as f64;
        let k = degree(&tf.numerator) - degree(&tf.denominator);
        let rows = frequency_response(&tf, &[1e6, 1e97, 1e150, 1e300]).unwrap();
        for r in &rows[1..] {
            let line = rows[0].magnitude_db + 20.0 * k * (r.omega / 1e6).log10();
            assert!(
                r.magnitude_db.is_finite() && r.phase_deg.is_finite(),
                "{r:?}"
            );
            assert!(
                (r.magnitude_db - line).abs() < 1e-6 * line.abs(),
                "{r:?} vs {line}"
            );
            // The phase has reached its limit (the sign of the leading coefficients' ratio, plus
            // (n − d) 90°) to well within what it still lacks at 10⁶ rad/s.
            assert!(
                (r.phase_deg - rows[0].phase_deg).abs() < 0.01,
                "{r:?} vs {:?}",
                rows[0]
            );
        }
    }

    #[test]
    fn log_spacing_and_bad_lists() {
        let w = log_frequencies(0.1, 100.0, 4).unwrap();
        assert_eq!(w[0], 0.1);
        assert_eq!(w[3], 100.0);
        assert!((w[1] - 1.0).abs() < 1e-14 && (w[2] - 10.0).abs() < 1e-13);
        assert_eq!(log_frequencies(2.0, 2.0, 1).unwrap(), vec![2.0]);
        assert!(matches!(
            log_frequencies(0.0, 1.0, 3),
            Err(FrequencyError::NotPositive(_))
        ));
        assert!(matches!(
            log_frequencies(1.0, f64::NAN, 3),
            Err(FrequencyError::NotPositive(_))
        ));
        assert!(matches!(
            log_frequencies(2.0, 1.0, 3),
            Err(FrequencyError::Empty { .. })
        ));
        assert!(matches!(
            log_frequencies(1.0, 1.0, 3),
            Err(FrequencyError::Empty { .. })
        ));
        assert_eq!(log_frequencies(1.0, 2.0, 0), Err(FrequencyError::Count(0)));
    }

    #[test]
    fn phase_is_continuous_and_matches_the_direct_value() {
        let m = Matrices::from_benchmark(&Benchmark::meijaard2007());
        for v in [0.5, 1.0, 4.6, 6.0] {
            let tf = transfer_function(&m, v, Input::SteerTorque, Output::Lean).unwrap();
            // Coarse sampling: the phase stays continuous because it follows the factored form.
            let w = log_frequencies(0.01, 1000.0, 12).unwrap();
            let rows = frequency_response(&tf, &w).unwrap();
            assert!(rows[0].phase_deg > -180.0 && rows[0].phase_deg <= 180.0);
            for r in &rows {
                let h = tf.eval(C64::new(0.0, r.omega));
                let d = (r.phase_deg.to_radians() - h.arg()) / std::f64::consts::TAU;
                assert!((d - d.round()).abs() < 1e-12, "{v} {}", r.omega);
                assert!((r.magnitude_db - 20.0 * h.norm().log10()).abs() < 1e-12);
            }
            let fine =
                frequency_response(&tf, &log_frequencies(0.01, 1000.0, 2000).unwrap()).unwrap();
            for p in fine.windows(2) {
                assert!((p[1].phase_deg - p[0].phase_deg).abs() < 20.0, "{v}: {p:?}");
            }
        }
    }
}
