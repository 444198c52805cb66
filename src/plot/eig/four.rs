//! The four views of [`super::eig4`] in a 2 × 2 grid, each a step of its own: v–Re λ, v–Im λ, the
//! complex plane (Re λ–Im λ) and the 3-D curve (v, Re λ, Im λ); the legend with the critical speeds'
//! values in a band below.

use super::super::frame::{Box3d, Frame, Margins, set_view};
use super::super::marks;
use super::super::style::{self, INK, NOTE, ZERO};
use super::super::{DrawResult, Figure, de};
use super::Plot;
use super::clip::inside;
use super::data::{Data, Pt};
use super::layers::{draw_eigenvalues, draw_hzero, draw_speed_view, marks_of, mesh};
use crate::eigen::Mode;
use crate::plot::DrawError;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The four views.
pub(super) struct Eig4Figure<'a> {
    pub(super) plot: Plot<'a>,
    /// The Re λ axis.
    pub(super) rer: (f64, f64),
    /// The Im λ axis.
    pub(super) imr: (f64, f64),
}

impl Figure for Eig4Figure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let data = &self.plot.p.data;
        let frame = self.plot.open(root, (1600.0, 1200.0))?;
        let sz = frame.sz;
        let entries = data.legend(frame.font, false, true);
        let band_h = frame.band_legend_height(&entries)? + 16;
        let panels = frame.above_band(band_h).split_evenly((2, 2));
        let views = Views {
            frame: &frame,
            data,
            margins: Margins::new([10, 30, 4, 8], sz, (4.6, 3.6)),
            xr: data.speed_axis(),
            rer: self.rer,
            imr: self.imr,
            r: (sz.marker - 1).max(2),
        };
        views.draw_v_re(&panels[0])?;
        views.draw_v_im(&panels[1])?;
        views.draw_complex_plane(&panels[2])?;
        views.draw_3d(&panels[3])?;
        frame.draw_band_legend(&entries, band_h, 8)
    }
}

/// What the four views share: the frame, the data, the chart margins, the axes and the marker size.
struct Views<'f, 'a, DB: DrawingBackend> {
    frame: &'f Frame<'a, DB>,
    data: &'f Data,
    margins: Margins,
    /// The speed axis.
    xr: (f64, f64),
    /// The Re λ axis.
    rer: (f64, f64),
    /// The Im λ axis.
    imr: (f64, f64),
    /// Marker radius (px).
    r: i32,
}

impl<DB: DrawingBackend> Views<'_, '_, DB> {
    /// Draws a view's caption, centred in a strip at the top of its panel; returns the rest.
    fn caption(
        &self,
        panel: &DrawingArea<DB, Shift>,
        text: &str,
    ) -> Result<DrawingArea<DB, Shift>, DrawError> {
        let sz = self.frame.sz;
        let ch = (sz.desc * 1.7).round() as i32;
        let (cap, rest) = panel.split_vertically(ch);
        let (w, _) = cap.dim_in_pixel();
        cap.draw_text(
            text,
            &self
                .frame
                .font
                .text(sz.desc, INK)
                .pos(Pos::new(HPos::Center, VPos::Center)),
            (w as i32 / 2, ch / 2),
        )
        .map_err(de)?;
        Ok(rest)
    }

    /// View 1: Re λ against speed.
    fn draw_v_re(&self, panel: &DrawingArea<DB, Shift>) -> DrawResult {
        let (data, xr, rer) = (self.data, self.xr, self.rer);
        let l = self.frame.font.lambda();
        let area = self.caption(panel, &format!("Re {l} against speed"))?;
        let mut chart = self.margins.build(&area, xr, rer)?;
        draw_speed_view(
            self.frame,
            &mut chart,
            data,
            (xr, rer),
            &format!("Re {l} (1/s)"),
        )?;
        draw_eigenvalues(
            self.frame.root,
            &mut chart,
            data,
            |p| p.rep,
            |p| (p.v, p.z.re),
            |d| (d.speed, d.eigenvalue),
            (xr, rer),
            self.r,
        )
    }

    /// View 2: Im λ of the complex pairs against speed.
    fn draw_v_im(&self, panel: &DrawingArea<DB, Shift>) -> DrawResult {
        let (data, xr, imr) = (self.data, self.xr, self.imr);
        let l = self.frame.font.lambda();
        let caption = format!("Im {l} of the complex pairs against speed");
        let area = self.caption(panel, &caption)?;
        let mut chart = self.margins.build(&area, xr, imr)?;
        draw_speed_view(
            self.frame,
            &mut chart,
            data,
            (xr, imr),
            &format!("Im {l} (rad/s)"),
        )?;
        draw_eigenvalues(
            self.frame.root,
            &mut chart,
            data,
            |p| !p.real,
            |p| (p.v, p.z.im),
            |d| (d.speed, 0.0),
            (xr, imr),
            self.r,
        )
    }

