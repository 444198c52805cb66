//! The scatter: every design of the table as a point over two numeric columns, coloured by stability
//! (a stable speed interval or not) or by a third column on a colour bar.
//!
//! Designs not analysed (invalid, failed, excluded) are drawn in light grey under the others, when
//! they have both values (a varied parameter or a derived column); a design without a value of x or
//! y (a null: no weave speed in the range, not analysed) is left out, and the subtitle counts it. A
//! table of more than [`MAX_POINTS`] rows is drawn on that many evenly spaced rows (and, coloured by
//! stability, on every stable design besides), as the subtitle
//! says. Points that would be drawn at one pixel in one colour are drawn once (the last, which is on
//! top: the picture is the same), so that a dense sample makes a small SVG.

use super::{PlotSpec, ResultTable, Status, column_label, pretty_name, unit_of};
use crate::analysis::col;
use crate::plot::Backend;
use crate::plot::Page;
use crate::plot::contour;
use crate::plot::font::Font;
use crate::plot::frame::{Chart2d, Frame, Margins, Mesh};
use crate::plot::legend::{Entry, Symbol};
use crate::plot::style::{self, CAPSIZE, GRID_BOLD, GRID_LIGHT};
use crate::plot::{DrawResult, Figure, PlotError, de};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::collections::HashSet;

/// The most points drawn: a larger table is drawn on this many evenly spaced rows.
pub(super) const MAX_POINTS: usize = 200_000;

/// A stable design (at least one stable speed interval): bluish green.
const STABLE: RGBColor = RGBColor(0, 158, 115);
/// An analysed design without a stable speed: vermillion.
const UNSTABLE: RGBColor = CAPSIZE;
/// A design not analysed (invalid, failed, excluded).
const FAINT: RGBColor = RGBColor(212, 212, 212);
/// An analysed design without a value of the colour column.
const NO_VALUE: RGBColor = RGBColor(140, 140, 140);

/// Checks that the table has the columns `spec` draws.
pub(super) fn check_columns(table: &ResultTable, spec: &PlotSpec) -> Result<(), PlotError> {
    for n in [&spec.x, &spec.y].into_iter().chain(&spec.z) {
        if table.column(n).is_none() {
            return Err(super::slice_error(
                spec,
                format!("the table has no column `{n}`"),
            ));
        }
    }
    Ok(())
}

/// A value on the sequential colour scale viridis (t = 0 dark violet, t = 1 yellow).
fn viridis(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 8] = [
        (68, 1, 84),
        (70, 50, 126),
        (54, 92, 141),
        (39, 127, 142),
        (31, 161, 135),
        (74, 193, 109),
        (160, 218, 57),
        (253, 231, 37),
    ];
    crate::plot::style::ramp(&STOPS, t)
}

/// `n` with a space between groups of three digits: `1 000 000`.
fn count(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

/// The range of the finite values `v`, 4 % wider each side; a single value ± 5 % (± 1 at 0).
fn padded_range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    if hi > lo {
        let d = 0.04 * (hi - lo);
        (lo - d, hi + d)
    } else {
        let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        (lo - d, hi + d)
    }
}

/// The scatter of one plot of a study.
pub(super) struct ScatterFigure<'a> {
    pub(super) table: &'a ResultTable,
    pub(super) spec: &'a PlotSpec,
    pub(super) font: &'a Font,
    /// The page it is drawn on.
    pub(super) page: &'a Page,
}

/// What a scatter draws: the rows, their classes, the counts.
struct Points {
    /// The rows drawn with their colour, in drawing order (faint first, then the rest by row).
    rows: Vec<(usize, RGBColor)>,
    /// The rows looked at (all, or [`MAX_POINTS`] evenly spaced).
    looked: usize,
    /// Of those, the rows without a value of x or y.
    missing: usize,
    /// The columns (x, y) some of those lack.
    lacking: Vec<String>,
    /// Stable, unstable (or coloured, with z), no z value, not analysed.
    counts: [usize; 4],
    /// The colour scale (z's finite range over the analysed designs), with z.
    scale: Option<(f64, f64)>,
}

