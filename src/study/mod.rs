//! Study files: a design space around a base bike, the analysis of each design and the outputs
//! (`DESIGN.md` §4).
//!
//! A study file is TOML. Every key (`*` marks the required ones):
//!
//! | key | meaning |
//! | --- | --- |
//! | `name`* | the study's name, a folder name: results go to `results/<name>/` unless `--out` |
//! | `description` | free text, copied to the manifest |
//! | `bike`* | the base bike file, relative to the study file |
//! | `[set]` | fixed overrides for every design, `param = value`; dotted names (`rider.mass = 80`) work |
//! | `[[axis]]` | one axis of the design space; designs are the cartesian product, last axis fastest |
//! | `axis.param` | the parameter varied, in the base bike's own names, `_deg` for angles in degrees |
//! | `axis.params` | several parameters varied together, e.g. `["IRyy", "IFyy"]` |
//! | `axis.values` | the values: numbers, or for `params` arrays of one number per parameter |
//! | `axis.linspace` | `{ from, to, count }`: `from + i (to − from)/(count − 1)`, count ≥ 2 |
//! | `axis.logspace` | `{ from, to, count }`: `from (to/from)^(i/(count − 1))`, same sign, nonzero |
//! | `axis.range` | `{ from, to, step }`: `from + i step` up to `to` (reached despite rounding) |
//! | `[analysis] speeds` | `{ from, to }`: the speed range of everything computed (m/s); default 0 to 10 |
//! | `[analysis] margins` | `true`: also max_stability and the bounded-growth speeds; default `false` |
//! | `[analysis] double_roots` | `true`: also the lowest double-root speed; default `false` |
//! | `[analysis] eigenvalues` | `{ count, from, to }`: the eigenvalue table at `count` speeds per design (0: none; `from`, `to` default to the speed range) |
//! | `[analysis] margin_scan` | speeds scanned by the margins (default 200) |
//! | `[analysis] bounded_radius` | the rideability radius of the bounded-growth speeds (1/s, default 4) |
//! | `[output] formats` | any of `"arrow"`, `"csv"`, `"parquet"`; default `["arrow", "csv"]` |
//! | `[run] chunk` | designs per chunk, the unit of resuming (default 65536; 2^18 / (4 count) with eigenvalues) |
//! | `[[plot]]` | pictures of the finished run, see [`crate::plot::study`] (checked here too) |
//!
//! With `params`, `linspace`, `logspace` and `range` take a number (the same for every parameter) or
//! an array of one number per parameter for `from`, `to` and `step`; the parameters must then have
//! the same number of values. Axis values are computed from their index, never accumulated, and the
//! last value of `linspace` and `logspace` is exactly `to`.
//!
//! [`Study::load`] reads and checks the file and its bike. Every problem is an error with the file, the
//! line, the key, the value as written and the rule broken, with the closest valid name for a
//! misspelling: unknown keys and parameters, empty ranges, zero steps, a parameter set or varied twice,
//! more designs than [`Limits::max_designs`]. Designs are numbered densely, row-major (last axis
//! fastest); [`Study::cursor`] decodes an index and [`Study::step`] moves to the next design, setting
//! only the parameters that change, so the grid is never held in memory. For a JBike6 base bike the
//! parameters change the JBike6 description, which is converted for each design, so front bodies given
//! in (u, v) move with the steer axis.

mod grid;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

pub use grid::{Grid, range_count};

pub use crate::analysis::AnalysisSpec;
use crate::bike::{Bike, BikeError, Description, ParamId};
use crate::doc::{DocError, Document, Item, Location, Table, closest};
use crate::output::Format;
use crate::stability::MarginOptions;

/// The default limit on the number of designs of a study (`--max-designs`).
pub const DEFAULT_MAX_DESIGNS: u64 = 1_000_000_000;

/// The default number of designs per chunk without an eigenvalue table: 65536 rows are about 9 MB of
/// table, a few seconds of work with margins, and 15 259 chunk files for 10⁹ designs.
pub const DEFAULT_CHUNK: u64 = 65_536;

/// The largest chunk a study may ask for: two chunks are in memory at once, about 300 bytes a design.
pub const MAX_CHUNK: u64 = 1_000_000;

/// The most chunks a study may have (one line of the progress log each).
pub const MAX_CHUNKS: u64 = 10_000_000;

/// The largest number of eigenvalue speeds per design.
pub const MAX_EIGEN_SPEEDS: i64 = 100_000;

