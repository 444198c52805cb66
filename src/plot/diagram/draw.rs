//! The drawing of the bike diagram, in named steps: the frame (title, warnings, legend column), the
//! view (equal scales fitted to the scene), the ground and grid, the wheels, the steer axis and fork
//! offset, the bodies, the total centre of mass, the body names, the dimension lines, the head angle,
//! the coordinate frames, the legend and the note on reading the dumbbells.

use super::super::font::Font;
use super::super::frame::{Chart2d, Frame, Margins, Mesh, Sizes};
use super::super::legend::{self, Entry, Symbol};
use super::super::style::{self, GRID_LIGHT, INK, NOTE, WARN};
use super::super::{DrawResult, Figure, de};
use super::scene::{FORK, Scene};
use super::shapes::{Boxed, WHEEL, coordinate_frame, dimension, dotted, ring};
use crate::plot::DrawError;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::f64::consts::PI;

/// The ground below y = 0.
const EARTH: RGBColor = RGBColor(238, 232, 220);
/// The steer axis.
const AXIS: RGBColor = RGBColor(40, 40, 40);
/// The xy frame.
const XY_FRAME: RGBColor = RGBColor(150, 40, 40);
/// The steer-axis frame uv.
const UV_FRAME: RGBColor = RGBColor(40, 90, 150);

/// The bike diagram of one scene.
pub(super) struct DiagramFigure<'a> {
    pub(super) scene: &'a Scene,
    pub(super) font: &'a Font,
    pub(super) name: &'a str,
    pub(super) axes: bool,
}

impl Figure for DiagramFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let sc = self.scene;
        let warnings: Vec<String> = sc
            .warnings
            .iter()
            .map(|w| format!("warning: {w}"))
            .collect();
        let frame = Frame::open(
            root,
            self.font,
            (1200.0, 800.0),
            self.name,
            &subtitle(sc),
            &warnings,
        )?;
        let sz = frame.sz;
        let legend_w = (330.0 * frame.s).max(280.0).round() as i32;
        let (main, side) = frame.with_column(legend_w);
        let margins = Margins::new([8, 24, 8, 8], sz, (4.0, 3.8));
        let view = View::fit(sc, sz, margins.plot_size(&main));
        let mut chart = margins.build(&main, view.xr, view.yr)?;
        draw_ground_and_grid(&frame, &mut chart, &view)?;
        let sheet = Sheet {
            frame: &frame,
            scene: sc,
            chart: &chart,
            view,
        };
        sheet.draw_wheels()?;
        sheet.draw_steer_axis()?;
        sheet.draw_bodies()?;
        let mut placed = sheet.draw_total_com()?;
        sheet.draw_body_names(&mut placed)?;
        sheet.draw_dimensions()?;
        sheet.draw_head_angle(&placed)?;
        if self.axes {
            sheet.draw_coordinate_frames()?;
        }
        let (_, plot_rows) = chart.plotting_area().get_pixel_range();
        let entries = legend_entries(sc, self.axes);
        frame.draw_column_legend(&side, &entries, plot_rows.start)?;
        draw_dumbbell_note(&frame, &side, &entries, plot_rows.start)
    }
}

/// An angle in degrees, two decimals at most ("72.5°").
fn deg(a: f64) -> String {
    let t = format!("{:.2}", a.to_degrees());
    format!("{}°", t.trim_end_matches('0').trim_end_matches('.'))
}

/// "wheelbase 1.02 m, trail 0.08 m, head angle 72° (steer axis tilt 18°), total mass 94 kg".
fn subtitle(sc: &Scene) -> String {
    format!(
        "wheelbase {} m, trail {} m, head angle {} (steer axis tilt {}){}",
        style::sig4(sc.wheelbase),
        style::sig4(sc.trail),
        deg(PI / 2.0 - sc.lam),
        deg(sc.lam),
        match sc.com {
            Some((_, m)) => format!(", total mass {} kg", style::sig4(m)),
            None => String::new(),
        }
    )
}

/// The chart's ranges (m) and scale (px per m), the same both ways.
#[derive(Clone, Copy)]
struct View {
    xr: (f64, f64),
    yr: (f64, f64),
    scale: f64,
    /// The room below the ground for the dimension lines (px).
    below_px: f64,
}

