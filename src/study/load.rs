//! Loading a study file, in two phases: each section parsed into its own value ([`Sections`]: `None`
//! where it failed, with its errors kept; a section is parsed unless one it needs has failed), then
//! one step for the checks across sections ([`check_across`]: plots over sampled axes, a search with
//! nothing to search, the design count, the chunk count, the layout), then the [`Study`] built from
//! the two when neither found an error.
//!
//! The order of the calls is the order in which errors are found, which orders errors on one line:
//! it is the order of the file's sections in the module documentation of `mod.rs`, kept as it is.

use std::path::{Path, PathBuf};

use crate::analysis::{AnalysisSpec, ResultColumn};
use crate::bike::{Bike, Rider};
use crate::derived::Quantity;
use crate::doc::{DocError, Document, Item, Table};
use crate::output::Layout;
use crate::stability::SensParam;

use super::axis::{count_designs, parse_axes};
use super::derive::{StudyConstraint, parse_constraints, parse_derived, parse_sensitivities};
use super::error::{Errors, StudyError};
use super::keys::keep;
use super::parse::{
    OutputSpec, parse_analysis, parse_name, parse_output, parse_run, parse_set, resolve_layout,
};
use super::plot::{PlotKind, PlotSpec, check_plots, plot_params};
use super::sample::{Sample, parse_sample};
use super::search::{SearchSpec, parse_searches};
use super::{
    Axis, DEFAULT_PART_CHUNKS, Grid, Limits, MAX_CHUNKS, Recorded, RiderFile, Study, TOP_ALIASES,
    TOP_KEYS,
};

/// Every section of a study file, each parsed on its own: `None` where it failed (its errors kept)
/// or where a section it needs failed.
struct Sections {
    /// `name` and `description`.
    named: Option<(String, Option<String>)>,
    /// The base bike's path, its text and the bike, with the rider added and `[set]` applied.
    base: Option<(PathBuf, String, Bike)>,
    /// The rider file (`Some(None)` without one).
    rider: Option<Option<(RiderFile, Rider)>>,
    /// `[set]`.
    set: Option<Vec<(String, f64)>>,
    /// The grid axes.
    axes: Option<Vec<Axis>>,
    /// `[sample]` with the sampled axes (`Some(None)` without a sample).
    sample: Option<Option<Sample>>,
    /// `[analysis]`.
    analysis: Option<AnalysisSpec>,
    /// `[output]`.
    output: Option<OutputSpec>,
    /// `[run] chunk`.
    chunk: Option<u64>,
    /// `[search]`.
    searches: Option<Vec<SearchSpec>>,
    /// `[output] derived`, with the derived objectives of the searches.
    derived: Option<Vec<&'static Quantity>>,
    /// `[constraints]`.
    constraints: Option<Vec<StudyConstraint>>,
    /// `[analysis] sensitivities`.
    sensitivities: Option<Vec<SensParam>>,
    /// `[[plot]]`.
    plots: Option<Vec<PlotSpec>>,
}

/// What the checks across sections give: the design count and the layout (`Some(None)` after a
/// layout error).
struct Across {
    designs: Option<u64>,
    layout: Option<Option<(Layout, Option<u64>)>>,
}

/// [`Study::from_recorded`]: phase one, phase two, then the study.
pub(super) fn from_recorded(
    text: &str,
    path: &Path,
    recorded: Recorded<'_>,
    limits: Limits,
) -> Result<Study, StudyError> {
    let doc = Document::parse(path, text)?;
    if doc.is_empty() {
        return Err(doc
            .empty_error("a study file needs `name`, `bike` and `[[axis]]` tables")
            .into());
    }
    let root = doc.root();
    // Every independent error: `errs` for the file's own, `others` for the bike's, the rider's and
    // the design count's.
    let mut errs = root.unknown_keys(&TOP_KEYS, &TOP_ALIASES);
    let mut others = Errors::default();
    let dir = path.parent().unwrap_or_else(|| Path::new(""));
    let sections = Sections::parse(&doc, &root, dir, recorded, &mut errs, &mut others);
    let across = check_across(&doc, &root, &sections, limits, &mut errs, &mut others);
    others.extend(errs);
    match sections.into_study(across, path, text) {
        Some(study) if others.is_empty() => Ok(study),
        _ => Err(others.into_error(doc.path())),
    }
}

