//! The scatter: every design of the table over two numeric columns, coloured by stability (a
//! stable speed interval or not) or by a third column on a colour bar; one point each, or (more
//! than [`BINNED_ABOVE`] designs) binned.
//!
//! Neither view favours a class. The *point view* draws every design as a point in one shuffled
//! order, a hash of its row, whatever its class, translucent ([`POINT_ALPHA`]) when coloured by
//! stability: where designs of two classes overlap the colour shows their mix, as likely either way
//! round, and no class is drawn over another by rule (coloured by `z` the points are opaque, so
//! that each shows the colour bar's colour of its value). The *binned view*, above [`BINNED_ABOVE`] designs (where points
//! would cover each other many times over), cuts the plot into cells, round steps of x and y about
//! [`CELL_SIZES`] layout pixels wide (the smallest whose occupied cells hold at least
//! [`DESIGNS_PER_CELL`] designs on average), and colours each cell by the stable fraction of its
//! analysed designs (coloured by `z`: by the mean of `z` over its designs that have a value), on a
//! viridis colour bar; a cell without a design stays white, one of invalid, failed or excluded
//! designs only is light grey. It draws a polygon a cell, seamless (`map/cells.rs`), so its size
//! is bounded by the number of cells, not of designs. The subtitle says which view is drawn (and
//! the cells' size); the colour bar's name says "of a cell".
//!
//! Designs not analysed (invalid, failed, excluded) are drawn in light grey when they have both
//! values (a varied parameter or a derived column); a design without a value of x or y (a null: no
//! weave speed in the range, not analysed) is left out, and the subtitle counts it.

use super::{PlotSpec, ResultTable, Status, column_label, pretty_name, unit_of};
use crate::analysis::col;
use crate::plot::Backend;
use crate::plot::Page;
use crate::plot::canvas::{Fine, Map2d};
use crate::plot::contour;
use crate::plot::font::Font;
use crate::plot::frame::{Chart2d, Frame, Margins, Mesh};
use crate::plot::legend::{Entry, Symbol};
use crate::plot::style::{self, CAPSIZE, GRID_BOLD, GRID_LIGHT};
use crate::plot::{DrawResult, Figure, PlotError, de};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Above this many designs (with values of x and y) a scatter is binned: 20 000 points of 3 layout
/// pixels would cover a plot area of 930 × 650 about once over, and more cover each other.
pub(super) const BINNED_ABOVE: usize = 20_000;

/// The opacity of a point coloured by stability: where points pile up their colours mix, and the
/// pile shows darker. Not much less: the colour of a pixel under several points is mostly the last
/// ones', and the fainter each is, the more the colour of the many hides the few (at 0.6 a class of
/// 8.6 % of the designs of the two-mass-skate sample showed on 5.6 % of the coloured pixels, at 0.8
/// on 7.2 %, opaque on 7.7 %).
pub(super) const POINT_ALPHA: f64 = 0.8;

/// The sizes tried for the binned view's cells (layout pixels), smallest first.
pub(super) const CELL_SIZES: [f64; 8] = [8.0, 10.0, 12.0, 16.0, 20.0, 24.0, 32.0, 40.0];

/// The designs the occupied cells of the binned view hold on average, at least (at the largest
/// size tried, whatever they hold): the stable fraction of such a cell has a standard error of at
/// most 0.09.
pub(super) const DESIGNS_PER_CELL: f64 = 30.0;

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

/// What a design is, in a scatter.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Class {
    /// Analysed, with a stable speed interval.
    Stable,
    /// Analysed, without one.
    Unstable,
    /// Analysed, with this value of z.
    Value(f64),
    /// Analysed, without a value of z.
    NoValue,
    /// Not analysed: invalid, failed or excluded.
    Faint,
}

/// What a scatter draws: the rows, their classes, the counts.
struct Points {
    /// The rows with values of x and y, in table order, with their class.
    rows: Vec<(usize, Class)>,
    /// The rows without a value of x or y.
    missing: usize,
    /// The columns (x, y) some of those lack.
    lacking: Vec<String>,
    /// Stable, unstable (or with a z value), no z value, not analysed.
    counts: [usize; 4],
    /// z's finite range over the analysed designs, with z.
    scale: Option<(f64, f64)>,
}

impl Points {
    /// Whether the binned view is drawn.
    fn binned(&self) -> bool {
        self.rows.len() > BINNED_ABOVE
    }
}

