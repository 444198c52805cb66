//! What the figures draw of their data, unrounded ([`Fine`] elements in layout pixels): polylines
//! ([`line`]) and dashed polylines with an even pattern along many short segments ([`dashed`]), the
//! double-root diamonds ([`diamond`]), crosses ([`cross`]), and the map of a 3-D chart's data to
//! layout pixels ([`Map3d`], as [`crate::plot::canvas::Map2d`] is for a 2-D chart). The eigenvalue
//! lines themselves are drawn by `eig::lines`.

use super::canvas::Fine;
use super::frame::Chart3d;
use super::{DrawResult, de};
use crate::plot::Backend;
use plotters::prelude::*;
use plotters::style::RGBColor;

/// A point in layout pixels: whole ones, as plotters maps them, or unrounded ones.
pub(crate) trait LayoutPoint: Copy {
    /// The point in floating point.
    fn xy(self) -> (f64, f64);
}

impl LayoutPoint for (f64, f64) {
    fn xy(self) -> (f64, f64) {
        self
    }
}

impl LayoutPoint for (i32, i32) {
    fn xy(self) -> (f64, f64) {
        (f64::from(self.0), f64::from(self.1))
    }
}

/// How a line is stroked: its colour and opacity, its width in layout pixels (not necessarily
/// whole, unlike a plotters [`ShapeStyle`]'s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pen {
    /// The colour.
    pub(crate) color: RGBColor,
    /// The opacity.
    pub(crate) alpha: f64,
    /// The width (layout pixels).
    pub(crate) width: f64,
}

impl Pen {
    /// An opaque pen of `width` layout pixels.
    pub(crate) fn new(color: RGBColor, width: f64) -> Pen {
        Pen {
            color,
            alpha: 1.0,
            width,
        }
    }

    /// The polyline `pts` in this pen.
    fn path(self, pts: Vec<(f64, f64)>) -> Fine {
        Fine::Path {
            pts,
            color: self.color,
            alpha: self.alpha,
            width: self.width,
        }
    }
}

impl From<ShapeStyle> for Pen {
    fn from(s: ShapeStyle) -> Pen {
        Pen {
            color: RGBColor(s.color.0, s.color.1, s.color.2),
            alpha: s.color.3,
            width: f64::from(s.stroke_width),
        }
    }
}

/// Draws the polyline through `pts` (layout pixels of the whole picture) on `root`, unrounded.
pub(crate) fn line<DB: Backend, P: LayoutPoint>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    pts: &[P],
    pen: impl Into<Pen>,
) -> DrawResult {
    if pts.len() < 2 {
        return Ok(());
    }
    let fine = pen.into().path(pts.iter().map(|p| p.xy()).collect());
    root.draw(&fine).map_err(de)
}

/// Draws the polyline through `pts` (layout pixels of the whole picture) on `root` as dashes of `on`
/// pixels separated by `off` pixels, measured along the line, so the pattern stays even over many
/// short segments (plotters' dashed series restarts it on each one). Each dash follows the line
/// through the vertices it spans (a peak is not cut short by a chord); nothing is rounded to a
/// pixel.
pub fn dashed<DB: Backend, P: LayoutPoint>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    pts: &[P],
    on: f64,
    off: f64,
    pen: impl Into<Pen>,
) -> DrawResult {
    let pen = pen.into();
    for dash in dashes(pts, on, off) {
        root.draw(&pen.path(dash)).map_err(de)?;
    }
    Ok(())
}

/// The dashes of [`dashed`] (and of a map's contours): each its start, the vertices of `pts` it
/// passes, its end; none for fewer than two points, a dash of no length or a negative gap.
pub(crate) fn dashes<P: LayoutPoint>(pts: &[P], on: f64, off: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    if pts.len() < 2 || on <= 0.0 || off < 0.0 {
        return out;
    }
    // The dash being drawn (None: in a gap), and the length left of the dash or gap.
    let mut dash: Option<Vec<(f64, f64)>> = pts.first().map(|&q| vec![q.xy()]);
    let mut left = on;
    for seg in pts.windows(2) {
        let (a, b) = (seg[0].xy(), seg[1].xy());
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let mut t0 = 0.0;
        while len > 0.0 && (1.0 - t0) * len >= left {
            let t1 = t0 + left / len;
            let q = (a.0 + (b.0 - a.0) * t1, a.1 + (b.1 - a.1) * t1);
            match dash.take() {
                Some(mut d) => {
                    d.push(q);
                    out.push(d);
                    left = off;
                }
                None => {
                    dash = Some(vec![q]);
                    left = on;
                }
            }
            t0 = t1;
        }
        left -= (1.0 - t0) * len;
        if let Some(d) = dash.as_mut()
            && d.last() != Some(&b)
        {
            d.push(b);
        }
    }
    if let Some(d) = dash
        && d.len() > 1
        && d.windows(2).any(|w| w[0] != w[1])
    {
        out.push(d);
    }
    out
}

/// A diamond of "radius" `r` (centre to corner, layout pixels) at `(x, y)` (layout pixels of the
/// whole picture): filled in `c`, outlined in white one pixel wide, as the double roots are marked.
pub(crate) fn diamond<DB: Backend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    (x, y): (f64, f64),
    r: f64,
    c: RGBColor,
) -> DrawResult {
    let pts = vec![(x, y - r), (x + r, y), (x, y + r), (x - r, y)];
    root.draw(&Fine::polygon(pts.clone(), c)).map_err(de)?;
    let mut closed = pts;
    closed.push((x, y - r));
    root.draw(&Fine::path(closed, WHITE, 1.0)).map_err(de)
}

