//! The eigenvalue axes and what they leave out: [`value_axis`] fits an axis to the values within the
//! window, [`Clip`] counts the values outside and words the subtitle's note on them.

use super::super::font::Font;
use super::super::style;
use super::data::Data;
use crate::eigen::Mode;

/// Whether `x` lies in the closed range.
pub(in crate::plot) fn inside(x: f64, (lo, hi): (f64, f64)) -> bool {
    x >= lo && x <= hi
}

/// A value axis for `vals`: their range (and 0), with a 6 % margin, but no wider than `window`;
/// `symmetric` makes it symmetric about 0.
pub(in crate::plot) fn value_axis(
    vals: &[f64],
    window: Option<(f64, f64)>,
    symmetric: bool,
) -> (f64, f64) {
    let (mut lo, mut hi) = vals
        .iter()
        .fold((0.0f64, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    if symmetric {
        let m = lo.abs().max(hi.abs());
        (lo, hi) = (-m, m);
    }
    let (wlo, whi) = window.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    // The margin is taken on what is shown, so a clipped castor mode does not widen the other end.
    let (slo, shi) = (lo.max(wlo), hi.min(whi));
    if slo >= shi {
        // Nothing but zero, or the data wholly outside the window: show the window (or ±1).
        return if window.is_some() {
            (wlo, whi)
        } else {
            (lo - 1.0, hi + 1.0)
        };
    }
    let pad = 0.06 * (shi - slo);
    let lo = if lo < wlo { wlo } else { (lo - pad).max(wlo) };
    let hi = if hi > whi { whi } else { (hi + pad).min(whi) };
    (lo, hi)
}

/// Which value of an eigenvalue a view shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    /// Re λ.
    Re,
    /// |Im λ|.
    AbsIm,
}

/// The eigenvalues that fall outside a view's range, for the subtitle's note.
pub(super) struct Clip {
    range: (f64, f64),
    /// (mode, quantity, most extreme value below, most extreme value above), first seen first.
    notes: Vec<(Mode, Quantity, Option<f64>, Option<f64>)>,
    /// How many values lie outside.
    pub(super) hidden: usize,
}

impl Clip {
    /// Nothing outside `range` yet.
    fn new(range: (f64, f64)) -> Self {
        Clip {
            range,
            notes: Vec::new(),
            hidden: 0,
        }
    }

    /// Records `x` if it lies outside the range.
    fn check(&mut self, mode: Mode, q: Quantity, x: f64) {
        let (lo, hi) = self.range;
        if x >= lo && x <= hi {
            return;
        }
        self.hidden += 1;
        let i = match self.notes.iter().position(|n| n.0 == mode && n.1 == q) {
            Some(i) => i,
            None => {
                self.notes.push((mode, q, None, None));
                self.notes.len() - 1
            }
        };
        let n = &mut self.notes[i];
        if x < lo {
            n.2 = Some(n.2.map_or(x, |y: f64| y.min(x)));
        } else {
            n.3 = Some(n.3.map_or(x, |y: f64| y.max(x)));
        }
    }

    /// "clipped (window -10 to 10): castor Re λ down to -24.62 1/s"; None when nothing is hidden.
    pub(super) fn note(&self, font: &Font, window: Option<(f64, f64)>) -> Option<String> {
        if self.notes.is_empty() {
            return None;
        }
        let l = font.lambda();
        let parts: Vec<String> = self
            .notes
            .iter()
            .map(|&(mode, q, below, above)| {
                let (what, unit) = match q {
                    Quantity::Re => (format!("Re {l}"), "1/s"),
                    Quantity::AbsIm => (format!("|Im {l}|"), "rad/s"),
                };
                let mut ext = Vec::new();
                if let Some(b) = below {
                    ext.push(format!("down to {}", style::short(b)));
                }
                if let Some(a) = above {
                    ext.push(format!("up to {}", style::short(a)));
                }
                format!("{} {what} {} {unit}", mode.as_str(), ext.join(" and "))
            })
            .collect();
        let win = match window {
            Some((lo, hi)) => format!(" (window {} to {})", style::tick(lo), style::tick(hi)),
            None => String::new(),
        };
        Some(format!("clipped{win}: {}", parts.join("; ")))
    }
}

/// The value axis of [`super::eig`] (Re λ and, with `imag`, |Im λ|, of every bike of `data`; zero is
/// always in range, the stability boundary) and what it leaves out.
pub(super) fn eig_axis(
    data: &[&Data],
    window: Option<(f64, f64)>,
    imag: bool,
) -> ((f64, f64), Clip) {
    let reps = || data.iter().flat_map(|d| d.pts.iter()).filter(|p| p.rep);
    let mut vals: Vec<f64> = reps().map(|p| p.z.re).collect();
    if imag {
        vals.extend(reps().filter(|p| !p.real).map(|p| p.z.im.abs()));
    }
    let yr = value_axis(&vals, window, false);
    let mut clip = Clip::new(yr);
    for p in reps() {
        clip.check(p.mode, Quantity::Re, p.z.re);
        if imag && !p.real {
            clip.check(p.mode, Quantity::AbsIm, p.z.im.abs());
        }
    }
    (yr, clip)
}

/// The Re λ and Im λ axes of [`super::eig4`] (one range, spanning both) and what they leave out: the notes of both,
/// and as the count the eigenvalues with Re λ or Im λ outside.
pub(super) fn eig4_axes(data: &Data, window: Option<(f64, f64)>) -> ((f64, f64), (f64, f64), Clip) {
    let re: Vec<f64> = data.pts.iter().map(|p| p.z.re).collect();
    let im: Vec<f64> = data.pts.iter().map(|p| p.z.im).collect();
    // One range for both, so the Re and Im panels compare at a glance (and the complex plane is
    // drawn to scale).
    let (a, b) = (
        value_axis(&re, window, false),
        value_axis(&im, window, true),
    );
    let rer = (a.0.min(b.0), a.1.max(b.1));
    let imr = rer;
    let mut clip = Clip::new(rer);
    let mut clip_im = Clip::new((f64::NEG_INFINITY, imr.1.min(-imr.0)));
    for p in &data.pts {
        clip.check(p.mode, Quantity::Re, p.z.re);
        clip_im.check(p.mode, Quantity::AbsIm, p.z.im.abs());
    }
    let hidden = data
        .pts
        .iter()
        .filter(|p| !inside(p.z.re, rer) || !inside(p.z.im, imr))
        .count();
    clip.notes.extend(clip_im.notes);
    clip.hidden = hidden;
    (rer, imr, clip)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_axis_pads_what_is_shown_and_clips_to_the_window() {
        // Within the window: a 6 % margin each side, zero included.
        let (lo, hi) = value_axis(&[1.0, 3.0], Some((-10.0, 10.0)), false);
        assert!(
            (lo - -0.18).abs() < 1e-12 && (hi - 3.18).abs() < 1e-12,
            "{lo} {hi}"
        );
        // Clipped below: the window's end, and the margin above is taken on the shown span only.
        let (lo, hi) = value_axis(&[-25.0, 5.0], Some((-10.0, 10.0)), false);
        assert_eq!(lo, -10.0);
        assert!((hi - 5.9).abs() < 1e-12, "{hi}");
        // No window: everything.
        assert_eq!(value_axis(&[-25.0, 5.0], None, false), (-26.8, 6.8));
        // Symmetric.
        let (lo, hi) = value_axis(&[0.0, 4.0, -1.0], None, true);
        assert_eq!(lo, -hi);
        // Nothing but zero.
        assert_eq!(value_axis(&[0.0], None, false), (-1.0, 1.0));
        assert_eq!(value_axis(&[0.0], Some((-2.0, 2.0)), false), (-2.0, 2.0));
    }
}
