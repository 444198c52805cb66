//! The line plot: result or derived columns against one varied parameter, the other axes fixed, one
//! line per column (and per value of `group`); a missing value (a null, an invalid or failed design)
//! breaks the line, never bridged.

use super::{PlotError, PlotSpec, ResultTable, Status, column_label, slice_error, unit_of};
use crate::analysis::col;
use crate::plot::Backend;
use crate::plot::Page;
use crate::plot::canvas::{Fine, Map2d};
use crate::plot::font::Font;
use crate::plot::frame::{Frame, Margins, Mesh};
use crate::plot::legend::{Entry, Symbol};
use crate::plot::marks::{self, Pen};
use crate::plot::style::{self, CAPSIZE, GRID_BOLD, GRID_LIGHT, STABLE, WEAVE};
use crate::plot::{DrawResult, Figure, de};
use crate::study::plot::{distinct, snap};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One drawn line: a column, the group value it belongs to (if any), and its pieces: the runs of
/// consecutive x values (ascending) where the value is present.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The column drawn.
    pub column: String,
    /// The value of the `group` parameter, when grouped.
    pub group: Option<f64>,
    /// The polylines, each of at least one point; a gap between two is a missing value.
    pub pieces: Vec<Vec<(f64, f64)>>,
}

/// The polylines of the points `(x, y)` (x ascending): split wherever `y` is not finite.
pub fn pieces(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    for &(x, y) in points {
        if y.is_finite() {
            cur.push((x, y));
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// The lines of `spec` (kind `line`) drawn from `table`: the rows at the `at` values (each matched to
/// the nearest distinct value of its column), then per group value and column the values along x.
///
/// # Errors
///
/// [`PlotError::Slice`]: a column missing, fewer than 2 x values, or two rows at one x (an axis not
/// fixed).
pub fn series(table: &ResultTable, spec: &PlotSpec) -> Result<Vec<Series>, PlotError> {
    let col = |n: &str| {
        table
            .column(n)
            .ok_or_else(|| slice_error(spec, format!("the table has no column `{n}`")))
    };
    let cx = col(&spec.x)?;
    let mut keep = vec![true; table.len()];
    for (p, v) in &spec.at {
        let c = col(p)?;
        let values = distinct(c.values.clone());
        let v = snap(&values, *v)
            .map_err(|_| slice_error(spec, format!("at {p} = {v}: not a value of the column")))?;
        for (k, x) in keep.iter_mut().zip(&c.values) {
            *k &= *x == v;
        }
    }
    let rows: Vec<usize> = (0..table.len()).filter(|&r| keep[r]).collect();
    let groups: Vec<Option<f64>> = match &spec.group {
        Some(g) => {
            let cg = col(g)?;
            distinct(rows.iter().map(|&r| cg.values[r]).collect())
                .into_iter()
                .map(Some)
                .collect()
        }
        None => vec![None],
    };
    let mut out = Vec::new();
    for g in &groups {
        let mut grows: Vec<usize> = rows
            .iter()
            .copied()
            .filter(|&r| match (g, &spec.group) {
                (Some(v), Some(name)) => table.value(name, r) == *v,
                _ => true,
            })
            .filter(|&r| cx.values[r].is_finite())
            .collect();
        grows.sort_by(|&a, &b| cx.values[a].total_cmp(&cx.values[b]));
        if grows.len() < 2 {
            return Err(slice_error(
                spec,
                format!(
                    "the line has {} value(s) of `{}`: it needs at least 2",
                    grows.len(),
                    spec.x
                ),
            ));
        }
        if let Some(w) = grows
            .windows(2)
            .find(|w| cx.values[w[0]] == cx.values[w[1]])
        {
            let differs: Vec<String> = table
                .columns
                .iter()
                .filter(|c| c.param && c.values[w[0]].to_bits() != c.values[w[1]].to_bits())
                .map(|c| format!("`{}`", c.name))
                .collect();
            return Err(slice_error(
                spec,
                format!(
                    "two designs at {} = {} (they differ in {}): fix the other axes with `at`",
                    spec.x,
                    cx.values[w[0]],
                    differs.join(", ")
                ),
            ));
        }
        for c in &spec.z {
            let cy = col(c)?;
            let pts: Vec<(f64, f64)> = grows
                .iter()
                .map(|&r| {
                    let ok = table.status.get(r) == Some(&Status::Ok);
                    (cx.values[r], if ok { cy.values[r] } else { f64::NAN })
                })
                .collect();
            out.push(Series {
                column: c.clone(),
                group: *g,
                pieces: pieces(&pts),
            });
        }
    }
    Ok(out)
}

/// The colours of the columns without a group: weave blue, capsize vermillion, then Okabe–Ito.
fn column_colour(name: &str, k: usize) -> RGBColor {
    const OTHERS: [RGBColor; 6] = [
        RGBColor(0, 158, 115),
        RGBColor(204, 121, 167),
        RGBColor(230, 159, 0),
        RGBColor(86, 180, 233),
        RGBColor(0, 0, 0),
        RGBColor(240, 228, 66),
    ];
    match name {
        col::weave_speed => WEAVE,
        col::capsize_speed => CAPSIZE,
        _ => OTHERS[k % OTHERS.len()],
    }
}

/// The line plot of one `[[plot]]`.
pub(super) struct LineFigure<'a> {
    pub(super) table: &'a ResultTable,
    pub(super) spec: &'a PlotSpec,
    pub(super) series: &'a [Series],
    pub(super) font: &'a Font,
    /// The page it is drawn on.
    pub(super) page: &'a Page,
}

impl Figure for LineFigure<'_> {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (table, spec, font) = (self.table, self.spec, self.font);
        let x_desc = column_label(&spec.x, unit_of(table, &spec.x), font);
        let y_desc = self.y_label();
        let what = format!(
            "{} against {}",
            self.y_names(),
            super::pretty_name(&spec.x, font)
        );
        let (title, sub) = self.titles(&what);
        let frame = Frame::open(root, font, self.page, &title, &sub, &[])?;
        let entries = self.entries();
        let band_h = frame.band_legend_height(&entries)? + 12;
        let area = frame.above_band(band_h);
        let pts = || self.series.iter().flat_map(|s| s.pieces.iter().flatten());
        // The x range is the axis's, so that where the lines end (no value) shows.
        let (x0, x1) = match table.column(&spec.x).map(|c| distinct(c.values.clone())) {
            Some(v) if v.len() >= 2 => (v[0], v[v.len() - 1]),
            _ => pts().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.0), b.max(p.0))
            }),
        };
        let (mut y0, mut y1) = pts().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
        let (x0, x1) = if x0.is_finite() { (x0, x1) } else { (0.0, 1.0) };
        let x1 = if x1 > x0 { x1 } else { x0 + 1.0 };
        if !(y0.is_finite() && y1.is_finite()) {
            (y0, y1) = (0.0, 1.0);
        }
        // From 0 when every value is positive and 0 is near (speeds), else 5 % padding.
        let pad = ((y1 - y0) * 0.05).max(1e-9 * y1.abs().max(1.0));
        let lo = if y0 >= 0.0 && y0 <= 0.5 * y1 {
            0.0
        } else {
            y0 - pad
        };
        let (y0, y1) = (lo, y1 + pad);
        let sz = frame.sz;
        let margins = Margins::new([8, 24, 8, 8], sz, (4.8, 3.8));
        let mut chart = margins.build(&area, (x0, x1), (y0, y1))?;
        let mesh = Mesh {
            x_desc: &x_desc,
            y_desc: &y_desc,
            labels: (10, 10),
            grid: Some((style::line(GRID_LIGHT, 1), style::line(GRID_BOLD, 1))),
        };
        frame.draw_mesh(&mut chart, &mesh)?;
        // The data at their unrounded layout pixels.
        let map = Map2d::of(chart.plotting_area());
        if let Some(band) = self.stable_band() {
            for piece in band {
                let mut poly: Vec<(f64, f64)> = piece.iter().map(|p| map.at((p.0, p.1))).collect();
                poly.extend(piece.iter().rev().map(|p| map.at((p.0, p.2))));
                root.draw(&Fine::polygon(poly, STABLE)).map_err(de)?;
            }
        }
        let r = f64::from(sz.marker);
        for (k, s) in self.series.iter().enumerate() {
            let (colour, dashed) = self.style_of(s, k);
            let pen = Pen::new(colour, 3.0);
            for piece in &s.pieces {
                let px: Vec<(f64, f64)> = piece.iter().map(|&p| map.at(p)).collect();
                if px.len() == 1 {
                    // A lone value between two gaps: a dot, so it is not lost.
                    root.draw(&Fine::circle(px[0], r, colour, true, 1.0))
                        .map_err(de)?;
                } else if dashed {
                    marks::dashed(root, &px, 12.0, 6.0, pen)?;
                } else {
                    marks::line(root, &px, pen)?;
                }
            }
        }
        frame.draw_band_legend(&entries, band_h, 4)
    }
}

