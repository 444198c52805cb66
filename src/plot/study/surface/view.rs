//! The view of a surface: an orthographic projection of its box onto the picture in layout pixels
//! (f64, never rounded), and the box's back walls, grid, axes, ticks, tick labels and axis names,
//! all placed from that one projection so that they and the data agree to the fraction of a pixel.
//!
//! The view looks down on the box from above its front corner of the greatest x and the least depth
//! (as matplotlib's default view does, turned a little more to face x): x runs along the front from
//! the left corner down to the nearest corner and increases to the right; the depth axis runs from
//! the nearest corner up to the right and increases away from the reader; the vertical axis stands
//! at the left corner, up. (MATLAB's default view, JBike6Batch's, looks from the corner of the least
//! x and y instead, where one of the two axes reads right to left.)

use crate::plot::canvas::Fine;
use crate::plot::contour::levels;
use crate::plot::frame::Box3d;
use crate::plot::style::{self, GRID_BOLD, GRID_LIGHT, INK};
use crate::plot::{Backend, DrawResult, de};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A point of the box: (x across, the value up, y in depth), in the order of [`Box3d`]'s ranges.
pub(crate) type P3 = (f64, f64, f64);

/// A rectangle of the picture (layout pixels): left, top, right, bottom.
pub(crate) type Rect = (f64, f64, f64, f64);

/// The view's azimuth (rad): turned from looking along +depth so that the nearest corner is that of
/// the greatest x and the least depth. (A solid rising steeply towards greater x, as the capsize
/// speed does with trail, turns its face away from a view turned much further.)
const AZIMUTH: f64 = 25.0 * std::f64::consts::PI / 180.0;
/// The view's elevation (rad): looking down on the box.
const ELEVATION: f64 = 30.0 * std::f64::consts::PI / 180.0;
/// The box's height against its width and depth (both 1).
const HEIGHT: f64 = 0.7;
/// A tick mark's length, and the gap from its end to its label (layout pixels).
const TICK: f64 = 6.0;
const TICK_GAP: f64 = 3.0;

/// The projection of a box onto the picture.
#[derive(Clone, Copy)]
pub(crate) struct View {
    /// The box.
    pub(crate) b: Box3d,
    /// Layout pixels per unit of the box's width.
    scale: f64,
    /// Where the box's centre lands (layout pixels).
    origin: (f64, f64),
}

impl View {
    /// The view of `b` at unit scale, centred on the picture's origin.
    pub(crate) fn new(b: Box3d) -> View {
        View {
            b,
            scale: 1.0,
            origin: (0.0, 0.0),
        }
    }

    /// `p` in the box's own frame: across, in depth (each from −1/2 to 1/2) and up (from −HEIGHT/2 to
    /// HEIGHT/2). A range of one value maps to 0.
    fn unit(&self, (x, v, y): P3) -> (f64, f64, f64) {
        let f = |t: f64, (lo, hi): (f64, f64)| {
            if hi > lo {
                (t - lo) / (hi - lo) - 0.5
            } else {
                0.0
            }
        };
        (f(x, self.b.x), f(y, self.b.z), HEIGHT * f(v, self.b.y))
    }

    /// `p` on the screen at unit scale about the origin, y up.
    fn screen(&self, p: P3) -> (f64, f64) {
        let (x, y, z) = self.unit(p);
        let (sa, ca) = AZIMUTH.sin_cos();
        let (se, ce) = ELEVATION.sin_cos();
        (ca * x + sa * y, se * (-sa * x + ca * y) + ce * z)
    }

    /// The layout pixel of `p` (unrounded).
    pub(crate) fn at(&self, p: P3) -> (f64, f64) {
        let (u, w) = self.screen(p);
        (
            self.origin.0 + self.scale * u,
            self.origin.1 - self.scale * w,
        )
    }

    /// How far back `p`'s foot on the floor lies along the line of sight (greater: farther). Drawn
    /// far to near by it, the cells of a surface over the grid and the segments on the grid's edges
    /// hide one another correctly: whatever lies in front of a cell or edge, on a line of sight, stands
    /// on cells of a smaller `floor_depth`.
    pub(crate) fn floor_depth(&self, p: P3) -> f64 {
        let (x, y, _) = self.unit(p);
        let (sa, ca) = AZIMUTH.sin_cos();
        -sa * x + ca * y
    }

