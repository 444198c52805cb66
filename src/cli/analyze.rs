//! `whipple analyze`: what JBike6 printed in its command window, and more, for one bike.

use super::Convention;
use super::format::{SpeedRange, full, matrix, opt, opt_unit, parse_range};
use anyhow::{Context, Result};
use clap::ValueEnum;
use serde::Serialize;
use std::fmt::Write;
use std::path::PathBuf;
use whipple::analysis::{self, Analysis};
use whipple::bike::Bike;
use whipple::linear::{Mat2, Matrices};
use whipple::stability::{
    self, BoundedInterval, Certified, CharPoly, DoubleRoot, Interval, MarginOptions, SensParam,
    Sensitivity,
};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The bike file (TOML, JBini .m or BicycleParameters .txt, recognised by content), or `-` for
    /// standard input
    bike: PathBuf,
    /// A rider file (BicycleParameters' <Rider><Bike>Benchmark.txt), added to the rear frame B (`-`:
    /// standard input, when the bike file is not)
    #[arg(short = 'r', long, value_name = "FILE")]
    rider: Option<PathBuf>,
    #[command(flatten)]
    edits: super::input::Edits,
    /// The speed range MIN:MAX (m/s) of the stable set, double roots and margins (a COUNT after them,
    /// as in `eig`, is used only by --nonlinear-check)
    #[arg(short = 's', long, default_value = "0:10", value_parser = parse_range, allow_hyphen_values = true)]
    speeds: SpeedRange,
    /// The sign convention of the printed matrices
    #[arg(long, value_enum, default_value_t = Convention::Benchmark)]
    convention: Convention,
    /// Output format
    #[arg(short = 'f', long, value_enum, default_value_t = Format::Text)]
    format: Format,
    /// Also print the exact derivatives of the weave speed, the capsize speed and the stable width
    /// with respect to these benchmark parameters (a comma list such as c,lam_deg,mH; without one,
    /// every benchmark parameter)
    #[arg(long, value_name = "PARAMS", num_args = 0..=1, require_equals = false)]
    sensitivities: Option<Option<String>>,
    /// Also print the weave period and the lean-steer phase lag (degrees, positive: the steer lags
    /// the lean) at this speed (m/s), as `whipple control` does
    #[arg(long, value_name = "V", value_parser = super::format::parse_speed, allow_hyphen_values = true)]
    weave_at: Option<f64>,
    /// Also check the nonlinear model against the linear equations: its eigenvalues at upright,
    /// straight-ahead motion (the model linearized by automatic differentiation) against the linear
    /// engine's, at 1001 evenly spaced speeds over the range (the COUNT of --speeds MIN:MAX:COUNT
    /// instead, if given), and print the largest difference (1/s) and its speed
    #[arg(long)]
    nonlinear_check: bool,
}

/// The speeds of `--nonlinear-check` without a COUNT in `--speeds`.
const NONLINEAR_SPEEDS: usize = 1001;

/// How `--nonlinear-check` compares, for the output.
const NONLINEAR_METHOD: &str = "the nonlinear model linearized at upright, straight-ahead motion by \
     automatic differentiation (dual numbers), its eigenvalues against the linear equations'; the \
     largest |difference| over the speeds, the four paired to make it least";

/// The result of `--nonlinear-check`.
#[derive(Debug, Serialize)]
struct JsonNonlinearCheck {
    /// The largest difference (1/s).
    max_difference: f64,
    /// Where (m/s).
    speed: f64,
    /// How many speeds were compared.
    speeds: usize,
    method: &'static str,
}

/// `--nonlinear-check` of `bike` (read from `path`) over `range`.
fn nonlinear_check(
    bike: &Bike,
    path: &std::path::Path,
    range: &SpeedRange,
) -> Result<JsonNonlinearCheck> {
    use whipple::nonlinear::{Whipple, linearize};
    let n = range.count.unwrap_or(NONLINEAR_SPEEDS);
    let speeds: Vec<f64> = (0..n as u64)
        .map(|i| whipple::grid::linspace_at(range.min, range.max, i, n as u64))
        .collect();
    let b = bike.benchmark();
    let cp = CharPoly::new(&Matrices::from_benchmark(&b));
    let rows = linearize::compare(&Whipple::new(&b), &cp, &speeds).with_context(|| {
        format!(
            "--nonlinear-check of bike file {}",
            super::input::named(path)
        )
    })?;
    let worst = linearize::largest(&rows).context("--nonlinear-check: no speed to compare")?;
    Ok(JsonNonlinearCheck {
        max_difference: worst.difference,
        speed: worst.speed + 0.0,
        speeds: n,
        method: NONLINEAR_METHOD,
    })
}

