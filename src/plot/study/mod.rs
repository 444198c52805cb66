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
//!   capsize solid and weave as mesh, as JBike6Batch drew them. Cells with a missing value (no crossing
//!   in the speed range, an invalid or failed design) are left out. The view is from the corner where
//!   the solid surface is lowest (by a fitted plane), so it rises away from the reader; grids finer
//!   than 80 nodes a side are drawn on every s-th node (and the last), grid lines on about 24.
//! - `kind = "map"`: a heat map of `z` (one column, default `stable_width`) over x and y, the stable
//!   region (`stable_width > 0`) outlined in black, and contour lines of the weave speed (blue, solid)
//!   and the capsize speed (vermillion, dashed) labelled with their values (m/s).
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

mod map;
mod surface;
mod table;

use super::font::Font;
use super::style;
use super::{Format, PlotError, render};
use crate::analysis::{ResultColumn, Status};
use crate::doc::{DocError, Document, Table, closest};
use map::MapFigure;
use std::path::{Path, PathBuf};
use surface::SurfaceFigure;
use table::{distinct_values, read_table, study_text, study_text_of, table_error};

/// What a study plot draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotKind {
    /// A 3-D surface of result columns over two varied parameters (JBike6Batch).
    Surface,
    /// A heat map of one result column over two varied parameters, with the stable region outlined
    /// and weave and capsize contours.
    Map,
}

impl PlotKind {
    /// The `kind` of a `[[plot]]` table: `surface` or `map`.
    pub fn as_str(self) -> &'static str {
        match self {
            PlotKind::Surface => "surface",
            PlotKind::Map => "map",
        }
    }
}

/// One `[[plot]]` of a study, checked against its parameters and result columns.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSpec {
    /// What is drawn.
    pub kind: PlotKind,
    /// The varied parameter along the horizontal axis (column name).
    pub x: String,
    /// The varied parameter along the other axis (the depth axis of a surface).
    pub y: String,
    /// The result columns drawn: a surface's solid one, then its mesh one (one or two); a map's one.
    pub z: Vec<String>,
    /// The slice: a value (an axis value, see the module documentation) for one parameter of each axis
    /// other than x's and y's.
    pub at: Vec<(String, f64)>,
    /// The file name, without extension.
    pub name: String,
    /// The title; `None`: the study name and what is drawn.
    pub title: Option<String>,
    /// The formats written (`png`, `svg`).
    pub formats: Vec<Format>,
}

/// A varied parameter, as [`parse_plots`] needs it to check a `[[plot]]`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotParam {
    /// Its column name (as in the study's `param`).
    pub name: String,
    /// The index of the axis that varies it (parameters varied together share it).
    pub axis: usize,
    /// The distinct values on the axis, ascending.
    pub values: Vec<f64>,
}

/// The varied parameters of a study's axes, for [`parse_plots`] (every value of every axis is
/// computed: keep axes of plotted studies to sizes that fit in memory).
pub fn plot_params(axes: &[crate::study::Axis]) -> Vec<PlotParam> {
    let mut out = Vec::new();
    for (a, axis) in axes.iter().enumerate() {
        for (j, p) in axis.params.iter().enumerate() {
            let values: Vec<f64> = (0..axis.len()).map(|i| axis.grid.value(j, i)).collect();
            out.push(PlotParam {
                name: p.name.clone(),
                axis: a,
                values: distinct(values),
            });
        }
    }
    out
}

/// The distinct finite values of `v`, ascending.
pub(super) fn distinct(mut v: Vec<f64>) -> Vec<f64> {
    v.retain(|x| x.is_finite());
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// The keys of a `[[plot]]` table.
const PLOT_KEYS: [&str; 8] = ["kind", "x", "y", "z", "at", "name", "title", "formats"];

/// The tolerance for matching an `at` value to an axis value: 1e-9 of the axis span (or of the value,
/// for a one-value axis).
fn tolerance(values: &[f64]) -> f64 {
    let span = match (values.first(), values.last()) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    };
    if span > 0.0 {
        1e-9 * span
    } else {
        1e-12 * values.first().map_or(1.0, |v| v.abs().max(1.0))
    }
}

