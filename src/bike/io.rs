//! Bike files: reading (`Bike::load`, `Bike::parse`, `Bike::from_toml_str`) and writing
//! (`Bike::to_toml_string`), and the recognition of the file format by content ([`FileFormat::detect`]).
//!
//! Writing uses Rust's shortest round-trip form of every number (`{:?}`), and angles in radians, so that
//! parsing the written text gives back bit-identical parameters.

use std::fmt::Write as _;
use std::path::Path;

use super::jbike6::{Body, FrontBody, FrontPosition, Jbike6, Wheel};
use super::params::JB_SLOTS;
use super::{Benchmark, Bike, BikeError, Description};
use crate::doc::{DocError, Document, Table, closest};

/// What an empty bike file should contain.
const FORMAT_HINT: &str = "a bike file needs `format = \"benchmark\"` or `format = \"jbike6\"`";

/// `key = value` padded so that the comments line up.
fn entry(s: &mut String, key: &str, value: f64, comment: &str) {
    let kv = format!("{key} = {}", toml_f64(value));
    let width = 30.max(kv.len() + 1);
    let _ = writeln!(s, "{kv:<width$}# {comment}");
}

/// An angle in degrees for a comment, rounded to 10 decimals.
fn degrees(x: f64) -> String {
    let d = (x.to_degrees() * 1e10).round() / 1e10;
    format!("{d} deg")
}

/// The kinds of bike file whipple reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FileFormat {
    /// A TOML bike file (`format = "benchmark"` or `format = "jbike6"`).
    Toml,
    /// A JBike6 `JBini*.m` file (MATLAB assignments; [`crate::bike::jbini`]).
    Jbini,
    /// A BicycleParameters `<Name>Benchmark.txt` file ([`crate::bike::bicycleparameters`]).
    BicycleParameters,
}

impl FileFormat {
    /// A short name for messages: `TOML`, `JBini`, `BicycleParameters`.
    pub fn name(self) -> &'static str {
        match self {
            FileFormat::Toml => "TOML",
            FileFormat::Jbini => "JBini",
            FileFormat::BicycleParameters => "BicycleParameters",
        }
    }

    /// The format of a bike file, recognised by its content; the extension (`.m`, `.txt`, other) decides
    /// only when the content does not (an empty file, say).
    ///
    /// TOML, as soon as one line shows it: a `format` key, a `[table]` header or a double-quoted string
    /// value (outside a statement ending in `;`). Otherwise the signs are counted: for JBini, `%`
    /// comments, statements ending in `;` and JBike6's variable names (`wheelbase`, `Drearwheel`,
    /// `mrider`…); for BicycleParameters, values with `+/-` (two) and the benchmark symbols (`w`, `c`,
    /// `lam`, `IBxz`…) as names; the kind with more wins, JBini a tie.
    pub fn detect(text: &str, path: &Path) -> FileFormat {
        let (mut jbini, mut bp) = (0usize, 0usize);
        for line in text.lines() {
            let t = line.trim();
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            if t.starts_with('%') {
                jbini += 1;
                continue;
            }
            let code = t.split('%').next().unwrap_or(t).trim_end();
            let statement = code.ends_with(';');
            if statement {
                jbini += 1;
            } else if is_toml_header(t) {
                return FileFormat::Toml;
            }
            let Some((key, value)) = code.split_once('=') else {
                continue;
            };
            let (key, value) = (key.trim(), value.trim());
            if !statement && (key == "format" || value.starts_with('"')) {
                return FileFormat::Toml;
            }
            if super::jbini::is_jbini_name(key) {
                jbini += 1;
            }
            if value.contains("+/-") {
                bp += 2;
            }
            if super::bicycleparameters::is_symbol(key) {
                bp += 1;
            }
        }
        let best = jbini.max(bp);
        if best == 0 {
            return match path.extension().and_then(|e| e.to_str()) {
                Some(e) if e.eq_ignore_ascii_case("m") => FileFormat::Jbini,
                Some(e) if e.eq_ignore_ascii_case("txt") => FileFormat::BicycleParameters,
                _ => FileFormat::Toml,
            };
        }
        if jbini >= bp {
            FileFormat::Jbini
        } else {
            FileFormat::BicycleParameters
        }
    }
}

/// Whether a line is a TOML table header, `[name]` or `[[name]]` (dotted names allowed).
fn is_toml_header(line: &str) -> bool {
    let t = line.split('#').next().unwrap_or("").trim();
    let inner = t
        .strip_prefix("[[")
        .and_then(|r| r.strip_suffix("]]"))
        .or_else(|| t.strip_prefix('[').and_then(|r| r.strip_suffix(']')));
    inner.is_some_and(|n| {
        !n.trim().is_empty()
            && n.chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-. \"".contains(c))
    })
}