/// The top-level keys of a study file.
const TOP_KEYS: [&str; 9] = [
    "name",
    "description",
    "bike",
    "set",
    "axis",
    "analysis",
    "output",
    "run",
    "plot",
];

/// An error in a study file or its bike file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    /// A problem in the study file: unreadable, bad TOML, unknown or missing key, bad value, unknown
    /// parameter, empty range, duplicate axis…
    #[error(transparent)]
    Doc(#[from] DocError),
    /// The bike file named by the study could not be loaded.
    #[error("{location}: bike `{bike}`: {source}")]
    Bike {
        /// The `bike` key of the study file.
        location: Location,
        /// The bike file's path as resolved.
        bike: String,
        /// What is wrong with it.
        source: Box<BikeError>,
    },
    /// More designs than the limit.
    #[error(
        "{location}: the study has {designs} designs, above the limit of {limit}; raise it with --max-designs"
    )]
    TooManyDesigns {
        /// The study file (and the first axis).
        location: Location,
        /// The count, as the product of the axis lengths (may exceed u64).
        designs: String,
        /// The limit.
        limit: u64,
    },
}

/// A parameter varied by an axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Its name as written in the study (also its column name), e.g. `head_angle_deg`, `rider.mass`.
    pub name: String,
    /// The resolved handle on the base bike.
    pub id: ParamId,
    /// Its unit in the tables (the file's units: `deg` for a `_deg` name).
    pub unit: &'static str,
}

/// One axis of the design space: one or more parameters varied together.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The parameters, in the order of the file.
    pub params: Vec<Param>,
    /// Their values.
    pub grid: Grid,
    /// The line of the axis in the study file.
    pub line: usize,
}

impl Axis {
    /// The number of values.
    pub fn len(&self) -> u64 {
        self.grid.len()
    }

    /// Whether the axis has no values (never, for a loaded study).
    pub fn is_empty(&self) -> bool {
        self.grid.is_empty()
    }
}

/// Limits applied while loading a study.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// The most designs a study may have.
    pub max_designs: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_designs: DEFAULT_MAX_DESIGNS,
        }
    }
}

/// A loaded and checked study.
#[derive(Debug, Clone)]
pub struct Study {
    /// The study's name (`name`): a plain folder name.
    pub name: String,
    /// Free text (`description`), if any.
    pub description: Option<String>,
    /// The study file, as given.
    pub path: PathBuf,
    /// The study file's text.
    pub text: String,
    /// The bike file, resolved relative to the study file.
    pub bike_path: PathBuf,
    /// The bike file's text.
    pub bike_text: String,
    /// The base bike with the `[set]` overrides applied.
    pub base: Bike,
    /// The `[set]` overrides, by parameter name, in file order.
    pub set: Vec<(String, f64)>,
    /// The axes, slowest first.
    pub axes: Vec<Axis>,
    /// The analysis of each design.
    pub analysis: AnalysisSpec,
    /// The table formats to write.
    pub formats: Vec<Format>,
    /// Designs per chunk (`[run] chunk`).
    pub chunk: u64,
    /// The number of `[[plot]]` tables (checked by [`crate::plot::study::parse_plots`]).
    pub plots: usize,
    designs: u64,
}

/// The position of a design in the grid: one digit per axis.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Cursor {
    /// The design index.
    pub index: u64,
    digits: Vec<u64>,
}

impl Cursor {
    /// The step of each axis.
    pub fn digits(&self) -> &[u64] {
        &self.digits
    }
}

