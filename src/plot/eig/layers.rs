//! The layers the eigenvalue charts share: the stable speeds shaded, the grid, the zero line, the
//! critical-speed lines, the eigenvalue markers and the double-root diamonds.

use super::super::canvas::{Fine, Map2d};
use super::super::frame::{Chart2d, Frame, Mesh, Sizes};
use super::super::marks::{self, Pen};
use super::super::style::{
    self, CAPSIZE, DOUBLE, GRID_BOLD, GRID_LIGHT, STABLE, WEAVE, ZERO_UNDER,
};
use super::super::{DrawResult, de};
use super::clip::inside;
use super::data::{Data, Pt};
use super::lines::{Branch, Dash, branches, draw_branches, join_double_roots};
use crate::plot::Backend;
use crate::plot::DrawError;
use crate::stability::DoubleRoot;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The grid and labels of an eigenvalue chart.
pub(in crate::plot) fn mesh<'t>(x_desc: &'t str, y_desc: &'t str) -> Mesh<'t> {
    Mesh {
        x_desc,
        y_desc,
        labels: (12, 12),
        grid: Some((GRID_LIGHT.into(), GRID_BOLD.into())),
    }
}

/// The background of a chart against speed (ranges `x`, `y`): the stable speeds shaded, the grid
/// and axes (`y_desc` on y), the zero line and the critical-speed lines.
pub(in crate::plot) fn draw_speed_view<DB: Backend>(
    frame: &Frame<'_, DB>,
    chart: &mut Chart2d<'_, DB>,
    data: &Data,
    (x, y): ((f64, f64), (f64, f64)),
    y_desc: &str,
) -> DrawResult {
    draw_stable(chart, data, x, y)?;
    frame.draw_mesh(chart, &mesh("speed v (m/s)", y_desc))?;
    draw_hzero(chart, x, y)?;
    draw_speed_lines(frame.root, chart, data, y, frame.sz, Dash::Solid)
}

/// How the eigenvalue lines of a chart look: their width (px), a bike's line style, markers at every
/// sample, the markers' radius (px).
#[derive(Clone, Copy)]
pub(in crate::plot) struct Look {
    pub(in crate::plot) width: f64,
    pub(in crate::plot) dash: Dash,
    pub(in crate::plot) markers: bool,
    pub(in crate::plot) r: f64,
}

/// The lines of the eigenvalues for which `keep` holds, at `at(p)`, joined to the double roots at
/// `double_at(d)`, and the diamonds of the double roots, those inside the ranges `x`, `y` of the
/// chart, all at their unrounded layout pixels. Returns the branches drawn (layout pixels), for the
/// curve labels.
#[allow(clippy::too_many_arguments)]
pub(in crate::plot) fn draw_eigenvalues<'c, DB: Backend + 'c>(
    root: &DrawingArea<DB, Shift>,
    chart: &mut Chart2d<'c, DB>,
    data: &Data,
    keep: impl Fn(&Pt) -> bool,
    at: impl Fn(&Pt) -> (f64, f64),
    double_at: impl Fn(&DoubleRoot) -> (f64, f64),
    (x, y): ((f64, f64), (f64, f64)),
    look: Look,
) -> Result<Vec<Branch<(f64, f64)>>, DrawError> {
    let shown = |p: &Pt| {
        let (a, b) = at(p);
        (inside(a, x) && inside(b, y)).then_some((a, b))
    };
    let (_, rows) = chart.plotting_area().get_pixel_range();
    let plot_h = f64::from(rows.end - rows.start);
    let map = Map2d::of(chart.plotting_area());
    let px = |c: &(f64, f64)| map.at(*c);
    let mut bs = branches(&data.pts, keep, shown, px, 0.25 * plot_h);
    let doubles: Vec<(f64, (f64, f64))> = data
        .doubles
        .iter()
        .map(|d| (d.speed, double_at(d)))
        .filter(|(_, c)| inside(c.0, x) && inside(c.1, y))
        .collect();
    join_double_roots(&mut bs, &doubles, data.step(), 0.12 * plot_h, px);
    draw_branches(root, &bs, px, (look.width, look.dash), look.markers, look.r)?;
    draw_double_markers(
        root,
        &map,
        data.doubles.iter().map(double_at),
        x,
        y,
        look.r + 3.0,
    )?;
    Ok(bs
        .into_iter()
        .map(|b| Branch {
            pts: b.pts.iter().map(&px).collect(),
            mode: b.mode,
            real: b.real,
            ends: b.ends,
        })
        .collect())
}

/// Shading of the stable speeds, clipped to the chart, from speed to speed unrounded.
pub(in crate::plot) fn draw_stable<DB: Backend>(
    chart: &mut Chart2d<'_, DB>,
    data: &Data,
    x: (f64, f64),
    y: (f64, f64),
) -> DrawResult {
    let map = Map2d::of(chart.plotting_area());
    for i in &data.stable {
        let (a, b) = (i.from.max(x.0), i.to.min(x.1));
        if a < b {
            let corners = [(a, y.0), (b, y.0), (b, y.1), (a, y.1)];
            let rect = Fine::polygon(corners.iter().map(|&c| map.at(c)).collect(), STABLE);
            chart.plotting_area().draw(&rect).map_err(de)?;
        }
    }
    Ok(())
}

/// Horizontal line y = 0 (when in range), on the grid line of the tick 0: at the whole pixel
/// plotters draws the grid at (the data lie within a pixel of it), so it covers that line rather
/// than doubling it.
pub(in crate::plot) fn draw_hzero<DB: Backend>(
    chart: &mut Chart2d<'_, DB>,
    x: (f64, f64),
    y: (f64, f64),
) -> DrawResult {
    if y.0 < 0.0 && y.1 > 0.0 {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x.0, 0.0), (x.1, 0.0)],
                style::line(ZERO_UNDER, 1),
            )))
            .map_err(de)?;
    }
    Ok(())
}

/// The weave, capsize and double-root speeds of `data` as vertical lines over the chart's height
/// (at their unrounded layout pixels), the weave and capsize lines in the line style `dash`.
pub(in crate::plot) fn draw_speed_lines<DB: Backend>(
    root: &DrawingArea<DB, Shift>,
    chart: &mut Chart2d<'_, DB>,
    data: &Data,
    y: (f64, f64),
    sz: Sizes,
    dash: Dash,
) -> DrawResult {
    let w = f64::from((sz.marker - 1).max(2));
    let map = Map2d::of(chart.plotting_area());
    let vertical = |v: f64| [map.at((v, y.0)), map.at((v, y.1))];
    for d in &data.doubles {
        marks::dashed(root, &vertical(d.speed), 7.0, 6.0, Pen::new(DOUBLE, w))?;
    }
    for (v, c) in [
        (data.critical.weave, WEAVE),
        (data.critical.capsize, CAPSIZE),
    ] {
        if let Some(v) = v {
            dash.draw(root, &vertical(v), Pen::new(c, w))?;
        }
    }
    Ok(())
}

/// Diamonds at the double roots (v, s) shown in the chart whose map is `map`.
fn draw_double_markers<DB: Backend>(
    root: &DrawingArea<DB, Shift>,
    map: &Map2d,
    pts: impl Iterator<Item = (f64, f64)>,
    x: (f64, f64),
    y: (f64, f64),
    r: f64,
) -> DrawResult {
    for (px, py) in pts {
        if inside(px, x) && inside(py, y) {
            marks::diamond(root, map.at((px, py)), r, DOUBLE)?;
        }
    }
    Ok(())
}
