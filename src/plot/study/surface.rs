//! The surface: result columns over two varied parameters in 3-D, one solid, one as a mesh
//! (JBike6Batch).

use super::{PlotSpec, ResultTable, Slice, Status, column_label, titles, unit_of};
use crate::analysis::col;
use crate::plot::Backend;
use crate::plot::Page;
use crate::plot::font::Font;
use crate::plot::frame::{Box3d, Chart3d, Frame, set_view};
use crate::plot::legend::{Entry, Symbol};
use crate::plot::style::{self, CAPSIZE, NOTE, WEAVE};
use crate::plot::{DrawResult, Figure, de};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The surface of one plot of a study.
pub(super) struct SurfaceFigure<'a> {
    pub(super) table: &'a ResultTable,
    pub(super) spec: &'a PlotSpec,
    pub(super) slice: &'a Slice,
    pub(super) font: &'a Font,
    /// The page it is drawn on.
    pub(super) page: &'a Page,
}

/// A cell of the solid surface, drawn far to near.
enum Piece {
    /// Its corners, its colour, and which of its edges (bottom, right, top, left) lie on a grid line
    /// drawn.
    Cell([(f64, f64, f64); 4], RGBColor, [bool; 4]),
}

impl Figure for SurfaceFigure<'_> {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (table, spec, sl, font) = (self.table, self.spec, self.slice, self.font);
        let solid = spec.z[0].as_str();
        let mesh = spec.z.get(1).map(String::as_str);
        let (title, sub) = titles(table, spec, sl, font, &what(solid, mesh, font));
        let frame = Frame::open(root, font, self.page, &title, &sub, &[])?;
        let sz = frame.sz;
        let (b, missing) = self.box_and_missing(solid);
        let entries = legend_entries(solid, mesh, font);
        let notes = self.notes(missing);
        let legend_h = frame.band_legend_height(&entries)?;
        let note_h = if notes.is_empty() {
            0
        } else {
            (sz.legend * 1.5).round() as i32
        };
        let band_h = legend_h + note_h + 12;
        let bar_w = (sz.tick * 9.5).round() as i32;
        let (area, bar) = frame.above_band(band_h).split_horizontally(frame.w - bar_w);
        let mut chart = b.build(&area, 20)?;
        let yaw = view_yaw(&mut chart, b);
        set_view(&mut chart, yaw, 0.42, 0.78);
        let edges = b.edges(&chart);
        // No depth tick label at the corner the x and depth axes share (it would sit on an x one).
        let corner = (edges.x.2, 0.04 * (b.z.1 - b.z.0));
        frame.draw_axes_3d(&mut chart, 1, (6, 6, 6), corner)?;
        let nodes = Nodes::of(sl.xs.len(), sl.ys.len());
        let pieces = self.cell_pieces(&chart, b, &nodes, solid);
        draw_cells(&mut chart, pieces)?;
        // The mesh over the solid: it lies below it (the weave speed under the capsize speed), and
        // hidden there it could not be read at all.
        if let Some(m) = mesh {
            let w = (sz.marker - 2).max(2) as u32;
            draw_mesh(&mut chart, &self.mesh_segments(&nodes, m), w)?;
        }
        let gap = (sz.tick * 2.6).round() as i32;
        let unit = unit_of(table, solid);
        let vlabel = match (solid, mesh) {
            (col::capsize_speed, Some(col::weave_speed)) => format!("speed ({unit})"),
            _ => column_label(solid, unit, font),
        };
        let names = [
            column_label(&spec.x, unit_of(table, &spec.x), font),
            column_label(&spec.y, unit_of(table, &spec.y), font),
            vlabel,
        ];
        // The depth name runs outward from its edge's middle, so that it clears the depth tick
        // labels (centred, it reached back over the tick label at the near end).
        let at = edges.pixels(&chart);
        let depth = if at[1].0 >= at[0].0 {
            HPos::Left
        } else {
            HPos::Right
        };
        frame.name_axes_3d_anchored(at, names.each_ref().map(String::as_str), gap, gap, depth)?;
        let up = edges.up;
        let rows = (
            chart.as_coord_spec().translate(&up).1,
            chart.as_coord_spec().translate(&(up.0, b.y.0, up.2)).1,
        );
        let bar_name = column_label(solid, unit, font);
        draw_colour_bar(&frame, &bar, rows, b.y, &bar_name)?;
        frame.draw_band_legend(&entries, band_h, 4)?;
        if !notes.is_empty() {
            root.draw_text(
                &notes.join("; "),
                &font
                    .text(sz.legend * 0.95, NOTE)
                    .pos(Pos::new(HPos::Left, VPos::Top)),
                (24, frame.h - note_h - 6),
            )
            .map_err(de)?;
        }
        Ok(())
    }
}