impl Study {
    /// Read and check a study file and its bike file.
    ///
    /// # Errors
    ///
    /// Every problem of the study file (see the module documentation) or of its bike file.
    pub fn load(path: impl AsRef<Path>, limits: Limits) -> Result<Study, StudyError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| DocError::Io {
            location: Location::new(path.display().to_string(), None),
            message: e.to_string(),
        })?;
        Study::from_toml_str(&text, path, limits)
    }

    /// Check the text of a study file; `path` is used in messages and to resolve the bike file, which
    /// is read from disk.
    ///
    /// # Errors
    ///
    /// As [`Study::load`].
    pub fn from_toml_str(text: &str, path: &Path, limits: Limits) -> Result<Study, StudyError> {
        let doc = Document::parse(path, text)?;
        if doc.is_empty() {
            return Err(doc
                .empty_error("a study file needs `name`, `bike` and `[[axis]]` tables")
                .into());
        }
        let root = doc.root();
        root.check_keys_with(&TOP_KEYS, &[("axes", "axis"), ("sweep", "axis")])?;
        let name_item = root.require("name")?;
        let name = name_item.as_str()?.to_string();
        check_name(&name_item, &name)?;
        let description = root.opt_str("description")?.map(str::to_string);
        let bike_item = root.require("bike")?;
        let bike_rel = bike_item.as_str()?;
        let bike_path = path
            .parent()
            .unwrap_or_else(|| Path::new(""))
            .join(bike_rel);
        let bike_location = doc.location(Some(bike_item.line()));
        let bike_err = |source: BikeError| StudyError::Bike {
            location: bike_location.clone(),
            bike: bike_path.display().to_string(),
            source: Box::new(source),
        };
        let bike_text = std::fs::read_to_string(&bike_path).map_err(|e| {
            bike_item.error(format!(
                "cannot read the bike file {}: {e}",
                bike_path.display()
            ))
        })?;
        let mut base = Bike::parse(&bike_text, &bike_path).map_err(bike_err)?;

        // Parameters already used, by slot: (name, where).
        let mut used: Vec<(usize, String, String)> = Vec::new();
        let set = parse_set(&root, &mut base, &mut used)?;
        let axes = parse_axes(&root, &base, &mut used)?;
        let analysis = parse_analysis(&root)?;
        let formats = parse_output(&root)?;
        let chunk = parse_run(&root, &analysis)?;
        // The `[[plot]]` tables are the plot module's; check them here so that `check` reports them.
        let results: Vec<&str> = crate::analysis::ResultColumn::of(&analysis)
            .into_iter()
            .map(|c| c.name)
            .collect();
        let plots = crate::plot::study::parse_plots(
            &root,
            &crate::plot::study::plot_params(&axes),
            &results,
        )?
        .len();

        let mut designs: Option<u64> = Some(1);
        for a in &axes {
            designs = designs.and_then(|d| d.checked_mul(a.len()));
        }
        let location = doc.location(axes.first().map(|a| a.line));
        let factors = || {
            axes.iter()
                .map(|a| a.len().to_string())
                .collect::<Vec<_>>()
                .join(" × ")
        };
        match designs {
            Some(d) if d <= limits.max_designs => {}
            Some(d) => {
                let designs = if axes.len() > 1 {
                    format!("{} = {d}", factors())
                } else {
                    d.to_string()
                };
                return Err(StudyError::TooManyDesigns {
                    location,
                    designs,
                    limit: limits.max_designs,
                });
            }
            None => {
                return Err(StudyError::TooManyDesigns {
                    location,
                    designs: format!("{} > 2^64", factors()),
                    limit: limits.max_designs,
                });
            }
        }
        if let Some(d) = designs
            && d.div_ceil(chunk) > MAX_CHUNKS
        {
            let location = doc.location(root.get("run").map(|i| i.line()));
            return Err(DocError::Invalid {
                location,
                key: "run.chunk".to_string(),
                value: chunk.to_string(),
                rule: format!(
                    "{d} designs make {} chunks, more than {MAX_CHUNKS}: raise `chunk` in [run]",
                    d.div_ceil(chunk)
                ),
            }
            .into());
        }
        Ok(Study {
            name,
            description,
            path: path.to_path_buf(),
            text: text.to_string(),
            bike_path,
            bike_text,
            base,
            set,
            axes,
            analysis,
            formats,
            chunk,
            plots,
            designs: designs.unwrap_or(0),
        })
    }

    /// The number of designs: the product of the axis lengths (1 without axes).
    pub fn designs(&self) -> u64 {
        self.designs
    }

    /// The number of chunks.
    pub fn chunks(&self) -> u64 {
        self.designs.div_ceil(self.chunk)
    }

    /// The designs of chunk `c`: a range of indices.
    pub fn chunk_range(&self, c: u64) -> std::ops::Range<u64> {
        let start = c * self.chunk;
        start..(start + self.chunk).min(self.designs)
    }

    /// The varied parameters, in column order (axes in order, then each axis's parameters).
    pub fn params(&self) -> impl Iterator<Item = &Param> {
        self.axes.iter().flat_map(|a| a.params.iter())
    }

    /// The number of varied parameters.
    pub fn param_count(&self) -> usize {
        self.axes.iter().map(|a| a.params.len()).sum()
    }

    /// The cursor of design `index` (`index < designs`), decoded row-major, last axis fastest.
    pub fn cursor(&self, index: u64) -> Cursor {
        let mut digits = vec![0; self.axes.len()];
        let mut rest = index;
        for (d, a) in digits.iter_mut().zip(&self.axes).rev() {
            *d = rest % a.len();
            rest /= a.len();
        }
        Cursor { index, digits }
    }

    /// Set every varied parameter of `bike` (a clone of [`Study::base`]) to its value at `cursor`.
    pub fn apply(&self, cursor: &Cursor, bike: &mut Bike) {
        for (a, &d) in self.axes.iter().zip(&cursor.digits) {
            for (j, p) in a.params.iter().enumerate() {
                bike.set(p.id, a.grid.value(j, d));
            }
        }
    }

    /// Move `cursor` to the next design and set the parameters that change on `bike` (which must be
    /// at `cursor`, by [`Study::apply`] or earlier steps).
    #[inline]
    pub fn step(&self, cursor: &mut Cursor, bike: &mut Bike) {
        cursor.index += 1;
        for k in (0..self.axes.len()).rev() {
            let a = &self.axes[k];
            let d = &mut cursor.digits[k];
            *d += 1;
            let wrapped = *d == a.len();
            if wrapped {
                *d = 0;
            }
            for (j, p) in a.params.iter().enumerate() {
                bike.set(p.id, a.grid.value(j, *d));
            }
            if !wrapped {
                break;
            }
        }
    }

    /// Append the values of the varied parameters at `cursor` to `out`, in column order (the file's
    /// units: degrees for `_deg` names).
    #[inline]
    pub fn values_into(&self, cursor: &Cursor, out: &mut Vec<f64>) {
        for (a, &d) in self.axes.iter().zip(&cursor.digits) {
            for j in 0..a.params.len() {
                out.push(a.grid.value(j, d));
            }
        }
    }

    /// The bike of design `index` (a clone of the base bike with the varied parameters set).
    pub fn design(&self, index: u64) -> Bike {
        let mut bike = self.base.clone();
        self.apply(&self.cursor(index), &mut bike);
        bike
    }

    /// The varied parameters' values of design `index`, in column order.
    pub fn values(&self, index: u64) -> Vec<f64> {
        let mut v = Vec::with_capacity(self.param_count());
        self.values_into(&self.cursor(index), &mut v);
        v
    }
}

