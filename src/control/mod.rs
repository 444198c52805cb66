//! The control view of the linearized bicycle (the seed's "Applying Control Theory" and
//! `JBike6Control.m`): the state space at a speed, the transfer function from one input to one output
//! as exact polynomials in s, its poles, zeros and DC gain; the weave period and the lean–steer phase
//! lag ([`weave`]).
//!
//! With P(s) = M0 s² + v C1 s + g K0 + v² K2, the equations M0 q̈ + v C1 q̇ + (g K0 + v² K2) q = u,
//! q = [φ, δ], u = [T_φ, T_δ], give q(s) = P(s)⁻¹ u(s) = adj P(s) u(s) / det P(s). So the transfer
//! function from torque j to angle i is adj P(s)[i][j] / det P(s), whose denominator is the
//! characteristic polynomial ([`CharPoly`]) and whose numerator is a quadratic in s read off the
//! matrices: nothing is fitted, and the poles are the eigenvalues ([`CharPoly::eigenvalues`]).
//! A rate output (φ̇, δ̇) multiplies the numerator by s.
//!
//! Case A of the seed ([`Input::SteerAngle`]): the steer angle is given and only the lean equation
//! is integrated, M0₁₁ φ̈ + v C1₁₁ φ̇ + (g K0₁₁ + v² K2₁₁) φ = −(P₁₂ acting on δ), so
//! φ(s)/δ(s) = −P₁₂(s)/P₁₁(s): poles the roots of P₁₁ (the lean pendulum with the steer held by the
//! input), zeros those of P₁₂.

use crate::charpoly::{CharPoly, MAX_SPEED};
use crate::linear::Matrices;
pub use crate::poly::C64;
use crate::poly::quadratic_roots;
use serde::Serialize;

pub mod frequency;
pub mod kick;
pub mod locus;
pub mod simulate;
mod summary;
mod weave;

pub use frequency::{FrequencyError, FrequencyPoint, frequency_response, log_frequencies};
pub use kick::{Kick, KickError, KickSpec, kick};
pub use locus::{Branch, closed_loop_poles, gains, root_locus};
pub use summary::{ControlSpec, ControlSummary, control_summary};
pub use weave::{Weave, weave};

/// An input of the control view.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Input {
    /// The lean torque T_φ (N m), the first input of u = [T_φ, T_δ].
    #[serde(rename = "lean-torque")]
    LeanTorque,
    /// The steer torque T_δ (N m), the second input of u = [T_φ, T_δ].
    #[serde(rename = "steer-torque")]
    SteerTorque,
    /// Case A: the steer angle δ (rad) given as a signal, the lean equation alone integrated; the
    /// state is [φ, φ̇] and the input vector [δ, δ̇, δ̈].
    #[serde(rename = "steer-angle")]
    SteerAngle,
}

/// An output of the control view: one of the state's angles or rates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Output {
    /// The lean angle φ (rad).
    #[serde(rename = "lean")]
    Lean,
    /// The steer angle δ (rad).
    #[serde(rename = "steer")]
    Steer,
    /// The lean rate φ̇ (rad/s).
    #[serde(rename = "lean-rate")]
    LeanRate,
    /// The steer rate δ̇ (rad/s).
    #[serde(rename = "steer-rate")]
    SteerRate,
}

impl Input {
    /// Every input with its name in files and on the command line.
    pub const NAMED: [(&'static str, Input); 3] = [
        ("steer-torque", Input::SteerTorque),
        ("lean-torque", Input::LeanTorque),
        ("steer-angle", Input::SteerAngle),
    ];

    /// The name in files and on the command line (`steer-torque`).
    pub fn name(self) -> &'static str {
        Input::NAMED
            .iter()
            .find(|(_, x)| *x == self)
            .map_or("", |(n, _)| n)
    }
}

