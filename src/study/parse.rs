//! The sections of a study file, each parsed and checked: `name`, `[set]`, `[[axis]]` (parameters
//! and grids), `[analysis]`, `[output]`, `[run]`; and the [`Outline`] of a study, the part that
//! needs no bike file.

use std::fmt::Write as _;

use crate::analysis::{AnalysisSpec, MAX_SPEED};
use crate::bike::{Bike, BikeError, Description, ParamId};
use crate::doc::{DocError, Document, Item, Table, closest};
use crate::output::Format;
use crate::stability::MarginOptions;

use super::{
    Axis, DEFAULT_CHUNK, DEFAULT_EIGEN_ROWS, Grid, MAX_CHUNK, MAX_EIGEN_ROWS, MAX_EIGEN_SPEEDS,
    Param, TOP_KEYS, range_count,
};

/// The study's `name` (checked) and `description`.
pub(super) fn parse_name(root: &Table<'_, '_>) -> Result<(String, Option<String>), DocError> {
    let name_item = root.require("name")?;
    let name = name_item.as_str()?.to_string();
    check_name(&name_item, &name)?;
    Ok((name, root.opt_str("description")?.map(str::to_string)))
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
pub(super) fn parse_set(
    root: &Table<'_, '_>,
    base: &mut Bike,
    used: &mut Vec<(usize, String, String)>,
) -> Result<Vec<(String, f64)>, DocError> {
    let Some(t) = root.opt_table("set")? else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    for (name, item) in t.flatten() {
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

const AXIS_KEYS: [&str; 6] = ["param", "params", "values", "linspace", "logspace", "range"];

/// The parameter names of an `[[axis]]` table (its keys checked), and the item that names them.
fn axis_names<'a, 'i>(t: &Table<'a, 'i>) -> Result<(Vec<String>, Item<'a, 'i>), DocError> {
    t.check_keys(&AXIS_KEYS)?;
    match (t.get("param"), t.get("params")) {
        (Some(_), Some(p)) => Err(p.error("give `param` (one) or `params` (several), not both")),
        (Some(p), None) => Ok((vec![p.as_str()?.to_string()], p)),
        (None, Some(p)) => {
            let v = p.as_str_array()?;
            if v.is_empty() {
                return Err(p.error("must name at least one parameter"));
            }
            Ok((v.into_iter().map(str::to_string).collect(), p))
        }
        (None, None) => Err(t.missing("param", " (or `params` for several varied together)")),
    }
}

/// The `[[axis]]` tables of a study (none without the key).
fn axis_tables<'a, 'i>(root: &Table<'a, 'i>) -> Result<Vec<Table<'a, 'i>>, DocError> {
    let Some(item) = root.get("axis") else {
        return Ok(Vec::new());
    };
    if matches!(item.value(), toml::de::DeValue::Table(_)) {
        return Err(item.error("write each axis as an `[[axis]]` table (two brackets)"));
    }
    item.as_table_array()
}

pub(super) fn parse_axes(
    root: &Table<'_, '_>,
    base: &Bike,
    used: &mut Vec<(usize, String, String)>,
) -> Result<Vec<Axis>, DocError> {
    let tables = axis_tables(root)?;
    let mut axes = Vec::with_capacity(tables.len());
    for (n, t) in tables.iter().enumerate() {
        let line = t.line().unwrap_or(1);
        let (names, names_item) = axis_names(t)?;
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

/// A speed key, where given, within ±[`MAX_SPEED`].
fn check_speed(t: &Table<'_, '_>, key: &str) -> Result<(), DocError> {
    if let Some(item) = t.get(key)
        && item.as_f64()?.abs() > MAX_SPEED
    {
        return Err(item.error(format!(
            "speeds must be within ±{MAX_SPEED} m/s, where the exact results are checked"
        )));
    }
    Ok(())
}

pub(super) fn parse_analysis(root: &Table<'_, '_>) -> Result<AnalysisSpec, DocError> {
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
        for key in ["from", "to"] {
            check_speed(&s, key)?;
        }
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
        for key in ["from", "to"] {
            check_speed(&e, key)?;
        }
        if count >= 2 && from >= to {
            return Err(item.error("`from` must be below `to` (m/s)"));
        }
        let n = count as usize;
        spec.eigen_speeds = crate::grid::linspace(from, to, n);
    }
    Ok(spec)
}

pub(super) fn parse_output(root: &Table<'_, '_>) -> Result<Vec<Format>, DocError> {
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

pub(super) fn parse_run(root: &Table<'_, '_>, analysis: &AnalysisSpec) -> Result<u64, DocError> {
    // Eigenvalue rows per design (4 per speed): a chunk holds them all, twice (one chunk computed
    // while the last is written).
    let rows = 4 * analysis.eigen_speeds.len() as u64;
    // About 2^18 eigenvalue rows per chunk, and at least one design.
    let default = DEFAULT_EIGEN_ROWS
        .checked_div(rows)
        .map_or(DEFAULT_CHUNK, |n| n.max(1));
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
    if rows > 0 && n as u64 * rows > MAX_EIGEN_ROWS {
        return Err(item.error(format!(
            "must be at most {} designs per chunk with {} eigenvalue speeds per design (at most \
             {MAX_EIGEN_ROWS} eigenvalue rows per chunk, 4 per speed)",
            (MAX_EIGEN_ROWS / rows).max(1),
            rows / 4
        )));
    }
    Ok(n as u64)
}

/// The part of a study file that needs no bike: its name, description, `[analysis]` and the
/// parameter names and grids of each axis, each checked as [`super::Study::from_toml_str`] checks it
/// (the top-level keys too; not `[output]`, `[run]`, nor the parameter names against a bike). It is
/// what `whipple plot study` reads from a finished run's study text, whose bike file may be gone.
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    /// The study's name.
    pub name: String,
    /// Free text, if any.
    pub description: Option<String>,
    /// The analysis, with its speed range (m/s).
    pub analysis: AnalysisSpec,
    /// The speed range as the file gives it (`[analysis] speeds`, m/s); `None` when it takes the
    /// default.
    pub speeds: Option<(f64, f64)>,
    /// The parameter names of each axis, slowest axis first.
    pub axes: Vec<Vec<String>>,
}

impl Outline {
    /// The outline of the study document `doc`.
    ///
    /// # Errors
    ///
    /// A [`DocError`] with the file, line, key, value and rule, as in a full load.
    pub fn parse(doc: &Document<'_>) -> Result<Outline, DocError> {
        let root = doc.root();
        root.check_keys_with(&TOP_KEYS, &[("axes", "axis"), ("sweep", "axis")])?;
        let (name, description) = parse_name(&root)?;
        let mut axes = Vec::new();
        for t in axis_tables(&root)? {
            let (names, _) = axis_names(&t)?;
            parse_grid(&t, names.len(), t.get("params").is_some())?;
            axes.push(names);
        }
        let analysis = parse_analysis(&root)?;
        let given = root
            .opt_table("analysis")?
            .is_some_and(|a| a.get("speeds").is_some());
        Ok(Outline {
            name,
            description,
            speeds: given.then_some((analysis.speed_from, analysis.speed_to)),
            analysis,
            axes,
        })
    }
}
