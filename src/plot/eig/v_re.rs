//! The v–Re λ plot of [`super::eig`] (one bike, or several overlaid): one chart against speed with
//! the critical speeds labelled in a strip above it (their labels placed in rows so they never
//! overlap, leader lines down to the lines), the modes' names on their curves, optionally |Im λ| as
//! dashed curves, the legend (if any) and the note on what the window clipped below.

use super::super::canvas::Map2d;
use super::super::frame::{Chart2d, Frame, Margins, Sizes};
use super::super::legend::{self, Entry, Symbol};
use super::super::marks::{self, Pen};
use super::super::style::{self, CAPSIZE, DOUBLE, INK, NOTE, STABLE, WEAVE};
use super::super::{DrawResult, Figure, de};
use super::Plot;
use super::clip::inside;
use super::data::Data;
use super::layers::{Look, draw_eigenvalues, draw_hzero, draw_speed_lines, draw_stable, mesh};
use super::lines::{Branch, Dash, sparse};
use super::tags::{self, Obstacles, Wanted};
use crate::eigen::Mode;
use crate::plot::Backend;
use crate::plot::DrawError;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A branch drawn (pixels) and the index of its bike.
type Drawn = (usize, Branch<(f64, f64)>);

/// The eigenvalue plot.
pub(super) struct EigFigure<'a> {
    pub(super) plot: Plot<'a>,
    /// Each bike's data and name, the first the one shaded.
    pub(super) bikes: Vec<(&'a Data, &'a str)>,
    /// Also |Im λ|.
    pub(super) imag: bool,
    /// A marker at every sample.
    pub(super) markers: bool,
    /// A legend below the plot.
    pub(super) legend: bool,
    /// The legend says what the symbols mean (`--legend`), not only which bike is which.
    pub(super) symbols: bool,
    /// The value axis.
    pub(super) yr: (f64, f64),
}

impl Figure for EigFigure<'_> {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let frame = self.plot.open(root)?;
        let sz = frame.sz;
        let note = self.plot.note();
        let entries = if self.legend {
            self.legend_entries(&frame)
        } else {
            Vec::new()
        };
        // The note wraps on a narrow page (a journal column), each line right-aligned.
        let note_lines = match &note {
            Some(n) => frame.wrap(n, sz.tick, frame.w - 20)?,
            None => Vec::new(),
        };
        let line_h = (sz.tick * 1.4).round() as i32;
        let note_h = line_h * note_lines.len() as i32;
        let legend_h = if entries.is_empty() {
            0
        } else {
            frame.legend_height(&entries, frame.band_width())? + 6
        };
        let main = frame.above_band(note_h + legend_h);
        let margins = Margins::new([8, 28, 6, 6], sz, (4.6, 3.6));
        let xr = self.bikes[0].0.speed_axis();
        let marked = self.marked_speeds();
        let strip = LabelStrip::place(&frame, &marked, margins.plot_columns(&main), xr)?;
        let (_, chart_area) = main.split_vertically(strip.height);
        let mut chart = margins.build(&chart_area, xr, self.yr)?;
        let drawn = self.draw_chart(&frame, &mut chart, xr)?;
        let (_, plot_rows) = chart.plotting_area().get_pixel_range();
        let plot_top = plot_rows.start;
        strip.draw(&frame, &chart, self.yr.1, plot_top - margins.top)?;
        self.draw_tags(&frame, &chart, &drawn, xr)?;
        if !entries.is_empty() {
            let at = (20, frame.h - note_h - legend_h + 4);
            legend::draw(
                root,
                frame.font,
                &entries,
                sz.legend,
                at,
                frame.band_width(),
            )?;
        }
        let st = frame
            .font
            .text(sz.tick, NOTE)
            .pos(Pos::new(HPos::Right, VPos::Bottom));
        let last = note_lines.len() as i32 - 1;
        for (i, line) in note_lines.iter().enumerate() {
            let y = frame.h - 4 - line_h * (last - i as i32);
            root.draw_text(line, &st, (frame.w - 10, y)).map_err(de)?;
        }
        Ok(())
    }
}

