//! Exact sensitivities of the weave speed, the capsize speed and the stable width to the benchmark
//! parameters.
//!
//! Each end of a stable interval is a simple root v of one Routh–Hurwitz condition f(v, θ) = 0
//! (its [`EndKind`]: Δ3/v² for a weave end, a0 for a capsize end, a1/v, a2), so by implicit
//! differentiation dv/dθ = −(∂f/∂θ)/(∂f/∂v). The conditions are polynomials in u = v² whose
//! coefficients are those of [`CharPoly`]; their partial derivatives with respect to the 26
//! parameters come from the same formulas ([`appendix_a`], [`coefficients_of`]) evaluated in
//! forward-mode dual numbers ([`Dual`]): exact to rounding, no finite differences.
//!
//! Where the derivative does not exist it is NaN: an end that is a double root of its condition
//! (∂f/∂v zero to rounding), or an end where a condition vanishes exactly at a limit of the speed
//! range. An end that is the range limit itself ([`EndKind::Range`], a clipped interval) does not
//! move with the parameters: 0. So is an end at v = 0, a root of a3, a1 and Δ3 for every design.
//! Nothing allocates: [`sensitivities`] can run per design in a sweep.

use super::{CharPoly, CriticalSpeeds, EndKind, for_each_interval};
use crate::benchmark::Benchmark;
use crate::charpoly::coefficients_of;
use crate::dual::Dual;
use crate::linear::{Matrices, appendix_a};

/// The number of parameters (25 and g).
const N: usize = Benchmark::COUNT;

/// A value with its gradient with respect to the benchmark parameters.
type Grad = Dual<N>;

/// A parameter to differentiate by: a benchmark parameter (its index in [`Benchmark::NAMES`]), per
/// radian or, for `lam_deg`, per degree.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SensParam {
    /// The index in [`Benchmark::NAMES`].
    pub index: usize,
    /// Per degree rather than per radian (an angle's `_deg` name): d/d(deg) = d/d(rad) · π/180.
    pub degrees: bool,
}

impl SensParam {
    /// Every benchmark parameter, in [`Benchmark::NAMES`] order, per SI unit.
    pub const ALL: [SensParam; N] = {
        let mut all = [SensParam {
            index: 0,
            degrees: false,
        }; N];
        let mut k = 0;
        while k < N {
            all[k].index = k;
            k += 1;
        }
        all
    };

    /// The parameter of a benchmark name: a symbol of [`Benchmark::NAMES`], or `lam_deg`.
    pub fn by_name(name: &str) -> Option<SensParam> {
        let (base, degrees) = match name.strip_suffix("_deg") {
            Some(b) => (b, true),
            None => (name, false),
        };
        let index = Benchmark::index_of(base)?;
        (!degrees || base == "lam").then_some(SensParam { index, degrees })
    }

    /// The name: the benchmark symbol, with `_deg` for a per-degree parameter (`lam_deg`).
    pub fn name(&self) -> String {
        if self.degrees {
            format!("{}_deg", self.symbol())
        } else {
            self.symbol().to_string()
        }
    }

    /// The result column names of this parameter, in [`Sensitivity::values`] order:
    /// `d_weave_speed_d_<p>`, `d_capsize_speed_d_<p>`, `d_stable_width_d_<p>`.
    pub fn columns(&self) -> [String; 3] {
        COLUMN_PREFIXES.map(|c| format!("{c}{}", self.name()))
    }

    /// The benchmark symbol (without `_deg`).
    pub fn symbol(&self) -> &'static str {
        Benchmark::NAMES[self.index]
    }

    /// The unit of the parameter (`deg` for a `_deg` one).
    pub fn unit(&self) -> &'static str {
        if self.degrees {
            "deg"
        } else {
            Benchmark::UNITS[self.index]
        }
    }

    /// The unit of a speed's derivative by this parameter: `(m/s)/m`, `(m/s)/(kg m^2)`.
    pub fn derivative_unit(&self) -> String {
        let unit = self.unit();
        if unit.contains(' ') || unit.contains('/') {
            format!("(m/s)/({unit})")
        } else {
            format!("(m/s)/{unit}")
        }
    }
}

