//! One frame of an animation, in named steps: the title lines, the ground (a tinted plane with a
//! grid fixed to it, so the motion shows as the camera follows the bicycle), the tracks of both
//! contact points up to the frame, the bicycle's shadow straight below it, the bicycle's parts far
//! to near (the wheels as discs in their planes with four spokes, one of them coloured, turning by
//! the wheel's absolute angle; the rear frame, the fork with its handlebar, the dashed steer axis,
//! the mass centres of B and H), a legend, and the time and state under the view (a run that fell
//! says when and why on its last frame).

use super::Film;
use super::scene::{Bike3d, Camera, P3, Wheel, add, mul, sub};
use crate::nonlinear::simulate::index;
use crate::plot::canvas::Fine;
use crate::plot::frame::Frame;
use crate::plot::style::{self, INK, NOTE, WARN};
use crate::plot::{Backend, DrawResult, Figure, Page, de};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::f64::consts::{PI, TAU};

/// The rear frame B and its track.
const REAR: RGBColor = style::WEAVE;
/// The front frame H and its track.
const FRONT: RGBColor = style::CAPSIZE;
/// The ground plane.
const GROUND: RGBColor = RGBColor(243, 241, 235);
/// The ground's grid lines.
const GRID: RGBColor = RGBColor(212, 208, 198);
/// Tyres and hubs.
const TYRE: RGBColor = RGBColor(45, 45, 45);
/// Spokes and discs.
const SPOKE: RGBColor = RGBColor(140, 140, 140);
/// The steer axis.
const AXIS: RGBColor = RGBColor(95, 95, 95);
/// Points of a rim drawn.
const RIM_POINTS: usize = 72;

/// Frame `k` of a film.
pub(super) struct Shot<'a> {
    pub(super) film: &'a Film<'a>,
    pub(super) k: usize,
}

/// The parts of the bicycle as 3-D polylines (besides the wheels).
struct Parts {
    /// The rear frame: the head's top, the rear hub, the head's bottom.
    rear: Vec<P3>,
    /// The head tube, on the steer axis.
    head: [P3; 2],
    /// The fork: the steer axis from the handlebar down to the front hub's foot, then the hub.
    fork: Vec<P3>,
    /// The handlebar.
    bar: [P3; 2],
    /// The steer axis, from the ground to above the handlebar.
    axis: [P3; 2],
}

fn parts(b: &Bike3d, wheelbase: f64) -> Parts {
    let s_r = b.along_axis(b.rear.centre);
    let s_f = b.along_axis(b.front.centre);
    let top = s_r.min(s_f) - 0.4 * wheelbase;
    let (hi, lo) = (top + 0.15 * wheelbase, s_r.max(s_f) - 0.05 * wheelbase);
    let t = b.on_axis(top);
    Parts {
        rear: vec![b.on_axis(hi), b.rear.centre, b.on_axis(lo)],
        head: [b.on_axis(hi), b.on_axis(lo)],
        fork: vec![t, b.on_axis(s_f), b.front.centre],
        bar: [
            add(t, mul(b.bar, 0.22 * wheelbase)),
            add(t, mul(b.bar, -0.22 * wheelbase)),
        ],
        axis: [b.joint, b.on_axis(top - 0.12 * wheelbase)],
    }
}

/// The rim's points (the contact alone for a skate), closed.
fn rim(w: &Wheel) -> Vec<P3> {
    (0..=RIM_POINTS)
        .map(|k| w.rim(TAU * k as f64 / RIM_POINTS as f64))
        .collect()
}