impl EigFigure<'_> {
    /// The look of the lines of the `i`-th bike on a chart `plot_w` px wide.
    fn look(&self, sz: Sizes, s: f64, i: usize, plot_w: i32) -> Look {
        let count = self.bikes[0].0.speeds.count;
        Look {
            width: (2.0 * s).round().max(2.0),
            dash: Dash::nth(i),
            markers: self.markers || sparse(count, plot_w, 12.0),
            r: f64::from((sz.marker - 1).max(2)),
        }
    }

    /// The critical speeds of every bike, with their labels, colours and bikes' line styles.
    fn marked_speeds(&self) -> Vec<(f64, String, Symbol)> {
        let mut all: Vec<(f64, String, Symbol)> = Vec::new();
        for (d, _) in &self.bikes {
            all.extend(d.marked_speeds());
        }
        all.sort_by(|a, b| a.0.total_cmp(&b.0));
        all
    }

    /// The chart: the speed view, |Im λ| with `imag`, the eigenvalues and the double roots, of every
    /// bike; returns the branches drawn (pixels) with their bikes' indices.
    fn draw_chart<'c, DB: Backend + 'c>(
        &self,
        frame: &Frame<'_, DB>,
        chart: &mut Chart2d<'c, DB>,
        xr: (f64, f64),
    ) -> Result<Vec<Drawn>, DrawError> {
        let yr = self.yr;
        let l = frame.font.lambda();
        let y_desc = if self.imag {
            format!("Re {l} (1/s),  |Im {l}| (rad/s)")
        } else {
            format!("Re {l} (1/s)")
        };
        draw_stable(chart, self.bikes[0].0, xr, yr)?;
        frame.draw_mesh(chart, &mesh("speed v (m/s)", &y_desc))?;
        draw_hzero(chart, xr, yr)?;
        let (cols, _) = chart.plotting_area().get_pixel_range();
        let plot_w = cols.end - cols.start;
        for (i, (data, _)) in self.bikes.iter().enumerate() {
            draw_speed_lines(frame.root, chart, data, yr, frame.sz, Dash::nth(i))?;
        }
        let mut drawn = Vec::new();
        for (i, (data, _)) in self.bikes.iter().enumerate() {
            let look = self.look(frame.sz, frame.s, i, plot_w);
            if self.imag {
                draw_abs_im(frame.root, chart, data, yr, look, self.bikes.len() > 1)?;
            }
            let bs = draw_eigenvalues(
                frame.root,
                chart,
                data,
                |p| p.rep,
                |p| (p.v, p.z.re),
                |d| (d.speed, d.eigenvalue),
                (xr, yr),
                look,
            )?;
            drawn.extend(bs.into_iter().map(|b| (i, b)));
        }
        Ok(drawn)
    }

    /// The modes' names on the first bike's curves, clear of every curve and line.
    fn draw_tags<DB: Backend>(
        &self,
        frame: &Frame<'_, DB>,
        chart: &Chart2d<'_, DB>,
        drawn: &[(usize, Branch<(f64, f64)>)],
        xr: (f64, f64),
    ) -> DrawResult {
        let (cols, rows) = chart.plotting_area().get_pixel_range();
        let area = (
            f64::from(cols.start),
            f64::from(rows.start),
            f64::from(cols.end - cols.start),
            f64::from(rows.end - rows.start),
        );
        let mut obs = Obstacles::new();
        for (_, b) in drawn {
            obs.add_line(&b.pts);
        }
        let map = Map2d::of(chart.plotting_area());
        let px = |v: f64, y: f64| map.at((v, y));
        for (v, _, _) in self.marked_speeds() {
            if inside(v, xr) {
                obs.add_line(&[px(v, self.yr.0), px(v, self.yr.1)]);
            }
        }
        if self.yr.0 < 0.0 && self.yr.1 > 0.0 {
            obs.add_line(&[px(xr.0, 0.0), px(xr.1, 0.0)]);
        }
        let tag_px = frame.sz.label;
        let mut wanted = Vec::new();
        for mode in Mode::ALL {
            let lines: Vec<Vec<(f64, f64)>> = drawn
                .iter()
                .filter(|(i, b)| *i == 0 && b.mode == mode)
                .map(|(_, b)| b.pts.clone())
                .collect();
            if lines.is_empty() {
                continue;
            }
            let (w, h) = frame
                .root
                .estimate_text_size(mode.as_str(), &frame.font.text(tag_px, INK))
                .map_err(de)?;
            wanted.push(Wanted {
                mode,
                lines,
                size: (f64::from(w), f64::from(h)),
            });
        }
        let offset = (tag_px * 0.3).round().max(4.0);
        for (mode, r) in tags::place(&wanted, &obs, area, offset) {
            let c = style::darken(style::mode_color(mode), 0.15);
            frame
                .root
                .draw_text(
                    mode.as_str(),
                    &frame
                        .font
                        .text(tag_px, c)
                        .pos(Pos::new(HPos::Left, VPos::Top)),
                    (r.0.round() as i32, r.1.round() as i32),
                )
                .map_err(de)?;
        }
        Ok(())
    }

    /// The legend below the plot: the bikes of an overlay with their line styles, and with
    /// `--legend` what the symbols mean.
    fn legend_entries<DB: Backend>(&self, frame: &Frame<'_, DB>) -> Vec<Entry> {
        let l = frame.font.lambda();
        let mut e = Vec::new();
        if self.bikes.len() > 1 {
            for (i, (_, name)) in self.bikes.iter().enumerate() {
                let sym = match Dash::nth(i) {
                    Dash::Solid => Symbol::Line(INK, 2),
                    Dash::Dashed => Symbol::DashedLine(INK),
                    Dash::Dotted => Symbol::Dotted(INK),
                };
                e.push(Entry::new(sym, *name));
            }
        }
        if !self.symbols {
            return e;
        }
        for mode in Mode::ALL {
            if self
                .bikes
                .iter()
                .any(|(d, _)| d.pts.iter().any(|p| p.mode == mode))
            {
                e.push(Entry::new(
                    Symbol::Line(style::mode_color(mode), 2),
                    mode.as_str(),
                ));
            }
        }
        if self.imag {
            e.push(Entry::new(
                Symbol::Dashed(INK),
                format!("|Im {l}| of a pair"),
            ));
        }
        let first = self.bikes[0].0;
        if !first.stable.is_empty() {
            e.push(Entry::new(Symbol::Swatch(STABLE), "stable speeds"));
        }
        if first.critical.weave.is_some() {
            e.push(Entry::new(Symbol::Vertical(WEAVE), "weave speed"));
        }
        if first.critical.capsize.is_some() {
            e.push(Entry::new(Symbol::Vertical(CAPSIZE), "capsize speed"));
        }
        if self.bikes.iter().any(|(d, _)| !d.doubles.is_empty()) {
            e.push(Entry::new(Symbol::DoubleRoot(DOUBLE), "double root"));
        }
        e
    }
}