impl Bike {
    /// Read and parse a bike file of any kind, recognised by its content (see [`Bike::parse`]).
    pub fn load(path: impl AsRef<Path>) -> Result<Bike, BikeError> {
        let path = path.as_ref();
        let text = crate::doc::read_text(path).map_err(|e| io_error(path, "read the file", e))?;
        Bike::parse(&text, path)
    }

    /// Parse the text of a bike file of any kind: TOML ([`Bike::from_toml_str`]), JBini
    /// ([`Bike::from_jbini_str`]) or BicycleParameters ([`Bike::from_bicycleparameters_str`]), as
    /// [`FileFormat::detect`] recognises it; `path` is used in messages, for the kind when the content
    /// does not tell, and for the name of a bike whose file has none.
    pub fn parse(text: &str, path: impl AsRef<Path>) -> Result<Bike, BikeError> {
        let path = path.as_ref();
        match FileFormat::detect(text, path) {
            FileFormat::Toml => Bike::from_toml_str(text, path),
            FileFormat::Jbini => Bike::from_jbini_str(text, path),
            FileFormat::BicycleParameters => Bike::from_bicycleparameters_str(text, path),
        }
    }

    /// Parse the text of a bike file; `path` is used in messages and kept as the bike's origin.
    ///
    /// Every problem is an error with the file, the line and the key: TOML syntax, an empty file, a
    /// missing or unknown `format`, unknown keys (with the closest valid one), missing keys, values of the
    /// wrong type, NaN or infinite values, both `key` and `key_deg`. Validity rules are not checked here:
    /// see [`Bike::validate`].
    pub fn from_toml_str(text: &str, path: impl AsRef<Path>) -> Result<Bike, BikeError> {
        let doc = Document::parse(path, text)?;
        if doc.is_empty() {
            return Err(doc.empty_error(FORMAT_HINT).into());
        }
        let root = doc.root();
        let format_item = root
            .get("format")
            .ok_or_else(|| root.missing("format", " (\"benchmark\" or \"jbike6\")"))?;
        let format = format_item.as_str()?;
        let (description, lines) = match format {
            "benchmark" => parse_benchmark(&root)?,
            "jbike6" => parse_jbike6(&root)?,
            _ => {
                return Err(format_item
                    .error("must be \"benchmark\" or \"jbike6\"")
                    .into());
            }
        };
        let name = root.str("name")?.to_string();
        let about = root.opt_str("description")?.map(str::to_string);
        let mut bike = Bike::new(name, description).with_origin(doc.path().to_string(), lines);
        bike.about = about;
        if let Some(t) = root.opt_table("uncertainty")? {
            let sigmas = parse_uncertainty(&t, &bike)?;
            bike = bike.with_sigma_slots(sigmas);
        }
        Ok(bike)
    }

    /// The bike as the text of a bike file in its own description, at full precision (angles in radians).
    pub fn to_toml_string(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "name = {}", toml_string(&self.name));
        let _ = writeln!(s, "format = \"{}\"", self.format());
        if let Some(about) = &self.about {
            let _ = writeln!(s, "description = {}", toml_string(about));
        }
        match &self.description {
            Description::Benchmark(b) => write_benchmark(&mut s, b),
            Description::Jbike6(j) => write_jbike6(&mut s, j),
        }
        if self.has_uncertainties() {
            let _ = writeln!(
                s,
                "\n[uncertainty]\n# Standard uncertainties (one standard deviation) of the parameters above, in their\n\
                 # units (angles in radians)."
            );
            for &(slot, sigma) in self.sigma_slots() {
                entry(
                    &mut s,
                    self.description.slot_name(slot),
                    sigma,
                    self.description.slot_unit(slot),
                );
            }
        }
        s
    }

    /// Write [`Bike::to_toml_string`] to a file.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), BikeError> {
        let path = path.as_ref();
        std::fs::write(path, self.to_toml_string())
            .map_err(|e| io_error(path, "write the file", e).into())
    }
}

/// The error for a bike file that cannot be read or written.
fn io_error(path: &Path, action: &'static str, e: std::io::Error) -> DocError {
    DocError::io(path, action, e)
}

/// The keys allowed at the top level of every bike file.
const COMMON_KEYS: [&str; 4] = ["name", "format", "description", "uncertainty"];