/// What a surface shows, for its title: "weave and capsize speeds", or the columns' names.
fn what(solid: &str, mesh: Option<&str>, font: &Font) -> String {
    match (solid, mesh) {
        (col::capsize_speed, Some(col::weave_speed)) => "weave and capsize speeds".to_string(),
        (a, Some(b)) => format!(
            "{} and {}",
            column_label(a, "", font),
            column_label(b, "", font)
        ),
        (a, None) => column_label(a, "", font),
    }
}

/// The legend: the solid surface and the mesh.
fn legend_entries(solid: &str, mesh: Option<&str>, font: &Font) -> Vec<Entry> {
    let mut entries = vec![Entry::new(
        Symbol::Swatch(style::lighten(CAPSIZE, 0.25)),
        format!("{} (solid surface)", column_label(solid, "", font)),
    )];
    if let Some(m) = mesh {
        entries.push(Entry::new(
            Symbol::Line(WEAVE, 2),
            format!("{} (mesh)", column_label(m, "", font)),
        ));
    }
    entries
}

impl SurfaceFigure<'_> {
    /// The value of `col` at node (i, j) of an ok design, else NaN.
    fn val(&self, col: &str, i: usize, j: usize) -> f64 {
        let row = self.slice.row(i, j);
        if row.is_some_and(|r| self.table.status[r] == Status::Ok) {
            row.map_or(f64::NAN, |r| self.table.value(col, r))
        } else {
            f64::NAN
        }
    }

    /// The chart's box: the parameters across and in depth, every finite value of the columns drawn
    /// up (with a 4 % margin, and no less than the speed range for speeds); and how many nodes of
    /// each column have no value.
    fn box_and_missing(&self, solid: &str) -> (Box3d, [usize; 2]) {
        let (sl, table) = (self.slice, self.table);
        let (nx, ny) = (sl.xs.len(), sl.ys.len());
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let mut missing = [0usize; 2];
        for (k, col) in self.spec.z.iter().enumerate() {
            for j in 0..ny {
                for i in 0..nx {
                    let v = self.val(col, i, j);
                    if v.is_finite() {
                        lo = lo.min(v);
                        hi = hi.max(v);
                    } else {
                        missing[k] += 1;
                    }
                }
            }
        }
        if !(lo.is_finite() && hi.is_finite()) {
            (lo, hi) = (0.0, 1.0);
        }
        if let Some((a, b)) = table.speeds
            && unit_of(table, solid) == "m/s"
        {
            lo = lo.max(a).min(lo);
            hi = hi.min(b).max(hi);
        }
        let pad = 0.04 * (hi - lo).max(1e-9);
        let b = Box3d {
            x: (sl.xs[0], sl.xs[nx - 1]),
            y: (lo - pad, hi + pad),
            z: (sl.ys[0], sl.ys[ny - 1]),
        };
        (b, missing)
    }

    /// The note on what is left out: the nodes without a value, per column.
    fn notes(&self, missing: [usize; 2]) -> Vec<String> {
        let n = self.slice.xs.len() * self.slice.ys.len();
        let mut notes = Vec::new();
        for (k, col) in self.spec.z.iter().enumerate() {
            if missing[k] > 0 {
                notes.push(format!(
                    "{}: no value at {} of {} designs (left out)",
                    col.replace('_', " "),
                    missing[k],
                    n
                ));
            }
        }
        notes
    }

    /// The cells of the solid surface, shaded, with the depth (of their centre on the floor) they are
    /// sorted by. Grids finer than [`MAX_NODES`] nodes a side are drawn on every s-th node (and the
    /// last), and the grid lines on the surface on every k-th drawn node.
    fn cell_pieces<DB: Backend>(
        &self,
        chart: &Chart3d<'_, DB>,
        bounds: Box3d,
        nodes: &Nodes,
        solid: &str,
    ) -> Vec<(i32, Piece)> {
        let sl = self.slice;
        let (gx, gy) = (&nodes.x, &nodes.y);
        let (mx, my, kx, ky) = (gx.len(), gy.len(), nodes.kx, nodes.ky);
        let coord = chart.as_coord_spec();
        let floor = bounds.y.0;
        let valid = self.valid(solid);
        let ok = |i: usize, j: usize| valid[j * sl.xs.len() + i];
        let mut pieces = Vec::new();
        for (a, b) in drawn_cells(nodes, &ok) {
            let corners = [
                (gx[a], gy[b]),
                (gx[a + 1], gy[b]),
                (gx[a + 1], gy[b + 1]),
                (gx[a], gy[b + 1]),
            ];
            let v = corners.map(|(i, j)| self.val(solid, i, j));
            let pts = [0, 1, 2, 3].map(|k| {
                let (i, j) = corners[k];
                (sl.xs[i], v[k], sl.ys[j])
            });
            let c = cell_colour(&pts, &v, bounds);
            let cx = 0.5 * (pts[0].0 + pts[2].0);
            let cy = 0.5 * (pts[0].2 + pts[2].2);
            // The grid lines of the surface on this cell's edges: bottom, right, top, left.
            let lines = [
                b % ky == 0,
                (a + 1) % kx == 0 || a + 1 == mx - 1,
                (b + 1) % ky == 0 || b + 1 == my - 1,
                a % kx == 0,
            ];
            pieces.push((coord.depth(&(cx, floor, cy)), Piece::Cell(pts, c, lines)));
        }
        pieces
    }

    /// Whether each node (i, j) of the grid, at `j * nx + i`, has a value of `col`.
    fn valid(&self, col: &str) -> Vec<bool> {
        let (nx, ny) = (self.slice.xs.len(), self.slice.ys.len());
        (0..nx * ny)
            .map(|k| self.val(col, k % nx, k / nx).is_finite())
            .collect()
    }

    /// The segments of the mesh of column `m`, on every k-th drawn node both ways (so the mesh stays a
    /// mesh), as points of the chart.
    fn mesh_segments(&self, nodes: &Nodes, m: &str) -> Vec<[(f64, f64, f64); 2]> {
        let sl = self.slice;
        let valid = self.valid(m);
        let ok = |i: usize, j: usize| valid[j * sl.xs.len() + i];
        drawn_segments(nodes, &ok)
            .into_iter()
            .map(|[(i, j), (i2, j2)]| {
                [
                    (sl.xs[i], self.val(m, i, j), sl.ys[j]),
                    (sl.xs[i2], self.val(m, i2, j2), sl.ys[j2]),
                ]
            })
            .collect()
    }
}