impl View {
    /// Equal scales that fit the scene into a plotting area of `plot` px (width, height), with room
    /// below the ground for the dimension lines, centred across; vertically, the room below the ground
    /// is kept and the rest put on top.
    fn fit(sc: &Scene, sz: Sizes, plot: (i32, i32)) -> View {
        let pw = f64::from(plot.0).max(50.0);
        let ph = f64::from(plot.1).max(50.0);
        let (bx0, bx1, by0, by1) = sc.extent();
        let below_px = (sz.label * 5.6).round();
        let above_px = sz.label * 2.2;
        let side_px = sz.label * 1.5;
        // Pixels = side_px + scale (metres) + side_px across, below_px + scale (metres) + above_px up.
        let (dx, dy) = ((bx1 - bx0).max(1e-3), (by1 - by0.min(0.0)).max(1e-3));
        let scale = ((pw - 2.0 * side_px) / dx)
            .min((ph - below_px - above_px) / dy)
            .max(1e-3);
        let x0 = bx0 - side_px / scale;
        let x1 = bx1 + side_px / scale;
        let y0 = by0.min(0.0) - below_px / scale;
        let (cx, hw) = (0.5 * (x0 + x1), 0.5 * pw / scale);
        View {
            xr: (cx - hw, cx + hw),
            yr: (y0, y0 + ph / scale),
            scale,
            below_px,
        }
    }

    /// The grid step: 0.1, 0.2, 0.5, 1, 2, 5… m, the finest with at most 16 lines along the longer
    /// side (of any finite span: the step is computed from the span's decade, not searched).
    fn grid_step(&self) -> f64 {
        let span = (self.xr.1 - self.xr.0).max(self.yr.1 - self.yr.0);
        if !(span.is_finite() && span > 1.6) {
            return 0.1;
        }
        let need = span / 16.0;
        let mag = 10f64.powi(need.log10().floor() as i32);
        [1.0, 2.0, 5.0, 10.0]
            .into_iter()
            .map(|k| k * mag)
            .find(|&step| span / step <= 16.0)
            .unwrap_or(10.0 * mag)
    }
}

/// The ground (shaded below y = 0, under the grid), the grid and axes, then the ground line.
fn draw_ground_and_grid<DB: DrawingBackend>(
    frame: &Frame<'_, DB>,
    chart: &mut Chart2d<'_, DB>,
    view: &View,
) -> DrawResult {
    let (xr, yr) = (view.xr, view.yr);
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(xr.0, yr.0), (xr.1, 0.0)],
            EARTH.filled(),
        )))
        .map_err(de)?;
    let step = view.grid_step();
    // At most about 17 labels a side, whatever the ranges (a step of 0.1 m for a tiny view).
    let nx = ((xr.1 - xr.0) / step).round().min(40.0) as usize + 1;
    let ny = ((yr.1 - yr.0) / step).round().min(40.0) as usize + 1;
    let mesh = Mesh {
        x_desc: "x: forward from the rear contact (m)",
        y_desc: "y: height (m)",
        labels: (nx, ny),
        grid: Some((GRID_LIGHT.into(), GRID_LIGHT.mix(0.9).into())),
    };
    frame.draw_mesh(chart, &mesh)?;
    frame
        .root
        .draw(&PathElement::new(
            vec![
                chart.backend_coord(&(xr.0, 0.0)),
                chart.backend_coord(&(xr.1, 0.0)),
            ],
            style::line(style::darken(EARTH, 0.55), 2),
        ))
        .map_err(de)
}

/// The scene on its chart: what the drawing steps after the grid share.
struct Sheet<'f, 'a, 'c, DB: DrawingBackend> {
    frame: &'f Frame<'a, DB>,
    scene: &'f Scene,
    chart: &'f Chart2d<'c, DB>,
    view: View,
}

