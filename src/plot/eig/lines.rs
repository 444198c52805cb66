//! The eigenvalues as lines: the branches of one bike's eigenvalues in a view ([`branches`]: joined
//! along speed where the same branch continues, broken at a gap in the speeds, where a value leaves
//! the view and at a jump), their ends joined to the double roots they meet, drawn in a bike's line
//! style ([`Dash`]), with markers at the samples where they are sparse or asked for.

use super::super::canvas::Fine;
use super::super::marks::{self, Pen};
use super::super::style;
use super::super::{DrawResult, de};
use super::data::Pt;
use crate::eigen::Mode;
use crate::plot::Backend;
use plotters::coord::Shift;
use plotters::prelude::*;

/// One branch of a view: consecutive speeds of one mode, one sign of Im λ, one member.
#[derive(Debug, Clone)]
pub(in crate::plot) struct Branch<C> {
    pub(in crate::plot) mode: Mode,
    /// Real eigenvalues (Im λ = 0) or members of a complex pair.
    pub(in crate::plot) real: bool,
    /// The points in chart coordinates, by speed.
    pub(in crate::plot) pts: Vec<C>,
    /// The speeds of the first and the last point (m/s).
    pub(in crate::plot) ends: (f64, f64),
}

/// Which branch a point belongs to at its speed: its mode, the sign of Im λ, and its rank by Re λ
/// among the points of that mode and sign (two real eigenvalues of one mode are two branches).
type Key = (Mode, i8, usize);

/// A branch still open: its key, the index of its last speed, its last pixel.
type Open<C> = (Key, usize, (f64, f64), Branch<C>);

/// The branches of `pts` (those for which `keep` holds), at `at(p)` (None: outside the view).
///
/// A branch goes on from one speed to the next (index `k` one more) while the point of the same key
/// is in the view and its pixel (`px`) lies within `max_jump` px of the last one; anything else
/// ends it. Branches of a single point are kept (drawn as a marker).
pub(in crate::plot) fn branches<C: Clone>(
    pts: &[Pt],
    keep: impl Fn(&Pt) -> bool,
    at: impl Fn(&Pt) -> Option<C>,
    px: impl Fn(&C) -> (f64, f64),
    max_jump: f64,
) -> Vec<Branch<C>> {
    let mut done: Vec<Branch<C>> = Vec::new();
    // The open branches: key, index of the last speed, last pixel.
    let mut open: Vec<Open<C>> = Vec::new();
    for at_speed in pts.chunk_by(|a, b| a.k == b.k) {
        let k = at_speed[0].k;
        let mut here: Vec<&Pt> = at_speed.iter().filter(|p| keep(p)).collect();
        here.sort_by(|a, b| b.z.re.total_cmp(&a.z.re));
        let mut next: Vec<Open<C>> = Vec::new();
        let mut rank: Vec<(Mode, i8, usize)> = Vec::new();
        for p in here {
            let sign = sign_of(p);
            let r = match rank.iter_mut().find(|(m, s, _)| *m == p.mode && *s == sign) {
                Some(e) => {
                    e.2 += 1;
                    e.2
                }
                None => {
                    rank.push((p.mode, sign, 0));
                    0
                }
            };
            let key = (p.mode, sign, r);
            let Some(c) = at(p) else { continue };
            let q = px(&c);
            let prev = open.iter().position(|(kk, last, lp, _)| {
                *kk == key && *last + 1 == k && (q.0 - lp.0).hypot(q.1 - lp.1) <= max_jump
            });
            let mut b = match prev {
                Some(i) => open.swap_remove(i).3,
                None => Branch {
                    mode: p.mode,
                    real: p.real,
                    pts: Vec::new(),
                    ends: (p.v, p.v),
                },
            };
            b.pts.push(c);
            b.ends.1 = p.v;
            next.push((key, k, q, b));
        }
        done.extend(open.drain(..).map(|o| o.3));
        open = next;
    }
    done.extend(open.into_iter().map(|o| o.3));
    done
}