/// The weave at the speed of `--weave-at`: null period and lag where the weave is not a complex pair.
#[derive(Debug, Serialize)]
struct JsonWeaveAt {
    speed: f64,
    weave_period: Option<f64>,
    weave_phase_lag_deg: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Format {
    /// Aligned text, full precision (shortest round-trip decimals, 16-17 significant digits)
    Text,
    /// One JSON object, full precision
    Json,
}

/// The matrices as printed, in the chosen convention.
#[derive(Debug, Serialize)]
#[allow(non_snake_case)]
struct PrintedMatrices {
    M0: Mat2,
    C1: Mat2,
    K0: Mat2,
    K2: Mat2,
}

#[derive(Debug, Serialize)]
struct JsonMargins {
    stable_width: f64,
    max_stability: f64,
    max_stability_speed: f64,
    max_stability_kind: &'static str,
    weave_frequency: Option<f64>,
    bounded_from: Option<f64>,
    bounded_to: Option<f64>,
    bounded_width: f64,
}

/// The characteristic polynomial's coefficients as polynomials in v (ascending powers of v).
#[derive(Debug, Serialize)]
struct JsonCharPoly {
    a0: Vec<f64>,
    a1: Vec<f64>,
    a2: Vec<f64>,
    a3: Vec<f64>,
    a4: Vec<f64>,
}

/// One uncertain parameter's part in the spread of the critical speeds.
#[derive(Debug, Serialize)]
struct JsonSpreadTerm {
    name: String,
    unit: &'static str,
    value: f64,
    sigma: f64,
    d_weave_speed: Option<f64>,
    d_capsize_speed: Option<f64>,
}

/// The spread of the critical speeds implied by the bike's uncertainties.
#[derive(Debug, Serialize)]
struct JsonSpread {
    weave_speed_sigma: Option<f64>,
    capsize_speed_sigma: Option<f64>,
    uncertainty: JsonUncertainty,
}

#[derive(Debug, Serialize)]
struct JsonUncertainty {
    method: &'static str,
    parameters: Vec<JsonSpreadTerm>,
}

/// How the spread is computed, for the output.
const SPREAD_METHOD: &str = "first-order propagation, independent parameters: sigma_v^2 = sum (dv/dp sigma_p)^2, \
     dv/dp by central differences of the exact critical speeds";

#[derive(Debug, Serialize)]
struct Report {
    name: String,
    /// The parameters `--set` changed from the bike file's values (absent without `--set`).
    #[serde(skip_serializing_if = "Option::is_none")]
    set: Option<std::collections::BTreeMap<String, f64>>,
    /// The same for the text output: `c = 0.1, lam_deg = 20`.
    #[serde(skip)]
    changed: Option<String>,
    g: f64,
    convention: &'static str,
    speed_range: [f64; 2],
    matrices: PrintedMatrices,
    characteristic_polynomial: JsonCharPoly,
    weave_speed: Option<f64>,
    capsize_speed: Option<f64>,
    /// `double`, `exact` or `neutral`: how the stable set was decided.
    certified: &'static str,
    #[serde(flatten)]
    spread: Option<JsonSpread>,
    stable_intervals: Vec<Interval>,
    double_roots: Vec<DoubleRoot>,
    margins: JsonMargins,
    bounded_intervals: Vec<BoundedInterval>,
    #[serde(skip_serializing_if = "Option::is_none")]
    sensitivities: Option<serde_json::Map<String, serde_json::Value>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    sensitivity_units: Option<serde_json::Map<String, serde_json::Value>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    weave_at: Option<JsonWeaveAt>,
    #[serde(skip_serializing_if = "Option::is_none")]
    nonlinear_check: Option<JsonNonlinearCheck>,
}

/// One parameter's row of the sensitivity table.
#[derive(Debug)]
struct SensRow {
    name: String,
    unit: String,
    d: Sensitivity,
}

/// How the sensitivities are computed, for the output.
const SENS_METHOD: &str = "exact: implicit differentiation of the condition that bounds each \
     end, dv/dp = -(df/dp)/(df/dv), forward-mode derivatives of the matrices";

/// The rows of `--sensitivities`: the named parameters (every benchmark parameter without a list).
fn sensitivity_rows(bike: &Bike, list: Option<&str>, lo: f64, hi: f64) -> Result<Vec<SensRow>> {
    let params: Vec<(String, SensParam)> = match list {
        None => SensParam::ALL.iter().map(|p| (p.name(), *p)).collect(),
        Some(list) => list
            .split(',')
            .map(str::trim)
            .filter(|n| !n.is_empty())
            .map(|n| {
                bike.sensitivity_param(n)
                    .map(|p| (p.name(), p))
                    .map_err(|e| anyhow::anyhow!("--sensitivities: {e}"))
            })
            .collect::<Result<_>>()?,
    };
    let s = stability::sensitivities(&bike.benchmark(), lo, hi);
    Ok(params
        .into_iter()
        .map(|(name, p)| SensRow {
            name,
            unit: p.derivative_unit(),
            d: s.get(p),
        })
        .collect())
}

/// The JSON of the sensitivity rows: the derivatives by key, and their units by parameter.
fn sensitivity_json(
    rows: &[SensRow],
) -> (
    serde_json::Map<String, serde_json::Value>,
    serde_json::Map<String, serde_json::Value>,
) {
    let mut d = serde_json::Map::new();
    let mut units = serde_json::Map::new();
    let num = |x: Option<f64>| x.filter(|x| x.is_finite()).into();
    for r in rows {
        d.insert(format!("d_weave_speed_d_{}", r.name), num(r.d.weave));
        d.insert(format!("d_capsize_speed_d_{}", r.name), num(r.d.capsize));
        d.insert(
            format!("d_stable_width_d_{}", r.name),
            num(Some(r.d.stable_width)),
        );
        units.insert(r.name.clone(), r.unit.clone().into());
    }
    (d, units)
}

fn printed(m: &Matrices, convention: Convention) -> PrintedMatrices {
    match convention {
        Convention::Benchmark => PrintedMatrices {
            M0: m.M0,
            C1: m.C1,
            K0: m.K0,
            K2: m.K2,
        },
        Convention::Jbike6 => {
            let [m0, c1, k0, k2] = m.jbike6_convention();
            PrintedMatrices {
                M0: m0,
                C1: c1,
                K0: k0,
                K2: k2,
            }
        }
    }
}

fn char_poly(cp: &CharPoly) -> JsonCharPoly {
    let p = cp.coefficient_polys();
    let padded = |k: usize| {
        let mut c = p[k].coeffs().to_vec();
        c.resize(5 - k, 0.0);
        c
    };
    JsonCharPoly {
        a0: padded(0),
        a1: padded(1),
        a2: padded(2),
        a3: padded(3),
        a4: padded(4),
    }
}

pub fn run(args: Args) -> Result<()> {
    if let Some(count) = args.speeds.count.filter(|_| !args.nonlinear_check) {
        eprintln!(
            "note: `--speeds` COUNT = {count} is not used: analyze finds the stable speeds, double \
             roots and margins exactly over MIN:MAX, without a speed grid"
        );
    }
    let bike = super::load_bike(&args.bike, args.rider.as_deref(), &args.edits)?;
    let rows = match &args.sensitivities {
        Some(list) => Some(sensitivity_rows(
            &bike,
            list.as_deref(),
            args.speeds.min,
            args.speeds.max,
        )?),
        None => None,
    };
    let (sensitivities, sensitivity_units) = match rows.as_deref().map(sensitivity_json) {
        Some((d, u)) => (Some(d), Some(u)),
        None => (None, None),
    };
    let nonlinear = match args.nonlinear_check {
        true => Some(nonlinear_check(&bike, &args.bike, &args.speeds)?),
        false => None,
    };
    let m = Matrices::from_benchmark(&bike.benchmark());
    let a = analysis::analyze(
        &m,
        args.speeds.min,
        args.speeds.max,
        MarginOptions::default(),
    );
    let report = Report {
        name: bike.name.clone(),
        set: args.edits.json(),
        changed: args.edits.describe(),
        g: m.g,
        convention: match args.convention {
            Convention::Benchmark => "benchmark",
            Convention::Jbike6 => "jbike6",
        },
        speed_range: [args.speeds.min, args.speeds.max],
        matrices: printed(&m, args.convention),
        characteristic_polynomial: char_poly(&CharPoly::new(&m)),
        weave_speed: a.critical.weave,
        capsize_speed: a.critical.capsize,
        certified: a.certified.as_str(),
        spread: bike
            .critical_speed_spread(args.speeds.min, args.speeds.max)
            .map(|s| JsonSpread {
                weave_speed_sigma: s.weave_sigma,
                capsize_speed_sigma: s.capsize_sigma,
                uncertainty: JsonUncertainty {
                    method: "first-order",
                    parameters: s
                        .terms
                        .into_iter()
                        .map(|t| JsonSpreadTerm {
                            name: t.param,
                            unit: t.unit,
                            value: t.value,
                            sigma: t.sigma,
                            d_weave_speed: t.d_weave,
                            d_capsize_speed: t.d_capsize,
                        })
                        .collect(),
                },
            }),
        stable_intervals: a.stable_intervals.clone(),
        double_roots: a.double_roots.clone(),
        margins: JsonMargins {
            stable_width: a.margins.stable_width,
            max_stability: a.margins.max_stability,
            max_stability_speed: a.margins.max_stability_speed,
            weave_frequency: a.margins.weave_frequency,
            bounded_from: a.margins.bounded.map(|b| b.0),
            bounded_to: a.margins.bounded.map(|b| b.1),
            bounded_width: a.margins.bounded_width,
            max_stability_kind: a.margins.max_stability_kind.as_str(),
        },
        bounded_intervals: a.bounded_intervals.clone(),
        sensitivities,
        sensitivity_units,
        weave_at: args.weave_at.map(|v| {
            let w = whipple::control::weave(&m, v);
            JsonWeaveAt {
                speed: v + 0.0,
                weave_period: w.map(|w| w.period),
                weave_phase_lag_deg: w.map(|w| w.phase_lag.to_degrees() + 0.0),
            }
        }),
        nonlinear_check: nonlinear,
    };
    match args.format {
        Format::Json => super::out(&format!(
            "{}\n",
            super::format::without_negative_zeros(&serde_json::to_string_pretty(&report)?)
        )),
        Format::Text => {
            let mut t = text(&report, &a, args.convention);
            if let Some(w) = &report.weave_at {
                t += &weave_text(w);
            }
            if let Some(rows) = &rows {
                t += &sensitivity_text(rows);
            }
            if let Some(c) = &report.nonlinear_check {
                t += &nonlinear_text(c);
            }
            super::out(&t)
        }
    }
}

/// The `--nonlinear-check` line.
fn nonlinear_text(c: &JsonNonlinearCheck) -> String {
    format!(
        "\nnonlinear check: largest eigenvalue difference {} 1/s at {} m/s over {} speeds (the \
         nonlinear model linearized by automatic differentiation against the linear equations; the \
         seed's finite differences gave up to 1.5e-5 1/s on the Schwinn Crown)\n",
        full(c.max_difference),
        full(c.speed),
        c.speeds
    )
}

/// The `--weave-at` lines.
fn weave_text(w: &JsonWeaveAt) -> String {
    let mut s = String::new();
    let _ = writeln!(s);
    match (w.weave_period, w.weave_phase_lag_deg) {
        (Some(t), Some(lag)) => {
            let _ = writeln!(s, "weave at {} m/s:", full(w.speed));
            let _ = writeln!(s, "    weave period    = {} s", full(t));
            let _ = writeln!(
                s,
                "    weave phase lag = {} deg (the steer behind the lean; positive: the steer lags)",
                full(lag)
            );
        }
        _ => {
            let _ = writeln!(
                s,
                "weave at {} m/s: none (no oscillatory weave at this speed)",
                full(w.speed)
            );
        }
    }
    s
}

/// The sensitivity table: a value, `none` without that speed, `NaN` where undefined.
fn sensitivity_text(rows: &[SensRow]) -> String {
    let mut s = String::new();
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "sensitivities ({SENS_METHOD}; units: (m/s) per unit of the parameter; NaN: undefined, \
         none: no such speed):"
    );
    let _ = writeln!(
        s,
        "    {:<10} {:<24} {:>24} {:>24} {:>24}",
        "parameter", "unit", "d_weave_speed_d_<p>", "d_capsize_speed_d_<p>", "d_stable_width_d_<p>"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "    {:<10} {:<24} {:>24} {:>24} {:>24}",
            r.name,
            r.unit,
            opt(r.d.weave),
            opt(r.d.capsize),
            full(r.d.stable_width)
        );
    }
    s
}

