//! Grid cells and lines drawn in floating point ([`Fine`] elements), for the maps and the binned
//! scatters: cells that show no background between neighbours in any anti-aliasing renderer, their
//! hatching, and solid and dashed polylines.
//!
//! Abutting cells leave a seam in an anti-aliased picture: each cell covers the pixels its edge
//! passes through only partly, so the background shows through between them. Here the cells of a
//! row are drawn top row first, left to right (on the screen, whatever the axes' directions), and
//! each (a run of neighbours of one colour, merged into one polygon) reaches [`overlap`] under its
//! right neighbour and the cells below it, where those are drawn: the later cell then covers the
//! overlap up to its own true edge, so the boundaries stay where they are and nothing shows between
//! the two. Under a right neighbour, a run leaves a band at the top (a layout pixel) to the cell
//! above that neighbour, which reaches down there, so the neighbour's top edge, too, is drawn over
//! the colour beside it (in that band the neighbour's left edge is drawn over the colour above it, a
//! layout pixel from where that colour is). A run also reaches diagonally under the cell below its
//! right neighbour, so that a pixel on a corner where four cells meet is wholly covered by the first
//! of them. A cell beside a cell that is not drawn (no design, or the plot's
//! edge) keeps its true edge there, so nothing reaches outside the cells drawn or the plot.

use crate::plot::Backend;
use crate::plot::canvas::{Fine, Map2d};
use crate::plot::marks::dashes;
use crate::plot::{DrawResult, de};
use plotters::coord::Shift;
use plotters::prelude::*;

/// How far a cell reaches under a neighbour drawn after it (layout pixels): half the neighbour, at
/// most 3 layout pixels (at least one pixel of any PNG whose pixels are no more than 3 layout pixels,
/// and invisible, being covered).
pub(crate) fn overlap(neighbour: f64) -> f64 {
    (0.5 * neighbour.abs()).min(3.0)
}

/// A grid's cells on the screen: the edges in layout pixels, increasing, and for each screen
/// column and row the data index it shows.
struct ScreenGrid {
    xs: Vec<f64>,
    ys: Vec<f64>,
    /// Data column of screen column `a`.
    col: Vec<usize>,
    /// Data row of screen row `b`.
    row: Vec<usize>,
}

impl ScreenGrid {
    /// The grid of data edges `ex` × `ey` (ascending) mapped by `m`.
    fn new(m: &Map2d, ex: &[f64], ey: &[f64]) -> ScreenGrid {
        let mut xs: Vec<f64> = ex.iter().map(|&x| m.at((x, ey[0])).0).collect();
        let mut ys: Vec<f64> = ey.iter().map(|&y| m.at((ex[0], y)).1).collect();
        let mut col: Vec<usize> = (0..ex.len() - 1).collect();
        let mut row: Vec<usize> = (0..ey.len() - 1).collect();
        if xs.len() > 1 && xs[xs.len() - 1] < xs[0] {
            xs.reverse();
            col.reverse();
        }
        if ys.len() > 1 && ys[ys.len() - 1] < ys[0] {
            ys.reverse();
            row.reverse();
        }
        ScreenGrid { xs, ys, col, row }
    }
}

/// The cells of the grid with data edges `ex` (nx + 1 of them) and `ey` (ny + 1), both ascending,
/// mapped to layout pixels by `m`: cell (i, j) filled with `colour(i, j)`, or not drawn (`None`).
/// Seamless, as the module documentation says; neighbours in a row of one colour are one polygon.
pub(crate) fn draw_cells<DB: Backend>(
    root: &DrawingArea<DB, Shift>,
    m: &Map2d,
    (ex, ey): (&[f64], &[f64]),
    colour: &dyn Fn(usize, usize) -> Option<RGBColor>,
) -> DrawResult {
    for fine in cell_polygons(m, (ex, ey), colour) {
        root.draw(&fine).map_err(de)?;
    }
    Ok(())
}

