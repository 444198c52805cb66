//! The types of the `[[plot]]` tables, below the parsers of each kind (`plot.rs`, `line.rs`,
//! `scatter.rs`, `map_options.rs`): [`PlotKind`], [`PlotSpec`], [`ImageFormat`], [`Colormap`], the
//! varied parameters as a plot sees them ([`PlotParam`], [`AxisValues`], [`plot_params`]), the
//! matching of an `at` value to an axis value ([`snap`], see `plot.rs`), and the keys every kind
//! shares: `name`, `title`, `formats` ([`parse_files`], [`default_name`]).

use crate::doc::{DocError, Table};

use super::{Axis, Grid};

/// A picture file format: `png`, `svg` or `pdf` (in `[[plot]] formats`, and chosen by the extension of
/// `whipple plot --out`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// Portable Network Graphics (`.png`), a bitmap.
    Png,
    /// Scalable Vector Graphics (`.svg`); its text stays text (font family: the font file's name,
    /// then `sans-serif`).
    Svg,
    /// Portable Document Format (`.pdf`), vector: the SVG converted, its text set in the same font
    /// (embedded, subset).
    Pdf,
}

/// What a study plot draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotKind {
    /// A 3-D surface of result columns over two varied parameters (JBike6Batch).
    Surface,
    /// A heat map of one result column over two varied parameters, with the stable region outlined
    /// and weave and capsize contours.
    Map,
    /// Every design as a point: any two numeric columns of the designs table, coloured by stability
    /// or by a third column (the picture of a sampled study, which has no grid).
    Scatter,
    /// Result or derived columns against one varied parameter, the other axes fixed (one line per
    /// value of a `group` axis), gaps where a value is missing (`line.rs`).
    Line,
}

impl PlotKind {
    /// The `kind` of a `[[plot]]` table: `surface` or `map`.
    pub fn as_str(self) -> &'static str {
        match self {
            PlotKind::Surface => "surface",
            PlotKind::Map => "map",
            PlotKind::Scatter => "scatter",
            PlotKind::Line => "line",
        }
    }
}

/// One `[[plot]]` of a study, checked against its parameters and result columns.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSpec {
    /// What is drawn.
    pub kind: PlotKind,
    /// The varied parameter along the horizontal axis (column name; a scatter's: any numeric column).
    pub x: String,
    /// The varied parameter along the other axis (the depth axis of a surface); a line's: empty.
    pub y: String,
    /// The result columns drawn: a surface's solid one, then its mesh one (one or two); a map's one;
    /// a scatter's colour column, or none (coloured by stability); a line's `y` columns.
    pub z: Vec<String>,
    /// A line's `group`: the varied parameter with one line per value (`None`: one line per column).
    pub group: Option<String>,
    /// A map's contour levels of its weave and capsize contours (`None`: round levels chosen).
    pub levels: Option<Vec<f64>>,
    /// A map's colour scale (`None`: by the column: green for unsigned, diverging for signed).
    pub colormap: Option<Colormap>,
    /// The slice: a value (an axis value, see the module documentation) for one parameter of each axis
    /// other than x's and y's.
    pub at: Vec<(String, f64)>,
    /// The file name, without extension.
    pub name: String,
    /// The title; `None`: the study name and what is drawn.
    pub title: Option<String>,
    /// The formats written (`png`, `svg`).
    pub formats: Vec<ImageFormat>,
    /// The page: `size`, `dpi`, `font_size`, `line_width`, `style`, and `title` (a string, or `false`
    /// for none).
    pub look: super::look::Look,
}

/// A varied parameter, as [`parse_plots`](super::plot::parse_plots) needs it to check a `[[plot]]`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotParam {
    /// Its column name (as in the study's `param`).
    pub name: String,
    /// The index of the axis that varies it (parameters varied together share it).
    pub axis: usize,
    /// The distinct values on the axis, ascending.
    pub values: AxisValues,
}

/// Axes with at most this many values are listed by [`plot_params`]; longer generated ones are
/// searched by index, so that loading a study costs nothing proportional to an axis's length.
const LISTED_VALUES: u64 = 1 << 16;