/// A study name becomes a folder name: letters, digits, `-`, `_`, `.`, not starting with `.`.
fn check_name(item: &Item<'_, '_>, name: &str) -> Result<(), DocError> {
    let ok = !name.is_empty()
        && name.len() <= 100
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if ok {
        Ok(())
    } else {
        Err(item.error(
            "a study name is a folder name: 1 to 100 letters, digits, `-`, `_` or `.`, not starting with `.`",
        ))
    }
}

/// The unit of a parameter in the file's units.
fn param_unit(bike: &Bike, id: ParamId) -> &'static str {
    if id.degrees() {
        return "deg";
    }
    match &bike.description {
        Description::Benchmark(_) => crate::bike::Benchmark::UNITS
            .get(id.slot())
            .copied()
            .unwrap_or(""),
        Description::Jbike6(_) => {
            let names = bike.param_names();
            let name = names.get(id.slot()).map(String::as_str).unwrap_or("");
            let last = name.rsplit('.').next().unwrap_or(name);
            match last {
                "g" => "m/s^2",
                "mass" => "kg",
                "head_angle" | "alpha" => "rad",
                "Ixx" | "Izz" | "I11" | "I22" => "kg m^2",
                _ => "m",
            }
        }
    }
}

/// Resolve a parameter name on the base bike; an unknown name is an error at `item`.
fn resolve(bike: &Bike, name: &str, item: &Item<'_, '_>) -> Result<ParamId, DocError> {
    bike.param_id(name).map_err(|e| match e {
        BikeError::UnknownParam {
            format, suggestion, ..
        } => {
            let mut rule = format!("unknown parameter of a {format} bike");
            if let Some(s) = suggestion {
                let _ = write!(rule, "; did you mean `{s}`?");
            } else {
                let _ = write!(
                    rule,
                    " (the names are those of its bike file: {}, with `_deg` for angles in degrees)",
                    bike.param_names().join(", ")
                );
            }
            item.error(rule)
        }
        other => item.error(other.to_string()),
    })
}

