//! The root-locus figure of [`super::root_locus`]: one complex-plane panel per speed, the branches
//! of the closed-loop poles for k > 0 (solid) and k < 0 (light), the open-loop poles as crosses and
//! the zeros as rings, the legend in a column beside the panels.

use super::super::canvas::{Fine, Map2d};
use super::super::font::Font;
use super::super::frame::{Chart2d, Frame, Margins, Mesh};
use super::super::legend::{Entry, Symbol};
use super::super::marks::{self, Pen};
use super::super::style::{self, GRID_BOLD, GRID_LIGHT, INK, NOTE, ZERO};
use super::super::{DrawResult, Figure, de};
use super::speed_color;
use crate::control::{Branch, C64};
use crate::plot::Backend;
use crate::plot::Page;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// One speed's locus.
pub(super) struct Panel {
    pub(super) speed: f64,
    pub(super) poles: Vec<C64>,
    pub(super) zeros: Vec<C64>,
    pub(super) pos: Vec<Branch>,
    pub(super) neg: Vec<Branch>,
}

pub(super) struct LocusFigure<'a> {
    pub(super) font: &'a Font,
    /// The page it is drawn on.
    pub(super) page: &'a Page,
    pub(super) name: &'a str,
    pub(super) what: String,
    pub(super) panels: Vec<Panel>,
}

impl Panel {
    /// The window: the open-loop poles and zeros with room around them for the branches between;
    /// the branches that leave for infinity leave it.
    fn window(&self) -> ((f64, f64), (f64, f64)) {
        let pts = || self.poles.iter().chain(&self.zeros);
        let lo = pts().map(|z| z.re).fold(f64::INFINITY, f64::min);
        let hi = pts().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = if lo.is_finite() {
            (lo, hi)
        } else {
            (-1.0, 1.0)
        };
        let pad = (0.25 * (hi - lo)).max(2.0);
        let re = (lo - pad, hi + pad);
        let im_max = pts().map(|z| z.im.abs()).fold(0.0, f64::max);
        let half = (1.5 * im_max).max(0.35 * (re.1 - re.0));
        (re, (-half, half))
    }
}

impl Figure for LocusFigure<'_> {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let sub = format!(
            "root locus of u = −k·y, {}: closed-loop poles for |k| from 1e-3 to 1e5",
            self.what
        );
        let frame = Frame::open(root, self.font, self.page, self.name, &sub, &[])?;
        let legend_w = (230.0 * frame.s).max(210.0).round() as i32;
        let light = style::lighten(INK, 0.55);
        let entries = vec![
            Entry::new(Symbol::Line(INK, 3), "k > 0"),
            Entry::new(Symbol::Line(light, 2), "k < 0"),
            Entry::new(Symbol::Cross(INK), "open-loop poles"),
            Entry::new(Symbol::Ring(INK), "zeros"),
        ];
        let (main, side) = frame.with_legend(legend_w, &entries)?;
        let areas = main.split_evenly((1, self.panels.len().max(1)));
        let head = (frame.sz.sub * 1.9).round() as i32;
        let margins = Margins::new([8, 20, 8, 6], frame.sz, (4.0, 3.6));
        let mut top = None;
        for (panel, area) in self.panels.iter().zip(&areas) {
            let (w, _) = area.dim_in_pixel();
            area.draw_text(
                &format!("v = {} m/s", style::sig4(panel.speed)),
                &frame
                    .font
                    .text(frame.sz.desc, INK)
                    .pos(Pos::new(HPos::Center, VPos::Center)),
                (w as i32 / 2, head / 2),
            )
            .map_err(de)?;
            let (_, body) = area.split_vertically(head);
            let (re, im) = panel.window();
            let mut chart = margins.build(&body, re, im)?;
            frame.draw_mesh(
                &mut chart,
                &Mesh {
                    x_desc: "Re (1/s)",
                    y_desc: "Im (rad/s)",
                    labels: (6, 7),
                    grid: Some((GRID_LIGHT.into(), GRID_BOLD.into())),
                },
            )?;
            draw_panel(&frame, &chart, panel, re, im)?;
            let (_, rows) = chart.plotting_area().get_pixel_range();
            top.get_or_insert(rows.start);
        }
        frame.draw_side_legend(&side, &entries, top.unwrap_or(frame.top))?;
        if side.band.is_some() {
            // A caption says the rest on a narrow page.
            return Ok(());
        }
        let note_y = top.unwrap_or(frame.top)
            + frame.legend_height(&entries, 0)?
            + (frame.sz.legend * 1.2).round() as i32;
        let (sx, _) = side.area.get_base_pixel();
        for (i, line) in [
            "one colour per branch;",
            "branches that leave",
            "the window go to ∞",
        ]
        .iter()
        .enumerate()
        {
            root.draw_text(
                line,
                &frame.font.text(frame.sz.legend * 0.9, NOTE),
                (
                    sx + 4,
                    note_y + i as i32 * (frame.sz.legend * 1.3).round() as i32,
                ),
            )
            .map_err(de)?;
        }
        Ok(())
    }
}