fn sign_of(p: &Pt) -> i8 {
    if p.real {
        0
    } else if p.z.im > 0.0 {
        1
    } else {
        -1
    }
}

/// Joins the ends of `branches` to the double roots `doubles` (speed, chart point) they meet: an end
/// within one speed `step` of a double root's speed, towards it, and within `reach` px of it.
pub(in crate::plot) fn join_double_roots<C: Clone>(
    branches: &mut [Branch<C>],
    doubles: &[(f64, C)],
    step: f64,
    reach: f64,
    px: impl Fn(&C) -> (f64, f64),
) {
    let near = |a: &C, b: &C| {
        let (p, q) = (px(a), px(b));
        (p.0 - q.0).hypot(p.1 - q.1) <= reach
    };
    for b in branches.iter_mut() {
        for (v, c) in doubles {
            let (first, last) = b.ends;
            if *v > last && *v - last <= step && b.pts.last().is_some_and(|e| near(e, c)) {
                b.pts.push(c.clone());
            } else if *v < first && first - *v <= step && b.pts.first().is_some_and(|e| near(e, c))
            {
                b.pts.insert(0, c.clone());
            }
        }
    }
}

/// A bike's line style in an overlay: solid, dashed, dotted, in turn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(in crate::plot) enum Dash {
    Solid,
    Dashed,
    Dotted,
}

impl Dash {
    /// The style of the `i`-th bike.
    pub(in crate::plot) fn nth(i: usize) -> Dash {
        [Dash::Solid, Dash::Dashed, Dash::Dotted][i % 3]
    }

    /// Draws the polyline `pts` (layout pixels of the whole picture, unrounded) in this style.
    pub(in crate::plot) fn draw<DB: Backend>(
        self,
        root: &DrawingArea<DB, Shift>,
        pts: &[(f64, f64)],
        pen: Pen,
    ) -> DrawResult {
        let w = pen.width;
        match self {
            Dash::Solid => marks::line(root, pts, pen),
            Dash::Dashed => marks::dashed(root, pts, 4.0 * w + 4.0, 2.0 * w + 3.0, pen),
            Dash::Dotted => marks::dashed(root, pts, w.max(2.0), 1.5 * w + 3.0, pen),
        }
    }
}

/// Draws `branches` (whose points `to_px` maps to layout pixels of the whole picture, unrounded)
/// in their modes' colours, `width` px wide, in the line style `dash`; with `markers`, a dot (real)
/// or ring (complex) of radius `r` at every point, and always at a branch of one point.
pub(in crate::plot) fn draw_branches<DB: Backend, C>(
    root: &DrawingArea<DB, Shift>,
    branches: &[Branch<C>],
    to_px: impl Fn(&C) -> (f64, f64),
    (width, dash): (f64, Dash),
    markers: bool,
    r: f64,
) -> DrawResult {
    // Drawn castor first, weave last, so the modes of interest lie on top.
    for mode in Mode::ALL.into_iter().rev() {
        for b in branches.iter().filter(|b| b.mode == mode) {
            let c = style::mode_color(mode);
            let px: Vec<(f64, f64)> = b.pts.iter().map(&to_px).collect();
            if px.len() > 1 {
                dash.draw(root, &px, Pen::new(c, width))?;
            }
            if markers || px.len() == 1 {
                let st = style::marker(c, b.real);
                for &p in &px {
                    root.draw(&Fine::styled_circle(p, r, &st)).map_err(de)?;
                }
            }
        }
    }
    Ok(())
}

