//! BicycleParameters' benchmark files, `<Name>Benchmark.txt` (Moore, `moorepants/BicycleParameters`,
//! `data/bicycles/<Name>/Parameters/`).
//!
//! One parameter a line, `symbol = value` or `symbol = value+/-uncertainty` (spaces allowed around each
//! part), in the benchmark's symbols and SI units, `lam` in radians, the uncertainty one standard
//! deviation (`+/-0.0` when unknown):
//!
//! ```text
//! w = 1.02+/-0.0
//! c = 0.08+/-0.001
//! lam = 0.314159265358979323846+/-0.0
//! g = 9.81+/-0.0
//! ```
//!
//! The symbols are the benchmark's, [`crate::bike::Benchmark::NAMES`] (`w`, `c`, `lam`, `g`, `rR`, …,
//! `IFyy`); as in BicycleParameters, `IByy` and `IHyy` may be left out (they
//! are then 0), and the out-of-plane terms `yB`, `yH`, `IBxy`, `IByz`, `IHxy`, `IHyz` may appear but must
//! be 0 (the model is symmetric about the bicycle's plane). Lines starting with `#` are comments, as is
//! anything after a `#`; blank lines are skipped. As BicycleParameters does, several comma-separated
//! values on one line are averaged (the uncertainty of the mean of independent values:
//! sqrt(Σ σᵢ²)/n), and a value may be written `(1.20+/-0.05)e-3`, as Python's `uncertainties` prints it.
//!
//! The bike's name is the comment `# name: …` that whipple writes first, or else the file name without
//! `Benchmark.txt` (`CrescendoBenchmark.txt` is `Crescendo`), as BicycleParameters names its bicycles.
//! whipple writes the parameters in the order above, every number in shortest round-trip form, and an
//! uncertainty on every line (`+/-0.0` where there is none), as `BenchmarkBenchmark.txt` does.

use std::fmt::Write as _;
use std::path::Path;

use super::inertia::{PlanarBody, combine_uncertain};
use super::warning::{FileNote, Severity, num};
use super::{Benchmark, Bike, BikeError, Description};
use crate::doc::{DocError, Location, closest};

/// The symbols that may be left out (0 when absent), as in BicycleParameters.
const OPTIONAL: [&str; 2] = ["IByy", "IHyy"];

/// Out-of-plane symbols that BicycleParameters allows (of the bodies B and H, of a rider, and of the
/// split front frame G and S); the symmetric model needs them to be 0.
const OUT_OF_PLANE: [&str; 12] = [
    "yB", "yH", "IBxy", "IByz", "IHxy", "IHyz", "yG", "yS", "IGxy", "IGyz", "ISxy", "ISyz",
];

/// An out-of-plane value within this of 0 is read as 0 (`yB = 2.8e-08` in a measured rider).
pub const OUT_OF_PLANE_TOL: f64 = 1e-6;

/// A wheel's moment about its z axis, redundant with the diametral one: (symbol, the diametral one).
const WHEEL_ZZ: [(&str, &str); 2] = [("IRzz", "IRxx"), ("IFzz", "IFxx")];

/// A body's symbols in the order of [`PlanarBody::to_array`]: the rear frame B (or a rider).
pub(crate) const BODY_B: [&str; 7] = ["mB", "xB", "zB", "IBxx", "IBxz", "IByy", "IBzz"];
/// The front frame H.
const BODY_H: [&str; 7] = ["mH", "xH", "zH", "IHxx", "IHxz", "IHyy", "IHzz"];
/// The front frame split: the handlebar G.
const BODY_G: [&str; 7] = ["mG", "xG", "zG", "IGxx", "IGxz", "IGyy", "IGzz"];
/// The front frame split: the fork S.
const BODY_S: [&str; 7] = ["mS", "xS", "zS", "ISxx", "ISxz", "ISyy", "ISzz"];

/// Relative tolerance for rounding in the redundant values' checks.
const ROUNDING: f64 = 1e-9;

/// Whether `name` is a symbol of a BicycleParameters benchmark file (for recognising the format).
pub(crate) fn is_symbol(name: &str) -> bool {
    Benchmark::index_of(name).is_some()
        || OUT_OF_PLANE.contains(&name)
        || WHEEL_ZZ.iter().any(|&(zz, _)| zz == name)
        || BODY_G.contains(&name)
        || BODY_S.contains(&name)
}

/// Whether `name` is a symbol of a rider's file (the rider's body B, out-of-plane terms included).
pub(crate) fn is_rider_symbol(name: &str) -> bool {
    BODY_B.contains(&name) || ["yB", "IBxy", "IByz"].contains(&name)
}

