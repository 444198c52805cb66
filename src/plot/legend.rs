//! Legends drawn outside the plot areas, so they never cover data: entries flow left to right and
//! wrap within a given width (a narrow width gives a column).

use super::font::Font;
use super::style::{self, INK};
use super::{DrawResult, de};
use crate::plot::Backend;
use crate::plot::DrawError;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The symbol of a legend entry.
#[derive(Debug, Clone, Copy)]
pub enum Symbol {
    /// A filled marker (a real eigenvalue).
    Dot(RGBColor),
    /// A hollow marker (a member of a complex pair).
    Ring(RGBColor),
    /// A dashed line (|Im λ|, double roots).
    Dashed(RGBColor),
    /// A solid vertical line (a critical speed).
    Vertical(RGBColor),
    /// A dashed vertical line with a diamond (a double root).
    DoubleRoot(RGBColor),
    /// A filled box (a shaded region).
    Swatch(RGBColor),
    /// A hatched box (cells without a value).
    Hatched(RGBColor),
    /// A solid horizontal line of the given width in pixels at 17 px text (a contour, an outline),
    /// over a white halo.
    Line(RGBColor, u32),
    /// A dashed horizontal line (a dashed contour), over a white halo.
    DashedLine(RGBColor),
    /// A dotted line (the steer axis).
    Dotted(RGBColor),
    /// A small dumbbell: two disks on an arm (a body of the bike diagram).
    Dumbbell(RGBColor),
    /// The quartered disk that marks a centre of mass.
    CentreOfMass,
    /// A wheel: a ring with a hub cross.
    Wheel(RGBColor),
    /// A diagonal cross (an open-loop pole).
    Cross(RGBColor),
}

/// One legend entry.
#[derive(Debug, Clone)]
pub struct Entry {
    /// Its symbol.
    pub symbol: Symbol,
    /// Its text.
    pub text: String,
}

impl Entry {
    /// An entry.
    pub fn new(symbol: Symbol, text: impl Into<String>) -> Self {
        Entry {
            symbol,
            text: text.into(),
        }
    }
}

/// Symbol width, gap after the symbol and gap between entries at 17 px text; they scale with it.
const SYMBOL_W: f64 = 40.0;
const SYMBOL_GAP: f64 = 10.0;
const ENTRY_GAP: f64 = 30.0;

/// `x` pixels at 17 px text, scaled to `px` text.
fn at(x: f64, px: f64) -> i32 {
    (x * px / 17.0).round() as i32
}

/// The top-left corners of the entries laid out from (0, 0) within `max_w` pixels, and the total
/// height, for text of `px` pixels.
fn layout<DB: Backend>(
    area: &DrawingArea<DB, Shift>,
    font: &Font,
    entries: &[Entry],
    px: f64,
    max_w: i32,
) -> Result<(Vec<(i32, i32)>, i32), DrawError> {
    let row_h = (px * 1.65).round() as i32;
    let text = font.text(px, INK);
    let (mut x, mut y) = (0, 0);
    let mut out = Vec::with_capacity(entries.len());
    for e in entries {
        let (tw, _) = area.estimate_text_size(&e.text, &text).map_err(de)?;
        let w = at(SYMBOL_W + SYMBOL_GAP, px) + tw as i32;
        if x > 0 && x + w > max_w {
            x = 0;
            y += row_h;
        }
        out.push((x, y));
        x += w + at(ENTRY_GAP, px);
    }
    let h = if entries.is_empty() { 0 } else { y + row_h };
    Ok((out, h))
}

/// The height (px) the legend takes within `max_w` pixels.
pub fn height<DB: Backend>(
    area: &DrawingArea<DB, Shift>,
    font: &Font,
    entries: &[Entry],
    px: f64,
    max_w: i32,
) -> Result<i32, DrawError> {
    Ok(layout(area, font, entries, px, max_w)?.1)
}

