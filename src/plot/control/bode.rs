//! The Bode figure of [`super::bode`]: the magnitude (dB) above the phase (deg) against log ω, one
//! line per speed in its colour, the legend of the speeds in a column beside them.

use super::super::canvas::{Fine, Map2d};
use super::super::font::Font;
use super::super::frame::{Chart2d, Frame, Margins};
use super::super::legend::{Entry, Symbol};
use super::super::style::{self, GRID_BOLD, GRID_LIGHT, INK};
use super::super::{DrawResult, Figure, de};
use super::{decade_label, speed_color};
use crate::control::FrequencyPoint;
use crate::plot::Backend;
use crate::plot::Page;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The figure: one table per speed.
pub(super) struct BodeFigure<'a> {
    pub(super) font: &'a Font,
    /// The page it is drawn on.
    pub(super) page: &'a Page,
    pub(super) name: &'a str,
    /// "steer torque to lean angle".
    pub(super) what: String,
    /// (speed, rows).
    pub(super) lines: Vec<(f64, Vec<FrequencyPoint>)>,
}

/// The range of `values` (finite ones) with a margin of 5 % each side.
fn padded(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1.0);
    (lo - pad, hi + pad)
}

impl Figure for BodeFigure<'_> {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let sub = format!("Bode plot, {}: frequency ω in rad/s, log scale", self.what);
        let frame = Frame::open(root, self.font, self.page, self.name, &sub, &[])?;
        let legend_w = (220.0 * frame.s).max(200.0).round() as i32;
        let entries: Vec<Entry> = self
            .lines
            .iter()
            .enumerate()
            .map(|(i, (v, _))| {
                Entry::new(
                    Symbol::Line(speed_color(i), 2),
                    format!("v = {} m/s", style::sig4(*v)),
                )
            })
            .collect();
        let (main, side) = frame.with_legend(legend_w, &entries)?;
        let (_, h) = main.dim_in_pixel();
        let (upper, lower) = main.split_vertically(h as i32 / 2);
        let rows = || self.lines.iter().flat_map(|(_, r)| r.iter());
        let first = rows().next().map_or(0.1, |r| r.omega);
        let last = rows().last().map_or(10.0, |r| r.omega);
        let xr = (first.log10(), last.log10().max(first.log10() + 1e-9));
        let margins = Margins::new([8, 28, 10, 6], frame.sz, (4.6, 3.6));
        let mag = padded(rows().map(|r| r.magnitude_db));
        let phase = padded(rows().map(|r| r.phase_deg));
        let mut top = margins.build(&upper, xr, mag)?;
        self.mesh(&frame, &mut top, xr, "magnitude (dB)", "")?;
        self.draw_lines(&top, |r| r.magnitude_db)?;
        let mut bottom = margins.build(&lower, xr, phase)?;
        self.mesh(
            &frame,
            &mut bottom,
            xr,
            "phase (deg)",
            "frequency ω (rad/s)",
        )?;
        self.draw_lines(&bottom, |r| r.phase_deg)?;
        let (_, plot_rows) = top.plotting_area().get_pixel_range();
        frame.draw_side_legend(&side, &entries, plot_rows.start)
    }
}

impl BodeFigure<'_> {
    fn mesh<DB: Backend>(
        &self,
        frame: &Frame<'_, DB>,
        chart: &mut Chart2d<'_, DB>,
        xr: (f64, f64),
        y_desc: &str,
        x_desc: &str,
    ) -> DrawResult {
        let decades = (xr.1 - xr.0).ceil().max(1.0) as usize;
        let xfmt = |x: &f64| decade_label(*x);
        let yfmt = |y: &f64| style::tick(*y);
        let (labels, desc) = frame.fit_mesh(chart, (2 * decades + 1, 7), x_desc, y_desc)?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .x_labels(2 * decades + 1)
            .y_labels(labels.1)
            .x_label_formatter(&xfmt)
            .y_label_formatter(&yfmt)
            .label_style(frame.font.text(frame.sz.tick, INK))
            .axis_desc_style(frame.font.text(desc, INK))
            .axis_style(style::line(INK, 1))
            .max_light_lines(1)
            .light_line_style(GRID_LIGHT)
            .bold_line_style(GRID_BOLD)
            .draw()
            .map_err(de)
    }

    /// One line per speed, at the unrounded layout pixels of (log10 ω, `y`): the frequency axis is
    /// a linear axis of log10 ω, so [`Map2d`] maps it.
    fn draw_lines<DB: Backend>(
        &self,
        chart: &Chart2d<'_, DB>,
        y: fn(&FrequencyPoint) -> f64,
    ) -> DrawResult {
        let area = chart.plotting_area();
        let map = Map2d::of(area);
        // The first speed last, on top.
        for (i, (_, rows)) in self.lines.iter().enumerate().rev() {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| y(r).is_finite())
                .map(|r| map.at((r.omega.log10(), y(r))))
                .collect();
            if pts.len() > 1 {
                area.draw(&Fine::path(pts, speed_color(i), 2.0))
                    .map_err(de)?;
            }
        }
        Ok(())
    }
}