/// The polygons [`draw_cells`] draws, in order.
pub(crate) fn cell_polygons(
    m: &Map2d,
    (ex, ey): (&[f64], &[f64]),
    colour: &dyn Fn(usize, usize) -> Option<RGBColor>,
) -> Vec<Fine> {
    if ex.len() < 2 || ey.len() < 2 {
        return Vec::new();
    }
    let g = ScreenGrid::new(m, ex, ey);
    let (na, nb) = (g.col.len(), g.row.len());
    let at = |a: usize, b: usize| -> Option<RGBColor> {
        (a < na && b < nb)
            .then(|| colour(g.col[a], g.row[b]))
            .flatten()
    };
    let mut out = Vec::new();
    for b in 0..nb {
        let (y0, y1) = (g.ys[b], g.ys[b + 1]);
        // How far this row reaches under the row below, where that is drawn.
        let down = if b + 1 < nb {
            overlap(g.ys[b + 2] - g.ys[b + 1])
        } else {
            0.0
        };
        let mut a = 0;
        while a < na {
            let Some(c) = at(a, b) else {
                a += 1;
                continue;
            };
            let start = a;
            while a < na && at(a, b) == Some(c) {
                a += 1;
            }
            // The run is [start, a); the cell right of it, if drawn, covers `right` of it.
            let right = if at(a, b).is_some() {
                overlap(g.xs[a + 1] - g.xs[a])
            } else {
                0.0
            };
            let below = |k: usize| if at(k, b + 1).is_some() { down } else { 0.0 };
            // Under the right neighbour, a band at the top (a layout pixel, at most the reach of
            // the cell above that neighbour) is left to the cell above: the neighbour's top edge is
            // then drawn over the colour above it.
            let skip = if right > 0.0 && b > 0 && at(a, b - 1).is_some() {
                overlap(y1 - y0).min(1.0)
            } else {
                0.0
            };
            let mut pts = vec![(g.xs[start], y0)];
            if skip > 0.0 {
                pts.push((g.xs[a], y0));
                pts.push((g.xs[a], y0 + skip));
            }
            pts.push((g.xs[a] + right, y0 + skip));
            // The bottom edge, right to left: (left, right, y) pieces, equal heights merged.
            let mut bottom: Vec<(f64, f64, f64)> = Vec::new();
            let mut push = |l: f64, r: f64, y: f64| match bottom.last_mut() {
                Some(last) if last.2 == y => last.0 = l,
                _ => bottom.push((l, r, y)),
            };
            if right > 0.0 {
                // And diagonally, under the cell below that neighbour: a pixel on the corner where
                // four cells meet is then wholly covered by the first of them, so no background
                // shows through the four edges' anti-aliasing there.
                push(g.xs[a], g.xs[a] + right, y1 + below(a));
            }
            for k in (start..a).rev() {
                push(g.xs[k], g.xs[k + 1], y1 + below(k));
            }
            for &(l, r, y) in &bottom {
                pts.push((r, y));
                pts.push((l, y));
            }
            out.push(Fine::Patch { pts, color: c });
        }
    }
    out
}

/// Two opposite corners of a box (layout pixels).
pub(crate) type Corners = ((f64, f64), (f64, f64));