/// The axis value matching `v` (see the module documentation), or the nearest values below and above.
fn snap(values: &[f64], v: f64) -> Result<f64, (Option<f64>, Option<f64>)> {
    let tol = tolerance(values);
    let i = values.partition_point(|&a| a < v);
    let below = i.checked_sub(1).map(|k| values[k]);
    let above = values.get(i).copied();
    let best = [below, above]
        .into_iter()
        .flatten()
        .min_by(|a, b| (a - v).abs().total_cmp(&(b - v).abs()));
    match best {
        Some(b) if (b - v).abs() <= tol => Ok(b),
        _ => Err((below, above)),
    }
}

/// A short list of axis values for messages: all of up to 8, else the first three, "…", the last two.
fn value_list(values: &[f64]) -> String {
    let f = |x: &f64| format!("{x}");
    if values.len() <= 8 {
        values.iter().map(f).collect::<Vec<_>>().join(", ")
    } else {
        let n = values.len();
        format!(
            "{}, …, {} ({n} values)",
            values[..3].iter().map(f).collect::<Vec<_>>().join(", "),
            values[n - 2..].iter().map(f).collect::<Vec<_>>().join(", ")
        )
    }
}

/// The study's `[[plot]]` tables, checked: `params` are the varied parameters (with their axes and
/// values, [`plot_params`]) and `results` the result columns the study writes
/// ([`crate::output::ResultColumn::of`]). No `plot` key: no plots.
///
/// # Errors
///
/// A [`DocError`] with the file, line, key, value and the rule broken: an unknown key (with the closest
/// valid one), a `kind` other than `surface` or `map`, an `x` or `y` that is not a varied parameter, `x`
/// and `y` on one axis, a `z` that is not a result column of the study, an `at` naming something other
/// than a varied parameter of another axis or a value not on its axis, an axis left unfixed, a bad
/// `name` or `formats`, two plots with one name.
pub fn parse_plots(
    root: &Table<'_, '_>,
    params: &[PlotParam],
    results: &[&str],
) -> Result<Vec<PlotSpec>, DocError> {
    let Some(item) = root.get("plot") else {
        return Ok(Vec::new());
    };
    if matches!(item.value(), toml::de::DeValue::Table(_)) {
        return Err(item.error("write each plot as a `[[plot]]` table (two brackets)"));
    }
    let names: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
    let param_list = names.join(", ");
    let find = |n: &str| params.iter().find(|p| p.name == n);
    let mut specs: Vec<PlotSpec> = Vec::new();
    for t in item.as_table_array()? {
        t.check_keys(&PLOT_KEYS)?;
        let kind_item = t.require("kind")?;
        let kind = match kind_item.as_str()? {
            "surface" => PlotKind::Surface,
            "map" => PlotKind::Map,
            other => {
                let hint = closest(other, ["surface", "map"])
                    .map(|s| format!("; did you mean `{s}`?"))
                    .unwrap_or_default();
                return Err(kind_item.error(format!("must be \"surface\" or \"map\"{hint}")));
            }
        };
        // x and y: varied parameters of two different axes.
        let mut xy: Vec<&PlotParam> = Vec::with_capacity(2);
        for key in ["x", "y"] {
            let it = t.require(key)?;
            let n = it.as_str()?;
            let Some(p) = find(n) else {
                let rule = if results.contains(&n) {
                    format!(
                        "is a result column; `{key}` must be a varied parameter of the study (one of: {param_list})"
                    )
                } else {
                    let hint = closest(n, names.iter().copied())
                        .map(|s| format!("did you mean `{s}`? "))
                        .unwrap_or_default();
                    format!("not a varied parameter of the study ({hint}varied: {param_list})")
                };
                return Err(it.error(rule));
            };
            if p.values.len() < 2 {
                return Err(it.error(format!(
                    "`{n}` has only one value in this study; a {} needs at least 2 along `{key}`",
                    kind.as_str()
                )));
            }
            if let Some(x) = xy.first() {
                if x.name == p.name {
                    return Err(it.error("must differ from `x`"));
                }
                if x.axis == p.axis {
                    return Err(it.error(format!(
                        "`{}` and `{n}` are varied together by one axis, so they span no surface; \
                         pick parameters of two different axes",
                        x.name
                    )));
                }
            }
            xy.push(p);
        }
        let (px, py) = (xy[0], xy[1]);
        // z: result columns.
        let z: Vec<String> = match t.get("z") {
            None => match kind {
                PlotKind::Surface => vec!["capsize_speed".into(), "weave_speed".into()],
                PlotKind::Map => vec!["stable_width".into()],
            },
            Some(it) => {
                let zs: Vec<&str> = match it.value() {
                    toml::de::DeValue::String(_) => vec![it.as_str()?],
                    _ => it.as_str_array()?,
                };
                let most = match kind {
                    PlotKind::Surface => 2,
                    PlotKind::Map => 1,
                };
                if zs.is_empty() || zs.len() > most {
                    return Err(it.error(match kind {
                        PlotKind::Surface => {
                            "a surface takes one or two result columns: the solid surface, then the mesh"
                        }
                        PlotKind::Map => "a map takes one result column",
                    }));
                }
                for n in &zs {
                    if !results.contains(n) {
                        let hint = closest(n, results.iter().copied())
                            .map(|s| format!("did you mean `{s}`? "))
                            .unwrap_or_default();
                        let what = if find(n).is_some() {
                            "is a varied parameter; `z` must be a result column".to_string()
                        } else {
                            "not a result column of this study".to_string()
                        };
                        return Err(it.error(format!(
                            "`{n}` {what} ({hint}results: {})",
                            results.join(", ")
                        )));
                    }
                }
                if zs.len() == 2 && zs[0] == zs[1] {
                    return Err(it.error("the two columns must differ"));
                }
                zs.into_iter().map(str::to_string).collect()
            }
        };
        // at: one value for each other axis.
        let mut at: Vec<(String, f64)> = Vec::new();
        let mut fixed_axes: Vec<usize> = Vec::new();
        if let Some(it) = t.get("at") {
            let at_t = it.as_table()?;
            for (k, line) in at_t.keys() {
                let Some(p) = find(k) else {
                    return Err(DocError::UnknownKey {
                        location: at_t.doc().location(Some(line)),
                        key: at_t.path_of(k),
                        suggestion: closest(k, names.iter().copied()).map(str::to_string),
                    });
                };
                let vi = at_t.require(k)?;
                let v = vi.as_f64()?;
                if p.axis == px.axis || p.axis == py.axis {
                    let which = if p.axis == px.axis { "x" } else { "y" };
                    return Err(vi.error(format!(
                        "`{k}` is varied by the axis of `{which}` (`{}`), which the plot spans; `at` fixes the other axes",
                        if which == "x" { &px.name } else { &py.name }
                    )));
                }
                if fixed_axes.contains(&p.axis) {
                    return Err(vi.error(format!(
                        "`{k}` is varied together with another parameter of `at`; give one of them"
                    )));
                }
                let v = snap(&p.values, v).map_err(|(lo, hi)| {
                    let near = match (lo, hi) {
                        (Some(a), Some(b)) => format!("the nearest are {a} and {b}"),
                        (Some(a), None) | (None, Some(a)) => format!("the nearest is {a}"),
                        (None, None) => "the axis has no values".to_string(),
                    };
                    vi.error(format!(
                        "not a value of the axis of `{k}` ({near}; the axis: {})",
                        value_list(&p.values)
                    ))
                })?;
                fixed_axes.push(p.axis);
                at.push((k.to_string(), v));
            }
        }
        let mut loose: Vec<&PlotParam> = Vec::new();
        for p in params {
            let axis_done = p.axis == px.axis
                || p.axis == py.axis
                || fixed_axes.contains(&p.axis)
                || loose.iter().any(|q| q.axis == p.axis);
            if !axis_done && p.values.len() > 1 {
                loose.push(p);
            }
        }
        if let Some(p) = loose.first() {
            let example = p.values[p.values.len() / 2];
            return Err(t.missing(
                "at",
                &format!(
                    ": the study also varies `{}` ({}); pick the slice, e.g. at = {{ {} = {example} }}",
                    p.name,
                    value_list(&p.values),
                    p.name
                ),
            ));
        }
        // Name, title, formats.
        let name = match t.get("name") {
            Some(it) => {
                let n = it.as_str()?;
                let ok = !n.is_empty()
                    && n.len() <= 100
                    && !n.starts_with('.')
                    && n.chars()
                        .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
                if !ok {
                    return Err(it.error(
                        "a plot name is a file name without extension: 1 to 100 letters, digits, `-`, `_` or `.`, not starting with `.`",
                    ));
                }
                n.to_string()
            }
            None => default_name(kind, &px.name, &py.name, &z, &at),
        };
        let title = t.opt_str("title")?.map(str::to_string);
        let formats = match t.get("formats") {
            None => vec![Format::Png, Format::Svg],
            Some(it) => {
                let fs = it.as_str_array()?;
                if fs.is_empty() {
                    return Err(it.error("must name at least one format (\"png\", \"svg\")"));
                }
                let mut out = Vec::new();
                for f in fs {
                    let fmt = match f {
                        "png" => Format::Png,
                        "svg" => Format::Svg,
                        _ => return Err(it.error(format!("`{f}` is not \"png\" or \"svg\""))),
                    };
                    if out.contains(&fmt) {
                        return Err(it.error(format!("`{f}` is named twice")));
                    }
                    out.push(fmt);
                }
                out
            }
        };
        if specs.iter().any(|s| s.name == name) {
            let rule =
                format!("two plots would be written to `{name}`: give this one another `name`");
            return Err(match t.get("name") {
                Some(it) => it.error(rule),
                None => kind_item.error(rule),
            });
        }
        specs.push(PlotSpec {
            kind,
            x: px.name.clone(),
            y: py.name.clone(),
            z,
            at,
            name,
            title,
            formats,
        });
    }
    Ok(specs)
}

