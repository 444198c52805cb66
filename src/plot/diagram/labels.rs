//! The placement of the diagram's labels: each label is tried at its candidate spots, in order, and
//! put at the first whose box stays in the plotting area and overlaps no label placed before it and no
//! mark of the drawing (disks, arms, rims, hub crosses, the steer axis, arrows, dimension lines, each
//! as small boxes along it). Where every spot touches a mark, the first that touches no label and
//! the fewest marks is taken; the labels never overlap each other unless no candidate allows it.
//! Where no spot is inside the area (a small picture), the best is shifted into it.

use super::shapes::Boxed;

/// One placed label: its text and box (pixels).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Placed {
    pub(super) text: String,
    pub(super) bx: Boxed,
    /// How many marks its box covers (0 for a clean spot).
    pub(super) marks_hit: usize,
}

/// The labels placed so far and the marks they avoid.
pub(super) struct Placer {
    /// The plotting area (pixels) that labels stay within.
    pub(super) area: Boxed,
    marks: Vec<Boxed>,
    pub(super) placed: Vec<Placed>,
}

impl Placer {
    pub(super) fn new(area: Boxed) -> Placer {
        Placer {
            area,
            marks: Vec::new(),
            placed: Vec::new(),
        }
    }

    /// A mark: a box that labels avoid.
    pub(super) fn mark(&mut self, b: Boxed) {
        self.marks.push(b);
    }

    /// A line from `a` to `b` (pixels) as marks: boxes of half-side `r` every few pixels along it.
    pub(super) fn mark_line(&mut self, a: (i32, i32), b: (i32, i32), r: i32) {
        let (dx, dy) = (f64::from(b.0 - a.0), f64::from(b.1 - a.1));
        let n = (dx.hypot(dy) / 6.0).ceil().clamp(1.0, 2000.0) as i32;
        for k in 0..=n {
            let t = f64::from(k) / f64::from(n);
            let p = (a.0 + (t * dx).round() as i32, a.1 + (t * dy).round() as i32);
            self.marks.push(Boxed::around(p, r));
        }
    }

    /// A circle of radius `r` (pixels) around `c` as marks along its line.
    pub(super) fn mark_circle(&mut self, c: (i32, i32), r: f64, half: i32) {
        let n = ((r * std::f64::consts::TAU / 8.0).ceil() as usize).clamp(8, 720);
        for k in 0..n {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            let p = (
                c.0 + (r * a.cos()).round() as i32,
                c.1 - (r * a.sin()).round() as i32,
            );
            self.marks.push(Boxed::around(p, half));
        }
    }

    fn inside(&self, b: &Boxed) -> bool {
        b.x0 >= self.area.x0 && b.x1 <= self.area.x1 && b.y0 >= self.area.y0 && b.y1 <= self.area.y1
    }

    /// Places the label `text` whose box at a spot is `boxed(spot)`, at the best of `spots` (see the
    /// module documentation); returns the spot taken. Its box joins the placed labels.
    pub(super) fn place(
        &mut self,
        text: &str,
        spots: &[(i32, i32)],
        boxed: impl Fn((i32, i32)) -> Boxed,
    ) -> (i32, i32) {
        let score = |s: (i32, i32)| {
            let b = boxed(s);
            let labels = self.placed.iter().filter(|p| p.bx.overlaps(&b)).count();
            let marks = self.marks.iter().filter(|m| m.overlaps(&b)).count();
            // Outside the area is worst, then a label, then marks.
            (usize::from(!self.inside(&b)), labels, marks)
        };
        let mut best = spots[0];
        let mut best_score = score(best);
        for &s in &spots[1..] {
            if best_score == (0, 0, 0) {
                break;
            }
            let sc = score(s);
            if sc < best_score {
                best = s;
                best_score = sc;
            }
        }
        if best_score.0 > 0 {
            // No spot inside: the best one shifted into the area (where the label fits in it).
            let b = boxed(best);
            let shift = |lo: i32, hi: i32, a0: i32, a1: i32| {
                if lo < a0 {
                    a0 - lo
                } else if hi > a1 {
                    (a1 - hi).max(a0 - lo)
                } else {
                    0
                }
            };
            best.0 += shift(b.x0, b.x1, self.area.x0, self.area.x1);
            best.1 += shift(b.y0, b.y1, self.area.y0, self.area.y1);
            best_score = score(best);
        }
        self.placed.push(Placed {
            text: text.to_string(),
            bx: boxed(best),
            marks_hit: best_score.2,
        });
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_go_to_the_first_clear_spot() {
        let mut p = Placer::new(Boxed {
            x0: 0,
            y0: 0,
            x1: 100,
            y1: 100,
        });
        p.mark(Boxed::around((10, 10), 5));
        let b = |(x, y): (i32, i32)| Boxed {
            x0: x,
            y0: y,
            x1: x + 10,
            y1: y + 10,
        };
        // The first spot covers the mark, the second leaves the area, the third is clear.
        assert_eq!(p.place("a", &[(8, 8), (95, 50), (40, 40)], b), (40, 40));
        // Another label avoids the first one even where that means a mark.
        assert_eq!(p.place("b", &[(42, 42), (6, 6)], b), (6, 6));
        assert_eq!(p.placed[1].marks_hit, 1);
        // With no spot inside, the label is shifted into the area.
        assert_eq!(p.place("c", &[(95, 80)], b), (90, 80));
    }
}