    /// The box's eight corners.
    fn corners(&self) -> [P3; 8] {
        let (x, v, y) = (self.b.x, self.b.y, self.b.z);
        let mut out = [(0.0, 0.0, 0.0); 8];
        for (k, c) in out.iter_mut().enumerate() {
            *c = (
                if k & 1 == 0 { x.0 } else { x.1 },
                if k & 2 == 0 { v.0 } else { v.1 },
                if k & 4 == 0 { y.0 } else { y.1 },
            );
        }
        out
    }

    /// The rectangle the box covers on the picture.
    pub(crate) fn extent(&self) -> Rect {
        let mut r = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        for c in self.corners() {
            r = union(r, point_rect(self.at(c)));
        }
        r
    }

    /// The screen direction (unit, y down) in which `p` moves as `d` (box units across, up, depth)
    /// is added to it.
    fn direction(&self, p: P3, d: (f64, f64, f64)) -> (f64, f64) {
        let (b, s) = (self.b, 0.1);
        let q = (
            p.0 + d.0 * s * (b.x.1 - b.x.0).max(1e-300),
            p.1 + d.1 * s * (b.y.1 - b.y.0).max(1e-300),
            p.2 + d.2 * s * (b.z.1 - b.z.0).max(1e-300),
        );
        let (a, c) = (self.at(p), self.at(q));
        let (dx, dy) = (c.0 - a.0, c.1 - a.1);
        let n = dx.hypot(dy);
        if n > 0.0 {
            (dx / n, dy / n)
        } else {
            (0.0, 1.0)
        }
    }
}

/// The smallest rectangle holding `a` and `b`.
pub(crate) fn union(a: Rect, b: Rect) -> Rect {
    (a.0.min(b.0), a.1.min(b.1), a.2.max(b.2), a.3.max(b.3))
}

fn point_rect((x, y): (f64, f64)) -> Rect {
    (x, y, x, y)
}

/// Whether `a` and `b` overlap, `pad` px apart at least.
fn overlap(a: Rect, b: Rect, pad: f64) -> bool {
    a.0 < b.2 + pad && b.0 < a.2 + pad && a.1 < b.3 + pad && b.1 < a.3 + pad
}

/// A text to draw: its anchor point (layout pixels), how it is anchored there, its size, whether it
/// reads upwards (turned a quarter left), and the width and height of its layout box.
#[derive(Clone)]
pub(crate) struct Text {
    /// What it says.
    pub(crate) text: String,
    /// The anchor point.
    pub(crate) at: (f64, f64),
    /// How the text lies about the anchor (before any turn).
    pub(crate) pos: (HPos, VPos),
    /// Its size (layout pixels).
    pub(crate) size: f64,
    /// Turned to read upwards.
    pub(crate) upward: bool,
    /// Its layout box, unturned: width and height.
    pub(crate) wh: (f64, f64),
}

impl Text {
    /// The rectangle it covers as drawn: its layout box's width, and the font's ascent to descent
    /// (its size, a little more) about the layout box's middle, where the canvas centres the
    /// capitals (the layout box of "70" is the digits' height, the text drawn is taller).
    pub(crate) fn rect(&self) -> Rect {
        let (w, h) = self.wh;
        let (ax, ay) = self.at;
        let dx = match self.pos.0 {
            HPos::Left => 0.0,
            HPos::Center => -0.5 * w,
            HPos::Right => -w,
        };
        let dy = match self.pos.1 {
            VPos::Top => 0.0,
            VPos::Center => -0.5 * h,
            VPos::Bottom => -h,
        };
        // The drawn text's top and bottom from the anchor, unturned.
        let half = 0.55 * self.size;
        let (t, b) = (dy + 0.5 * h - half, dy + 0.5 * h + half);
        if self.upward {
            // Turned a quarter left about the anchor: (dx, dy) → (dy, −dx).
            (ax + t, ay - dx - w, ax + b, ay - dx)
        } else {
            (ax + dx, ay + t, ax + dx + w, ay + b)
        }
    }

    /// Draws it on `root` in `font`.
    pub(crate) fn draw<DB: Backend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        font: &crate::plot::font::Font,
    ) -> DrawResult {
        let mut st = font
            .text(self.size, INK)
            .pos(Pos::new(self.pos.0, self.pos.1));
        if self.upward {
            st = st.transform(FontTransform::Rotate270);
        }
        let at = (self.at.0.round() as i32, self.at.1.round() as i32);
        root.draw_text(&self.text, &st, at).map_err(de)
    }
}

