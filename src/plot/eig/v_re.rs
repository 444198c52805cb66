//! The v–Re λ plot of [`super::eig`]: one chart against speed with the critical speeds labelled in a
//! strip above it (their labels placed in rows so they never overlap, leader lines down to the
//! lines), optionally |Im λ| as dashed curves, the legend in a column beside it.

use super::super::frame::{Chart2d, Frame, Margins, Sizes};
use super::super::legend::Symbol;
use super::super::marks;
use super::super::style::{self, INK};
use super::super::{DrawResult, Figure, de};
use super::Plot;
use super::clip::inside;
use super::data::Data;
use super::layers::{draw_eigenvalues, draw_speed_view};
use crate::eigen::Mode;
use crate::plot::DrawError;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The eigenvalue plot.
pub(super) struct EigFigure<'a> {
    pub(super) plot: Plot<'a>,
    /// Also |Im λ|.
    pub(super) imag: bool,
    /// The value axis.
    pub(super) yr: (f64, f64),
}

impl Figure for EigFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let data = &self.plot.p.data;
        let frame = self.plot.open(root, (1200.0, 800.0))?;
        let sz = frame.sz;
        let legend_w = (300.0 * frame.s).max(260.0).round() as i32;
        let margins = Margins::new([8, 28, 6, 10], sz, (4.6, 3.8));
        let (main, side) = frame.with_column(legend_w);
        let xr = data.speed_axis();
        let strip = LabelStrip::place(&frame, data, margins.plot_columns(&main), xr)?;
        let (_, chart_area) = main.split_vertically(strip.height);
        let mut chart = margins.build(&chart_area, xr, self.yr)?;
        self.draw_chart(&frame, &mut chart, xr)?;
        let (_, plot_rows) = chart.plotting_area().get_pixel_range();
        let plot_top = plot_rows.start;
        strip.draw(&frame, &chart, self.yr.1, plot_top - margins.top)?;
        let entries = data.legend(frame.font, self.imag, false);
        frame.draw_column_legend(&side, &entries, plot_top)
    }
}

impl EigFigure<'_> {
    /// The chart: the speed view, |Im λ| with `imag`, the eigenvalues and the double roots.
    fn draw_chart<'c, DB: DrawingBackend + 'c>(
        &self,
        frame: &Frame<'_, DB>,
        chart: &mut Chart2d<'c, DB>,
        xr: (f64, f64),
    ) -> DrawResult {
        let (data, yr) = (&self.plot.p.data, self.yr);
        let l = frame.font.lambda();
        let y_desc = if self.imag {
            format!("Re {l} (1/s),  |Im {l}| (rad/s)")
        } else {
            format!("Re {l} (1/s)")
        };
        draw_speed_view(frame, chart, data, (xr, yr), &y_desc)?;
        if self.imag {
            draw_abs_im(frame.root, chart, data, yr, frame.sz)?;
        }
        draw_eigenvalues(
            frame.root,
            chart,
            data,
            |p| p.rep,
            |p| (p.v, p.z.re),
            |d| (d.speed, d.eigenvalue),
            (xr, yr),
            frame.sz.marker,
        )
    }
}

/// |Im λ| of each mode's complex pairs as dashed curves, broken where the pair is real or clipped.
fn draw_abs_im<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &Chart2d<'_, DB>,
    data: &Data,
    y: (f64, f64),
    sz: Sizes,
) -> DrawResult {
    let width = (sz.marker - 1).max(2) as u32;
    for mode in Mode::ALL.into_iter().rev() {
        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        // The points come grouped by speed, ascending.
        for at_speed in data.pts.chunk_by(|a, b| a.v == b.v) {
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
        let style = style::line(style::mode_color(mode), width);
        for r in runs.into_iter().filter(|r| r.len() > 1) {
            let px: Vec<(i32, i32)> = r.iter().map(|p| chart.backend_coord(p)).collect();
            marks::dashed(root, &px, 9.0, 6.0, style)?;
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
    /// Measures and places the labels of `data`'s critical speeds over the plot columns `cols` of a
    /// chart of speeds `xr`.
    fn place<DB: DrawingBackend>(
        frame: &Frame<'_, DB>,
        data: &Data,
        (px0, px1): (i32, i32),
        xr: (f64, f64),
    ) -> Result<LabelStrip, DrawError> {
        let (font, sz) = (frame.font, frame.sz);
        let to_px = |v: f64| px0 as f64 + (v - xr.0) / (xr.1 - xr.0) * f64::from(px1 - px0);
        let marked = data.marked_speeds();
        let mut labels = Vec::with_capacity(marked.len());
        for (v, text, sym) in &marked {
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
    /// at the value `top` (the top of the y range); the strip ends at the pixel row `strip_bottom`.
    fn draw<DB: DrawingBackend>(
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
        for lab in &self.labels {
            let (lx, _) = chart.backend_coord(&(lab.v, top));
            let ty = strip_top + (rows - 1 - lab.row) * row_h + 2;
            let bottom = ty + row_h - 4;
            // The leader leaves the label's lower edge at the point nearest its line.
            let cx = lx.clamp(lab.x + 4, lab.x + lab.w - 4);
            let pts = vec![(cx, bottom), (lx, plot_top - lead / 2), (lx, plot_top)];
            root.draw(&PathElement::new(pts, style::line(lab.color, 1)))
                .map_err(de)?;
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
