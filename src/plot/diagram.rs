//! The bike diagram of JBike6 ([`diagram`]): the bicycle drawn to scale in its plane of symmetry, with
//! each body's mass and inertia shown as a six-disk dumbbell.
//!
//! What is drawn (the JBike6 thesis, "The Bike Diagram" and "More on the Bike Diagram"), in JBike6's
//! frame (origin at the rear contact, x forward, y up; metres both ways, equal scales):
//!
//! - the ground (y = 0; what lies below it is shaded, so a body under the ground shows at a glance);
//! - the wheels: the outer circle at the rim radius r, the inner one at √(r² − m/(400π)) (the rim made of
//!   2-inch steel, density 7874 kg/m³: 400π R² kg per m² of face), a cross at the hub;
//! - the steer axis, dotted, and the fork offset (from the front hub, perpendicular to the axis);
//! - every body with mass at its centre of mass, as a dumbbell on its principal axes: the mass split into
//!   six point masses m/6 at ±L1 along axis 1, ±L2 along axis 2 and ±Lz along z (out of the plane), so
//!   that I11 = (m/3)(L2² + Lz²), I22 = (m/3)(L1² + Lz²) and Izz = (m/3)(L1² + L2²) ([`dumbbell_arms`]),
//!   each point mass a disk of radius √((m/6)/(400π)) (five are visible: the two on z overlap at the
//!   centre). A jbike6 bike shows its rider, frame, rack, fork and basket; a benchmark bike its bodies B
//!   and H (from the in-plane tensors, `DESIGN.md` §2, through [`Jbike6::from_benchmark`]);
//! - the total centre of mass (wheels included), the wheelbase and the trail as dimension lines below
//!   the ground, the head angle at the top of the steer axis;
//! - optionally ([`DiagramOptions::axes`]) the xy frame at the rear contact and the steer-axis frame uv
//!   where the axis meets the ground.
//!
//! Implausible inputs are named in red under the title and their bodies labelled in red: a centre of
//! mass under the ground, a body ahead of the front wheel or behind the rear one, the total centre of
//! mass outside the wheelbase (the bike tips over), inertias that break the triangle inequality.

