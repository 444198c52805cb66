//! The surface: result columns over two varied parameters in 3-D, one solid, one as a mesh
//! (JBike6Batch).

use super::{PlotSpec, ResultTable, Slice, Status, column_label, titles, unit_of};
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
}

/// One thing to draw on the 3-D chart, sorted far to near.
enum Piece {
    /// A solid cell: its corners, its colour, and which of its edges (bottom, right, top, left) lie on
    /// a grid line drawn.
    Cell([(f64, f64, f64); 4], RGBColor, [bool; 4]),
    /// A mesh segment.
    Edge([(f64, f64, f64); 2]),
}

impl Figure for SurfaceFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (table, spec, sl, font) = (self.table, self.spec, self.slice, self.font);
        let solid = spec.z[0].as_str();
        let mesh = spec.z.get(1).map(String::as_str);
        let (title, sub) = titles(table, spec, sl, font, &what(solid, mesh, font));
        let frame = Frame::open(root, font, (1200.0, 800.0), &title, &sub, &[])?;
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
        let area = frame.above_band(band_h);
        let mut chart = b.build(&area, 20)?;
        let yaw = self.view_yaw(&mut chart, b, solid);
        set_view(&mut chart, yaw, 0.42, 0.78);
        let edges = b.edges(&chart);
        // No depth tick label at the corner the x and depth axes share (it would sit on an x one).
        let corner = (edges.x.2, 0.04 * (b.z.1 - b.z.0));
        frame.draw_axes_3d(&mut chart, 1, (6, 6, 6), corner)?;
        let nodes = Nodes::of(sl.xs.len(), sl.ys.len());
        let mut pieces = self.cell_pieces(&chart, b, &nodes, solid);
        if let Some(m) = mesh {
            pieces.extend(self.mesh_pieces(&chart, b, &nodes, m));
        }
        draw_pieces(&mut chart, pieces, (sz.marker - 1).max(2) as u32)?;
        let gap = (sz.tick * 2.6).round() as i32;
        let unit = unit_of(table, solid);
        let vlabel = match (solid, mesh) {
            ("capsize_speed", Some("weave_speed")) => format!("speed ({unit})"),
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
        ("capsize_speed", Some("weave_speed")) => "weave and capsize speeds".to_string(),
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

    /// The view's yaw: from the corner where the solid surface is lowest (by a plane fitted to it), so
    /// that it rises away from the viewer and shows its upper side, not its edge or underside.
    fn view_yaw<DB: DrawingBackend>(
        &self,
        chart: &mut Chart3d<'_, DB>,
        b: Box3d,
        solid: &str,
    ) -> f64 {
        let (nx, ny) = (self.slice.xs.len(), self.slice.ys.len());
        let (xr, zr, yr) = (b.x, b.y, b.z);
        let plane = fit_plane(nx, ny, &|i, j| self.val(solid, i, j));
        let mut yaw = 0.62;
        let mut best = f64::INFINITY;
        for k in 0..4 {
            let candidate = 0.62 + std::f64::consts::FRAC_PI_2 * f64::from(k);
            set_view(chart, candidate, 0.42, 0.78);
            let c = chart.as_coord_spec();
            let front = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
                .into_iter()
                .min_by_key(|&(u, w)| {
                    c.depth(&(xr.0 + u * (xr.1 - xr.0), zr.0, yr.0 + w * (yr.1 - yr.0)))
                })
                .unwrap_or((1.0, 1.0));
            let height = plane.0 + plane.1 * front.0 + plane.2 * front.1;
            // Strictly lower (by 2 % of the range) to leave the default view.
            if height < best - 0.02 * (zr.1 - zr.0) {
                best = height;
                yaw = candidate;
            }
        }
        yaw
    }

    /// The cells of the solid surface, shaded, with the depth (of their centre on the floor) they are
    /// sorted by. Grids finer than [`MAX_NODES`] nodes a side are drawn on every s-th node (and the
    /// last), and the grid lines on the surface on every k-th drawn node.
    fn cell_pieces<DB: DrawingBackend>(
        &self,
        chart: &Chart3d<'_, DB>,
        bounds: Box3d,
        nodes: &Nodes,
        solid: &str,
    ) -> Vec<(i32, u8, Piece)> {
        let sl = self.slice;
        let (gx, gy) = (&nodes.x, &nodes.y);
        let (mx, my, kx, ky) = (gx.len(), gy.len(), nodes.kx, nodes.ky);
        let coord = chart.as_coord_spec();
        let floor = bounds.y.0;
        let mut pieces = Vec::new();
        for b in 0..my - 1 {
            for a in 0..mx - 1 {
                let corners = [
                    (gx[a], gy[b]),
                    (gx[a + 1], gy[b]),
                    (gx[a + 1], gy[b + 1]),
                    (gx[a], gy[b + 1]),
                ];
                let v: Vec<f64> = corners
                    .iter()
                    .map(|&(i, j)| self.val(solid, i, j))
                    .collect();
                if !v.iter().all(|x| x.is_finite()) {
                    continue;
                }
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
                pieces.push((coord.depth(&(cx, floor, cy)), 1, Piece::Cell(pts, c, lines)));
            }
        }
        pieces
    }

    /// The segments of the mesh of column `m`, on every k-th drawn node both ways (so the mesh stays a
    /// mesh), with the depth they are sorted by.
    fn mesh_pieces<DB: DrawingBackend>(
        &self,
        chart: &Chart3d<'_, DB>,
        bounds: Box3d,
        nodes: &Nodes,
        m: &str,
    ) -> Vec<(i32, u8, Piece)> {
        let sl = self.slice;
        let (gx, gy) = (&nodes.x, &nodes.y);
        let (mx, my, kx, ky) = (gx.len(), gy.len(), nodes.kx, nodes.ky);
        let coord = chart.as_coord_spec();
        let floor = bounds.y.0;
        let mut pieces = Vec::new();
        for b in 0..my {
            for a in 0..mx {
                let (i, j) = (gx[a], gy[b]);
                let va = self.val(m, i, j);
                for (da, db) in [(1, 0), (0, 1)] {
                    let (a2, b2) = (a + da, b + db);
                    if a2 >= mx || b2 >= my {
                        continue;
                    }
                    // Along x on every k-th row (and the last), along y on every k-th column.
                    let on_line = if da == 1 {
                        b % ky == 0 || b == my - 1
                    } else {
                        a % kx == 0 || a == mx - 1
                    };
                    if !on_line {
                        continue;
                    }
                    let (i2, j2) = (gx[a2], gy[b2]);
                    let vb = self.val(m, i2, j2);
                    if va.is_finite() && vb.is_finite() {
                        let p = (sl.xs[i], va, sl.ys[j]);
                        let q = (sl.xs[i2], vb, sl.ys[j2]);
                        let mid = (0.5 * (p.0 + q.0), floor, 0.5 * (p.2 + q.2));
                        pieces.push((coord.depth(&mid), 0, Piece::Edge([p, q])));
                    }
                }
            }
        }
        pieces
    }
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
    let base = style::darken(style::lighten(CAPSIZE, 0.5 * (1.0 - t)), 0.2 * t);
    style::darken(base, 0.45 * (1.0 - lambert))
}