/// Diagonal hatching of the union of `boxes` (corners (x0, y0), (x1, y1), layout pixels): lines
/// x + y = k·`step`, `width` wide, each drawn once along every stretch where it crosses the boxes
/// (so the lines run on over boxes that meet), its ends drawn back so that their round caps end on
/// the region's edge instead of reaching half the width over it.
pub(crate) fn hatch<DB: Backend>(
    root: &DrawingArea<DB, Shift>,
    boxes: &[Corners],
    step: f64,
    c: RGBColor,
    width: f64,
) -> DrawResult {
    let boxes: Vec<(f64, f64, f64, f64)> = boxes
        .iter()
        .map(|&((x0, y0), (x1, y1))| (x0.min(x1), y0.min(y1), x0.max(x1), y0.max(y1)))
        .filter(|b| b.2 > b.0 && b.3 > b.1)
        .collect();
    if boxes.is_empty() || step <= 0.0 {
        return Ok(());
    }
    let lo = boxes
        .iter()
        .map(|b| b.0 + b.1)
        .fold(f64::INFINITY, f64::min);
    let hi = boxes
        .iter()
        .map(|b| b.2 + b.3)
        .fold(f64::NEG_INFINITY, f64::max);
    // The cap's reach past the end, measured along the line: it ends on an edge it meets at 45°.
    let back = width * std::f64::consts::FRAC_1_SQRT_2;
    let mut k = (lo / step).floor() + 1.0;
    while k * step < hi {
        let s = k * step;
        // Where x + y = s crosses each box, as ranges of x; those that meet, joined.
        let mut runs: Vec<(f64, f64)> = boxes
            .iter()
            .map(|b| ((s - b.3).max(b.0), (s - b.1).min(b.2)))
            .filter(|r| r.1 > r.0)
            .collect();
        runs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut joined: Vec<(f64, f64)> = Vec::new();
        for r in runs {
            match joined.last_mut() {
                Some(last) if r.0 <= last.1 + 1e-9 => last.1 = last.1.max(r.1),
                _ => joined.push(r),
            }
        }
        for (xa, xb) in joined {
            // Along the line, x moves by 1/√2 a unit of length.
            let (xa, xb) = (
                xa + back / std::f64::consts::SQRT_2,
                xb - back / std::f64::consts::SQRT_2,
            );
            if xb > xa {
                let line = vec![(xb, s - xb), (xa, s - xa)];
                root.draw(&Fine::path(line, c, width)).map_err(de)?;
            }
        }
        k += 1.0;
    }
    Ok(())
}

/// The length of a polyline (layout pixels).
pub(crate) fn path_len(p: &[(f64, f64)]) -> f64 {
    p.windows(2)
        .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
        .sum()
}

/// The point at arc length `d` along a polyline.
pub(crate) fn point_along(p: &[(f64, f64)], d: f64) -> (f64, f64) {
    let mut left = d;
    for w in p.windows(2) {
        let l = (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1);
        if l >= left && l > 0.0 {
            let t = left / l;
            return (
                w[0].0 + t * (w[1].0 - w[0].0),
                w[0].1 + t * (w[1].1 - w[0].1),
            );
        }
        left -= l;
    }
    p.last().copied().unwrap_or((0.0, 0.0))
}

