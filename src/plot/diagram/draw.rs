//! The drawing of the bike diagram, in named steps: the frame (title, warnings, legend column), the
//! view (equal scales fitted to the scene), the ground and grid, the bodies' fills (under the rest),
//! the wheels, the steer axis, the bodies' lines, the fork offset, the total centre of mass, the
//! coordinate frames, then the labels (`annotate`, placed clear of each other and of these marks),
//! the legend and the note on reading the bodies. Every mark is registered with the label
//! [`Placer`] as it is drawn.

use super::super::font::Font;
use super::super::frame::{Chart2d, Frame, Margins, Mesh, Sizes};
use super::super::legend::{self, Entry, Symbol};
use super::super::style::{self, GRID_LIGHT, NOTE};
use super::super::{DrawResult, Figure, Page, de};
use super::Inertia;
use super::labels::{Placed, Placer};
use super::scene::{FORK, Scene};
use super::shapes::{Boxed, WHEEL, coordinate_frame, deg, dotted, ring};
use crate::plot::Backend;
use crate::plot::DrawError;
use crate::plot::canvas::{Fine, Map2d};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::cell::RefCell;
use std::f64::consts::PI;

/// The ground below y = 0.
const EARTH: RGBColor = RGBColor(238, 232, 220);
/// The steer axis.
pub(super) const AXIS: RGBColor = RGBColor(95, 95, 95);
/// The xy frame.
const XY_FRAME: RGBColor = RGBColor(150, 40, 40);
/// The steer-axis frame uv.
const UV_FRAME: RGBColor = RGBColor(40, 90, 150);

/// A pixel point.
pub(super) type Px = (i32, i32);

/// A coordinate frame's arrow: its tip (px), unit direction (y up), name and colour.
pub(super) type Arrow = (Px, (f64, f64), &'static str, RGBColor);

/// The bike diagram of one scene.
pub(super) struct DiagramFigure<'a> {
    pub(super) scene: &'a Scene,
    pub(super) font: &'a Font,
    pub(super) name: &'a str,
    pub(super) axes: bool,
    pub(super) inertia: Inertia,
    /// The labels as placed by the last drawing, and the plotting area (pixels), for the tests.
    pub(super) labels: RefCell<(Vec<Placed>, Option<Boxed>)>,
    /// The page it is drawn on.
    pub(super) page: &'a Page,
}

impl Figure for DiagramFigure<'_> {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let sc = self.scene;
        let warnings: Vec<String> = sc
            .warnings
            .iter()
            .map(|w| format!("warning: {w}"))
            .collect();
        let frame = Frame::open(
            root,
            self.font,
            self.page,
            self.name,
            &subtitle(sc),
            &warnings,
        )?;
        let sz = frame.sz;
        let ellipses = self.inertia == Inertia::Ellipse;
        let entries = legend_entries(sc, self.axes, ellipses);
        // A wide page has the legend and the note in a column beside the drawing; a narrow one (a
        // journal column) the drawing alone, whose labels name the bodies and dimensions, as a
        // paper's figure does (its caption says the rest).
        let legend_w = (330.0 * frame.s).max(280.0).round() as i32;
        let (main, side) = if frame.w < super::super::frame::NARROW {
            (frame.above_band(0), None)
        } else {
            let (main, side) = frame.with_column(legend_w);
            (main, Some(side))
        };
        let margins = Margins::new([8, 24, 8, 8], sz, (4.0, 3.8));
        let view = View::fit(sc, sz, margins.plot_size(&main), ellipses);
        let mut chart = margins.build(&main, view.xr, view.yr)?;
        draw_ground_and_grid(&frame, &mut chart, &view)?;
        let sheet = Sheet {
            frame: &frame,
            scene: sc,
            chart: &chart,
            view,
            ellipses,
        };
        let (cols, rows) = chart.plotting_area().get_pixel_range();
        let area = Boxed {
            x0: cols.start,
            y0: rows.start,
            x1: cols.end,
            y1: rows.end,
        };
        let mut placer = Placer::new(area);
        let ground = sheet.px((0.0, 0.0)).1;
        placer.mark_line((cols.start, ground), (cols.end, ground), 2);
        sheet.draw_body_fills(&mut placer)?;
        sheet.draw_wheels(&mut placer)?;
        sheet.draw_steer_axis(&mut placer)?;
        sheet.draw_body_lines(&mut placer)?;
        let fork = sheet.draw_fork_offset(&mut placer)?;
        sheet.draw_total_com(&mut placer)?;
        let frames = if self.axes {
            Some(sheet.draw_coordinate_frames(&mut placer)?)
        } else {
            None
        };
        sheet.draw_dimensions(&mut placer)?;
        if let Some(seg) = fork {
            sheet.draw_fork_label(&mut placer, seg)?;
        }
        sheet.draw_body_names(&mut placer)?;
        // The frame names, one letter at an arrow's tip, before the long head-angle label, which
        // has more room to move.
        if let Some(tips) = frames {
            sheet.draw_frame_names(&mut placer, &tips)?;
        }
        sheet.draw_head_angle(&mut placer)?;
        *self.labels.borrow_mut() = (placer.placed, Some(area));
        match side {
            Some(side) => {
                frame.draw_column_legend(&side, &entries, rows.start)?;
                draw_note(&frame, &side, &entries, rows.start, sc, ellipses)
            }
            None => Ok(()),
        }
    }
}

