//! The labels of the bike diagram, each placed by the [`Placer`] clear of the labels before it and of
//! the drawing's marks: the dimension lines and their values (a trail too short for a line drawn as a
//! labelled point), the fork offset's value on a leader line, the body names, the head angle beside
//! the steer axis and the names of the coordinate frames' arrows.

use super::super::style::{self, INK, WARN};
use super::super::{DrawResult, de};
use super::draw::{AXIS, Arrow, Sheet};
use super::labels::Placer;
use super::scene::FORK;
use super::shapes::{Boxed, deg, dimension};
use crate::plot::Backend;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::f64::consts::PI;

/// A dimension line shorter than this (px) is drawn as a point with its label.
const SHORTEST_DIMENSION: i32 = 14;

/// The box of a text of size `(tw, th)` whose top-left corner is at the spot, padded by 2 px.
fn text_box((tw, th): (i32, i32)) -> impl Fn((i32, i32)) -> Boxed {
    move |(x, y)| Boxed {
        x0: x - 2,
        y0: y - 1,
        x1: x + tw + 2,
        y1: y + th + 1,
    }
}

impl<DB: Backend> Sheet<'_, '_, '_, DB> {
    /// The size (px) of `text` in the style `st`.
    fn size_of(
        &self,
        text: &str,
        st: &TextStyle<'_>,
    ) -> Result<(i32, i32), crate::plot::DrawError> {
        let (w, h) = self.frame.root.estimate_text_size(text, st).map_err(de)?;
        Ok((w as i32, h as i32))
    }

    /// Places `text` at the best of `spots` (top-left corners), draws it (on a light box with
    /// `boxed`) and returns its box.
    fn put(
        &self,
        placer: &mut Placer,
        text: &str,
        st: &TextStyle<'_>,
        spots: &[(i32, i32)],
        halo: bool,
    ) -> Result<Boxed, crate::plot::DrawError> {
        let size = self.size_of(text, st)?;
        let boxed = text_box(size);
        let at = placer.place(text, spots, &boxed);
        let bx = boxed(at);
        if halo {
            self.frame
                .root
                .draw(&Rectangle::new(
                    [(bx.x0, bx.y0), (bx.x1, bx.y1)],
                    WHITE.mix(0.8).filled(),
                ))
                .map_err(de)?;
        }
        self.frame
            .root
            .draw_text(text, &st.clone().pos(Pos::new(HPos::Left, VPos::Top)), at)
            .map_err(de)?;
        Ok(bx)
    }

    /// Dimension lines below the ground: the wheelbase, then the trail (a point where it is too short
    /// for a line).
    pub(super) fn draw_dimensions(&self, placer: &mut Placer) -> DrawResult {
        let (root, font, sz, sc) = (self.frame.root, self.frame.font, self.frame.sz, self.scene);
        let ground = self.px((0.0, 0.0)).1;
        let st = font.text(sz.label, INK);
        let row1 = ground + (sz.label * 1.4).round() as i32;
        let x_rear = self.px((0.0, 0.0)).0;
        let x_front = self.px((sc.wheelbase, 0.0)).0;
        dimension(root, (x_rear, x_front), row1, ground, INK)?;
        placer.mark_line((x_rear, row1), (x_front, row1), 3);
        let text = format!("wheelbase {} m", style::sig4(sc.wheelbase));
        let (tw, _) = self.size_of(&text, &st)?;
        let mid = (x_rear + x_front) / 2;
        self.put(
            placer,
            &text,
            &st,
            &[(mid - tw / 2, row1 + 5), (x_rear - tw - 10, row1 - 8)],
            false,
        )?;
        let row2 = ground + (sz.label * 3.9).round() as i32;
        let x_axis = self.px((sc.wheelbase + sc.trail, 0.0)).0;
        let (lo, hi) = (x_front.min(x_axis), x_front.max(x_axis));
        if hi - lo < SHORTEST_DIMENSION {
            // A point on the front contact's extension line.
            root.draw(&PathElement::new(
                vec![(x_front, ground + 2), (x_front, row2)],
                style::line(style::lighten(INK, 0.4), 1),
            ))
            .map_err(de)?;
            root.draw(&Circle::new((x_front, row2), 4, INK.filled()))
                .map_err(de)?;
            placer.mark(Boxed::around((x_front, row2), 5));
        } else {
            dimension(root, (x_front, x_axis), row2, ground, INK)?;
            placer.mark_line((lo, row2), (hi, row2), 3);
        }
        let text = format!("trail {} m", style::sig4(sc.trail));
        let (tw, th) = self.size_of(&text, &st)?;
        self.put(
            placer,
            &text,
            &st,
            &[(hi + 10, row2 - th / 2), (lo - 10 - tw, row2 - th / 2)],
            false,
        )?;
        Ok(())
    }

    /// The fork offset's value in two lines ("fork offset", "0.032 m"), on a leader line from the
    /// middle of the offset `(hub, foot)` to the nearer side of the label: near the offset where that
    /// is clear, else farther out (past the front wheel's rim).
    pub(super) fn draw_fork_label(
        &self,
        placer: &mut Placer,
        (hub, foot): ((i32, i32), (i32, i32)),
    ) -> DrawResult {
        let (root, font, sz) = (self.frame.root, self.frame.font, self.frame.sz);
        let ink = style::darken(FORK, 0.35);
        let st = font.text(sz.label, ink);
        let lines = [
            "fork offset".to_string(),
            format!("{} m", style::sig4(self.scene.fork_offset())),
        ];
        let (w0, th) = self.size_of(&lines[0], &st)?;
        let (w1, _) = self.size_of(&lines[1], &st)?;
        // Lines a font size apart at least (the ascent to the descent), so their boxes do not meet.
        let lh = (th + 2).max((self.frame.sz.label * 1.05).ceil() as i32);
        let tw = w0.max(w1);
        let m = ((hub.0 + foot.0) / 2, (hub.1 + foot.1) / 2);
        let mut spots = Vec::new();
        for k in [2.5, 4.0, 5.5, 7.5, 10.0, 13.0] {
            let r = sz.label * k;
            for a in [-30.0f64, 30.0, -60.0, 0.0, 60.0, -90.0, 90.0] {
                let (s, c) = a.to_radians().sin_cos();
                let (dx, dy) = ((c * r) as i32, (-s * r) as i32);
                spots.push((m.0 + dx, m.1 + dy - lh));
                spots.push((m.0 - dx - tw, m.1 + dy - lh));
            }
        }
        let boxed = text_box((tw, 2 * lh));
        let at = placer.place(&lines.join(" "), &spots, &boxed);
        let bx = boxed(at);
        root.draw(&Rectangle::new(
            [(bx.x0, bx.y0), (bx.x1, bx.y1)],
            WHITE.mix(0.8).filled(),
        ))
        .map_err(de)?;
        let left = bx.x0 > m.0;
        for (i, line) in lines.iter().enumerate() {
            let (lw, _) = self.size_of(line, &st)?;
            // Flush to the side the leader comes from.
            let x = if left { at.0 } else { at.0 + tw - lw };
            root.draw_text(
                line,
                &st.clone().pos(Pos::new(HPos::Left, VPos::Top)),
                (x, at.1 + i as i32 * lh),
            )
            .map_err(de)?;
        }
        let end = (if left { bx.x0 } else { bx.x1 }, (bx.y0 + bx.y1) / 2);
        root.draw(&PathElement::new(vec![m, end], style::line(ink, 1)))
            .map_err(de)?;
        placer.mark_line(m, end, 1);
        Ok(())
    }

    /// Body names beside their centres (red for an implausible body), on a light box.
    pub(super) fn draw_body_names(&self, placer: &mut Placer) -> DrawResult {
        let (font, sz) = (self.frame.font, self.frame.sz);
        for body in &self.scene.bodies {
            let color = if body.odd {
                WARN
            } else {
                style::darken(body.color, 0.45)
            };
            let st = font.text(sz.label, color);
            let (tw, th) = self.size_of(&body.name, &st)?;
            let p = self.px(body.at);
            let mut spots = Vec::new();
            for off in [8, 20, 36, 56] {
                spots.extend([
                    (p.0 + off, p.1 - off - th),
                    (p.0 + off, p.1 + off),
                    (p.0 - off - tw, p.1 - off - th),
                    (p.0 - off - tw, p.1 + off),
                    (p.0 - tw / 2, p.1 - off - th),
                    (p.0 - tw / 2, p.1 + off),
                    (p.0 + off, p.1 - th / 2),
                    (p.0 - off - tw, p.1 - th / 2),
                ]);
            }
            self.put(placer, &body.name, &st, &spots, true)?;
        }
        Ok(())
    }

    /// The head angle, beside the upper steer axis.
    pub(super) fn draw_head_angle(&self, placer: &mut Placer) -> DrawResult {
        let (font, sz) = (self.frame.font, self.frame.sz);
        let (lo, hi) = self.scene.steer_axis_line(self.axis_top());
        let text = format!("steer axis, head angle {}", deg(PI / 2.0 - self.scene.lam));
        let st = font.text(sz.label, AXIS);
        let (tw, th) = self.size_of(&text, &st)?;
        let mut spots = Vec::new();
        for f in [0.92, 0.85, 0.78, 0.7, 0.62, 0.54, 0.46, 0.38, 0.3] {
            let q = self.px((lo.0 + f * (hi.0 - lo.0), lo.1 + f * (hi.1 - lo.1)));
            spots.push((q.0 + 12, q.1 - th / 2));
            spots.push((q.0 - 12 - tw, q.1 - th / 2));
        }
        self.put(placer, &text, &st, &spots, true)?;
        Ok(())
    }

    /// The names of the coordinate frames' arrows, past their tips.
    pub(super) fn draw_frame_names(&self, placer: &mut Placer, tips: &[Arrow]) -> DrawResult {
        let (font, sz) = (self.frame.font, self.frame.sz);
        for &(tip, (ux, uy), name, c) in tips {
            let st = font.text(sz.label, c);
            let (tw, th) = self.size_of(name, &st)?;
            let mut spots = Vec::new();
            // Nearest the tip first; farther spots for a crowded small picture.
            let beside = [0.0, 16.0, -16.0, 26.0, -26.0, 40.0, -40.0];
            let offsets = [14.0, 0.0, -14.0, -28.0, 28.0, -42.0, 42.0]
                .into_iter()
                .flat_map(|along| beside.map(|across| (along, across)))
                .filter(|&(along, across): &(f64, f64)| along > 0.0 || across != 0.0);
            for (along, across) in offsets {
                let (nx, ny) = (-uy, ux);
                let cx = tip.0 + (ux * along + nx * across).round() as i32;
                let cy = tip.1 - (uy * along + ny * across).round() as i32;
                spots.push((cx - tw / 2, cy - th / 2));
            }
            self.put(placer, name, &st, &spots, true)?;
        }
        Ok(())
    }
}