/// Draws the polyline `pts` `width` layout pixels wide in `color`, solid or dashed (10 on, 6 off),
/// over a white halo `halo` wide (none when 0).
pub(crate) fn draw_line<DB: Backend>(
    root: &DrawingArea<DB, Shift>,
    pts: &[(f64, f64)],
    (color, width): (RGBColor, f64),
    halo: f64,
    dashed: bool,
) -> DrawResult {
    if halo > 0.0 {
        root.draw(&Fine::path(pts.to_vec(), WHITE, halo))
            .map_err(de)?;
    }
    if dashed {
        for d in dashes(pts, 10.0, 6.0) {
            root.draw(&Fine::path(d, color, width)).map_err(de)?;
        }
    } else {
        root.draw(&Fine::path(pts.to_vec(), color, width))
            .map_err(de)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(p: &[(f64, f64)]) -> f64 {
        let n = p.len();
        0.5 * (0..n)
            .map(|k| {
                let (a, b) = (p[k], p[(k + 1) % n]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum::<f64>()
            .abs()
    }

    #[test]
    fn dashes_keep_their_pattern_over_vertices() {
        let line = [(0.0, 0.0), (7.0, 0.0), (7.0, 30.0)];
        let d = dashes(&line, 10.0, 6.0);
        // 37 px: dashes at 0–10, 16–26, 32–37.
        assert_eq!(d.len(), 3, "{d:?}");
        assert!((path_len(&d[0]) - 10.0).abs() < 1e-9);
        assert_eq!(d[0][1], (7.0, 0.0), "the first dash turns the corner");
        assert!((path_len(&d[1]) - 10.0).abs() < 1e-9);
        assert!((path_len(&d[2]) - 5.0).abs() < 1e-9);
        assert_eq!(point_along(&line, 8.0), (7.0, 1.0));
    }

    #[test]
    fn a_run_reaches_under_its_right_and_lower_neighbours_and_nowhere_else() {
        // A 3 × 2 grid of 10-px cells, y up (row 1 on top); cell (2, 0) is missing.
        let mut body = String::new();
        let root = crate::plot::canvas::Canvas::new(&mut body, (100, 100), 1.0).into_drawing_area();
        let chart = ChartBuilder::on(&root)
            .margin(20)
            .build_cartesian_2d(0.0..3.0, 0.0..2.0)
            .unwrap();
        let m = Map2d::of(chart.plotting_area());
        let (ex, ey) = ([0.0, 1.0, 2.0, 3.0], [0.0, 1.0, 2.0]);
        let red = RGBColor(200, 0, 0);
        let colour = |i: usize, j: usize| match (i, j) {
            (2, 0) => None,
            (0, 1) | (1, 1) => Some(red),
            _ => Some(BLUE),
        };
        let polys = cell_polygons(&m, (&ex, &ey), &colour);
        let pts: Vec<&Vec<(f64, f64)>> = polys
            .iter()
            .map(|p| match p {
                Fine::Polygon { pts, .. } | Fine::Patch { pts, .. } => pts,
                _ => panic!("a polygon"),
            })
            .collect();
        // The top row: a red run of two cells, then a blue cell; the bottom row: one blue run.
        assert_eq!(pts.len(), 3);
        let w = m.at((1.0, 0.0)).0 - m.at((0.0, 0.0)).0;
        let h = m.at((0.0, 0.0)).1 - m.at((0.0, 1.0)).1;
        let ov = overlap(w);
        assert!(ov > 0.0 && overlap(h) > 0.0);
        let (left, top) = m.at((0.0, 2.0));
        // The red run reaches under the blue cell right of it and the blue run below.
        let xmax = pts[0].iter().map(|p| p.0).fold(f64::MIN, f64::max);
        let ymax = pts[0].iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert!((xmax - (left + 2.0 * w + ov)).abs() < 1e-9, "{:?}", pts[0]);
        assert!((ymax - (top + h + overlap(h))).abs() < 1e-9);
        // Right of the run, only as low as its own row: the cell diagonally below is missing.
        let want = 2.0 * w * (h + overlap(h)) + ov * h;
        assert!((area(pts[0]) - want).abs() < 1e-6, "{:?}", pts[0]);
        // The top-right blue cell: nothing right of it (the plot's edge) and nothing below it (the
        // missing cell): its true edges.
        assert!((area(pts[1]) - w * h).abs() < 1e-6, "{:?}", pts[1]);
        // The bottom row: the last row, nothing under it, nothing right of it.
        assert!((area(pts[2]) - 2.0 * w * h).abs() < 1e-6);
        assert_eq!(pts[2][0], m.at((0.0, 1.0)));
    }
}

/// Reading back what a figure drew, for tests: its `<polygon>` and `<circle>` elements.
#[cfg(test)]
pub(crate) mod read_back {
    /// The value of attribute `name` of the element `line`.
    pub(crate) fn attr<'a>(line: &'a str, name: &str) -> Option<&'a str> {
        let key = format!(" {name}=\"");
        let start = line.find(&key)? + key.len();
        let len = line[start..].find('"')?;
        Some(&line[start..start + len])
    }

    /// A polygon of the SVG: its fill, opacity and vertices, and its place among the SVG's lines.
    #[derive(Debug, Clone)]
    pub(crate) struct Polygon {
        pub(crate) line: usize,
        pub(crate) fill: String,
        pub(crate) opacity: f64,
        pub(crate) pts: Vec<(f64, f64)>,
    }

    impl Polygon {
        /// (x0, y0, x1, y1), its bounding box.
        pub(crate) fn bbox(&self) -> (f64, f64, f64, f64) {
            self.pts.iter().fold(
                (f64::MAX, f64::MAX, f64::MIN, f64::MIN),
                |(a, b, c, d), &(x, y)| (a.min(x), b.min(y), c.max(x), d.max(y)),
            )
        }
    }

    /// Every `<polygon>` of `svg`, in order.
    pub(crate) fn polygons(svg: &str) -> Vec<Polygon> {
        svg.lines()
            .enumerate()
            .filter(|(_, l)| l.starts_with("<polygon "))
            .map(|(line, l)| {
                let pts = attr(l, "points")
                    .unwrap()
                    .split(' ')
                    .map(|p| {
                        let (x, y) = p.split_once(',').unwrap();
                        (x.parse().unwrap(), y.parse().unwrap())
                    })
                    .collect();
                Polygon {
                    line,
                    fill: attr(l, "fill").unwrap().to_string(),
                    opacity: attr(l, "opacity").map_or(1.0, |o| o.parse().unwrap()),
                    pts,
                }
            })
            .collect()
    }

    /// The first run of `<polygon>` elements on consecutive lines of the SVG, less the rows of a
    /// colour bar's strip that may follow them (20 or more polygons of the last one's x range): a figure's
    /// cells.
    pub(crate) fn first_run(svg: &str) -> Vec<Polygon> {
        let all = polygons(svg);
        let mut run: Vec<Polygon> = Vec::new();
        for p in all {
            if run.last().is_some_and(|l| l.line + 1 != p.line) {
                break;
            }
            run.push(p);
        }
        let strip = |p: &Polygon, q: &Polygon| {
            let (a, b) = (p.bbox(), q.bbox());
            (a.0 - b.0).abs() < 1e-9 && (a.2 - b.2).abs() < 1e-9
        };
        if let Some(last) = run.last().cloned() {
            let n = run.iter().rev().take_while(|p| strip(p, &last)).count();
            if n >= 20 {
                run.truncate(run.len() - n);
            }
        }
        run
    }

    /// A circle of the SVG: centre, radius, fill, opacity.
    #[derive(Debug, Clone)]
    pub(crate) struct Circle {
        pub(crate) c: (f64, f64),
        pub(crate) r: f64,
        pub(crate) fill: String,
        pub(crate) opacity: f64,
    }

    /// Every filled `<circle>` of `svg`, in order.
    pub(crate) fn circles(svg: &str) -> Vec<Circle> {
        svg.lines()
            .filter(|l| l.starts_with("<circle ") && !l.contains("fill=\"none\""))
            .map(|l| {
                let f = |n: &str| attr(l, n).unwrap().parse::<f64>().unwrap();
                Circle {
                    c: (f("cx"), f("cy")),
                    r: f("r"),
                    fill: attr(l, "fill").unwrap().to_string(),
                    opacity: attr(l, "opacity").map_or(1.0, |o| o.parse().unwrap()),
                }
            })
            .collect()
    }

    /// The number of elements of `svg` (its lines that open one, the document's own aside).
    pub(crate) fn elements(svg: &str) -> usize {
        svg.lines()
            .filter(|l| l.starts_with('<') && !l.starts_with("<svg") && !l.starts_with("</"))
            .count()
    }

    /// `#rrggbb` as bytes.
    pub(crate) fn rgb(hex: &str) -> [u8; 3] {
        let v = u32::from_str_radix(hex.trim_start_matches('#'), 16).unwrap();
        [(v >> 16) as u8, (v >> 8) as u8, v as u8]
    }

    /// The PNG the page would get, decoded.
    pub(crate) fn raster(svg: &str, page: &crate::plot::Page) -> image::RgbImage {
        let png = crate::plot::pdf::png(svg, page.pixels(), page.dpi).unwrap();
        image::load_from_memory(&png).unwrap().to_rgb8()
    }
}