impl Output {
    /// Every output with its name in files and on the command line.
    pub const NAMED: [(&'static str, Output); 4] = [
        ("lean", Output::Lean),
        ("steer", Output::Steer),
        ("lean-rate", Output::LeanRate),
        ("steer-rate", Output::SteerRate),
    ];

    /// The name in files and on the command line (`lean-rate`).
    pub fn name(self) -> &'static str {
        Output::NAMED
            .iter()
            .find(|(_, x)| *x == self)
            .map_or("", |(n, _)| n)
    }

    /// Whether the output is a rate (the numerator gains a factor s).
    pub fn is_rate(self) -> bool {
        matches!(self, Output::LeanRate | Output::SteerRate)
    }
}

/// What the control view cannot answer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// The speed is not a finite number within ±[`MAX_SPEED`].
    #[error(
        "speed = {0} m/s: the speed must be a finite number within ±{MAX_SPEED} m/s, where the exact results are checked"
    )]
    Speed(f64),
    /// Case A has the steer angle as its input: its outputs are the lean angle and rate.
    #[error(
        "output `{0}` with input `steer-angle`: the steer angle is the input of case A, whose outputs are `lean` and `lean-rate`"
    )]
    SteerOutputOfCaseA(&'static str),
    /// The lean equation of case A has no φ̈ term (M0₁₁ = 0).
    #[error(
        "M0[1][1] = 0: the lean equation of case A has no acceleration term, so no transfer function"
    )]
    NoLeanInertia,
}

/// A linear system ẋ = A x + B u, y = C x + D u, row-major.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[allow(non_snake_case)]
pub struct StateSpace {
    /// The state matrix (n × n): 4 × 4 for x = [φ, δ, φ̇, δ̇], 2 × 2 for case A's x = [φ, φ̇].
    pub A: Vec<Vec<f64>>,
    /// The input matrix: 4 × 2 for u = [T_φ, T_δ], 2 × 3 for case A's u = [δ, δ̇, δ̈].
    pub B: Vec<Vec<f64>>,
    /// The output row (1 × n).
    pub C: Vec<Vec<f64>>,
    /// The feedthrough row (1 × inputs), zero for every output offered.
    pub D: Vec<Vec<f64>>,
}

/// The DC gain num(0)/den(0) of a transfer function.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DcGain {
    /// A finite gain.
    Finite(f64),
    /// den(0) = 0 and num(0) ≠ 0: a pole at s = 0, the gain is infinite.
    Infinite,
    /// den(0) = num(0) = 0: a pole and a zero at s = 0, 0/0 (the gain depends on the cancelled
    /// factor and is not given).
    Undefined,
}

/// One input-to-output transfer function of the bicycle at one speed, exact from the matrices.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferFunction {
    /// The input.
    pub input: Input,
    /// The output.
    pub output: Output,
    /// The speed v (m/s).
    pub speed: f64,
    /// The state space it comes from.
    pub state_space: StateSpace,
    /// The numerator's coefficients, ascending powers of s.
    pub numerator: Vec<f64>,
    /// The denominator's coefficients, ascending powers of s: det P(s), the characteristic
    /// polynomial (P₁₁(s) for case A), not made monic.
    pub denominator: Vec<f64>,
    /// The poles: the roots of the denominator, the eigenvalues for the torque inputs
    /// ([`CharPoly::eigenvalues`]: complex pairs adjacent, positive imaginary part first).
    pub poles: Vec<C64>,
    /// The zeros: the roots of the numerator (in closed form: it is a quadratic, times s for a rate),
    /// each as often as its multiplicity; none where the numerator is identically zero.
    pub zeros: Vec<C64>,
}

/// The entry (i, j) of P(s) = M0 s² + v C1 s + g K0 + v² K2 as ascending coefficients in s.
fn p_entry(m: &Matrices, v: f64, i: usize, j: usize) -> [f64; 3] {
    [
        m.g * m.K0[i][j] + v * v * m.K2[i][j],
        v * m.C1[i][j],
        m.M0[i][j],
    ]
}

fn neg(p: [f64; 3]) -> [f64; 3] {
    p.map(|x| -x)
}