/// Draws the legend on `area` (pixel coordinates of the area) from `origin`, within `max_w` pixels
/// (0: one entry per row).
pub fn draw<DB: Backend>(
    area: &DrawingArea<DB, Shift>,
    font: &Font,
    entries: &[Entry],
    px: f64,
    origin: (i32, i32),
    max_w: i32,
) -> DrawResult {
    let (pos, _) = layout(area, font, entries, px, max_w)?;
    let row_h = (px * 1.65).round() as i32;
    let text = font
        .text(px, INK)
        .pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Left,
            plotters::style::text_anchor::VPos::Center,
        ));
    for (e, (x, y)) in entries.iter().zip(pos) {
        let (x, y) = (origin.0 + x, origin.1 + y);
        let cy = y + row_h / 2;
        draw_symbol(area, e.symbol, (x, cy), px)?;
        area.draw_text(&e.text, &text, (x + at(SYMBOL_W + SYMBOL_GAP, px), cy))
            .map_err(de)?;
    }
    Ok(())
}

/// A diagonal cross of half-size `r` pixels centred on `c` (absolute pixels).
pub(crate) fn cross<DB: Backend>(
    area: &DrawingArea<DB, Shift>,
    (x, y): (i32, i32),
    r: i32,
    style: ShapeStyle,
) -> DrawResult {
    for (dx, dy) in [(r, r), (r, -r)] {
        area.draw(&PathElement::new(
            vec![(x - dx, y - dy), (x + dx, y + dy)],
            style,
        ))
        .map_err(de)?;
    }
    Ok(())
}

/// Draws the symbol `s` of an entry whose symbol column starts at `x`, centred on the row `cy`, for
/// text of `px` pixels.
fn draw_symbol<DB: Backend>(
    area: &DrawingArea<DB, Shift>,
    s: Symbol,
    (x, cy): (i32, i32),
    px: f64,
) -> DrawResult {
    let k = Slot { x, cy, px };
    let (mid, r, w1) = (k.mid(), k.r(), k.w1());
    match s {
        Symbol::Dot(c) => area
            .draw(&Circle::new((mid, cy), r, style::marker(c, true)))
            .map_err(de),
        Symbol::Ring(c) => ring(
            area,
            (x + k.u(2.0), x + k.sw() - k.u(2.0)),
            mid,
            cy,
            r,
            c,
            w1,
        ),
        Symbol::Dashed(c) => k.dashes(area, 8.0, style::line(c, w1)),
        Symbol::Cross(c) => cross(area, (mid, cy), r + 2, style::line(c, w1 + 1)),
        Symbol::Vertical(c) => area
            .draw(&PathElement::new(
                vec![(mid, cy - k.half()), (mid, cy + k.half())],
                style::line(c, w1 + 1),
            ))
            .map_err(de),
        Symbol::DoubleRoot(c) => k.double_root(area, c),
        Symbol::Swatch(c) => {
            let corners = k.box_corners();
            area.draw(&Rectangle::new(corners, c.filled()))
                .map_err(de)?;
            let edge = RGBColor(c.0 / 2 + 60, c.1 / 2 + 60, c.2 / 2 + 60);
            area.draw(&Rectangle::new(corners, style::line(edge, 1)))
                .map_err(de)
        }
        Symbol::Hatched(c) => {
            let [(x0, y0), (x1, y1)] = k.box_corners();
            area.draw(&Rectangle::new([(x0, y0), (x1, y1)], WHITE.filled()))
                .map_err(de)?;
            hatch(area, (x0, y0), (x1, y1), k.u(6.0).max(4), c)?;
            area.draw(&Rectangle::new([(x0, y0), (x1, y1)], style::line(c, 1)))
                .map_err(de)
        }
        Symbol::Line(c, width) => {
            let wpx = (f64::from(width) * px / 17.0).round().max(1.0) as u32;
            let pts = vec![(x + k.u(2.0), cy), (x + k.sw() - k.u(2.0), cy)];
            area.draw(&PathElement::new(pts.clone(), style::line(WHITE, wpx + 4)))
                .map_err(de)?;
            area.draw(&PathElement::new(pts, style::line(c, wpx)))
                .map_err(de)
        }
        Symbol::DashedLine(c) => {
            area.draw(&PathElement::new(
                vec![(x + k.u(2.0), cy), (x + k.sw() - k.u(2.0), cy)],
                style::line(WHITE, w1 + 4),
            ))
            .map_err(de)?;
            k.dashes(area, 9.0, style::line(c, w1))
        }
        Symbol::Dotted(c) => {
            let mut x0 = x + k.u(2.0);
            while x0 < x + k.sw() - k.u(2.0) {
                area.draw(&Circle::new((x0, cy), 1, c.filled()))
                    .map_err(de)?;
                x0 += k.u(5.0).max(3);
            }
            Ok(())
        }
        Symbol::Dumbbell(c) => k.dumbbell(area, c),
        Symbol::CentreOfMass => centre_of_mass(area, (mid, cy), k.u(8.0).max(5)),
        Symbol::Wheel(c) => k.wheel(area, c),
    }
}

