//! The sections of a study file, each parsed and checked: `name`, `[set]`, `[analysis]`, `[output]`,
//! `[run]` (the `[[axis]]` tables are `axis.rs`'s); and the [`Outline`] of a study, the part that
//! needs no bike file.
//!
//! Each parser keeps every error it finds in `errs` and goes on with the next key that does not
//! depend on the failed one; it returns `None` when its section has an error.

use crate::analysis::{AnalysisSpec, MAX_SPEED};
use crate::bike::Bike;
use crate::doc::{DocError, Document, Item, Table, closest};
use crate::output::{Format, Layout};
use crate::stability::MarginOptions;

use super::axis::axis_names_of;
use super::error::first;
use super::keys::{claim, keep, resolve, section};
use super::{
    DEFAULT_CHUNK, DEFAULT_EIGEN_ROWS, MAX_CHUNK, MAX_EIGEN_ROWS, MAX_EIGEN_SPEEDS, TOP_ALIASES,
    TOP_KEYS,
};

/// The study's `name` (checked) and `description`, each checked on its own.
pub(super) fn parse_name(
    root: &Table<'_, '_>,
    errs: &mut Vec<DocError>,
) -> Option<(String, Option<String>)> {
    let name = root.require("name").and_then(|item| {
        let name = item.as_str()?;
        check_name(&item, name)?;
        Ok(name.to_string())
    });
    let name = keep(errs, name);
    let description = keep(errs, root.opt_str("description"));
    Some((name?, description?.map(str::to_string)))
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

/// The `[set]` overrides, flattened (`rider.mass = 80` is the table `rider` with `mass`), applied to
/// `base`, each checked on its own.
pub(super) fn parse_set(
    root: &Table<'_, '_>,
    base: &mut Bike,
    used: &mut Vec<(usize, String, String)>,
    errs: &mut Vec<DocError>,
) -> Option<Vec<(String, f64)>> {
    let Some(t) = keep(errs, root.opt_table("set"))? else {
        return Some(Vec::new());
    };
    let before = errs.len();
    let mut out = Vec::new();
    for (name, item) in t.flatten() {
        let r = resolve(base, &name, &item).and_then(|id| {
            let x = item.as_f64()?;
            let place = format!("set in [set] (line {})", item.line());
            claim(used, id, &name, place, &item)?;
            Ok((id, x))
        });
        if let Some((id, x)) = keep(errs, r) {
            base.set(id, x);
            out.push((name, x));
        }
    }
    (errs.len() == before).then_some(out)
}

const ANALYSIS_KEYS: [&str; 11] = [
    "sensitivities",
    "control",
    "simulate",
    "nonlinear",
    "basin",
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

/// `[analysis]`, each key checked on its own.
pub(super) fn parse_analysis(
    root: &Table<'_, '_>,
    errs: &mut Vec<DocError>,
) -> Option<AnalysisSpec> {
    let mut spec = AnalysisSpec {
        speed_from: 0.0,
        speed_to: 10.0,
        margins: false,
        double_roots: false,
        eigen_speeds: Vec::new(),
        margin_options: MarginOptions::default(),
        control: None,
        simulate: None,
        nonlinear: None,
        basin: None,
    };
    let before = errs.len();
    let Some(t) = section(root, "analysis", &ANALYSIS_KEYS, errs)? else {
        return Some(spec);
    };
    if let Some(item) = t.get("speeds") {
        let speeds = item.as_table().and_then(|s| {
            s.check_keys(&["from", "to"])?;
            let (from, to) = (s.f64("from")?, s.f64("to")?);
            for key in ["from", "to"] {
                check_speed(&s, key)?;
            }
            if from >= to {
                return Err(item.error("`from` must be below `to` (m/s)"));
            }
            Ok((from, to))
        });
        if let Some((from, to)) = keep(errs, speeds) {
            (spec.speed_from, spec.speed_to) = (from, to);
        }
    }
    if let Some(item) = t.get("margins") {
        spec.margins = keep(errs, item.as_bool()).unwrap_or(false);
    }
    if let Some(item) = t.get("double_roots") {
        spec.double_roots = keep(errs, item.as_bool()).unwrap_or(false);
    }
    if let Some(item) = t.get("margin_scan") {
        let n = item.as_i64().and_then(|n| {
            if !(2..=100_000).contains(&n) {
                return Err(item.error("must be between 2 and 100000 (speeds scanned per design)"));
            }
            Ok(n as usize)
        });
        if let Some(n) = keep(errs, n) {
            spec.margin_options.scan = n;
        }
    }
    if let Some(item) = t.get("bounded_radius") {
        let r = item.as_f64().and_then(|r| {
            if r <= 0.0 {
                return Err(item.error("must be > 0 (1/s)"));
            }
            Ok(r)
        });
        if let Some(r) = keep(errs, r) {
            spec.margin_options.bounded_radius = r;
        }
    }
    if let Some(item) = t.get("control") {
        spec.control = keep(errs, super::response::parse_control(&item));
    }
    if let Some(item) = t.get("simulate") {
        spec.simulate = keep(errs, super::response::parse_simulate(&item));
    }
    if let Some(item) = t.get("nonlinear") {
        spec.nonlinear = keep(errs, super::nonlinear::parse_nonlinear(&item));
    }
    if let Some(item) = t.get("basin") {
        spec.basin = keep(errs, super::nonlinear::parse_basin(&item));
    }
    if let Some(item) = t.get("eigenvalues") {
        let speeds = eigen_speeds(&item, &spec);
        if let Some(speeds) = keep(errs, speeds) {
            spec.eigen_speeds = speeds;
        }
    }
    (errs.len() == before).then_some(spec)
}

/// The speeds of `[analysis] eigenvalues` (`from` and `to` default to the speed range of `spec`).
fn eigen_speeds(item: &Item<'_, '_>, spec: &AnalysisSpec) -> Result<Vec<f64>, DocError> {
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
    Ok(crate::grid::linspace(from, to, count as usize))
}

/// What `[output]` asks for: the formats, the layout (unless left to the design count) and the
/// designs per part of the dataset layout (unless left to the default).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct OutputSpec {
    pub(super) formats: Vec<Format>,
    pub(super) layout: Option<(Layout, usize)>,
    pub(super) part_designs: Option<u64>,
}

/// `[output]`.
pub(super) fn parse_output(root: &Table<'_, '_>, errs: &mut Vec<DocError>) -> Option<OutputSpec> {
    let default = vec![Format::Arrow, Format::Csv];
    let before = errs.len();
    let t = section(
        root,
        "output",
        &["formats", "derived", "layout", "part_designs"],
        errs,
    )?;
    let formats = match t.as_ref().and_then(|t| t.get("formats")) {
        None => Some(default),
        Some(item) => keep(errs, formats(&item)),
    };
    let layout = match t.as_ref().and_then(|t| t.get("layout")) {
        None => Some(None),
        Some(item) => keep(
            errs,
            item.as_str().and_then(|n| {
                Layout::from_name(n)
                    .map(|l| Some((l, item.line())))
                    .ok_or_else(|| item.error("must be \"files\" (one file per table and format) or \"dataset\" (a folder of parts per table)"))
            }),
        ),
    };
    let part_designs = match t.as_ref().and_then(|t| t.get("part_designs")) {
        None => Some(None),
        Some(item) => keep(
            errs,
            item.as_i64().and_then(|n| {
                if n < 1 {
                    Err(item.error("must be at least 1 (designs per part of the dataset layout, rounded up to whole chunks)"))
                } else {
                    Ok(Some(n as u64))
                }
            }),
        ),
    };
    let (Some(formats), Some(layout), Some(part_designs)) = (formats, layout, part_designs) else {
        return None;
    };
    (errs.len() == before).then_some(OutputSpec {
        formats,
        layout,
        part_designs,
    })
}

/// The layout of a study of `designs` designs: as `[output] layout` says, or by the design count;
/// a dataset holds no single designs table for a search or the plots to read, so those are errors
/// there. `None` after an error (pushed to `errs`).
pub(super) fn resolve_layout(
    doc: &Document,
    output: &OutputSpec,
    designs: u64,
    search_line: Option<usize>,
    has_plots: bool,
    errs: &mut Vec<DocError>,
) -> Option<(Layout, Option<u64>)> {
    // By default, the dataset layout above DATASET_ABOVE designs, unless a search or the plots
    // need the single designs table.
    let needs_files = search_line.is_some() || has_plots;
    let layout = output.layout.map_or(
        if designs > super::DATASET_ABOVE && !needs_files {
            Layout::Dataset
        } else {
            Layout::Files
        },
        |(l, _)| l,
    );
    if layout == Layout::Dataset {
        let line = output.layout.map(|(_, line)| line);
        let what = match (search_line, has_plots) {
            (Some(_), _) => Some("a search, which reads its starts from the single designs table"),
            (None, true) => {
                Some("[[plot]] pictures, which are drawn from the single designs table")
            }
            _ => None,
        };
        if let Some(what) = what {
            errs.push(DocError::Invalid {
                location: doc.location(line.or(search_line)),
                key: "output.layout".to_string(),
                value: "\"dataset\"".to_string(),
                rule: format!(
                    "the dataset layout has no room for {what}: use `layout = \"files\"` (the \
                     default when a study has either)"
                ),
            });
            return None;
        }
    }
    Some((layout, output.part_designs))
}

fn formats(item: &Item<'_, '_>) -> Result<Vec<Format>, DocError> {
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

/// `[run]`: the chunk, checked against the eigenvalue rows of `analysis` (when it is `None`, as
/// after an error in `[analysis]`, only against [`MAX_CHUNK`]).
pub(super) fn parse_run(
    root: &Table<'_, '_>,
    analysis: Option<&AnalysisSpec>,
    errs: &mut Vec<DocError>,
) -> Option<u64> {
    // Eigenvalue rows per design (4 per speed): a chunk holds them all, twice (one chunk computed
    // while the last is written).
    let rows = analysis.map_or(0, |a| 4 * a.eigen_speeds.len() as u64);
    // About 2^18 eigenvalue rows per chunk, and at least one design.
    let default = DEFAULT_EIGEN_ROWS
        .checked_div(rows)
        .map_or(DEFAULT_CHUNK, |n| n.max(1));
    let before = errs.len();
    let t = section(root, "run", &["chunk"], errs)?;
    let Some(item) = t.as_ref().and_then(|t| t.get("chunk")) else {
        return (errs.len() == before).then_some(default);
    };
    let chunk = item.as_i64().and_then(|n| {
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
    });
    let chunk = keep(errs, chunk)?;
    (errs.len() == before).then_some(chunk)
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
    /// A [`DocError`] with the file, line, key, value and rule, as in a full load: the first in file
    /// order, when there are several.
    pub fn parse(doc: &Document<'_>) -> Result<Outline, DocError> {
        let root = doc.root();
        let mut errs = root.unknown_keys(&TOP_KEYS, &TOP_ALIASES);
        let named = parse_name(&root, &mut errs);
        let axes = axis_names_of(&root, &mut errs);
        let analysis = parse_analysis(&root, &mut errs);
        let given = root
            .opt_table("analysis")
            .ok()
            .flatten()
            .is_some_and(|a| a.get("speeds").is_some());
        match (named, axes, analysis, first(errs)) {
            (Some((name, description)), Some(axes), Some(analysis), None) => Ok(Outline {
                name,
                description,
                speeds: given.then_some((analysis.speed_from, analysis.speed_to)),
                analysis,
                axes,
            }),
            (.., Some(e)) => Err(e),
            _ => Err(doc.empty_error("a study file needs `name`, `bike` and `[[axis]]` tables")),
        }
    }
}