/// The drawing order of the point view: a hash of the row (splitmix64), whatever its class.
fn shuffle_key(row: usize) -> u64 {
    let mut z = (row as u64).wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The value of `t` in [0, 1] quantised to 1/128 (no visible step, and neighbours of one colour
/// merge into one polygon).
fn quantise(t: f64) -> f64 {
    (t.clamp(0.0, 1.0) * 128.0).round() / 128.0
}

/// The round step (1, 2, 2.5 or 5 × 10^k) nearest `raw` (by ratio).
fn round_step(raw: f64) -> f64 {
    let e = raw.log10().floor();
    let best = [1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .map(|k| k * 10f64.powf(e))
        .min_by(|a, b| (a / raw).ln().abs().total_cmp(&(b / raw).ln().abs()))
        .unwrap_or(raw);
    // 2.5 × 10^-2 as 0.025, not 0.025000000000000005.
    format!("{best:.3e}").parse().unwrap_or(best)
}

/// The binned view's cells along one axis: round steps of `step` over `range`, the first and last
/// cut at the range's ends.
#[derive(Debug, Clone, PartialEq)]
struct Axis1 {
    step: f64,
    /// The first cell's index in multiples of `step`.
    first: f64,
    /// The cell edges: `range.0`, the multiples of `step` inside, `range.1`.
    edges: Vec<f64>,
}

impl Axis1 {
    fn new((lo, hi): (f64, f64), step: f64) -> Axis1 {
        let first = (lo / step).floor();
        let n = (((hi / step).ceil() - first) as usize).max(1);
        let mut edges = vec![lo];
        edges.extend((1..n).map(|k| (first + k as f64) * step));
        edges.push(hi);
        Axis1 { step, first, edges }
    }

    fn len(&self) -> usize {
        self.edges.len() - 1
    }

    /// The cell of `v` (one on an edge: the cell above it).
    fn cell(&self, v: f64) -> usize {
        let k = (v / self.step).floor() - self.first;
        (k.max(0.0) as usize).min(self.len() - 1)
    }
}

/// What the binned view knows of a cell.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Cell {
    /// Analysed designs.
    ok: usize,
    /// Of those, stable ones.
    stable: usize,
    /// Designs not analysed.
    faint: usize,
    /// The sum of z over the analysed designs with a value, and their number.
    z: (f64, usize),
}

/// The binned view: its cells over x and y, and what each holds (row-major, x fastest).
#[derive(Debug, Clone)]
struct Bins {
    x: Axis1,
    y: Axis1,
    cells: Vec<Cell>,
}

impl Bins {
    /// The cells of `pts` over the ranges `xr`, `yr` of a plot area `plot` layout pixels wide and
    /// high: the smallest of [`CELL_SIZES`] (each axis's step rounded) whose occupied cells hold
    /// [`DESIGNS_PER_CELL`] designs on average.
    fn new(
        pts: &Points,
        (xs, ys): (&[f64], &[f64]),
        (xr, yr): ((f64, f64), (f64, f64)),
        plot: (f64, f64),
    ) -> Bins {
        let axes = |size: f64| {
            let x = Axis1::new(xr, round_step(size * (xr.1 - xr.0) / plot.0.max(1.0)));
            let y = Axis1::new(yr, round_step(size * (yr.1 - yr.0) / plot.1.max(1.0)));
            (x, y)
        };
        let chosen = CELL_SIZES
            .iter()
            .map(|&size| axes(size))
            .find(|(x, y)| {
                let mut used = vec![false; x.len() * y.len()];
                for &(r, _) in &pts.rows {
                    used[y.cell(ys[r]) * x.len() + x.cell(xs[r])] = true;
                }
                let occupied = used.iter().filter(|&&u| u).count().max(1);
                pts.rows.len() as f64 / occupied as f64 >= DESIGNS_PER_CELL
            })
            .unwrap_or_else(|| axes(CELL_SIZES[CELL_SIZES.len() - 1]));
        let (x, y) = chosen;
        let mut cells = vec![Cell::default(); x.len() * y.len()];
        for &(r, class) in &pts.rows {
            let c = &mut cells[y.cell(ys[r]) * x.len() + x.cell(xs[r])];
            match class {
                Class::Faint => c.faint += 1,
                Class::Stable => {
                    c.ok += 1;
                    c.stable += 1;
                }
                Class::Unstable | Class::NoValue => c.ok += 1,
                Class::Value(v) => {
                    c.ok += 1;
                    c.z.0 += v;
                    c.z.1 += 1;
                }
            }
        }
        Bins { x, y, cells }
    }

    fn at(&self, i: usize, j: usize) -> &Cell {
        &self.cells[j * self.x.len() + i]
    }

    /// The range of the cells' means of z (with z), for the colour bar.
    fn z_range(&self) -> Option<(f64, f64)> {
        let (lo, hi) = self
            .cells
            .iter()
            .filter(|c| c.z.1 > 0)
            .map(|c| c.z.0 / c.z.1 as f64)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        if !(lo.is_finite() && hi.is_finite()) {
            None
        } else if hi <= lo {
            Some((lo - 0.5, hi + 0.5))
        } else {
            Some((lo, hi))
        }
    }

    /// The colour of a cell: by its stable fraction (`z` none) or its mean of z on the scale `z`;
    /// grey without a value or an analysed design; none without a design.
    fn colour(&self, c: &Cell, z: Option<(f64, f64)>) -> Option<RGBColor> {
        if c.ok == 0 {
            return (c.faint > 0).then_some(FAINT);
        }
        match z {
            None => Some(viridis(quantise(c.stable as f64 / c.ok as f64))),
            Some(_) if c.z.1 == 0 => Some(NO_VALUE),
            Some((lo, hi)) => {
                let mean = c.z.0 / c.z.1 as f64;
                Some(viridis(quantise((mean - lo) / (hi - lo))))
            }
        }
    }
}

/// A round step for a caption: `0.025`, `2.5e-7`.
fn step_text(step: f64, unit: &str) -> String {
    let v = if (1e-4..1e6).contains(&step.abs()) {
        format!("{step}")
    } else {
        format!("{step:e}")
    };
    if unit.is_empty() {
        v
    } else {
        format!("{v} {unit}")
    }
}

impl ScatterFigure<'_> {
    /// The rows to draw, classed.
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
        let ok = |r: usize| table.status[r] == Status::Ok;
        let stable = |r: usize| ok(r) && intervals.is_some_and(|s| get(s, r) > 0.0);
        let with_xy: Vec<usize> = (0..n)
            .filter(|&r| get(xs, r).is_finite() && get(ys, r).is_finite())
            .collect();
        let lacking: Vec<String> = [(&spec.x, xs), (&spec.y, ys)]
            .into_iter()
            .filter(|(_, v)| (0..n).any(|r| !get(v, r).is_finite()))
            .map(|(n, _)| n.clone())
            .collect();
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
        let rows: Vec<(usize, Class)> = with_xy
            .iter()
            .map(|&r| {
                let (k, class) = if !ok(r) {
                    (3, Class::Faint)
                } else if let Some(z) = zs {
                    let v = get(z, r);
                    if v.is_finite() {
                        (1, Class::Value(v))
                    } else {
                        (2, Class::NoValue)
                    }
                } else if stable(r) {
                    (0, Class::Stable)
                } else {
                    (1, Class::Unstable)
                };
                counts[k] += 1;
                (r, class)
            })
            .collect();
        Points {
            missing: n - with_xy.len(),
            rows,
            lacking,
            counts,
            scale,
        }
    }

    /// The binned view's cells on a picture of `size` layout pixels, sized on its plot area less
    /// the title lines and the legend (which name the cells): a little larger than it is, which
    /// the round steps absorb.
    fn bins(&self, pts: &Points, size: (u32, u32), ranges: ((f64, f64), (f64, f64))) -> Bins {
        let col = |n: &str| {
            self.table
                .column(n)
                .map_or(&[][..], |c| c.values.as_slice())
        };
        let sz = crate::plot::frame::Sizes::new(1.0);
        let m = margins(sz);
        let plot = (
            f64::from(size.0 as i32 - bar_width(sz) - m.left - m.right - m.y_labels),
            f64::from(size.1 as i32 - m.top - m.bottom - m.x_labels),
        );
        Bins::new(pts, (col(&self.spec.x), col(&self.spec.y)), ranges, plot)
    }

    /// The title and subtitle (which says the view, and the cells of the binned one).
    fn titles(&self, pts: &Points, bins: Option<&Bins>) -> (String, String) {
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
        let drawn = count(pts.rows.len());
        let mut sub = vec![match bins {
            Some(b) => format!(
                "{drawn} designs, binned in cells of {} × {}",
                step_text(b.x.step, unit_of(table, &spec.x)),
                step_text(b.y.step, unit_of(table, &spec.y)),
            ),
            None if spec.z.is_empty() => {
                format!("{drawn} designs, a translucent point each, in shuffled order")
            }
            None => format!("{drawn} designs, a point each, in shuffled order"),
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

    /// The legend: the classes drawn, with their counts; binned, the stable share of all the cells
    /// (in the colour a cell of that share has), the grey and white cells there are.
    fn legend_entries(&self, pts: &Points, bins: Option<&Bins>) -> Vec<Entry> {
        let [stable, coloured, none, faint] = pts.counts;
        let z_name = || pretty_name(&self.spec.z[0], self.font);
        let mut entries = Vec::new();
        let Some(b) = bins else {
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
                    format!("no value of {} ({})", z_name(), count(none)),
                ));
            }
            if faint > 0 {
                entries.push(Entry::new(
                    Symbol::Dot(FAINT),
                    format!("invalid, failed or excluded ({})", count(faint)),
                ));
            }
            return entries;
        };
        if self.spec.z.is_empty() {
            let analysed = stable + coloured;
            let share = stable as f64 / analysed.max(1) as f64;
            entries.push(Entry::new(
                Symbol::Swatch(viridis(quantise(share))),
                format!(
                    "{} of {} analysed designs stable",
                    count(stable),
                    count(analysed)
                ),
            ));
        } else if b.cells.iter().any(|c| c.ok > 0 && c.z.1 == 0) {
            entries.push(Entry::new(
                Symbol::Swatch(NO_VALUE),
                format!("no value of {} ({} designs)", z_name(), count(none)),
            ));
        }
        if b.cells.iter().any(|c| c.ok == 0 && c.faint > 0) {
            entries.push(Entry::new(
                Symbol::Swatch(FAINT),
                format!("only invalid, failed or excluded ({})", count(faint)),
            ));
        }
        entries.push(Entry::new(Symbol::Swatch(WHITE), "no design"));
        entries
    }

    /// The colour bar's scale and name, if there is one: z's (points), a cell's stable fraction or
    /// mean of z (binned).
    fn bar(&self, pts: &Points, bins: Option<&Bins>) -> Option<((f64, f64), Vec<f64>, String)> {
        let z = self.spec.z.first();
        let zlabel = z.map(|z| column_label(z, unit_of(self.table, z), self.font));
        match (bins, zlabel) {
            (Some(_), None) => Some((
                (0.0, 1.0),
                vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0],
                "stable fraction of a cell".to_string(),
            )),
            (Some(b), Some(l)) => b.z_range().map(|r| {
                (
                    r,
                    contour::levels(r.0, r.1, 6),
                    format!("{l}, mean of a cell"),
                )
            }),
            (None, Some(l)) => pts.scale.map(|r| (r, contour::levels(r.0, r.1, 6), l)),
            (None, None) => None,
        }
    }
}