impl LineFigure<'_> {
    /// The colour and dash of series `k`: by column without a group; by group value (viridis) with
    /// one, the columns told apart by dashes (the first solid).
    fn style_of(&self, s: &Series, k: usize) -> (RGBColor, bool) {
        let col_k = self.spec.z.iter().position(|c| *c == s.column).unwrap_or(0);
        match s.group {
            None => (column_colour(&s.column, col_k), false),
            Some(_) => {
                let n = self.series.len() / self.spec.z.len().max(1);
                let g = k / self.spec.z.len().max(1);
                let t = if n > 1 {
                    g as f64 / (n - 1) as f64 * 0.9
                } else {
                    0.0
                };
                (super::map::viridis(t), col_k % 2 == 1)
            }
        }
    }

    /// The self-stable speeds between the weave and the capsize line, when both are drawn and not
    /// grouped: runs of (x, weave, capsize) where both are present and weave < capsize.
    fn stable_band(&self) -> Option<Vec<Vec<(f64, f64, f64)>>> {
        if self.spec.group.is_some() {
            return None;
        }
        let find = |c: &str| self.series.iter().find(|s| s.column == c);
        let (w, c) = (find(col::weave_speed)?, find(col::capsize_speed)?);
        let flat = |s: &Series| -> Vec<(f64, f64)> { s.pieces.iter().flatten().copied().collect() };
        let (w, c) = (flat(w), flat(c));
        let mut out: Vec<Vec<(f64, f64, f64)>> = Vec::new();
        let mut cur: Vec<(f64, f64, f64)> = Vec::new();
        let xs: Vec<f64> = distinct(w.iter().chain(&c).map(|p| p.0).collect());
        let at = |v: &[(f64, f64)], x: f64| v.iter().find(|p| p.0 == x).map(|p| p.1);
        for x in xs {
            match (at(&w, x), at(&c, x)) {
                (Some(a), Some(b)) if a < b => cur.push((x, a, b)),
                _ => {
                    if cur.len() > 1 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                }
            }
        }
        if cur.len() > 1 {
            out.push(cur);
        }
        (!out.is_empty()).then_some(out)
    }

    /// The legend: one entry per column, or per group value and column.
    fn entries(&self) -> Vec<Entry> {
        let (table, spec, font) = (self.table, self.spec, self.font);
        let mut out = Vec::new();
        if self.stable_band().is_some() {
            out.push(Entry::new(
                Symbol::Swatch(STABLE),
                "self-stable (between weave and capsize speed)",
            ));
        }
        for (k, s) in self.series.iter().enumerate() {
            let (c, dashed) = self.style_of(s, k);
            let sym = if dashed {
                Symbol::DashedLine(c)
            } else {
                Symbol::Line(c, 3)
            };
            let name = super::pretty_name(&s.column, font);
            let text = match (s.group, &spec.group) {
                (Some(v), Some(g)) => {
                    let u = unit_of(table, g).replace("^2", "²");
                    let gv = format!("{} {u}", style::sig4(v));
                    if spec.z.len() > 1 {
                        format!("{name}, {} = {}", super::pretty_name(g, font), gv.trim())
                    } else {
                        format!("{} = {}", super::pretty_name(g, font), gv.trim())
                    }
                }
                _ => name,
            };
            out.push(Entry::new(sym, text));
        }
        out
    }

    /// The y axis description: the one column's label, or the columns' names and their shared unit.
    fn y_label(&self) -> String {
        let (table, spec, font) = (self.table, self.spec, self.font);
        if spec.z.len() == 1 {
            return column_label(&spec.z[0], unit_of(table, &spec.z[0]), font);
        }
        let units: Vec<&str> = spec.z.iter().map(|c| unit_of(table, c)).collect();
        let speeds = spec.z.iter().all(|c| c.ends_with("_speed"));
        let base = if speeds {
            "speed".to_string()
        } else {
            self.y_names()
        };
        if units.iter().all(|u| *u == units[0]) && !units[0].is_empty() {
            format!("{base} ({})", units[0].replace("^2", "²"))
        } else {
            base
        }
    }

    /// The columns' names, joined.
    fn y_names(&self) -> String {
        let names: Vec<String> = self
            .spec
            .z
            .iter()
            .map(|c| super::pretty_name(c, self.font))
            .collect();
        match names.len() {
            1 => names[0].clone(),
            2 if self.spec.z.iter().all(|c| c.ends_with("_speed")) => format!(
                "{} and {} speeds",
                names[0].trim_end_matches(" speed"),
                names[1].trim_end_matches(" speed")
            ),
            n => format!("{} and {}", names[..n - 1].join(", "), names[n - 1]),
        }
    }

    /// The title (default: the study name and what is drawn) and the subtitle (the `at` values,
    /// the speeds).
    fn titles(&self, what: &str) -> (String, String) {
        let (table, spec, font) = (self.table, self.spec, self.font);
        let name = if table.name.is_empty() {
            "study"
        } else {
            &table.name
        };
        let title = spec
            .title
            .clone()
            .unwrap_or_else(|| format!("{name}: {what}"));
        let mut sub = Vec::new();
        super::push_at_and_speeds(&mut sub, table, spec, font);
        (title, sub.join("; "))
    }
}