/// What a text of `size` px saying `text` measures: its layout box's width and height.
pub(crate) type Measure<'m> = &'m dyn Fn(&str, f64) -> (f64, f64);

/// The axes of the view, placed: ticks, tick labels, names, and where the colour bar goes.
pub(crate) struct Axes {
    /// The tick values: across, up, in depth.
    pub(crate) ticks: [Vec<f64>; 3],
    /// The tick marks (from, to).
    marks: Vec<[(f64, f64); 2]>,
    /// The tick labels drawn, with their values: across, up, in depth (a label that would overlap
    /// one placed before it is left out).
    pub(crate) labels: [Vec<(f64, Text)>; 3],
    /// The axes' names: across, up, in depth.
    pub(crate) names: Vec<Text>,
    /// The colour bar, beside the box's right vertical edge.
    pub(crate) bar: Bar,
}

/// The colour bar, placed: its strip (each row the colour of the height it stands for, the box's
/// floor at the bottom, its top at the top), its tick labels with their values, and its name, on
/// one or two lines reading upwards right of the labels.
pub(crate) struct Bar {
    /// The strip.
    pub(crate) strip: Rect,
    /// The tick labels, and the values they stand at.
    pub(crate) labels: Vec<(f64, Text)>,
    /// The name's lines.
    pub(crate) name: Vec<Text>,
}

impl Axes {
    /// Everything they and the box cover.
    pub(crate) fn extent(&self, view: &View) -> Rect {
        let mut r = union(view.extent(), self.bar.strip);
        for t in self
            .labels
            .iter()
            .flatten()
            .chain(&self.bar.labels)
            .map(|(_, t)| t)
            .chain(&self.names)
            .chain(&self.bar.name)
        {
            r = union(r, t.rect());
        }
        r
    }
}

/// The sizes of what the axes draw (layout pixels): tick labels and names.
#[derive(Clone, Copy)]
pub(crate) struct AxisSizes {
    /// Tick labels.
    pub(crate) tick: f64,
    /// Axis names.
    pub(crate) name: f64,
}

/// About `len / spacing` round values within `range` (its ends included where they are round), and
/// two at least where the range has two.
fn ticks_for(range: (f64, f64), len: f64, spacing: f64) -> Vec<f64> {
    let eps = 1e-9 * (range.1 - range.0).abs();
    let n = (len / spacing).round().clamp(2.0, 7.0) as usize;
    (n..=n + 4)
        .map(|n| levels(range.0 - eps, range.1 + eps, n))
        .find(|t| t.len() >= 2)
        .unwrap_or_else(|| levels(range.0 - eps, range.1 + eps, n))
}

/// How a label beyond a tick pointing `d` (screen, y down) is anchored.
fn anchor(d: (f64, f64)) -> (HPos, VPos) {
    let h = if d.0 < -0.5 {
        HPos::Right
    } else if d.0 > 0.5 {
        HPos::Left
    } else {
        HPos::Center
    };
    let v = if d.1 > 0.5 {
        VPos::Top
    } else if d.1 < -0.5 {
        VPos::Bottom
    } else {
        VPos::Center
    };
    (h, v)
}

