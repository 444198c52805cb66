//! The surface's tests: which nodes are drawn, which cells and segments are left out, the painter's
//! order of the solid and the mesh, the view's axes, and the SVG it writes.

use super::view::{self, AxisSizes, Rect, View};
use super::{Grid, Nodes, Shape, SurfaceFigure, paint_list};
use crate::plot::Format;
use crate::plot::Page;
use crate::plot::font::Font;
use crate::plot::frame::Box3d;
use crate::plot::study::{PlotKind, PlotSpec, ResultTable, Slice, Status, TableColumn};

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

/// A grid of `n` × `n` nodes over x in [0, 0.1] and y in [0.9, 1.3] with the solid `s(x, y)` and the
/// mesh `m(x, y)`.
fn grid(n: usize, s: &dyn Fn(f64, f64) -> f64, m: &dyn Fn(f64, f64) -> f64) -> Grid {
    let xs: Vec<f64> = (0..n).map(|i| 0.1 * i as f64 / (n - 1) as f64).collect();
    let ys: Vec<f64> = (0..n)
        .map(|j| 0.9 + 0.4 * j as f64 / (n - 1) as f64)
        .collect();
    let at = |f: &dyn Fn(f64, f64) -> f64| {
        (0..n * n)
            .map(|k| f(xs[k % n], ys[k / n]))
            .collect::<Vec<f64>>()
    };
    Grid {
        solid: at(s),
        mesh: Some(at(m)),
        xs: xs.clone(),
        ys: ys.clone(),
    }
}

/// The box of a grid: its x and y, and its values (solid and mesh) up, as the figure's (padded 4 %).
fn box_of(g: &Grid) -> Box3d {
    let all = g.solid.iter().chain(g.mesh.iter().flatten());
    let lo = all.clone().copied().fold(f64::INFINITY, f64::min);
    let hi = all.copied().fold(f64::NEG_INFINITY, f64::max);
    let pad = 0.04 * (hi - lo);
    Box3d {
        x: (g.xs[0], *g.xs.last().unwrap()),
        y: (lo - pad, hi + pad),
        z: (g.ys[0], *g.ys.last().unwrap()),
    }
}

/// A text measured as DejaVu Sans nearly is: 0.6 of its size a character wide, 1.2 high.
fn measure(text: &str, size: f64) -> (f64, f64) {
    (0.6 * size * text.chars().count() as f64, 1.2 * size)
}

const SIZES: AxisSizes = AxisSizes {
    tick: 17.0,
    name: 20.0,
};

/// The view of `b` fitted into a 1200 × 800 picture, with its axes.
fn fitted(b: Box3d) -> (View, view::Axes) {
    let names = ["trail (m)", "speed (m/s)", "wheelbase (m)"];
    let lay = |v: &View| view::place(v, names, "capsize speed (m/s)", SIZES, &measure);
    view::fit(b, (0.0, 0.0, 1200.0, 800.0), &lay)
}

/// Whether `p` lies inside the polygon `poly`, and how far from its nearest edge (pixels).
fn inside(poly: &[(f64, f64)], p: (f64, f64)) -> (bool, f64) {
    let mut odd = false;
    let mut near = f64::INFINITY;
    for k in 0..poly.len() {
        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
        if (a.1 > p.1) != (b.1 > p.1) && p.0 < a.0 + (p.1 - a.1) / (b.1 - a.1) * (b.0 - a.0) {
            odd = !odd;
        }
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let t = (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / (dx * dx + dy * dy).max(1e-12))
            .clamp(0.0, 1.0);
        near = near.min((p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy));
    }
    (odd, near)
}

/// For each segment of `shapes` (by index) and its middle, the indices of the cells whose polygon
/// holds the middle well inside (more than 1.5 px from their edges); a middle within 1.5 px of a
/// cell's edge is left out.
fn covering(shapes: &[(usize, &[(f64, f64)])], p: (f64, f64)) -> Option<Vec<usize>> {
    let mut out = Vec::new();
    for &(k, poly) in shapes {
        let (is_in, near) = inside(poly, p);
        if near <= 1.5 {
            return None;
        }
        if is_in {
            out.push(k);
        }
    }
    Some(out)
}

/// Shapes of a paint list by their index in it: cells (corners), segments (ends).
type Cells = Vec<(usize, Vec<(f64, f64)>)>;
type Segments = Vec<(usize, [(f64, f64); 2])>;