/// |Im λ| of each mode's complex pairs as dashed curves (in an overlay, in the bike's line style and
/// a lighter colour), broken where the pair is real or clipped.
fn draw_abs_im<DB: Backend>(
    root: &DrawingArea<DB, Shift>,
    chart: &Chart2d<'_, DB>,
    data: &Data,
    y: (f64, f64),
    look: Look,
    overlay: bool,
) -> DrawResult {
    let map = Map2d::of(chart.plotting_area());
    for mode in Mode::ALL.into_iter().rev() {
        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        // The points come grouped by speed, ascending.
        for at_speed in data.pts.chunk_by(|a, b| a.k == b.k) {
            let pair = at_speed.iter().find(|p| p.mode == mode && p.rep && !p.real);
            match pair {
                Some(p) if inside(p.z.im.abs(), y) => runs
                    .last_mut()
                    .into_iter()
                    .for_each(|r| r.push((p.v, p.z.im.abs()))),
                _ => {
                    if runs.last().is_some_and(|r| !r.is_empty()) {
                        runs.push(Vec::new());
                    }
                }
            }
        }
        let c = style::mode_color(mode);
        for r in runs.into_iter().filter(|r| r.len() > 1) {
            let px: Vec<(f64, f64)> = r.iter().map(|&p| map.at(p)).collect();
            if overlay {
                let pen = Pen::new(style::lighten(c, 0.45), look.width);
                look.dash.draw(root, &px, pen)?;
            } else {
                marks::dashed(root, &px, 9.0, 6.0, Pen::new(c, look.width))?;
            }
        }
    }
    Ok(())
}

