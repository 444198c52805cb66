//! The names of the modes written on their curves ("weave", "capsize", "castor", …), each placed
//! beside a point of its curve where the text box is clearest of every curve, line and other label.

use crate::eigen::Mode;

/// A box in pixels: left, top, width, height.
pub(super) type Rect = (f64, f64, f64, f64);

/// What a label must keep clear of, as points (pixels) along every curve and line.
pub(super) struct Obstacles {
    pts: Vec<(f64, f64)>,
}

impl Obstacles {
    /// No obstacle yet.
    pub(super) fn new() -> Self {
        Obstacles { pts: Vec::new() }
    }

    /// Adds the polyline `line`, sampled every 3 px.
    pub(super) fn add_line(&mut self, line: &[(f64, f64)]) {
        if let [p] = line {
            self.pts.push(*p);
        }
        for s in line.windows(2) {
            let (a, b) = (s[0], s[1]);
            let n = ((b.0 - a.0).hypot(b.1 - a.1) / 3.0)
                .ceil()
                .clamp(1.0, 2000.0) as usize;
            for i in 0..=n {
                let t = i as f64 / n as f64;
                self.pts
                    .push((a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t));
            }
        }
    }

    /// The distance (px) from the box `r` to the nearest obstacle, at most `cap`.
    fn clearance(&self, r: Rect, cap: f64) -> f64 {
        let mut d = cap;
        for &(x, y) in &self.pts {
            let dx = (r.0 - x).max(x - (r.0 + r.2)).max(0.0);
            let dy = (r.1 - y).max(y - (r.1 + r.3)).max(0.0);
            d = d.min(dx.hypot(dy));
            if d == 0.0 {
                break;
            }
        }
        d
    }
}

/// One mode's curve to be labelled: its polylines (pixels) and the label's size (px).
pub(super) struct Wanted {
    pub(super) mode: Mode,
    pub(super) lines: Vec<Vec<(f64, f64)>>,
    pub(super) size: (f64, f64),
}

/// Places a label for each of `wanted` (in order) inside `area`, `offset` px beside a point of its
/// curve, where its box is clearest of `obstacles` and of the labels placed before it. Returns each
/// mode's box; a mode none of whose boxes fits inside `area` gets none.
pub(super) fn place(
    wanted: &[Wanted],
    obstacles: &Obstacles,
    area: Rect,
    offset: f64,
) -> Vec<(Mode, Rect)> {
    let mut placed: Vec<(Mode, Rect)> = Vec::new();
    let cap = 3.0 * offset + 6.0;
    for w in wanted {
        let (tw, th) = w.size;
        // The curve's middle along the speed axis: labels prefer it (JBike6 and the benchmark
        // paper label a curve mid-way).
        let xs = w.lines.iter().flatten().map(|p| p.0);
        let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        let mid = 0.5 * (x0 + x1);
        let mut best: Option<(f64, Rect)> = None;
        for &(x, y) in w.lines.iter().flatten() {
            for r in [
                (x - tw / 2.0, y - offset - th, tw, th),
                (x - tw / 2.0, y + offset, tw, th),
                (x + offset, y - offset - th, tw, th),
                (x - offset - tw, y + offset, tw, th),
            ] {
                let fits = r.0 >= area.0 + 2.0
                    && r.1 >= area.1 + 2.0
                    && r.0 + r.2 <= area.0 + area.2 - 2.0
                    && r.1 + r.3 <= area.1 + area.3 - 2.0;
                if !fits || placed.iter().any(|(_, p)| overlap(*p, r, offset)) {
                    continue;
                }
                let clear = obstacles.clearance(r, cap);
                let score = clear - 4.0 * (x - mid).abs() / area.2.max(1.0);
                if best.is_none_or(|(s, _)| score > s) {
                    best = Some((score, r));
                }
            }
        }
        if let Some((_, r)) = best {
            placed.push((w.mode, r));
        }
    }
    placed
}

/// Whether the boxes come within `pad` px of each other.
fn overlap(a: Rect, b: Rect, pad: f64) -> bool {
    a.0 < b.0 + b.2 + pad && b.0 < a.0 + a.2 + pad && a.1 < b.1 + b.3 + pad && b.1 < a.1 + a.3 + pad
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_keep_clear_of_other_curves_and_each_other() {
        // Two horizontal curves 40 px apart, a third one crossing the right half.
        let a: Vec<(f64, f64)> = (0..=100).map(|i| (f64::from(i) * 5.0, 100.0)).collect();
        let b: Vec<(f64, f64)> = (0..=100).map(|i| (f64::from(i) * 5.0, 140.0)).collect();
        let mut obs = Obstacles::new();
        obs.add_line(&a);
        obs.add_line(&b);
        obs.add_line(&[(250.0, 0.0), (500.0, 300.0)]);
        let wanted = [
            Wanted {
                mode: Mode::Weave,
                lines: vec![a],
                size: (60.0, 16.0),
            },
            Wanted {
                mode: Mode::Capsize,
                lines: vec![b],
                size: (70.0, 16.0),
            },
        ];
        let placed = place(&wanted, &obs, (0.0, 0.0, 500.0, 300.0), 5.0);
        assert_eq!(placed.len(), 2);
        for (_, r) in &placed {
            assert!(obs.clearance(*r, 100.0) >= 4.0, "{r:?}");
        }
        assert!(!overlap(placed[0].1, placed[1].1, 0.0));
    }
}