/// The `[uncertainty]` table of a bike file: standard uncertainties by parameter name, `_deg` names in
/// degrees, each a finite number >= 0, one per parameter.
fn parse_uncertainty(t: &Table<'_, '_>, bike: &Bike) -> Result<Vec<(usize, f64)>, DocError> {
    let entries = t.flatten();
    let mut out: Vec<(usize, f64)> = Vec::new();
    let mut seen: Vec<(usize, String, usize)> = Vec::new();
    for (name, item) in entries {
        let id = bike.param_id(&name).map_err(|_| {
            let mut names = bike.param_names();
            names.extend(
                (0..bike.description.slot_count())
                    .filter(|&s| bike.slot_is_angle(s))
                    .map(|s| format!("{}_deg", bike.description.slot_name(s))),
            );
            DocError::UnknownKey {
                location: t.doc().location(Some(item.line())),
                key: item.path(),
                suggestion: closest(&name, names.iter().map(String::as_str)).map(str::to_string),
            }
        })?;
        let sigma = item.as_f64()?;
        if sigma < 0.0 {
            return Err(item.error("an uncertainty (standard deviation) must be >= 0"));
        }
        if let Some((_, first, line)) = seen.iter().find(|(s, _, _)| *s == id.slot()) {
            return Err(item.error(format!(
                "the uncertainty of this parameter is already given as `{first}` on line {line}"
            )));
        }
        seen.push((id.slot(), name.clone(), item.line()));
        out.push((
            id.slot(),
            if id.degrees() {
                sigma.to_radians()
            } else {
                sigma
            },
        ));
    }
    Ok(out)
}

fn parse_benchmark(root: &Table<'_, '_>) -> Result<(Description, Vec<Option<usize>>), BikeError> {
    let mut allowed: Vec<&str> = COMMON_KEYS.to_vec();
    allowed.extend(Benchmark::NAMES);
    allowed.push("lam_deg");
    root.check_keys_with(
        &allowed,
        &[
            ("lambda", "lam"),
            ("lambda_deg", "lam_deg"),
            ("gravity", "g"),
        ],
    )?;
    let mut values = [0.0; Benchmark::COUNT];
    let mut lines = vec![None; Benchmark::COUNT];
    for (i, name) in Benchmark::NAMES.iter().enumerate() {
        let (x, line) = if *name == "lam" {
            root.angle(name)?
        } else {
            let item = root.require(name)?;
            (item.as_f64()?, item.line())
        };
        values[i] = x;
        lines[i] = Some(line);
    }
    Ok((Description::Benchmark(Benchmark::from_array(values)), lines))
}

/// Reads the numbers of one table into consecutive slots.
struct Slots<'v> {
    lines: &'v mut Vec<Option<usize>>,
    next: usize,
}

impl Slots<'_> {
    /// A required number.
    fn num(&mut self, t: &Table<'_, '_>, key: &str, hint: &str) -> Result<f64, DocError> {
        let item = t.get(key).ok_or_else(|| t.missing(key, hint))?;
        let x = item.as_f64()?;
        self.lines[self.next] = Some(item.line());
        self.next += 1;
        Ok(x)
    }

    /// A required angle (`key` or `key_deg`).
    fn angle(&mut self, t: &Table<'_, '_>, key: &str) -> Result<f64, DocError> {
        let (x, line) = t.angle(key)?;
        self.lines[self.next] = Some(line);
        self.next += 1;
        Ok(x)
    }

    fn skip(&mut self, n: usize) {
        self.next += n;
    }
}

const WHEEL_KEYS: [&str; 4] = ["diameter", "mass", "Ixx", "Izz"];
const REAR_KEYS: [&str; 8] = ["mass", "x", "y", "I11", "I22", "Izz", "alpha", "alpha_deg"];
const FRONT_KEYS: [&str; 10] = [
    "mass",
    "u",
    "v",
    "x",
    "y",
    "I11",
    "I22",
    "Izz",
    "alpha",
    "alpha_deg",
];

/// The table of a wheel or body, `key`, with its keys checked against `allowed`; `None` when it is
/// absent, a part of zero mass, with its `slots` skipped.
fn part<'a, 'i>(
    root: &Table<'a, 'i>,
    key: &str,
    allowed: &[&str],
    slots: usize,
    s: &mut Slots<'_>,
) -> Result<Option<Table<'a, 'i>>, DocError> {
    let Some(t) = root.opt_table(key)? else {
        s.skip(slots);
        return Ok(None);
    };
    t.check_keys(allowed)?;
    Ok(Some(t))
}

