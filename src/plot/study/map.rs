//! The map: a heat map of one result column with the stable region outlined and weave and capsize
//! contours.

use super::{PlotSpec, ResultTable, Slice, Status, column_label, titles, unit_of};
use crate::analysis::col;
use crate::plot::Backend;
use crate::plot::DrawError;
use crate::plot::Page;
use crate::plot::contour;
use crate::plot::font::Font;
use crate::plot::frame::{Chart2d, Frame, Margins, Mesh};
use crate::plot::legend::{self, Entry, Symbol};
use crate::plot::style::{self, CAPSIZE, INK, WEAVE};
use crate::plot::{DrawResult, Figure, de};
use crate::study::plot::Colormap;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Viridis, dark blue (t = 0) to yellow (t = 1).
pub(super) fn viridis(t: f64) -> RGBColor {
    super::colours::colour(Colormap::Viridis, t)
}

/// Cells with no value (an ok design without the quantity: no stable speed, no crossing).
const NONE: RGBColor = RGBColor(222, 222, 222);
/// Hatching of invalid and failed designs.
const BAD: RGBColor = RGBColor(150, 150, 150);

/// The edges of the cells centred on `v` (ascending): midpoints, the ends half a gap out.
pub(super) fn cell_edges(v: &[f64]) -> Vec<f64> {
    let n = v.len();
    let mut e = Vec::with_capacity(n + 1);
    e.push(v[0] - 0.5 * (v[1] - v[0]));
    for k in 0..n - 1 {
        e.push(0.5 * (v[k] + v[k + 1]));
    }
    e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
    e
}

/// The map of one plot of a study.
pub(super) struct MapFigure<'a> {
    pub(super) table: &'a ResultTable,
    pub(super) spec: &'a PlotSpec,
    pub(super) slice: &'a Slice,
    pub(super) font: &'a Font,
    /// The page it is drawn on.
    pub(super) page: &'a Page,
}

impl Figure for MapFigure<'_> {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (table, spec, sl, font) = (self.table, self.spec, self.slice, self.font);
        let zname = spec.z[0].as_str();
        let zlabel = column_label(zname, unit_of(table, zname), font);
        let (title, sub) = titles(table, spec, sl, font, &format!("map of {zlabel}"));
        let frame = Frame::open(root, font, self.page, &title, &sub, &[])?;
        let sz = frame.sz;
        let scale = self.colour_scale(zname);
        let entries = self.legend_entries(&scale);
        let band_h = frame.band_legend_height(&entries)? + 12;
        let bar_w = (sz.tick * 9.5).round() as i32;
        let (main, bar) = frame.above_band(band_h).split_horizontally(frame.w - bar_w);
        let (nx, ny) = (sl.xs.len(), sl.ys.len());
        let ex = cell_edges(&sl.xs);
        let ey = cell_edges(&sl.ys);
        let margins = Margins::new([8, 16, 8, 8], sz, (4.8, 3.8));
        let mut chart = margins.build(&main, (ex[0], ex[nx]), (ey[0], ey[ny]))?;
        let x_desc = column_label(&spec.x, unit_of(table, &spec.x), font);
        let y_desc = column_label(&spec.y, unit_of(table, &spec.y), font);
        let mesh = Mesh {
            x_desc: &x_desc,
            y_desc: &y_desc,
            labels: (10, 10),
            grid: None,
        };
        frame.draw_mesh(&mut chart, &mesh)?;
        self.draw_cells(&frame, &mut chart, &scale, (&ex, &ey))?;
        // Contours: weave (solid) and capsize (dashed); then the stable outline; then the values, on
        // top of every line.
        let mut lines = self.draw_speed_contours(&frame, &chart)?;
        self.draw_stable_outline(&frame, &chart, &mut lines)?;
        draw_contour_values(&frame, &lines)?;
        draw_colour_bar(&frame, &chart, &bar, &scale, &zlabel)?;
        frame.draw_band_legend(&entries, band_h, 4)
    }
}

/// The colour scale of a map, and what its cells hold besides values.
struct ColourScale<'a> {
    /// The column shown.
    zname: &'a str,
    lo: f64,
    hi: f64,
    /// The colour scale.
    map: Colormap,
    /// The column is the stable width, whose 0 is "none".
    is_width: bool,
    /// Some design is invalid, failed or excluded (hatched).
    any_bad: bool,
    /// Some hatched design is excluded by a constraint.
    any_excluded: bool,
    /// Some ok design has no value (grey).
    any_none: bool,
}