use super::eig::{Sizes, draw_titles};
use super::font::Font;
use super::legend::{self, Entry, Symbol};
use super::style::{self, GRID_LIGHT, INK, NOTE, WARN};
use super::{DrawResult, Figure, Format, PlotError, check_size, de, render};
use crate::bike::{Bike, Description, Jbike6};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Options of [`diagram`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DiagramOptions {
    /// Also draw the xy frame (at the rear contact) and the steer-axis frame uv (where the steer axis
    /// meets the ground), as JBike6's "show axes" setting did.
    pub axes: bool,
    /// Picture size in pixels (width, height); `None`: 1200 × 800. Text scales with the size.
    pub size: Option<(u32, u32)>,
    /// The TrueType font file; `None` searches [`super::FONT_SEARCH_PATHS`].
    pub font: Option<PathBuf>,
}

/// What [`diagram`] drew.
#[derive(Debug, Clone, PartialEq)]
pub struct DiagramInfo {
    /// The file format written.
    pub format: Format,
    /// Picture size in pixels (width, height).
    pub size: (u32, u32),
    /// The font file the text was drawn with.
    pub font: PathBuf,
    /// The implausible inputs named on the picture (empty for an ordinary bike).
    pub warnings: Vec<String>,
}

/// The half-lengths `[L1, L2, Lz]` (m) of the dumbbell arms of a body of mass `m` (kg) with principal
/// moments `I11`, `I22` (in the plane) and `Izz` (out of it) (kg m²): six point masses m/6 at ±L1 on
/// axis 1, ±L2 on axis 2 and ±Lz on z have these moments, I11 = (m/3)(L2² + Lz²) and so on, so
/// L1² = 3 (I22 + Izz − I11) / (2m), L2² = 3 (I11 + Izz − I22) / (2m), Lz² = 3 (I11 + I22 − Izz) / (2m).
///
/// The triangle inequalities make every square ≥ 0; a negative one (inertias that break them, or
/// rounding) is taken as 0. `None` when the mass is not positive.
#[allow(non_snake_case)]
pub fn dumbbell_arms(m: f64, I11: f64, I22: f64, Izz: f64) -> Option<[f64; 3]> {
    if !(m > 0.0 && m.is_finite()) {
        return None;
    }
    let k = 3.0 / (2.0 * m);
    let arm = |sq: f64| (k * sq).max(0.0).sqrt();
    Some([
        arm(I22 + Izz - I11),
        arm(I11 + Izz - I22),
        arm(I11 + I22 - Izz),
    ])
}

/// The radius (m) of each of the six disks of a body of mass `m` (kg): a 2-inch steel disk of mass
/// m/6, √((m/6)/(400π)).
pub fn disk_radius(m: f64) -> f64 {
    (m.max(0.0) / 6.0 / (400.0 * PI)).sqrt()
}

/// The inner radius (m) of the rim of a wheel of radius `r` (m) and mass `m` (kg): √(r² − m/(400π)),
/// 0 when the mass would fill the whole disk.
pub fn rim_inner_radius(r: f64, m: f64) -> f64 {
    (r * r - m.max(0.0) / (400.0 * PI)).max(0.0).sqrt()
}

/// One body of the diagram.
#[derive(Debug, Clone, PartialEq)]
struct BodyShape {
    /// Its name ("rider", "B").
    name: String,
    /// The legend text ("rider, 80 kg").
    label: String,
    mass: f64,
    /// Centre of mass (m).
    at: (f64, f64),
    /// Angle of principal axis 1 from +x, counter-clockwise (rad).
    alpha: f64,
    /// Half-lengths of the arms (m): axis 1, axis 2, z.
    arms: [f64; 3],
    /// Radius of each disk (m).
    disk: f64,
    color: RGBColor,
    /// Something about it is implausible (drawn in red).
    odd: bool,
}

impl BodyShape {
    /// The ends of the in-plane arms: axis 1 (−, +) and axis 2 (−, +).
    fn ends(&self) -> [(f64, f64); 4] {
        let (s, c) = self.alpha.sin_cos();
        let (x, y) = self.at;
        let [l1, l2, _] = self.arms;
        [
            (x - l1 * c, y - l1 * s),
            (x + l1 * c, y + l1 * s),
            (x + l2 * s, y - l2 * c),
            (x - l2 * s, y + l2 * c),
        ]
    }
}

/// A wheel of the diagram.
#[derive(Debug, Clone, Copy, PartialEq)]
struct WheelShape {
    /// Contact point x (m); the hub is at (x, r).
    x: f64,
    r: f64,
    inner: f64,
}

/// Everything the diagram shows, in the JBike6 frame (m).
#[derive(Debug, Clone, PartialEq)]
struct Scene {
    wheelbase: f64,
    trail: f64,
    /// Steer axis tilt from the vertical (rad).
    lam: f64,
    wheels: [WheelShape; 2],
    bodies: Vec<BodyShape>,
    /// Total centre of mass and total mass.
    com: Option<((f64, f64), f64)>,
    warnings: Vec<String>,
}

/// Body colours (Okabe–Ito): rider, frame, rack, fork, basket.
const RIDER: RGBColor = RGBColor(204, 121, 167);
const FRAME: RGBColor = RGBColor(96, 96, 96);
const RACK: RGBColor = RGBColor(230, 159, 0);
const FORK: RGBColor = RGBColor(0, 158, 115);
const BASKET: RGBColor = RGBColor(86, 180, 233);
/// Wheels.
const WHEEL: RGBColor = RGBColor(45, 45, 45);
/// The ground below y = 0.
const EARTH: RGBColor = RGBColor(238, 232, 220);
/// The steer axis.
const AXIS: RGBColor = RGBColor(40, 40, 40);
/// The xy frame.
const XY_FRAME: RGBColor = RGBColor(150, 40, 40);
/// The steer-axis frame uv.
const UV_FRAME: RGBColor = RGBColor(40, 90, 150);

impl Scene {
    fn new(bike: &Bike) -> Scene {
        let (j, names): (Jbike6, [(&str, &str, RGBColor); 5]) = match &bike.description {
            Description::Jbike6(j) => (
                *j,
                [
                    ("rider", "rider", RIDER),
                    ("frame", "frame", FRAME),
                    ("rack", "rack", RACK),
                    ("fork", "fork", FORK),
                    ("basket", "basket", BASKET),
                ],
            ),
            Description::Benchmark(b) => (
                Jbike6::from_benchmark(b),
                [
                    ("B", "B: rear frame and rider", RIDER),
                    ("frame", "frame", FRAME),
                    ("rack", "rack", RACK),
                    ("H", "H: front frame and handlebar", FORK),
                    ("basket", "basket", BASKET),
                ],
            ),
        };
        let w = j.wheelbase;
        let (rr, rf) = (j.rear_wheel.diameter / 2.0, j.front_wheel.diameter / 2.0);
        let wheels = [
            WheelShape {
                x: 0.0,
                r: rr,
                inner: rim_inner_radius(rr, j.rear_wheel.mass),
            },
            WheelShape {
                x: w,
                r: rf,
                inner: rim_inner_radius(rf, j.front_wheel.mass),
            },
        ];
        #[allow(non_snake_case)]
        struct Raw {
            m: f64,
            at: (f64, f64),
            I11: f64,
            I22: f64,
            Izz: f64,
            alpha: f64,
        }
        let raw = [
            Raw {
                m: j.rider.mass,
                at: (j.rider.x, j.rider.y),
                I11: j.rider.I11,
                I22: j.rider.I22,
                Izz: j.rider.Izz,
                alpha: j.rider.alpha,
            },
            Raw {
                m: j.frame.mass,
                at: (j.frame.x, j.frame.y),
                I11: j.frame.I11,
                I22: j.frame.I22,
                Izz: j.frame.Izz,
                alpha: j.frame.alpha,
            },
            Raw {
                m: j.rack.mass,
                at: (j.rack.x, j.rack.y),
                I11: j.rack.I11,
                I22: j.rack.I22,
                Izz: j.rack.Izz,
                alpha: j.rack.alpha,
            },
            Raw {
                m: j.fork.mass,
                at: j.front_xy(&j.fork),
                I11: j.fork.I11,
                I22: j.fork.I22,
                Izz: j.fork.Izz,
                alpha: j.fork.alpha,
            },
            Raw {
                m: j.basket.mass,
                at: j.front_xy(&j.basket),
                I11: j.basket.I11,
                I22: j.basket.I22,
                Izz: j.basket.Izz,
                alpha: j.basket.alpha,
            },
        ];
        let mut warnings = Vec::new();
        let mut bodies = Vec::new();
        let (front_edge, rear_edge) = (w.max(0.0) + rf, w.min(0.0) - rr);
        for (r, (name, label, color)) in raw.iter().zip(names) {
            let Some(arms) = dumbbell_arms(r.m, r.I11, r.I22, r.Izz) else {
                continue;
            };
            let mut odd = false;
            let (x, y) = r.at;
            if y < 0.0 {
                warnings.push(format!(
                    "{name}: centre of mass under the ground (y = {} m)",
                    style::sig4(y)
                ));
                odd = true;
            }
            if x > front_edge {
                warnings.push(format!(
                    "{name}: centre of mass ahead of the front wheel (x = {} m)",
                    style::sig4(x)
                ));
                odd = true;
            } else if x < rear_edge {
                warnings.push(format!(
                    "{name}: centre of mass behind the rear wheel (x = {} m)",
                    style::sig4(x)
                ));
                odd = true;
            }
            let tol = 1e-9 * (r.I11.abs() + r.I22.abs() + r.Izz.abs());
            if r.I11 + r.I22 < r.Izz - tol
                || r.I22 + r.Izz < r.I11 - tol
                || r.Izz + r.I11 < r.I22 - tol
            {
                warnings.push(format!(
                    "{name}: inertias break the triangle inequality (an arm drawn as 0)"
                ));
                odd = true;
            }
            bodies.push(BodyShape {
                name: name.to_string(),
                label: format!("{label}, {} kg", style::sig4(r.m)),
                mass: r.m,
                at: r.at,
                alpha: r.alpha,
                arms,
                disk: disk_radius(r.m),
                color,
                odd,
            });
        }
        // The total centre of mass, wheels at their hubs.
        let parts = [
            (j.rear_wheel.mass, (0.0, rr)),
            (j.front_wheel.mass, (w, rf)),
        ];
        let mut m_t = 0.0;
        let (mut sx, mut sy) = (0.0, 0.0);
        for (m, (x, y)) in parts
            .into_iter()
            .chain(raw.iter().map(|r| (r.m, r.at)))
            .filter(|(m, _)| *m > 0.0)
        {
            m_t += m;
            sx += m * x;
            sy += m * y;
        }
        let com = (m_t > 0.0).then(|| ((sx / m_t, sy / m_t), m_t));
        if let Some(((x, _), _)) = com {
            let (lo, hi) = if w >= 0.0 { (0.0, w) } else { (w, 0.0) };
            if x < lo || x > hi {
                warnings.push(format!(
                    "the total centre of mass (x = {} m) is outside the wheelbase: the bike tips over",
                    style::sig4(x)
                ));
            }
        }
        Scene {
            wheelbase: w,
            trail: j.trail,
            lam: j.lam(),
            wheels,
            bodies,
            com,
            warnings,
        }
    }

    /// The point where the steer axis meets the ground, and the unit vector up the axis.
    fn steer_axis(&self) -> ((f64, f64), (f64, f64)) {
        let (s, c) = self.lam.sin_cos();
        ((self.wheelbase + self.trail, 0.0), (-s, c))
    }

    /// The foot of the perpendicular from the front hub to the steer axis.
    fn fork_foot(&self) -> (f64, f64) {
        let (p0, d) = self.steer_axis();
        let hub = (self.wheels[1].x, self.wheels[1].r);
        let t = (hub.0 - p0.0) * d.0 + (hub.1 - p0.1) * d.1;
        (p0.0 + t * d.0, p0.1 + t * d.1)
    }

    /// The bounding box of everything drawn (m): (x0, x1, y0, y1).
    fn extent(&self) -> (f64, f64, f64, f64) {
        let mut b = (0.0f64, self.wheelbase, 0.0f64, 0.0f64);
        let mut add = |x: f64, y: f64| {
            if x.is_finite() && y.is_finite() {
                b.0 = b.0.min(x);
                b.1 = b.1.max(x);
                b.2 = b.2.min(y);
                b.3 = b.3.max(y);
            }
        };
        for wh in &self.wheels {
            add(wh.x - wh.r, 0.0);
            add(wh.x + wh.r, 2.0 * wh.r);
        }
        for body in &self.bodies {
            for (x, y) in body.ends().into_iter().chain([body.at]) {
                add(x - body.disk, y - body.disk);
                add(x + body.disk, y + body.disk);
            }
        }
        let (p0, _) = self.steer_axis();
        add(p0.0, p0.1);
        let foot = self.fork_foot();
        add(foot.0, foot.1);
        if let Some(((x, y), _)) = self.com {
            add(x, y);
        }
        b
    }
}

/// The bike diagram of `bike`, written to `out` (`.png` or `.svg`), titled with the bike's name (see the
/// module documentation for what it shows).
///
/// Errors: [`PlotError::Format`], [`PlotError::Size`] (smaller than 640 × 420), [`PlotError::NoFont`] or
/// [`PlotError::BadFont`], [`PlotError::NoData`] for a bike whose wheelbase or steer-axis tilt is not
/// finite, [`PlotError::Draw`].
pub fn diagram(bike: &Bike, opts: &DiagramOptions, out: &Path) -> Result<DiagramInfo, PlotError> {
    let size = opts.size.unwrap_or((1200, 800));
    check_size(size, (640, 420))?;
    let format = Format::from_path(out)?;
    let font = Font::load(opts.font.as_deref())?;
    let scene = Scene::new(bike);
    if !(scene.wheelbase.is_finite() && scene.lam.is_finite() && scene.trail.is_finite()) {
        return Err(PlotError::NoData);
    }
    let fig = DiagramFigure {
        scene: &scene,
        font: &font,
        name: &bike.name,
        axes: opts.axes,
    };
    render(&fig, out, size)?;
    Ok(DiagramInfo {
        format,
        size,
        font: font.path().to_path_buf(),
        warnings: scene.warnings.clone(),
    })
}

struct DiagramFigure<'a> {
    scene: &'a Scene,
    font: &'a Font,
    name: &'a str,
    axes: bool,
}