/// Places the axes of `view`: the x axis along the front edge (least depth) on the floor, the depth
/// axis along the right front edge (greatest x) on the floor, the vertical axis on the left corner
/// (least x, least depth), named `names` (across, up, depth); and the colour bar of the vertical
/// range, named `bar`, right of them. Texts are measured by `measure`.
pub(crate) fn place(
    view: &View,
    names: [&str; 3],
    bar: &str,
    sz: AxisSizes,
    measure: Measure<'_>,
) -> Axes {
    let b = view.b;
    let (x, v, y) = (b.x, b.y, b.z);
    let len = |p: P3, q: P3| {
        let (a, c) = (view.at(p), view.at(q));
        (c.0 - a.0).hypot(c.1 - a.1)
    };
    let spacing = 4.5 * sz.tick;
    let ticks = [
        ticks_for(x, len((x.0, v.0, y.0), (x.1, v.0, y.0)), spacing),
        ticks_for(v, len((x.0, v.0, y.0), (x.0, v.1, y.0)), 1.8 * sz.tick),
        ticks_for(y, len((x.1, v.0, y.0), (x.1, v.0, y.1)), spacing),
    ];
    // Each axis: the point of a value on it, and the direction in the box its ticks point (outward).
    let point = |axis: usize, t: f64| match axis {
        0 => (t, v.0, y.0),
        1 => (x.0, t, y.0),
        _ => (x.1, v.0, t),
    };
    // (The vertical axis's ticks point left on the picture.)
    let outward = [(0.0, 0.0, -1.0), (0.0, 0.0, 0.0), (1.0, 0.0, 0.0)];
    let mut marks = Vec::new();
    let mut labels: [Vec<(f64, Text)>; 3] = Default::default();
    let mut placed: Vec<Rect> = Vec::new();
    // The vertical axis's labels first, then across, then depth: one overlapping a placed one is
    // left out (at the corners the axes share).
    for axis in [1, 0, 2] {
        for &t in &ticks[axis] {
            let p = view.at(point(axis, t));
            let d = if axis == 1 {
                (-1.0, 0.0)
            } else {
                view.direction(point(axis, t), outward[axis])
            };
            let end = (p.0 + TICK * d.0, p.1 + TICK * d.1);
            marks.push([p, end]);
            let text = style::tick(t);
            let label = Text {
                wh: measure(&text, sz.tick),
                text,
                at: (end.0 + TICK_GAP * d.0, end.1 + TICK_GAP * d.1),
                pos: anchor(d),
                size: sz.tick,
                upward: false,
            };
            let r = label.rect();
            if placed.iter().all(|&q| !overlap(q, r, 2.0)) {
                placed.push(r);
                labels[axis].push((t, label));
            }
        }
    }
    let mut names_out = Vec::new();
    let labels_rect = |axis: usize| labels[axis].iter().map(|(_, t)| t.rect()).reduce(union);
    // Across: centred under its tick labels, pushed down until clear of every label.
    let mid = view.at(point(0, 0.5 * (x.0 + x.1)));
    let d = view.direction(point(0, x.0), outward[0]);
    let cx = labels_rect(0).map_or(mid.0, |r| 0.5 * (r.0 + r.2));
    let mut name = Text {
        wh: measure(names[0], sz.name),
        text: names[0].to_string(),
        at: (cx, mid.1 + (TICK + TICK_GAP) * d.1),
        pos: (HPos::Center, VPos::Top),
        size: sz.name,
        upward: false,
    };
    push_clear(&mut name, &placed, (0.0, 1.0));
    placed.push(name.rect());
    names_out.push(name);
    // Up: reading upwards, left of its tick labels, centred on the axis.
    let (top, floor) = (view.at(point(1, v.1)), view.at(point(1, v.0)));
    let left = labels_rect(1).map_or(top.0 - TICK, |r| r.0);
    let name = Text {
        wh: measure(names[1], sz.name),
        text: names[1].to_string(),
        at: (left - 0.4 * sz.tick, 0.5 * (top.1 + floor.1)),
        pos: (HPos::Center, VPos::Bottom),
        size: sz.name,
        upward: true,
    };
    placed.push(name.rect());
    names_out.push(name);
    // The colour bar: beside the box's right vertical edge, as long (centred on it) as its name
    // needs, on two lines (the unit on the second) when one is longer than the edge.
    let (bt, bb) = (view.at((x.1, v.1, y.1)), view.at((x.1, v.0, y.1)));
    let e = view.extent();
    let lines = name_lines(bar, sz.name, bb.1 - bt.1, measure);
    let name_len = lines
        .iter()
        .map(|l| measure(l, sz.name).0)
        .fold(0.0, f64::max);
    let reach = 0.5 * (name_len + 8.0 - (bb.1 - bt.1)).max(0.0);
    let (top, bottom) = (bt.1 - reach, bb.1 + reach);
    let shift = (e.1 - top).max(0.0);
    let (top, bottom) = (top + shift, bottom + shift);
    // The rows the bar's labels reach.
    let (above, below) = (top - sz.tick, bottom + sz.tick);
    // Depth: from below its middle tick, beyond its tick labels, pushed down until clear (and below
    // the colour bar, if it reaches right of the box).
    let mid = view.at(point(2, 0.5 * (y.0 + y.1)));
    let d = view.direction(point(2, y.0), outward[2]);
    let mut name = Text {
        wh: measure(names[2], sz.name),
        text: names[2].to_string(),
        at: (
            mid.0 + (TICK + TICK_GAP) * d.0,
            mid.1 + (TICK + TICK_GAP) * d.1,
        ),
        pos: (HPos::Left, VPos::Top),
        size: sz.name,
        upward: false,
    };
    push_clear(&mut name, &placed, (0.0, 1.0));
    if name.rect().2 > e.2 {
        let r = name.rect();
        name.at.1 += (below + 2.0 - r.1).max(0.0);
        push_clear(&mut name, &placed, (0.0, 1.0));
    }
    placed.push(name.rect());
    names_out.push(name);
    // The colour bar: right of the box's right vertical edge and of anything beside it.
    let mut bx = bt.0;
    for r in &placed {
        if r.1 < below && r.3 > above {
            bx = bx.max(r.2);
        }
    }
    let strip = (
        bx + sz.tick,
        top,
        bx + sz.tick + (1.4 * sz.tick).round(),
        bottom,
    );
    let bar = place_bar(strip, &lines, v, sz, measure);
    Axes {
        ticks,
        marks,
        labels,
        names: names_out,
        bar,
    }
}

