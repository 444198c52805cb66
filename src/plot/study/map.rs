//! The map: a heat map of one result column with the stable region outlined and weave and capsize
//! contours.

use super::{PlotSpec, ResultTable, Slice, Status, column_label, titles, unit_of};
use crate::analysis::col;
use crate::plot::Backend;
use crate::plot::DrawError;
use crate::plot::Page;
use crate::plot::canvas::{Fine, Map2d};
use crate::plot::contour;
use crate::plot::font::Font;
use crate::plot::frame::{Chart2d, Frame, Margins, Mesh};
use crate::plot::legend::{Entry, Symbol};
use crate::plot::style::{self, CAPSIZE, INK, WEAVE};
use crate::plot::{DrawResult, Figure, de};
use crate::study::plot::Colormap;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

pub(super) mod cells;
use cells::{path_len, point_along};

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

    /// The cells between the edges `ex`, `ey`, seamless (`cells.rs`): a row at a time, neighbours
    /// of one colour merged into one polygon; the invalid and failed designs white, then hatched.
    fn draw_cells<DB: Backend>(
        &self,
        frame: &Frame<'_, DB>,
        chart: &mut Chart2d<'_, DB>,
        scale: &ColourScale<'_>,
        (ex, ey): (&[f64], &[f64]),
    ) -> DrawResult {
        let m = Map2d::of(chart.plotting_area());
        let colour = |i: usize, j: usize| -> Option<RGBColor> {
            self.slice.row(i, j)?;
            if !self.ok(i, j) {
                return Some(WHITE);
            }
            let v = self.at(scale.zname, i, j);
            Some(if scale.is_none(v) {
                NONE
            } else {
                scale.color(v)
            })
        };
        cells::draw_cells(frame.root, &m, (ex, ey), &colour)?;
        // The hatching over all of them (a run of bad cells in a row a box).
        let (nx, ny) = (self.slice.xs.len(), self.slice.ys.len());
        let bad = |i: usize, j: usize| self.slice.row(i, j).is_some() && !self.ok(i, j);
        let mut boxes = Vec::new();
        for j in 0..ny {
            let mut i = 0;
            while i < nx {
                if !bad(i, j) {
                    i += 1;
                    continue;
                }
                let start = i;
                while i < nx && bad(i, j) {
                    i += 1;
                }
                boxes.push((m.at((ex[start], ey[j])), m.at((ex[i], ey[j + 1]))));
            }
        }
        cells::hatch(frame.root, &boxes, 6.0, BAD, 1.0)
    }

    /// The weave (solid) and capsize (dashed) speed contours, each over a white halo, at round
    /// levels; returns them with their values waiting to be placed.
    fn draw_speed_contours<DB: Backend>(
        &self,
        frame: &Frame<'_, DB>,
        chart: &Chart2d<'_, DB>,
    ) -> Result<Lines, DrawError> {
        let (root, sl) = (frame.root, self.slice);
        let m = Map2d::of(chart.plotting_area());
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
                let mut best: Option<(f64, Vec<(f64, f64)>)> = None;
                for line in contour::contour(&sl.xs, &sl.ys, &z, level) {
                    let px: Vec<(f64, f64)> = line.iter().map(|&p| m.at(p)).collect();
                    cells::draw_line(root, &px, (color, 2.0), 5.0, dashed)?;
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
        let m = Map2d::of(chart.plotting_area());
        for line in contour::contour(&self.slice.xs, &self.slice.ys, &z, 0.0) {
            let px: Vec<(f64, f64)> = line.iter().map(|&p| m.at(p)).collect();
            cells::draw_line(frame.root, &px, (INK, 3.0), 6.0, false)?;
            lines.drawn.push((usize::MAX, px));
        }
        Ok(())
    }
}

/// The lines drawn on a map and the contour values waiting to be placed.
#[derive(Default)]
struct Lines {
    /// Every piece drawn (layout pixels), with the id of its contour (`usize::MAX`: the stable
    /// outline).
    drawn: Vec<(usize, Vec<(f64, f64)>)>,
    /// The value of each contour, by id.
    pending: Vec<Pending>,
}

