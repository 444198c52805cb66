//! Study plots: pictures of a finished run, drawn from its results table, never recomputed.
//!
//! A study asks for them with `[[plot]]` tables (parsed by [`parse_plots`]):
//!
//! ```toml
//! [[plot]]
//! kind = "surface"              # or "map"
//! x = "trail"                   # a varied parameter
//! y = "head_angle_deg"          # another one, varied by another axis
//! z = ["capsize_speed", "weave_speed"]   # result columns (below for the defaults)
//! at = { wheelbase = 1.016 }    # fixes the other axes: a value of each axis
//! name = "surface-trail-head"   # file name, without extension (default below)
//! title = "free text"           # default: the study name and what is drawn
//! formats = ["png", "svg"]      # the default
//! ```
//!
//! - `kind = "surface"` (JBike6Batch's picture): a 3-D surface of the first `z` column over x and y,
//!   solid, and of the second as a wireframe mesh; default `z = ["capsize_speed", "weave_speed"]`,
//!   capsize solid and weave as mesh, as JBike6Batch drew them, with a colour bar of the solid's
//!   height colours beside the box. The solid's cells and the mesh's segments are drawn together far
//!   to near, so that the nearer hides the other: the mesh is hidden wherever the solid stands in
//!   front of it (most of a mesh below the solid) and shows wherever it lies above the solid or
//!   nothing of the solid is in front of it. A cell or segment that spans a node without a value (no
//!   crossing in the speed range, an invalid or failed design) is left out. The view is
//!   orthographic, from above the front corner of the greatest x and least y (turned 25° from
//!   looking straight along y, 30° above the floor): x runs across the front and increases to the
//!   right, y runs into the depth and increases away from the reader (its labels on the right), the
//!   value increases up; grids finer than 80 nodes a side are drawn on every s-th node (and the
//!   last), grid lines on about 24 (fewer on a small picture, so that they stay 12 px apart).
//! - `kind = "map"`: a heat map of `z` (one column, default `stable_width`) over x and y, the stable
//!   region (`stable_width > 0`) outlined in black, and contour lines of the weave speed (blue, solid)
//!   and the capsize speed (vermillion, dashed) labelled with their values (m/s).
//! - `kind = "line"`: result or derived columns against one varied parameter, the other axes fixed
//!   at their nearest values, one line per column (and per value of `group`), broken at every
//!   missing value (`line.rs`).
//! - `kind = "scatter"`: every design as a point over any two numeric columns of the table (a
//!   parameter, a result, a derived or a sensitivity column), coloured by stability or by a third
//!   column `z` (see `scatter.rs`); no `at`, no grid: the picture of a sampled study.
//!
//! A study with more axes than x's and y's picks its slice with `at`: every other axis (with more than
//! one value) must be fixed by naming one of its parameters and one of its values. The value must be
//! one of the axis's values up to rounding (1e-9 of the axis's span, so `1.1` matches the
//! `1.1000000000000003` a linspace computes); a value between two axis values is an error that names
//! the nearest ones. The rows drawn are those whose value of that parameter equals the matched axis
//! value exactly ([`select`]).
//!
//! Files: `<name>.png` and `<name>.svg` in the run's `plots/` folder ([`plot_study_dir`]); the default
//! name is `surface-<x>-<y>` or `map-<z>-<x>-<y>`, followed by `-<param>-<value>` for each `at`.

mod colours;
mod line;
mod map;
mod scatter;
mod surface;
mod table;

use super::font::Font;
use super::style;
use super::{Format, PlotError, render};
use crate::analysis::col;
use crate::analysis::{ResultColumn, Status};
use crate::doc::Document;
use crate::study::Outline;
pub use crate::study::plot::{
    PlotKind, PlotParam, PlotSpec, parse_plots, parse_plots_with, plot_params,
};
use crate::study::plot::{distinct, snap};
use line::LineFigure;
pub use line::{Series, pieces, series};
use map::MapFigure;
use scatter::ScatterFigure;
use std::path::{Path, PathBuf};
use surface::SurfaceFigure;
use table::{distinct_values, read_table, study_text_of, table_error};