/// A text box already placed (pixels), for avoiding overlaps.
#[derive(Clone, Copy)]
struct Boxed {
    x0: i32,
    y0: i32,
    x1: i32,
    y1: i32,
}

impl Boxed {
    fn overlaps(&self, o: &Boxed) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
}

impl Figure for DiagramFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (w, h) = root.dim_in_pixel();
        let s = (f64::from(w) / 1200.0).min(f64::from(h) / 800.0);
        let sz = Sizes::new(s);
        let font = self.font;
        let sc = self.scene;
        let deg = |a: f64| {
            let t = format!("{:.2}", a.to_degrees());
            format!("{}°", t.trim_end_matches('0').trim_end_matches('.'))
        };
        let sub = format!(
            "wheelbase {} m, trail {} m, head angle {} (steer axis tilt {}){}",
            style::sig4(sc.wheelbase),
            style::sig4(sc.trail),
            deg(PI / 2.0 - sc.lam),
            deg(sc.lam),
            match sc.com {
                Some((_, m)) => format!(", total mass {} kg", style::sig4(m)),
                None => String::new(),
            }
        );
        let mut top_h = draw_titles(root, font, sz, self.name, &sub, None)?;
        // Warnings, one per line, in red.
        let warn_style = font
            .text(sz.sub, WARN)
            .pos(Pos::new(HPos::Center, VPos::Top));
        for wtext in &sc.warnings {
            root.draw_text(
                &format!("warning: {wtext}"),
                &warn_style,
                (w as i32 / 2, top_h),
            )
            .map_err(de)?;
            top_h += (sz.sub * 1.45).round() as i32;
        }

        let legend_w = (330.0 * s).max(280.0).round() as i32;
        let (_, rest) = root.split_vertically(top_h);
        let (main, side) = rest.split_horizontally(w as i32 - legend_w);
        let y_labels = (sz.tick * 4.0).round() as i32;
        let x_labels = (sz.tick * 3.8).round() as i32;
        let (margin_l, margin_r, margin_t, margin_b) = (8, 24, 8, 8);
        let (mw, mh) = main.dim_in_pixel();
        let pw = f64::from(mw as i32 - margin_l - margin_r - y_labels).max(50.0);
        let ph = f64::from(mh as i32 - margin_t - margin_b - x_labels).max(50.0);

        // Equal scales: fit the scene, with room below the ground for the dimension lines (in pixels).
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
        // Centre the scene across; vertically, keep the room below the ground and put the rest on top.
        let (cx, hw) = (0.5 * (x0 + x1), 0.5 * pw / scale);
        let xr = (cx - hw, cx + hw);
        let yr = (y0, y0 + ph / scale);

        let mut chart = ChartBuilder::on(&main)
            .margin_left(margin_l)
            .margin_right(margin_r)
            .margin_top(margin_t)
            .margin_bottom(margin_b)
            .y_label_area_size(y_labels)
            .x_label_area_size(x_labels)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(de)?;
        // The ground first, under the grid.
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(xr.0, yr.0), (xr.1, 0.0)],
                EARTH.filled(),
            )))
            .map_err(de)?;
        let fmt = |x: &f64| style::tick(*x);
        // Grid lines every 0.1, 0.2, 0.5, 1, 2, 5… m: the finest with at most 16 along the longer side.
        let span = (xr.1 - xr.0).max(yr.1 - yr.0);
        let mut step = 0.1;
        for k in 0..40 {
            let mag = 10f64.powi(k / 3 - 1);
            step = [1.0, 2.0, 5.0][(k % 3) as usize] * mag;
            if span / step <= 16.0 {
                break;
            }
        }
        let nx = ((xr.1 - xr.0) / step).round() as usize + 1;
        let ny = ((yr.1 - yr.0) / step).round() as usize + 1;
        chart
            .configure_mesh()
            .x_desc("x: forward from the rear contact (m)")
            .y_desc("y: height (m)")
            .x_labels(nx)
            .y_labels(ny)
            .x_label_formatter(&fmt)
            .y_label_formatter(&fmt)
            .label_style(font.text(sz.tick, INK))
            .axis_desc_style(font.text(sz.desc, INK))
            .max_light_lines(1)
            .light_line_style(GRID_LIGHT)
            .bold_line_style(GRID_LIGHT.mix(0.9))
            .axis_style(style::line(INK, 1))
            .draw()
            .map_err(de)?;
        let px = |p: (f64, f64)| chart.backend_coord(&p);
        let len_px = |m: f64| (m * scale).round() as i32;
        // The ground line.
        root.draw(&PathElement::new(
            vec![px((xr.0, 0.0)), px((xr.1, 0.0))],
            style::line(style::darken(EARTH, 0.55), 2),
        ))
        .map_err(de)?;

        // Wheels: the rim as a ring (outer radius r, inner from the mass), a cross at the hub.
        for wh in &sc.wheels {
            let hub = px((wh.x, wh.r));
            if wh.r <= 0.0 {
                // A skate: a small wedge at the contact point.
                let c = px((wh.x, 0.0));
                let k = (sz.marker * 3).max(6);
                root.draw(&Polygon::new(
                    vec![(c.0 - k, c.1), (c.0 + k, c.1), (c.0, c.1 - k)],
                    WHEEL.filled(),
                ))
                .map_err(de)?;
                continue;
            }
            let (ro, ri) = (wh.r * scale, wh.inner * scale);
            let ri = ri.min(ro - 2.0).max(0.0);
            ring(root, hub, ro, ri, style::lighten(WHEEL, 0.15))?;
            let k = len_px(0.04).max(5);
            for (a, b) in [((-k, 0), (k, 0)), ((0, -k), (0, k))] {
                root.draw(&PathElement::new(
                    vec![(hub.0 + a.0, hub.1 + a.1), (hub.0 + b.0, hub.1 + b.1)],
                    style::line(WHEEL, 2),
                ))
                .map_err(de)?;
            }
        }

        // The steer axis, dotted, from below the ground to the top of the picture; the fork offset.
        let (p0, d) = sc.steer_axis();
        let t_lo = -0.6 * below_px / scale;
        let t_hi = if d.1 > 1e-9 {
            (yr.1 - p0.1) / d.1
        } else {
            (xr.1 - xr.0).max(yr.1 - yr.0)
        };
        let a = px((p0.0 + t_lo * d.0, p0.1 + t_lo * d.1));
        let b = px((p0.0 + t_hi * d.0, p0.1 + t_hi * d.1));
        dotted(root, a, b, (sz.marker as f64 * 2.2).max(5.0), AXIS)?;
        if sc.wheels[1].r > 0.0 {
            let hub = px((sc.wheels[1].x, sc.wheels[1].r));
            root.draw(&PathElement::new(
                vec![hub, px(sc.fork_foot())],
                style::line(style::lighten(FORK, 0.2), 3),
            ))
            .map_err(de)?;
        }

        // The bodies: arms, then disks (translucent, so overlapping bodies stay visible).
        let arm_w = (sz.marker - 1).max(2) as u32;
        for body in &sc.bodies {
            let e = body.ends();
            let dark = style::darken(body.color, 0.3);
            for (p, q) in [(e[0], e[1]), (e[2], e[3])] {
                root.draw(&PathElement::new(
                    vec![px(p), px(q)],
                    style::line(dark, arm_w),
                ))
                .map_err(de)?;
            }
            let r = len_px(body.disk).max(3);
            for p in e.into_iter().chain([body.at]) {
                root.draw(&Circle::new(px(p), r, body.color.mix(0.5).filled()))
                    .map_err(de)?;
                root.draw(&Circle::new(px(p), r, style::line(dark, 1)))
                    .map_err(de)?;
            }
            // The centre: a small dark dot.
            root.draw(&Circle::new(px(body.at), 2, dark.filled()))
                .map_err(de)?;
        }

        // The total centre of mass.
        let com_r = (sz.marker * 3).max(7);
        let mut placed: Vec<Boxed> = Vec::new();
        if let Some((c, _)) = sc.com {
            let p = px(c);
            legend::centre_of_mass(root, p, com_r)?;
            placed.push(Boxed {
                x0: p.0 - com_r,
                y0: p.1 - com_r,
                x1: p.0 + com_r,
                y1: p.1 + com_r,
            });
        }

        // Body names beside their centres, where they do not cover another label or centre.
        let label_px = sz.label;
        for body in &sc.bodies {
            let r = len_px(body.disk).max(3);
            for q in body.ends().into_iter().chain([body.at]) {
                let p = px(q);
                placed.push(Boxed {
                    x0: p.0 - r,
                    y0: p.1 - r,
                    x1: p.0 + r,
                    y1: p.1 + r,
                });
            }
        }
        for body in &sc.bodies {
            let color = if body.odd {
                WARN
            } else {
                style::darken(body.color, 0.45)
            };
            let st = font.text(label_px, color);
            let (tw, th) = root.estimate_text_size(&body.name, &st).map_err(de)?;
            let (tw, th) = (tw as i32, th as i32);
            let p = px(body.at);
            let off = len_px(body.disk).max(3) + 4;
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

        // Dimension lines below the ground: the wheelbase, then the trail.
        let ground = px((0.0, 0.0)).1;
        let dim_style = font.text(sz.label, INK);
        let row1 = ground + (sz.label * 1.4).round() as i32;
        let x_rear = px((0.0, 0.0)).0;
        let x_front = px((sc.wheelbase, 0.0)).0;
        dimension(root, (x_rear, x_front), row1, ground, INK)?;
        root.draw_text(
            &format!("wheelbase {} m", style::sig4(sc.wheelbase)),
            &dim_style.clone().pos(Pos::new(HPos::Center, VPos::Top)),
            ((x_rear + x_front) / 2, row1 + 5),
        )
        .map_err(de)?;
        let row2 = ground + (sz.label * 3.9).round() as i32;
        let x_axis = px((sc.wheelbase + sc.trail, 0.0)).0;
        dimension(root, (x_front, x_axis), row2, ground, INK)?;
        root.draw_text(
            &format!("trail {} m", style::sig4(sc.trail)),
            &dim_style.clone().pos(Pos::new(HPos::Left, VPos::Center)),
            (x_front.max(x_axis) + 10, row2),
        )
        .map_err(de)?;
        // The head angle, beside the upper steer axis, where it covers no body or label and stays in
        // the plot area.
        let (cols, rows) = chart.plotting_area().get_pixel_range();
        let text = format!("steer axis, head angle {}", deg(PI / 2.0 - sc.lam));
        let st = font.text(sz.label, AXIS);
        let (tw, th) = root.estimate_text_size(&text, &st).map_err(de)?;
        let (tw, th) = (tw as i32, th as i32);
        let mut spots = Vec::new();
        for f in [0.92, 0.82, 0.72, 0.62, 0.52, 0.42] {
            let q = px((p0.0 + f * t_hi * d.0, p0.1 + f * t_hi * d.1));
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
            .map_err(de)?;

        // The coordinate frames.
        if self.axes {
            let len = (100.0 * s).round() as i32;
            let (sl, cl) = sc.lam.sin_cos();
            frame(
                root,
                font,
                sz,
                px((0.0, 0.0)),
                [((1.0, 0.0), "x"), ((0.0, 1.0), "y")],
                len,
                XY_FRAME,
            )?;
            frame(
                root,
                font,
                sz,
                px(p0),
                [((cl, sl), "u"), ((-sl, cl), "v")],
                len,
                UV_FRAME,
            )?;
        }

        // The legend, in its column beside the plot.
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
        if self.axes {
            entries.push(Entry::new(
                Symbol::Line(XY_FRAME, 2),
                "x, y: frame at the rear contact",
            ));
            entries.push(Entry::new(
                Symbol::Line(UV_FRAME, 2),
                "u, v: steer-axis frame",
            ));
        }
        let (sx, _) = side.get_base_pixel();
        let (_, plot_rows) = chart.plotting_area().get_pixel_range();
        legend::draw(
            root,
            font,
            &entries,
            sz.legend,
            (sx + 4, plot_rows.start),
            0,
        )?;
        // How to read the dumbbells, under the legend.
        let lh = legend::height(root, font, &entries, sz.legend, 0)?;
        let note = font.text(sz.legend * 0.9, NOTE);
        let mut y = plot_rows.start + lh + (sz.legend * 0.8) as i32;
        for line in [
            "Each body: its mass as six",
            "equal disks (area ∝ mass) on",
            "its principal axes; longer arms,",
            "more inertia about the other",
            "axes. The two disks on z",
            "overlap at the centre of mass.",
        ] {
            root.draw_text(
                line,
                &note.clone().pos(Pos::new(HPos::Left, VPos::Top)),
                (sx + 8, y),
            )
            .map_err(de)?;
            y += (sz.legend * 1.3).round() as i32;
        }
        Ok(())
    }
}

