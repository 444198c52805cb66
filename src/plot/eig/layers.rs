//! The layers the eigenvalue charts share: the stable speeds shaded, the grid, the zero line, the
//! critical-speed lines, the eigenvalue markers and the double-root diamonds.

use super::super::frame::{Chart2d, Frame, Mesh, Sizes};
use super::super::legend;
use super::super::marks::{self, Mark};
use super::super::style::{self, CAPSIZE, DOUBLE, GRID_BOLD, GRID_LIGHT, STABLE, WEAVE, ZERO};
use super::super::{DrawResult, de};
use super::clip::inside;
use super::data::{Data, Pt};
use crate::stability::DoubleRoot;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The grid and labels of an eigenvalue chart.
pub(super) fn mesh<'t>(x_desc: &'t str, y_desc: &'t str) -> Mesh<'t> {
    Mesh {
        x_desc,
        y_desc,
        labels: (12, 12),
        grid: Some((GRID_LIGHT.into(), GRID_BOLD.into())),
    }
}

/// The background of a chart against speed (ranges `x`, `y`): the stable speeds shaded, the grid
/// and axes (`y_desc` on y), the zero line and the critical-speed lines.
pub(super) fn draw_speed_view<DB: DrawingBackend>(
    frame: &Frame<'_, DB>,
    chart: &mut Chart2d<'_, DB>,
    data: &Data,
    (x, y): ((f64, f64), (f64, f64)),
    y_desc: &str,
) -> DrawResult {
    draw_stable(chart, data, x, y)?;
    frame.draw_mesh(chart, &mesh("speed v (m/s)", y_desc))?;
    draw_hzero(chart, x, y)?;
    draw_speed_lines(chart, data, y, frame.sz)
}

/// The markers of the eigenvalues for which `keep` holds, at `at(p)`, and the diamonds of the double
/// roots at `double_at(d)`, those inside the ranges `x`, `y` of the chart; markers of radius `r`.
#[allow(clippy::too_many_arguments)]
pub(super) fn draw_eigenvalues<'c, DB: DrawingBackend + 'c>(
    root: &DrawingArea<DB, Shift>,
    chart: &mut Chart2d<'c, DB>,
    data: &Data,
    keep: impl Fn(&Pt) -> bool,
    at: impl Fn(&Pt) -> (f64, f64),
    double_at: impl Fn(&DoubleRoot) -> (f64, f64),
    (x, y): ((f64, f64), (f64, f64)),
    r: i32,
) -> DrawResult {
    let shown = |p: &Pt| {
        let (a, b) = at(p);
        (inside(a, x) && inside(b, y)).then_some((a, b))
    };
    marks::draw(chart, &marks_of(&data.pts, keep, shown), r)?;
    draw_double_markers(root, chart, data.doubles.iter().map(double_at), x, y, r + 4)
}

/// Shading of the stable speeds, clipped to the chart.
pub(super) fn draw_stable<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    data: &Data,
    x: (f64, f64),
    y: (f64, f64),
) -> DrawResult {
    let rects = data.stable.iter().filter_map(|i| {
        let (a, b) = (i.from.max(x.0), i.to.min(x.1));
        (a < b).then(|| Rectangle::new([(a, y.0), (b, y.1)], STABLE.filled()))
    });
    chart.draw_series(rects).map_err(de)?;
    Ok(())
}

/// Horizontal line y = 0 (when in range).
pub(super) fn draw_hzero<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    x: (f64, f64),
    y: (f64, f64),
) -> DrawResult {
    if y.0 < 0.0 && y.1 > 0.0 {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x.0, 0.0), (x.1, 0.0)],
                style::line(ZERO, 1),
            )))
            .map_err(de)?;
    }
    Ok(())
}

/// The weave, capsize and double-root speeds as vertical lines over the chart's height.
fn draw_speed_lines<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    data: &Data,
    y: (f64, f64),
    sz: Sizes,
) -> DrawResult {
    let w = (sz.marker - 1).max(2) as u32;
    for d in &data.doubles {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(d.speed, y.0), (d.speed, y.1)],
                7,
                6,
                style::line(DOUBLE, w),
            ))
            .map_err(de)?;
    }
    for (v, c) in [
        (data.critical.weave, WEAVE),
        (data.critical.capsize, CAPSIZE),
    ] {
        if let Some(v) = v {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(v, y.0), (v, y.1)],
                    style::line(c, w),
                )))
                .map_err(de)?;
        }
    }
    Ok(())
}

/// The markers of the points `pts` (those for which `keep` holds) at `at(p)`, where inside the chart.
pub(super) fn marks_of<C>(
    pts: &[Pt],
    keep: impl Fn(&Pt) -> bool,
    at: impl Fn(&Pt) -> Option<C>,
) -> Vec<Mark<C>> {
    pts.iter()
        .filter(|p| keep(p))
        .filter_map(|p| {
            let sign = if p.real {
                0
            } else if p.z.im > 0.0 {
                1
            } else {
                -1
            };
            at(p).map(|c| Mark {
                at: c,
                mode: p.mode,
                real: p.real,
                sign,
                k: p.k,
            })
        })
        .collect()
}

/// Diamonds at the double roots (v, s) shown in the chart.
fn draw_double_markers<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &Chart2d<'_, DB>,
    pts: impl Iterator<Item = (f64, f64)>,
    x: (f64, f64),
    y: (f64, f64),
    r: i32,
) -> DrawResult {
    for (px, py) in pts {
        if inside(px, x) && inside(py, y) {
            let (bx, by) = chart.backend_coord(&(px, py));
            let (ox, oy) = root.get_base_pixel();
            legend::diamond(root, (bx - ox, by - oy), r, DOUBLE)?;
        }
    }
    Ok(())
}