impl Figure for ScatterFigure<'_> {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (table, spec, font) = (self.table, self.spec, self.font);
        let pts = self.points();
        let col = |n: &str| table.column(n).map_or(&[][..], |c| c.values.as_slice());
        let (xs, ys) = (col(&spec.x), col(&spec.y));
        let xr = padded_range(pts.rows.iter().map(|&(r, _)| xs[r]));
        let yr = padded_range(pts.rows.iter().map(|&(r, _)| ys[r]));
        let sz = crate::plot::frame::Sizes::new(1.0);
        let margins = margins(sz);
        let has_bar = pts.binned() || pts.scale.is_some();
        let bar_w = if has_bar { bar_width(sz) } else { 0 };
        let bins = pts
            .binned()
            .then(|| self.bins(&pts, root.dim_in_pixel(), (xr, yr)));
        let (title, sub) = self.titles(&pts, bins.as_ref());
        let entries = self.legend_entries(&pts, bins.as_ref());
        let frame = Frame::open(root, font, self.page, &title, &sub, &[])?;
        let band_h = frame.band_legend_height(&entries)? + 12;
        let area = frame.above_band(band_h);
        let (main, bar) = area.split_horizontally(frame.w - bar_w);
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
        match &bins {
            Some(b) => {
                let z = spec.z.first().map(|_| b.z_range().unwrap_or((0.0, 1.0)));
                draw_bins(&frame, &chart, b, z)?;
            }
            None => draw_points(&frame, &chart, &pts, (xs, ys))?,
        }
        if let Some((range, ticks, label)) = self.bar(&pts, bins.as_ref()) {
            let (_, rows) = chart.plotting_area().get_pixel_range();
            super::map::colour_bar(
                &frame,
                &bar,
                (rows.start, rows.end),
                range,
                &ticks,
                viridis,
                &label,
            )?;
        }
        frame.draw_band_legend(&entries, band_h, 4)
    }
}