/// A filled ring (annulus) centred on `c` (pixels) between radii `ri` and `ro` (pixels), as one
/// polygon: the outer circle, then the inner one backwards, joined by a cut of no width.
fn ring<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: (i32, i32),
    ro: f64,
    ri: f64,
    color: RGBColor,
) -> DrawResult {
    let n = ((ro * 0.8) as usize).clamp(48, 360);
    let pt = |r: f64, k: usize| {
        let a = 2.0 * PI * k as f64 / n as f64;
        (
            c.0 + (r * a.cos()).round() as i32,
            c.1 - (r * a.sin()).round() as i32,
        )
    };
    let mut pts: Vec<(i32, i32)> = (0..=n).map(|k| pt(ro, k)).collect();
    if ri > 0.5 {
        pts.extend((0..=n).rev().map(|k| pt(ri, k)));
    }
    root.draw(&Polygon::new(pts, color.filled())).map_err(de)?;
    root.draw(&Circle::new(c, ro.round() as i32, style::line(WHEEL, 1)))
        .map_err(de)
}

/// A dotted line from `a` to `b` (pixels), dots `gap` pixels apart.
fn dotted<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    a: (i32, i32),
    b: (i32, i32),
    gap: f64,
    c: RGBColor,
) -> DrawResult {
    let (dx, dy) = (f64::from(b.0 - a.0), f64::from(b.1 - a.1));
    let len = dx.hypot(dy);
    let n = (len / gap).floor() as i32;
    for k in 0..=n {
        let t = f64::from(k) * gap / len.max(1e-9);
        let p = (a.0 + (t * dx).round() as i32, a.1 + (t * dy).round() as i32);
        root.draw(&Circle::new(p, 2, c.filled())).map_err(de)?;
    }
    Ok(())
}