    /// View 3: the eigenvalues in the complex plane, with where the speed range starts and ends.
    fn draw_complex_plane(&self, panel: &DrawingArea<DB, Shift>) -> DrawResult {
        let (frame, data, rer, imr) = (self.frame, self.data, self.rer, self.imr);
        let l = frame.font.lambda();
        let area = self.caption(panel, "the eigenvalues in the complex plane")?;
        let mut chart = self.margins.build(&area, rer, imr)?;
        let (re_desc, im_desc) = (format!("Re {l} (1/s)"), format!("Im {l} (rad/s)"));
        frame.draw_mesh(&mut chart, &mesh(&re_desc, &im_desc))?;
        draw_hzero(&mut chart, rer, imr)?;
        if rer.0 < 0.0 && rer.1 > 0.0 {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(0.0, imr.0), (0.0, imr.1)],
                    style::line(ZERO, 2),
                )))
                .map_err(de)?;
        }
        draw_eigenvalues(
            frame.root,
            &mut chart,
            data,
            |_| true,
            |p| (p.z.re, p.z.im),
            |d| (d.eigenvalue, 0.0),
            (rer, imr),
            self.r,
        )?;
        // Where the speed range starts and ends, next to the weave branch.
        let end_style = frame.font.text(frame.sz.tick, NOTE);
        for (v, at_start) in [(data.speeds.min, true), (data.speeds.max, false)] {
            let start = data
                .pts
                .iter()
                .find(|p| p.v == v && p.mode == Mode::Weave && p.z.im >= 0.0)
                .filter(|p| inside(p.z.re, rer) && inside(p.z.im, imr));
            if let Some(p) = start {
                let (bx, by) = chart.backend_coord(&(p.z.re, p.z.im));
                let (dx, anchor) = if at_start {
                    (10, HPos::Left)
                } else {
                    (-10, HPos::Right)
                };
                frame
                    .root
                    .draw_text(
                        &format!("v = {}", style::tick(v)),
                        &end_style.clone().pos(Pos::new(anchor, VPos::Bottom)),
                        (bx + dx, by - 6),
                    )
                    .map_err(de)?;
            }
        }
        Ok(())
    }

    /// View 4: the 3-D curve (v, Re λ up, Im λ in depth), with the plane Re λ = 0.
    fn draw_3d(&self, panel: &DrawingArea<DB, Shift>) -> DrawResult {
        let (frame, data, xr, rer, imr) = (self.frame, self.data, self.xr, self.rer, self.imr);
        let l = frame.font.lambda();
        let area = self.caption(panel, &format!("3-D: v, Re {l} (up), Im {l} (depth)"))?;
        let b = Box3d {
            x: xr,
            y: rer,
            z: imr,
        };
        let mut chart = b.build(&area, 10)?;
        set_view(&mut chart, 0.55, 0.3, 0.84);
        let edges = b.edges(&chart);
        // No Im tick label at the corner shared with the speed axis (the labels would overlap).
        let corner = edges.x.2;
        let tol = 1e-9 * (1.0 + corner.abs());
        frame.draw_axes_3d(&mut chart, 2, (6, 6, 5), (corner, tol))?;
        // The plane Re λ = 0, the stability boundary.
        if rer.0 < 0.0 && rer.1 > 0.0 {
            let plane = vec![
                (xr.0, 0.0, imr.0),
                (xr.1, 0.0, imr.0),
                (xr.1, 0.0, imr.1),
                (xr.0, 0.0, imr.1),
            ];
            chart
                .draw_series(std::iter::once(Polygon::new(
                    plane,
                    ZERO.mix(0.05).filled(),
                )))
                .map_err(de)?;
        }
        let at =
            |p: &Pt| (inside(p.z.re, rer) && inside(p.z.im, imr)).then_some((p.v, p.z.re, p.z.im));
        marks::draw(&mut chart, &marks_of(&data.pts, |_| true, at), self.r)?;
        let gap = (frame.sz.tick * 2.4).round() as i32;
        let (im_desc, re_desc) = (format!("Im {l} (rad/s)"), format!("Re {l} (1/s)"));
        frame.name_axes_3d(
            edges.pixels(&chart),
            ["speed v (m/s)", &im_desc, &re_desc],
            gap,
            gap / 2,
        )
    }
}