/// The cells and segments of a paint list.
fn split(shapes: &[Shape]) -> (Cells, Segments) {
    let mut cells = Vec::new();
    let mut segments = Vec::new();
    for (k, s) in shapes.iter().enumerate() {
        match s {
            Shape::Cell { corners, .. } => cells.push((k, corners.to_vec())),
            Shape::Segment { ends } => segments.push((k, *ends)),
        }
    }
    (cells, segments)
}

/// The solid: a plane rising with x and y, facing the reader.
fn plane(x: f64, y: f64) -> f64 {
    4.0 + 30.0 * x + 2.0 * (y - 0.9)
}

/// Where the mesh lies wholly below the solid, every cell that covers a segment on the picture is
/// drawn after it; where it lies wholly above, before it. Both happen (the test sees covered
/// segments).
#[test]
fn the_solid_covers_the_mesh_below_it_and_the_mesh_above_it_covers_the_solid() {
    for (above, dz) in [(false, -1.5), (true, 1.5)] {
        let g = grid(15, &plane, &|x, y| plane(x, y) + dz);
        let (v, _) = fitted(box_of(&g));
        let shapes = paint_list(&v, &g, &Nodes::of(15, 15));
        let (cells, segments) = split(&shapes);
        let polys: Vec<(usize, &[(f64, f64)])> =
            cells.iter().map(|(k, c)| (*k, c.as_slice())).collect();
        assert_eq!(cells.len(), 14 * 14);
        let mut covered = 0;
        for (k, [a, b]) in &segments {
            let mid = (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1));
            let Some(over) = covering(&polys, mid) else {
                continue;
            };
            assert!(
                over.len() <= 1,
                "a plane facing the reader folds over itself"
            );
            for c in over {
                covered += 1;
                if above {
                    assert!(
                        c < *k,
                        "the cell {c} under the mesh is drawn after its segment {k}"
                    );
                } else {
                    assert!(
                        c > *k,
                        "the segment {k} below the solid is drawn after its cell {c}"
                    );
                }
            }
        }
        assert!(covered > 50, "{covered}");
    }
}

/// A mesh that crosses the solid (below it at small x, above at large x): every point along every
/// segment (but within 0.1 of the crossing) is hidden on the picture exactly when it lies below the
/// solid where the solid is drawn over it, without splitting the segments at the crossing.
#[test]
fn a_mesh_crossing_the_solid_shows_only_where_it_is_above() {
    let n = 13;
    let m = |x: f64, y: f64| plane(x, y) + 40.0 * (x - 0.05);
    let g = grid(n, &plane, &m);
    let (v, _) = fitted(box_of(&g));
    let shapes = paint_list(&v, &g, &Nodes::of(n, n));
    let (cells, segments) = split(&shapes);
    let polys: Vec<(usize, &[(f64, f64)])> =
        cells.iter().map(|(k, c)| (*k, c.as_slice())).collect();
    // The grid node of each drawn mesh point, by its place on the picture.
    let mut node_at = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let p = (g.xs[i], m(g.xs[i], g.ys[j]), g.ys[j]);
            node_at.push((v.at(p), (g.xs[i], g.ys[j])));
        }
    }
    let node = |p: (f64, f64)| node_at.iter().find(|(q, _)| *q == p).unwrap().1;
    let (mut hidden, mut shown) = (0, 0);
    for (k, [a, b]) in &segments {
        let (pa, pb) = (node(*a), node(*b));
        for t in [0.2, 0.5, 0.8] {
            let (x, y) = (pa.0 + t * (pb.0 - pa.0), pa.1 + t * (pb.1 - pa.1));
            let gap = m(x, y) - plane(x, y);
            if gap.abs() < 0.1 {
                continue;
            }
            let p = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            let Some(over) = covering(&polys, p) else {
                continue;
            };
            // Drawn over by a later cell: hidden.
            let painted_over = over.iter().any(|c| c > k);
            // Really hidden: below the solid (a plane facing the reader), where the solid is drawn.
            let below = gap < 0.0 && !over.is_empty();
            assert_eq!(
                painted_over, below,
                "segment {k} at {t}: gap {gap}, cells {over:?}"
            );
            if below {
                hidden += 1;
            } else {
                shown += 1;
            }
        }
    }
    assert!(hidden > 20 && shown > 20, "{hidden} {shown}");
}