/// The values of a varied parameter, ascending: listed, or (a long generated axis) computed from
/// their index when asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum AxisValues {
    /// The distinct finite values, ascending.
    List(Vec<f64>),
    /// Parameter `j` of a generated (monotone) grid: `linspace`, `logspace` or `range`.
    Grid {
        /// The axis's grid.
        grid: Grid,
        /// Which of its parameters.
        j: usize,
    },
}

impl From<Vec<f64>> for AxisValues {
    fn from(values: Vec<f64>) -> AxisValues {
        AxisValues::List(values)
    }
}

impl AxisValues {
    /// The number of distinct values (of a long generated grid: its length, or 1 when it starts and
    /// ends at one value).
    pub fn len(&self) -> usize {
        match self {
            AxisValues::List(v) => v.len(),
            AxisValues::Grid { grid, j } => {
                let n = grid.len();
                if grid.value(*j, 0) == grid.value(*j, n - 1) {
                    1
                } else {
                    n as usize
                }
            }
        }
    }

    /// Whether there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The `i`-th value in ascending order (`i < len`).
    pub(super) fn at(&self, i: usize) -> f64 {
        match self {
            AxisValues::List(v) => v[i],
            AxisValues::Grid { grid, j } => {
                let n = grid.len();
                let i = i as u64;
                if grid.value(*j, 0) <= grid.value(*j, n - 1) {
                    grid.value(*j, i)
                } else {
                    grid.value(*j, n - 1 - i)
                }
            }
        }
    }

    /// The axis value nearest `v`, when `v` lies within the axis's values (up to rounding); else the
    /// nearest value below and above (one of them `None`).
    pub(super) fn nearest(&self, v: f64) -> Result<f64, (Option<f64>, Option<f64>)> {
        match self.snap(v) {
            Ok(x) => Ok(x),
            Err((Some(a), Some(b))) => Ok(if (v - a).abs() <= (b - v).abs() { a } else { b }),
            Err(e) => Err(e),
        }
    }

    /// The value matching `v` (see [`snap`]).
    pub(super) fn snap(&self, v: f64) -> Result<f64, (Option<f64>, Option<f64>)> {
        match self {
            AxisValues::List(values) => snap(values, v),
            AxisValues::Grid { .. } => {
                let n = self.len();
                // The first value not below `v`, by bisection over the index.
                let (mut lo, mut hi) = (0, n);
                while lo < hi {
                    let mid = lo + (hi - lo) / 2;
                    if self.at(mid) < v {
                        lo = mid + 1;
                    } else {
                        hi = mid;
                    }
                }
                snap_at(
                    lo,
                    n,
                    |k| self.at(k),
                    tolerance(self.at(0), self.at(n - 1)),
                    v,
                )
            }
        }
    }

    /// A short list for messages (see [`value_list`]).
    pub(super) fn list(&self) -> String {
        match self {
            AxisValues::List(values) => value_list(values),
            AxisValues::Grid { .. } => {
                let n = self.len();
                let f = |k: usize| format!("{}", self.at(k));
                if n <= 8 {
                    return (0..n).map(f).collect::<Vec<_>>().join(", ");
                }
                format!(
                    "{}, {}, {}, …, {}, {} ({n} values)",
                    f(0),
                    f(1),
                    f(2),
                    f(n - 2),
                    f(n - 1)
                )
            }
        }
    }
}

/// The varied parameters of a study's axes, for [`parse_plots`](super::plot::parse_plots): an axis's values are listed when
/// it has at most 2^16 or gives them explicitly, else computed from their index when a `[[plot]]`
/// asks for them (loading a study with an axis of 10⁹ values costs no more than one of ten).
pub fn plot_params(axes: &[Axis]) -> Vec<PlotParam> {
    let mut out = Vec::new();
    for (a, axis) in axes.iter().enumerate() {
        for (j, p) in axis.params.iter().enumerate() {
            let values = if axis.len() <= LISTED_VALUES || matches!(axis.grid, Grid::Values { .. })
            {
                let values: Vec<f64> = (0..axis.len()).map(|i| axis.grid.value(j, i)).collect();
                AxisValues::List(distinct(values))
            } else {
                AxisValues::Grid {
                    grid: axis.grid.clone(),
                    j,
                }
            };
            out.push(PlotParam {
                name: p.name.clone(),
                axis: a,
                values,
            });
        }
    }
    out
}