/// `surface-<x>-<y>` or `map-<z>-<x>-<y>`, then `-<param>-<value>` for each `at`.
fn default_name(kind: PlotKind, x: &str, y: &str, z: &[String], at: &[(String, f64)]) -> String {
    let mut n = match kind {
        PlotKind::Surface => format!("surface-{x}-{y}"),
        PlotKind::Map => format!("map-{}-{x}-{y}", z.first().map_or("", String::as_str)),
    };
    for (p, v) in at {
        // The axis value to 10 significant digits: `1.02`, not `1.0200000000000002`.
        let short: f64 = format!("{v:.9e}").parse().unwrap_or(*v);
        n.push_str(&format!("-{p}-{short}"));
    }
    n.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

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

fn slice_error(spec: &PlotSpec, reason: String) -> PlotError {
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
/// `font` (or one of [`super::FONT_SEARCH_PATHS`]); returns the files written, in order.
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
    let slices: Vec<Slice> = specs
        .iter()
        .map(|s| select(table, s))
        .collect::<Result<_, _>>()?;
    std::fs::create_dir_all(out_dir).map_err(|e| PlotError::Draw {
        path: out_dir.to_path_buf(),
        reason: e.to_string(),
    })?;
    let mut written = Vec::new();
    for (spec, slice) in specs.iter().zip(&slices) {
        for f in &spec.formats {
            let ext = match f {
                Format::Png => "png",
                Format::Svg => "svg",
            };
            let path = out_dir.join(format!("{}.{ext}", spec.name));
            match spec.kind {
                PlotKind::Surface => render(
                    &SurfaceFigure {
                        table,
                        spec,
                        slice,
                        font: &font,
                    },
                    &path,
                    (1200, 900),
                )?,
                PlotKind::Map => render(
                    &MapFigure {
                        table,
                        spec,
                        slice,
                        font: &font,
                    },
                    &path,
                    (1200, 900),
                )?,
            };
            written.push(path);
        }
    }
    Ok(written)
}

/// Redraws every `[[plot]]` of a finished run in `results_dir` (the folder `whipple run` wrote: its
/// `designs.arrow`, whose schema metadata holds the study text) into `results_dir/plots/`, with the
/// font file `font` (or one of [`super::FONT_SEARCH_PATHS`]). Returns the files written; none when the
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
    let text = study_text_of(results_dir)?;
    // Messages name the study file the run recorded, when the manifest says which.
    let source = std::fs::read_to_string(results_dir.join("manifest.json"))
        .ok()
        .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok())
        .and_then(|m| m.pointer("/study/path")?.as_str().map(PathBuf::from))
        .unwrap_or_else(|| results_dir.join("designs.arrow"));
    plot_study_text(results_dir, &text, &source, font)
}

