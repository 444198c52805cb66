//! Dashed polylines with an even pattern along many short segments (the eigenvalue lines themselves
//! are drawn by `eig::lines`).

use super::{DrawResult, de};
use crate::plot::Backend;
use plotters::prelude::*;

/// Draws the polyline through `pts` (absolute pixels) on `root` as dashes of `on` pixels separated by
/// `off` pixels, measured along the line, so the pattern stays even over many short segments
/// (plotters' dashed series restarts it on each one). Each dash is a straight stroke from its start
/// to its end, which follows a smooth curve closely at these lengths and has no rounding kinks.
pub fn dashed<DB: Backend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    pts: &[(i32, i32)],
    on: f64,
    off: f64,
    style: ShapeStyle,
) -> DrawResult {
    let p = |q: (i32, i32)| (f64::from(q.0), f64::from(q.1));
    let round = |q: (f64, f64)| (q.0.round() as i32, q.1.round() as i32);
    let mut start: Option<(f64, f64)> = pts.first().map(|&q| p(q));
    let mut left = on;
    let mut last = start;
    for seg in pts.windows(2) {
        let (a, b) = (p(seg[0]), p(seg[1]));
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let mut t0 = 0.0;
        while len > 0.0 && (1.0 - t0) * len >= left {
            let t1 = t0 + left / len;
            let q = (a.0 + (b.0 - a.0) * t1, a.1 + (b.1 - a.1) * t1);
            match start.take() {
                Some(s) => {
                    let line = PathElement::new(vec![round(s), round(q)], style);
                    root.draw(&line).map_err(de)?;
                    left = off;
                }
                None => {
                    start = Some(q);
                    left = on;
                }
            }
            t0 = t1;
        }
        left -= (1.0 - t0) * len;
        last = Some(b);
    }
    if let (Some(s), Some(e)) = (start, last)
        && s != e
    {
        root.draw(&PathElement::new(vec![round(s), round(e)], style))
            .map_err(de)?;
    }
    Ok(())
}
