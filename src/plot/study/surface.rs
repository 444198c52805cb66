//! The surface: result columns over two varied parameters in 3-D, one solid, one as a mesh
//! (JBike6Batch).
//!
//! The solid's cells and the mesh's segments are drawn together far to near (the painter's order,
//! [`paint_list`]), so that whichever is in front hides the other: a mesh below the solid is hidden
//! where the solid covers it, and shows where it rises above it. Every point is projected by the
//! surface's own view (`view.rs`), in floating point, and drawn unrounded.

mod view;

use super::{PlotSpec, ResultTable, Slice, Status, column_label, titles, unit_of};
use crate::analysis::col;
use crate::plot::Backend;
use crate::plot::Page;
use crate::plot::canvas::Fine;
use crate::plot::font::Font;
use crate::plot::frame::{Box3d, Frame};
use crate::plot::legend::{Entry, Symbol};
use crate::plot::style::{self, CAPSIZE, INK, NOTE, WEAVE};
use crate::plot::{DrawResult, Figure, de};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use view::{AxisSizes, P3, View};

/// The surface of one plot of a study.
pub(super) struct SurfaceFigure<'a> {
    pub(super) table: &'a ResultTable,
    pub(super) spec: &'a PlotSpec,
    pub(super) slice: &'a Slice,
    pub(super) font: &'a Font,
    /// The page it is drawn on.
    pub(super) page: &'a Page,
}

impl Figure for SurfaceFigure<'_> {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (table, spec, sl, font) = (self.table, self.spec, self.slice, self.font);
        let solid = spec.z[0].as_str();
        let mesh = spec.z.get(1).map(String::as_str);
        let (title, sub) = titles(table, spec, sl, font, &what(solid, mesh, font));
        let frame = Frame::open(root, font, self.page, &title, &sub, &[])?;
        let sz = frame.sz;
        let grid = self.grid(solid, mesh);
        let (b, missing) = self.box_and_missing(&grid, solid);
        let measure = |text: &str, size: f64| {
            root.estimate_text_size(text, &font.text(size, INK))
                .map_or((0.0, 0.0), |(w, h)| (f64::from(w), f64::from(h)))
        };
        let entries = legend_entries(solid, mesh, font);
        let note_size = sz.legend * 0.95;
        let notes = wrap(&self.notes(missing), f64::from(frame.w - 48), &|t: &str| {
            measure(t, note_size).0
        });
        let legend_h = frame.band_legend_height(&entries)?;
        // The first line 1.5 lines below the legend, the next 1.2 apart.
        let line_h = (sz.legend * 1.2).round() as i32;
        let note_h = match notes.len() {
            0 => 0,
            n => (sz.legend * 1.5).round() as i32 + line_h * (n as i32 - 1),
        };
        let band_h = legend_h + note_h + 12;
        let unit = unit_of(table, solid);
        let vlabel = match (solid, mesh) {
            (col::capsize_speed, Some(col::weave_speed)) => format!("speed ({unit})"),
            _ => column_label(solid, unit, font),
        };
        let names = [
            column_label(&spec.x, unit_of(table, &spec.x), font),
            vlabel,
            column_label(&spec.y, unit_of(table, &spec.y), font),
        ];
        let bar_name = column_label(solid, unit, font);
        let sizes = AxisSizes {
            tick: sz.tick,
            name: sz.desc,
        };
        let area = frame.above_band(band_h);
        let ((ax, ay), (aw, ah)) = (area.get_base_pixel(), area.dim_in_pixel());
        let rect = (
            f64::from(ax) + 12.0,
            f64::from(ay) + 8.0,
            f64::from(ax) + f64::from(aw) - 12.0,
            f64::from(ay) + f64::from(ah) - 8.0,
        );
        let names = names.each_ref().map(String::as_str);
        let lay = |v: &View| view::place(v, names, &bar_name, sizes, &measure);
        let (v, axes) = view::fit(b, rect, &lay);
        view::draw_walls(root, &v, &axes.ticks)?;
        let nodes = Nodes::in_view(sl.xs.len(), sl.ys.len(), &v);
        draw_shapes(root, &paint_list(&v, &grid, &nodes), MESH_WIDTH)?;
        view::draw_axes(root, font, &v, &axes)?;
        draw_colour_bar(root, font, &axes.bar)?;
        frame.draw_band_legend(&entries, band_h, 4)?;
        let note_style = font
            .text(note_size, NOTE)
            .pos(Pos::new(HPos::Left, VPos::Top));
        for (k, line) in notes.iter().enumerate() {
            let y = frame.h - note_h - 6 + line_h * k as i32;
            root.draw_text(line, &note_style, (24, y)).map_err(de)?;
        }
        Ok(())
    }
}