/// The colour bar's name `name` (`size` px) as the lines it is drawn on along a strip `len` px long:
/// one, or two where it is longer and has a unit in brackets or a space to break at.
fn name_lines(name: &str, size: f64, len: f64, measure: Measure<'_>) -> Vec<String> {
    if measure(name, size).0 <= len {
        return vec![name.to_string()];
    }
    let at = name.rfind(" (").or_else(|| {
        let mid = name.len() / 2;
        name.match_indices(' ')
            .map(|(i, _)| i)
            .min_by_key(|&i| i.abs_diff(mid))
    });
    match at {
        Some(i) => vec![name[..i].to_string(), name[i + 1..].to_string()],
        None => vec![name.to_string()],
    }
}

/// The colour bar of the vertical range `z` on `strip`: tick labels right of it, the name's `lines`
/// right of them, reading upwards, centred on it.
fn place_bar(
    strip: Rect,
    lines: &[String],
    z: (f64, f64),
    sz: AxisSizes,
    measure: Measure<'_>,
) -> Bar {
    let (_, top, x1, bottom) = strip;
    let values = ticks_for(z, bottom - top, 2.2 * sz.tick);
    let labels: Vec<(f64, Text)> = values
        .iter()
        .map(|&t| {
            let text = style::tick(t);
            let y = bottom - (t - z.0) / (z.1 - z.0) * (bottom - top);
            let label = Text {
                wh: measure(&text, sz.tick),
                text,
                at: (x1 + 8.0, y),
                pos: (HPos::Left, VPos::Center),
                size: sz.tick,
                upward: false,
            };
            (t, label)
        })
        .collect();
    let widest = labels.iter().map(|(_, t)| t.wh.0).fold(0.0, f64::max);
    let mid = 0.5 * (top + bottom);
    let mut x = x1 + 8.0 + widest + 10.0;
    let name = lines
        .iter()
        .map(|l| {
            let wh = measure(l, sz.name);
            let t = Text {
                wh,
                text: l.clone(),
                at: (x, mid),
                pos: (HPos::Center, VPos::Top),
                size: sz.name,
                upward: true,
            };
            x += 1.15 * sz.name;
            t
        })
        .collect();
    Bar {
        strip,
        labels,
        name,
    }
}

/// Moves `t` by steps of 2 px along `d` until it overlaps none of `placed`.
fn push_clear(t: &mut Text, placed: &[Rect], d: (f64, f64)) {
    for _ in 0..200 {
        let r = t.rect();
        if placed.iter().all(|&q| !overlap(q, r, 3.0)) {
            return;
        }
        t.at = (t.at.0 + 2.0 * d.0, t.at.1 + 2.0 * d.1);
    }
}