/// Check that a parameter is not used twice (by slot), and record it.
fn claim(
    used: &mut Vec<(usize, String, String)>,
    id: ParamId,
    name: &str,
    place: String,
    item: &Item<'_, '_>,
) -> Result<(), DocError> {
    if let Some((_, other, at)) = used.iter().find(|(s, _, _)| *s == id.slot()) {
        let same = if other == name {
            format!("`{name}`")
        } else {
            format!("`{name}` (the same parameter as `{other}`)")
        };
        return Err(item.error(format!(
            "duplicate: {same} is already {at}; a parameter may be set or varied only once"
        )));
    }
    used.push((id.slot(), name.to_string(), place));
    Ok(())
}

/// The `[set]` overrides, flattened (`rider.mass = 80` is the table `rider` with `mass`), applied to
/// `base`.
fn parse_set(
    root: &Table<'_, '_>,
    base: &mut Bike,
    used: &mut Vec<(usize, String, String)>,
) -> Result<Vec<(String, f64)>, DocError> {
    let Some(t) = root.opt_table("set")? else {
        return Ok(Vec::new());
    };
    let mut entries = Vec::new();
    flatten(&t, "", &mut entries)?;
    let mut out = Vec::new();
    for (name, item) in entries {
        let id = resolve(base, &name, &item)?;
        let x = item.as_f64()?;
        claim(
            used,
            id,
            &name,
            format!("set in [set] (line {})", item.line()),
            &item,
        )?;
        base.set(id, x);
        out.push((name, x));
    }
    Ok(out)
}

fn flatten<'a, 'i>(
    t: &Table<'a, 'i>,
    prefix: &str,
    out: &mut Vec<(String, Item<'a, 'i>)>,
) -> Result<(), DocError> {
    for (k, _) in t.keys() {
        let Some(item) = t.get(k) else { continue };
        let name = if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        };
        if let Ok(sub) = item.as_table()
            && matches!(item.value(), toml::de::DeValue::Table(_))
        {
            flatten(&sub, &name, out)?;
        } else {
            out.push((name, item));
        }
    }
    Ok(())
}

const AXIS_KEYS: [&str; 6] = ["param", "params", "values", "linspace", "logspace", "range"];

fn parse_axes(
    root: &Table<'_, '_>,
    base: &Bike,
    used: &mut Vec<(usize, String, String)>,
) -> Result<Vec<Axis>, DocError> {
    let Some(item) = root.get("axis") else {
        return Ok(Vec::new());
    };
    if matches!(item.value(), toml::de::DeValue::Table(_)) {
        return Err(item.error("write each axis as an `[[axis]]` table (two brackets)"));
    }
    let tables = item.as_table_array()?;
    let mut axes = Vec::with_capacity(tables.len());
    for (n, t) in tables.iter().enumerate() {
        t.check_keys(&AXIS_KEYS)?;
        let line = t.line().unwrap_or(1);
        // The parameters.
        let (names, names_item): (Vec<String>, Item<'_, '_>) =
            match (t.get("param"), t.get("params")) {
                (Some(_), Some(p)) => {
                    return Err(p.error("give `param` (one) or `params` (several), not both"));
                }
                (Some(p), None) => (vec![p.as_str()?.to_string()], p),
                (None, Some(p)) => {
                    let v = p.as_str_array()?;
                    if v.is_empty() {
                        return Err(p.error("must name at least one parameter"));
                    }
                    (v.into_iter().map(str::to_string).collect(), p)
                }
                (None, None) => {
                    return Err(t.missing("param", " (or `params` for several varied together)"));
                }
            };
        let mut params = Vec::with_capacity(names.len());
        for name in &names {
            let id = resolve(base, name, &names_item)?;
            claim(
                used,
                id,
                name,
                format!("varied by axis[{n}] (line {line})"),
                &names_item,
            )?;
            params.push(Param {
                name: name.clone(),
                id,
                unit: param_unit(base, id),
            });
        }
        let grid = parse_grid(t, names.len(), t.get("params").is_some())?;
        axes.push(Axis { params, grid, line });
    }
    Ok(axes)
}