/// A layout pixel rounded to the whole pixel the label placement counts in.
fn whole(p: (f64, f64)) -> (i32, i32) {
    (p.0.round() as i32, p.1.round() as i32)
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
}

impl View {
    /// Equal scales that fit the scene into a plotting area of `plot` px (width, height), with room
    /// below the ground for the dimension lines, centred across; vertically, the room below the ground
    /// is kept and the rest put on top.
    fn fit(sc: &Scene, sz: Sizes, plot: (i32, i32), ellipses: bool) -> View {
        let pw = f64::from(plot.0).max(50.0);
        let ph = f64::from(plot.1).max(50.0);
        let (bx0, bx1, by0, by1) = sc.extent(ellipses);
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
fn draw_ground_and_grid<DB: Backend>(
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
pub(super) struct Sheet<'f, 'a, 'c, DB: Backend> {
    pub(super) frame: &'f Frame<'a, DB>,
    pub(super) scene: &'f Scene,
    pub(super) chart: &'f Chart2d<'c, DB>,
    view: View,
    ellipses: bool,
}

impl<DB: Backend> Sheet<'_, '_, '_, DB> {
    /// A point of the scene (m) in pixels.
    pub(super) fn px(&self, p: (f64, f64)) -> (i32, i32) {
        self.chart.backend_coord(&p)
    }

    /// A point of the scene (m) in layout pixels, unrounded.
    pub(super) fn fpx(&self, p: (f64, f64)) -> (f64, f64) {
        Map2d::of(self.chart.plotting_area()).at(p)
    }

    /// A length of the scene (m) in layout pixels, unrounded.
    fn flen(&self, m: f64) -> f64 {
        m * self.view.scale
    }

    /// The top of the drawn steer axis (m): the top of the view.
    pub(super) fn axis_top(&self) -> f64 {
        self.view.yr.1.max(0.0)
    }

    /// The smallest rim depth drawn (px): a rim of a few grams per centimetre is thinner than a pixel.
    fn min_rim_px(&self) -> f64 {
        (4.0 * self.frame.s).max(3.0).round()
    }

    /// The points of a body's disks (its arms' ends and its centre) in layout pixels, with their
    /// radius.
    fn disks(&self, body: &super::scene::BodyShape) -> (Vec<(f64, f64)>, f64) {
        let pts = body.ends().into_iter().chain([body.at]);
        (
            pts.map(|p| self.fpx(p)).collect(),
            self.flen(body.disk).max(3.0),
        )
    }

    /// The outline of a body's inertia ellipse (layout pixels).
    fn ellipse(&self, body: &super::scene::BodyShape) -> Vec<(f64, f64)> {
        let (s, c) = body.alpha.sin_cos();
        let [a, b] = body.gyration;
        (0..=96)
            .map(|k| {
                let t = 2.0 * PI * f64::from(k) / 96.0;
                let (u, v) = (a * t.cos(), b * t.sin());
                self.fpx((body.at.0 + u * c - v * s, body.at.1 + u * s + v * c))
            })
            .collect()
    }

    /// The bodies' fills, under everything else: the disks (translucent) or the ellipses.
    fn draw_body_fills(&self, placer: &mut Placer) -> DrawResult {
        let root = self.frame.root;
        for body in &self.scene.bodies {
            if self.ellipses {
                let pts = self.ellipse(body);
                root.draw(&Fine::Polygon {
                    pts: pts.clone(),
                    color: body.color,
                    alpha: 0.25,
                })
                .map_err(de)?;
                for w in pts.windows(2) {
                    placer.mark_line(whole(w[0]), whole(w[1]), 2);
                }
                continue;
            }
            let (pts, r) = self.disks(body);
            for p in pts {
                root.draw(&Fine::Circle {
                    c: p,
                    r,
                    color: body.color,
                    alpha: 0.4,
                    fill: true,
                    width: 1.0,
                })
                .map_err(de)?;
                placer.mark(Boxed::around(whole(p), r.round() as i32));
            }
        }
        Ok(())
    }

    /// The wheels: the rim as a ring (outer radius r, inner from the mass, at least
    /// [`Self::min_rim_px`] deep), a cross at the hub; a wheel of no radius (a skate) as a dot at its
    /// contact point.
    fn draw_wheels(&self, placer: &mut Placer) -> DrawResult {
        let (root, sz) = (self.frame.root, self.frame.sz);
        for wh in &self.scene.wheels {
            let fhub = self.fpx((wh.x, wh.r));
            let hub = whole(fhub);
            if wh.r <= 0.0 {
                let c = self.fpx((wh.x, 0.0));
                let k = (sz.marker * 2).max(5);
                root.draw(&Fine::circle(c, f64::from(k), WHEEL, true, 1.0))
                    .map_err(de)?;
                placer.mark(Boxed::around(whole(c), k));
                continue;
            }
            let (ro, ri) = (wh.r * self.view.scale, wh.inner * self.view.scale);
            let ri = ri.min(ro - self.min_rim_px()).max(0.0);
            ring(root, fhub, ro, ri, style::lighten(WHEEL, 0.15))?;
            placer.mark_circle(
                hub,
                ro - 0.5 * (ro - ri),
                (0.5 * (ro - ri)).ceil() as i32 + 1,
            );
            let k = self.flen(0.04).max(5.0);
            for (a, b) in [((-k, 0.0), (k, 0.0)), ((0.0, -k), (0.0, k))] {
                let pts = vec![(fhub.0 + a.0, fhub.1 + a.1), (fhub.0 + b.0, fhub.1 + b.1)];
                root.draw(&Fine::path(pts, WHEEL, 2.0)).map_err(de)?;
            }
            placer.mark(Boxed::around(hub, k.round() as i32 + 1));
        }
        Ok(())
    }

    /// The steer axis, dotted, from the ground (never below it) to the top of the picture.
    fn draw_steer_axis(&self, placer: &mut Placer) -> DrawResult {
        let (lo, hi) = self.scene.steer_axis_line(self.axis_top());
        let (a, b) = (self.fpx(lo), self.fpx(hi));
        let gap = (self.frame.sz.marker as f64 * 2.8).max(6.0);
        dotted(self.frame.root, a, b, gap, AXIS)?;
        placer.mark_line(whole(a), whole(b), 3);
        Ok(())
    }

    /// The bodies' lines over the wheels and the axis: arms and disk outlines (or the ellipse's
    /// outline and principal axes), a dark dot at each centre.
    fn draw_body_lines(&self, placer: &mut Placer) -> DrawResult {
        let root = self.frame.root;
        let arm_w = f64::from((self.frame.sz.marker - 1).max(2));
        for body in &self.scene.bodies {
            let dark = style::darken(body.color, 0.3);
            let centre = self.fpx(body.at);
            if self.ellipses {
                let pts = self.ellipse(body);
                root.draw(&Fine::path(pts.clone(), dark, 2.0)).map_err(de)?;
                for k in [0, 24] {
                    let (p, q) = (pts[k], pts[k + 48]);
                    let thin = Fine::path(vec![p, q], style::lighten(dark, 0.3), 1.0);
                    root.draw(&thin).map_err(de)?;
                    placer.mark_line(whole(p), whole(q), 1);
                }
            } else {
                let e = body.ends();
                for (p, q) in [(e[0], e[1]), (e[2], e[3])] {
                    let (p, q) = (self.fpx(p), self.fpx(q));
                    root.draw(&Fine::path(vec![p, q], dark, arm_w))
                        .map_err(de)?;
                    placer.mark_line(whole(p), whole(q), 2);
                }
                let (pts, r) = self.disks(body);
                for p in pts {
                    root.draw(&Fine::circle(p, r, dark, false, 1.0))
                        .map_err(de)?;
                }
            }
            root.draw(&Fine::circle(centre, 3.0, dark, true, 1.0))
                .map_err(de)?;
            placer.mark(Boxed::around(whole(centre), 4));
        }
        Ok(())
    }

    /// The fork offset, a thick line from the front hub to the steer axis, where the front wheel has a
    /// radius and the offset is not zero; returns its ends (pixels) for its label.
    fn draw_fork_offset(&self, placer: &mut Placer) -> Result<Option<(Px, Px)>, DrawError> {
        let sc = self.scene;
        if !sc.fork_offset_drawn() {
            return Ok(None);
        }
        let (fhub, ffoot) = (
            self.fpx((sc.wheels[1].x, sc.wheels[1].r)),
            self.fpx(sc.fork_foot()),
        );
        let (hub, foot) = (whole(fhub), whole(ffoot));
        let w = (4.0 * self.frame.s).round().max(3.0);
        self.frame
            .root
            .draw(&Fine::path(vec![fhub, ffoot], FORK, w))
            .map_err(de)?;
        placer.mark_line(hub, foot, 3);
        Ok(Some((hub, foot)))
    }

    /// The total centre of mass.
    fn draw_total_com(&self, placer: &mut Placer) -> DrawResult {
        let com_r = (self.frame.sz.marker * 3).max(7);
        if let Some((c, _)) = self.scene.com {
            let p = self.px(c);
            legend::centre_of_mass(self.frame.root, p, com_r)?;
            placer.mark(Boxed::around(p, com_r));
        }
        Ok(())
    }

    /// The xy frame at the rear contact and the steer-axis frame uv where the axis meets the ground,
    /// each arrow shorter than the wheel's radius so its tip stays off the hub; returns each arrow's
    /// tip, direction and name, for [`Self::draw_frame_names`].
    fn draw_coordinate_frames(&self, placer: &mut Placer) -> Result<Vec<Arrow>, DrawError> {
        let root = self.frame.root;
        let sc = self.scene;
        let full = 100.0 * self.frame.s;
        let short = |r: f64| {
            let r_px = r * self.view.scale;
            if r_px > 40.0 {
                full.min(0.7 * r_px)
            } else {
                full
            }
        };
        let (sl, cl) = sc.lam.sin_cos();
        let (p0, _) = sc.steer_axis();
        let mut tips = Vec::new();
        for (o, axes, len, c) in [
            (
                self.px((0.0, 0.0)),
                [((1.0, 0.0), "x"), ((0.0, 1.0), "y")],
                short(sc.wheels[0].r),
                XY_FRAME,
            ),
            (
                self.px(p0),
                [((cl, sl), "u"), ((-sl, cl), "v")],
                short(sc.wheels[1].r),
                UV_FRAME,
            ),
        ] {
            let len = len.round() as i32;
            for (tip, (dir, name)) in coordinate_frame(root, o, axes, len, c)?
                .into_iter()
                .zip(axes)
            {
                placer.mark_line(o, tip, 4);
                tips.push((tip, dir, name, c));
            }
        }
        Ok(tips)
    }
}

/// The legend: the bodies, the total centre of mass, the wheels or skates that are drawn, the steer
/// axis, the fork offset where it is drawn and with `axes` the two frames.
pub(super) fn legend_entries(sc: &Scene, axes: bool, ellipses: bool) -> Vec<Entry> {
    let mut entries: Vec<Entry> = sc
        .bodies
        .iter()
        .map(|b| {
            let sym = if ellipses {
                Symbol::Ring(b.color)
            } else {
                Symbol::Dumbbell(b.color)
            };
            Entry::new(sym, b.label.clone())
        })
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
    let wheels = sc.wheels.iter().filter(|w| w.r > 0.0).count();
    if wheels > 0 {
        let what = if wheels == 2 { "wheels" } else { "wheel" };
        entries.push(Entry::new(
            Symbol::Wheel(WHEEL),
            format!("{what} (rim depth from mass)"),
        ));
    }
    if wheels < 2 {
        entries.push(Entry::new(Symbol::Dot(WHEEL), "skate (radius 0)"));
    }
    entries.push(Entry::new(Symbol::Dotted(AXIS), "steer axis"));
    if sc.fork_offset_drawn() {
        entries.push(Entry::new(Symbol::Line(FORK, 3), "fork offset"));
    }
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

/// The lines of the note on reading the bodies (`ellipses`: the inertia ellipses) and the rims.
fn note_lines(sc: &Scene, ellipses: bool) -> Vec<String> {
    let mut lines: Vec<String> = if ellipses {
        let mut l: Vec<String> = [
            "Each body: its inertia ellipse",
            "in the bike's plane, centred on",
            "its centre of mass, turned with",
            "its principal axes 1 and 2;",
            "semi-axes √(I22/m) along 1 and",
            "√(I11/m) along 2 (radii of",
            "gyration), long where the body",
            "is long.",
        ]
        .map(String::from)
        .to_vec();
        if sc.bodies.iter().any(|b| b.gyration == [0.0, 0.0]) {
            l.push("A point mass: its centre alone.".to_string());
        }
        l
    } else {
        let mut l: Vec<String> = [
            "Each body: its mass as six",
            "equal disks (area ∝ mass) on",
            "its principal axes; longer arms,",
            "more inertia about the other",
            "axes. The two disks on z",
            "overlap at the centre of mass.",
        ]
        .map(String::from)
        .to_vec();
        if sc.disk_scale < 1.0 {
            l.push(format!(
                "Disks drawn at {}× JBike6's",
                style::sig4((sc.disk_scale * 100.0).round() / 100.0)
            ));
            l.push("radius (2-inch steel).".to_string());
        }
        l
    };
    if sc.wheels.iter().any(|w| w.r > 0.0) {
        lines.push("Rims at least 4 px deep.".to_string());
    }
    lines
}

/// The note on reading the bodies, in the legend column `side` under the legend `entries` drawn from
/// the pixel row `top`.
fn draw_note<DB: Backend>(
    frame: &Frame<'_, DB>,
    side: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    top: i32,
    sc: &Scene,
    ellipses: bool,
) -> DrawResult {
    let sz = frame.sz;
    let (sx, _) = side.get_base_pixel();
    let lh = frame.legend_height(entries, 0)?;
    let note = frame.font.text(sz.legend * 0.9, NOTE);
    let mut y = top + lh + (sz.legend * 0.8) as i32;
    for line in note_lines(sc, ellipses) {
        frame
            .root
            .draw_text(
                &line,
                &note.clone().pos(Pos::new(HPos::Left, VPos::Top)),
                (sx + 8, y),
            )
            .map_err(de)?;
        y += (sz.legend * 1.3).round() as i32;
    }
    Ok(())
}