/// One numeric column of a results table.
#[derive(Debug, Clone, PartialEq)]
pub struct TableColumn {
    /// The column name.
    pub name: String,
    /// Its unit (the Arrow field's `unit` metadata; empty for none).
    pub unit: String,
    /// Whether it is a varied parameter (between `design` and `status` in the table).
    pub param: bool,
    /// The values, NaN where the table has a null.
    pub values: Vec<f64>,
}

/// (Part of) a study's designs table, in memory: numeric columns and the status of each row.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ResultTable {
    /// The study's name (the plots' titles).
    pub name: String,
    /// The study's description, if any.
    pub description: Option<String>,
    /// The study's speed range (m/s), when known.
    pub speeds: Option<(f64, f64)>,
    /// The numeric columns.
    pub columns: Vec<TableColumn>,
    /// The status of each row.
    pub status: Vec<Status>,
}

impl ResultTable {
    /// The column `name`.
    pub fn column(&self, name: &str) -> Option<&TableColumn> {
        self.columns.iter().find(|c| c.name == name)
    }

    /// The number of rows.
    pub fn len(&self) -> usize {
        self.status.len()
    }

    /// Whether the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.status.is_empty()
    }

    /// The value of column `name` in row `r` (NaN when absent).
    fn value(&self, name: &str, r: usize) -> f64 {
        self.column(name)
            .and_then(|c| c.values.get(r).copied())
            .unwrap_or(f64::NAN)
    }
}

/// The designs of one plot: the distinct x and y values (ascending) and the table row at each node.
#[derive(Debug, Clone, PartialEq)]
pub struct Slice {
    /// The x values, ascending.
    pub xs: Vec<f64>,
    /// The y values, ascending.
    pub ys: Vec<f64>,
    /// The row of the table at (`xs[i]`, `ys[j]`) is `rows[j * xs.len() + i]`; `None` where the table has
    /// no design there.
    pub rows: Vec<Option<usize>>,
}

impl Slice {
    /// The row at node (i, j).
    pub fn row(&self, i: usize, j: usize) -> Option<usize> {
        self.rows[j * self.xs.len() + i]
    }
}

pub(super) fn slice_error(spec: &PlotSpec, reason: String) -> PlotError {
    PlotError::Slice {
        plot: spec.name.clone(),
        reason,
    }
}