/// The view of `b` fitted into `area` (a rectangle of the picture) with its axes, as large as their
/// labels and the colour bar leave room for, the whole centred in `area`.
pub(crate) fn fit(b: Box3d, area: Rect, lay: &dyn Fn(&View) -> Axes) -> (View, Axes) {
    let mut view = View::new(b);
    let unit = view.extent();
    let (bw, bh) = ((unit.2 - unit.0).max(1e-9), (unit.3 - unit.1).max(1e-9));
    let (w, h) = (area.2 - area.0, area.3 - area.1);
    let centre = (0.5 * (area.0 + area.2), 0.5 * (area.1 + area.3));
    view.scale = 0.7 * (w / bw).min(h / bh);
    for _ in 0..4 {
        view.origin = centre;
        let e = view.extent();
        let all = lay(&view).extent(&view);
        let (ml, mr, mt, mb) = (e.0 - all.0, all.2 - e.2, e.1 - all.1, all.3 - e.3);
        view.scale = ((w - ml - mr) / bw).min((h - mt - mb) / bh).max(10.0);
    }
    view.origin = centre;
    let all = lay(&view).extent(&view);
    let c = (0.5 * (all.0 + all.2), 0.5 * (all.1 + all.3));
    view.origin = (centre.0 + centre.0 - c.0, centre.1 + centre.1 - c.1);
    let axes = lay(&view);
    (view, axes)
}

/// The colour of the box's walls.
const WALL: RGBColor = GRID_LIGHT;

/// Draws the box's three back walls (the floor, the far wall in depth, the wall of least x) with grid
/// lines at the tick values: behind everything the box holds.
pub(crate) fn draw_walls<DB: Backend>(
    root: &DrawingArea<DB, Shift>,
    view: &View,
    ticks: &[Vec<f64>; 3],
) -> DrawResult {
    let b = view.b;
    let (x, v, y) = (b.x, b.y, b.z);
    let walls = [
        [
            (x.0, v.0, y.0),
            (x.1, v.0, y.0),
            (x.1, v.0, y.1),
            (x.0, v.0, y.1),
        ],
        [
            (x.0, v.0, y.1),
            (x.1, v.0, y.1),
            (x.1, v.1, y.1),
            (x.0, v.1, y.1),
        ],
        [
            (x.0, v.0, y.0),
            (x.0, v.0, y.1),
            (x.0, v.1, y.1),
            (x.0, v.1, y.0),
        ],
    ];
    for w in &walls {
        let pts: Vec<(f64, f64)> = w.iter().map(|&p| view.at(p)).collect();
        root.draw(&Fine::polygon(pts, WALL)).map_err(de)?;
    }
    let line = |p: P3, q: P3| Fine::path(vec![view.at(p), view.at(q)], GRID_BOLD, 1.0);
    let [tx, tv, ty] = ticks;
    let mut lines = Vec::new();
    for &t in tx {
        lines.push(line((t, v.0, y.0), (t, v.0, y.1)));
        lines.push(line((t, v.0, y.1), (t, v.1, y.1)));
    }
    for &t in ty {
        lines.push(line((x.0, v.0, t), (x.1, v.0, t)));
        lines.push(line((x.0, v.0, t), (x.0, v.1, t)));
    }
    for &t in tv {
        lines.push(line((x.0, t, y.1), (x.1, t, y.1)));
        lines.push(line((x.0, t, y.0), (x.0, t, y.1)));
    }
    for w in &walls {
        let mut ring: Vec<(f64, f64)> = w.iter().map(|&p| view.at(p)).collect();
        ring.push(ring[0]);
        lines.push(Fine::path(ring, GRID_BOLD, 1.0));
    }
    for l in &lines {
        root.draw(l).map_err(de)?;
    }
    Ok(())
}

/// Draws the three axes' lines, tick marks, tick labels and names.
pub(crate) fn draw_axes<DB: Backend>(
    root: &DrawingArea<DB, Shift>,
    font: &crate::plot::font::Font,
    view: &View,
    axes: &Axes,
) -> DrawResult {
    let b = view.b;
    let (x, v, y) = (b.x, b.y, b.z);
    for [p, q] in [
        [(x.0, v.0, y.0), (x.1, v.0, y.0)],
        [(x.0, v.0, y.0), (x.0, v.1, y.0)],
        [(x.1, v.0, y.0), (x.1, v.0, y.1)],
    ] {
        root.draw(&Fine::path(vec![view.at(p), view.at(q)], INK, 1.0))
            .map_err(de)?;
    }
    for m in &axes.marks {
        root.draw(&Fine::path(m.to_vec(), INK, 1.0)).map_err(de)?;
    }
    for t in axes
        .labels
        .iter()
        .flatten()
        .map(|(_, t)| t)
        .chain(&axes.names)
    {
        t.draw(root, font)?;
    }
    Ok(())
}