fn wheel(root: &Table<'_, '_>, key: &str, s: &mut Slots<'_>) -> Result<Wheel, DocError> {
    let Some(t) = part(root, key, &WHEEL_KEYS, 4, s)? else {
        return Ok(Wheel::default());
    };
    Ok(Wheel {
        diameter: s.num(&t, "diameter", "")?,
        mass: s.num(&t, "mass", "")?,
        Ixx: s.num(&t, "Ixx", "")?,
        Izz: s.num(&t, "Izz", "")?,
    })
}

fn rear_body(root: &Table<'_, '_>, key: &str, s: &mut Slots<'_>) -> Result<Body, DocError> {
    let Some(t) = part(root, key, &REAR_KEYS, 7, s)? else {
        return Ok(Body::default());
    };
    Ok(Body {
        mass: s.num(&t, "mass", "")?,
        x: s.num(&t, "x", "")?,
        y: s.num(&t, "y", "")?,
        I11: s.num(&t, "I11", "")?,
        I22: s.num(&t, "I22", "")?,
        Izz: s.num(&t, "Izz", "")?,
        alpha: s.angle(&t, "alpha")?,
    })
}

fn front_body(root: &Table<'_, '_>, key: &str, s: &mut Slots<'_>) -> Result<FrontBody, DocError> {
    let Some(t) = part(root, key, &FRONT_KEYS, 7, s)? else {
        return Ok(FrontBody::default());
    };
    let mass = s.num(&t, "mass", "")?;
    let uv = t.contains("u") || t.contains("v");
    let xy = t.contains("x") || t.contains("y");
    let position = if uv && xy {
        let item = t.get("x").or_else(|| t.get("y"));
        return Err(match item {
            Some(item) => item.error(
                "give the centre of mass as `u`, `v` (steer-axis frame) or as `x`, `y` (ground frame), \
                 not both",
            ),
            None => t.missing("u", ""),
        });
    } else if xy {
        FrontPosition::Ground {
            x: s.num(&t, "x", " (or give `u` and `v` in the steer-axis frame)")?,
            y: s.num(&t, "y", " (or give `u` and `v` in the steer-axis frame)")?,
        }
    } else {
        FrontPosition::SteerAxis {
            u: s.num(&t, "u", " (or give `x` and `y` in the ground frame)")?,
            v: s.num(&t, "v", " (or give `x` and `y` in the ground frame)")?,
        }
    };
    Ok(FrontBody {
        mass,
        position,
        I11: s.num(&t, "I11", "")?,
        I22: s.num(&t, "I22", "")?,
        Izz: s.num(&t, "Izz", "")?,
        alpha: s.angle(&t, "alpha")?,
    })
}

fn parse_jbike6(root: &Table<'_, '_>) -> Result<(Description, Vec<Option<usize>>), BikeError> {
    let mut allowed: Vec<&str> = COMMON_KEYS.to_vec();
    allowed.extend([
        "wheelbase",
        "head_angle",
        "head_angle_deg",
        "trail",
        "g",
        "rear_wheel",
        "front_wheel",
        "rider",
        "frame",
        "rack",
        "fork",
        "basket",
    ]);
    // The names of JBike6's own input file (and of `reference/schwinn_crown_jbike6.toml`).
    root.check_keys_with(
        &allowed,
        &[
            ("gravity", "g"),
            ("rear_frame", "frame"),
            ("rear_rack", "rack"),
            ("front_basket", "basket"),
            ("headangle", "head_angle"),
        ],
    )?;
    let mut lines = vec![None; JB_SLOTS];
    let mut s = Slots {
        lines: &mut lines,
        next: 0,
    };
    let j = Jbike6 {
        wheelbase: s.num(root, "wheelbase", "")?,
        head_angle: s.angle(root, "head_angle")?,
        trail: s.num(root, "trail", "")?,
        g: s.num(root, "g", "")?,
        rear_wheel: wheel(root, "rear_wheel", &mut s)?,
        front_wheel: wheel(root, "front_wheel", &mut s)?,
        rider: rear_body(root, "rider", &mut s)?,
        frame: rear_body(root, "frame", &mut s)?,
        rack: rear_body(root, "rack", &mut s)?,
        fork: front_body(root, "fork", &mut s)?,
        basket: front_body(root, "basket", &mut s)?,
    };
    debug_assert_eq!(s.next, JB_SLOTS);
    Ok((Description::Jbike6(j), lines))
}