/// The transfer function from `input` to `output` of the bicycle with matrices `m` at speed `v`.
pub fn transfer_function(
    m: &Matrices,
    v: f64,
    input: Input,
    output: Output,
) -> Result<TransferFunction, ControlError> {
    if !v.is_finite() || v.abs() > MAX_SPEED {
        return Err(ControlError::Speed(v));
    }
    let (state_space, numerator, denominator, poles) = match input {
        Input::SteerAngle => {
            if matches!(output, Output::Steer | Output::SteerRate) {
                let name = if output == Output::Steer {
                    "steer"
                } else {
                    "steer-rate"
                };
                return Err(ControlError::SteerOutputOfCaseA(name));
            }
            let den = p_entry(m, v, 0, 0);
            if den[2] == 0.0 {
                return Err(ControlError::NoLeanInertia);
            }
            let num = neg(p_entry(m, v, 0, 1));
            (
                case_a_state_space(m, v, output),
                times_s_if(num.to_vec(), output.is_rate()),
                den.to_vec(),
                roots_of(&den),
            )
        }
        Input::LeanTorque | Input::SteerTorque => {
            let j = usize::from(input == Input::SteerTorque);
            let i = usize::from(matches!(output, Output::Steer | Output::SteerRate));
            // adj P = [[P₂₂, −P₁₂], [−P₂₁, P₁₁]]
            let adj = match (i, j) {
                (0, 0) => p_entry(m, v, 1, 1),
                (0, _) => neg(p_entry(m, v, 0, 1)),
                (_, 0) => neg(p_entry(m, v, 1, 0)),
                _ => p_entry(m, v, 0, 0),
            };
            let cp = CharPoly::new(m);
            (
                state_space(m, v, output),
                times_s_if(adj.to_vec(), output.is_rate()),
                cp.coefficients(v).to_vec(),
                cp.eigenvalues(v).to_vec(),
            )
        }
    };
    let zeros = roots_of(&numerator);
    Ok(TransferFunction {
        input,
        output,
        speed: v,
        state_space,
        numerator,
        denominator,
        poles,
        zeros,
    })
}

fn times_s_if(p: Vec<f64>, rate: bool) -> Vec<f64> {
    if rate {
        std::iter::once(0.0).chain(p).collect()
    } else {
        p
    }
}

/// The state space of the whole bicycle at speed `v`: x = [φ, δ, φ̇, δ̇], u = [T_φ, T_δ],
/// A = [[0, I], [−M0⁻¹ (g K0 + v² K2), −M0⁻¹ v C1]], B = [[0], [M0⁻¹]], C the row of `output`, D = 0.
pub fn state_space(m: &Matrices, v: f64, output: Output) -> StateSpace {
    let det = m.det_m0();
    let inv = [
        [m.M0[1][1] / det, -m.M0[0][1] / det],
        [-m.M0[1][0] / det, m.M0[0][0] / det],
    ];
    let k = |i: usize, j: usize| m.g * m.K0[i][j] + v * v * m.K2[i][j];
    let c = |i: usize, j: usize| v * m.C1[i][j];
    let times = |f: &dyn Fn(usize, usize) -> f64, i: usize, j: usize| {
        -(inv[i][0] * f(0, j) + inv[i][1] * f(1, j))
    };
    let mut a = vec![vec![0.0; 4]; 4];
    a[0][2] = 1.0;
    a[1][3] = 1.0;
    for i in 0..2 {
        for j in 0..2 {
            a[2 + i][j] = times(&k, i, j) + 0.0;
            a[2 + i][2 + j] = times(&c, i, j) + 0.0;
        }
    }
    let b = vec![
        vec![0.0, 0.0],
        vec![0.0, 0.0],
        inv[0].to_vec(),
        inv[1].to_vec(),
    ];
    let mut row = vec![0.0; 4];
    row[match output {
        Output::Lean => 0,
        Output::Steer => 1,
        Output::LeanRate => 2,
        Output::SteerRate => 3,
    }] = 1.0;
    StateSpace {
        A: a,
        B: b,
        C: vec![row],
        D: vec![vec![0.0; 2]],
    }
}