/// The contour values, each on the longest piece of its contour, where it covers no other line or
/// value, on a white box.
fn draw_contour_values<DB: Backend>(frame: &Frame<'_, DB>, lines: &Lines) -> DrawResult {
    let (root, font, sz) = (frame.root, frame.font, frame.sz);
    let mut boxes: Vec<Box2> = Vec::new();
    for (id, text, color, px) in lines.pending.iter().filter(|p| !p.1.is_empty()) {
        let st = font.text(sz.label * 0.9, *color);
        let (tw, th) = root.estimate_text_size(text, &st).map_err(de)?;
        let (hw, hh) = (0.5 * f64::from(tw + 6), 0.5 * f64::from(th + 2));
        let len = path_len(px);
        let free = |b: Box2| {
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
            // The text is placed on whole layout pixels: the box around where it is.
            .map(|(cx, cy)| (cx.round(), cy.round()))
            .map(|(cx, cy)| (cx, cy, (cx - hw, cy - hh, cx + hw, cy + hh)))
            .find(|&(_, _, b)| free(b));
        if let Some((cx, cy, b)) = found {
            let corners = vec![(b.0, b.1), (b.2, b.1), (b.2, b.3), (b.0, b.3)];
            root.draw(&Fine::Polygon {
                pts: corners,
                color: WHITE,
                alpha: 0.85,
            })
            .map_err(de)?;
            root.draw_text(
                text,
                &st.pos(Pos::new(HPos::Center, VPos::Center)),
                (cx as i32, cy as i32),
            )
            .map_err(de)?;
            boxes.push(b);
        }
    }
    Ok(())
}

/// A box (x0, y0, x1, y1) in layout pixels.
type Box2 = (f64, f64, f64, f64);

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

/// A contour value waiting to be placed: the contour's id, the text (empty: none), its colour, the
/// longest piece of the contour (layout pixels).
type Pending = (usize, String, RGBColor, Vec<(f64, f64)>);

/// Whether the polyline `p` passes through the box `b`, sampled every 2 layout pixels.
fn crosses(p: &[(f64, f64)], b: Box2) -> bool {
    let inside = |x: f64, y: f64| x >= b.0 && x <= b.2 && y >= b.1 && y <= b.3;
    p.windows(2).any(|w| {
        let (a, c) = (w[0], w[1]);
        let (dx, dy) = (c.0 - a.0, c.1 - a.1);
        let n = (dx.hypot(dy) / 2.0).ceil().max(1.0) as i32;
        (0..=n).any(|k| {
            let t = f64::from(k) / f64::from(n);
            inside(a.0 + t * dx, a.1 + t * dy)
        })
    })
}

/// A colour bar's strip from `top` (t = 1) to `bottom` (t = 0), one layout pixel row a colour of
/// `colour`, each row reaching under the next (seamless, as the map's cells), outlined.
pub(super) fn colour_strip<DB: Backend>(
    root: &DrawingArea<DB, Shift>,
    (x0, x1): (i32, i32),
    (top, bottom): (i32, i32),
    colour: impl Fn(f64) -> RGBColor,
) -> DrawResult {
    let n = (bottom - top).max(1);
    let (l, r) = (f64::from(x0), f64::from(x1));
    for k in 0..n {
        let t = 1.0 - f64::from(k) / f64::from(n - 1).max(1.0);
        let y0 = f64::from(top + k);
        let y1 = y0
            + if k + 1 < n {
                1.0 + cells::overlap(1.0)
            } else {
                1.0
            };
        let pts = vec![(l, y0), (r, y0), (r, y1), (l, y1)];
        root.draw(&Fine::polygon(pts, colour(t))).map_err(de)?;
    }
    root.draw(&Rectangle::new(
        [(x0, top), (x1, bottom)],
        style::line(INK, 1),
    ))
    .map_err(de)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::cells::read_back::{first_run, raster, rgb};
    use super::*;
    use crate::plot::study::{PlotKind, TableColumn, select};
    use crate::study::look::Look;
    use crate::study::plot::ImageFormat;

    /// A 7 × 5 grid over `a` and `b`, `r` distinct at every node; the designs `bad` invalid.
    fn table(bad: &[(usize, usize)]) -> ResultTable {
        let r = |i: usize, j: usize| Some((i + 7 * j) as f64);
        grid_table((7, 5), &|i, j| {
            if bad.contains(&(i, j)) {
                Some(f64::NAN)
            } else {
                r(i, j)
            }
        })
    }

    /// An `nx` × `ny` grid over `a` and `b`: `r(i, j)` is `None` for no design, NaN for an invalid
    /// one, else the value of `r`.
    fn grid_table(
        (nx, ny): (usize, usize),
        r: &dyn Fn(usize, usize) -> Option<f64>,
    ) -> ResultTable {
        let (mut a, mut b, mut rs, mut status) = (vec![], vec![], vec![], vec![]);
        for j in 0..ny {
            for i in 0..nx {
                let Some(v) = r(i, j) else { continue };
                a.push(0.1 * i as f64);
                b.push(2.0 + 0.5 * j as f64);
                rs.push(v);
                status.push(if v.is_nan() {
                    Status::Invalid
                } else {
                    Status::Ok
                });
            }
        }
        let col = |name: &str, param: bool, values: Vec<f64>| TableColumn {
            name: name.into(),
            unit: "m".into(),
            param,
            values,
        };
        ResultTable {
            name: "grid".into(),
            columns: vec![col("a", true, a), col("b", true, b), col("r", false, rs)],
            status,
            ..ResultTable::default()
        }
    }

    fn spec() -> PlotSpec {
        PlotSpec {
            kind: PlotKind::Map,
            x: "a".into(),
            y: "b".into(),
            z: vec!["r".into()],
            group: None,
            levels: None,
            colormap: Some(Colormap::Viridis),
            at: Vec::new(),
            name: "m".into(),
            title: None,
            formats: vec![ImageFormat::Svg],
            look: Look::default(),
        }
    }

    fn svg_of(table: &ResultTable, page: &Page) -> String {
        let spec = spec();
        let slice = select(table, &spec).unwrap();
        let font = Font::embedded();
        let fig = MapFigure {
            table,
            spec: &spec,
            slice: &slice,
            font: &font,
            page,
        };
        crate::plot::scene(&fig, page).unwrap()
    }

    /// A paper column: 89 mm at 8 pt, 300 dpi; about 1.96 PNG pixels to the layout pixel.
    fn paper() -> Page {
        let look = Look {
            size: Some("89mm".parse().unwrap()),
            ..Look::default()
        };
        look.page((1200, 900), &crate::plot::Font::embedded())
            .unwrap()
    }

    #[test]
    fn neighbouring_cells_overlap_with_no_gap_in_unrounded_coordinates() {
        for page in [Page::screen((1200, 900)), paper()] {
            let svg = svg_of(&table(&[]), &page);
            let cells = first_run(&svg);
            assert_eq!(cells.len(), 35, "one polygon a cell (every colour differs)");
            assert!(cells.iter().all(|c| c.opacity == 1.0), "opaque cells");
            assert!(
                cells
                    .iter()
                    .flat_map(|c| c.pts.iter())
                    .any(|&(x, y)| x.fract() != 0.0 || y.fract() != 0.0),
                "every cell coordinate is whole"
            );
            let boxes: Vec<(usize, (f64, f64, f64, f64))> = cells
                .iter()
                .enumerate()
                .map(|(k, c)| (k, c.bbox()))
                .collect();
            // The true edges: every cell's left and top (a cell reaches only right and down).
            let key = |v: f64| (v * 100.0).round() as i64;
            let mut lefts: Vec<i64> = boxes.iter().map(|b| key(b.1.0)).collect();
            let mut tops: Vec<i64> = boxes.iter().map(|b| key(b.1.1)).collect();
            lefts.sort_unstable();
            lefts.dedup();
            tops.sort_unstable();
            tops.dedup();
            assert_eq!((lefts.len(), tops.len()), (7, 5));
            let width = f64::from((lefts[1] - lefts[0]) as i32) / 100.0;
            let height = f64::from((tops[1] - tops[0]) as i32) / 100.0;
            let at = |x: i64, y: i64| {
                boxes
                    .iter()
                    .find(|b| key(b.1.0) == x && key(b.1.1) == y)
                    .copied()
                    .unwrap_or_else(|| panic!("no cell at {x}, {y}"))
            };
            for (ti, &y) in tops.iter().enumerate() {
                for (li, &x) in lefts.iter().enumerate() {
                    let (k, b) = at(x, y);
                    // Under the right neighbour, drawn later, by some of it but not all of it.
                    if let Some(&nx) = lefts.get(li + 1) {
                        let (kn, n) = at(nx, y);
                        assert!(kn > k, "the right neighbour is drawn later");
                        assert!(b.2 >= n.0 + 0.25 && b.2 < n.2, "{b:?} and {n:?}: a gap");
                    } else {
                        assert!(
                            (b.2 - b.0 - width).abs() < 0.02,
                            "the last column reaches out"
                        );
                    }
                    if let Some(&ny) = tops.get(ti + 1) {
                        let (kn, n) = at(x, ny);
                        assert!(kn > k, "the row below is drawn later");
                        assert!(b.3 >= n.1 + 0.25 && b.3 < n.3, "{b:?} over {n:?}: a gap");
                    } else {
                        assert!(
                            (b.3 - b.1 - height).abs() < 0.02,
                            "the last row reaches out"
                        );
                    }
                }
            }
        }
    }

    /// Whether `p` is inside the polygon `poly` (even-odd rule).
    fn inside(poly: &[(f64, f64)], p: (f64, f64)) -> bool {
        let mut c = false;
        for k in 0..poly.len() {
            let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
            if (a.1 > p.1) != (b.1 > p.1) && p.0 < a.0 + (p.1 - a.1) / (b.1 - a.1) * (b.0 - a.0) {
                c = !c;
            }
        }
        c
    }

    #[test]
    fn no_background_shows_between_cells_in_the_png() {
        // A column at 300 dpi (about 1.96 PNG pixels to the layout pixel), and 2.7 in at 8.5 pt and
        // 250 dpi (about 1.36).
        let other = Look {
            size: Some("2.7in".parse().unwrap()),
            font_size: Some(8.5),
            dpi: Some(250.0),
            ..Look::default()
        };
        for (seed, page) in [
            (2011, paper()),
            (7, paper()),
            (
                42,
                other
                    .page((1200, 900), &crate::plot::Font::embedded())
                    .unwrap(),
            ),
        ] {
            no_background_between_cells(seed, &page);
        }
    }

    /// Missing and invalid designs (white, hatched) among runs of one colour and single cells, at
    /// random from `seed`; the first column and row are there, so the grid is whole.
    fn no_background_between_cells(mut seed: u64, page: &Page) {
        let (nx, ny) = (13, 9);
        let mut kinds = Vec::new();
        for _ in 0..nx * ny {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            kinds.push(seed >> 33);
        }
        let r = |i: usize, j: usize| {
            let k = kinds[j * nx + i];
            match k % 10 {
                _ if i == 0 || j == 0 || (i, j) == (nx - 1, ny - 1) => Some((k % 5) as f64),
                0 | 1 => None,
                2 | 3 => Some(f64::NAN),
                _ => Some((k % 5) as f64),
            }
        };
        let svg = svg_of(&grid_table((nx, ny), &r), page);
        let cells = first_run(&svg);
        let img = raster(&svg, page);
        let s = f64::from(page.pixels().0) / f64::from(page.layout.0);
        // The grid: the cells' bounds (the last column and row reach nowhere), in equal steps.
        let (x0, y0, x1, y1) = cells.iter().map(|c| c.bbox()).fold(
            (f64::MAX, f64::MAX, f64::MIN, f64::MIN),
            |(a, b, c, d), (e, f, g, h)| (a.min(e), b.min(f), c.max(g), d.max(h)),
        );
        let (w, h) = ((x1 - x0) / nx as f64, (y1 - y0) / ny as f64);
        // What shows in each cell: the last polygon over its centre (none: the background).
        let shown: Vec<Option<[u8; 3]>> = (0..nx * ny)
            .map(|k| {
                let centre = (
                    x0 + (k % nx) as f64 * w + 0.5 * w,
                    y0 + (k / nx) as f64 * h + 0.5 * h,
                );
                cells
                    .iter()
                    .rev()
                    .find(|c| inside(&c.pts, centre))
                    .map(|c| rgb(&c.fill))
            })
            .collect();
        assert!(
            shown.iter().filter(|c| c.is_none()).count() > 5,
            "some cells are empty"
        );
        assert!(shown.contains(&Some([255, 255, 255])), "some are hatched");
        // Every PNG pixel among cells that are all coloured: within the range of their colours, each
        // channel (a seam would bring in the white background), the cells within a layout pixel
        // of it counted.
        let mut checked = 0;
        for py in ((y0 * s).ceil() as u32 + 1)..((y1 * s).floor() as u32 - 1) {
            for px in ((x0 * s).ceil() as u32 + 1)..((x1 * s).floor() as u32 - 1) {
                // The pixel, a layout pixel wider each way (a cell's corner may show the colour
                // above it that far).
                let (lx, ly) = (f64::from(px) / s - x0 - 1.0, f64::from(py) / s - y0 - 1.0);
                let (lx, ly) = (lx.max(0.0), ly.max(0.0));
                let (lx1, ly1) = (lx + 2.0 + 1.0 / s, ly + 2.0 + 1.0 / s);
                let cols =
                    ((lx / w).floor() as usize)..=(((lx1 / w).ceil() as usize) - 1).min(nx - 1);
                let rows =
                    ((ly / h).floor() as usize)..=(((ly1 / h).ceil() as usize) - 1).min(ny - 1);
                let touching: Option<Vec<[u8; 3]>> = rows
                    .flat_map(|b| cols.clone().map(move |a| (a, b)))
                    .map(|(a, b)| shown[b * nx + a].filter(|c| *c != [255, 255, 255]))
                    .collect();
                let Some(touching) = touching else { continue };
                let p = img.get_pixel(px, py).0;
                for ch in 0..3 {
                    let hi = touching.iter().map(|c| c[ch]).max().unwrap();
                    assert!(
                        p[ch] <= hi.saturating_add(2),
                        "pixel ({px}, {py}) is {p:?}, lighter than the cells {touching:?}"
                    );
                }
                checked += 1;
            }
        }
        assert!(checked > 15_000, "{checked} pixels checked");
    }
}