/// Where a symbol goes: its column from `x`, centred on the row `cy`, for text of `px` pixels (the
/// symbols are laid out for 17 px text and scale with it).
struct Slot {
    x: i32,
    cy: i32,
    px: f64,
}

impl Slot {
    /// `v` pixels at 17 px text, scaled.
    fn u(&self, v: f64) -> i32 {
        at(v, self.px)
    }

    /// The symbol's width.
    fn sw(&self) -> i32 {
        self.u(SYMBOL_W)
    }

    /// The symbol's middle column.
    fn mid(&self) -> i32 {
        self.x + self.sw() / 2
    }

    /// Half the symbol's height.
    fn half(&self) -> i32 {
        self.u(10.0)
    }

    /// A marker's radius.
    fn r(&self) -> i32 {
        self.u(5.0).max(3)
    }

    /// A thin line's width.
    fn w1(&self) -> u32 {
        self.u(2.0).max(1) as u32
    }

    /// The corners of a box symbol.
    fn box_corners(&self) -> [(i32, i32); 2] {
        let (x, cy, half) = (self.x, self.cy, self.half());
        [
            (x + self.u(4.0), cy - half + self.u(2.0)),
            (x + self.sw() - self.u(4.0), cy + half - self.u(2.0)),
        ]
    }

    /// Three horizontal dashes `dash` pixels long (at 17 px text).
    fn dashes<DB: Backend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        dash: f64,
        st: ShapeStyle,
    ) -> DrawResult {
        for k in 0..3 {
            let x0 = self.x + self.u(2.0 + 13.0 * f64::from(k));
            area.draw(&PathElement::new(
                vec![(x0, self.cy), (x0 + self.u(dash), self.cy)],
                st,
            ))
            .map_err(de)?;
        }
        Ok(())
    }

    /// A dashed vertical line with a diamond (a double root).
    fn double_root<DB: Backend>(&self, area: &DrawingArea<DB, Shift>, c: RGBColor) -> DrawResult {
        let (mid, cy, half) = (self.mid(), self.cy, self.half());
        let mut y0 = cy - half;
        while y0 < cy + half {
            let y1 = (y0 + self.u(5.0)).min(cy + half);
            area.draw(&PathElement::new(
                vec![(mid, y0), (mid, y1)],
                style::line(c, self.w1()),
            ))
            .map_err(de)?;
            y0 += self.u(9.0);
        }
        diamond(area, (mid, cy), self.r() + 1, c)
    }

    /// Two disks on an arm, and one at the middle (a body of the bike diagram).
    fn dumbbell<DB: Backend>(&self, area: &DrawingArea<DB, Shift>, c: RGBColor) -> DrawResult {
        let (cy, r) = (self.cy, self.r());
        let (a, b) = (self.x + self.u(6.0), self.x + self.sw() - self.u(6.0));
        area.draw(&PathElement::new(
            vec![(a, cy), (b, cy)],
            style::line(style::darken(c, 0.25), self.w1()),
        ))
        .map_err(de)?;
        for p in [a, self.mid(), b] {
            area.draw(&Circle::new((p, cy), r, c.mix(0.55).filled()))
                .map_err(de)?;
            area.draw(&Circle::new(
                (p, cy),
                r,
                style::line(style::darken(c, 0.25), 1),
            ))
            .map_err(de)?;
        }
        Ok(())
    }

    /// A ring with a hub cross (a wheel).
    fn wheel<DB: Backend>(&self, area: &DrawingArea<DB, Shift>, c: RGBColor) -> DrawResult {
        let (mid, cy) = (self.mid(), self.cy);
        let rr = self.u(9.0).max(5);
        area.draw(&Circle::new((mid, cy), rr, style::line(c, self.w1() + 1)))
            .map_err(de)?;
        let k = self.u(4.0).max(2);
        area.draw(&PathElement::new(
            vec![(mid - k, cy), (mid + k, cy)],
            style::line(c, 1),
        ))
        .map_err(de)?;
        area.draw(&PathElement::new(
            vec![(mid, cy - k), (mid, cy + k)],
            style::line(c, 1),
        ))
        .map_err(de)
    }
}