/// A horizontal dimension line at pixel row `y` between the columns `x` (either order), with arrow
/// heads and thin extension lines up to the ground row `ground`.
fn dimension<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    x: (i32, i32),
    y: i32,
    ground: i32,
    c: RGBColor,
) -> DrawResult {
    let (a, b) = (x.0.min(x.1), x.0.max(x.1));
    for e in [a, b] {
        root.draw(&PathElement::new(
            vec![(e, ground + 2), (e, y + 6)],
            style::line(style::lighten(c, 0.4), 1),
        ))
        .map_err(de)?;
    }
    root.draw(&PathElement::new(vec![(a, y), (b, y)], style::line(c, 1)))
        .map_err(de)?;
    let k = 7.min((b - a) / 2).max(2);
    for (tip, dir) in [(a, 1), (b, -1)] {
        root.draw(&Polygon::new(
            vec![(tip, y), (tip + dir * k, y - 3), (tip + dir * k, y + 3)],
            c.filled(),
        ))
        .map_err(de)?;
    }
    Ok(())
}

/// A coordinate frame: two arrows of `len` pixels from `o` along the unit vectors (y up), labelled.
fn frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    font: &Font,
    sz: Sizes,
    o: (i32, i32),
    axes: [((f64, f64), &str); 2],
    len: i32,
    c: RGBColor,
) -> DrawResult {
    for ((ux, uy), name) in axes {
        let tip = (
            o.0 + (ux * f64::from(len)).round() as i32,
            o.1 - (uy * f64::from(len)).round() as i32,
        );
        root.draw(&PathElement::new(vec![o, tip], style::line(c, 2)))
            .map_err(de)?;
        // Arrow head.
        let (bx, by) = (-ux, uy);
        let (nx, ny) = (-by, bx);
        let k = 9.0;
        let head = vec![
            tip,
            (
                tip.0 + (k * bx + 0.45 * k * nx).round() as i32,
                tip.1 + (k * by + 0.45 * k * ny).round() as i32,
            ),
            (
                tip.0 + (k * bx - 0.45 * k * nx).round() as i32,
                tip.1 + (k * by - 0.45 * k * ny).round() as i32,
            ),
        ];
        root.draw(&Polygon::new(head, c.filled())).map_err(de)?;
        // The name past the tip, on a white box so it reads over wheels and bodies.
        let st = font.text(sz.label, c);
        let (tw, th) = root.estimate_text_size(name, &st).map_err(de)?;
        let (tw, th) = (tw as i32, th as i32);
        let at = (
            tip.0 + (ux * 16.0).round() as i32,
            tip.1 - (uy * 16.0).round() as i32,
        );
        root.draw(&Rectangle::new(
            [
                (at.0 - tw / 2 - 3, at.1 - th / 2 - 1),
                (at.0 + tw / 2 + 3, at.1 + th / 2 + 1),
            ],
            WHITE.mix(0.85).filled(),
        ))
        .map_err(de)?;
        root.draw_text(name, &st.pos(Pos::new(HPos::Center, VPos::Center)), at)
            .map_err(de)?;
    }
    Ok(())
}