impl Sections {
    /// Phase one: each section parsed, in the order of the file's description.
    fn parse(
        doc: &Document<'_>,
        root: &Table<'_, '_>,
        dir: &Path,
        recorded: Recorded<'_>,
        errs: &mut Vec<DocError>,
        others: &mut Errors,
    ) -> Sections {
        let named = parse_name(root, errs);
        let bike = load_bike(doc, dir, recorded.bike, errs, others);
        let rider = load_rider(doc, dir, recorded.rider, errs, others);
        let mut base = match (bike, &rider) {
            (Some((path, text, bike)), Some(Some((_, r)))) => {
                Some((path, text, bike.with_rider(r)))
            }
            (bike, _) => bike,
        };
        // Parameters already used, by slot: (name, where).
        let mut used: Vec<(usize, String, String)> = Vec::new();
        let set = match &mut base {
            Some((_, _, bike)) => parse_set(root, bike, &mut used, errs),
            None => None,
        };
        let parsed = parse_axes(root, base.as_ref().map(|b| &b.2), &mut used, errs);
        let sample = parse_sample(root, parsed.as_ref().map(|p| &p.1[..]), errs);
        let (axes, sample) = match (parsed, sample) {
            (Some((axes, sampled)), Some(sampler)) => (
                Some(axes),
                Some(sampler.map(|(sampler, line)| Sample {
                    sampler,
                    axes: sampled,
                    line,
                })),
            ),
            (axes, _) => (axes.map(|a| a.0), None),
        };
        let analysis = parse_analysis(root, errs);
        let output = parse_output(root, errs);
        let chunk = parse_run(root, analysis.as_ref(), errs);
        let mut s = Sections {
            named,
            base,
            rider,
            set,
            axes,
            sample,
            analysis,
            output,
            chunk,
            searches: None,
            derived: None,
            constraints: None,
            sensitivities: None,
            plots: None,
        };
        let names = s.param_names();
        let names: Option<Vec<&str>> = names
            .as_ref()
            .map(|n| n.iter().map(String::as_str).collect());
        s.searches = s.analysis.as_ref().and_then(|analysis| {
            let known: Vec<&str> = ResultColumn::of(analysis)
                .into_iter()
                .map(|c| c.name)
                .chain(crate::derived::NAMES)
                .collect();
            parse_searches(root, &known, errs)
        });
        // A search picks its starts from the designs table: a derived objective is a column too
        // (unless it is a varied parameter's column already: a JBike6 bike's `trail`).
        s.derived = parse_derived(root, names.as_deref(), errs).map(|mut d| {
            let varied = |n: &str| names.as_ref().is_some_and(|v| v.contains(&n));
            for q in s.searches.iter().flatten() {
                if let Some(q) = crate::derived::named(&q.objective)
                    && !varied(q.name)
                    && !d.iter().any(|x| x.name == q.name)
                {
                    d.push(q);
                }
            }
            d
        });
        s.constraints = parse_constraints(root, names.as_deref(), errs);
        s.sensitivities = parse_sensitivities(root, s.base.as_ref().map(|b| &b.2), errs);
        s.plots = s.parse_plots(root, errs);
        s
    }

    /// The varied parameters' names, in column order (the sampled axes', then the grid's), when the
    /// bike, the axes and the sample parsed.
    fn param_names(&self) -> Option<Vec<String>> {
        match (&self.base, &self.axes, &self.sample) {
            (Some(_), Some(axes), Some(sample)) => Some(
                sample
                    .iter()
                    .flat_map(|s| &s.axes)
                    .flat_map(|a| &a.params)
                    .chain(axes.iter().flat_map(|a| &a.params))
                    .map(|p| p.name.clone())
                    .collect(),
            ),
            _ => None,
        }
    }