/// Draws the pieces far to near (plotters' depth grows away from the viewer); in one cell, the mesh
/// first, so the solid surface covers the mesh below it. Mesh segments are `edge_w` px wide.
fn draw_pieces<DB: DrawingBackend>(
    chart: &mut Chart3d<'_, DB>,
    mut pieces: Vec<(i32, u8, Piece)>,
    edge_w: u32,
) -> DrawResult {
    pieces.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    for (_, _, p) in pieces {
        match p {
            Piece::Cell(pts, c, lines) => {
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
            Piece::Edge(e) => {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        e.to_vec(),
                        style::line(WEAVE, edge_w),
                    )))
                    .map_err(de)?;
            }
        }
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

/// The plane a + b u + c w fitted by least squares to the finite values `z(i, j)` of an `nx` × `ny`
/// grid, with u = i/(nx − 1) and w = j/(ny − 1); (0, 0, 0) without values.
fn fit_plane(nx: usize, ny: usize, z: &dyn Fn(usize, usize) -> f64) -> (f64, f64, f64) {
    // Normal equations of [1, u, w] · (a, b, c) = z.
    let mut m = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    for j in 0..ny {
        for i in 0..nx {
            let v = z(i, j);
            if !v.is_finite() {
                continue;
            }
            let row = [
                1.0,
                i as f64 / (nx.max(2) - 1) as f64,
                j as f64 / (ny.max(2) - 1) as f64,
            ];
            for a in 0..3 {
                for b in 0..3 {
                    m[a][b] += row[a] * row[b];
                }
                r[a] += row[a] * v;
            }
        }
    }
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&m);
    if d.is_nan() || d.abs() <= 1e-12 {
        return (0.0, 0.0, 0.0);
    }
    // Cramer's rule.
    let mut out = [0.0; 3];
    for (k, o) in out.iter_mut().enumerate() {
        let mut mk = m;
        for a in 0..3 {
            mk[a][k] = r[a];
        }
        *o = det(&mk) / d;
    }
    (out[0], out[1], out[2])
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

    #[test]
    fn a_plane_is_fitted_exactly() {
        let (a, b, c) = super::fit_plane(5, 4, &|i, j| {
            if i == 2 && j == 1 {
                f64::NAN
            } else {
                1.0 + 2.0 * i as f64 / 4.0 - 3.0 * j as f64 / 3.0
            }
        });
        assert!((a - 1.0).abs() < 1e-12 && (b - 2.0).abs() < 1e-12 && (c + 3.0).abs() < 1e-12);
    }
}