#[cfg(test)]
mod tests {
    use super::super::TableColumn;
    use super::*;
    use crate::study::plot::{ImageFormat, PlotKind};

    /// x = 0..5 at b = 1 and b = 2; `v` = x + b with a null (NaN) at x = 2, b = 1, and the design at
    /// x = 4, b = 1 invalid.
    fn table() -> ResultTable {
        let (mut x, mut b, mut v, mut status) = (vec![], vec![], vec![], vec![]);
        for bv in [1.0, 2.0] {
            for xv in 0..5 {
                let xv = f64::from(xv);
                x.push(xv);
                b.push(bv);
                v.push(if bv == 1.0 && xv == 2.0 {
                    f64::NAN
                } else {
                    xv + bv
                });
                status.push(if bv == 1.0 && xv == 4.0 {
                    Status::Invalid
                } else {
                    Status::Ok
                });
            }
        }
        let col = |name: &str, param, values| TableColumn {
            name: name.into(),
            unit: "m".into(),
            param,
            values,
        };
        ResultTable {
            columns: vec![col("x", true, x), col("b", true, b), col("v", false, v)],
            status,
            ..ResultTable::default()
        }
    }

    fn spec(at: &[(&str, f64)], group: Option<&str>) -> PlotSpec {
        PlotSpec {
            kind: PlotKind::Line,
            x: "x".into(),
            y: String::new(),
            z: vec!["v".into()],
            group: group.map(str::to_string),
            levels: None,
            colormap: None,
            at: at.iter().map(|(p, v)| (p.to_string(), *v)).collect(),
            name: "l".into(),
            title: None,
            look: Default::default(),
            formats: vec![ImageFormat::Svg],
        }
    }