/// A TOML basic string with escapes.
fn toml_string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// A number in its shortest round-trip form, valid TOML (`nan`, `inf`, `-inf` for the non-finite).
pub(crate) fn toml_f64(x: f64) -> String {
    if x.is_nan() {
        "nan".to_string()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.to_string()
    } else {
        format!("{x:?}")
    }
}

fn write_benchmark(s: &mut String, b: &Benchmark) {
    let _ = writeln!(
        s,
        "\n# Benchmark parameters (Meijaard, Papadopoulos, Ruina & Schwab 2007, Table 1).\n\
         # Origin at the rear contact point, x forward, y right, z down. SI units; lam in radians."
    );
    for (p, x) in Benchmark::PARAMS.iter().zip(b.to_array()) {
        let mut comment = format!("{}, {}", p.unit, p.meaning);
        if p.symbol == "lam" {
            let _ = write!(comment, " ({})", degrees(x));
        }
        entry(s, p.symbol, x, &comment);
    }
}

fn write_jbike6(s: &mut String, j: &Jbike6) {
    let _ = writeln!(
        s,
        "\n# JBike6 description. Origin at the rear contact point, x forward, y up. SI units; angles in radians."
    );
    entry(s, "wheelbase", j.wheelbase, "m");
    entry(
        s,
        "head_angle",
        j.head_angle,
        &format!(
            "rad ({}), from the ground to the steer axis",
            degrees(j.head_angle)
        ),
    );
    entry(s, "trail", j.trail, "m");
    entry(s, "g", j.g, "m/s^2");
    for (name, w) in [
        ("rear_wheel", &j.rear_wheel),
        ("front_wheel", &j.front_wheel),
    ] {
        let _ = writeln!(s, "\n[{name}]");
        entry(s, "diameter", w.diameter, "m");
        entry(s, "mass", w.mass, "kg");
        entry(s, "Ixx", w.Ixx, "kg m^2, diametral");
        entry(s, "Izz", w.Izz, "kg m^2, polar");
    }
    let inertia = |s: &mut String, i11: f64, i22: f64, izz: f64, alpha: f64| {
        entry(s, "I11", i11, "kg m^2, in-plane principal moment");
        entry(s, "I22", i22, "kg m^2, in-plane principal moment");
        entry(s, "Izz", izz, "kg m^2, out of the plane");
        entry(
            s,
            "alpha",
            alpha,
            &format!(
                "rad ({}), axis 1 from the x axis, counter-clockwise",
                degrees(alpha)
            ),
        );
    };
    for (name, b) in [("rider", &j.rider), ("frame", &j.frame), ("rack", &j.rack)] {
        let _ = writeln!(s, "\n[{name}]");
        entry(s, "mass", b.mass, "kg");
        entry(s, "x", b.x, "m");
        entry(s, "y", b.y, "m");
        inertia(s, b.I11, b.I22, b.Izz, b.alpha);
    }
    for (name, b) in [("fork", &j.fork), ("basket", &j.basket)] {
        let _ = writeln!(s, "\n[{name}]");
        entry(s, "mass", b.mass, "kg");
        match b.position {
            FrontPosition::SteerAxis { u, v } => {
                entry(s, "u", u, "m, steer-axis frame, perpendicular to the axis");
                entry(s, "v", v, "m, steer-axis frame, up along the axis");
            }
            FrontPosition::Ground { x, y } => {
                entry(s, "x", x, "m");
                entry(s, "y", y, "m");
            }
        }
        inertia(s, b.I11, b.I22, b.Izz, b.alpha);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_written_as_valid_toml() {
        assert_eq!(toml_f64(0.1), "0.1");
        assert_eq!(toml_f64(3.0), "3.0");
        assert_eq!(toml_f64(1e-7), "1e-7");
        assert_eq!(toml_f64(-0.0), "-0.0");
        assert_eq!(toml_f64(f64::NAN), "nan");
        assert_eq!(toml_f64(f64::NEG_INFINITY), "-inf");
        for x in [1e-7, 1.5e300, -2.5e-300, 123456789.123, 5e-324, f64::MAX] {
            let t = format!("x = {}", toml_f64(x));
            let v: toml::Table = t.parse().unwrap();
            assert_eq!(v["x"].as_float().unwrap().to_bits(), x.to_bits(), "{t}");
        }
    }

    #[test]
    fn strings_are_escaped() {
        let s = toml_string("a \"quoted\"\\ name\nnext");
        let v: toml::Table = format!("x = {s}").parse().unwrap();
        assert_eq!(v["x"].as_str(), Some("a \"quoted\"\\ name\nnext"));
    }
}