/// Diagonal hatching of the box from `(x0, y0)` to `(x1, y1)` (pixels), lines `step` pixels apart.
pub fn hatch<DB: Backend>(
    area: &DrawingArea<DB, Shift>,
    (x0, y0): (i32, i32),
    (x1, y1): (i32, i32),
    step: i32,
    c: RGBColor,
) -> DrawResult {
    let (w, h) = (x1 - x0, y1 - y0);
    if w <= 0 || h <= 0 {
        return Ok(());
    }
    // Lines x - x0 + (y - y0) = k, for k from step to w + h.
    let mut k = step;
    while k < w + h {
        let a = (x0 + k.min(w), y0 + (k - w).max(0));
        let b = (x0 + (k - h).max(0), y0 + k.min(h));
        area.draw(&PathElement::new(vec![a, b], style::line(c, 1)))
            .map_err(de)?;
        k += step;
    }
    Ok(())
}

/// The centre-of-mass symbol: a disk of radius `r` pixels centred on `(x, y)`, in quarters alternately
/// black and white, with a black rim.
pub fn centre_of_mass<DB: Backend>(
    area: &DrawingArea<DB, Shift>,
    (x, y): (i32, i32),
    r: i32,
) -> DrawResult {
    area.draw(&Circle::new((x, y), r, WHITE.filled()))
        .map_err(de)?;
    // Two black quarters (upper right and lower left) as fans of the arc.
    for q in [0.0f64, std::f64::consts::PI] {
        let mut pts = vec![(x, y)];
        for k in 0..=12 {
            let a = q + std::f64::consts::FRAC_PI_2 * f64::from(k) / 12.0;
            pts.push((
                x + (f64::from(r) * a.cos()).round() as i32,
                y - (f64::from(r) * a.sin()).round() as i32,
            ));
        }
        area.draw(&Polygon::new(pts, BLACK.filled())).map_err(de)?;
    }
    area.draw(&Circle::new((x, y), r, style::line(BLACK, 2)))
        .map_err(de)
}

/// A complex-pair symbol: a light line from `x.0` to `x.1` with a ring at `mid`.
fn ring<DB: Backend>(
    area: &DrawingArea<DB, Shift>,
    x: (i32, i32),
    mid: i32,
    cy: i32,
    r: i32,
    c: RGBColor,
    w: u32,
) -> DrawResult {
    area.draw(&PathElement::new(
        vec![(x.0, cy), (x.1, cy)],
        style::line(style::lighten(c, 0.45), w),
    ))
    .map_err(de)?;
    area.draw(&Circle::new((mid, cy), r, style::marker(c, false)))
        .map_err(de)
}

/// A filled diamond of half-diagonal `r` pixels centred on `(x, y)` (a double root).
pub fn diamond<DB: Backend>(
    area: &DrawingArea<DB, Shift>,
    (x, y): (i32, i32),
    r: i32,
    c: RGBColor,
) -> DrawResult {
    let pts = vec![(x, y - r), (x + r, y), (x, y + r), (x - r, y)];
    area.draw(&Polygon::new(pts.clone(), c.filled()))
        .map_err(de)?;
    let mut closed = pts;
    closed.push((x, y - r));
    area.draw(&PathElement::new(closed, style::line(WHITE, 1)))
        .map_err(de)
}