impl ScatterFigure<'_> {
    /// The rows to draw, classed and coloured.
    fn points(&self) -> Points {
        let (table, spec) = (self.table, self.spec);
        let n = table.len();
        let column = |name: &str| table.column(name).map(|c| c.values.as_slice());
        let (xs, ys) = (
            column(&spec.x).unwrap_or(&[]),
            column(&spec.y).unwrap_or(&[]),
        );
        let zs = spec.z.first().and_then(|z| column(z));
        let intervals = column(col::stable_intervals);
        let get = |v: &[f64], r: usize| v.get(r).copied().unwrap_or(f64::NAN);
        let stable =
            |r: usize| table.status[r] == Status::Ok && intervals.is_some_and(|s| get(s, r) > 0.0);
        let looked: Vec<usize> = if n > MAX_POINTS {
            // Evenly spaced rows, and (coloured by stability) every stable design: they are often
            // rare, and the point of the picture.
            let mut rows: Vec<usize> = (0..MAX_POINTS)
                .map(|k| (k as u128 * n as u128 / MAX_POINTS as u128) as usize)
                .collect();
            if zs.is_none() {
                rows.extend((0..n).filter(|&r| stable(r)));
                rows.sort_unstable();
                rows.dedup();
            }
            rows
        } else {
            (0..n).collect()
        };
        let with_xy: Vec<usize> = looked
            .iter()
            .copied()
            .filter(|&r| get(xs, r).is_finite() && get(ys, r).is_finite())
            .collect();
        let lacking: Vec<String> = [(&spec.x, xs), (&spec.y, ys)]
            .into_iter()
            .filter(|(_, v)| looked.iter().any(|&r| !get(v, r).is_finite()))
            .map(|(n, _)| n.clone())
            .collect();
        let ok = |r: usize| table.status[r] == Status::Ok;
        let scale = zs.map(|z| {
            let (lo, hi) = with_xy
                .iter()
                .filter(|&&r| ok(r))
                .map(|&r| get(z, r))
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
            if !(lo.is_finite() && hi.is_finite()) {
                (0.0, 1.0)
            } else if hi <= lo {
                (lo - 0.5, hi + 0.5)
            } else {
                (lo, hi)
            }
        });
        let mut counts = [0; 4];
        let mut layers: [Vec<(usize, RGBColor)>; 3] = Default::default();
        for &r in &with_xy {
            let (class, colour, layer) = if !ok(r) {
                (3, FAINT, 0)
            } else if let (Some(z), Some((lo, hi))) = (zs, scale) {
                let v = get(z, r);
                if v.is_finite() {
                    let t = ((v - lo) / (hi - lo) * 128.0).round() / 128.0;
                    (1, viridis(t), 2)
                } else {
                    (2, NO_VALUE, 1)
                }
            } else if stable(r) {
                (0, STABLE, 2)
            } else {
                (1, UNSTABLE, 1)
            };
            counts[class] += 1;
            layers[layer].push((r, colour));
        }
        let [a, b, c] = layers;
        Points {
            rows: a.into_iter().chain(b).chain(c).collect(),
            looked: looked.len(),
            missing: looked.len() - with_xy.len(),
            lacking,
            counts,
            scale,
        }
    }

    /// The title and subtitle.
    fn titles(&self, pts: &Points) -> (String, String) {
        let (table, spec, font) = (self.table, self.spec, self.font);
        let name = if table.name.is_empty() {
            "study"
        } else {
            &table.name
        };
        let mut what = format!(
            "{} against {}",
            pretty_name(&spec.y, font),
            pretty_name(&spec.x, font)
        );
        if let Some(z) = spec.z.first() {
            what.push_str(&format!(", coloured by {}", pretty_name(z, font)));
        }
        let title = spec
            .title
            .clone()
            .unwrap_or_else(|| format!("{name}: {what}"));
        let drawn = pts.looked - pts.missing;
        let mut sub = vec![if pts.looked < table.len() {
            let every = if spec.z.is_empty() {
                ", and every stable design"
            } else {
                ""
            };
            format!(
                "{} of {} designs drawn (evenly spaced rows{every})",
                count(drawn),
                count(table.len())
            )
        } else {
            format!("{} designs", count(drawn))
        }];
        if pts.missing > 0 {
            let which: Vec<String> = [&spec.x, &spec.y]
                .into_iter()
                .filter(|n| pts.lacking.contains(n))
                .map(|n| pretty_name(n, font))
                .collect();
            sub.push(format!(
                "{} without a value of {} left out",
                count(pts.missing),
                which.join(" or ")
            ));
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

    /// The legend: the classes drawn, with their counts.
    fn legend_entries(&self, pts: &Points) -> Vec<Entry> {
        let [stable, coloured, none, faint] = pts.counts;
        let mut entries = Vec::new();
        if self.spec.z.is_empty() {
            entries.push(Entry::new(
                Symbol::Dot(STABLE),
                format!("a stable speed interval ({})", count(stable)),
            ));
            entries.push(Entry::new(
                Symbol::Dot(UNSTABLE),
                format!("no stable speed ({})", count(coloured)),
            ));
        } else if none > 0 {
            entries.push(Entry::new(
                Symbol::Dot(NO_VALUE),
                format!(
                    "no value of {} ({})",
                    pretty_name(&self.spec.z[0], self.font),
                    count(none)
                ),
            ));
        }
        if faint > 0 {
            entries.push(Entry::new(
                Symbol::Dot(FAINT),
                format!("invalid, failed or excluded ({})", count(faint)),
            ));
        }
        entries
    }
}

impl Figure for ScatterFigure<'_> {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (table, spec, font) = (self.table, self.spec, self.font);
        let pts = self.points();
        let (title, sub) = self.titles(&pts);
        let frame = Frame::open(root, font, self.page, &title, &sub, &[])?;
        let sz = frame.sz;
        let entries = self.legend_entries(&pts);
        let band_h = frame.band_legend_height(&entries)? + 12;
        let area = frame.above_band(band_h);
        let bar_w = if pts.scale.is_some() {
            (sz.tick * 9.5).round() as i32
        } else {
            0
        };
        let (main, bar) = area.split_horizontally(frame.w - bar_w);
        let col = |n: &str| table.column(n).map_or(&[][..], |c| c.values.as_slice());
        let (xs, ys) = (col(&spec.x), col(&spec.y));
        let xr = padded_range(pts.rows.iter().map(|&(r, _)| xs[r]));
        let yr = padded_range(pts.rows.iter().map(|&(r, _)| ys[r]));
        let margins = Margins::new([8, 24, 8, 8], sz, (4.8, 3.8));
        let mut chart = margins.build(&main, xr, yr)?;
        let x_desc = column_label(&spec.x, unit_of(table, &spec.x), font);
        let y_desc = column_label(&spec.y, unit_of(table, &spec.y), font);
        let mesh = Mesh {
            x_desc: &x_desc,
            y_desc: &y_desc,
            labels: (10, 10),
            grid: Some((GRID_LIGHT.into(), GRID_BOLD.into())),
        };
        frame.draw_mesh(&mut chart, &mesh)?;
        draw_points(&frame, &chart, &pts, (xs, ys))?;
        if let (Some(scale), Some(z)) = (pts.scale, spec.z.first()) {
            let zlabel = column_label(z, unit_of(table, z), font);
            draw_colour_bar(&frame, &chart, &bar, scale, &zlabel)?;
        }
        frame.draw_band_legend(&entries, band_h, 4)
    }
}