/// Why a value of a BicycleParameters file cannot be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
enum ValueError {
    /// Nothing where a number should be.
    #[error("a number is missing")]
    Missing,
    /// NaN or an infinity.
    #[error("`{0}` must be a finite number")]
    NotFinite(String),
    /// A number followed by something else, a unit or junk: `(rest, number)`.
    #[error(
        "unexpected `{0}` after the number {1}: values are plain numbers in SI units \
         (m, kg, kg m^2, rad, m/s^2), without units"
    )]
    AfterNumber(String, String),
    /// Not a number at all.
    #[error("`{0}` is not a number")]
    NotANumber(String),
    /// Something after `(x+/-s)` that is not an exponent letter.
    #[error("unexpected `{0}` after `)`: expected an exponent such as `e-3`")]
    AfterParenthesis(String),
    /// An exponent letter with no integer after it (the text after the letter).
    #[error("`e{0}` is not an exponent such as `e-3`")]
    BadExponent(String),
    /// A negative uncertainty.
    #[error("the uncertainty {0} must be >= 0")]
    NegativeSigma(f64),
}

/// A finite number in Python's float syntax, or the reason it is not one.
fn number(s: &str) -> Result<f64, ValueError> {
    let t = s.trim();
    if t.is_empty() {
        return Err(ValueError::Missing);
    }
    match t.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err(ValueError::NotFinite(t.to_string())),
        Err(_) => {
            // The longest prefix that is a number: what follows is then a unit (`0.08 m`) or junk.
            let prefix = (1..=t.len())
                .rev()
                .filter(|&k| t.is_char_boundary(k))
                .find(|&k| t[..k].trim_end().parse::<f64>().is_ok());
            match prefix {
                Some(k) => Err(ValueError::AfterNumber(
                    t[k..].trim().to_string(),
                    t[..k].trim_end().to_string(),
                )),
                None => Err(ValueError::NotANumber(t.to_string())),
            }
        }
    }
}

/// One value, `x`, `x+/-s` or `(x+/-s)e-3`: the value and its uncertainty (0 when not given).
fn one_value(s: &str) -> Result<(f64, f64), ValueError> {
    let t = s.trim();
    if let Some(inner) = t.strip_prefix('(')
        && let Some((body, exp)) = inner.split_once(')')
    {
        let scale = match exp.trim() {
            "" => 1.0,
            e => {
                let e = e
                    .strip_prefix(['e', 'E'])
                    .ok_or_else(|| ValueError::AfterParenthesis(e.to_string()))?;
                let k: i32 = e
                    .parse()
                    .map_err(|_| ValueError::BadExponent(e.to_string()))?;
                10f64.powi(k)
            }
        };
        let (x, sigma) = one_value(body)?;
        return Ok((x * scale, sigma * scale));
    }
    match t.split_once("+/-") {
        Some((x, sigma)) => {
            let x = number(x)?;
            let sigma = number(sigma)?;
            if sigma < 0.0 {
                return Err(ValueError::NegativeSigma(sigma));
            }
            Ok((x, sigma))
        }
        None => Ok((number(t)?, 0.0)),
    }
}

/// A parsed line: symbol, value, uncertainty.
pub(crate) struct Entry {
    pub(crate) symbol: String,
    pub(crate) value: f64,
    pub(crate) sigma: f64,
    pub(crate) line: usize,
}

/// The lines of a BicycleParameters file: the `# name:` comment, the entries in file order, and the
/// notes on what was read (out-of-plane values within [`OUT_OF_PLANE_TOL`] of 0 read as 0).
pub(crate) struct Entries {
    pub(crate) file: String,
    pub(crate) name: Option<String>,
    pub(crate) list: Vec<Entry>,
    pub(crate) notes: Vec<FileNote>,
}

impl Entries {
    /// The entry of `symbol`, if given.
    pub(crate) fn get(&self, symbol: &str) -> Option<&Entry> {
        self.list.iter().find(|e| e.symbol == symbol)
    }

    /// The location of line `line`.
    pub(crate) fn at(&self, line: Option<usize>) -> Location {
        Location::new(self.file.clone(), line)
    }

    /// A body's values and uncertainties from its seven symbols (all given: the caller checks).
    fn body(&self, symbols: &[&str; 7]) -> (PlanarBody, [f64; 7]) {
        let e = symbols.map(|s| self.get(s).map_or((0.0, 0.0), |e| (e.value, e.sigma)));
        (PlanarBody::from_array(e.map(|p| p.0)), e.map(|p| p.1))
    }
}