/// The rows of `table` that `spec` draws: those whose `at` parameters equal their values (each matched
/// to the nearest distinct value of its column within the tolerance of the module documentation),
/// arranged on the grid of their distinct x and y values.
///
/// # Errors
///
/// [`PlotError::Slice`]: a column of `spec` missing from the table, an `at` value that is no value of
/// its column, fewer than 2 values along x or y, or two rows at one (x, y) node (another parameter
/// varies too and `at` does not fix it: the message names it).
pub fn select(table: &ResultTable, spec: &PlotSpec) -> Result<Slice, PlotError> {
    let col = |n: &str| {
        table
            .column(n)
            .ok_or_else(|| slice_error(spec, format!("the table has no column `{n}`")))
    };
    let (cx, cy) = (col(&spec.x)?, col(&spec.y)?);
    for z in &spec.z {
        col(z)?;
    }
    let mut keep: Vec<bool> = vec![true; table.len()];
    for (p, v) in &spec.at {
        let c = col(p)?;
        let values = distinct(c.values.clone());
        let v = snap(&values, *v).map_err(|(lo, hi)| {
            slice_error(
                spec,
                format!(
                    "at {p} = {v}: not a value of the column (nearest: {})",
                    [lo, hi]
                        .into_iter()
                        .flatten()
                        .map(|x| x.to_string())
                        .collect::<Vec<_>>()
                        .join(" and ")
                ),
            )
        })?;
        for (k, x) in keep.iter_mut().zip(&c.values) {
            *k &= *x == v;
        }
    }
    let rows: Vec<usize> = (0..table.len()).filter(|&r| keep[r]).collect();
    let xs = distinct(rows.iter().map(|&r| cx.values[r]).collect());
    let ys = distinct(rows.iter().map(|&r| cy.values[r]).collect());
    if xs.len() < 2 || ys.len() < 2 {
        return Err(slice_error(
            spec,
            format!(
                "the slice has {} value(s) of `{}` and {} of `{}`: a {} needs at least 2 of each",
                xs.len(),
                spec.x,
                ys.len(),
                spec.y,
                spec.kind.as_str()
            ),
        ));
    }
    let mut grid: Vec<Option<usize>> = vec![None; xs.len() * ys.len()];
    for r in rows {
        let (x, y) = (cx.values[r], cy.values[r]);
        let (Ok(i), Ok(j)) = (
            xs.binary_search_by(|a| a.total_cmp(&x)),
            ys.binary_search_by(|a| a.total_cmp(&y)),
        ) else {
            continue;
        };
        let cell = &mut grid[j * xs.len() + i];
        if let Some(other) = *cell {
            let differs: Vec<&str> = table
                .columns
                .iter()
                .filter(|c| c.param && c.values[other].to_bits() != c.values[r].to_bits())
                .map(|c| c.name.as_str())
                .collect();
            return Err(slice_error(
                spec,
                format!(
                    "two designs at {} = {x}, {} = {y} (they differ in {}): fix the other axes with `at`",
                    spec.x,
                    spec.y,
                    if differs.is_empty() {
                        "nothing: the table has duplicate rows".to_string()
                    } else {
                        differs
                            .iter()
                            .map(|d| format!("`{d}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    }
                ),
            ));
        }
        *cell = Some(r);
    }
    Ok(Slice { xs, ys, rows: grid })
}

/// Draws every plot of `specs` from `table` into `out_dir` (created if needed) with the font file
/// `font` (or the embedded DejaVu Sans); returns the files written, in order.
///
/// # Errors
///
/// [`PlotError::NoFont`] or [`PlotError::BadFont`], [`PlotError::Slice`] ([`select`]),
/// [`PlotError::Draw`] (the folder or a file cannot be written).
pub fn draw(
    table: &ResultTable,
    specs: &[PlotSpec],
    out_dir: &Path,
    font: Option<&Path>,
) -> Result<Vec<PathBuf>, PlotError> {
    if specs.is_empty() {
        return Ok(Vec::new());
    }
    let font = Font::load(font)?;
    // Errors name values in the parameters' own sign: check the specs on the table as written, then
    // draw heights.
    for s in specs {
        match s.kind {
            PlotKind::Scatter => scatter::check_columns(table, s)?,
            PlotKind::Line => drop(series(table, s)?),
            _ => drop(select(table, s)?),
        }
    }
    let (heights, height_specs);
    let (table, specs) = if table.columns.iter().any(|c| c.param && is_z_down(&c.name)) {
        (heights, height_specs) = as_heights(table, specs);
        (&heights, height_specs.as_slice())
    } else {
        (table, specs)
    };
    // A scatter draws every row: it has no grid to select.
    let slices: Vec<Option<Slice>> = specs
        .iter()
        .map(|s| match s.kind {
            PlotKind::Scatter => Ok(None),
            PlotKind::Line => Ok(None),
            _ => select(table, s).map(Some),
        })
        .collect::<Result<_, _>>()?;
    let lines: Vec<Option<Vec<Series>>> = specs
        .iter()
        .map(|s| match s.kind {
            PlotKind::Line => series(table, s).map(Some),
            _ => Ok(None),
        })
        .collect::<Result<_, _>>()?;
    std::fs::create_dir_all(out_dir).map_err(|e| PlotError::Draw {
        path: out_dir.to_path_buf(),
        reason: super::de(e),
    })?;
    let mut written = Vec::new();
    for ((spec, slice), lines) in specs.iter().zip(&slices).zip(&lines) {
        for f in &spec.formats {
            let ext = match f {
                Format::Png => "png",
                Format::Svg => "svg",
                Format::Pdf => "pdf",
            };
            let path = out_dir.join(format!("{}.{ext}", spec.name));
            let reference = match spec.kind {
                PlotKind::Line => (1200, 800),
                _ => (1200, 900),
            };
            // A surface's 3-D box takes two journal columns on paper; the others one.
            let columns = if spec.kind == PlotKind::Surface { 2 } else { 1 };
            let page = spec
                .look
                .page_in_columns(reference, columns, &font)
                .map_err(|e| PlotError::Slice {
                    plot: spec.name.clone(),
                    reason: e.to_string(),
                })?;
            super::check_size(&page, (420, 300)).map_err(|e| PlotError::Slice {
                plot: spec.name.clone(),
                reason: e.to_string(),
            })?;
            let page = &page;
            match (spec.kind, slice) {
                (PlotKind::Line, _) => render(
                    &LineFigure {
                        table,
                        spec,
                        series: lines.as_deref().unwrap_or(&[]),
                        font: &font,
                        page,
                    },
                    &path,
                    page,
                )?,
                (PlotKind::Scatter, _) | (_, None) => render(
                    &ScatterFigure {
                        table,
                        spec,
                        font: &font,
                        page,
                    },
                    &path,
                    page,
                )?,
                (PlotKind::Surface, Some(slice)) => render(
                    &SurfaceFigure {
                        table,
                        spec,
                        slice,
                        font: &font,
                        page,
                    },
                    &path,
                    page,
                )?,
                (PlotKind::Map, Some(slice)) => render(
                    &MapFigure {
                        table,
                        spec,
                        slice,
                        font: &font,
                        page,
                    },
                    &path,
                    page,
                )?,
            };
            written.push(path);
        }
    }
    Ok(written)
}

/// Redraws every `[[plot]]` of a finished run in `results_dir` (the folder `whipple run` wrote: its
/// `designs.arrow`, whose schema metadata holds the study text) into `results_dir/plots/`, with the
/// font file `font` (or the embedded DejaVu Sans). Returns the files written; none when the
/// study has no `[[plot]]`.
///
/// The study text is taken from the table's metadata (`whipple.study`), else from `manifest.json`.
///
/// # Errors
///
/// [`PlotError::Table`] (no or unreadable `designs.arrow`, no study text), [`PlotError::Spec`] (a bad
/// `[[plot]]`, checked as [`parse_plots`] does against the table's parameters and result columns),
/// and those of [`draw`].
pub fn plot_study_dir(results_dir: &Path, font: Option<&Path>) -> Result<Vec<PathBuf>, PlotError> {
    plot_study_dir_until(results_dir, font, &|| false)
}

/// [`plot_study_dir`], stopping before the next picture once `stop` returns true (a signal):
/// [`PlotError::Stopped`]; the pictures drawn are complete (each is renamed into place whole).
///
/// # Errors
///
/// As [`plot_study_dir`]; [`PlotError::Stopped`].
pub fn plot_study_dir_until(
    results_dir: &Path,
    font: Option<&Path>,
    stop: &dyn Fn() -> bool,
) -> Result<Vec<PathBuf>, PlotError> {
    let text = study_text_of(results_dir)?;
    let source = recorded_source(results_dir);
    let doc = Document::parse(&source, &text).map_err(PlotError::Spec)?;
    if doc.root().get("plot").is_none() {
        return Ok(Vec::new());
    }
    plot_run(results_dir, &doc, &doc, font, stop)
}

/// The study file a run recorded in its manifest (for messages), else its `designs.arrow`.
fn recorded_source(results_dir: &Path) -> PathBuf {
    crate::output::manifest::read_json(&results_dir.join("manifest.json"))
        .ok()
        .and_then(|m| m.pointer("/study/path")?.as_str().map(PathBuf::from))
        .unwrap_or_else(|| results_dir.join("designs.arrow"))
}

/// Like [`plot_study_dir`], with the `[[plot]]` tables of the study text `study` instead of the run's
/// own: to draw other plots of a finished run. The text may hold only `[[plot]]` tables (and a `name`
/// and `description` for the titles); the axes and speeds are the run's own. `source` is the study
/// file's path, for messages.
///
/// # Errors
///
/// As [`plot_study_dir`].
pub fn plot_study_text(
    results_dir: &Path,
    study: &str,
    source: &Path,
    font: Option<&Path>,
) -> Result<Vec<PathBuf>, PlotError> {
    let doc = Document::parse(source, study).map_err(PlotError::Spec)?;
    if doc.root().get("plot").is_none() {
        return Ok(Vec::new());
    }
    let own_text = study_text_of(results_dir)?;
    let own_doc =
        Document::parse(recorded_source(results_dir), &own_text).map_err(PlotError::Spec)?;
    plot_run(results_dir, &own_doc, &doc, font, &|| false)
}

/// Draws the `[[plot]]`s of `plots` from the run in `results_dir`, whose own study text is `own`.
fn plot_run(
    results_dir: &Path,
    own: &Document<'_>,
    plots: &Document<'_>,
    font: Option<&Path>,
    stop: &dyn Fn() -> bool,
) -> Result<Vec<PathBuf>, PlotError> {
    let table_path = results_dir.join("designs.arrow");
    // The run's own study: its name, speeds and axes, checked as a study load checks them (its bike
    // may be gone). A file of other plots may give its own name and description for the titles.
    let mut st = Outline::parse(own).map_err(PlotError::Spec)?;
    let root = plots.root();
    if let Some(name) = root.opt_str("name").map_err(PlotError::Spec)? {
        st.name = name.to_string();
    }
    if let Some(d) = root.opt_str("description").map_err(PlotError::Spec)? {
        st.description = Some(d.to_string());
    }
    // The table's columns: parameters between `design` and `status`, then the results.
    let file = std::fs::File::open(&table_path).map_err(|e| table_error(&table_path, e))?;
    let schema = arrow_ipc::reader::FileReader::try_new_buffered(file, None)
        .map_err(|e| table_error(&table_path, e))?
        .schema();
    let names: Vec<String> = schema.fields().iter().map(|f| f.name().clone()).collect();
    let params = crate::output::param_columns(&names)
        .ok_or_else(|| table_error(&table_path, "no `status` column: not a designs table"))?;
    let param_names: Vec<String> = names[params.clone()].to_vec();
    let result_names: Vec<String> = names[params.end..]
        .iter()
        .filter(|n| ResultColumn::named(n).is_some())
        .cloned()
        .collect();
    // A scatter draws any numeric column; the others (after the results: derived and sensitivity
    // columns) are named to it too.
    let extra_names: Vec<String> = schema.fields()[params.end..]
        .iter()
        .filter(|f| f.data_type().is_numeric() && ResultColumn::named(f.name()).is_none())
        .map(|f| f.name().clone())
        .collect();
    // The distinct values of the parameters, which only a surface or a map needs (a scatter of 10⁶
    // sampled designs should not sort them).
    let only_scatter = root
        .get("plot")
        .and_then(|p| p.as_table_array().ok())
        .is_some_and(|ts| {
            ts.iter().all(|t| {
                t.get("kind")
                    .is_some_and(|k| k.as_str().is_ok_and(|k| k == "scatter"))
            })
        });
    let values = if only_scatter {
        vec![Vec::new(); param_names.len()]
    } else {
        distinct_values(&table_path, &param_names)?
    };
    let params: Vec<PlotParam> = param_names
        .iter()
        .zip(values)
        .enumerate()
        .map(|(k, (n, values))| PlotParam {
            name: n.clone(),
            axis: st
                .axes
                .iter()
                .position(|a| a.contains(n))
                .unwrap_or(st.axes.len() + k),
            values: values.into(),
        })
        .collect();
    let results: Vec<&str> = result_names.iter().map(String::as_str).collect();
    let extra: Vec<&str> = extra_names.iter().map(String::as_str).collect();
    let specs = parse_plots_with(&root, &params, &results, &extra).map_err(PlotError::Spec)?;
    let out_dir = results_dir.join("plots");
    let mut written = Vec::new();
    for spec in &specs {
        if stop() {
            return Err(PlotError::Stopped {
                drawn: written.len(),
            });
        }
        if spec.kind == PlotKind::Scatter {
            // Only the columns drawn, and the count of stable intervals for the colours.
            let mut wanted: Vec<String> = Vec::new();
            let has = |n: &str| schema.index_of(n).is_ok();
            for n in [&spec.x, &spec.y]
                .into_iter()
                .chain(&spec.z)
                .map(String::as_str)
                .chain([col::stable_intervals])
            {
                if has(n) && !wanted.iter().any(|w| w == n) {
                    wanted.push(n.to_string());
                }
            }
            let mut table = read_table(&table_path, &wanted, &[])?;
            table.name = st.name.clone();
            table.description = st.description.clone();
            table.speeds = st.speeds;
            written.extend(draw(&table, std::slice::from_ref(spec), &out_dir, font)?);
            continue;
        }
        let mut wanted: Vec<String> = param_names.clone();
        for n in spec.z.iter().map(String::as_str).chain([
            col::stable_width,
            col::weave_speed,
            col::capsize_speed,
        ]) {
            let known = result_names.iter().chain(&extra_names).any(|r| r == n);
            if known && !wanted.iter().any(|w| w == n) {
                wanted.push(n.to_string());
            }
        }
        let mut table = read_table(&table_path, &wanted, &spec.at)?;
        table.name = st.name.clone();
        table.description = st.description.clone();
        table.speeds = st.speeds;
        written.extend(draw(&table, std::slice::from_ref(spec), &out_dir, font)?);
    }
    Ok(written)
}

/// The parameters whose axis points down (the benchmark's z axis, Meijaard et al. 2007: x forward, y
/// right, z down), which the study plots draw as heights, −z. The benchmark's other lengths (`w`, `c`,
/// `rR`, `rF`, `xB`, `xH`) and the component positions of bike files are not z coordinates.
pub const Z_DOWN: [&str; 2] = ["zB", "zH"];

/// Whether `name` is a parameter whose axis points down ([`Z_DOWN`]).
pub fn is_z_down(name: &str) -> bool {
    Z_DOWN.contains(&name)
}

/// The table and plots as drawn: every z-down parameter's column negated (a height, up), and the `at`
/// values of z-down parameters negated with it, so that they still select the rows they name.
fn as_heights(table: &ResultTable, specs: &[PlotSpec]) -> (ResultTable, Vec<PlotSpec>) {
    let mut t = table.clone();
    for c in t
        .columns
        .iter_mut()
        .filter(|c| c.param && is_z_down(&c.name))
    {
        for v in &mut c.values {
            *v = -*v;
        }
    }
    let specs = specs
        .iter()
        .map(|s| {
            let mut s = s.clone();
            for (p, v) in &mut s.at {
                if is_z_down(p) {
                    *v = -*v;
                }
            }
            s
        })
        .collect();
    (t, specs)
}

/// A readable axis label for a column: a description of the parameter or result and its unit.
pub fn column_label(name: &str, unit: &str, font: &Font) -> String {
    let pretty = pretty_name(name, font);
    let unit = unit.replace("^2", "²");
    if unit.is_empty() {
        pretty
    } else {
        format!("{pretty} ({unit})")
    }
}

/// The `at` values of a plot as text: "steer axis tilt λ = 18 deg, …".
pub(super) fn at_text(table: &ResultTable, spec: &PlotSpec, font: &Font) -> String {
    let parts: Vec<String> = spec
        .at
        .iter()
        .map(|(p, v)| {
            let u = unit_of(table, p).replace("^2", "²");
            let name = pretty_name(p, font);
            if u.is_empty() {
                format!("{name} = {}", style::sig4(*v))
            } else {
                format!("{name} = {} {u}", style::sig4(*v))
            }
        })
        .collect();
    parts.join(", ")
}

/// A readable name for a column: `c` is "trail c", `head_angle_deg` "head angle", `rider.mass` "rider
/// mass", `stable_width` "stable speed width".
pub(super) fn pretty_name(name: &str, font: &Font) -> String {
    let l = font.lambda();
    let base = name.strip_suffix("_deg").unwrap_or(name);
    let pretty: String = match base {
        "w" => "wheelbase w".into(),
        "c" => "trail c".into(),
        "lam" => format!("steer axis tilt {l}"),
        "g" => "gravity g".into(),
        "rR" => "rear wheel radius rR".into(),
        "rF" => "front wheel radius rF".into(),
        "mR" => "rear wheel mass mR".into(),
        "mF" => "front wheel mass mF".into(),
        "mB" => "rear body mass mB".into(),
        "mH" => "front frame mass mH".into(),
        "xB" => "rear body centre xB".into(),
        // z points down: these are drawn as heights (`as_heights`).
        "zB" => "height of rear body centre".into(),
        "xH" => "front frame centre xH".into(),
        "zH" => "height of front frame centre".into(),
        "head_angle" => "head angle".into(),
        other => match (ResultColumn::named(other), sensitivity_parts(other)) {
            (Some(c), _) => c.label.replace('λ', l),
            // A sensitivity column: `d_weave_speed_d_c` is "d(weave speed)/dc".
            (None, Some((of, by))) => {
                let of = ResultColumn::named(of).map_or(of.replace('_', " "), |c| c.label.into());
                format!("d({of})/d{}", by.replace("lam", l))
            }
            (None, None) => other.replace(['.', '_'], " "),
        },
    };
    pretty
}

/// The result and the parameter of a sensitivity column: `d_weave_speed_d_c` is (`weave_speed`, `c`).
fn sensitivity_parts(name: &str) -> Option<(&str, &str)> {
    crate::stability::COLUMN_PREFIXES.iter().find_map(|pre| {
        let by = name.strip_prefix(pre)?;
        let of = pre.strip_prefix("d_")?.strip_suffix("_d_")?;
        (!by.is_empty()).then_some((of, by))
    })
}

/// The unit of column `name` of `table` (empty when unknown).
pub(super) fn unit_of<'a>(table: &'a ResultTable, name: &str) -> &'a str {
    table.column(name).map_or("", |c| c.unit.as_str())
}

/// The default title and the subtitle of a study plot.
pub(super) fn titles(
    table: &ResultTable,
    spec: &PlotSpec,
    slice: &Slice,
    font: &Font,
    what: &str,
) -> (String, String) {
    let name = if table.name.is_empty() {
        "study"
    } else {
        &table.name
    };
    let title = spec
        .title
        .clone()
        .unwrap_or_else(|| format!("{name}: {what}"));
    let mut sub = vec![format!("{} × {} designs", slice.xs.len(), slice.ys.len())];
    push_at_and_speeds(&mut sub, table, spec, font);
    (title, sub.join("; "))
}

/// The subtitle's parts every slice shares: the fixed axes (`at …`) and the speed range.
pub(super) fn push_at_and_speeds(
    sub: &mut Vec<String>,
    table: &ResultTable,
    spec: &PlotSpec,
    font: &Font,
) {
    if !spec.at.is_empty() {
        sub.push(format!("at {}", at_text(table, spec, font)));
    }
    if let Some((a, b)) = table.speeds {
        sub.push(format!(
            "speeds {} to {} m/s",
            style::tick(a),
            style::tick(b)
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3 × 2 × 2 grid over `a` (3 values), `b` (2) and `c` (2), last axis fastest; `r` = a + 10 b +
    /// 100 c; the design with a = 2, b = 1, c = 0 is invalid.
    fn small() -> ResultTable {
        let mut a = Vec::new();
        let mut b = Vec::new();
        let mut c = Vec::new();
        let mut r = Vec::new();
        let mut status = Vec::new();
        for av in [0.0, 1.0, 2.0] {
            for bv in [0.0, 1.0] {
                for cv in [0.1, 0.30000000000000004] {
                    a.push(av);
                    b.push(bv);
                    c.push(cv);
                    let bad = av == 2.0 && bv == 1.0 && cv == 0.1;
                    r.push(if bad {
                        f64::NAN
                    } else {
                        av + 10.0 * bv + 100.0 * cv
                    });
                    status.push(if bad { Status::Invalid } else { Status::Ok });
                }
            }
        }
        let col = |name: &str, param: bool, values: Vec<f64>| TableColumn {
            name: name.into(),
            unit: "m".into(),
            param,
            values,
        };
        ResultTable {
            name: "small".into(),
            columns: vec![
                col("a", true, a),
                col("b", true, b),
                col("c", true, c),
                col("r", false, r),
            ],
            status,
            ..ResultTable::default()
        }
    }

    fn spec(x: &str, y: &str, at: &[(&str, f64)]) -> PlotSpec {
        PlotSpec {
            kind: PlotKind::Map,
            x: x.into(),
            y: y.into(),
            z: vec!["r".into()],
            group: None,
            levels: None,
            colormap: None,
            at: at.iter().map(|(p, v)| (p.to_string(), *v)).collect(),
            name: "t".into(),
            title: None,
            look: Default::default(),
            formats: vec![Format::Svg],
        }
    }

    #[test]
    fn a_slice_picks_the_rows_of_its_at_value() {
        let t = small();
        // c = 0.3 matches the column's 0.30000000000000004 (rounding); b = 1 is exact.
        let s = select(&t, &spec("a", "b", &[("c", 0.3)])).unwrap();
        assert_eq!(s.xs, vec![0.0, 1.0, 2.0]);
        assert_eq!(s.ys, vec![0.0, 1.0]);
        for j in 0..2 {
            for i in 0..3 {
                let r = s.row(i, j).unwrap();
                assert_eq!(t.columns[0].values[r], s.xs[i]);
                assert_eq!(t.columns[1].values[r], s.ys[j]);
                assert_eq!(t.columns[2].values[r], 0.30000000000000004);
            }
        }
        // Row-major with c fastest: (a, b, c) = (1, 1, 0.3) is row 1·4 + 1·2 + 1 = 7.
        assert_eq!(s.row(1, 1), Some(7));
        // Another slice along other axes: x = c, y = a at b = 1.
        let s = select(&t, &spec("c", "a", &[("b", 1.0)])).unwrap();
        assert_eq!(s.xs.len(), 2);
        assert_eq!(s.ys, vec![0.0, 1.0, 2.0]);
        // (c = 0.1, a = 2, b = 1) is the invalid design: row 2·4 + 1·2 + 0 = 10.
        assert_eq!(s.row(0, 2), Some(10));
        assert_eq!(t.status[10], Status::Invalid);
    }

    #[test]
    fn a_slice_needs_every_other_axis_fixed_and_values_on_the_axis() {
        let t = small();
        let e = select(&t, &spec("a", "b", &[])).unwrap_err().to_string();
        assert!(e.contains("they differ in `c`"), "{e}");
        let e = select(&t, &spec("a", "b", &[("c", 0.2)]))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("not a value") && e.contains("0.1 and 0.30000000000000004"),
            "{e}"
        );
        let e = select(&t, &spec("a", "nope", &[])).unwrap_err().to_string();
        assert!(e.contains("no column `nope`"), "{e}");
    }

    /// zB and zH point down: drawn as heights, their columns and `at` values negated, their labels
    /// "height of …"; other columns and `at` values are left as they are.
    #[test]
    fn z_down_parameters_are_drawn_as_heights() {
        let mut t = small();
        t.columns[0].name = "zH".into();
        let s = spec("zH", "b", &[("zH", -0.5), ("mH", 4.0)]);
        let (h, specs) = super::as_heights(&t, std::slice::from_ref(&s));
        let neg: Vec<f64> = t.columns[0].values.iter().map(|v| -v).collect();
        assert_eq!(h.columns[0].values, neg);
        let bits = |t: &ResultTable| -> Vec<Vec<u64>> {
            t.columns[1..]
                .iter()
                .map(|c| c.values.iter().map(|v| v.to_bits()).collect())
                .collect()
        };
        assert_eq!(bits(&h), bits(&t));
        assert_eq!(
            specs[0].at,
            vec![("zH".to_string(), 0.5), ("mH".to_string(), 4.0)]
        );
        let font = Font::load(None).unwrap();
        assert_eq!(
            super::column_label("zH", "m", &font),
            "height of front frame centre (m)"
        );
        assert_eq!(
            super::column_label("zB", "m", &font),
            "height of rear body centre (m)"
        );
        assert!(super::is_z_down("zB") && !super::is_z_down("xH") && !super::is_z_down("z"));
    }

    #[test]
    fn labels_have_units() {
        let font = Font::load(None).unwrap();
        assert_eq!(
            column_label("head_angle_deg", "deg", &font),
            "head angle (deg)"
        );
        assert_eq!(
            column_label("lam_deg", "deg", &font),
            "steer axis tilt λ (deg)"
        );
        assert_eq!(column_label("rider.mass", "kg", &font), "rider mass (kg)");
        assert_eq!(column_label("IBxx", "kg m^2", &font), "IBxx (kg m²)");
    }

    #[test]
    fn cell_edges_are_midpoints() {
        assert_eq!(map::cell_edges(&[0.0, 1.0, 3.0]), vec![-0.5, 0.5, 2.0, 4.0]);
    }
}