    #[test]
    fn a_null_in_the_middle_gives_two_polylines() {
        let s = series(&table(), &spec(&[("b", 1.0)], None)).unwrap();
        assert_eq!(s.len(), 1);
        // x = 2 is null and x = 4 invalid: (0, 1) joined, (3) alone; nothing bridges x = 2.
        assert_eq!(
            s[0].pieces,
            vec![vec![(0.0, 1.0), (1.0, 2.0)], vec![(3.0, 4.0)]]
        );
        assert_eq!(
            pieces(&[(0.0, 1.0), (1.0, f64::NAN), (2.0, 3.0), (3.0, 4.0)]),
            vec![vec![(0.0, 1.0)], vec![(2.0, 3.0), (3.0, 4.0)]]
        );
        assert!(pieces(&[(0.0, f64::NAN)]).is_empty());
    }

    #[test]
    fn a_group_draws_a_line_per_value_and_an_open_axis_is_an_error() {
        let s = series(&table(), &spec(&[], Some("b"))).unwrap();
        assert_eq!(s.len(), 2);
        assert_eq!((s[0].group, s[1].group), (Some(1.0), Some(2.0)));
        assert_eq!(
            s[1].pieces,
            vec![
                (0..5)
                    .map(|x| (f64::from(x), f64::from(x) + 2.0))
                    .collect::<Vec<_>>()
            ]
        );
        let e = series(&table(), &spec(&[], None)).unwrap_err().to_string();
        assert!(e.contains("they differ in `b`"), "{e}");
    }
}