/// Case A's state space: x = [φ, φ̇], u = [δ, δ̇, δ̈] (the steer angle and its derivatives, given),
/// the lean equation divided by M0₁₁.
pub(crate) fn case_a_state_space(m: &Matrices, v: f64, output: Output) -> StateSpace {
    let [k11, c11, m11] = p_entry(m, v, 0, 0);
    let [k12, c12, m12] = p_entry(m, v, 0, 1);
    let row = if output == Output::Lean {
        vec![1.0, 0.0]
    } else {
        vec![0.0, 1.0]
    };
    StateSpace {
        A: vec![vec![0.0, 1.0], vec![-k11 / m11 + 0.0, -c11 / m11 + 0.0]],
        B: vec![
            vec![0.0; 3],
            vec![-k12 / m11 + 0.0, -c12 / m11 + 0.0, -m12 / m11 + 0.0],
        ],
        C: vec![row],
        D: vec![vec![0.0; 3]],
    }
}

/// The roots of a polynomial of ascending coefficients `p` that is, after its factors s are taken out,
/// of degree at most 2 (as every numerator here is): s = 0 once per factor s, then the quadratic in
/// closed form (a complex pair positive imaginary part first; a double root twice). The zero
/// polynomial has none.
fn roots_of(p: &[f64]) -> Vec<C64> {
    let Some(low) = p.iter().position(|&c| c != 0.0) else {
        return Vec::new();
    };
    let high = p.iter().rposition(|&c| c != 0.0).unwrap_or(low);
    let mut out = vec![C64::new(0.0, 0.0); low];
    let q = &p[low..=high];
    debug_assert!(
        q.len() <= 3,
        "a numerator of degree {} after s^{low}",
        q.len() - 1
    );
    match q.len() {
        1 => {}
        2 => out.push(C64::new(-q[0] / q[1] + 0.0, 0.0)),
        _ => {
            let (c, b, a) = (q[0], q[1], q[2]);
            let disc = b.mul_add(b, -4.0 * a * c);
            if disc < 0.0 {
                let re = -b / (2.0 * a) + 0.0;
                let im = ((-disc).sqrt() / (2.0 * a)).abs();
                out.push(C64::new(re, im));
                out.push(C64::new(re, -im));
            } else {
                let (n, r) = quadratic_roots(a, b, c);
                // A double root counts once in `quadratic_roots`; a zero is listed twice.
                let r = if n == 1 { [r[0], r[0]] } else { r };
                // Descending, as real eigenvalues are listed.
                out.push(C64::new(r[1] + 0.0, 0.0));
                out.push(C64::new(r[0] + 0.0, 0.0));
            }
        }
    }
    out
}

/// The value at complex `s` of a real polynomial of ascending coefficients `p` (Horner).
pub fn eval_poly(p: &[f64], s: C64) -> C64 {
    p.iter()
        .rev()
        .fold(C64::new(0.0, 0.0), |acc, &c| acc * s + c)
}

impl TransferFunction {
    /// The value num(s)/den(s) at complex `s`.
    pub fn eval(&self, s: C64) -> C64 {
        eval_poly(&self.numerator, s) / eval_poly(&self.denominator, s)
    }

    /// The DC gain num(0)/den(0) (infinite or undefined where den(0) = 0).
    pub fn dc_gain(&self) -> DcGain {
        let (n, d) = (self.numerator[0], self.denominator[0]);
        match (n == 0.0, d == 0.0) {
            (_, false) => DcGain::Finite(n / d + 0.0),
            (false, true) => DcGain::Infinite,
            (true, true) => DcGain::Undefined,
        }
    }