/// A cross (×) of half-width `r` at `(x, y)` (layout pixels of the whole picture).
pub(crate) fn cross<DB: Backend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    (x, y): (f64, f64),
    r: f64,
    pen: impl Into<Pen>,
) -> DrawResult {
    let pen = pen.into();
    for (dx, dy) in [(r, r), (r, -r)] {
        let stroke = pen.path(vec![(x - dx, y - dy), (x + dx, y + dy)]);
        root.draw(&stroke).map_err(de)?;
    }
    Ok(())
}

/// The map of a 3-D chart's data to layout pixels: plotters' projection, applied in floating point
/// to the data's unrounded position in the chart's box (plotters maps each coordinate to a whole
/// unit of the box first, then truncates the projected point to a pixel).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Map3d {
    ranges: [(f64, f64); 3],
    /// The box's size in plotters' units along each axis.
    size: [f64; 3],
    /// The first two rows of the projection.
    rows: [[f64; 4]; 2],
}

impl Map3d {
    /// The map of `chart`, a chart of the box `x` × `y` × `z` (its view already set).
    pub(crate) fn of<DB: Backend>(
        chart: &Chart3d<'_, DB>,
        (x, y, z): ((f64, f64), (f64, f64), (f64, f64)),
    ) -> Map3d {
        let spec = chart.as_coord_spec();
        let (sx, sy, sz) = spec.map_3d(&x.1, &y.1, &z.1);
        let (ox, oy, oz) = spec.map_3d(&x.0, &y.0, &z.0);
        let m: &[[f64; 4]; 4] = spec.projection().as_ref();
        Map3d {
            ranges: [x, y, z],
            size: [f64::from(sx - ox), f64::from(sy - oy), f64::from(sz - oz)],
            rows: [m[0], m[1]],
        }
    }

    /// The layout pixel of the data point `(x, y, z)`.
    pub(crate) fn at(&self, p: (f64, f64, f64)) -> (f64, f64) {
        let unit = |v: f64, i: usize| {
            let (a, b) = self.ranges[i];
            if b == a {
                0.5 * self.size[i]
            } else {
                (v - a) / (b - a) * self.size[i]
            }
        };
        let (u, v, w) = (unit(p.0, 0), unit(p.1, 1), unit(p.2, 2));
        let row = |r: &[f64; 4]| u * r[0] + v * r[1] + w * r[2] + r[3];
        (row(&self.rows[0]), row(&self.rows[1]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::canvas::Canvas;
    use crate::plot::frame::set_view;

    #[test]
    fn dashes_are_even_along_the_line_and_unrounded() {
        // An L of 8 + 8 px with dashes of 3 and gaps of 2: the pattern runs on round the corner.
        let pts = [(0.25, 0.0), (8.25, 0.0), (8.25, 8.0)];
        let d = dashes(&pts, 3.0, 2.0);
        let want = [
            vec![(0.25, 0.0), (3.25, 0.0)],
            vec![(5.25, 0.0), (8.25, 0.0)],
            vec![(8.25, 2.0), (8.25, 5.0)],
            // The last dash ends with the line.
            vec![(8.25, 7.0), (8.25, 8.0)],
        ];
        assert_eq!(d, want);
        // A dash over the corner goes round it, through the vertex.
        let d = dashes(&pts, 4.0, 2.0);
        let want = [
            vec![(0.25, 0.0), (4.25, 0.0)],
            vec![(6.25, 0.0), (8.25, 0.0), (8.25, 2.0)],
            vec![(8.25, 4.0), (8.25, 8.0)],
        ];
        assert_eq!(d, want);
        // Whole pixels (plotters') are taken as they are.
        assert_eq!(
            dashes(&[(0, 0), (4, 0)], 3.0, 2.0),
            vec![vec![(0.0, 0.0), (3.0, 0.0)]]
        );
    }

    #[test]
    fn the_3d_map_is_plotters_projection_less_the_rounding() {
        let mut body = String::new();
        let root = Canvas::new(&mut body, (600, 500), 1.0).into_drawing_area();
        let area = root.margin(10, 20, 30, 40);
        let (x, y, z) = ((0.0, 10.0), (-5.0, 5.0), (-2.0, 2.0));
        let mut chart = ChartBuilder::on(&area)
            .margin(4)
            .build_cartesian_3d(x.0..x.1, y.0..y.1, z.0..z.1)
            .unwrap();
        set_view(&mut chart, 0.55, 0.3, 0.9);
        let m = Map3d::of(&chart, (x, y, z));
        let spec = chart.as_coord_spec();
        let proj = *spec.projection();
        let size = spec.map_3d(&x.1, &y.1, &z.1);
        let mut fractional = false;
        for &p in &[
            (0.0, -5.0, -2.0),
            (10.0, 5.0, 2.0),
            (3.3, 0.25, 1.1),
            (7.77, -4.6, -0.3),
        ] {
            let (fx, fy) = m.at(p);
            let (ix, iy) = spec.translate(&p);
            // plotters floors each coordinate to a unit of the box, projects, truncates.
            assert!(
                (fx - f64::from(ix)).abs() <= 3.0 && (fy - f64::from(iy)).abs() <= 3.0,
                "{p:?}: {fx},{fy} vs {ix},{iy}"
            );
            // Without the first rounding, plotters' projection of the same unrounded point.
            let unit = |v: f64, (a, b): (f64, f64), n: i32| (v - a) / (b - a) * f64::from(n);
            let q = (
                unit(p.0, x, size.0),
                unit(p.1, y, size.1),
                unit(p.2, z, size.2),
            );
            assert_eq!((fx as i32, fy as i32), proj * q, "{p:?}");
            fractional |= fx.fract() != 0.0 || fy.fract() != 0.0;
        }
        assert!(fractional);
    }
}