/// Whether an ok design's value `v` is "none": not finite, or (`is_width`) no stable width.
fn no_value(is_width: bool, v: f64) -> bool {
    !v.is_finite() || (is_width && v <= 0.0)
}

impl ColourScale<'_> {
    /// Whether an ok design's value `v` is "none".
    fn is_none(&self, v: f64) -> bool {
        no_value(self.is_width, v)
    }

    /// The colour of the value `v` (the scale quantised to 1/128 of its range: no visible step, and a
    /// smaller SVG).
    fn color(&self, v: f64) -> RGBColor {
        let t = ((v - self.lo) / (self.hi - self.lo) * 128.0).round() / 128.0;
        super::colours::colour(self.map, t)
    }
}

impl MapFigure<'_> {
    /// Whether the design at node (i, j) exists and is ok.
    fn ok(&self, i: usize, j: usize) -> bool {
        self.slice
            .row(i, j)
            .is_some_and(|r| self.table.status[r] == Status::Ok)
    }

    /// The value of `col` at node (i, j) (NaN where there is no design).
    fn at(&self, col: &str, i: usize, j: usize) -> f64 {
        self.slice
            .row(i, j)
            .map_or(f64::NAN, |r| self.table.value(col, r))
    }

    /// The nodes (i, j), a row at a time.
    fn nodes(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let nx = self.slice.xs.len();
        (0..self.slice.ys.len()).flat_map(move |j| (0..nx).map(move |i| (i, j)))
    }

    /// The colour scale of `zname`: over the finite values (from 0 for the stable width).
    fn colour_scale<'z>(&self, zname: &'z str) -> ColourScale<'z> {
        let is_width = zname == col::stable_width;
        let vals: Vec<f64> = self
            .nodes()
            .filter(|&(i, j)| self.ok(i, j))
            .map(|(i, j)| self.at(zname, i, j))
            .filter(|&v| !no_value(is_width, v))
            .collect();
        let (mut lo, mut hi) = vals
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        if is_width {
            lo = 0.0;
        }
        if !(lo.is_finite() && hi.is_finite()) {
            (lo, hi) = (0.0, 1.0);
        } else if hi <= lo {
            hi = lo + 1.0;
        }
        let map = self
            .spec
            .colormap
            .unwrap_or_else(|| super::colours::default_for(zname, lo, hi));
        if map == Colormap::Diverging {
            (lo, hi) = super::colours::centred(lo, hi);
        }
        let any_bad = self
            .nodes()
            .any(|(i, j)| self.slice.row(i, j).is_some() && !self.ok(i, j));
        let any_excluded = self.nodes().any(|(i, j)| {
            self.slice
                .row(i, j)
                .is_some_and(|r| self.table.status[r] == Status::Excluded)
        });
        let any_none = self
            .nodes()
            .any(|(i, j)| self.ok(i, j) && no_value(is_width, self.at(zname, i, j)));
        ColourScale {
            zname,
            lo,
            hi,
            map,
            is_width,
            any_bad,
            any_excluded,
            any_none,
        }
    }

    /// The legend: the stable outline and the contours the table has, the "none" and hatched cells
    /// there are.
    fn legend_entries(&self, scale: &ColourScale<'_>) -> Vec<Entry> {
        let table = self.table;
        let mut entries = Vec::new();
        if table.column(col::stable_width).is_some() {
            entries.push(Entry::new(
                Symbol::Line(INK, 3),
                "stable region (stable width > 0)",
            ));
        }
        // A contour's entry only where the slice has values of its column to draw it from.
        let has = |name: &str| {
            table.column(name).is_some()
                && self.nodes().any(|(i, j)| self.at(name, i, j).is_finite())
        };
        if has(col::weave_speed) {
            entries.push(Entry::new(Symbol::Line(WEAVE, 2), "weave speed (m/s)"));
        }
        if has(col::capsize_speed) {
            entries.push(Entry::new(
                Symbol::DashedLine(CAPSIZE),
                "capsize speed (m/s)",
            ));
        }
        if scale.any_none {
            let what = match scale.zname {
                col::stable_width => "no stable speed".to_string(),
                col::weave_speed => "no weave speed".to_string(),
                col::capsize_speed => "no capsize speed".to_string(),
                other => format!("no {}", other.replace('_', " ")),
            };
            entries.push(Entry::new(Symbol::Swatch(NONE), what));
        }
        if scale.any_bad {
            let what = if scale.any_excluded {
                "excluded, invalid or failed design"
            } else {
                "invalid or failed design"
            };
            entries.push(Entry::new(Symbol::Hatched(BAD), what));
        }
        entries
    }

    /// The cells between the edges `ex`, `ey`, a row at a time, neighbours of one colour merged into
    /// one rectangle; then the invalid and failed designs, hatched.
    fn draw_cells<DB: Backend>(
        &self,
        frame: &Frame<'_, DB>,
        chart: &mut Chart2d<'_, DB>,
        scale: &ColourScale<'_>,
        (ex, ey): (&[f64], &[f64]),
    ) -> DrawResult {
        let (nx, ny) = (self.slice.xs.len(), self.slice.ys.len());
        let mut cells = Vec::new();
        let mut bad_cells = Vec::new();
        for j in 0..ny {
            let mut run: Option<(usize, RGBColor)> = None;
            for i in 0..=nx {
                let c = if i == nx || self.slice.row(i, j).is_none() {
                    None
                } else if !self.ok(i, j) {
                    bad_cells.push([(ex[i], ey[j]), (ex[i + 1], ey[j + 1])]);
                    None
                } else {
                    let v = self.at(scale.zname, i, j);
                    Some(if scale.is_none(v) {
                        NONE
                    } else {
                        scale.color(v)
                    })
                };
                if let Some((start, rc)) = run
                    && c != Some(rc)
                {
                    cells.push(Rectangle::new(
                        [(ex[start], ey[j]), (ex[i], ey[j + 1])],
                        rc.filled(),
                    ));
                    run = None;
                }
                if run.is_none() {
                    run = c.map(|c| (i, c));
                }
            }
        }
        chart.draw_series(cells).map_err(de)?;
        for r in &bad_cells {
            let (a, b) = (chart.backend_coord(&r[0]), chart.backend_coord(&r[1]));
            let (x0, x1) = (a.0.min(b.0), a.0.max(b.0));
            let (y0, y1) = (a.1.min(b.1), a.1.max(b.1));
            frame
                .root
                .draw(&Rectangle::new([(x0, y0), (x1, y1)], WHITE.filled()))
                .map_err(de)?;
            legend::hatch(frame.root, (x0, y0), (x1, y1), 6, BAD)?;
        }
        Ok(())
    }

    /// The weave (solid) and capsize (dashed) speed contours, each over a white halo, at round
    /// levels; returns them with their values waiting to be placed.
    fn draw_speed_contours<DB: Backend>(
        &self,
        frame: &Frame<'_, DB>,
        chart: &Chart2d<'_, DB>,
    ) -> Result<Lines, DrawError> {
        let (root, sl) = (frame.root, self.slice);
        let mut lines = Lines::default();
        for (name, color, dashed) in [
            (col::weave_speed, WEAVE, false),
            (col::capsize_speed, CAPSIZE, true),
        ] {
            if self.table.column(name).is_none() {
                continue;
            }
            let z = |i: usize, j: usize| {
                if self.ok(i, j) {
                    self.at(name, i, j)
                } else {
                    f64::NAN
                }
            };
            let (lo, hi) = self
                .nodes()
                .map(|(i, j)| z(i, j))
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
            let levels = match &self.spec.levels {
                Some(l) => l.clone(),
                None => contour::levels(lo, hi, 6),
            };
            for level in levels {
                let id = lines.pending.len();
                let mut best: Option<(f64, Vec<(i32, i32)>)> = None;
                for line in contour::contour(&sl.xs, &sl.ys, &z, level) {
                    let px: Vec<(i32, i32)> = line.iter().map(|p| chart.backend_coord(p)).collect();
                    root.draw(&PathElement::new(px.clone(), style::line(WHITE, 5)))
                        .map_err(de)?;
                    if dashed {
                        crate::plot::marks::dashed(root, &px, 10.0, 6.0, style::line(color, 2))?;
                    } else {
                        root.draw(&PathElement::new(px.clone(), style::line(color, 2)))
                            .map_err(de)?;
                    }
                    let len = path_len(&px);
                    if best.as_ref().is_none_or(|(l, _)| len > *l) {
                        best = Some((len, px.clone()));
                    }
                    lines.drawn.push((id, px));
                }
                if let Some((len, px)) = best
                    && len > 60.0
                {
                    let text = style::tick(level);
                    lines
                        .pending
                        .push((id, text, style::darken(color, 0.2), px));
                } else {
                    lines.pending.push((id, String::new(), color, Vec::new()));
                }
            }
        }
        Ok(lines)
    }

    /// The outline of the stable region (stable width > 0), over a white halo, when the table has the
    /// stable width; it joins the lines the values avoid.
    fn draw_stable_outline<DB: Backend>(
        &self,
        frame: &Frame<'_, DB>,
        chart: &Chart2d<'_, DB>,
        lines: &mut Lines,
    ) -> DrawResult {
        if self.table.column(col::stable_width).is_none() {
            return Ok(());
        }
        // The 0-contour of the stable width, extrapolated beyond the region (not the cells' edges).
        let (nx, ny) = (self.slice.xs.len(), self.slice.ys.len());
        let w = |i: usize, j: usize| {
            self.ok(i, j).then(|| {
                let v = self.at(col::stable_width, i, j);
                if v.is_finite() { v } else { 0.0 }
            })
        };
        let field = contour::edge_field(nx, ny, &w);
        let z = |i: usize, j: usize| field[j * nx + i];
        for line in contour::contour(&self.slice.xs, &self.slice.ys, &z, 0.0) {
            let px: Vec<(i32, i32)> = line.iter().map(|p| chart.backend_coord(p)).collect();
            frame
                .root
                .draw(&PathElement::new(px.clone(), style::line(WHITE, 6)))
                .map_err(de)?;
            frame
                .root
                .draw(&PathElement::new(px.clone(), style::line(INK, 3)))
                .map_err(de)?;
            lines.drawn.push((usize::MAX, px));
        }
        Ok(())
    }
}