/// The scale (layout pixels per metre) and the view's centre from the followed point that fit the
/// upright bicycle `b` into about half the page.
pub(super) fn fit(cam: &Camera, b: &Bike3d, page: &Page, wheelbase: f64) -> (f64, (f64, f64)) {
    let p = parts(b, wheelbase);
    let pts: Vec<(f64, f64)> = rim(&b.rear)
        .into_iter()
        .chain(rim(&b.front))
        .chain(p.rear)
        .chain(p.fork)
        .chain(p.bar)
        .chain(p.axis)
        .chain([b.b, b.h])
        .map(|q| cam.view(q))
        .collect();
    let (lo, hi) = pts.iter().fold(
        (
            (f64::INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        ),
        |(lo, hi), &(a, c)| ((lo.0.min(a), lo.1.min(c)), (hi.0.max(a), hi.1.max(c))),
    );
    let (w, h) = (f64::from(page.layout.0), f64::from(page.layout.1));
    let ext = ((hi.0 - lo.0).max(1e-3), (hi.1 - lo.1).max(1e-3));
    let scale = (0.58 * w / ext.0).min(0.48 * h / ext.1);
    let centre = (0.5 * (lo.0 + hi.0), 0.5 * (lo.1 + hi.1));
    let f = cam.view(super::followed(
        &crate::nonlinear::simulate::State::zeros(),
        wheelbase,
    ));
    (scale, (centre.0 - f.0, centre.1 - f.1))
}

/// The map of world points to layout pixels of one frame.
struct View {
    cam: Camera,
    scale: f64,
    /// The view-plane point at the centre.
    at: (f64, f64),
    /// The centre (layout pixels).
    c: (f64, f64),
    /// The scene's rectangle (layout pixels): x0, y0, x1, y1.
    rect: [f64; 4],
}

impl View {
    fn px(&self, p: P3) -> (f64, f64) {
        let (a, b) = self.cam.view(p);
        (
            self.c.0 + self.scale * (a - self.at.0),
            self.c.1 - self.scale * (b - self.at.1),
        )
    }

    fn pxs(&self, pts: &[P3]) -> Vec<(f64, f64)> {
        pts.iter().map(|&p| self.px(p)).collect()
    }

    /// The ground point at layout pixel `(x, y)`.
    fn ground(&self, (x, y): (f64, f64)) -> P3 {
        let a = self.at.0 + (x - self.c.0) / self.scale;
        let b = self.at.1 - (y - self.c.1) / self.scale;
        self.cam.on_ground((a, b))
    }
}

/// The pieces of the polyline `pts` inside `rect` (Liang–Barsky on each segment).
fn clip(pts: &[(f64, f64)], rect: [f64; 4]) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    for s in pts.windows(2) {
        let ((x0, y0), (x1, y1)) = (s[0], s[1]);
        let (dx, dy) = (x1 - x0, y1 - y0);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut inside = true;
        for (p, q) in [
            (-dx, x0 - rect[0]),
            (dx, rect[2] - x0),
            (-dy, y0 - rect[1]),
            (dy, rect[3] - y0),
        ] {
            if p == 0.0 {
                inside &= q >= 0.0;
            } else if p < 0.0 {
                t0 = t0.max(q / p);
            } else {
                t1 = t1.min(q / p);
            }
        }
        if !inside || t0 > t1 {
            open = false;
            continue;
        }
        let a = (x0 + t0 * dx, y0 + t0 * dy);
        let b = (x0 + t1 * dx, y0 + t1 * dy);
        match out.last_mut() {
            Some(last) if open && t0 == 0.0 => last.push(b),
            _ => out.push(vec![a, b]),
        }
        open = t1 == 1.0;
    }
    out
}

/// Something drawn of the bicycle, at its depth (larger is nearer).
struct Item {
    depth: f64,
    marks: Vec<Fine>,
}

fn path(pts: Vec<(f64, f64)>, color: RGBColor, alpha: f64, width: f64) -> Fine {
    Fine::Path {
        pts,
        color,
        alpha,
        width,
    }
}

/// A mass centre: a dot with a white ring.
fn dot_at(c: (f64, f64), color: RGBColor) -> Vec<Fine> {
    vec![
        Fine::circle(c, 7.0, RGBColor(255, 255, 255), true, 0.0),
        Fine::circle(c, 5.5, color, true, 0.0),
    ]
}