    /// `[[plot]]`, checked against the axes and the result columns of `[analysis]`; a scatter's and a
    /// line's other columns need the sample, `[output] derived` and the sensitivities too.
    fn parse_plots(&self, root: &Table<'_, '_>, errs: &mut Vec<DocError>) -> Option<Vec<PlotSpec>> {
        let (Some(_), Some(axes), Some(analysis)) = (&self.base, &self.axes, &self.analysis) else {
            return None;
        };
        let results: Vec<&str> = ResultColumn::of(analysis)
            .into_iter()
            .map(|c| c.name)
            .collect();
        // A scatter's other columns: the sampled parameters, derived and sensitivity ones.
        let extra: Option<Vec<String>> = match (&self.sample, &self.derived, &self.sensitivities) {
            (Some(sample), Some(derived), Some(sens)) => Some(
                (sample.iter().flat_map(|s| &s.axes))
                    .flat_map(|a| &a.params)
                    .map(|p| p.name.clone())
                    .chain(derived.iter().map(|q| q.name.to_string()))
                    .chain(sens.iter().flat_map(|p| p.columns()))
                    .collect(),
            ),
            _ => None,
        };
        let extra: Option<Vec<&str>> = extra
            .as_ref()
            .map(|e| e.iter().map(String::as_str).collect());
        let params = plot_params(axes);
        check_plots(root, &params, &results, extra.as_deref(), errs)
    }

    /// The study, when every section parsed and the checks across them passed.
    fn into_study(self, across: Across, path: &Path, text: &str) -> Option<Study> {
        let (name, description) = self.named?;
        let (bike_path, bike_text, base) = self.base?;
        let rider = self.rider?;
        let axes = self.axes?;
        let chunk = self.chunk?;
        let (layout, part_designs) = across.layout??;
        let grid_designs = axes.iter().map(Axis::len).product();
        Some(Study {
            name,
            description,
            path: path.to_path_buf(),
            text: text.to_string(),
            bike_path,
            bike_text,
            rider: rider.map(|(file, _)| file),
            base,
            set: self.set?,
            axes,
            sample: self.sample?,
            analysis: self.analysis?,
            formats: self.output?.formats,
            chunk,
            plots: self.plots?,
            searches: self.searches?,
            derived: self.derived?,
            constraints: self.constraints?,
            sensitivities: self.sensitivities?,
            designs: across.designs?,
            grid_designs,
            layout,
            part_chunks: part_designs.map_or(DEFAULT_PART_CHUNKS, |n| n.div_ceil(chunk)),
            pilot_of: None,
        })
    }
}

