//! Contour lines of a function sampled on a rectangular grid (marching squares), and round contour
//! levels.
//!
//! The grid has nodes (xs[i], ys[j]) with values z(i, j); a cell with a corner that is not finite is
//! skipped, so contours stop at missing data instead of bending towards it. Along each cell edge the
//! crossing point is interpolated linearly; the two ambiguous saddle cases are resolved by the mean of
//! the four corners. The segments are joined into polylines (open, or closed with the first point
//! repeated).

/// The contour polylines of `z` at `level` over the grid `xs` × `ys` (both ascending); `z(i, j)` is
/// the value at (`xs[i]`, `ys[j]`).
pub fn contour(
    xs: &[f64],
    ys: &[f64],
    z: &dyn Fn(usize, usize) -> f64,
    level: f64,
) -> Vec<Vec<(f64, f64)>> {
    let (nx, ny) = (xs.len(), ys.len());
    if nx < 2 || ny < 2 {
        return Vec::new();
    }
    // Crossing points are identified by the edge they lie on, so joining is exact.
    // Edge keys: horizontal edge (i, j)-(i+1, j) is (0, i, j); vertical (i, j)-(i, j+1) is (1, i, j).
    type Key = (u8, usize, usize);
    let point = |k: Key| -> (f64, f64) {
        let (a, b, (x0, y0), (x1, y1)) = match k.0 {
            0 => (
                z(k.1, k.2),
                z(k.1 + 1, k.2),
                (xs[k.1], ys[k.2]),
                (xs[k.1 + 1], ys[k.2]),
            ),
            _ => (
                z(k.1, k.2),
                z(k.1, k.2 + 1),
                (xs[k.1], ys[k.2]),
                (xs[k.1], ys[k.2 + 1]),
            ),
        };
        let t = if a == b {
            0.5
        } else {
            ((level - a) / (b - a)).clamp(0.0, 1.0)
        };
        (x0 + t * (x1 - x0), y0 + t * (y1 - y0))
    };
    let mut segs: Vec<(Key, Key)> = Vec::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let c = [z(i, j), z(i + 1, j), z(i + 1, j + 1), z(i, j + 1)];
            if c.iter().any(|v| !v.is_finite()) {
                continue;
            }
            let above = |v: f64| v >= level;
            let code = usize::from(above(c[0]))
                | usize::from(above(c[1])) << 1
                | usize::from(above(c[2])) << 2
                | usize::from(above(c[3])) << 3;
            let bottom: Key = (0, i, j);
            let right: Key = (1, i + 1, j);
            let top: Key = (0, i, j + 1);
            let left: Key = (1, i, j);
            let centre_above = above(0.25 * (c[0] + c[1] + c[2] + c[3]));
            match code {
                0 | 15 => {}
                1 | 14 => segs.push((left, bottom)),
                2 | 13 => segs.push((bottom, right)),
                3 | 12 => segs.push((left, right)),
                4 | 11 => segs.push((right, top)),
                6 | 9 => segs.push((bottom, top)),
                7 | 8 => segs.push((left, top)),
                5 => {
                    // Corners 0 and 2 above.
                    if centre_above {
                        segs.push((left, top));
                        segs.push((bottom, right));
                    } else {
                        segs.push((left, bottom));
                        segs.push((right, top));
                    }
                }
                10 => {
                    // Corners 1 and 3 above.
                    if centre_above {
                        segs.push((left, bottom));
                        segs.push((right, top));
                    } else {
                        segs.push((left, top));
                        segs.push((bottom, right));
                    }
                }
                _ => {}
            }
        }
    }
    // Join the segments at shared edge points.
    use std::collections::HashMap;
    let mut at: HashMap<Key, Vec<usize>> = HashMap::new();
    for (n, (a, b)) in segs.iter().enumerate() {
        at.entry(*a).or_default().push(n);
        at.entry(*b).or_default().push(n);
    }
    let mut used = vec![false; segs.len()];
    let mut lines = Vec::new();
    // Open lines first start at an end used once, then the rest are loops.
    let mut starts: Vec<usize> = (0..segs.len())
        .filter(|&n| at[&segs[n].0].len() == 1 || at[&segs[n].1].len() == 1)
        .collect();
    starts.extend(0..segs.len());
    for s in starts {
        if used[s] {
            continue;
        }
        used[s] = true;
        let (a, b) = segs[s];
        // Orient so the line starts at a free end when there is one.
        let (first, mut cur) = if at[&b].len() == 1 && at[&a].len() != 1 {
            (b, a)
        } else {
            (a, b)
        };
        let mut keys = vec![first, cur];
        loop {
            let next = at[&cur].iter().copied().find(|&n| !used[n]);
            let Some(n) = next else { break };
            used[n] = true;
            let (p, q) = segs[n];
            cur = if p == cur { q } else { p };
            keys.push(cur);
        }
        lines.push(keys.into_iter().map(point).collect());
    }
    lines
}