/// The lines drawn on a map and the contour values waiting to be placed.
#[derive(Default)]
struct Lines {
    /// Every piece drawn (pixels), with the id of its contour (`usize::MAX`: the stable outline).
    drawn: Vec<(usize, Vec<(i32, i32)>)>,
    /// The value of each contour, by id.
    pending: Vec<Pending>,
}

/// The contour values, each on the longest piece of its contour, where it covers no other line or
/// value, on a white box.
fn draw_contour_values<DB: Backend>(frame: &Frame<'_, DB>, lines: &Lines) -> DrawResult {
    let (root, font, sz) = (frame.root, frame.font, frame.sz);
    let mut boxes: Vec<(i32, i32, i32, i32)> = Vec::new();
    for (id, text, color, px) in lines.pending.iter().filter(|p| !p.1.is_empty()) {
        let st = font.text(sz.label * 0.9, *color);
        let (tw, th) = root.estimate_text_size(text, &st).map_err(de)?;
        let (tw, th) = (tw as i32 + 6, th as i32 + 2);
        let len = path_len(px);
        let free = |b: (i32, i32, i32, i32)| {
            boxes
                .iter()
                .all(|o| b.2 < o.0 || o.2 < b.0 || b.3 < o.1 || o.3 < b.1)
                && lines
                    .drawn
                    .iter()
                    .filter(|(other, _)| other != id)
                    .all(|(_, line)| !crosses(line, b))
        };
        let spots = [0.5, 0.35, 0.65, 0.2, 0.8, 0.1, 0.9];
        let found = spots
            .iter()
            .map(|f| point_along(px, f * len))
            .map(|(cx, cy)| (cx, cy, (cx - tw / 2, cy - th / 2, cx + tw / 2, cy + th / 2)))
            .find(|&(_, _, b)| free(b));
        if let Some((cx, cy, b)) = found {
            root.draw(&Rectangle::new(
                [(b.0, b.1), (b.2, b.3)],
                WHITE.mix(0.85).filled(),
            ))
            .map_err(de)?;
            root.draw_text(
                text,
                &st.pos(Pos::new(HPos::Center, VPos::Center)),
                (cx, cy),
            )
            .map_err(de)?;
            boxes.push(b);
        }
    }
    Ok(())
}