fn text(r: &Report, a: &Analysis, convention: Convention) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "name = {}", super::format::shown(&r.name));
    if let Some(d) = &r.changed {
        let _ = writeln!(s, "set = {d} (by --set: not the bike file's values)");
    }
    let _ = writeln!(s, "g = {} m/s^2", full(r.g));
    let _ = writeln!(
        s,
        "speed range = {} to {} m/s",
        full(r.speed_range[0]),
        full(r.speed_range[1])
    );
    let _ = match convention {
        Convention::Benchmark => writeln!(
            s,
            "convention: benchmark (lean and steer right positive; K0 without g)"
        ),
        Convention::Jbike6 => writeln!(
            s,
            "convention: jbike6 (steer left positive; K0 printed as g*K0)"
        ),
    };
    let _ = writeln!(s);
    let k0_unit = match convention {
        Convention::Benchmark => "kg m",
        Convention::Jbike6 => "N m, this is g*K0",
    };
    s += &matrix("M0", &r.matrices.M0, "kg m^2");
    s += &matrix("C1", &r.matrices.C1, "kg m");
    s += &matrix("K0", &r.matrices.K0, k0_unit);
    s += &matrix("K2", &r.matrices.K2, "kg");
    let _ = writeln!(s);
    let _ = writeln!(s, "stable speed intervals (m/s):");
    if a.stable_intervals.is_empty() {
        let _ = writeln!(s, "    none in the range");
    }
    for i in &a.stable_intervals {
        let _ = writeln!(
            s,
            "    {:>24} ({:<7}) to {:>24} ({})",
            full(i.from),
            i.from_kind.as_str(),
            full(i.to),
            i.to_kind.as_str()
        );
    }
    let _ = writeln!(s, "weave speed   = {}", opt_unit(r.weave_speed, "m/s"));
    let _ = writeln!(s, "capsize speed = {}", opt_unit(r.capsize_speed, "m/s"));
    let _ = writeln!(
        s,
        "certified     = {} ({})",
        r.certified,
        match a.certified {
            Certified::Double => "every sign decided within its double-precision rounding bound",
            Certified::Exact => "a sign the double-precision bound left open, decided exactly",
            Certified::Neutral =>
                "a stability condition is exactly zero in the range: those speeds are not stable",
        }
    );
    if let Some(sp) = &r.spread {
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "spread from the parameter uncertainties ({SPREAD_METHOD}):"
        );
        let _ = writeln!(
            s,
            "    weave_speed_sigma   = {}",
            opt_unit(sp.weave_speed_sigma, "m/s")
        );
        let _ = writeln!(
            s,
            "    capsize_speed_sigma = {}",
            opt_unit(sp.capsize_speed_sigma, "m/s")
        );
        for t in &sp.uncertainty.parameters {
            let _ = writeln!(
                s,
                "    {:<20} = {} +/- {} {}   d(weave)/dp = {}, d(capsize)/dp = {}",
                t.name,
                full(t.value),
                full(t.sigma),
                t.unit,
                opt(t.d_weave_speed),
                opt(t.d_capsize_speed)
            );
        }
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "double roots:");
    if a.double_roots.is_empty() {
        let _ = writeln!(s, "    none in the range");
    }
    for d in &a.double_roots {
        let _ = writeln!(
            s,
            "    v = {:>24} m/s   lambda = {:>24} 1/s",
            full(d.speed),
            full(d.eigenvalue)
        );
    }
    let _ = writeln!(s);
    let m = &r.margins;
    let _ = writeln!(s, "margins:");
    let _ = writeln!(s, "    stable_width        = {} m/s", full(m.stable_width));
    let _ = writeln!(s, "    max_stability       = {} 1/s", full(m.max_stability));
    let _ = writeln!(
        s,
        "    max_stability_speed = {} m/s",
        full(m.max_stability_speed)
    );
    let _ = writeln!(
        s,
        "    max_stability_kind  = {} ({})",
        m.max_stability_kind,
        match m.max_stability_kind {
            "range" => "at an end of the speed range",
            "double_root" => "at a double root",
            "kink" => "where two eigenvalues' real parts meet",
            _ => "at a smooth minimum of one eigenvalue's real part",
        }
    );
    let _ = writeln!(
        s,
        "    weave_frequency     = {}",
        opt_unit(m.weave_frequency, "rad/s")
    );
    let _ = writeln!(
        s,
        "    bounded_from        = {}",
        opt_unit(m.bounded_from, "m/s")
    );
    let _ = writeln!(
        s,
        "    bounded_to          = {}",
        opt_unit(m.bounded_to, "m/s")
    );
    let _ = writeln!(s, "    bounded_width       = {} m/s", full(m.bounded_width));
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "bounded-growth intervals (m/s, every eigenvalue with Re > 0 has |lambda| <= 4 1/s):"
    );
    if r.bounded_intervals.is_empty() {
        let _ = writeln!(s, "    none in the range");
    }
    for i in &r.bounded_intervals {
        let _ = writeln!(
            s,
            "    {:>24} ({:<11}) to {:>24} ({})",
            full(i.from),
            i.from_kind.as_str(),
            full(i.to),
            i.to_kind.as_str()
        );
    }
    s
}