/// The margins of a scatter's chart.
fn margins(sz: crate::plot::frame::Sizes) -> Margins {
    Margins::new([8, 24, 8, 8], sz, (4.8, 3.8))
}

/// The width of the colour bar's column.
fn bar_width(sz: crate::plot::frame::Sizes) -> i32 {
    (sz.tick * 9.5).round() as i32
}

/// The colour of a point.
fn point_colour(class: Class, scale: Option<(f64, f64)>) -> RGBColor {
    match (class, scale) {
        (Class::Stable, _) => STABLE,
        (Class::Unstable, _) => UNSTABLE,
        (Class::Value(v), Some((lo, hi))) => viridis(quantise((v - lo) / (hi - lo))),
        (Class::Value(_), None) | (Class::NoValue, _) => NO_VALUE,
        (Class::Faint, _) => FAINT,
    }
}

/// The point view: every design a disc, their size from their number, in the order of
/// [`shuffle_key`]; translucent, coloured by stability (opaque with z, so that a point's colour is
/// the colour bar's).
fn draw_points<DB: Backend>(
    frame: &Frame<'_, DB>,
    chart: &Chart2d<'_, DB>,
    pts: &Points,
    (xs, ys): (&[f64], &[f64]),
) -> DrawResult {
    let r = if pts.rows.len() <= 2_000 { 4.0 } else { 3.0 };
    let m = Map2d::of(chart.plotting_area());
    let alpha = if pts.scale.is_none() {
        POINT_ALPHA
    } else {
        1.0
    };
    let mut order: Vec<(u64, usize, Class)> = pts
        .rows
        .iter()
        .map(|&(row, c)| (shuffle_key(row), row, c))
        .collect();
    order.sort_unstable_by_key(|&(k, row, _)| (k, row));
    for (_, row, class) in order {
        frame
            .root
            .draw(&Fine::Circle {
                c: m.at((xs[row], ys[row])),
                r,
                color: point_colour(class, pts.scale),
                alpha,
                fill: true,
                width: 0.0,
            })
            .map_err(de)?;
    }
    Ok(())
}