/// The colour bar in the column `bar`, as high as the chart's plot area, with its ticks and the
/// scale's name `zlabel` reading upwards right of them.
fn draw_colour_bar<DB: Backend>(
    frame: &Frame<'_, DB>,
    chart: &Chart2d<'_, DB>,
    bar: &DrawingArea<DB, Shift>,
    scale: &ColourScale<'_>,
    zlabel: &str,
) -> DrawResult {
    let (_, rows) = chart.plotting_area().get_pixel_range();
    let mut ticks = contour::levels(scale.lo, scale.hi, 6);
    if scale.is_width {
        ticks.insert(0, 0.0);
    }
    colour_bar(
        frame,
        bar,
        (rows.start, rows.end),
        (scale.lo, scale.hi),
        &ticks,
        |t| super::colours::colour(scale.map, t),
        zlabel,
    )
}

/// A colour bar in the column `bar` from pixel row `top` (the value `hi`) to `bottom` (`lo`): the
/// strip of `colour` (t from 0 at `lo` to 1 at `hi`), the values `ticks` marked, and `label` reading
/// upwards right of them. Maps, scatters and surfaces draw their bars with it.
pub(super) fn colour_bar<DB: Backend>(
    frame: &Frame<'_, DB>,
    bar: &DrawingArea<DB, Shift>,
    (top, bottom): (i32, i32),
    (lo, hi): (f64, f64),
    ticks: &[f64],
    colour: impl Fn(f64) -> RGBColor,
    label: &str,
) -> DrawResult {
    let (root, font, sz) = (frame.root, frame.font, frame.sz);
    let (bx, _) = bar.get_base_pixel();
    let (x0, x1) = (bx + 12, bx + 12 + (sz.tick * 1.4).round() as i32);
    colour_strip(root, (x0, x1), (top, bottom), colour)?;
    let tick_st = font
        .text(sz.tick, INK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let mut widest = 0;
    for &v in ticks {
        let y = bottom - ((v - lo) / (hi - lo) * f64::from(bottom - top)).round() as i32;
        root.draw(&PathElement::new(
            vec![(x1, y), (x1 + 5, y)],
            style::line(INK, 1),
        ))
        .map_err(de)?;
        let text = style::tick(v);
        widest = widest.max(root.estimate_text_size(&text, &tick_st).map_err(de)?.0 as i32);
        root.draw_text(&text, &tick_st, (x1 + 8, y)).map_err(de)?;
    }
    let name = font
        .text(sz.desc, INK)
        .pos(Pos::new(HPos::Center, VPos::Top))
        .transform(FontTransform::Rotate270);
    root.draw_text(label, &name, (x1 + 8 + widest + 12, (top + bottom) / 2))
        .map_err(de)
}

/// The length (px) of a polyline.
fn path_len(p: &[(i32, i32)]) -> f64 {
    p.windows(2)
        .map(|w| f64::from(w[1].0 - w[0].0).hypot(f64::from(w[1].1 - w[0].1)))
        .sum()
}

/// A contour value waiting to be placed: the contour's id, the text (empty: none), its colour, the
/// longest piece of the contour (pixels).
type Pending = (usize, String, RGBColor, Vec<(i32, i32)>);

/// Whether the polyline `p` passes through the box (x0, y0, x1, y1) (pixels), sampled every 2 px.
fn crosses(p: &[(i32, i32)], b: (i32, i32, i32, i32)) -> bool {
    let inside = |x: f64, y: f64| {
        x >= f64::from(b.0) && x <= f64::from(b.2) && y >= f64::from(b.1) && y <= f64::from(b.3)
    };
    p.windows(2).any(|w| {
        let (a, c) = (w[0], w[1]);
        let (dx, dy) = (f64::from(c.0 - a.0), f64::from(c.1 - a.1));
        let n = (dx.hypot(dy) / 2.0).ceil().max(1.0) as i32;
        (0..=n).any(|k| {
            let t = f64::from(k) / f64::from(n);
            inside(f64::from(a.0) + t * dx, f64::from(a.1) + t * dy)
        })
    })
}

/// The point at arc length `d` (px) along a polyline.
fn point_along(p: &[(i32, i32)], d: f64) -> (i32, i32) {
    let mut left = d;
    for w in p.windows(2) {
        let l = f64::from(w[1].0 - w[0].0).hypot(f64::from(w[1].1 - w[0].1));
        if l >= left && l > 0.0 {
            let t = left / l;
            return (
                w[0].0 + (t * f64::from(w[1].0 - w[0].0)).round() as i32,
                w[0].1 + (t * f64::from(w[1].1 - w[0].1)).round() as i32,
            );
        }
        left -= l;
    }
    p.last().copied().unwrap_or((0, 0))
}

/// A colour bar's strip from `top` (t = 1) to `bottom` (t = 0), one pixel row a colour of `colour`,
/// outlined.
pub(super) fn colour_strip<DB: Backend>(
    root: &DrawingArea<DB, Shift>,
    (x0, x1): (i32, i32),
    (top, bottom): (i32, i32),
    colour: impl Fn(f64) -> RGBColor,
) -> DrawResult {
    let n = (bottom - top).max(1);
    for k in 0..n {
        let t = 1.0 - f64::from(k) / f64::from(n - 1).max(1.0);
        root.draw(&Rectangle::new(
            [(x0, top + k), (x1, top + k + 1)],
            colour(t).filled(),
        ))
        .map_err(de)?;
    }
    root.draw(&Rectangle::new(
        [(x0, top), (x1, bottom)],
        style::line(INK, 1),
    ))
    .map_err(de)?;
    Ok(())
}