/// Read the lines of a BicycleParameters file (see the module documentation): every line a known
/// symbol ([`is_symbol`]) given once, with a value that is a number.
pub(crate) fn read_entries(text: &str, path: &Path) -> Result<Entries, BikeError> {
    let file = path.display().to_string();
    let line_err =
        |line: usize, text: &str, message: String| BikeError::line(&file, line, text, message);
    let mut name: Option<String> = None;
    let mut entries: Vec<Entry> = Vec::new();
    let mut notes = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let t = raw.trim();
        if let Some(comment) = t.strip_prefix('#') {
            if name.is_none()
                && let Some(n) = comment.trim().strip_prefix("name:")
            {
                name = Some(n.trim().to_string());
            }
            continue;
        }
        let code = t.split('#').next().unwrap_or("").trim();
        if code.is_empty() {
            continue;
        }
        let Some((symbol, value)) = code.split_once('=') else {
            return Err(line_err(
                line,
                raw,
                "expected `symbol = value` or `symbol = value+/-uncertainty`".into(),
            ));
        };
        let symbol = symbol.trim();
        if symbol.is_empty()
            || !symbol
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_')
        {
            return Err(line_err(
                line,
                raw,
                format!("`{symbol}` is not a parameter symbol such as `c` or `IBxz`"),
            ));
        }
        if !is_symbol(symbol) {
            let names = Benchmark::NAMES
                .iter()
                .chain(OUT_OF_PLANE.iter())
                .chain(WHEEL_ZZ.iter().map(|(zz, _)| zz))
                .chain(BODY_G.iter())
                .chain(BODY_S.iter())
                .copied();
            let hint = closest(symbol, names)
                .map(|c| format!("; did you mean `{c}`?"))
                .unwrap_or_default();
            return Err(line_err(
                line,
                raw,
                format!("unknown parameter `{symbol}`: not a benchmark symbol{hint}"),
            ));
        }
        if let Some(first) = entries.iter().find(|e| e.symbol == symbol) {
            return Err(line_err(
                line,
                raw,
                format!("`{symbol}` is given twice: first on line {}", first.line),
            ));
        }
        let values: Vec<(f64, f64)> = value
            .split(',')
            .map(one_value)
            .collect::<Result<_, _>>()
            .map_err(|m| line_err(line, raw, m.to_string()))?;
        let n = values.len() as f64;
        let mut mean = values.iter().map(|v| v.0).sum::<f64>() / n;
        let mut sigma = if values.len() == 1 {
            values[0].1
        } else {
            values.iter().map(|v| v.1 * v.1).sum::<f64>().sqrt() / n
        };
        if OUT_OF_PLANE.contains(&symbol) {
            if mean.abs() > OUT_OF_PLANE_TOL {
                return Err(line_err(
                    line,
                    raw,
                    format!(
                        "`{symbol}` must be 0 (it is {}; values within {OUT_OF_PLANE_TOL:e} of 0 are read \
                         as 0): the Whipple model here is symmetric about the bicycle's plane",
                        num(mean)
                    ),
                ));
            }
            if mean != 0.0 || sigma != 0.0 {
                let given = if sigma != 0.0 {
                    format!("{}+/-{}", num(mean), num(sigma))
                } else {
                    num(mean)
                };
                notes.push(FileNote::new(
                    Severity::Note,
                    Location::new(file.clone(), Some(line)),
                    format!(
                        "`{symbol}` = {given} is read as 0: the model is symmetric about the bicycle's \
                         plane, and an out-of-plane value within {OUT_OF_PLANE_TOL:e} of 0 is taken as \
                         rounding"
                    ),
                ));
            }
            (mean, sigma) = (0.0, 0.0);
        }
        entries.push(Entry {
            symbol: symbol.to_string(),
            value: mean,
            sigma,
            line,
        });
    }
    if entries.is_empty() {
        return Err(DocError::Empty {
            location: Location::new(file.clone(), None),
            hint: ": a BicycleParameters file has lines such as `c = 0.08+/-0.001`".into(),
        }
        .into());
    }
    Ok(Entries {
        file,
        name,
        list: entries,
        notes,
    })
}

/// `|a - b|` within their combined uncertainty, and rounding.
fn agree(a: (f64, f64), b: (f64, f64)) -> bool {
    (a.0 - b.0).abs() <= a.1.hypot(b.1) + ROUNDING * a.0.abs().max(b.0.abs())
}

/// A value with its uncertainty for a message: `0.3 +/- 0.01`, or `0.3` without one.
fn with_sigma(x: f64, s: f64) -> String {
    if s == 0.0 {
        num(x)
    } else {
        format!("{} +/- {}", num(x), num(s))
    }
}