fn draw_panel<DB: Backend>(
    frame: &Frame<'_, DB>,
    chart: &Chart2d<'_, DB>,
    panel: &Panel,
    re: (f64, f64),
    im: (f64, f64),
) -> DrawResult {
    // The data at their unrounded layout pixels.
    let map = Map2d::of(chart.plotting_area());
    let root = frame.root;
    // The axes through 0, on the grid lines of the ticks 0: at plotters' whole pixels, as the grid.
    let area = chart.plotting_area();
    area.draw(&PathElement::new(
        vec![(re.0, 0.0), (re.1, 0.0)],
        style::line(ZERO, 1),
    ))
    .map_err(de)?;
    if re.0 < 0.0 && re.1 > 0.0 {
        area.draw(&PathElement::new(
            vec![(0.0, im.0), (0.0, im.1)],
            style::line(ZERO, 1),
        ))
        .map_err(de)?;
    }
    let w = f64::from((frame.sz.marker - 1).max(2));
    for (light, branches) in [(true, &panel.neg), (false, &panel.pos)] {
        for (i, b) in branches.iter().enumerate() {
            let c = speed_color(i);
            let (c, width) = if light {
                (style::lighten(c, 0.55), w)
            } else {
                (c, w + 1.0)
            };
            for run in clipped(&b.poles, re, im) {
                let px: Vec<(f64, f64)> = run.into_iter().map(|p| map.at(p)).collect();
                marks::line(root, &px, Pen::new(c, width))?;
            }
        }
    }
    let r = f64::from(frame.sz.marker + 3);
    for p in &panel.poles {
        marks::cross(root, map.at((p.re, p.im)), r, Pen::new(INK, 2.0))?;
    }
    for z in &panel.zeros {
        let ring = Fine::circle(map.at((z.re, z.im)), r, INK, false, 2.0);
        root.draw(&ring).map_err(de)?;
    }
    Ok(())
}

/// The polyline through `pts` cut to the window `re` × `im`: the runs inside it, each segment that
/// crosses the border cut where it crosses (Liang–Barsky), so no line is drawn along the border.
fn clipped(pts: &[C64], re: (f64, f64), im: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    for seg in pts.windows(2) {
        let (a, b) = ((seg[0].re, seg[0].im), (seg[1].re, seg[1].im));
        let Some((t0, t1)) = clip_segment(a, b, re, im) else {
            open = false;
            continue;
        };
        let at = |t: f64| (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
        if !open || t0 > 0.0 {
            runs.push(vec![at(t0)]);
        }
        if let Some(run) = runs.last_mut() {
            run.push(at(t1));
        }
        open = t1 >= 1.0;
    }
    runs
}

/// The parameters (t0, t1) within [0, 1] of the part of the segment a → b inside the box.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    re: (f64, f64),
    im: (f64, f64),
) -> Option<(f64, f64)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - re.0),
        (dx, re.1 - a.0),
        (-dy, a.1 - im.0),
        (dy, im.1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1 && t0.is_finite() && t1.is_finite()).then_some((t0, t1))
}