/// The binned view: each cell with a design in its colour ([`Bins::colour`]; `z`: the scale of the
/// cells' means, with a `z` column), seamless.
fn draw_bins<DB: Backend>(
    frame: &Frame<'_, DB>,
    chart: &Chart2d<'_, DB>,
    bins: &Bins,
    z: Option<(f64, f64)>,
) -> DrawResult {
    let m = Map2d::of(chart.plotting_area());
    let colour = |i: usize, j: usize| bins.colour(bins.at(i, j), z);
    super::map::cells::draw_cells(frame.root, &m, (&bins.x.edges, &bins.y.edges), &colour)
}

#[cfg(test)]
mod tests {
    use super::super::map::cells::read_back::{circles, elements, polygons, raster, rgb};
    use super::super::{PlotKind, TableColumn};
    use super::*;
    use crate::study::look::Look;
    use crate::study::plot::ImageFormat;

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
        assert_eq!(round_step(0.0165), 0.02);
        assert_eq!(round_step(0.0125), 0.01);
        assert_eq!(round_step(0.61), 0.5);
        assert_eq!(round_step(230.0), 250.0);
        assert_eq!(step_text(0.025, "m"), "0.025 m");
        assert_eq!(step_text(2.5e-7, ""), "2.5e-7");
    }

    /// Uniform numbers in [0, 1) from `seed` (a 64-bit LCG).
    fn uniform(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    /// `n` designs at random over x in [0, 1) and y in [0, 10); a design is stable with the
    /// chance `p(x, y)`, invalid with the chance 0.03; `z` = x + y.
    fn table(n: usize, seed: u64, p: &dyn Fn(f64, f64) -> f64) -> ResultTable {
        let mut s = seed;
        let (mut x, mut y, mut z, mut iv, mut status) = (vec![], vec![], vec![], vec![], vec![]);
        for _ in 0..n {
            let (a, b) = (uniform(&mut s), 10.0 * uniform(&mut s));
            let bad = uniform(&mut s) < 0.03;
            let st = uniform(&mut s) < p(a, b);
            x.push(a);
            y.push(b);
            z.push(if bad { f64::NAN } else { a + b });
            iv.push(if bad {
                f64::NAN
            } else {
                f64::from(u8::from(st))
            });
            status.push(if bad { Status::Invalid } else { Status::Ok });
        }
        let col = |name: &str, param: bool, values: Vec<f64>| TableColumn {
            name: name.into(),
            unit: "m".into(),
            param,
            values,
        };
        ResultTable {
            name: "sample".into(),
            columns: vec![
                col("x", true, x),
                col("y", true, y),
                col("z", false, z),
                col(col::stable_intervals, false, iv),
            ],
            status,
            ..ResultTable::default()
        }
    }

    fn spec(z: Option<&str>) -> PlotSpec {
        PlotSpec {
            kind: PlotKind::Scatter,
            x: "x".into(),
            y: "y".into(),
            z: z.into_iter().map(str::to_string).collect(),
            group: None,
            levels: None,
            colormap: None,
            at: Vec::new(),
            name: "s".into(),
            title: None,
            formats: vec![ImageFormat::Svg],
            look: Look::default(),
        }
    }

    fn svg_of(table: &ResultTable, spec: &PlotSpec, page: &Page) -> String {
        let font = Font::embedded();
        let fig = ScatterFigure {
            table,
            spec,
            font: &font,
            page,
        };
        crate::plot::scene(&fig, page).unwrap()
    }

    #[test]
    fn a_cell_of_the_binned_view_is_coloured_by_the_stable_fraction_of_its_designs() {
        // Stable more often to the right: cells from about 0 to 0.8.
        let t = table(30_000, 5, &|x, _| 0.8 * x);
        let spec = spec(None);
        let page = Page::screen((1200, 900));
        let font = Font::embedded();
        let fig = ScatterFigure {
            table: &t,
            spec: &spec,
            font: &font,
            page: &page,
        };
        let pts = fig.points();
        assert!(pts.binned());
        let col = |n: &str| t.column(n).unwrap().values.as_slice();
        let (xs, ys, iv) = (col("x"), col("y"), col(col::stable_intervals));
        let (xr, yr) = (
            padded_range(xs.iter().copied()),
            padded_range(ys.iter().copied()),
        );
        let bins = fig.bins(&pts, page.layout, (xr, yr));
        let (ex, ey) = (&bins.x.edges, &bins.y.edges);
        assert!(
            ex.len() > 10 && ey.len() > 10,
            "{} x {} cells",
            ex.len(),
            ey.len()
        );
        // Each cell's designs counted here from the table: those with x in [ex[i], ex[i + 1]) and
        // y in [ey[j], ey[j + 1]).
        let mut seen = 0;
        let mut fractions = Vec::new();
        for j in 0..ey.len() - 1 {
            for i in 0..ex.len() - 1 {
                let inside: Vec<usize> = (0..t.len())
                    .filter(|&r| xs[r] >= ex[i] && xs[r] < ex[i + 1])
                    .filter(|&r| ys[r] >= ey[j] && ys[r] < ey[j + 1])
                    .collect();
                seen += inside.len();
                let ok: Vec<usize> = inside
                    .iter()
                    .copied()
                    .filter(|&r| t.status[r] == Status::Ok)
                    .collect();
                let stable = ok.iter().filter(|&&r| iv[r] > 0.0).count();
                let want = if ok.is_empty() {
                    (!inside.is_empty()).then_some(FAINT)
                } else {
                    let f = stable as f64 / ok.len() as f64;
                    fractions.push(f);
                    Some(viridis((f * 128.0).round() / 128.0))
                };
                assert_eq!(bins.colour(bins.at(i, j), None), want, "cell ({i}, {j})");
            }
        }
        assert_eq!(seen, t.len(), "every design in one cell");
        let (lo, hi) = fractions
            .iter()
            .fold((1.0_f64, 0.0_f64), |(a, b), &f| (a.min(f), b.max(f)));
        assert!(lo < 0.15 && hi > 0.6, "fractions {lo} to {hi}");
        // The SVG draws those colours, and one polygon per cell at most.
        let svg = svg_of(&t, &spec, &page);
        let cells = super::super::map::cells::read_back::first_run(&svg);
        let wanted: Vec<[u8; 3]> = bins
            .cells
            .iter()
            .filter_map(|c| bins.colour(c, None))
            .map(|c| [c.0, c.1, c.2])
            .collect();
        assert!(!cells.is_empty() && cells.len() <= bins.cells.len());
        for c in &cells {
            assert!(
                wanted.contains(&rgb(&c.fill)),
                "{} is no cell's colour",
                c.fill
            );
        }
        for want in [
            "stable fraction of a cell",
            "designs, binned in cells of 0.05 m × 0.5 m",
        ] {
            assert!(svg.contains(want), "no {want:?}");
        }
        let stable = (0..t.len())
            .filter(|&r| t.status[r] == Status::Ok && iv[r] > 0.0)
            .count();
        let ok = t.status.iter().filter(|s| **s == Status::Ok).count();
        let legend = format!("{} of {} analysed designs stable", count(stable), count(ok));
        assert!(svg.contains(&legend), "no {legend:?}");
    }

    #[test]
    fn a_binned_scatter_coloured_by_z_shows_each_cells_mean() {
        let t = table(25_000, 8, &|_, _| 0.5);
        let spec = spec(Some("z"));
        let page = Page::screen((1200, 900));
        let font = Font::embedded();
        let fig = ScatterFigure {
            table: &t,
            spec: &spec,
            font: &font,
            page: &page,
        };
        let pts = fig.points();
        let col = |n: &str| t.column(n).unwrap().values.as_slice();
        let (xs, ys, zs) = (col("x"), col("y"), col("z"));
        let range = (
            padded_range(xs.iter().copied()),
            padded_range(ys.iter().copied()),
        );
        let bins = fig.bins(&pts, page.layout, range);
        let scale = bins.z_range().unwrap();
        let (ex, ey) = (&bins.x.edges, &bins.y.edges);
        let (nx, ny) = (ex.len() - 1, ey.len() - 1);
        for (j, i) in [(1, 1), (ny / 2, nx / 3), (ny - 2, nx - 2)] {
            let v: Vec<f64> = (0..t.len())
                .filter(|&r| xs[r] >= ex[i] && xs[r] < ex[i + 1])
                .filter(|&r| ys[r] >= ey[j] && ys[r] < ey[j + 1])
                .map(|r| zs[r])
                .filter(|z| z.is_finite())
                .collect();
            assert!(v.len() > 5, "cell ({i}, {j}): {} designs", v.len());
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let t = ((mean - scale.0) / (scale.1 - scale.0) * 128.0).round() / 128.0;
            assert_eq!(bins.colour(bins.at(i, j), Some(scale)), Some(viridis(t)));
        }
        let svg = svg_of(&t, &spec, &page);
        assert!(
            svg.contains("z (m), mean of a cell"),
            "the colour bar's name"
        );
    }

    #[test]
    fn a_large_scatter_is_a_bounded_number_of_elements() {
        let spec = spec(None);
        let page = Page::screen((1200, 900));
        let font = Font::embedded();
        for n in [50_000, 500_000] {
            let t = table(n, 2, &|x, y| x * y / 10.0);
            let fig = ScatterFigure {
                table: &t,
                spec: &spec,
                font: &font,
                page: &page,
            };
            let pts = fig.points();
            let col = |n: &str| t.column(n).unwrap().values.as_slice();
            let ranges = (
                padded_range(col("x").iter().copied()),
                padded_range(col("y").iter().copied()),
            );
            let cells = fig.bins(&pts, page.layout, ranges).cells.len();
            // At most the grid of the smallest cells, whose round steps are at least 8/√2 layout
            // pixels, over the plot (under 1 000 × 700 layout pixels).
            assert!(cells <= 178 * 125, "{cells} cells");
            let svg = svg_of(&t, &spec, &page);
            // A polygon a cell at most, the colour bar's rows, the axes and the text.
            let e = elements(&svg);
            assert!(
                e <= cells + 1_500,
                "{e} elements for {cells} cells and {n} designs"
            );
            assert!(circles(&svg).is_empty() && !polygons(&svg).is_empty());
            // A cell is a polygon edged in its colour (no seams), about 150 bytes.
            assert!(svg.len() < 160 * (cells + 1_500), "{} bytes", svg.len());
        }
    }

    #[test]
    fn points_are_drawn_translucent_in_an_order_that_ignores_their_class() {
        let spec = spec(None);
        let page = Page::screen((1200, 900));
        let t = table(3_000, 3, &|_, _| 0.3);
        let svg = svg_of(&t, &spec, &page);
        let points = circles(&svg);
        // The legend's dots are opaque; the points are not.
        let drawn: Vec<_> = points.iter().filter(|c| c.opacity < 1.0).collect();
        assert_eq!(drawn.len(), 3_000);
        assert!(drawn.iter().all(|c| c.opacity == POINT_ALPHA && c.r == 3.0));
        let class = |fill: &str| match rgb(fill) {
            [0, 158, 115] => 's',
            [213, 94, 0] => 'u',
            [212, 212, 212] => 'f',
            other => panic!("{other:?}"),
        };
        let seq: String = drawn.iter().map(|c| class(&c.fill)).collect();
        // Shuffled: the classes change about as often as chance has it (2 × 0.3 × 0.7 of the time
        // between stable and unstable), never one class after the other.
        let changes = seq
            .as_bytes()
            .windows(2)
            .filter(|w| w[0] != w[1] && w[0] != b'f' && w[1] != b'f')
            .count();
        assert!(changes > 1_000, "{changes} changes of class");
        assert!(seq.contains("su") && seq.contains("us") && seq.contains("fs"));
        let first_stable = seq.find('s').unwrap();
        let last_unstable = seq.rfind('u').unwrap();
        assert!(first_stable < 50 && last_unstable > 2_950);
        // The same designs with every class swapped are drawn in the same order, at the same places.
        let mut swapped = t.clone();
        let iv = swapped
            .columns
            .iter_mut()
            .find(|c| c.name == col::stable_intervals)
            .unwrap();
        for v in iv.values.iter_mut().filter(|v| v.is_finite()) {
            *v = 1.0 - *v;
        }
        let again = circles(&svg_of(&swapped, &spec, &page));
        let places = |c: &[super::super::map::cells::read_back::Circle]| -> Vec<(f64, f64)> {
            c.iter().filter(|c| c.opacity < 1.0).map(|c| c.c).collect()
        };
        assert_eq!(places(&points), places(&again));
        let swapped_seq: String = again
            .iter()
            .filter(|c| c.opacity < 1.0)
            .map(|c| class(&c.fill))
            .collect();
        let flip = |c: char| match c {
            's' => 'u',
            'u' => 's',
            f => f,
        };
        assert_eq!(swapped_seq, seq.chars().map(flip).collect::<String>());
        assert!(svg.contains("3 000 designs, a translucent point each, in shuffled order"));
    }

    /// Of the PNG's pixels in the plot that are coloured (a spread of more than 60 between their
    /// channels), the share nearer the stable colour than the unstable one.
    fn green_share(img: &image::RgbImage) -> f64 {
        let d = |p: [u8; 3], c: RGBColor| {
            let e = |a: u8, b: u8| (f64::from(a) - f64::from(b)).powi(2);
            e(p[0], c.0) + e(p[1], c.1) + e(p[2], c.2)
        };
        let (mut green, mut all) = (0, 0);
        for p in img.pixels() {
            let p = p.0;
            if p.iter().max().unwrap() - p.iter().min().unwrap() <= 60 {
                continue;
            }
            all += 1;
            if d(p, STABLE) < d(p, UNSTABLE) {
                green += 1;
            }
        }
        green as f64 / all as f64
    }

    #[test]
    fn the_green_of_the_point_view_is_as_common_as_stable_designs() {
        // 8.6 % stable, over designs dense enough that their points cover each other.
        let spec = spec(None);
        let page = Page::screen((1200, 900));
        let t = table(18_000, 11, &|_, _| 0.086);
        let img = raster(&svg_of(&t, &spec, &page), &page);
        let share = green_share(&img);
        assert!(
            share > 0.086 / 1.5 && share < 0.086 * 1.5,
            "green share {share}"
        );
    }
}