impl<DB: DrawingBackend> Sheet<'_, '_, '_, DB> {
    /// A point of the scene (m) in pixels.
    fn px(&self, p: (f64, f64)) -> (i32, i32) {
        self.chart.backend_coord(&p)
    }

    /// A length of the scene (m) in pixels.
    fn len_px(&self, m: f64) -> i32 {
        (m * self.view.scale).round() as i32
    }

    /// The steer axis as drawn: its foot, its direction, and the ends of its dotted line (distances
    /// along it, m) from below the ground to the top of the picture.
    fn steer_axis_span(&self) -> ((f64, f64), (f64, f64), f64, f64) {
        let (p0, d) = self.scene.steer_axis();
        let (xr, yr) = (self.view.xr, self.view.yr);
        let t_lo = -0.6 * self.view.below_px / self.view.scale;
        let t_hi = if d.1 > 1e-9 {
            (yr.1 - p0.1) / d.1
        } else {
            (xr.1 - xr.0).max(yr.1 - yr.0)
        };
        (p0, d, t_lo, t_hi)
    }

    /// The wheels: the rim as a ring (outer radius r, inner from the mass), a cross at the hub; a
    /// wheel of no radius (a skate) as a small wedge at its contact point.
    fn draw_wheels(&self) -> DrawResult {
        let (root, sz) = (self.frame.root, self.frame.sz);
        for wh in &self.scene.wheels {
            let hub = self.px((wh.x, wh.r));
            if wh.r <= 0.0 {
                let c = self.px((wh.x, 0.0));
                let k = (sz.marker * 3).max(6);
                root.draw(&Polygon::new(
                    vec![(c.0 - k, c.1), (c.0 + k, c.1), (c.0, c.1 - k)],
                    WHEEL.filled(),
                ))
                .map_err(de)?;
                continue;
            }
            let (ro, ri) = (wh.r * self.view.scale, wh.inner * self.view.scale);
            let ri = ri.min(ro - 2.0).max(0.0);
            ring(root, hub, ro, ri, style::lighten(WHEEL, 0.15))?;
            let k = self.len_px(0.04).max(5);
            for (a, b) in [((-k, 0), (k, 0)), ((0, -k), (0, k))] {
                root.draw(&PathElement::new(
                    vec![(hub.0 + a.0, hub.1 + a.1), (hub.0 + b.0, hub.1 + b.1)],
                    style::line(WHEEL, 2),
                ))
                .map_err(de)?;
            }
        }
        Ok(())
    }

    /// The steer axis, dotted, from below the ground to the top of the picture; the fork offset.
    fn draw_steer_axis(&self) -> DrawResult {
        let (root, sz, sc) = (self.frame.root, self.frame.sz, self.scene);
        let (p0, d, t_lo, t_hi) = self.steer_axis_span();
        let a = self.px((p0.0 + t_lo * d.0, p0.1 + t_lo * d.1));
        let b = self.px((p0.0 + t_hi * d.0, p0.1 + t_hi * d.1));
        dotted(root, a, b, (sz.marker as f64 * 2.2).max(5.0), AXIS)?;
        if sc.wheels[1].r > 0.0 {
            let hub = self.px((sc.wheels[1].x, sc.wheels[1].r));
            root.draw(&PathElement::new(
                vec![hub, self.px(sc.fork_foot())],
                style::line(style::lighten(FORK, 0.2), 3),
            ))
            .map_err(de)?;
        }
        Ok(())
    }

    /// The bodies: arms, then disks (translucent, so overlapping bodies stay visible), a small dark
    /// dot at each centre.
    fn draw_bodies(&self) -> DrawResult {
        let root = self.frame.root;
        let arm_w = (self.frame.sz.marker - 1).max(2) as u32;
        for body in &self.scene.bodies {
            let e = body.ends();
            let dark = style::darken(body.color, 0.3);
            for (p, q) in [(e[0], e[1]), (e[2], e[3])] {
                root.draw(&PathElement::new(
                    vec![self.px(p), self.px(q)],
                    style::line(dark, arm_w),
                ))
                .map_err(de)?;
            }
            let r = self.len_px(body.disk).max(3);
            for p in e.into_iter().chain([body.at]) {
                root.draw(&Circle::new(self.px(p), r, body.color.mix(0.5).filled()))
                    .map_err(de)?;
                root.draw(&Circle::new(self.px(p), r, style::line(dark, 1)))
                    .map_err(de)?;
            }
            root.draw(&Circle::new(self.px(body.at), 2, dark.filled()))
                .map_err(de)?;
        }
        Ok(())
    }

    /// The total centre of mass; returns the boxes taken so far: its symbol's and every body's disks.
    fn draw_total_com(&self) -> Result<Vec<Boxed>, DrawError> {
        let com_r = (self.frame.sz.marker * 3).max(7);
        let mut placed: Vec<Boxed> = Vec::new();
        if let Some((c, _)) = self.scene.com {
            let p = self.px(c);
            legend::centre_of_mass(self.frame.root, p, com_r)?;
            placed.push(Boxed::around(p, com_r));
        }
        for body in &self.scene.bodies {
            let r = self.len_px(body.disk).max(3);
            for q in body.ends().into_iter().chain([body.at]) {
                placed.push(Boxed::around(self.px(q), r));
            }
        }
        Ok(placed)
    }

    /// Body names beside their centres (red for an implausible body), on a white box, where they do
    /// not cover another label or centre; their boxes join `placed`.
    fn draw_body_names(&self, placed: &mut Vec<Boxed>) -> DrawResult {
        let (root, font, sz) = (self.frame.root, self.frame.font, self.frame.sz);
        for body in &self.scene.bodies {
            let color = if body.odd {
                WARN
            } else {
                style::darken(body.color, 0.45)
            };
            let st = font.text(sz.label, color);
            let (tw, th) = root.estimate_text_size(&body.name, &st).map_err(de)?;
            let (tw, th) = (tw as i32, th as i32);
            let p = self.px(body.at);
            let off = self.len_px(body.disk).max(3) + 4;
            let candidates = [
                (p.0 + off, p.1 - off - th),
                (p.0 + off, p.1 + off),
                (p.0 - off - tw, p.1 - off - th),
                (p.0 - off - tw, p.1 + off),
                (p.0 - tw / 2, p.1 - off - th - 2),
                (p.0 - tw / 2, p.1 + off + 2),
            ];
            let boxed = |(x, y): (i32, i32)| Boxed {
                x0: x - 2,
                y0: y - 1,
                x1: x + tw + 2,
                y1: y + th + 1,
            };
            let at = candidates
                .iter()
                .copied()
                .find(|&c| placed.iter().all(|b| !b.overlaps(&boxed(c))))
                .unwrap_or(candidates[0]);
            let bx = boxed(at);
            root.draw(&Rectangle::new(
                [(bx.x0, bx.y0), (bx.x1, bx.y1)],
                WHITE.mix(0.8).filled(),
            ))
            .map_err(de)?;
            root.draw_text(&body.name, &st.pos(Pos::new(HPos::Left, VPos::Top)), at)
                .map_err(de)?;
            placed.push(bx);
        }
        Ok(())
    }

    /// Dimension lines below the ground: the wheelbase, then the trail.
    fn draw_dimensions(&self) -> DrawResult {
        let (root, font, sz, sc) = (self.frame.root, self.frame.font, self.frame.sz, self.scene);
        let ground = self.px((0.0, 0.0)).1;
        let dim_style = font.text(sz.label, INK);
        let row1 = ground + (sz.label * 1.4).round() as i32;
        let x_rear = self.px((0.0, 0.0)).0;
        let x_front = self.px((sc.wheelbase, 0.0)).0;
        dimension(root, (x_rear, x_front), row1, ground, INK)?;
        root.draw_text(
            &format!("wheelbase {} m", style::sig4(sc.wheelbase)),
            &dim_style.clone().pos(Pos::new(HPos::Center, VPos::Top)),
            ((x_rear + x_front) / 2, row1 + 5),
        )
        .map_err(de)?;
        let row2 = ground + (sz.label * 3.9).round() as i32;
        let x_axis = self.px((sc.wheelbase + sc.trail, 0.0)).0;
        dimension(root, (x_front, x_axis), row2, ground, INK)?;
        root.draw_text(
            &format!("trail {} m", style::sig4(sc.trail)),
            &dim_style.clone().pos(Pos::new(HPos::Left, VPos::Center)),
            (x_front.max(x_axis) + 10, row2),
        )
        .map_err(de)
    }

    /// The head angle, beside the upper steer axis, where it covers no body or label and stays in the
    /// plot area.
    fn draw_head_angle(&self, placed: &[Boxed]) -> DrawResult {
        let (root, font, sz) = (self.frame.root, self.frame.font, self.frame.sz);
        let (p0, d, _, t_hi) = self.steer_axis_span();
        let (cols, rows) = self.chart.plotting_area().get_pixel_range();
        let text = format!("steer axis, head angle {}", deg(PI / 2.0 - self.scene.lam));
        let st = font.text(sz.label, AXIS);
        let (tw, th) = root.estimate_text_size(&text, &st).map_err(de)?;
        let (tw, th) = (tw as i32, th as i32);
        let mut spots = Vec::new();
        for f in [0.92, 0.82, 0.72, 0.62, 0.52, 0.42] {
            let q = self.px((p0.0 + f * t_hi * d.0, p0.1 + f * t_hi * d.1));
            spots.push((q.0 + 12, q.1 - th / 2));
            spots.push((q.0 - 12 - tw, q.1 - th / 2));
        }
        let fits = |&(x, y): &(i32, i32)| {
            let b = Boxed {
                x0: x - 2,
                y0: y,
                x1: x + tw + 2,
                y1: y + th,
            };
            x >= cols.start
                && x + tw < cols.end
                && y >= rows.start
                && y + th < rows.end
                && placed.iter().all(|o| !o.overlaps(&b))
        };
        let spot = spots.iter().copied().find(fits).unwrap_or_else(|| spots[1]);
        root.draw_text(&text, &st.pos(Pos::new(HPos::Left, VPos::Top)), spot)
            .map_err(de)
    }

    /// The xy frame at the rear contact and the steer-axis frame uv where the axis meets the ground.
    fn draw_coordinate_frames(&self) -> DrawResult {
        let (root, font, sz) = (self.frame.root, self.frame.font, self.frame.sz);
        let len = (100.0 * self.frame.s).round() as i32;
        let (sl, cl) = self.scene.lam.sin_cos();
        let (p0, _) = self.scene.steer_axis();
        coordinate_frame(
            root,
            font,
            sz,
            self.px((0.0, 0.0)),
            [((1.0, 0.0), "x"), ((0.0, 1.0), "y")],
            len,
            XY_FRAME,
        )?;
        coordinate_frame(
            root,
            font,
            sz,
            self.px(p0),
            [((cl, sl), "u"), ((-sl, cl), "v")],
            len,
            UV_FRAME,
        )
    }
}