/// The grid of an axis of `k` parameters (`multi`: given as `params`).
fn parse_grid(t: &Table<'_, '_>, k: usize, multi: bool) -> Result<Grid, DocError> {
    let kinds: Vec<&str> = ["values", "linspace", "logspace", "range"]
        .into_iter()
        .filter(|key| t.contains(key))
        .collect();
    if kinds.len() > 1 {
        let second = t.get(kinds[1]).ok_or_else(|| t.missing(kinds[1], ""))?;
        return Err(second.error(format!(
            "give one of `values`, `linspace`, `logspace` or `range`, not both `{}` and `{}`",
            kinds[0], kinds[1]
        )));
    }
    let Some(&kind) = kinds.first() else {
        return Err(t.missing(
            "values",
            " (or `linspace`, `logspace` or `range`: the values of the axis)",
        ));
    };
    let item = t.require(kind)?;
    match kind {
        "values" => {
            let values = if multi {
                let rows = item.as_f64_rows().map_err(|_| {
                    item.error(format!(
                        "must be an array of arrays of {k} numbers, one array per step, e.g. [[{}], …]",
                        vec!["x"; k].join(", ")
                    ))
                })?;
                let mut flat = Vec::with_capacity(rows.len() * k);
                for (i, r) in rows.iter().enumerate() {
                    if r.len() != k {
                        return Err(item.error(format!(
                            "element {i} has {} numbers; each must have {k}, one per parameter of `params`",
                            r.len()
                        )));
                    }
                    flat.extend_from_slice(r);
                }
                flat
            } else {
                item.as_f64_array()?
            };
            if values.is_empty() {
                return Err(item.error("empty: give at least one value"));
            }
            Ok(Grid::Values { k, values })
        }
        "linspace" | "logspace" => {
            let s = item.as_table()?;
            s.check_keys(&["from", "to", "count"])?;
            let from = numbers(&s, "from", k)?;
            let to = numbers(&s, "to", k)?;
            let count_item = s.require("count")?;
            let count = count_item.as_i64()?;
            if count < 2 {
                return Err(count_item.error(
                    "must be at least 2 (for a single value, use `values = [x]` or [set])",
                ));
            }
            if from.iter().zip(&to).all(|(a, b)| a == b) {
                return Err(item.error(format!(
                    "empty range: `from` and `to` are equal, so all {count} values would be the same"
                )));
            }
            if kind == "logspace" {
                for (j, (a, b)) in from.iter().zip(&to).enumerate() {
                    if *a == 0.0 || *b == 0.0 || (*a < 0.0) != (*b < 0.0) {
                        let which = if k > 1 {
                            format!(" (parameter {j})")
                        } else {
                            String::new()
                        };
                        return Err(item.error(format!(
                            "a logspace needs nonzero `from` and `to` of the same sign{which}: they are \
                             the first and last values (not exponents)"
                        )));
                    }
                }
                Ok(Grid::Logspace {
                    from,
                    to,
                    n: count as u64,
                })
            } else {
                Ok(Grid::Linspace {
                    from,
                    to,
                    n: count as u64,
                })
            }
        }
        _ => {
            let s = item.as_table()?;
            s.check_keys(&["from", "to", "step"])?;
            let from = numbers(&s, "from", k)?;
            let to = numbers(&s, "to", k)?;
            let step = numbers(&s, "step", k)?;
            let step_item = s.require("step")?;
            let mut n: Option<f64> = None;
            let mut last = Vec::with_capacity(k);
            for j in 0..k {
                let which = if k > 1 {
                    format!(" (parameter {j})")
                } else {
                    String::new()
                };
                if step[j] == 0.0 {
                    return Err(step_item.error(format!("the step must not be 0{which}")));
                }
                let Some((nj, hits)) = range_count(from[j], to[j], step[j]) else {
                    let rule = if from[j] == to[j] {
                        format!(
                            "empty range: `from` = `to`{which}; use `values = [x]` for one value"
                        )
                    } else {
                        format!(
                            "empty range: the step {} goes away from `to`{which}; its sign must be that of `to` - `from`",
                            step[j]
                        )
                    };
                    return Err(item.error(rule));
                };
                if let Some(n0) = n
                    && n0 != nj
                {
                    return Err(item.error(format!(
                        "the parameters of the axis must have the same number of values: parameter 0 \
                         has {n0}, parameter {j} has {nj}"
                    )));
                }
                n = Some(nj);
                last.push(if hits {
                    to[j]
                } else {
                    from[j] + (nj - 1.0) * step[j]
                });
            }
            let n = n.unwrap_or(1.0);
            if n > 1e18 {
                return Err(item.error(format!("the range has {n} values, too many")));
            }
            Ok(Grid::Range {
                from,
                step,
                last,
                n: n as u64,
            })
        }
    }
}

/// `key` of `t` as `k` numbers: one number (the same for every parameter) or an array of `k`.
fn numbers(t: &Table<'_, '_>, key: &str, k: usize) -> Result<Vec<f64>, DocError> {
    let item = t.require(key)?;
    if let toml::de::DeValue::Array(_) = item.value() {
        let v = item.as_f64_array()?;
        if v.len() != k {
            return Err(item.error(format!(
                "must have {k} numbers, one per parameter of the axis (or be one number for all)"
            )));
        }
        Ok(v)
    } else {
        Ok(vec![item.as_f64()?; k])
    }
}