/// Whether every node of the grid from (i0, j0) to (i1, j1) (inclusive) has a value.
fn span_ok(
    ok: &dyn Fn(usize, usize) -> bool,
    (i0, j0): (usize, usize),
    (i1, j1): (usize, usize),
) -> bool {
    (j0..=j1).all(|j| (i0..=i1).all(|i| ok(i, j)))
}

/// The cells (a, b) of the drawn nodes (from drawn node (a, b) to (a + 1, b + 1)) that are drawn: those
/// with a value at every grid node they span, so that no cell reaches across a missing value (a
/// stability edge) even where the grid is drawn on every s-th node.
fn drawn_cells(nodes: &Nodes, ok: &dyn Fn(usize, usize) -> bool) -> Vec<(usize, usize)> {
    let (gx, gy) = (&nodes.x, &nodes.y);
    let mut cells = Vec::new();
    for b in 0..gy.len().saturating_sub(1) {
        for a in 0..gx.len().saturating_sub(1) {
            if span_ok(ok, (gx[a], gy[b]), (gx[a + 1], gy[b + 1])) {
                cells.push((a, b));
            }
        }
    }
    cells
}

/// The mesh's segments, as grid nodes: along x on every k-th drawn row (and the last), along y on
/// every k-th drawn column (and the last), between neighbouring drawn nodes, each only where every
/// grid node of its whole mesh edge (between two crossing grid lines) has a value: never to or across
/// a missing one, and no line runs on past the last crossing line into a comb of loose ends.
fn drawn_segments(nodes: &Nodes, ok: &dyn Fn(usize, usize) -> bool) -> Vec<[(usize, usize); 2]> {
    let (gx, gy) = (&nodes.x, &nodes.y);
    let (mx, my, kx, ky) = (gx.len(), gy.len(), nodes.kx, nodes.ky);
    // The drawn nodes between which the mesh edge through drawn node `a` (of `m`, lines every `k`)
    // runs.
    let edge = |a: usize, m: usize, k: usize| {
        let lo = a / k * k;
        (lo, (lo + k).min(m - 1))
    };
    let mut segments = Vec::new();
    for b in 0..my {
        for a in 0..mx {
            let p = (gx[a], gy[b]);
            if a + 1 < mx && (b % ky == 0 || b == my - 1) {
                let (lo, hi) = edge(a, mx, kx);
                if span_ok(ok, (gx[lo], gy[b]), (gx[hi], gy[b])) {
                    segments.push([p, (gx[a + 1], gy[b])]);
                }
            }
            if b + 1 < my && (a % kx == 0 || a == mx - 1) {
                let (lo, hi) = edge(b, my, ky);
                if span_ok(ok, (gx[a], gy[lo]), (gx[a], gy[hi])) {
                    segments.push([p, (gx[a], gy[b + 1])]);
                }
            }
        }
    }
    segments
}