impl Shot<'_> {
    /// A wheel: its disc, tyre, spokes (the first coloured) and hub; a skate's blade on its line.
    fn wheel(&self, v: &View, w: &Wheel, color: RGBColor, wheelbase: f64) -> Item {
        let mut marks = Vec::new();
        if w.radius > 0.0 {
            let rim = v.pxs(&rim(w));
            marks.push(Fine::Polygon {
                pts: rim.clone(),
                color: SPOKE,
                alpha: 0.22,
            });
            for k in (0..4).rev() {
                let end = v.px(w.rim(0.5 * PI * f64::from(k)));
                let (c, width) = if k == 0 { (color, 3.0) } else { (SPOKE, 1.5) };
                marks.push(path(vec![v.px(w.centre), end], c, 1.0, width));
            }
            marks.push(path(rim, TYRE, 1.0, 3.5));
            marks.push(Fine::circle(v.px(w.centre), 3.5, TYRE, true, 0.0));
        } else {
            let half = mul(w.heading, 0.08 * wheelbase);
            let blade = vec![v.px(sub(w.contact, half)), v.px(add(w.contact, half))];
            marks.push(path(blade, TYRE, 1.0, 5.0));
            marks.push(Fine::circle(v.px(w.contact), 3.5, color, true, 0.0));
        }
        Item {
            depth: v.cam.depth(w.centre),
            marks,
        }
    }

    /// The bicycle's parts, far to near.
    fn bicycle(&self, v: &View, b: &Bike3d) -> Vec<Item> {
        let wb = self.film.wheelbase;
        let p = parts(b, wb);
        let mid = |pts: &[P3]| {
            let s = pts.iter().fold([0.0; 3], |s, &q| add(s, q));
            v.cam.depth(mul(s, 1.0 / pts.len() as f64))
        };
        let fork_depth = mid(&p.fork);
        let axis: Vec<Fine> = crate::plot::marks::dashes(&v.pxs(&p.axis), 9.0, 6.0)
            .into_iter()
            .map(|d| path(d, AXIS, 1.0, 1.5))
            .collect();
        let mut items = vec![
            self.wheel(v, &b.rear, REAR, wb),
            self.wheel(v, &b.front, FRONT, wb),
            Item {
                depth: mid(&p.rear),
                marks: vec![
                    path(v.pxs(&p.head), style::lighten(REAR, 0.35), 1.0, 9.0),
                    path(v.pxs(&p.rear), REAR, 1.0, 4.5),
                ],
            },
            Item {
                depth: fork_depth - 1e-6,
                marks: axis,
            },
            Item {
                depth: fork_depth,
                marks: vec![
                    path(v.pxs(&p.fork), FRONT, 1.0, 4.0),
                    path(v.pxs(&p.bar), FRONT, 1.0, 4.0),
                ],
            },
            Item {
                depth: v.cam.depth(b.b),
                marks: dot_at(v.px(b.b), REAR),
            },
            Item {
                depth: v.cam.depth(b.h),
                marks: dot_at(v.px(b.h), FRONT),
            },
        ];
        items.sort_by(|a, b| a.depth.total_cmp(&b.depth));
        items
    }

    /// The bicycle's shadow: its rims and frames (not the handlebar) straight below it on the ground.
    fn shadow(&self, v: &View, b: &Bike3d) -> Vec<Fine> {
        let flat = |pts: Vec<P3>| {
            v.pxs(
                &pts.into_iter()
                    .map(|q| [q[0], q[1], 0.0])
                    .collect::<Vec<_>>(),
            )
        };
        let p = parts(b, self.film.wheelbase);
        let shade = RGBColor(120, 116, 108);
        let mut out = Vec::new();
        for w in [&b.rear, &b.front] {
            if w.radius > 0.0 {
                out.push(path(flat(rim(w)), shade, 0.35, 3.0));
            }
        }
        for line in [p.rear, p.fork] {
            out.push(path(flat(line), shade, 0.35, 3.0));
        }
        out
    }

    /// The ground's grid lines across the scene's rectangle.
    fn grid(&self, v: &View) -> Vec<Fine> {
        let [x0, y0, x1, y1] = v.rect;
        let corners = [(x0, y0), (x1, y0), (x0, y1), (x1, y1)].map(|c| v.ground(c));
        let range = |i: usize| {
            corners
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| {
                    (lo.min(c[i]), hi.max(c[i]))
                })
        };
        let s = self.film.grid;
        let (xs, ys) = (range(0), range(1));
        let mut out = Vec::new();
        let lines = |(lo, hi): (f64, f64)| {
            let k0 = (lo / s).floor() as i64;
            let k1 = (hi / s).ceil() as i64;
            // At most a few hundred lines (the view's ground is a few tens of wheelbases).
            (k0..=k1.min(k0 + 400)).map(move |k| k as f64 * s)
        };
        for x in lines(xs) {
            let seg = v.pxs(&[[x, ys.0, 0.0], [x, ys.1, 0.0]]);
            out.extend(
                clip(&seg, v.rect)
                    .into_iter()
                    .map(|p| path(p, GRID, 1.0, 1.2)),
            );
        }
        for y in lines(ys) {
            let seg = v.pxs(&[[xs.0, y, 0.0], [xs.1, y, 0.0]]);
            out.extend(
                clip(&seg, v.rect)
                    .into_iter()
                    .map(|p| path(p, GRID, 1.0, 1.2)),
            );
        }
        out
    }

    /// The contact points' tracks up to this frame: the rear's and the front's.
    fn tracks(&self, v: &View) -> Vec<Fine> {
        let film = self.film;
        let upto = &film.shots[..=film.frames[self.k]];
        let mut out = Vec::new();
        for (front, color) in [(false, REAR), (true, FRONT)] {
            let pts: Vec<P3> = upto
                .iter()
                .map(|s| {
                    if front {
                        s.2.front.contact
                    } else {
                        s.2.rear.contact
                    }
                })
                .collect();
            let px = v.pxs(&pts);
            out.extend(
                clip(&px, v.rect)
                    .into_iter()
                    .map(|p| path(p, style::lighten(color, 0.15), 1.0, 2.5)),
            );
        }
        out
    }
}