/// Like [`plot_study_dir`], with the `[[plot]]` tables (and the name, description and speed range) of
/// the study text `study` instead of the run's own: to draw other plots of a finished run. The text's
/// axes must be those of the run; `source` is the study file's path, for messages.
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
    let table_path = results_dir.join("designs.arrow");
    let doc = Document::parse(source, study).map_err(PlotError::Spec)?;
    if doc.root().get("plot").is_none() {
        return Ok(Vec::new());
    }
    let st = study_text(&doc);
    // The table's columns: parameters between `design` and `status`, then the results.
    let file = std::fs::File::open(&table_path).map_err(|e| table_error(&table_path, e))?;
    let schema = arrow_ipc::reader::FileReader::try_new_buffered(file, None)
        .map_err(|e| table_error(&table_path, e))?
        .schema();
    let status_at = schema
        .index_of("status")
        .map_err(|_| table_error(&table_path, "no `status` column: not a designs table"))?;
    let param_names: Vec<String> = schema.fields()[1..status_at]
        .iter()
        .map(|f| f.name().clone())
        .collect();
    let result_names: Vec<String> = schema.fields()[status_at..]
        .iter()
        .map(|f| f.name().clone())
        .filter(|n| ResultColumn::named(n).is_some())
        .collect();
    let values = distinct_values(&table_path, &param_names)?;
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
            values,
        })
        .collect();
    let results: Vec<&str> = result_names.iter().map(String::as_str).collect();
    let specs = parse_plots(&doc.root(), &params, &results).map_err(PlotError::Spec)?;
    let out_dir = results_dir.join("plots");
    let mut written = Vec::new();
    for spec in &specs {
        let mut wanted: Vec<String> = param_names.clone();
        for n in spec.z.iter().map(String::as_str).chain([
            "stable_width",
            "weave_speed",
            "capsize_speed",
        ]) {
            if result_names.iter().any(|r| r == n) && !wanted.iter().any(|w| w == n) {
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

/// A readable name for a column: `c` is "trail c", `head_angle_deg` "head angle", `rider.mass` "rider
/// mass", `stable_width` "stable speed width".
fn pretty_name(name: &str, font: &Font) -> String {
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
        "zB" => "rear body centre zB".into(),
        "xH" => "front frame centre xH".into(),
        "zH" => "front frame centre zH".into(),
        "head_angle" => "head angle".into(),
        "weave_speed" => "weave speed".into(),
        "capsize_speed" => "capsize speed".into(),
        "stable_width" => "stable speed width".into(),
        "stable_from" => "lowest stable speed".into(),
        "stable_to" => "highest stable speed".into(),
        "stable_intervals" => "stable speed intervals".into(),
        "max_stability" => format!("max stability (min of max Re {l})"),
        "max_stability_speed" => "speed of max stability".into(),
        "weave_frequency" => "weave frequency".into(),
        "double_root_speed" => "double-root speed".into(),
        "bounded_from" => "bounded from".into(),
        "bounded_to" => "bounded to".into(),
        other => other.replace(['.', '_'], " "),
    };
    pretty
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
    if !spec.at.is_empty() {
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
        sub.push(format!("at {}", parts.join(", ")));
    }
    if let Some((a, b)) = table.speeds {
        sub.push(format!(
            "speeds {} to {} m/s",
            style::tick(a),
            style::tick(b)
        ));
    }
    (title, sub.join("; "))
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
            at: at.iter().map(|(p, v)| (p.to_string(), *v)).collect(),
            name: "t".into(),
            title: None,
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

    fn params() -> Vec<PlotParam> {
        vec![
            PlotParam {
                name: "wheelbase".into(),
                axis: 0,
                values: vec![0.9, 1.0, 1.1000000000000003, 1.2],
            },
            PlotParam {
                name: "trail".into(),
                axis: 1,
                values: vec![0.0, 0.05, 0.1],
            },
            PlotParam {
                name: "head_angle_deg".into(),
                axis: 2,
                values: vec![68.0, 71.0, 74.0],
            },
            PlotParam {
                name: "rider.mass".into(),
                axis: 2,
                values: vec![60.0, 80.0, 100.0],
            },
        ]
    }

    const RESULTS: [&str; 4] = [
        "weave_speed",
        "capsize_speed",
        "stable_width",
        "stable_intervals",
    ];

    fn parse(text: &str) -> Result<Vec<PlotSpec>, DocError> {
        let doc = Document::parse("s.toml", text).unwrap();
        parse_plots(&doc.root(), &params(), &RESULTS)
    }

    #[test]
    fn plot_tables_parse_with_defaults() {
        let specs = parse(
            "[[plot]]\nkind = \"surface\"\nx = \"trail\"\ny = \"wheelbase\"\nat = { head_angle_deg = 71 }\n\
             [[plot]]\nkind = \"map\"\nx = \"wheelbase\"\ny = \"head_angle_deg\"\nat = { trail = 0.05 }\nformats = [\"svg\"]\n\
             [[plot]]\nkind = \"map\"\nx = \"trail\"\ny = \"wheelbase\"\nz = \"weave_speed\"\nat = { \"rider.mass\" = 80 }\nname = \"w\"\n",
        )
        .unwrap();
        assert_eq!(specs.len(), 3);
        assert_eq!(specs[0].z, ["capsize_speed", "weave_speed"]);
        assert_eq!(specs[0].at, [("head_angle_deg".to_string(), 71.0)]);
        assert_eq!(specs[0].name, "surface-trail-wheelbase-head_angle_deg-71");
        assert_eq!(specs[0].formats, [Format::Png, Format::Svg]);
        assert_eq!(specs[1].z, ["stable_width"]);
        assert_eq!(specs[1].formats, [Format::Svg]);
        assert_eq!(
            specs[1].name,
            "map-stable_width-wheelbase-head_angle_deg-trail-0.05"
        );
        assert_eq!(specs[2].name, "w");
        // No [[plot]]: nothing.
        assert!(parse("name = \"x\"\n").unwrap().is_empty());
        // An at value is matched to the axis value it rounds to; the file name has the short form.
        let s = parse("[[plot]]\nkind = \"map\"\nx = \"trail\"\ny = \"head_angle_deg\"\nat = { wheelbase = 1.1 }\n")
            .unwrap();
        assert_eq!(s[0].at[0].1, 1.1000000000000003);
        assert_eq!(
            s[0].name,
            "map-stable_width-trail-head_angle_deg-wheelbase-1.1"
        );
    }

    #[track_caller]
    fn fails(text: &str, want: &[&str]) {
        let e = parse(text).unwrap_err().to_string();
        for w in want {
            assert!(e.contains(w), "{e}\n lacks {w:?}");
        }
    }

    #[test]
    fn bad_plot_tables_say_where_and_why() {
        let head = "[[plot]]\nkind = \"map\"\n";
        fails(
            "[[plot]]\nkind = \"mpa\"\nx = \"trail\"\ny = \"wheelbase\"\n",
            &["s.toml:2", "plot[0].kind", "\"mpa\"", "did you mean `map`"],
        );
        fails(
            &format!("{head}x = \"trial\"\ny = \"wheelbase\"\n"),
            &["s.toml:3", "plot[0].x", "did you mean `trail`"],
        );
        fails(
            &format!("{head}x = \"weave_speed\"\ny = \"wheelbase\"\n"),
            &["is a result column"],
        );
        fails(
            &format!("{head}x = \"trail\"\ny = \"wheelbase\"\n"),
            &["s.toml:1", "missing key `plot[0].at`", "head_angle_deg"],
        );
        fails(
            &format!("{head}x = \"head_angle_deg\"\ny = \"rider.mass\"\n"),
            &["varied together by one axis"],
        );
        fails(
            &format!(
                "{head}x = \"trail\"\ny = \"wheelbase\"\nz = \"weave_sped\"\nat = {{ head_angle_deg = 71 }}\n"
            ),
            &["plot[0].z", "did you mean `weave_speed`"],
        );
        fails(
            &format!("{head}x = \"trail\"\ny = \"wheelbase\"\nat = {{ head_angle_deg = 70 }}\n"),
            &[
                "s.toml:5",
                "plot[0].at.head_angle_deg",
                "not a value",
                "68 and 71",
            ],
        );
        fails(
            &format!("{head}x = \"trail\"\ny = \"wheelbase\"\nat = {{ head_angel_deg = 71 }}\n"),
            &[
                "unknown key `plot[0].at.head_angel_deg`",
                "did you mean `head_angle_deg`",
            ],
        );
        fails(
            &format!("{head}x = \"trail\"\ny = \"wheelbase\"\nat = {{ trail = 0.05 }}\n"),
            &["the axis of `x`"],
        );
        fails(
            &format!(
                "{head}x = \"trail\"\ny = \"wheelbase\"\nat = {{ head_angle_deg = 71 }}\ncolour = 1\n"
            ),
            &["unknown key `plot[0].colour`"],
        );
        fails(
            &format!(
                "{head}x = \"trail\"\ny = \"wheelbase\"\nat = {{ head_angle_deg = 71 }}\nformats = [\"jpg\"]\n"
            ),
            &["`jpg` is not"],
        );
        fails(
            &format!(
                "{head}x = \"trail\"\ny = \"wheelbase\"\nat = {{ head_angle_deg = 71 }}\n{head}x = \"trail\"\ny = \"wheelbase\"\nat = {{ head_angle_deg = 71 }}\n"
            ),
            &["two plots would be written"],
        );
        fails("[plot]\nkind = \"map\"\n", &["two brackets"]);
    }

    #[test]
    fn labels_have_units() {
        if !FONT_OK.with(|f| *f) {
            return;
        }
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

    thread_local! {
        static FONT_OK: bool = super::super::FONT_SEARCH_PATHS
            .iter()
            .any(|p| Path::new(p).is_file());
    }

    #[test]
    fn a_loaded_study_gives_the_plot_params_of_its_axes() {
        use crate::study::{Limits, Study};
        let text = "name = \"t\"\nbike = \"../bikes/benchmark.toml\"\n\
                    [[axis]]\nparam = \"c\"\nlinspace = { from = 0.0, to = 0.1, count = 11 }\n\
                    [[axis]]\nparams = [\"mH\", \"xH\"]\nvalues = [[2.0, 0.8], [4.0, 0.9]]\n\
                    [[axis]]\nparam = \"lam_deg\"\nrange = { from = 10.0, to = 30.0, step = 10.0 }\n";
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/t.toml");
        let study = Study::from_toml_str(text, &path, Limits::default()).unwrap();
        let params = plot_params(&study.axes);
        let names: Vec<(&str, usize, usize)> = params
            .iter()
            .map(|p| (p.name.as_str(), p.axis, p.values.len()))
            .collect();
        assert_eq!(
            names,
            [("c", 0, 11), ("mH", 1, 2), ("xH", 1, 2), ("lam_deg", 2, 3)]
        );
        let results: Vec<&str> = ResultColumn::of(&study.analysis)
            .into_iter()
            .map(|c| c.name)
            .collect();
        let plots = "[[plot]]\nkind = \"map\"\nx = \"c\"\ny = \"lam_deg\"\nat = { xH = 0.9 }\n";
        let doc = Document::parse("p.toml", plots).unwrap();
        let specs = parse_plots(&doc.root(), &params, &results).unwrap();
        assert_eq!(specs[0].at, [("xH".to_string(), 0.9)]);
        // c = 0.07 of the linspace is 0.07 up to rounding.
        let plots =
            "[[plot]]\nkind = \"surface\"\nx = \"mH\"\ny = \"lam_deg\"\nat = { c = 0.07 }\n";
        let doc = Document::parse("p.toml", plots).unwrap();
        let specs = parse_plots(&doc.root(), &params, &results).unwrap();
        assert!((specs[0].at[0].1 - 0.07).abs() < 1e-15);
    }

    #[test]
    fn cell_edges_are_midpoints() {
        assert_eq!(map::cell_edges(&[0.0, 1.0, 3.0]), vec![-0.5, 0.5, 2.0, 4.0]);
    }
}