/// The labels of the critical speeds, in rows in a strip above the plot area.
struct LabelStrip {
    labels: Vec<Label>,
    rows: i32,
    /// The height of a row (px).
    row_h: i32,
    /// The room between the lowest row and the plot area, for the leaders' bends (px).
    lead: i32,
    /// The height of the strip (px).
    height: i32,
}

impl LabelStrip {
    /// Measures and places the labels of the critical speeds `marked` over the plot columns `cols` of a
    /// chart of speeds `xr`.
    fn place<DB: Backend>(
        frame: &Frame<'_, DB>,
        marked: &[(f64, String, Symbol)],
        (px0, px1): (i32, i32),
        xr: (f64, f64),
    ) -> Result<LabelStrip, DrawError> {
        let (font, sz) = (frame.font, frame.sz);
        let to_px = |v: f64| px0 as f64 + (v - xr.0) / (xr.1 - xr.0) * f64::from(px1 - px0);
        let mut labels = Vec::with_capacity(marked.len());
        for (v, text, sym) in marked {
            let c = match sym {
                Symbol::Vertical(c) | Symbol::DoubleRoot(c) => *c,
                _ => INK,
            };
            let (tw, _) = frame
                .root
                .estimate_text_size(text, &font.text(sz.label, c))
                .map_err(de)?;
            labels.push(Label {
                v: *v,
                text: text.clone(),
                color: c,
                w: tw as i32,
                x: 0,
                row: 0,
            });
        }
        let gap = (sz.label * 0.9).round() as i32;
        let rows = place_labels(&mut labels, &to_px, 6, frame.w - 6, gap);
        let row_h = (sz.label * 1.5).round() as i32;
        let lead = (sz.label * 0.7).round() as i32;
        let height = if labels.is_empty() {
            4
        } else {
            rows * row_h + lead
        };
        Ok(LabelStrip {
            labels,
            rows,
            row_h,
            lead,
            height,
        })
    }

    /// Draws the labels and their leaders (absolute pixels on the root) down to the lines of `chart`
    /// at the value `top` (the top of the y range), the leaders ending where the lines are,
    /// unrounded; the strip ends at the pixel row `strip_bottom`.
    fn draw<DB: Backend>(
        &self,
        frame: &Frame<'_, DB>,
        chart: &Chart2d<'_, DB>,
        top: f64,
        strip_bottom: i32,
    ) -> DrawResult {
        let (root, font, sz) = (frame.root, frame.font, frame.sz);
        let (rows, row_h, lead) = (self.rows, self.row_h, self.lead);
        let plot_top = chart.plotting_area().get_pixel_range().1.start;
        let strip_top = strip_bottom - self.height;
        let map = Map2d::of(chart.plotting_area());
        for lab in &self.labels {
            let (lx, _) = map.at((lab.v, top));
            let ty = strip_top + (rows - 1 - lab.row) * row_h + 2;
            let bottom = f64::from(ty + row_h - 4);
            // The leader leaves the label's lower edge at the point nearest its line.
            let cx = lx.clamp(f64::from(lab.x + 4), f64::from(lab.x + lab.w - 4));
            let bend = f64::from(plot_top - lead / 2);
            let pts = [(cx, bottom), (lx, bend), (lx, f64::from(plot_top))];
            marks::line(root, &pts, Pen::new(lab.color, 1.0))?;
            root.draw_text(
                &lab.text,
                &font
                    .text(sz.label, lab.color)
                    .pos(Pos::new(HPos::Left, VPos::Top)),
                (lab.x, ty),
            )
            .map_err(de)?;
        }
        Ok(())
    }
}