/// The view's yaw: from the corner of the least x and the least y, so that both axes increase away
/// from the reader (the first of four quarter turns that puts that corner nearest).
fn view_yaw<DB: Backend>(chart: &mut Chart3d<'_, DB>, b: Box3d) -> f64 {
    for k in 0..4 {
        let yaw = 0.62 + std::f64::consts::FRAC_PI_2 * f64::from(k);
        set_view(chart, yaw, 0.42, 0.78);
        let c = chart.as_coord_spec();
        let front = [(0, 0), (1, 0), (0, 1), (1, 1)]
            .into_iter()
            .min_by_key(|&(u, w)| {
                let x = if u == 0 { b.x.0 } else { b.x.1 };
                let z = if w == 0 { b.z.0 } else { b.z.1 };
                c.depth(&(x, b.y.0, z))
            });
        if front == Some((0, 0)) {
            return yaw;
        }
    }
    0.62
}

/// The nodes a surface is drawn on, and every how many of them a grid line runs.
struct Nodes {
    /// The drawn nodes along x and along y.
    x: Vec<usize>,
    y: Vec<usize>,
    /// A grid line on every kx-th drawn node along x, every ky-th along y.
    kx: usize,
    ky: usize,
}

impl Nodes {
    /// The nodes of an `nx` × `ny` grid.
    fn of(nx: usize, ny: usize) -> Nodes {
        let x = drawn_nodes(nx);
        let y = drawn_nodes(ny);
        let kx = x.len().div_ceil(24).max(1);
        let ky = y.len().div_ceil(24).max(1);
        Nodes { x, y, kx, ky }
    }
}

/// The colour of a cell with corners `pts` and values `v` in the box `b`: lighter low, darker high,
/// so height reads without rotating; then shaded by a light from the upper left (Lambert, in
/// coordinates scaled to the box).
fn cell_colour(pts: &[(f64, f64, f64); 4], v: &[f64], b: Box3d) -> RGBColor {
    let (xr, zr, yr) = (b.x, b.y, b.z);
    let (sx, sy, sz3) = (xr.1 - xr.0, zr.1 - zr.0, yr.1 - yr.0);
    let light = {
        let l: (f64, f64, f64) = (-0.45, 0.8, -0.4);
        let n = (l.0 * l.0 + l.1 * l.1 + l.2 * l.2).sqrt();
        (l.0 / n, l.1 / n, l.2 / n)
    };
    // The normal of the cell (box-scaled), from its diagonals.
    let d1 = (
        (pts[2].0 - pts[0].0) / sx,
        (pts[2].1 - pts[0].1) / sy,
        (pts[2].2 - pts[0].2) / sz3,
    );
    let d2 = (
        (pts[3].0 - pts[1].0) / sx,
        (pts[3].1 - pts[1].1) / sy,
        (pts[3].2 - pts[1].2) / sz3,
    );
    let n = (
        d1.1 * d2.2 - d1.2 * d2.1,
        d1.2 * d2.0 - d1.0 * d2.2,
        d1.0 * d2.1 - d1.1 * d2.0,
    );
    let nl = (n.0 * n.0 + n.1 * n.1 + n.2 * n.2).sqrt().max(1e-12);
    let up = if n.1 < 0.0 { -1.0 } else { 1.0 };
    let lambert = (up * (n.0 * light.0 + n.1 * light.1 + n.2 * light.2) / nl).clamp(0.0, 1.0);
    let mean = 0.25 * (v[0] + v[1] + v[2] + v[3]);
    let t = ((mean - zr.0) / (zr.1 - zr.0)).clamp(0.0, 1.0);
    style::darken(height_colour(t), 0.45 * (1.0 - lambert))
}