/// Whether the samples are sparse: consecutive speeds more than `min_px` px apart along the speed
/// axis of `plot_w` px.
pub(in crate::plot) fn sparse(count: usize, plot_w: i32, min_px: f64) -> bool {
    count < 2 || f64::from(plot_w) / (count - 1) as f64 > min_px
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eigen::C64;

    fn pt(k: usize, re: f64, im: f64, mode: Mode) -> Pt {
        Pt {
            k,
            v: k as f64 * 0.1,
            z: C64::new(re, im),
            mode,
            real: im == 0.0,
            rep: im >= 0.0,
        }
    }

    fn run(pts: &[Pt], window: (f64, f64), jump: f64) -> Vec<Branch<(f64, f64)>> {
        branches(
            pts,
            |p| p.rep,
            |p| (p.z.re >= window.0 && p.z.re <= window.1).then_some((p.v, p.z.re)),
            |c| (c.0 * 100.0, c.1 * 10.0),
            jump,
        )
    }

    #[test]
    fn a_line_is_never_drawn_across_a_gap_a_clip_or_a_jump() {
        // A smooth capsize branch at speeds 0..5, then a gap (index 6 missing), then 7..9.
        let mut pts: Vec<Pt> = (0..6)
            .chain(7..10)
            .map(|k| pt(k, -1.0 + 0.01 * k as f64, 0.0, Mode::Capsize))
            .collect();
        let b = run(&pts, (-10.0, 10.0), 50.0);
        assert_eq!(b.len(), 2, "{b:?}");
        assert_eq!(b[0].pts.len(), 6);
        assert_eq!(b[1].pts.len(), 3);
        // A value outside the window at index 3 breaks the first run in two.
        pts[3].z.re = -20.0;
        let b = run(&pts, (-10.0, 10.0), 50.0);
        let lens: Vec<usize> = b.iter().map(|b| b.pts.len()).collect();
        assert_eq!(lens, vec![3, 2, 3]);
        // A jump of 5 (50 px here) between consecutive speeds, beyond 40 px: broken there.
        let pts: Vec<Pt> = (0..6)
            .map(|k| pt(k, if k < 3 { 0.0 } else { 5.0 }, 0.0, Mode::Weave))
            .collect();
        let b = run(&pts, (-10.0, 10.0), 40.0);
        assert_eq!(b.len(), 2);
        assert_eq!(run(&pts, (-10.0, 10.0), 60.0).len(), 1);
    }

    #[test]
    fn two_members_of_a_mode_and_a_change_of_mode_are_separate_lines() {
        let mut pts = Vec::new();
        for k in 0..4 {
            // Two real weave eigenvalues, one above the other, then a capsize one.
            pts.push(pt(k, 3.0, 0.0, Mode::Weave));
            pts.push(pt(k, 5.0, 0.0, Mode::Weave));
            let m = if k < 2 { Mode::Capsize } else { Mode::Castor };
            pts.push(pt(k, -3.0, 0.0, m));
        }
        let b = run(&pts, (-10.0, 10.0), 1000.0);
        let weave: Vec<&Branch<(f64, f64)>> = b.iter().filter(|b| b.mode == Mode::Weave).collect();
        assert_eq!(weave.len(), 2);
        assert!(weave.iter().all(|b| b.pts.len() == 4));
        for w in weave {
            assert!(w.pts.windows(2).all(|p| p[0].1 == p[1].1), "members mixed");
        }
        assert_eq!(b.iter().filter(|b| b.mode != Mode::Weave).count(), 2);
    }

    #[test]
    fn ends_meet_a_double_root_within_a_step() {
        let pts: Vec<Pt> = (0..3).map(|k| pt(k, 1.0, 0.0, Mode::Weave)).collect();
        let mut b = run(&pts, (-10.0, 10.0), 50.0);
        let px = |c: &(f64, f64)| (c.0 * 100.0, c.1 * 10.0);
        join_double_roots(
            &mut b,
            &[(0.25, (0.25, 1.1)), (0.9, (0.9, 1.0))],
            0.1,
            20.0,
            px,
        );
        assert_eq!(b[0].pts.len(), 4);
        assert_eq!(b[0].pts[3], (0.25, 1.1));
    }
}