    /// The zeros with a positive real part (the "non-minimum phase" of the seed: to lean one way the
    /// rider first steers the other).
    pub fn right_half_plane_zeros(&self) -> Vec<C64> {
        self.zeros.iter().copied().filter(|z| z.re > 0.0).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::benchmark::Benchmark;

    fn bench() -> Matrices {
        Matrices::from_benchmark(&Benchmark::meijaard2007())
    }

    #[test]
    fn roots_in_closed_form() {
        // s (s² + 2s + 5): 0, −1 ± 2i.
        let r = roots_of(&[0.0, 5.0, 2.0, 1.0]);
        assert_eq!(
            r,
            vec![
                C64::new(0.0, 0.0),
                C64::new(-1.0, 2.0),
                C64::new(-1.0, -2.0)
            ]
        );
        // (s − 1)(s − 3), a double root, a linear one, none.
        assert_eq!(
            roots_of(&[3.0, -4.0, 1.0]),
            vec![C64::new(3.0, 0.0), C64::new(1.0, 0.0)]
        );
        assert_eq!(roots_of(&[1.0, 2.0, 1.0]), vec![C64::new(-1.0, 0.0); 2]);
        assert_eq!(roots_of(&[2.0, 4.0, 0.0]), vec![C64::new(-0.5, 0.0)]);
        assert!(roots_of(&[0.0, 0.0, 0.0]).is_empty());
        assert!(roots_of(&[7.0, 0.0, 0.0]).is_empty());
    }

    #[test]
    fn the_numerators_vanish_at_their_zeros() {
        let m = bench();
        for input in [Input::LeanTorque, Input::SteerTorque, Input::SteerAngle] {
            for output in [
                Output::Lean,
                Output::Steer,
                Output::LeanRate,
                Output::SteerRate,
            ] {
                for v in [0.0, 1.0, 4.6, 6.0, -3.0] {
                    let Ok(tf) = transfer_function(&m, v, input, output) else {
                        assert_eq!(input, Input::SteerAngle);
                        continue;
                    };
                    let size: f64 = tf.numerator.iter().map(|c| c.abs()).sum();
                    for z in &tf.zeros {
                        let r = eval_poly(&tf.numerator, *z).norm();
                        let scale = size * (1.0 + z.norm()).powi(3);
                        assert!(
                            r <= 1e-14 * scale,
                            "{input:?}→{output:?} v={v}: {z} gives {r}"
                        );
                    }
                    for p in &tf.poles {
                        let r = eval_poly(&tf.denominator, *p).norm();
                        let size: f64 = tf.denominator.iter().map(|c| c.abs()).sum();
                        assert!(r <= 1e-12 * size * (1.0 + p.norm()).powi(4), "{p}: {r}");
                    }
                }
            }
        }
    }

    #[test]
    fn dc_gain_and_bad_input() {
        let m = bench();
        let tf = transfer_function(&m, 5.0, Input::SteerTorque, Output::Lean).unwrap();
        assert_eq!(
            tf.dc_gain(),
            DcGain::Finite(tf.numerator[0] / tf.denominator[0])
        );
        let rate = transfer_function(&m, 5.0, Input::SteerTorque, Output::LeanRate).unwrap();
        assert_eq!(rate.dc_gain(), DcGain::Finite(0.0));
        let mut t = tf.clone();
        t.denominator[0] = 0.0;
        assert_eq!(t.dc_gain(), DcGain::Infinite);
        t.numerator[0] = 0.0;
        assert_eq!(t.dc_gain(), DcGain::Undefined);
        for v in [f64::NAN, f64::INFINITY, 1e4 + 1.0, -2e4] {
            let e = transfer_function(&m, v, Input::SteerTorque, Output::Lean).unwrap_err();
            assert!(
                matches!(e, ControlError::Speed(x) if x.to_bits() == v.to_bits()),
                "{e}"
            );
        }
        assert!(matches!(
            transfer_function(&m, 5.0, Input::SteerAngle, Output::Steer),
            Err(ControlError::SteerOutputOfCaseA("steer"))
        ));
    }
}