/// The axes read as a reader expects: x's tick values increase to the right along the front, the
/// depth axis's to the right and away (up the picture), the vertical axis's up; and the three
/// axes' labels do not overlap.
#[test]
fn the_axes_increase_left_to_right_and_up() {
    let g = grid(9, &plane, &|x, y| plane(x, y) - 1.0);
    let (v, axes) = fitted(box_of(&g));
    let [x, up, depth] = &axes.labels;
    assert!(x.len() >= 3 && up.len() >= 3 && depth.len() >= 3);
    for w in x.windows(2) {
        assert!(
            w[1].0 > w[0].0 && w[1].1.at.0 > w[0].1.at.0,
            "x: {} {}",
            w[0].0,
            w[1].0
        );
    }
    for w in depth.windows(2) {
        assert!(w[1].0 > w[0].0 && w[1].1.at.0 > w[0].1.at.0 && w[1].1.at.1 < w[0].1.at.1);
    }
    for w in up.windows(2) {
        assert!(w[1].0 > w[0].0 && w[1].1.at.1 < w[0].1.at.1);
    }
    // The ticks stand at their values: x's on the front edge, where the data's x is.
    let b = v.b;
    for (t, label) in x {
        let p = v.at((*t, b.y.0, b.z.0));
        assert!(
            label.at.0 < p.0 && label.at.1 > p.1,
            "beyond the tick, below and left"
        );
    }
    let rects: Vec<Rect> = axes
        .labels
        .iter()
        .flatten()
        .map(|(_, t)| t.rect())
        .chain(axes.bar.labels.iter().map(|(_, t)| t.rect()))
        .chain(
            axes.names
                .iter()
                .chain(&axes.bar.name)
                .map(view::Text::rect),
        )
        .collect();
    for (i, a) in rects.iter().enumerate() {
        for c in &rects[i + 1..] {
            let apart = a.2 <= c.0 || c.2 <= a.0 || a.3 <= c.1 || c.3 <= a.1;
            assert!(apart, "{a:?} {c:?}");
        }
    }
    // The colour bar stands beside the box: right of its right edge, within a tick label's width,
    // level with its right vertical edge, its ticks at their heights there.
    let (e, strip) = (v.extent(), axes.bar.strip);
    assert!(
        strip.0 > e.2 && strip.0 < e.2 + 5.0 * SIZES.tick,
        "{strip:?} {e:?}"
    );
    let (top, floor) = (v.at((b.x.1, b.y.1, b.z.1)), v.at((b.x.1, b.y.0, b.z.1)));
    assert!((strip.1 - top.1).abs() < 1e-9 && (strip.3 - floor.1).abs() < 1e-9);
    for (t, label) in &axes.bar.labels {
        let at = v.at((b.x.1, *t, b.z.1));
        assert!((label.at.1 - at.1).abs() < 1e-9, "{t}");
    }
    // Its name reads along it; on a short bar, on two lines, the unit on the second.
    let names: Vec<&str> = axes.bar.name.iter().map(|t| t.text.as_str()).collect();
    assert_eq!(names, ["capsize speed (m/s)"]);
    let big = AxisSizes {
        tick: 17.0,
        name: 60.0,
    };
    let short = view::place(&v, ["x", "y", "z"], "capsize speed (m/s)", big, &measure);
    let names: Vec<&str> = short.bar.name.iter().map(|t| t.text.as_str()).collect();
    assert_eq!(names, ["capsize speed", "(m/s)"]);
}

/// A table of a surface over trail (x) and wheelbase (y), its capsize speed `s` and weave speed `m`.
fn table(
    n: usize,
    s: &dyn Fn(f64, f64) -> f64,
    m: &dyn Fn(f64, f64) -> f64,
) -> (ResultTable, Slice) {
    let g = grid(n, s, m);
    let col = |name: &str, unit: &str, param: bool, values: Vec<f64>| TableColumn {
        name: name.into(),
        unit: unit.into(),
        param,
        values,
    };
    let xs: Vec<f64> = (0..n * n).map(|k| g.xs[k % n]).collect();
    let ys: Vec<f64> = (0..n * n).map(|k| g.ys[k / n]).collect();
    let t = ResultTable {
        name: "synthetic".into(),
        speeds: Some((0.0, 10.0)),
        columns: vec![
            col("trail", "m", true, xs),
            col("wheelbase", "m", true, ys),
            col("capsize_speed", "m/s", false, g.solid.clone()),
            col("weave_speed", "m/s", false, g.mesh.clone().unwrap()),
        ],
        status: vec![Status::Ok; n * n],
        ..ResultTable::default()
    };
    let slice = Slice {
        xs: g.xs.clone(),
        ys: g.ys.clone(),
        rows: (0..n * n).map(Some).collect(),
    };
    (t, slice)
}

fn spec() -> PlotSpec {
    PlotSpec {
        kind: PlotKind::Surface,
        x: "trail".into(),
        y: "wheelbase".into(),
        z: vec!["capsize_speed".into(), "weave_speed".into()],
        group: None,
        levels: None,
        colormap: None,
        at: Vec::new(),
        name: "t".into(),
        title: None,
        look: Default::default(),
        formats: vec![Format::Svg],
    }
}