/// The prefixes of the result column names, followed by a parameter's [`SensParam::name`].
pub const COLUMN_PREFIXES: [&str; 3] = [
    "d_weave_speed_d_",
    "d_capsize_speed_d_",
    "d_stable_width_d_",
];

/// The derivatives of one design's critical speeds and stable width with respect to one parameter,
/// in (m/s) per unit of the parameter ([`SensParam::unit`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensitivity {
    /// d(weave speed)/dθ; `None` without a weave speed, NaN where undefined.
    pub weave: Option<f64>,
    /// d(capsize speed)/dθ; `None` without a capsize speed, NaN where undefined.
    pub capsize: Option<f64>,
    /// d(stable width)/dθ: the derivative of the total length of the stable set in the range (for one
    /// interval from the weave to the capsize speed, `capsize − weave`); 0 without a stable interval,
    /// NaN where an end's derivative is undefined.
    pub stable_width: f64,
}

impl Sensitivity {
    /// The three derivatives as table values, in [`SensParam::columns`] order: NaN for a missing speed.
    pub fn values(&self) -> [f64; 3] {
        [
            self.weave.unwrap_or(f64::NAN),
            self.capsize.unwrap_or(f64::NAN),
            self.stable_width,
        ]
    }
}

/// The sensitivities of one design to every benchmark parameter (per SI unit); [`Sensitivities::get`]
/// gives one parameter's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensitivities {
    /// The weave and capsize speeds, as [`super::critical_speeds`] gives them.
    pub critical: CriticalSpeeds,
    d_weave: [f64; N],
    d_capsize: [f64; N],
    d_width: [f64; N],
}

impl Sensitivities {
    /// The derivatives with respect to one parameter.
    pub fn get(&self, p: SensParam) -> Sensitivity {
        let scale = if p.degrees {
            std::f64::consts::PI / 180.0
        } else {
            1.0
        };
        let k = p.index;
        Sensitivity {
            weave: self.critical.weave.map(|_| self.d_weave[k] * scale),
            capsize: self.critical.capsize.map(|_| self.d_capsize[k] * scale),
            stable_width: self.d_width[k] * scale,
        }
    }
}

/// The exact sensitivities of the design `b` in the speed range `[lo, hi]` (m/s): of the weave and
/// capsize speeds of [`super::critical_speeds`] and of the stable width (the total length of
/// [`super::stable_intervals`]), to every benchmark parameter. Allocates nothing.
pub fn sensitivities(b: &Benchmark, lo: f64, hi: f64) -> Sensitivities {
    let cp = CharPoly::new(&Matrices::from_benchmark(b));
    let mut out = Sensitivities {
        critical: CriticalSpeeds {
            weave: None,
            capsize: None,
        },
        d_weave: [f64::NAN; N],
        d_capsize: [f64::NAN; N],
        d_width: [0.0; N],
    };
    let mut coefficients: Option<[Grad; 12]> = None;
    let mut first = true;
    for_each_interval(&cp, lo, hi, |i| {
        let c = coefficients.get_or_insert_with(|| gradients(b));
        let from = end_rate(i.from_kind, i.from, lo, hi, c);
        let to = end_rate(i.to_kind, i.to, lo, hi, c);
        for k in 0..N {
            out.d_width[k] += to[k] - from[k];
        }
        if first {
            first = false;
            if i.from_kind == EndKind::Weave {
                out.critical.weave = Some(i.from);
                out.d_weave = from;
            }
            if i.to_kind == EndKind::Capsize {
                out.critical.capsize = Some(i.to);
                out.d_capsize = to;
            }
        }
        true
    });
    out
}

/// The coefficients of the characteristic polynomial (in [`coefficients_of`] order) with their
/// gradients with respect to the parameters.
fn gradients(b: &Benchmark) -> [Grad; 12] {
    let a = b.to_array();
    let inputs: [Grad; N] = std::array::from_fn(|k| Grad::input(a[k], k));
    let (m, g) = appendix_a(&inputs);
    coefficients_of(&m, g)
}