/// `IRzz` and `IFzz`, the wheels' moments about their z axes: equal to the diametral ones within
/// their uncertainty, else a warning (the model uses the diametral ones).
fn check_wheel_zz(e: &Entries, notes: &mut Vec<FileNote>) {
    for (zz, xx) in WHEEL_ZZ {
        let (Some(z), Some(x)) = (e.get(zz), e.get(xx)) else {
            continue;
        };
        if !agree((z.value, z.sigma), (x.value, x.sigma)) {
            notes.push(FileNote::new(
                Severity::Warning,
                e.at(Some(z.line)),
                format!(
                    "`{zz}` = {} differs from the diametral moment `{xx}` = {} by {}, more than their \
                     uncertainty {}: the model takes the wheel as symmetric about its axle and uses `{xx}`",
                    with_sigma(z.value, z.sigma),
                    with_sigma(x.value, x.sigma),
                    num((z.value - x.value).abs()),
                    num(z.sigma.hypot(x.sigma))
                ),
            ));
        }
    }
}

/// The front frame split into the handlebar G and the fork S (as BicycleParameters measures some
/// bicycles), beside H itself: G + S combined by the parallel-axis theorem must give H within the
/// uncertainties, else a warning for each value that differs; H is what the model uses.
fn check_split_front(e: &Entries, notes: &mut Vec<FileNote>) -> Result<(), BikeError> {
    let split = BODY_G.iter().chain(BODY_S.iter());
    if !split.clone().any(|s| e.get(s).is_some()) {
        return Ok(());
    }
    let missing: Vec<String> = split
        .filter(|s| e.get(s).is_none())
        .map(|s| format!("`{s}`"))
        .collect();
    if !missing.is_empty() {
        return Err(BikeError::Missing {
            location: e.at(None),
            what: "parameters of the split front frame (handlebar G and fork S; or leave them all out)"
                .into(),
            missing,
        });
    }
    let ((g, sg), (s, ss)) = (e.body(&BODY_G), e.body(&BODY_S));
    let (gs, gs_sigma) = combine_uncertain(g, &sg, s, &ss);
    let mut agreeing = true;
    for (k, symbol) in BODY_H.iter().enumerate() {
        let Some(h) = e.get(symbol) else {
            continue;
        };
        if agree((gs[k], gs_sigma[k]), (h.value, h.sigma)) {
            continue;
        }
        agreeing = false;
        notes.push(FileNote::new(
            Severity::Warning,
            e.at(Some(h.line)),
            format!(
                "the split front frame gives `{symbol}` = {} (the handlebar G and the fork S combined by \
                 the parallel-axis theorem), but the file has `{symbol}` = {}: they differ by {}, more \
                 than their combined uncertainty {}; the model uses H",
                with_sigma(gs[k], gs_sigma[k]),
                with_sigma(h.value, h.sigma),
                num((gs[k] - h.value).abs()),
                num(gs_sigma[k].hypot(h.sigma))
            ),
        ));
    }
    if agreeing {
        notes.push(FileNote::new(
            Severity::Note,
            e.at(None),
            "the front frame is also given split into the handlebar G and the fork S; G + S combined by \
             the parallel-axis theorem agree with H within the uncertainties, and the model uses H",
        ));
    }
    Ok(())
}