/// The in-plane tensor `[Ixx, Iyy, Ixy]` of a dumbbell (kg m²): its six point masses about its centre.
#[cfg(test)]
fn dumbbell_tensor(m: f64, arms: [f64; 3], alpha: f64) -> ([f64; 3], f64) {
    let (s, c) = alpha.sin_cos();
    let [l1, l2, lz] = arms;
    let pts = [
        (l1 * c, l1 * s, 0.0),
        (-l1 * c, -l1 * s, 0.0),
        (-l2 * s, l2 * c, 0.0),
        (l2 * s, -l2 * c, 0.0),
        (0.0, 0.0, lz),
        (0.0, 0.0, -lz),
    ];
    let mut t = [0.0; 3];
    let mut zz = 0.0;
    for (x, y, z) in pts {
        let q = m / 6.0;
        t[0] += q * (y * y + z * z);
        t[1] += q * (x * x + z * z);
        t[2] -= q * x * y;
        zz += q * (x * x + y * y);
    }
    (t, zz)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bike::jbike6::planar_tensor;

    #[test]
    fn dumbbells_reproduce_the_inertia() {
        // The Schwinn Crown's rider and frame, and a slender rod (Izz = I11 + I22 is the limit).
        for (m, i11, i22, izz, alpha) in [
            (80.0, 10.531129, 2.468871, 12.0, -0.2596),
            (2.5, 0.058579, 0.341421, 0.4, 0.4),
            (1.5, 0.05879, 0.000588, 0.05879, 0.332),
            (3.0, 1.0, 0.0, 1.0, 0.0),
        ] {
            let arms = dumbbell_arms(m, i11, i22, izz).unwrap();
            let (t, zz) = dumbbell_tensor(m, arms, alpha);
            let want = planar_tensor(i11, i22, alpha);
            for k in 0..3 {
                assert!(
                    (t[k] - want[k]).abs() < 1e-12,
                    "{k}: {} vs {}",
                    t[k],
                    want[k]
                );
            }
            assert!((zz - izz).abs() < 1e-12);
        }
        assert_eq!(dumbbell_arms(0.0, 1.0, 1.0, 1.0), None);
        // Inertias that break the triangle inequality: the arm is 0, not NaN.
        let a = dumbbell_arms(1.0, 5.0, 1.0, 1.0).unwrap();
        assert_eq!(a[0], 0.0);
        assert!(a.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn disks_and_rims_follow_the_seed() {
        // 400 π R² = m/6.
        let r = disk_radius(6.0);
        assert!((400.0 * PI * r * r - 1.0).abs() < 1e-12);
        // 400 π (R0² − Ri²) = m.
        let ri = rim_inner_radius(0.35, 3.0);
        assert!((400.0 * PI * (0.35f64.powi(2) - ri * ri) - 3.0).abs() < 1e-12);
        assert_eq!(rim_inner_radius(0.01, 100.0), 0.0);
    }

    #[test]
    fn the_scene_of_the_benchmark_and_of_an_implausible_bike() {
        let bike = Bike::meijaard2007();
        let sc = Scene::new(&bike);
        let names: Vec<&str> = sc.bodies.iter().map(|b| b.name.as_str()).collect();
        assert_eq!(names, ["B", "H"]);
        assert!(sc.warnings.is_empty(), "{:?}", sc.warnings);
        assert!((sc.bodies[0].at.0 - 0.3).abs() < 1e-12 && (sc.bodies[0].at.1 - 0.9).abs() < 1e-12);
        assert!((sc.bodies[1].at.0 - 0.9).abs() < 1e-12 && (sc.bodies[1].at.1 - 0.7).abs() < 1e-12);
        let ((x, y), m) = sc.com.unwrap();
        assert!((m - 94.0).abs() < 1e-12);
        let want_x = (85.0 * 0.3 + 4.0 * 0.9 + 3.0 * 1.02) / 94.0;
        let want_y = (2.0 * 0.3 + 85.0 * 0.9 + 4.0 * 0.7 + 3.0 * 0.35) / 94.0;
        assert!((x - want_x).abs() < 1e-12 && (y - want_y).abs() < 1e-12);
        // The steer axis meets the ground at w + c.
        assert!((sc.steer_axis().0.0 - 1.1).abs() < 1e-12);

        // A rider under the ground and a fork ahead of the front wheel are named.
        let mut j = Jbike6::schwinn_crown();
        j.rider.y = -0.3;
        j.fork.position = crate::bike::FrontPosition::Ground { x: 1.8, y: 0.5 };
        let odd = Bike::new("odd", Description::Jbike6(j));
        let sc = Scene::new(&odd);
        let text = sc.warnings.join("\n");
        assert!(
            text.contains("rider: centre of mass under the ground"),
            "{text}"
        );
        assert!(
            text.contains("fork: centre of mass ahead of the front wheel"),
            "{text}"
        );
        assert!(sc.bodies.iter().filter(|b| b.odd).count() == 2);
    }
}