impl Figure for Shot<'_> {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let film = self.film;
        let frame = Frame::open(root, &film.font, &film.page, film.title, film.sub, &[])?;
        let sz = frame.sz;
        let (w, h) = (f64::from(frame.w), f64::from(frame.h));
        let band = (2.6 * sz.sub).round();
        let rect = [0.0, f64::from(frame.top), w, h - band];
        let (t, y, bike) = &film.shots[film.frames[self.k]];
        let f = film.camera.view(super::followed(y, film.wheelbase));
        let v = View {
            cam: film.camera,
            scale: film.scale,
            at: (f.0 + film.offset.0, f.1 + film.offset.1),
            c: (0.5 * (rect[0] + rect[2]), 0.5 * (rect[1] + rect[3])),
            rect,
        };
        let [x0, y0, x1, y1] = rect;
        let mut marks = vec![Fine::polygon(
            vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1)],
            GROUND,
        )];
        marks.extend(self.grid(&v));
        marks.extend(self.tracks(&v));
        marks.extend(self.shadow(&v, bike));
        marks.extend(self.bicycle(&v, bike).into_iter().flat_map(|i| i.marks));
        for m in &marks {
            root.draw(m).map_err(de)?;
        }
        self.legend(root, &frame, rect)?;
        // The time and the state under the view; a fall on the last frame.
        let left = Pos::new(HPos::Left, VPos::Center);
        let right = Pos::new(HPos::Right, VPos::Center);
        let line1 = (h - band + 0.75 * sz.sub).round() as i32;
        let line2 = (h - band + 1.95 * sz.sub).round() as i32;
        let stamp = format!("t = {:.*} s", film.decimals, t);
        root.draw_text(&stamp, &film.font.text(sz.desc, INK).pos(left), (12, line1))
            .map_err(de)?;
        let deg = |x: f64| format!("{:.1}°", x.to_degrees()).replace('-', "−");
        let state = format!(
            "lean {}, steer {}, yaw {}, speed {:.2} m/s",
            deg(y[index::ROLL]),
            deg(y[index::STEER]),
            deg(y[index::YAW]),
            y[index::SPEED]
        )
        .replace("speed -", "speed −");
        root.draw_text(
            &state,
            &film.font.text(sz.sub, NOTE).pos(right),
            (frame.w - 12, line1),
        )
        .map_err(de)?;
        let last = self.k + 1 == film.frames.len();
        let note = match (&film.fell, last) {
            (Some((time, why)), true) => Some((format!("fell at t = {time:.3} s: {why}"), WARN)),
            _ => None,
        };
        if let Some((text, color)) = note {
            root.draw_text(&text, &film.font.text(sz.sub, color).pos(left), (12, line2))
                .map_err(de)?;
        }
        Ok(())
    }
}

impl Shot<'_> {
    /// The legend in the view's top left corner: the rear frame and track, the front's, the axis.
    fn legend<DB: Backend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        frame: &Frame<'_, DB>,
        rect: [f64; 4],
    ) -> DrawResult {
        let film = self.film;
        let size = frame.sz.legend;
        let left = Pos::new(HPos::Left, VPos::Center);
        let rows = [
            (REAR, false, "rear frame B, its mass centre, rear track"),
            (FRONT, false, "front frame H, its mass centre, front track"),
            (AXIS, true, "steer axis"),
        ];
        for (i, (color, dashed, text)) in rows.into_iter().enumerate() {
            let y = rect[1] + 0.9 * size + 1.3 * size * i as f64;
            let (x0, x1) = (rect[0] + 14.0, rect[0] + 44.0);
            if dashed {
                for d in crate::plot::marks::dashes(&[(x0, y), (x1, y)], 9.0, 6.0) {
                    root.draw(&path(d, color, 1.0, 1.5)).map_err(de)?;
                }
            } else {
                root.draw(&path(vec![(x0, y), (x1, y)], color, 1.0, 4.0))
                    .map_err(de)?;
            }
            root.draw_text(
                text,
                &film.font.text(size, INK).pos(left),
                ((x1 + 8.0) as i32, y.round() as i32),
            )
            .map_err(de)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_what_is_inside() {
        let rect = [0.0, 0.0, 10.0, 10.0];
        let pieces = clip(&[(-5.0, 5.0), (5.0, 5.0), (5.0, 15.0), (20.0, 15.0)], rect);
        assert_eq!(pieces, vec![vec![(0.0, 5.0), (5.0, 5.0), (5.0, 10.0)]]);
        let pieces = clip(&[(1.0, 1.0), (2.0, 2.0), (3.0, 1.0)], rect);
        assert_eq!(pieces, vec![vec![(1.0, 1.0), (2.0, 2.0), (3.0, 1.0)]]);
        assert!(clip(&[(-1.0, -1.0), (-2.0, 20.0)], rect).is_empty());
        // Out and back in: two pieces.
        let pieces = clip(&[(5.0, 5.0), (5.0, 20.0), (6.0, 5.0)], rect);
        assert_eq!(pieces.len(), 2);
    }
}