/// Round contour levels strictly inside (lo, hi): multiples of 1, 2 or 5 × 10ᵏ, about `target` of them.
pub fn levels(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite() && hi > lo) || target == 0 {
        return Vec::new();
    }
    let raw = (hi - lo) / target as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .map(|k| k * mag)
        .find(|s| (hi - lo) / s <= target as f64 + 0.5)
        .unwrap_or(10.0 * mag);
    let mut out = Vec::new();
    let mut k = (lo / step).floor() as i64;
    loop {
        let v = k as f64 * step;
        if v >= hi {
            break;
        }
        if v > lo {
            // Clean the rounding of k × step.
            let v = (v / step).round() * step;
            out.push(if v.abs() < step * 1e-9 { 0.0 } else { v });
        }
        k += 1;
        if out.len() > 4 * target + 4 {
            break;
        }
    }
    out
}

/// A signed field whose 0-contour is the edge of a region given by a positive quantity (the stable
/// width), for [`contour`]: `w(i, j)` is `Some(v)` at a node with a design (`v > 0` inside the
/// region, anything else outside) and `None` without one (NaN, the contour stops there). Inside, the
/// field is `v`; at an outside node beside the region it is chosen so that along each edge to an
/// inside neighbour the linear interpolation crosses 0 where `v`, extrapolated from that neighbour and
/// the next node inwards, reaches 0 (clamped to the edge's middle 80 %; the middle when there is no
/// next node inside), averaged over its inside neighbours; farther outside it is −1 (no crossing).
/// So the outline follows the field the other contours are drawn from, not the cells' staircase, and
/// stays within half a cell of the cell edges between inside and outside.
pub fn edge_field(nx: usize, ny: usize, w: &dyn Fn(usize, usize) -> Option<f64>) -> Vec<f64> {
    let inside = |i: i64, j: i64| -> Option<f64> {
        if i < 0 || j < 0 || i >= nx as i64 || j >= ny as i64 {
            return None;
        }
        w(i as usize, j as usize).filter(|v| v.is_finite() && *v > 0.0)
    };
    let mut out = vec![f64::NAN; nx * ny];
    for j in 0..ny {
        for i in 0..nx {
            if w(i, j).is_none() {
                continue;
            }
            let (ii, jj) = (i as i64, j as i64);
            if let Some(v) = inside(ii, jj) {
                out[j * nx + i] = v;
                continue;
            }
            let mut sum = 0.0;
            let mut n = 0.0;
            for (di, dj) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                let Some(wa) = inside(ii + di, jj + dj) else {
                    continue;
                };
                // The crossing at t (0: the inside node, 1: this one) along the edge.
                let t = match inside(ii + 2 * di, jj + 2 * dj) {
                    Some(wa2) if wa2 > wa => (wa / (wa2 - wa)).clamp(0.1, 0.9),
                    _ => 0.5,
                };
                sum += wa * (1.0 - 1.0 / t);
                n += 1.0;
            }
            out[j * nx + i] = if n > 0.0 { sum / n } else { -1.0 };
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_circle_is_one_closed_line_near_the_radius() {
        let xs: Vec<f64> = (0..41).map(|i| -1.0 + 0.05 * f64::from(i)).collect();
        let ys = xs.clone();
        let z = |i: usize, j: usize| xs[i].hypot(ys[j]);
        let lines = contour(&xs, &ys, &z, 0.5);
        assert_eq!(lines.len(), 1);
        let l = &lines[0];
        assert_eq!(l.first(), l.last(), "closed");
        for &(x, y) in l {
            assert!((x.hypot(y) - 0.5).abs() < 0.01, "{x} {y}");
        }
    }

    #[test]
    fn missing_values_cut_lines_and_a_plane_gives_a_straight_line() {
        let xs = [0.0, 1.0, 2.0, 3.0];
        let ys = [0.0, 1.0, 2.0];
        // z = x: the level 1.5 is the line x = 1.5.
        let lines = contour(&xs, &ys, &|i, _| xs[i], 1.5);
        assert_eq!(lines.len(), 1);
        assert!(lines[0].iter().all(|p| (p.0 - 1.5).abs() < 1e-12));
        assert_eq!(lines[0].len(), 3);
        // A NaN in the middle row cuts the line in two.
        let z = |i: usize, j: usize| if j == 1 && i == 2 { f64::NAN } else { xs[i] };
        let lines = contour(&xs, &ys, &z, 1.5);
        assert!(lines.iter().map(Vec::len).sum::<usize>() <= 2, "{lines:?}");
    }

    #[test]
    fn levels_are_round_and_inside() {
        assert_eq!(levels(0.0, 10.0, 5), vec![2.0, 4.0, 6.0, 8.0]);
        assert_eq!(levels(3.2, 7.9, 5), vec![4.0, 5.0, 6.0, 7.0]);
        let l = levels(0.013, 0.087, 4);
        assert!(l.iter().all(|&v| v > 0.013 && v < 0.087), "{l:?}");
        assert!(levels(1.0, 1.0, 5).is_empty());
        assert!(levels(f64::NAN, 1.0, 5).is_empty());
    }

    #[test]
    fn the_edge_of_a_region_is_smooth_and_within_half_a_cell_of_the_cell_edges() {
        // A disc of radius 0.63 on a grid of step 0.1: the width 0.63 − r inside, 0 outside.
        let xs: Vec<f64> = (0..21).map(|i| -1.0 + 0.1 * f64::from(i)).collect();
        let ys = xs.clone();
        let w = |i: usize, j: usize| Some((0.63 - xs[i].hypot(ys[j])).max(0.0));
        let f = edge_field(21, 21, &w);
        let lines = contour(&xs, &ys, &|i, j| f[j * 21 + i], 0.0);
        assert_eq!(lines.len(), 1);
        // The inside/outside cell edges: midpoints of the edges between an inside and an outside node.
        let inside = |i: usize, j: usize| w(i, j).unwrap() > 0.0;
        let mut mids = Vec::new();
        for j in 0..21 {
            for i in 0..21 {
                if i + 1 < 21 && inside(i, j) != inside(i + 1, j) {
                    mids.push((0.5 * (xs[i] + xs[i + 1]), ys[j]));
                }
                if j + 1 < 21 && inside(i, j) != inside(i, j + 1) {
                    mids.push((xs[i], 0.5 * (ys[j] + ys[j + 1])));
                }
            }
        }
        for &(x, y) in &lines[0] {
            let d = mids
                .iter()
                .map(|m| (m.0 - x).hypot(m.1 - y))
                .fold(f64::INFINITY, f64::min);
            assert!(d <= 0.05 + 1e-12, "({x}, {y}) is {d} from the cell edges");
            // And close to the true circle: the extrapolation follows the field.
            assert!((x.hypot(y) - 0.63).abs() < 0.03, "({x}, {y})");
        }
    }
}