/// A critical-speed label above the plot.
struct Label {
    v: f64,
    text: String,
    color: RGBColor,
    w: i32,
    /// Left edge (px).
    x: i32,
    /// Row, 0 nearest the plot.
    row: i32,
}

/// Places the labels (sorted by speed) in rows between `left` and `right` pixels, each as close to
/// centred on its line as the others allow, at least `gap` apart; returns the number of rows.
fn place_labels(
    labels: &mut [Label],
    to_px: &dyn Fn(f64) -> f64,
    left: i32,
    right: i32,
    gap: i32,
) -> i32 {
    if labels.is_empty() {
        return 0;
    }
    // Split into rows greedily: a row holds consecutive labels as long as they fit side by side.
    let mut rows: Vec<Vec<usize>> = vec![Vec::new()];
    let mut used = 0;
    for (i, l) in labels.iter().enumerate() {
        if used > 0 && used + gap + l.w > right - left {
            rows.push(Vec::new());
            used = 0;
        }
        used += if used > 0 { gap + l.w } else { l.w };
        if let Some(r) = rows.last_mut() {
            r.push(i);
        }
    }
    let n = rows.len() as i32;
    for (r, idx) in rows.iter().enumerate() {
        let mut prev_end = left - gap;
        for &i in idx {
            let centre = to_px(labels[i].v).round() as i32;
            let x = (centre - labels[i].w / 2).max(left).max(prev_end + gap);
            labels[i].x = x;
            labels[i].row = r as i32;
            prev_end = x + labels[i].w;
        }
        // Push back from the right edge.
        let mut next_start = right + gap;
        for &i in idx.iter().rev() {
            let x = labels[i].x.min(next_start - gap - labels[i].w);
            labels[i].x = x;
            next_start = x;
        }
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_never_overlap_and_stay_inside() {
        let mk = |v: f64, w: i32| Label {
            v,
            text: String::new(),
            color: INK,
            w,
            x: 0,
            row: 0,
        };
        // Three labels whose lines are close together, one near each edge.
        let mut labels = vec![
            mk(0.0, 150),
            mk(0.1, 150),
            mk(0.2, 150),
            mk(9.9, 160),
            mk(10.0, 160),
        ];
        let to_px = |v: f64| 100.0 + v * 80.0;
        let rows = place_labels(&mut labels, &to_px, 6, 1194, 14);
        assert_eq!(rows, 1);
        for l in &labels {
            assert!(l.x >= 6 && l.x + l.w <= 1194, "{} {}", l.x, l.w);
        }
        for p in labels.windows(2) {
            assert!(
                p[0].x + p[0].w + 14 <= p[1].x,
                "{} + {} vs {}",
                p[0].x,
                p[0].w,
                p[1].x
            );
        }
        // More than fit in one row: wrapped, and still no overlap within a row.
        let mut many: Vec<Label> = (0..12).map(|i| mk(f64::from(i) * 0.8, 200)).collect();
        let rows = place_labels(&mut many, &to_px, 6, 1194, 14);
        assert!(rows >= 2);
        for r in 0..rows {
            let row: Vec<&Label> = many.iter().filter(|l| l.row == r).collect();
            for p in row.windows(2) {
                assert!(p[0].x + p[0].w + 14 <= p[1].x);
            }
        }
    }
}