impl Bike {
    /// Parse the text of a BicycleParameters benchmark file (see the module documentation); `path` is
    /// used in messages, for the bike's name when the file has no `# name:` comment, and kept as the
    /// bike's origin. The uncertainties become the bike's ([`Bike::uncertainties`]); what the reader
    /// has to say about redundant values and values read as 0 becomes its [`Bike::file_notes`].
    ///
    /// # Errors
    ///
    /// A line that is not `symbol = value[+/-uncertainty]` ([`BikeError::Line`], with the file, the line
    /// number and the line), a value that is not a number or has a unit, an unknown or repeated symbol,
    /// an out-of-plane term farther than [`OUT_OF_PLANE_TOL`] from 0, missing parameters
    /// ([`BikeError::Missing`], naming each), a split front frame with some of its values missing, or a
    /// file that holds only a rider ([`BikeError::RiderOnly`]). Validity rules are not checked here: see
    /// [`Bike::validate`].
    pub fn from_bicycleparameters_str(
        text: &str,
        path: impl AsRef<Path>,
    ) -> Result<Bike, BikeError> {
        let path = path.as_ref();
        let e = read_entries(text, path)?;
        let mut values = [0.0; Benchmark::COUNT];
        let mut lines = vec![None; Benchmark::COUNT];
        let mut sigmas = Vec::new();
        let mut missing = Vec::new();
        for (slot, p) in Benchmark::PARAMS.iter().enumerate() {
            match e.get(p.symbol) {
                Some(entry) => {
                    values[slot] = entry.value;
                    lines[slot] = Some(entry.line);
                    sigmas.push((slot, entry.sigma));
                }
                None if OPTIONAL.contains(&p.symbol) => {}
                None => missing.push(format!("`{}` ({}, {})", p.symbol, p.short, p.unit)),
            }
        }
        if !missing.is_empty() {
            if e.list.iter().all(|x| is_rider_symbol(&x.symbol)) {
                return Err(BikeError::RiderOnly {
                    location: e.at(None),
                });
            }
            return Err(BikeError::Missing {
                location: e.at(None),
                what: "parameters of a BicycleParameters file".into(),
                missing,
            });
        }
        let mut notes = e.notes.clone();
        check_wheel_zz(&e, &mut notes);
        check_split_front(&e, &mut notes)?;
        let name = e.name.clone().unwrap_or_else(|| name_from_path(path));
        let bike = Bike::new(name, Description::Benchmark(Benchmark::from_array(values)))
            .with_origin(e.file, lines)
            .with_notes(notes);
        Ok(bike.with_sigma_slots(sigmas))
    }

    /// The bike as a BicycleParameters benchmark file (see the module documentation), converted to the
    /// benchmark description if needed; every value with its uncertainty (`+/-0.0` where there is
    /// none), at full precision.
    pub fn to_bicycleparameters_string(&self) -> String {
        let c = self.convert_to_benchmark();
        let b = c.bike.benchmark();
        let mut s = String::new();
        let name = self.name.replace(['\n', '\r'], " ");
        let _ = writeln!(s, "# name: {name}");
        let _ = writeln!(
            s,
            "# Benchmark parameters (Meijaard et al. 2007), SI units, lam in radians, value+/-standard \
             uncertainty; written by whipple {}.",
            env!("CARGO_PKG_VERSION")
        );
        for (slot, (symbol, x)) in Benchmark::NAMES.iter().zip(b.to_array()).enumerate() {
            let sigma = c
                .bike
                .sigma_slots()
                .iter()
                .find(|&&(s, _)| s == slot)
                .map_or(0.0, |&(_, s)| s);
            let _ = writeln!(s, "{symbol} = {x:?}+/-{sigma:?}");
        }
        s
    }
}

/// The bike name from a BicycleParameters file name: `CrescendoBenchmark.txt` is `Crescendo`.
pub(crate) fn name_from_path(path: &Path) -> String {
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("BicycleParameters bike");
    match stem.strip_suffix("Benchmark") {
        Some(n) if !n.is_empty() => n.to_string(),
        _ => stem.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_with_and_without_uncertainty() {
        assert_eq!(one_value("0.080+/-0.001"), Ok((0.08, 0.001)));
        assert_eq!(one_value(" 0.08 +/- 0.01 "), Ok((0.08, 0.01)));
        assert_eq!(one_value("1.02"), Ok((1.02, 0.0)));
        let (x, s) = one_value("(1.20+/-0.05)e-3").unwrap();
        assert!((x - 1.2e-3).abs() < 1e-18 && (s - 5e-5).abs() < 1e-19);
        let message = |s: &str| one_value(s).unwrap_err().to_string();
        assert!(message("0.08 m").contains("without units"));
        assert!(message("0.08+/-0.001 m").contains("without units"));
        assert_eq!(
            message("0.08 kg m"),
            "unexpected `kg m` after the number 0.08: values are plain numbers in SI units \
             (m, kg, kg m^2, rad, m/s^2), without units"
        );
        assert!(message("abc").contains("not a number"));
        assert!(message("nan").contains("finite"));
        assert_eq!(message("1+/--1"), "the uncertainty -1 must be >= 0");
        assert_eq!(
            message("(1+/-0)x"),
            "unexpected `x` after `)`: expected an exponent such as `e-3`"
        );
        assert_eq!(
            message("(1+/-0)e3.5"),
            "`e3.5` is not an exponent such as `e-3`"
        );
    }

    #[test]
    fn file_names_give_bike_names() {
        assert_eq!(
            name_from_path(Path::new("a/CrescendoBenchmark.txt")),
            "Crescendo"
        );
        assert_eq!(
            name_from_path(Path::new("BenchmarkBenchmark.txt")),
            "Benchmark"
        );
        assert_eq!(name_from_path(Path::new("bike.txt")), "bike");
    }
}