/// The distinct finite values of `v`, ascending.
pub fn distinct(mut v: Vec<f64>) -> Vec<f64> {
    v.retain(|x| x.is_finite());
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// A map's colour scale (`colormap = "…"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Colormap {
    /// Pale yellow to dark green (ColorBrewer YlGn): the default of an unsigned column.
    Green,
    /// Viridis (perceptually uniform, dark blue to yellow).
    Viridis,
    /// Cividis (perceptually uniform, readable with colour-vision deficiency).
    Cividis,
    /// Blue–white–red, white at 0 (ColorBrewer RdBu): the default of a signed column.
    Diverging,
}

impl Colormap {
    /// The names of `colormap`, in order.
    pub const NAMES: [&'static str; 4] = ["green", "viridis", "cividis", "diverging"];

    /// The colour scale named `name`.
    pub fn named(name: &str) -> Option<Colormap> {
        Some(match name {
            "green" => Colormap::Green,
            "viridis" => Colormap::Viridis,
            "cividis" => Colormap::Cividis,
            "diverging" => Colormap::Diverging,
            _ => return None,
        })
    }
}

/// The tolerance for matching an `at` value to an axis value: 1e-9 of the axis span (`first` to
/// `last`, ascending), or of the value, for a one-value axis.
fn tolerance(first: f64, last: f64) -> f64 {
    let span = last - first;
    if span > 0.0 {
        1e-9 * span
    } else {
        1e-12 * first.abs().max(1.0)
    }
}

/// The axis value matching `v` (see the module documentation), or the nearest values below and above.
pub fn snap(values: &[f64], v: f64) -> Result<f64, (Option<f64>, Option<f64>)> {
    let tol = match (values.first(), values.last()) {
        (Some(&a), Some(&b)) => tolerance(a, b),
        _ => tolerance(1.0, 1.0),
    };
    let i = values.partition_point(|&a| a < v);
    snap_at(i, values.len(), |k| values[k], tol, v)
}

/// [`snap`] of the `n` ascending values `at(k)`, the first `i` of which are below `v`.
fn snap_at(
    i: usize,
    n: usize,
    at: impl Fn(usize) -> f64,
    tol: f64,
    v: f64,
) -> Result<f64, (Option<f64>, Option<f64>)> {
    let below = i.checked_sub(1).map(&at);
    let above = (i < n).then(|| at(i));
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

/// What [`parse_files`] reads: the file name, the title, the formats and the page.
pub(super) type Files = (String, Option<String>, Vec<ImageFormat>, super::look::Look);

/// The page keys of the `[[plot]]` table `t` (`title` aside): `size` (a string, as `--size`),
/// `dpi`, `font_size` and `line_width` (numbers, pt), `style` ("screen" or "paper"), each checked
/// against the range the pictures accept.
fn parse_look(t: &Table<'_, '_>) -> Result<super::look::Look, DocError> {
    use super::look::{Look, Size, Style};
    let mut look = Look::default();
    if let Some(it) = t.get("size") {
        look.size = Some(
            it.as_str()?
                .parse::<Size>()
                .map_err(|e| it.error(e.to_string()))?,
        );
    }
    if let Some(it) = t.get("style") {
        look.style = Some(
            it.as_str()?
                .parse::<Style>()
                .map_err(|e| it.error(e.to_string()))?,
        );
    }
    for (key, slot) in [
        ("dpi", &mut look.dpi),
        ("font_size", &mut look.font_size),
        ("line_width", &mut look.line_width),
    ] {
        if let Some(it) = t.get(key) {
            *slot = Some(it.as_f64()?);
        }
    }
    if let Some((what, value, rule)) = look.out_of_range() {
        let key = match what {
            "dpi" => "dpi",
            "font size" => "font_size",
            _ => "line_width",
        };
        let it = t.get(key).expect("the key read above");
        return Err(it.error(format!("{what} {value}: must be {rule}")));
    }
    Ok(look)
}

/// The `name` (default `default`), `title`, `formats` and page ([`parse_look`]) of the `[[plot]]`
/// table `t`, whose `kind` is `kind_item`; `specs` are the plots before it (two plots of one name
/// are an error). `title = false` draws none; a title string is drawn in any style.
pub(super) fn parse_files(
    t: &Table<'_, '_>,
    kind_item: &crate::doc::Item<'_, '_>,
    default: String,
    specs: &[PlotSpec],
) -> Result<Files, DocError> {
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
        None => default,
    };
    let mut look = parse_look(t)?;
    let title = match t.get("title") {
        None => None,
        Some(it) => match it.value() {
            toml::de::DeValue::Boolean(false) => {
                look.title = super::look::Title::None;
                None
            }
            toml::de::DeValue::String(_) => {
                let text = it.as_str()?.to_string();
                look.title = super::look::Title::Text(text.clone());
                Some(text)
            }
            _ => return Err(it.error("a title is a string, or false for none")),
        },
    };
    let formats = match t.get("formats") {
        None => vec![ImageFormat::Png, ImageFormat::Svg],
        Some(it) => {
            let fs = it.as_str_array()?;
            if fs.is_empty() {
                return Err(it.error("must name at least one format (\"png\", \"svg\", \"pdf\")"));
            }
            let mut out = Vec::new();
            for f in fs {
                let fmt = match f {
                    "png" => ImageFormat::Png,
                    "svg" => ImageFormat::Svg,
                    "pdf" => ImageFormat::Pdf,
                    _ => {
                        return Err(it.error(format!("`{f}` is not \"png\", \"svg\" or \"pdf\"")));
                    }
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
        let rule = format!("two plots would be written to `{name}`: give this one another `name`");
        return Err(match t.get("name") {
            Some(it) => it.error(rule),
            None => kind_item.error(rule),
        });
    }
    Ok((name, title, formats, look))
}

/// `surface-<x>-<y>`, `map-<z>-<x>-<y>` or `scatter-[<z>-]<x>-<y>`, then `-<param>-<value>` for each `at`.
pub(super) fn default_name(
    kind: PlotKind,
    x: &str,
    y: &str,
    z: &[String],
    at: &[(String, f64)],
) -> String {
    let mut n = match kind {
        PlotKind::Surface => format!("surface-{x}-{y}"),
        PlotKind::Map => format!("map-{}-{x}-{y}", z.first().map_or("", String::as_str)),
        PlotKind::Scatter => match z.first() {
            Some(z) => format!("scatter-{z}-{x}-{y}"),
            None => format!("scatter-{x}-{y}"),
        },
        // A line's `y` is its group (or empty).
        PlotKind::Line if y.is_empty() => format!("line-{}-{x}", z.join("-")),
        PlotKind::Line => format!("line-{}-{x}-by-{y}", z.join("-")),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_axis_is_searched_by_index_as_its_list_would_be() {
        for grid in [
            Grid::Linspace {
                from: vec![0.3],
                to: vec![-0.2],
                n: 100_001,
            },
            Grid::Range {
                from: vec![1.0],
                step: vec![0.25],
                last: vec![1.0 + 0.25 * 99_999.0],
                n: 100_000,
            },
        ] {
            let lazy = AxisValues::Grid {
                grid: grid.clone(),
                j: 0,
            };
            let listed = distinct((0..grid.len()).map(|i| grid.value(0, i)).collect());
            assert_eq!(lazy.len(), listed.len());
            assert_eq!(lazy.list(), value_list(&listed));
            for k in [0, 1, 7, 50_000, listed.len() - 1] {
                let x = listed[k];
                for v in [x, x + 1e-12, x - 1e-12, x + 1e-6, -1e9, 1e9] {
                    assert_eq!(lazy.snap(v), snap(&listed, v), "{grid:?} {v}");
                }
            }
        }
    }
}
