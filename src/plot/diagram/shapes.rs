//! The shapes of the bike diagram, in pixels: a filled ring (a wheel's rim), a dotted line (the steer
//! axis), a dimension line, a coordinate frame's arrows, and the boxes of what is placed, for keeping
//! labels apart.

use super::super::style;
use super::super::{DrawResult, de};
use crate::plot::Backend;
use crate::plot::canvas::Fine;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::f64::consts::PI;

/// Wheels.
pub(super) const WHEEL: RGBColor = RGBColor(45, 45, 45);

/// A text box already placed (pixels), for avoiding overlaps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Boxed {
    pub(super) x0: i32,
    pub(super) y0: i32,
    pub(super) x1: i32,
    pub(super) y1: i32,
}

impl Boxed {
    /// The square of half-side `r` around `p`.
    pub(super) fn around(p: (i32, i32), r: i32) -> Boxed {
        Boxed {
            x0: p.0 - r,
            y0: p.1 - r,
            x1: p.0 + r,
            y1: p.1 + r,
        }
    }

    /// Whether the two boxes overlap.
    pub(super) fn overlaps(&self, o: &Boxed) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
}

/// A filled ring (annulus) centred on `c` (layout pixels) between radii `ri` and `ro`, as one
/// polygon in unrounded coordinates: the outer circle, then the inner one backwards, joined by a
/// cut of no width; its outer edge outlined.
pub(super) fn ring<DB: Backend>(
    root: &DrawingArea<DB, Shift>,
    c: (f64, f64),
    ro: f64,
    ri: f64,
    color: RGBColor,
) -> DrawResult {
    let n = ((ro * 0.8) as usize).clamp(96, 360);
    let pt = |r: f64, k: usize| {
        let a = 2.0 * PI * k as f64 / n as f64;
        (c.0 + r * a.cos(), c.1 - r * a.sin())
    };
    let mut pts: Vec<(f64, f64)> = (0..=n).map(|k| pt(ro, k)).collect();
    if ri > 0.5 {
        pts.extend((0..=n).rev().map(|k| pt(ri, k)));
    }
    root.draw(&Fine::polygon(pts, color)).map_err(de)?;
    root.draw(&Fine::circle(c, ro, WHEEL, false, 1.0))
        .map_err(de)
}

/// A dotted line from `a` to `b` (layout pixels), dots `gap` apart.
pub(super) fn dotted<DB: Backend>(
    root: &DrawingArea<DB, Shift>,
    a: (f64, f64),
    b: (f64, f64),
    gap: f64,
    c: RGBColor,
) -> DrawResult {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len = dx.hypot(dy);
    let n = (len / gap).floor() as i32;
    for k in 0..=n {
        let t = f64::from(k) * gap / len.max(1e-9);
        let p = (a.0 + t * dx, a.1 + t * dy);
        root.draw(&Fine::circle(p, 2.0, c, true, 1.0)).map_err(de)?;
    }
    Ok(())
}

/// A horizontal dimension line at pixel row `y` between the columns `x` (either order), with arrow
/// heads and thin extension lines up to the ground row `ground`.
pub(super) fn dimension<DB: Backend>(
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

/// A coordinate frame: two arrows of `len` pixels from `o` along the unit vectors (y up); returns
/// their tips (the names are placed with the other labels).
pub(super) fn coordinate_frame<DB: Backend>(
    root: &DrawingArea<DB, Shift>,
    o: (i32, i32),
    axes: [((f64, f64), &str); 2],
    len: i32,
    c: RGBColor,
) -> Result<[(i32, i32); 2], crate::plot::DrawError> {
    let mut tips = [o; 2];
    for (((ux, uy), _), out) in axes.into_iter().zip(tips.iter_mut()) {
        let tip = (
            o.0 + (ux * f64::from(len)).round() as i32,
            o.1 - (uy * f64::from(len)).round() as i32,
        );
        root.draw(&PathElement::new(vec![o, tip], style::line(c, 2)))
            .map_err(de)?;
        // Arrow head: the two barbs, either side of the shaft.
        let (bx, by) = (-ux, uy);
        let (nx, ny) = (-by, bx);
        let k = 9.0;
        let barb = |side: f64| {
            (
                tip.0 + (k * bx + side * 0.45 * k * nx).round() as i32,
                tip.1 + (k * by + side * 0.45 * k * ny).round() as i32,
            )
        };
        let head = vec![tip, barb(1.0), barb(-1.0)];
        root.draw(&Polygon::new(head, c.filled())).map_err(de)?;
        *out = tip;
    }
    Ok(tips)
}

/// An angle in degrees, two decimals at most ("72.5°").
pub(super) fn deg(a: f64) -> String {
    let t = format!("{:.2}", a.to_degrees());
    format!("{}°", t.trim_end_matches('0').trim_end_matches('.'))
}
