//! What a study's `[analysis] control` computes per design: the transfer function's zeros and DC
//! gain at one speed, the steer torque of a unit lean acceleration, and the weave period and phase
//! lag at that speed ([`ControlSummary`]).

use super::{ControlError, DcGain, Input, Output, transfer_function, weave};
use crate::linear::Matrices;

/// `[analysis] control = { speed, input, output, lean_acceleration_torque }`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlSpec {
    /// The speed v of the transfer function and the weave (m/s).
    pub speed: f64,
    /// The input.
    pub input: Input,
    /// The output.
    pub output: Output,
    /// Whether to compute [`ControlSummary::lean_acceleration_torque`].
    pub lean_acceleration_torque: bool,
}

/// The control columns of one design.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlSummary {
    /// The number of zeros with a positive real part, each as often as its multiplicity.
    pub rhp_zeros: u32,
    /// The largest real zero (1/s); `None` without a real zero.
    pub largest_real_zero: Option<f64>,
    /// num(0)/den(0); `None` where den(0) = 0 (a pole at s = 0).
    pub dc_gain: Option<f64>,
    /// The steer torque (N m) whose step from upright straight running gives an initial lean
    /// acceleration of 1 rad/s²: φ̈(0⁺) = (M0⁻¹)₁₂ T_δ, so 1/(M0⁻¹)₁₂ = −det M0 / M0₁₂ (the same at
    /// every speed); `None` where M0₁₂ = 0 (no steer torque leans the bicycle at once) or not asked.
    pub lean_acceleration_torque: Option<f64>,
    /// The weave period 2π/Im λ (s) at the speed; `None` without a weave pair there.
    pub weave_period: Option<f64>,
    /// The steer's phase lag behind the lean in the weave (rad, in (−π, π], positive: the steer
    /// lags); `None` without a weave pair.
    pub weave_phase_lag: Option<f64>,
}

/// The control columns of the bicycle with matrices `m` as `spec` asks for them.
pub fn control_summary(m: &Matrices, spec: &ControlSpec) -> Result<ControlSummary, ControlError> {
    let tf = transfer_function(m, spec.speed, spec.input, spec.output)?;
    let rhp_zeros = tf.zeros.iter().filter(|z| z.re > 0.0).count() as u32;
    let largest_real_zero = tf
        .zeros
        .iter()
        .filter(|z| z.im == 0.0)
        .map(|z| z.re)
        .reduce(f64::max);
    let dc_gain = match tf.dc_gain() {
        DcGain::Finite(x) => Some(x),
        DcGain::Infinite | DcGain::Undefined => None,
    };
    let lean_acceleration_torque = (spec.lean_acceleration_torque && m.M0[0][1] != 0.0)
        .then(|| -m.det_m0() / m.M0[0][1] + 0.0);
    let w = weave(m, spec.speed);
    Ok(ControlSummary {
        rhp_zeros,
        largest_real_zero,
        dc_gain,
        lean_acceleration_torque,
        weave_period: w.map(|w| w.period),
        weave_phase_lag: w.map(|w| w.phase_lag),
    })
}

impl ControlSpec {
    /// The unit of the DC gain: the output's unit over the input's.
    pub fn dc_gain_unit(&self) -> &'static str {
        match (self.input, self.output.is_rate()) {
            (Input::SteerAngle, false) => "rad/rad",
            (Input::SteerAngle, true) => "(rad/s)/rad",
            (_, false) => "rad/(N m)",
            (_, true) => "(rad/s)/(N m)",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::benchmark::Benchmark;

    #[test]
    fn the_benchmark_bike_at_its_weave_reference_speed() {
        let m = Matrices::from_benchmark(&Benchmark::meijaard2007());
        let spec = ControlSpec {
            speed: 4.6,
            input: Input::SteerTorque,
            output: Output::Lean,
            lean_acceleration_torque: true,
        };
        let s = control_summary(&m, &spec).unwrap();
        assert_eq!(s.rhp_zeros, 0);
        // −P₁₂(s) = −(M0₁₂ s² + v C1₁₂ s + g K0₁₂ + v² K2₁₂): its larger root.
        let (a, b, c) = (
            m.M0[0][1],
            4.6 * m.C1[0][1],
            m.g * m.K0[0][1] + 4.6 * 4.6 * m.K2[0][1],
        );
        let big = (-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
        let z = s.largest_real_zero.unwrap();
        assert!((z - big).abs() < 1e-12 * big.abs(), "{z} {big}");
        // The torque gives φ̈ = 1 through M0⁻¹.
        let t = s.lean_acceleration_torque.unwrap();
        // (M0⁻¹)₁₂ = −M0₁₂ / det M0, and the torque acts on the steer row alone.
        let phi_dd = -m.M0[0][1] * t;
        assert!((phi_dd / m.det_m0() - 1.0).abs() < 1e-14, "{t}");
        assert!(
            t < 0.0,
            "counter-steer: a left steer torque leans the benchmark bike right"
        );
        assert!((s.weave_period.unwrap() - 1.6223707148547297).abs() < 1e-12);
        assert!((s.weave_phase_lag.unwrap().to_degrees() - 14.897410929149645).abs() < 1e-9);
        let below = control_summary(&m, &ControlSpec { speed: 0.3, ..spec }).unwrap();
        assert_eq!(
            below.rhp_zeros, 1,
            "the steer-torque-to-lean zero is in the RHP below 0.577 m/s"
        );
        assert!(below.weave_period.is_none());
    }
}