const ANALYSIS_KEYS: [&str; 6] = [
    "speeds",
    "margins",
    "double_roots",
    "eigenvalues",
    "margin_scan",
    "bounded_radius",
];

fn parse_analysis(root: &Table<'_, '_>) -> Result<AnalysisSpec, DocError> {
    let mut spec = AnalysisSpec {
        speed_from: 0.0,
        speed_to: 10.0,
        margins: false,
        double_roots: false,
        eigen_speeds: Vec::new(),
        margin_options: MarginOptions::default(),
    };
    let Some(t) = root.opt_table("analysis")? else {
        return Ok(spec);
    };
    t.check_keys(&ANALYSIS_KEYS)?;
    if let Some(item) = t.get("speeds") {
        let s = item.as_table()?;
        s.check_keys(&["from", "to"])?;
        spec.speed_from = s.f64("from")?;
        spec.speed_to = s.f64("to")?;
        if spec.speed_from >= spec.speed_to {
            return Err(item.error("`from` must be below `to` (m/s)"));
        }
    }
    if let Some(item) = t.get("margins") {
        spec.margins = item.as_bool()?;
    }
    if let Some(item) = t.get("double_roots") {
        spec.double_roots = item.as_bool()?;
    }
    if let Some(item) = t.get("margin_scan") {
        let n = item.as_i64()?;
        if !(2..=100_000).contains(&n) {
            return Err(item.error("must be between 2 and 100000 (speeds scanned per design)"));
        }
        spec.margin_options.scan = n as usize;
    }
    if let Some(item) = t.get("bounded_radius") {
        let r = item.as_f64()?;
        if r <= 0.0 {
            return Err(item.error("must be > 0 (1/s)"));
        }
        spec.margin_options.bounded_radius = r;
    }
    if let Some(item) = t.get("eigenvalues") {
        let e = item.as_table()?;
        e.check_keys(&["count", "from", "to"])?;
        let count_item = e.require("count")?;
        let count = count_item.as_i64()?;
        if !(0..=MAX_EIGEN_SPEEDS).contains(&count) {
            return Err(count_item.error(format!(
                "must be between 0 (no table) and {MAX_EIGEN_SPEEDS} (speeds per design)"
            )));
        }
        let from = e.opt_f64("from")?.unwrap_or(spec.speed_from);
        let to = e.opt_f64("to")?.unwrap_or(spec.speed_to);
        if count >= 2 && from >= to {
            return Err(item.error("`from` must be below `to` (m/s)"));
        }
        let n = count as usize;
        spec.eigen_speeds = crate::grid::linspace(from, to, n);
    }
    Ok(spec)
}

fn parse_output(root: &Table<'_, '_>) -> Result<Vec<Format>, DocError> {
    let default = vec![Format::Arrow, Format::Csv];
    let Some(t) = root.opt_table("output")? else {
        return Ok(default);
    };
    t.check_keys(&["formats"])?;
    let Some(item) = t.get("formats") else {
        return Ok(default);
    };
    let names = item.as_str_array()?;
    if names.is_empty() {
        return Err(item.error("name at least one format: \"arrow\", \"csv\" or \"parquet\""));
    }
    let mut out = Vec::new();
    for n in names {
        let f = Format::from_name(n).ok_or_else(|| {
            let all = Format::ALL.map(|f| f.name());
            let hint = closest(n, all)
                .map(|s| format!("; did you mean \"{s}\"?"))
                .unwrap_or_default();
            item.error(format!(
                "unknown format \"{n}\" (expected \"arrow\", \"csv\" or \"parquet\"){hint}"
            ))
        })?;
        if out.contains(&f) {
            return Err(item.error(format!("the format \"{n}\" is named twice")));
        }
        out.push(f);
    }
    Ok(out)
}