/// Phase two: the checks across sections, each made when the sections it reads parsed.
fn check_across(
    doc: &Document<'_>,
    root: &Table<'_, '_>,
    s: &Sections,
    limits: Limits,
    errs: &mut Vec<DocError>,
    others: &mut Errors,
) -> Across {
    // A surface or map is a slice of the grid: the sampled parameters have no values to slice
    // at. Said now, not after the run.
    if let (Some(plots), Some(Some(sample))) = (&s.plots, &s.sample) {
        let tables = root.get("plot").and_then(|p| p.as_table_array().ok());
        let sampled: Vec<&str> = sample
            .axes
            .iter()
            .flat_map(|a| &a.params)
            .map(|p| p.name.as_str())
            .collect();
        for (k, spec) in plots.iter().enumerate() {
            if spec.kind == PlotKind::Scatter {
                continue;
            }
            let line = tables
                .as_ref()
                .and_then(|t| t.get(k))
                .and_then(|t| t.line());
            errs.push(DocError::Invalid {
                location: doc.location(line),
                key: format!("plot[{k}].kind"),
                value: format!("\"{}\"", spec.kind.as_str()),
                rule: format!(
                    "a {} is drawn over a grid, and this study samples {}: use \
                     kind = \"scatter\", which draws every design",
                    spec.kind.as_str(),
                    sampled.join(", ")
                ),
            });
        }
    }
    if let (Some(searches), Some(axes), Some(sample)) = (&s.searches, &s.axes, &s.sample)
        && let Some(first) = searches.first()
        && sample.is_none()
        && !axes
            .iter()
            .any(|a| a.len() > 1 && !matches!(a.grid, Grid::Values { .. }))
    {
        errs.push(DocError::Invalid {
            location: doc.location(Some(first.line)),
            key: "search".to_string(),
            value: "(a table)".to_string(),
            rule: "nothing to search: a search moves along sampled axes (`uniform`, \
                   `loguniform`) and grid axes given by `linspace`, `logspace` or `range`; \
                   this study has none"
                .to_string(),
        });
    }
    let designs = match (&s.axes, &s.sample) {
        (Some(axes), Some(sample)) => others.ok(count_designs(doc, axes, sample.as_ref(), limits)),
        _ => None,
    };
    if let (Some(d), Some(chunk), Some(_)) = (designs, s.chunk, &s.analysis)
        && d.div_ceil(chunk) > MAX_CHUNKS
    {
        errs.push(DocError::Invalid {
            location: doc.location(root.get("run").map(|i| i.line())),
            key: "run.chunk".to_string(),
            value: chunk.to_string(),
            rule: format!(
                "{d} designs make {} chunks, more than {MAX_CHUNKS}: raise `chunk` in [run]",
                d.div_ceil(chunk)
            ),
        });
    }
    let layout = match (&s.output, designs) {
        (Some(o), Some(d)) => Some(resolve_layout(
            doc,
            o,
            d,
            s.searches.as_ref().and_then(|s| s.first().map(|s| s.line)),
            s.plots.as_ref().is_some_and(|p| !p.is_empty()),
            errs,
        )),
        _ => None,
    };
    Across { designs, layout }
}

/// The path and text of the `what` file (`bike`, `rider`) that `item` names, relative to `dir`: the
/// recorded one where a run recorded it, else read from disk; `None` with the error kept.
fn recorded_or_read(
    item: &Item<'_, '_>,
    dir: &Path,
    recorded: Option<(&Path, &str)>,
    what: &str,
    errs: &mut Vec<DocError>,
) -> Option<(PathBuf, String)> {
    let named = dir.join(keep(errs, item.as_str())?);
    match recorded {
        Some((path, text)) => Some((path.to_path_buf(), text.to_string())),
        None => {
            let text = crate::doc::read_text(&named).map_err(|e| {
                item.error(format!(
                    "cannot read the {what} file {}: {e}",
                    named.display()
                ))
            });
            Some((named, keep(errs, text)?))
        }
    }
}

/// The base bike (`bike =`): its resolved path, its text and the bike; `None` when it cannot be
/// loaded, with the error kept.
fn load_bike(
    doc: &Document<'_>,
    dir: &Path,
    recorded: Option<(&Path, &str)>,
    errs: &mut Vec<DocError>,
    others: &mut Errors,
) -> Option<(PathBuf, String, Bike)> {
    let item = keep(errs, doc.root().require("bike"))?;
    let (path, text) = recorded_or_read(&item, dir, recorded, "bike", errs)?;
    let bike = Bike::parse(&text, &path).map_err(|source| StudyError::Bike {
        location: doc.location(Some(item.line())),
        bike: path.display().to_string(),
        source: Box::new(source),
    });
    let bike = others.ok(bike)?;
    Some((path, text, bike))
}

/// The rider file (`rider =`): `Some(None)` without one; `None` when it cannot be loaded, with the
/// error kept.
fn load_rider(
    doc: &Document<'_>,
    dir: &Path,
    recorded: Option<(&Path, &str)>,
    errs: &mut Vec<DocError>,
    others: &mut Errors,
) -> Option<Option<(RiderFile, Rider)>> {
    let Some(item) = doc.root().get("rider") else {
        return Some(None);
    };
    let (path, text) = recorded_or_read(&item, dir, recorded, "rider", errs)?;
    let rider = Rider::parse(&text, &path).map_err(|source| StudyError::Rider {
        location: doc.location(Some(item.line())),
        rider: path.display().to_string(),
        source: Box::new(source),
    });
    let rider = others.ok(rider)?;
    Some(Some((RiderFile { path, text }, rider)))
}