/// The solid's colour at height `t` (0 the box's floor, 1 its top) before shading: lighter low, darker
/// high; the colour bar's scale.
fn height_colour(t: f64) -> RGBColor {
    style::darken(style::lighten(CAPSIZE, 0.5 * (1.0 - t)), 0.2 * t)
}

/// The colour bar of the solid's height colours in the column `bar`, from pixel row `rows.0` (the top
/// of the vertical axis) to `rows.1` (its floor), the values `z` (the box's vertical range) ticked, and
/// the name `label` reading upwards right of them.
fn draw_colour_bar<DB: Backend>(
    frame: &Frame<'_, DB>,
    bar: &DrawingArea<DB, Shift>,
    rows: (i32, i32),
    z: (f64, f64),
    label: &str,
) -> DrawResult {
    let ticks = crate::plot::contour::levels(z.0, z.1, 6);
    super::map::colour_bar(frame, bar, rows, z, &ticks, height_colour, label)
}

/// Draws the cells of the solid far to near (plotters' depth grows away from the viewer).
fn draw_cells<DB: Backend>(
    chart: &mut Chart3d<'_, DB>,
    mut pieces: Vec<(i32, Piece)>,
) -> DrawResult {
    pieces.sort_by_key(|p| std::cmp::Reverse(p.0));
    for (_, Piece::Cell(pts, c, lines)) in pieces {
        chart
            .draw_series(std::iter::once(Polygon::new(pts.to_vec(), c.filled())))
            .map_err(de)?;
        // Close the hairline gaps between neighbouring cells in their own colour.
        let mut ring = pts.to_vec();
        ring.push(pts[0]);
        chart
            .draw_series(std::iter::once(PathElement::new(ring, style::line(c, 1))))
            .map_err(de)?;
        for (k, on) in lines.iter().enumerate() {
            if *on {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![pts[k], pts[(k + 1) % 4]],
                        style::line(style::darken(c, 0.35), 1),
                    )))
                    .map_err(de)?;
            }
        }
    }
    Ok(())
}

/// Draws the mesh's segments, `w` px wide.
fn draw_mesh<DB: Backend>(
    chart: &mut Chart3d<'_, DB>,
    segments: &[[(f64, f64, f64); 2]],
    w: u32,
) -> DrawResult {
    for e in segments {
        chart
            .draw_series(std::iter::once(PathElement::new(
                e.to_vec(),
                style::line(WEAVE, w),
            )))
            .map_err(de)?;
    }
    Ok(())
}

/// The most nodes a side a surface is drawn with (finer grids: every s-th node, and the last).
pub(super) const MAX_NODES: usize = 80;

/// The nodes drawn of `n`: all up to [`MAX_NODES`], else every s-th and the last.
fn drawn_nodes(n: usize) -> Vec<usize> {
    if n <= MAX_NODES {
        return (0..n).collect();
    }
    let step = (n - 1).div_ceil(MAX_NODES - 1);
    let mut v: Vec<usize> = (0..n).step_by(step).collect();
    if v.last() != Some(&(n - 1)) {
        v.push(n - 1);
    }
    v
}