fn parse_run(root: &Table<'_, '_>, analysis: &AnalysisSpec) -> Result<u64, DocError> {
    let default = if analysis.eigen_speeds.is_empty() {
        DEFAULT_CHUNK
    } else {
        // About 2^18 eigenvalue rows per chunk.
        (262_144 / (4 * analysis.eigen_speeds.len() as u64)).max(16)
    };
    let Some(t) = root.opt_table("run")? else {
        return Ok(default);
    };
    t.check_keys(&["chunk"])?;
    let Some(item) = t.get("chunk") else {
        return Ok(default);
    };
    let n = item.as_i64()?;
    if n < 1 || n as u64 > MAX_CHUNK {
        return Err(item.error(format!(
            "must be between 1 and {MAX_CHUNK} (designs per chunk)"
        )));
    }
    Ok(n as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn study(body: &str) -> Result<Study, StudyError> {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/unit.toml");
        let text = format!("name = \"unit\"\nbike = \"../bikes/benchmark.toml\"\n{body}");
        Study::from_toml_str(&text, &path, Limits::default())
    }

    const AXES: &str = "[[axis]]\nparam = \"c\"\nlinspace = { from = 0.0, to = 0.1, count = 3 }\n\
        [[axis]]\nparams = [\"IRyy\", \"IFyy\"]\nvalues = [[0.12, 0.28], [0.0, 0.0]]\n\
        [[axis]]\nparam = \"lam_deg\"\nrange = { from = 10.0, to = 20.0, step = 2.5 }\n";

    #[test]
    fn the_design_count_is_the_product_of_the_axis_lengths() {
        let s = study(AXES).unwrap();
        assert_eq!(s.designs(), 3 * 2 * 5);
        assert_eq!(s.param_count(), 4);
        let names: Vec<&str> = s.params().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["c", "IRyy", "IFyy", "lam_deg"]);
        assert_eq!(s.values(0), [0.0, 0.12, 0.28, 10.0]);
        assert_eq!(s.values(29), [0.1, 0.0, 0.0, 20.0]);
        // Last axis fastest.
        assert_eq!(s.values(1), [0.0, 0.12, 0.28, 12.5]);
        assert_eq!(s.values(5), [0.0, 0.0, 0.0, 10.0]);
        assert_eq!(study("").unwrap().designs(), 1);
    }

    #[test]
    fn stepping_gives_the_designs_that_decoding_gives() {
        let s = study(AXES).unwrap();
        let mut bike = s.base.clone();
        let mut cursor = s.cursor(0);
        s.apply(&cursor, &mut bike);
        for i in 0..s.designs() {
            if i > 0 {
                s.step(&mut cursor, &mut bike);
            }
            assert_eq!(cursor, s.cursor(i));
            assert_eq!(bike.description, s.design(i).description, "design {i}");
        }
        // From the middle too.
        let mut cursor = s.cursor(13);
        let mut bike = s.design(13);
        s.step(&mut cursor, &mut bike);
        assert_eq!(bike.description, s.design(14).description);
    }

    #[test]
    fn set_applies_to_the_base_bike_and_degrees_convert() {
        let s = study("[set]\ng = 9.80665\nlam_deg = 20.0\n").unwrap();
        let b = s.base.benchmark();
        assert_eq!(b.g, 9.80665);
        assert_eq!(b.lam, 20.0_f64.to_radians());
        assert_eq!(
            s.set,
            [("g".to_string(), 9.80665), ("lam_deg".to_string(), 20.0)]
        );
    }

    #[test]
    fn defaults() {
        let s = study(AXES).unwrap();
        assert_eq!((s.analysis.speed_from, s.analysis.speed_to), (0.0, 10.0));
        assert!(!s.analysis.margins && !s.analysis.double_roots);
        assert!(s.analysis.eigen_speeds.is_empty());
        assert_eq!(s.formats, [Format::Arrow, Format::Csv]);
        assert_eq!(s.chunk, DEFAULT_CHUNK);
        assert_eq!(s.chunks(), 1);
        let e = study("[analysis]\neigenvalues = { count = 5, from = 1.0, to = 3.0 }\n").unwrap();
        assert_eq!(e.analysis.eigen_speeds, [1.0, 1.5, 2.0, 2.5, 3.0]);
        assert_eq!(e.chunk, 262_144 / 20);
    }

    #[test]
    fn errors_name_the_file_line_and_key() {
        let e = study("[[axis]]\nparam = \"c\"\nrange = { from = 0.0, to = 0.1, step = 0.0 }\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("unit.toml:5: key `axis[0].range.step` = 0.0"),
            "{e}"
        );
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/u.toml");
        let text = format!("name = \"u\"\nbike = \"../bikes/benchmark.toml\"\n{AXES}");
        let e = Study::from_toml_str(&text, &path, Limits { max_designs: 29 })
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("u.toml:3: the study has 3 × 2 × 5 = 30 designs"),
            "{e}"
        );
    }
}