/// The points, their size from their number; each (pixel, colour) once, the last drawn.
fn draw_points<DB: Backend>(
    frame: &Frame<'_, DB>,
    chart: &Chart2d<'_, DB>,
    pts: &Points,
    (xs, ys): (&[f64], &[f64]),
) -> DrawResult {
    let n = pts.rows.len();
    let r = match n {
        0..=2_000 => 4.0,
        2_001..=20_000 => 3.0,
        20_001..=80_000 => 2.0,
        _ => 1.5,
    };
    let r = ((r * frame.s).round() as i32).max(1);
    let mut seen: HashSet<(i32, i32, [u8; 3])> = HashSet::with_capacity(n);
    let mut marks: Vec<((i32, i32), RGBColor)> = Vec::with_capacity(n);
    for &(row, c) in pts.rows.iter().rev() {
        let p = chart.backend_coord(&(xs[row], ys[row]));
        if seen.insert((p.0, p.1, [c.0, c.1, c.2])) {
            marks.push((p, c));
        }
    }
    for (p, c) in marks.into_iter().rev() {
        frame
            .root
            .draw(&Circle::new(p, r, c.filled()))
            .map_err(de)?;
    }
    Ok(())
}

/// The colour bar in the column `bar`, as high as the chart's plot area, its ticks, and the
/// column's name `zlabel` reading upwards right of them.
fn draw_colour_bar<DB: Backend>(
    frame: &Frame<'_, DB>,
    chart: &Chart2d<'_, DB>,
    bar: &DrawingArea<DB, Shift>,
    (lo, hi): (f64, f64),
    zlabel: &str,
) -> DrawResult {
    let (_, rows) = chart.plotting_area().get_pixel_range();
    let ticks = contour::levels(lo, hi, 6);
    super::map::colour_bar(
        frame,
        bar,
        (rows.start, rows.end),
        (lo, hi),
        &ticks,
        viridis,
        zlabel,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_are_grouped_and_ranges_padded() {
        assert_eq!(count(0), "0");
        assert_eq!(count(999), "999");
        assert_eq!(count(1_000), "1 000");
        assert_eq!(count(1_000_000), "1 000 000");
        assert_eq!(padded_range([0.0, 10.0].into_iter()), (-0.4, 10.4));
        assert_eq!(padded_range([f64::NAN].into_iter()), (0.0, 1.0));
        assert_eq!(padded_range([0.0].into_iter()), (-1.0, 1.0));
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
    }
}