#[cfg(test)]
mod tests {
    #[test]
    fn fine_grids_are_drawn_on_fewer_nodes_with_both_ends() {
        assert_eq!(super::drawn_nodes(5), vec![0, 1, 2, 3, 4]);
        let v = super::drawn_nodes(200);
        assert!(v.len() <= super::MAX_NODES + 1, "{}", v.len());
        assert_eq!((v[0], *v.last().unwrap()), (0, 199));
    }

    /// A grid drawn on every 3rd node with one missing value between two drawn nodes: no cell and
    /// no mesh segment reaches across it, and every cell drawn has values at all its corners.
    #[test]
    fn no_cell_or_segment_spans_a_missing_value() {
        let (nx, ny) = (200, 4);
        let nodes = super::Nodes::of(nx, ny);
        assert_eq!(&nodes.x[..3], &[0, 3, 6]);
        // (1, 0) and (4, 2) have no value; x in 150..200 none at all (the stability edge).
        let ok = |i: usize, j: usize| !((i, j) == (1, 0) || (i, j) == (4, 2) || i >= 150);
        let cells = super::drawn_cells(&nodes, &ok);
        for &(a, b) in &cells {
            let (i0, i1, j0, j1) = (nodes.x[a], nodes.x[a + 1], nodes.y[b], nodes.y[b + 1]);
            for (i, j) in [(i0, j0), (i1, j0), (i1, j1), (i0, j1)] {
                assert!(ok(i, j), "cell {a},{b} has a null corner at ({i}, {j})");
            }
            assert!(
                !(i0 <= 1 && 1 <= i1 && j0 == 0),
                "cell {a},{b} spans (1, 0)"
            );
            assert!(
                !(i0 <= 4 && 4 <= i1 && j0 <= 2 && 2 <= j1),
                "cell {a},{b} spans (4, 2)"
            );
        }
        assert!(!cells.contains(&(0, 0)) && !cells.contains(&(1, 1)) && cells.contains(&(2, 0)));
        let segments = super::drawn_segments(&nodes, &ok);
        for [(i, j), (i2, j2)] in &segments {
            assert!(
                (*i..=*i2).all(|a| (*j..=*j2).all(|b| ok(a, b))),
                "{i},{j} to {i2},{j2}"
            );
        }
        assert!(!segments.contains(&[(0, 0), (3, 0)]));
        // (6, 0)–(9, 0) lies on the mesh edge 0–9, which (1, 0) breaks; the next edge, 9–18, is whole.
        assert!(!segments.contains(&[(6, 0), (9, 0)]));
        assert!(segments.contains(&[(9, 0), (12, 0)]));
        assert!(segments.iter().all(|s| s[1].0 < 150));
    }

    /// Near a stability edge a mesh line does not run on past the last line that crosses it: every
    /// segment lies on a mesh edge whose two crossing lines are both drawn (no comb of loose ends).
    #[test]
    fn mesh_lines_stop_at_the_last_crossing_line() {
        let (nx, ny) = (60, 60);
        let nodes = super::Nodes::of(nx, ny);
        let (kx, ky) = (nodes.kx, nodes.ky);
        assert!(kx > 1 && ky > 1, "{kx} {ky}");
        // The edge: no value above a diagonal.
        let ok = |i: usize, j: usize| i + j < 70;
        let segments = super::drawn_segments(&nodes, &ok);
        let pos = |g: &[usize], v: usize| g.iter().position(|&x| x == v).unwrap();
        for [(i, j), (i2, j2)] in &segments {
            if j == j2 {
                // Along x: the crossing lines (every kx-th drawn column) around it have values here.
                let a = pos(&nodes.x, *i);
                let lo = a / kx * kx;
                let hi = (lo + kx).min(nodes.x.len() - 1);
                assert!(
                    ok(nodes.x[lo], *j) && ok(nodes.x[hi], *j),
                    "{i},{j}-{i2},{j2}"
                );
            } else {
                let b = pos(&nodes.y, *j);
                let lo = b / ky * ky;
                let hi = (lo + ky).min(nodes.y.len() - 1);
                assert!(
                    ok(*i, nodes.y[lo]) && ok(*i, nodes.y[hi]),
                    "{i},{j}-{i2},{j2}"
                );
            }
        }
        assert!(!segments.is_empty());
    }
}
