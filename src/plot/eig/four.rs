//! The four views of [`super::eig4`] in a 2 × 2 grid, each a step of its own: v–Re λ, v–Im λ, the
//! complex plane (Re λ–Im λ) and the 3-D curve (v, Re λ, Im λ); the legend with the critical speeds'
//! values in a band below.

use super::super::canvas::Fine;
use super::super::frame::{Box3d, Frame, Margins, set_view};
use super::super::legend;
use super::super::marks::Map3d;
use super::super::style::{self, INK, NOTE, ZERO, ZERO_UNDER};
use super::super::{DrawResult, Figure, de};
use super::Plot;
use super::clip::inside;
use super::data::{Data, Pt};
use super::layers::{Look, draw_eigenvalues, draw_hzero, draw_speed_view, mesh};
use super::lines::{Branch, Dash, branches, draw_branches, sparse};
use crate::eigen::Mode;
use crate::plot::Backend;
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
    /// A marker at every sample.
    pub(super) markers: bool,
}

impl Figure for Eig4Figure<'_> {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let data = &self.plot.p.data;
        let frame = self.plot.open(root)?;
        let sz = frame.sz;
        let entries = data.legend(frame.font, false, true);
        let legend_w = balanced_width(&frame, &entries)?;
        let band_h = frame.legend_height(&entries, legend_w)? + 28;
        let panels = frame.above_band(band_h).split_evenly((2, 2));
        let views = Views {
            frame: &frame,
            data,
            margins: Margins::new([10, 30, 4, 8], sz, (4.6, 3.6)),
            xr: data.speed_axis(),
            rer: self.rer,
            imr: self.imr,
            look: Look {
                width: (2.0 * frame.s).round().max(2.0),
                dash: Dash::Solid,
                markers: self.markers || sparse(data.speeds.count, frame.w / 3, 12.0),
                r: f64::from((sz.marker - 1).max(2)),
            },
        };
        views.draw_v_re(&panels[0])?;
        views.draw_v_im(&panels[1])?;
        views.draw_complex_plane(&panels[2])?;
        views.draw_3d(&panels[3])?;
        let at = ((frame.w - legend_w) / 2, frame.h - band_h + 8);
        legend::draw(root, frame.font, &entries, sz.legend, at, legend_w)
    }
}

/// The narrowest width (px, at most the band's) that wraps `entries` into as few rows as the band's
/// width does, so no row holds a lone entry the others could share.
fn balanced_width<DB: Backend>(
    frame: &Frame<'_, DB>,
    entries: &[super::super::legend::Entry],
) -> Result<i32, DrawError> {
    let full = frame.band_width();
    let h = frame.legend_height(entries, full)?;
    let mut w = full;
    while w > full / 3 && frame.legend_height(entries, w - 10)? == h {
        w -= 10;
    }
    Ok(w)
}

/// What the four views share: the frame, the data, the chart margins, the axes and the marker size.
struct Views<'f, 'a, DB: Backend> {
    frame: &'f Frame<'a, DB>,
    data: &'f Data,
    margins: Margins,
    /// The speed axis.
    xr: (f64, f64),
    /// The Re λ axis.
    rer: (f64, f64),
    /// The Im λ axis.
    imr: (f64, f64),
    /// How the lines look.
    look: Look,
}

impl<DB: Backend> Views<'_, '_, DB> {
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
            self.look,
        )
        .map(|_| ())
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
            self.look,
        )
        .map(|_| ())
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
        // The axes through 0 lie on the grid lines of the ticks 0, at plotters' whole pixels.
        if rer.0 < 0.0 && rer.1 > 0.0 {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(0.0, imr.0), (0.0, imr.1)],
                    style::line(ZERO_UNDER, 1),
                )))
                .map_err(de)?;
        }
        let drawn = draw_eigenvalues(
            frame.root,
            &mut chart,
            data,
            |_| true,
            |p| (p.z.re, p.z.im),
            |d| (d.eigenvalue, 0.0),
            (rer, imr),
            self.look,
        )?;
        self.draw_speed_arrows(&drawn)?;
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

    /// Arrowheads along the branches `drawn` (pixels) of the complex plane pointing the way the
    /// speed increases, at every 2 m/s (or a fifth of the range), where the branch moves.
    fn draw_speed_arrows(&self, drawn: &[Branch<(f64, f64)>]) -> DrawResult {
        let s = self.data.speeds;
        let step = self.data.step();
        let every = if s.max - s.min >= 4.0 {
            2.0
        } else {
            (s.max - s.min) / 5.0
        };
        let size = self.look.r * 2.5 + 4.0;
        for b in drawn {
            if b.pts.len() < 3 {
                continue;
            }
            let n = b.pts.len();
            let mut target = (b.ends.0 / every).floor() * every + every;
            while target < b.ends.1 {
                // The sample nearest the target speed along this branch (its speeds are evenly
                // spaced from the first), and its neighbours for the direction.
                let i = (((target - b.ends.0) / step).round() as usize).clamp(1, n - 2);
                let (p, q) = (b.pts[i - 1], b.pts[i + 1]);
                let (dx, dy) = (q.0 - p.0, q.1 - p.1);
                let len = dx.hypot(dy);
                if len > 1.5 {
                    let (ux, uy) = (dx / len, dy / len);
                    let tip = b.pts[i];
                    let c = style::darken(style::mode_color(b.mode), 0.1);
                    let base = (tip.0 - ux * size, tip.1 - uy * size);
                    let half = size * 0.45;
                    let tri = vec![
                        tip,
                        (base.0 - uy * half, base.1 + ux * half),
                        (base.0 + uy * half, base.1 - ux * half),
                    ];
                    self.frame.root.draw(&Fine::polygon(tri, c)).map_err(de)?;
                }
                target += every;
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
        let mut chart = b.build(&area, 4)?;
        set_view(&mut chart, 0.55, 0.3, 0.9);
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
        // The curve at plotters' projection of its unrounded points.
        let map = Map3d::of(&chart, (xr, rer, imr));
        let px = |c: &(f64, f64, f64)| map.at(*c);
        let (w, h) = area.dim_in_pixel();
        let bs = branches(&data.pts, |_| true, at, px, 0.25 * f64::from(w.min(h)));
        let look = self.look;
        draw_branches(
            frame.root,
            &bs,
            px,
            (look.width, look.dash),
            look.markers,
            look.r,
        )?;
        let gap = (frame.sz.tick * 1.5).round() as i32;
        let (im_desc, re_desc) = (format!("Im {l} (rad/s)"), format!("Re {l} (1/s)"));
        // The speed name back along its axis, which falls to the right, and the depth name running
        // out to the right: both clear of their axes' tick labels.
        frame.name_axes_3d_anchored(
            edges.pixels(&chart),
            ["speed v (m/s)", &im_desc, &re_desc],
            gap,
            3 * gap,
            HPos::Left,
        )
    }
}