/// The SVG of the surface of `s` (solid) and `m` (mesh) on a 1200 × 900 screen page.
fn svg(n: usize, s: &dyn Fn(f64, f64) -> f64, m: &dyn Fn(f64, f64) -> f64) -> String {
    let (t, slice) = table(n, s, m);
    let spec = spec();
    let font = Font::load(None).unwrap();
    let page = Page::screen((1200, 900));
    let fig = SurfaceFigure {
        table: &t,
        spec: &spec,
        slice: &slice,
        font: &font,
        page: &page,
    };
    crate::plot::scene(&fig, &page).unwrap()
}

/// The numbers of an SVG element's `points`.
fn points(line: &str) -> Vec<(f64, f64)> {
    let Some(at) = line.find("points=\"") else {
        return Vec::new();
    };
    let rest = &line[at + 8..];
    rest[..rest.find('"').unwrap()]
        .split(' ')
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

/// In the SVG itself: the mesh's segments (weave blue, 2 px) and the solid's cells (polygons in
/// the solid's colours) are interleaved in the painter's order: a segment below the solid comes
/// before the cell that covers it, a segment above it after the cell under it; and the data's
/// coordinates are not rounded to whole pixels.
#[test]
fn the_svg_draws_the_solid_and_the_mesh_in_the_painters_order_unrounded() {
    let weave = format!(
        "stroke=\"#{:02X}{:02X}{:02X}\" stroke-width=\"2\"",
        crate::plot::style::WEAVE.0,
        crate::plot::style::WEAVE.1,
        crate::plot::style::WEAVE.2
    );
    let wall = format!(
        "fill=\"#{:02X}{:02X}{:02X}\"",
        crate::plot::style::GRID_LIGHT.0,
        crate::plot::style::GRID_LIGHT.1,
        crate::plot::style::GRID_LIGHT.2
    );
    for (above, dz) in [(false, -1.5), (true, 1.5)] {
        let doc = svg(12, &plane, &|x, y| plane(x, y) + dz);
        let mut cells: Vec<(usize, Vec<(f64, f64)>)> = Vec::new();
        let mut segments = Vec::new();
        for (k, line) in doc.lines().enumerate() {
            let pts = points(line);
            if line.starts_with("<polygon") && !line.contains(&wall) && pts.len() == 4 {
                cells.push((k, pts));
            } else if line.starts_with("<polyline")
                && line.contains(&weave)
                && pts.len() == 2
                // (Not the legend's line, in the band at the bottom.)
                && pts.iter().all(|p| p.1 < 800.0)
            {
                segments.push((k, [pts[0], pts[1]]));
            }
        }
        // The colour bar's bands are polygons too, right of the box: no segment lies over them.
        assert_eq!(segments.len(), 2 * 11 * 12, "every mesh segment drawn");
        let polys: Vec<(usize, &[(f64, f64)])> =
            cells.iter().map(|(k, c)| (*k, c.as_slice())).collect();
        let mut covered = 0;
        for (k, [a, b]) in &segments {
            let mid = (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1));
            for c in covering(&polys, mid).unwrap_or_default() {
                covered += 1;
                assert_eq!(c < *k, above, "line {k}, cell at line {c}");
            }
        }
        assert!(covered > 30, "{covered}");
        let fractional = cells
            .iter()
            .flat_map(|(_, c)| c)
            .filter(|p| p.0.fract() != 0.0 || p.1.fract() != 0.0)
            .count();
        assert!(
            fractional > cells.len(),
            "{fractional} of {} cells' corners",
            cells.len()
        );
    }
}

/// The notes are wrapped to the width given, joined by "; " while they fit.
#[test]
fn notes_wrap_at_the_width() {
    let notes = ["aaaa".to_string(), "bb".to_string(), "cccccc".to_string()];
    let w = |s: &str| s.chars().count() as f64;
    assert_eq!(super::wrap(&notes, 10.0, &w), vec!["aaaa; bb", "cccccc"]);
    assert_eq!(super::wrap(&notes, 100.0, &w), vec!["aaaa; bb; cccccc"]);
    assert_eq!(super::wrap(&notes, 3.0, &w), vec!["aaaa", "bb", "cccccc"]);
    // A note too long for a line breaks between words.
    let long = ["capsize speed: no value at 3 of 9 designs".to_string()];
    assert_eq!(
        super::wrap(&long, 20.0, &w),
        vec!["capsize speed: no", "value at 3 of 9", "designs"]
    );
}