/// dv/dθ for every parameter at an interval end of `kind` at speed `v`.
fn end_rate(kind: EndKind, v: f64, lo: f64, hi: f64, c: &[Grad; 12]) -> [f64; N] {
    let zero = Grad {
        v: 0.0,
        d: [0.0; N],
    };
    // The condition as p0 + p1 u + p2 u² (u = v²), at v ≠ 0.
    let [p0, p1, p2] = match kind {
        // A neutral end is shared by two intervals (a cut without a sign change): its rates cancel.
        EndKind::Range | EndKind::A3 | EndKind::Neutral => return [0.0; N],
        _ if v == 0.0 => return [0.0; N],
        EndKind::Weave => [c[9], c[10], c[11]],
        EndKind::Capsize => [c[6], c[7], c[8]],
        EndKind::A1 => [c[4], c[5], zero],
        EndKind::A2 => [c[2], c[3], zero],
        EndKind::RadiusReal | EndKind::RadiusPair => return [f64::NAN; N],
    };
    if v == lo || v == hi {
        return [f64::NAN; N];
    }
    let u = v * v;
    let dp_du = p1.v + 2.0 * p2.v * u;
    let size = p0.v.abs() + (p1.v * u).abs() + (p2.v * u * u).abs();
    let simple = (dp_du * u).abs() > 64.0 * f64::EPSILON * size;
    if !simple {
        return [f64::NAN; N]; // a double root of the condition (or not finite)
    }
    let df_dv = dp_du * 2.0 * v;
    std::array::from_fn(|k| -(p0.d[k] + u * (p1.d[k] + u * p2.d[k])) / df_dv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability::critical_speeds;

    #[test]
    fn names_and_the_benchmark_bike() {
        let lam = SensParam::by_name("lam_deg").unwrap();
        assert_eq!(
            (lam.symbol(), lam.unit(), lam.degrees),
            ("lam", "deg", true)
        );
        assert!(SensParam::by_name("c_deg").is_none() && SensParam::by_name("cc").is_none());
        assert_eq!(SensParam::ALL[3].symbol(), "g");
        let b = Benchmark::meijaard2007();
        let s = sensitivities(&b, 0.0, 10.0);
        let cp = CharPoly::new(&Matrices::from_benchmark(&b));
        assert_eq!(s.critical, critical_speeds(&cp, 0.0, 10.0));
        // IByy does not enter the equations; per degree is per radian times π/180.
        let iyy = s.get(SensParam::by_name("IByy").unwrap());
        assert_eq!(
            (iyy.weave, iyy.capsize, iyy.stable_width),
            (Some(0.0), Some(0.0), 0.0)
        );
        let rad = s.get(SensParam::by_name("lam").unwrap()).weave.unwrap();
        let deg = s.get(lam).weave.unwrap();
        assert!((deg - rad.to_radians()).abs() <= 1e-15 * rad.abs());
        let c = s.get(SensParam::by_name("c").unwrap());
        assert_eq!(c.stable_width, c.capsize.unwrap() - c.weave.unwrap());
    }

    #[test]
    fn the_dual_values_are_the_numbers_to_the_bit() {
        let b = Benchmark::meijaard2007();
        let m = Matrices::from_benchmark(&b);
        let cp = CharPoly::new(&m);
        let c = gradients(&b).map(|x| x.v);
        let [c0, c2] = cp.a2;
        let [d0, d2] = cp.a1;
        let [e0, e2, e4] = cp.a0;
        let [h0, h1, h2] = cp.delta3;
        assert_eq!(c, [cp.a4, cp.a3, c0, c2, d0, d2, e0, e2, e4, h0, h1, h2]);
        let p = SensParam::by_name("lam_deg").unwrap();
        assert_eq!(p.columns()[2], "d_stable_width_d_lam_deg");
        let none = sensitivities(&b, 0.0, 1.0).get(p).values();
        assert!(none[0].is_nan() && none[1].is_nan() && none[2] == 0.0);
    }

    #[test]
    fn a_range_end_does_not_move() {
        // 5 m/s is inside the benchmark bike's stable interval (4.29…6.02 m/s).
        let s = sensitivities(&Benchmark::meijaard2007(), 5.0, 10.0);
        assert_eq!(s.critical.weave, None);
        let c = s.get(SensParam::by_name("c").unwrap());
        assert_eq!(c.weave, None);
        assert_eq!(c.stable_width, c.capsize.unwrap());
    }
}