/// The legend: the bodies, the total centre of mass, the wheels, the steer axis, the fork offset and
/// with `axes` the two frames.
fn legend_entries(sc: &Scene, axes: bool) -> Vec<Entry> {
    let mut entries: Vec<Entry> = sc
        .bodies
        .iter()
        .map(|b| Entry::new(Symbol::Dumbbell(b.color), b.label.clone()))
        .collect();
    if let Some((c, m)) = sc.com {
        entries.push(Entry::new(
            Symbol::CentreOfMass,
            format!(
                "total, {} kg at ({}, {}) m",
                style::sig4(m),
                style::sig4(c.0),
                style::sig4(c.1)
            ),
        ));
    }
    entries.push(Entry::new(
        Symbol::Wheel(WHEEL),
        "wheels (rim depth from mass)",
    ));
    entries.push(Entry::new(Symbol::Dotted(AXIS), "steer axis"));
    entries.push(Entry::new(
        Symbol::Line(style::lighten(FORK, 0.2), 3),
        "fork offset",
    ));
    if axes {
        entries.push(Entry::new(
            Symbol::Line(XY_FRAME, 2),
            "x, y: frame at the rear contact",
        ));
        entries.push(Entry::new(
            Symbol::Line(UV_FRAME, 2),
            "u, v: steer-axis frame",
        ));
    }
    entries
}

/// How to read the dumbbells, in the legend column `side` under the legend `entries` drawn from the
/// pixel row `top`.
fn draw_dumbbell_note<DB: DrawingBackend>(
    frame: &Frame<'_, DB>,
    side: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    top: i32,
) -> DrawResult {
    let sz = frame.sz;
    let (sx, _) = side.get_base_pixel();
    let lh = frame.legend_height(entries, 0)?;
    let note = frame.font.text(sz.legend * 0.9, NOTE);
    let mut y = top + lh + (sz.legend * 0.8) as i32;
    for line in [
        "Each body: its mass as six",
        "equal disks (area ∝ mass) on",
        "its principal axes; longer arms,",
        "more inertia about the other",
        "axes. The two disks on z",
        "overlap at the centre of mass.",
    ] {
        frame
            .root
            .draw_text(
                line,
                &note.clone().pos(Pos::new(HPos::Left, VPos::Top)),
                (sx + 8, y),
            )
            .map_err(de)?;
        y += (sz.legend * 1.3).round() as i32;
    }
    Ok(())
}
