//! How eigenvalue markers are laid out, for any chart (2-D or 3-D): real eigenvalues are filled dots
//! at every speed (dense, they read as a solid dark curve); each branch of a complex pair is a light
//! line through its points with hollow rings spaced along it, so rings never merge into a band.

use super::style;
use super::{DrawResult, de};
use crate::eigen::Mode;
use plotters::coord::CoordTranslate;
use plotters::prelude::*;

/// One eigenvalue marker at chart coordinate `at`.
#[derive(Debug, Clone, Copy)]
pub struct Mark<C> {
    /// Where, in chart coordinates.
    pub at: C,
    /// Its branch.
    pub mode: Mode,
    /// Im λ is exactly zero.
    pub real: bool,
    /// Sign of Im λ (0 when real): the two members of a pair are separate curves where both are drawn.
    pub sign: i8,
    /// Index of its speed in the speed list.
    pub k: usize,
}

/// Draws `marks` (already restricted to the chart's range) on `chart`: lines, then rings, then dots.
pub fn draw<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    marks: &[Mark<CT::From>],
    r: i32,
) -> DrawResult
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
    CT::From: Clone + 'static,
{
    let to_px = |c: &CT::From| chart.as_coord_spec().translate(c);
    let mut lines: Vec<(RGBColor, Vec<CT::From>)> = Vec::new();
    let mut rings: Vec<usize> = Vec::new();
    let min_d2 = f64::from(4 * r + 4).powi(2);
    for mode in Mode::ALL {
        for sign in [1i8, -1] {
            let mut run: Vec<usize> = Vec::new();
            let series = marks
                .iter()
                .enumerate()
                .filter(|(_, m)| m.mode == mode && m.sign == sign && !m.real);
            let mut runs: Vec<Vec<usize>> = Vec::new();
            for (i, m) in series {
                if run.last().is_some_and(|&last| m.k != marks[last].k + 1) {
                    runs.push(std::mem::take(&mut run));
                }
                run.push(i);
            }
            if !run.is_empty() {
                runs.push(run);
            }
            for run in runs {
                let mut last_px: Option<(i32, i32)> = None;
                for &i in &run {
                    let p = to_px(&marks[i].at);
                    let far = last_px.is_none_or(|q| {
                        let (dx, dy) = (f64::from(p.0 - q.0), f64::from(p.1 - q.1));
                        dx * dx + dy * dy >= min_d2
                    });
                    if far {
                        rings.push(i);
                        last_px = Some(p);
                    }
                }
                if run.len() > 1 {
                    let c = style::lighten(style::mode_color(mode), 0.45);
                    lines.push((c, run.iter().map(|&i| marks[i].at.clone()).collect()));
                }
            }
        }
    }
    let w = (r - 1).max(2) as u32;
    for (c, pts) in lines {
        chart
            .draw_series(std::iter::once(PathElement::new(pts, style::line(c, w))))
            .map_err(de)?;
    }
    let ring = |i: &usize| {
        let m = &marks[*i];
        Circle::new(
            m.at.clone(),
            r + 1,
            style::marker(style::mode_color(m.mode), false),
        )
    };
    chart.draw_series(rings.iter().map(ring)).map_err(de)?;
    let dots = marks.iter().filter(|m| m.real).map(|m| {
        Circle::new(
            m.at.clone(),
            r,
            style::marker(style::mode_color(m.mode), true),
        )
    });
    chart.draw_series(dots).map_err(de)?;
    Ok(())
}

/// Draws the polyline through `pts` (absolute pixels) on `root` as dashes of `on` pixels separated by
/// `off` pixels, measured along the line, so the pattern stays even over many short segments
/// (plotters' dashed series restarts it on each one). Each dash is a straight stroke from its start
/// to its end, which follows a smooth curve closely at these lengths and has no rounding kinks.
pub fn dashed<DB: DrawingBackend>(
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