/// The mesh's width (layout pixels).
const MESH_WIDTH: f64 = 2.0;

/// `notes` joined by "; " into lines no wider than `max_w` by `width`, broken between notes where
/// they fit, else between words (a word wider than that on a line of its own).
fn wrap(notes: &[String], max_w: f64, width: &dyn Fn(&str) -> f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for n in notes {
        match lines.last_mut() {
            Some(l) if width(&format!("{l}; {n}")) <= max_w => {
                l.push_str("; ");
                l.push_str(n);
            }
            _ => {
                let mut line = String::new();
                for word in n.split(' ') {
                    let longer = if line.is_empty() {
                        word.to_string()
                    } else {
                        format!("{line} {word}")
                    };
                    if line.is_empty() || width(&longer) <= max_w {
                        line = longer;
                    } else {
                        lines.push(std::mem::replace(&mut line, word.to_string()));
                    }
                }
                lines.push(line);
            }
        }
    }
    lines
}

/// Draws the colour bar of the solid's height colours `bar` (placed by `view::place`): the strip,
/// outlined, its tick marks and labels, and its name.
fn draw_colour_bar<DB: Backend>(
    root: &DrawingArea<DB, Shift>,
    font: &Font,
    bar: &view::Bar,
) -> DrawResult {
    let (x0, top, x1, bottom) = bar.strip;
    // One band a layout pixel high, each reaching over the next (drawn after it), so that no seam
    // shows between them once anti-aliased.
    let n = ((bottom - top).ceil().max(1.0)) as usize;
    let step = (bottom - top) / n as f64;
    for k in 0..n {
        let y0 = top + k as f64 * step;
        let y1 = (y0 + 2.0 * step).min(bottom);
        let t = 1.0 - (k as f64 + 0.5) / n as f64;
        let band = vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
        root.draw(&Fine::polygon(band, height_colour(t)))
            .map_err(de)?;
    }
    let ring = vec![(x0, top), (x1, top), (x1, bottom), (x0, bottom), (x0, top)];
    root.draw(&Fine::path(ring, INK, 1.0)).map_err(de)?;
    for (_, label) in &bar.labels {
        let y = label.at.1;
        root.draw(&Fine::path(vec![(x1, y), (x1 + 5.0, y)], INK, 1.0))
            .map_err(de)?;
        label.draw(root, font)?;
    }
    for line in &bar.name {
        line.draw(root, font)?;
    }
    Ok(())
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

    /// The values drawn: of the solid's column and the mesh's, on the slice's grid.
    fn grid(&self, solid: &str, mesh: Option<&str>) -> Grid {
        let (nx, ny) = (self.slice.xs.len(), self.slice.ys.len());
        let values = |col: &str| {
            (0..nx * ny)
                .map(|k| self.val(col, k % nx, k / nx))
                .collect()
        };
        Grid {
            xs: self.slice.xs.clone(),
            ys: self.slice.ys.clone(),
            solid: values(solid),
            mesh: mesh.map(values),
        }
    }

    /// The chart's box: the parameters across and in depth, every finite value of the columns drawn
    /// up (with a 4 % margin, and no less than the speed range for speeds); and how many nodes of
    /// each column have no value.
    fn box_and_missing(&self, grid: &Grid, solid: &str) -> (Box3d, [usize; 2]) {
        let table = self.table;
        let (xs, ys) = (&grid.xs, &grid.ys);
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let mut missing = [0usize; 2];
        for (k, values) in std::iter::once(&grid.solid)
            .chain(grid.mesh.as_ref())
            .enumerate()
        {
            for &v in values {
                if v.is_finite() {
                    lo = lo.min(v);
                    hi = hi.max(v);
                } else {
                    missing[k] += 1;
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
            x: (xs[0], xs[xs.len() - 1]),
            y: (lo - pad, hi + pad),
            z: (ys[0], ys[ys.len() - 1]),
        };
        (b, missing)
    }

    /// The note on what is left out: the nodes without a value, per column.
    fn notes(&self, missing: [usize; 2]) -> Vec<String> {
        let n = self.slice.xs.len() * self.slice.ys.len();
        let names: Vec<String> = self.spec.z.iter().map(|c| c.replace('_', " ")).collect();
        let note =
            |what: &str, k: usize| format!("{what}: no value at {k} of {n} designs (left out)");
        match (names.as_slice(), missing) {
            ([a, b], [k, l]) if k == l && k > 0 => vec![note(&format!("{a} and {b}"), k)],
            _ => names
                .iter()
                .zip(missing)
                .filter(|&(_, k)| k > 0)
                .map(|(c, k)| note(c, k))
                .collect(),
        }
    }
}

/// The values a surface draws over the slice's grid, NaN where a node has none: the value of the
/// node (i, j) at `j * xs.len() + i`.
pub(super) struct Grid {
    /// The x values (across), ascending.
    pub(super) xs: Vec<f64>,
    /// The y values (in depth), ascending.
    pub(super) ys: Vec<f64>,
    /// The solid's column.
    pub(super) solid: Vec<f64>,
    /// The mesh's column, if one is drawn.
    pub(super) mesh: Option<Vec<f64>>,
}

/// A shape of the data: a cell of the solid or a segment of the mesh, in the picture's layout pixels.
#[derive(Debug, Clone)]
pub(super) enum Shape {
    /// The solid's cell from drawn node (a, b) to (a + 1, b + 1): its corners, its colour, and which
    /// of its edges (bottom, right, top, left) lie on a grid line drawn.
    Cell {
        /// Its corners.
        corners: [(f64, f64); 4],
        /// Its colour.
        colour: RGBColor,
        /// Its edges that carry a grid line.
        lines: [bool; 4],
    },
    /// The mesh's segment between two neighbouring drawn nodes.
    Segment {
        /// Its ends.
        ends: [(f64, f64); 2],
    },
}

/// The solid's cells and the mesh's segments in the order they are drawn: far to near, by the
/// [`View::floor_depth`] of a cell's centre and of a segment's middle. Every segment lies on an edge
/// of the drawn grid, between the cell in front of it and the cell behind: whatever hides a segment
/// (or a cell), on the line of sight from it to the reader, stands on cells nearer along the floor,
/// so it is drawn later. A mesh below the solid is therefore hidden by the cell in front of it, and
/// a mesh above it is drawn over the cell behind it, a segment crossing the solid at the point it
/// crosses (where its edge and the cell's edge meet on the picture), with no splitting needed.
/// No cell or segment spans a node without a value (see [`drawn_cells`], [`drawn_segments`]).
pub(super) fn paint_list(view: &View, grid: &Grid, nodes: &Nodes) -> Vec<Shape> {
    let (gx, gy) = (&nodes.x, &nodes.y);
    let (mx, my, kx, ky) = (gx.len(), gy.len(), nodes.kx, nodes.ky);
    let nx = grid.xs.len();
    let at = |values: &[f64], (i, j): (usize, usize)| (grid.xs[i], values[j * nx + i], grid.ys[j]);
    let mut keyed: Vec<(f64, Shape)> = Vec::new();
    let ok = |i: usize, j: usize| grid.solid[j * nx + i].is_finite();
    for (a, b) in drawn_cells(nodes, &ok) {
        let corner = [(a, b), (a + 1, b), (a + 1, b + 1), (a, b + 1)].map(|(a, b)| (gx[a], gy[b]));
        let pts = corner.map(|n| at(&grid.solid, n));
        let v = pts.map(|p| p.1);
        let c = cell_colour(&pts, &v, view.b);
        let centre = (
            0.25 * pts.iter().map(|p| p.0).sum::<f64>(),
            0.0,
            0.25 * pts.iter().map(|p| p.2).sum::<f64>(),
        );
        // The grid lines of the surface on this cell's edges: bottom, right, top, left.
        let lines = [
            b % ky == 0,
            (a + 1) % kx == 0 || a + 1 == mx - 1,
            (b + 1) % ky == 0 || b + 1 == my - 1,
            a % kx == 0,
        ];
        let shape = Shape::Cell {
            corners: pts.map(|p| view.at(p)),
            colour: c,
            lines,
        };
        keyed.push((view.floor_depth(centre), shape));
    }
    if let Some(mesh) = &grid.mesh {
        let ok = |i: usize, j: usize| mesh[j * nx + i].is_finite();
        for ends in drawn_segments(nodes, &ok) {
            let (p, q) = (at(mesh, ends[0]), at(mesh, ends[1]));
            let mid = (0.5 * (p.0 + q.0), 0.0, 0.5 * (p.2 + q.2));
            let shape = Shape::Segment {
                ends: [view.at(p), view.at(q)],
            };
            keyed.push((view.floor_depth(mid), shape));
        }
    }
    // Far to near; the sort is stable, and a cell and a segment of one depth never overlap.
    keyed.sort_by(|a, b| b.0.total_cmp(&a.0));
    keyed.into_iter().map(|(_, s)| s).collect()
}

/// Draws `shapes` in their order: a cell filled, outlined in its own colour (closing the hairline
/// seams between neighbours) and with its grid lines; a segment `mesh_w` px wide.
fn draw_shapes<DB: Backend>(
    root: &DrawingArea<DB, Shift>,
    shapes: &[Shape],
    mesh_w: f64,
) -> DrawResult {
    for s in shapes {
        match s {
            Shape::Cell {
                corners,
                colour,
                lines,
                ..
            } => {
                root.draw(&Fine::polygon(corners.to_vec(), *colour))
                    .map_err(de)?;
                let mut ring = corners.to_vec();
                ring.push(corners[0]);
                root.draw(&Fine::path(ring, *colour, 0.8)).map_err(de)?;
                let dark = style::darken(*colour, 0.35);
                for (k, on) in lines.iter().enumerate() {
                    if *on {
                        let edge = vec![corners[k], corners[(k + 1) % 4]];
                        root.draw(&Fine::path(edge, dark, 1.0)).map_err(de)?;
                    }
                }
            }
            Shape::Segment { ends } => {
                root.draw(&Fine::path(ends.to_vec(), WEAVE, mesh_w))
                    .map_err(de)?;
            }
        }
    }
    Ok(())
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

/// The nodes a surface is drawn on, and every how many of them a grid line runs.
pub(super) struct Nodes {
    /// The drawn nodes along x and along y.
    x: Vec<usize>,
    y: Vec<usize>,
    /// A grid line on every kx-th drawn node along x, every ky-th along y.
    kx: usize,
    ky: usize,
}

impl Nodes {
    /// The nodes of an `nx` × `ny` grid, grid lines on about [`GRID_LINES`] of them each way.
    #[cfg(test)]
    fn of(nx: usize, ny: usize) -> Nodes {
        Nodes::lined(nx, ny, (GRID_LINES, GRID_LINES))
    }

    /// The nodes of an `nx` × `ny` grid, grid lines on about `lines` of them along x and along y.
    fn lined(nx: usize, ny: usize, lines: (usize, usize)) -> Nodes {
        let x = drawn_nodes(nx);
        let y = drawn_nodes(ny);
        let kx = x.len().div_ceil(lines.0.max(1)).max(1);
        let ky = y.len().div_ceil(lines.1.max(1)).max(1);
        Nodes { x, y, kx, ky }
    }

    /// The nodes of an `nx` × `ny` grid drawn in `view`: grid lines on about [`GRID_LINES`] of them
    /// each way, fewer on a small picture, so that they stay [`GRID_GAP`] px apart or more.
    fn in_view(nx: usize, ny: usize, view: &View) -> Nodes {
        let b = view.b;
        let len = |p: P3, q: P3| {
            let (a, c) = (view.at(p), view.at(q));
            (c.0 - a.0).hypot(c.1 - a.1)
        };
        let fit = |l: f64| ((l / GRID_GAP) as usize).clamp(4, GRID_LINES);
        let lx = len((b.x.0, b.y.0, b.z.0), (b.x.1, b.y.0, b.z.0));
        let ly = len((b.x.1, b.y.0, b.z.0), (b.x.1, b.y.0, b.z.1));
        Nodes::lined(nx, ny, (fit(lx), fit(ly)))
    }
}

/// About how many grid lines a surface has each way, at most.
const GRID_LINES: usize = 24;

/// The least gap between a surface's grid lines (layout pixels) along the box's edges.
const GRID_GAP: f64 = 12.0;

/// The colour of a cell with corners `pts` and values `v` in the box `b`: lighter low, darker high,
/// so height reads without rotating; then shaded by a light from the upper left (Lambert, in
/// coordinates scaled to the box).
fn cell_colour(pts: &[P3; 4], v: &[f64], b: Box3d) -> RGBColor {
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
mod tests;
