//! `plot simulate`: time responses of the linear model ([`crate::control::simulate`]) or of the
//! nonlinear one ([`crate::nonlinear::simulate`]), or both overlaid: the lean and steer angles
//! against time, optionally their rates, the legend in a column beside the chart (a band below it
//! on a narrow page), a fall marked by a vertical line and its label.
//!
//! One response: angles solid, rates dashed in the same colours. Two (linear and nonlinear): a
//! colour per variable, the linear response solid and the nonlinear one dashed over it, so that
//! where they agree the dashes lie on the solid line. A response that leaves the chart's range (the
//! linear one diverging after the nonlinear bike fell) is clipped at its edges.

use super::canvas::{Fine, Map2d};
use super::font::Font;
use super::frame::{Frame, Margins, Mesh};
use super::legend::{Entry, Symbol};
use super::marks::{self, Pen};
use super::style::{self, GRID_BOLD, GRID_LIGHT, INK, ZERO};
use super::{DrawResult, Figure, Format, PlotError, check_size, de, render};
use crate::control::simulate::Sample;
use crate::plot::Backend;
use crate::plot::{Look, Page};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};

/// The most points drawn of one curve (a longer response is drawn at every k-th sample).
pub const MAX_POINTS: usize = 20_000;

/// Options of [`simulate`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SimulateOptions {
    /// Also draw the lean and steer rates (rad/s, dashed).
    pub rates: bool,
    /// The page: size, dpi, font size, line width, title (default: the screen style, 1200 × 800
    /// px).
    pub look: Look,
    /// The TrueType font file; `None` draws with the embedded DejaVu Sans.
    pub font: Option<PathBuf>,
}

/// One response to draw: its samples in time order, and whether it is the nonlinear model's.
#[derive(Debug, Clone, Copy)]
pub struct Trace<'a> {
    /// The samples (t, [φ, δ, φ̇, δ̇]).
    pub samples: &'a [Sample],
    /// The nonlinear model's (dashed where it is overlaid on the linear one).
    pub nonlinear: bool,
}

/// A fall that ended a response: marked by a vertical line at its time and a label.
#[derive(Debug, Clone, PartialEq)]
pub struct FallMark {
    /// The time of the fall (s).
    pub time: f64,
    /// Why, in a few words (the legend's entry: "fell at t = … s: WHY").
    pub reason: String,
}

struct SimFigure<'a> {
    font: Font,
    page: Page,
    title: &'a str,
    sub: &'a str,
    /// The responses, thinned, with whether each is nonlinear.
    traces: Vec<(Vec<Sample>, bool)>,
    fall: Option<FallMark>,
    rates: bool,
    xr: (f64, f64),
    yr: (f64, f64),
}

/// The curves drawn: column, colour, legend text, whether a rate.
const CURVES: [(usize, RGBColor, &str, bool); 4] = [
    (0, style::WEAVE, "lean φ (rad)", false),
    (1, style::CAPSIZE, "steer δ (rad)", false),
    (2, style::WEAVE, "lean rate dφ/dt (rad/s)", true),
    (3, style::CAPSIZE, "steer rate dδ/dt (rad/s)", true),
];

/// The rates' colours where two models are overlaid (dashes then mean the nonlinear model).
const OVERLAY_RATES: [RGBColor; 2] = [style::CASTOR, style::CAPSIZE_CASTOR];

/// The curves' legend texts where two models are overlaid.
const OVERLAY_LABELS: [&str; 4] = ["lean φ", "steer δ", "lean rate dφ/dt", "steer rate dδ/dt"];

/// How much lighter the linear response is drawn under the nonlinear one.
const LINEAR_TINT: f64 = 0.55;

/// Every `stride`-th sample of `samples`, and the last.
fn thin(samples: &[Sample]) -> Vec<Sample> {
    let stride = samples.len().div_ceil(MAX_POINTS).max(1);
    let mut pts: Vec<Sample> = samples.iter().step_by(stride).copied().collect();
    if let (Some(last), Some(p)) = (samples.last(), pts.last())
        && p.t != last.t
    {
        pts.push(*last);
    }
    pts
}

/// Draws the responses `traces` (one, or a linear and a nonlinear one) to `out` (`.png`, `.svg`
/// or `.pdf`), titled `title` with the subtitle `sub` (the speed, the initial state and the input),
/// a fall marked where `fall` says; returns the format written.
pub fn simulate(
    traces: &[Trace<'_>],
    fall: Option<&FallMark>,
    title: &str,
    sub: &str,
    opts: &SimulateOptions,
    out: &Path,
) -> Result<Format, PlotError> {
    Format::from_path(out)?;
    let font = Font::load(opts.font.as_deref())?;
    let page = opts.look.page((1200, 800), &font)?;
    check_size(&page, (420, 280))?;
    let traces: Vec<(Vec<Sample>, bool)> = traces
        .iter()
        .map(|t| (thin(t.samples), t.nonlinear))
        .collect();
    let cols: &[usize] = if opts.rates { &[0, 1, 2, 3] } else { &[0, 1] };
    // The range of every response, but where the nonlinear one fell that of the others up to the
    // fall only: past it they are clipped (a linear response diverging there would squash the rest).
    let until = |nonlinear: bool| match (fall, traces.len() > 1 && !nonlinear) {
        (Some(f), true) => f.time,
        _ => f64::INFINITY,
    };
    let (lo, hi) = traces
        .iter()
        .flat_map(|(pts, nl)| {
            let end = until(*nl);
            pts.iter()
                .filter(move |p| p.t <= end)
                .flat_map(move |p| cols.iter().map(move |&i| p.x[i]))
        })
        .filter(|x| x.is_finite())
        .fold((0.0f64, 0.0f64), |(lo, hi), x| (lo.min(x), hi.max(x)));
    let pad = if hi > lo { 0.06 * (hi - lo) } else { 1.0 };
    let yr = (lo - pad, hi + pad);
    let mut traces = traces;
    if let Some(f) = fall
        && traces.len() > 1
    {
        // Past the fall the linear response is drawn until it leaves the chart (one sample
        // beyond, clipped at the edge), not wherever it swings back through it.
        for (pts, nonlinear) in traces.iter_mut() {
            let out = |p: &Sample| cols.iter().any(|&i| !(p.x[i] >= yr.0 && p.x[i] <= yr.1));
            if !*nonlinear && let Some(k) = pts.iter().position(|p| p.t > f.time && out(p)) {
                pts.truncate(k + 1);
            }
        }
    }
    let mut t_end = traces
        .iter()
        .filter_map(|(pts, _)| pts.last().map(|p| p.t))
        .fold(0.0f64, f64::max);
    if let Some(f) = fall
        && f.time.is_finite()
        && f.time * 1.04 >= t_end
    {
        // Room right of the fall's line, which would otherwise lie on the frame.
        t_end = f.time * 1.04;
    }
    let fig = SimFigure {
        font,
        page: page.clone(),
        title,
        sub,
        traces,
        fall: fall.cloned(),
        rates: opts.rates,
        xr: (0.0, if t_end > 0.0 { t_end } else { 1.0 }),
        yr,
    };
    render(&fig, out, &page)
}

/// The parts of the polyline `pts` (data coordinates) within `y` ∈ [lo, hi], cut where it crosses
/// an edge (at the crossing point), broken where a value is not finite.
fn clip(pts: &[(f64, f64)], (lo, hi): (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let inside = |p: (f64, f64)| p.1 >= lo && p.1 <= hi;
    let flush = |cur: &mut Vec<(f64, f64)>, out: &mut Vec<Vec<(f64, f64)>>| {
        if cur.len() >= 2 {
            out.push(std::mem::take(cur));
        } else {
            cur.clear();
        }
    };
    for (k, &p) in pts.iter().enumerate() {
        if !(p.0.is_finite() && p.1.is_finite()) {
            flush(&mut cur, &mut out);
            continue;
        }
        let prev = k
            .checked_sub(1)
            .map(|j| pts[j])
            .filter(|q| q.0.is_finite() && q.1.is_finite());
        let at = |q: (f64, f64), y: f64| (q.0 + (p.0 - q.0) * (y - q.1) / (p.1 - q.1), y);
        match (prev, inside(p)) {
            (None, true) => cur.push(p),
            (None, false) => {}
            (Some(q), true) => {
                if !inside(q) {
                    cur.push(at(q, if q.1 > hi { hi } else { lo }));
                }
                cur.push(p);
            }
            (Some(q), false) => {
                if inside(q) {
                    cur.push(at(q, if p.1 > hi { hi } else { lo }));
                    flush(&mut cur, &mut out);
                } else if (q.1 > hi) != (p.1 > hi) {
                    // Across the whole range within one step.
                    let (a, b) = if q.1 > hi { (hi, lo) } else { (lo, hi) };
                    out.push(vec![at(q, a), at(q, b)]);
                }
            }
        }
    }
    flush(&mut cur, &mut out);
    out
}

impl SimFigure<'_> {
    /// Linear and nonlinear overlaid.
    fn overlay(&self) -> bool {
        self.traces.len() > 1
    }

    /// The curves drawn: column, colour, legend text, whether a rate.
    fn curves(&self) -> Vec<(usize, RGBColor, &'static str, bool)> {
        CURVES
            .into_iter()
            .filter(|c| self.rates || !c.3)
            .map(|(i, c, label, rate)| match (self.overlay(), rate) {
                // The units are the y axis's: the legend has the models' two entries more.
                (true, true) => (i, OVERLAY_RATES[i - 2], OVERLAY_LABELS[i], rate),
                (true, false) => (i, c, OVERLAY_LABELS[i], rate),
                _ => (i, c, label, rate),
            })
            .collect()
    }

    /// The legend: the curves, with two models which line is which, the fall.
    fn entries(&self, width: u32) -> Vec<Entry> {
        let mut e: Vec<Entry> = self
            .curves()
            .into_iter()
            .map(|(_, c, label, rate)| {
                if rate && !self.overlay() {
                    Entry::new(Symbol::Dashed(c), label)
                } else {
                    Entry::new(Symbol::Line(c, width), label)
                }
            })
            .collect();
        if self.overlay() {
            let grey = style::lighten(INK, LINEAR_TINT);
            e.push(Entry::new(
                Symbol::Line(grey, (1.5 * f64::from(width)).round() as u32),
                "linear model",
            ));
            e.push(Entry::new(Symbol::DashedLine(INK), "nonlinear model"));
        }
        if let Some(f) = &self.fall {
            e.push(Entry::new(
                Symbol::Vertical(style::WARN),
                format!("fell at t = {}", fall_time(f.time)),
            ));
        }
        e
    }
}

/// A fall's time as the figure writes it.
fn fall_time(t: f64) -> String {
    format!("{t:.3} s")
}

impl Figure for SimFigure<'_> {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let frame = Frame::open(root, &self.font, &self.page, self.title, self.sub, &[])?;
        let sz = frame.sz;
        let width = (sz.marker - 2).max(2) as u32;
        let entries = self.entries(width);
        // The column as wide as its longest entry needs (the fall's), at least 260 px at 17 px.
        let text = self.font.text(sz.legend, INK);
        let mut legend_w = (260.0 * frame.s).max(220.0).round() as i32;
        for e in &entries {
            let (w, _) = root.estimate_text_size(&e.text, &text).map_err(de)?;
            legend_w = legend_w.max(w as i32 + (70.0 * sz.legend / 17.0).round() as i32);
        }
        let (main, side) = frame.with_legend(legend_w, &entries)?;
        let margins = Margins::new([8, 28, 14, 10], sz, (4.6, 3.8));
        let mut chart = margins.build(&main, self.xr, self.yr)?;
        let y_desc = if self.rates {
            "angle (rad),  rate (rad/s)"
        } else {
            "angle (rad)"
        };
        frame.draw_mesh(
            &mut chart,
            &Mesh {
                x_desc: "time t (s)",
                y_desc,
                labels: (10, 8),
                grid: Some((style::line(GRID_LIGHT, 1), style::line(GRID_BOLD, 1))),
            },
        )?;
        // The zero line on the grid line of the tick 0 (at plotters' whole pixels, as the grid);
        // the responses at their unrounded layout pixels.
        chart
            .draw_series(LineSeries::new(
                [(self.xr.0, 0.0), (self.xr.1, 0.0)],
                style::line(ZERO, 1),
            ))
            .map_err(de)?;
        let map = Map2d::of(chart.plotting_area());
        let w = f64::from(width);
        // The linear response first, the nonlinear one's dashes over it.
        let mut order: Vec<&(Vec<Sample>, bool)> = self.traces.iter().collect();
        order.sort_by_key(|(_, nl)| *nl);
        for (pts, nonlinear) in order {
            for (i, c, _, rate) in self.curves() {
                let dashed = if self.overlay() { *nonlinear } else { rate };
                let data: Vec<(f64, f64)> = pts.iter().map(|p| (p.t, p.x[i])).collect();
                // Broken where a value is not finite (a response that blew up), which has no pixel.
                for run in clip(&data, self.yr) {
                    let px: Vec<(f64, f64)> = run.into_iter().map(|p| map.at(p)).collect();
                    if dashed {
                        marks::dashed(root, &px, 9.0, 6.0, Pen::new(c, w))?;
                    } else if self.overlay() {
                        // Lighter and wider under the nonlinear dashes, which show on it where
                        // the two agree.
                        marks::line(root, &px, Pen::new(style::lighten(c, LINEAR_TINT), 1.5 * w))?;
                    } else {
                        marks::line(root, &px, Pen::new(c, w))?;
                    }
                }
            }
        }
        if let Some(f) = &self.fall {
            self.draw_fall(root, &frame, &map, f)?;
        }
        let (_, rows) = chart.plotting_area().get_pixel_range();
        frame.draw_side_legend(&side, &entries, rows.start)
    }
}

impl SimFigure<'_> {
    /// The fall: a vertical line across the chart at its time, and its label beside the line's top
    /// or bottom end, left or right of it, wherever it covers the fewest drawn samples (in the
    /// chart).
    fn draw_fall<DB: Backend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        frame: &Frame<'_, DB>,
        map: &Map2d,
        f: &FallMark,
    ) -> DrawResult {
        if !(f.time >= self.xr.0 && f.time <= self.xr.1) {
            return Ok(());
        }
        let (x, top) = map.at((f.time, self.yr.1));
        let (_, bottom) = map.at((f.time, self.yr.0));
        marks::line(root, &[(x, top), (x, bottom)], Pen::new(style::WARN, 1.5))?;
        let px = frame.sz.label;
        let text = format!("fall: {}", f.reason);
        let font = frame.font.text(px, style::WARN);
        let (tw, th) = root.estimate_text_size(&text, &font).map_err(de)?;
        let (tw, th) = (f64::from(tw), f64::from(th));
        let gap = (px * 0.4).round();
        let (left, _) = map.at((self.xr.0, 0.0));
        let (right, _) = map.at((self.xr.1, 0.0));
        let points: Vec<(f64, f64)> = self
            .traces
            .iter()
            .flat_map(|(pts, _)| {
                self.curves()
                    .into_iter()
                    .flat_map(move |(i, ..)| pts.iter().map(move |p| (p.t, p.x[i])))
            })
            .filter(|p| p.1 >= self.yr.0 && p.1 <= self.yr.1)
            .map(|p| map.at(p))
            .collect();
        // (anchor, its pixel, the box [x0, x1] × [y0, y1]) of each place that fits the chart.
        let mut best: Option<(usize, Pos, (f64, f64))> = None;
        for (h, lx, x0) in [
            (HPos::Right, x - gap, x - gap - tw),
            (HPos::Left, x + gap, x + gap),
        ] {
            if x0 < left || x0 + tw > right {
                continue;
            }
            for (v, ly, y0) in [
                (VPos::Top, top + gap, top + gap),
                (VPos::Bottom, bottom - gap, bottom - gap - th),
            ] {
                let covered = points
                    .iter()
                    .filter(|p| {
                        p.0 >= x0 - gap
                            && p.0 <= x0 + tw + gap
                            && p.1 >= y0 - gap
                            && p.1 <= y0 + th + gap
                    })
                    .count();
                if best.as_ref().is_none_or(|b| covered < b.0) {
                    best = Some((covered, Pos::new(h, v), (lx, ly)));
                }
            }
        }
        let Some((_, pos, (lx, ly))) = best else {
            return Ok(());
        };
        // A white ground under the text where a curve passes behind it.
        let x0 = if matches!(pos.h_pos, HPos::Right) {
            lx - tw
        } else {
            lx
        };
        let y0 = if matches!(pos.v_pos, VPos::Bottom) {
            ly - th
        } else {
            ly
        };
        let m = 0.2 * gap;
        let ground = Fine::Polygon {
            pts: vec![
                (x0 - m, y0 - m),
                (x0 + tw + m, y0 - m),
                (x0 + tw + m, y0 + th + m),
                (x0 - m, y0 + th + m),
            ],
            color: WHITE,
            alpha: 0.85,
        };
        root.draw(&ground).map_err(de)?;
        root.draw_text(
            &text,
            &font.pos(pos),
            (lx.round() as i32, ly.round() as i32),
        )
        .map_err(de)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The SVG of `samples` drawn with the rates.
    fn svg_of(samples: &[Sample]) -> String {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("sim.svg");
        let opts = SimulateOptions {
            rates: true,
            ..SimulateOptions::default()
        };
        let traces = [Trace {
            samples,
            nonlinear: false,
        }];
        simulate(&traces, None, "t", "s", &opts, &out).unwrap();
        std::fs::read_to_string(&out).unwrap()
    }

    fn sample(t: f64, x: [f64; 4]) -> Sample {
        Sample {
            t,
            x,
            lean_torque: 0.0,
            steer_torque: 0.0,
        }
    }

    /// The `points` of the polylines stroked in `c`.
    fn lines(svg: &str, c: &str) -> Vec<Vec<f64>> {
        svg.lines()
            .filter(|l| l.starts_with("<polyline") && l.contains(&format!("stroke=\"{c}\"")))
            .filter_map(|l| l.split("points=\"").nth(1)?.split('"').next())
            .map(|p| p.split([' ', ',']).filter_map(|v| v.parse().ok()).collect())
            .collect()
    }

    #[test]
    fn the_responses_are_unrounded_and_broken_where_a_value_is_not_finite() {
        let samples: Vec<Sample> = (0..200)
            .map(|k| {
                let t = f64::from(k) * 0.05;
                let lean = if k == 100 {
                    f64::NAN
                } else {
                    (t * 3.0).sin() * (-t / 4.0).exp()
                };
                sample(t, [lean, 0.3 * (t * 2.0).cos(), 0.1 * t, f64::INFINITY])
            })
            .collect();
        let svg = svg_of(&samples);
        assert!(
            !svg.contains("NaN") && !svg.contains("inf"),
            "a coordinate is not a number"
        );
        // The lean (weave blue): two curves, either side of the missing value, at unrounded pixels.
        let lean: Vec<Vec<f64>> = lines(&svg, "#0072B2")
            .into_iter()
            .filter(|l| l.len() > 100)
            .collect();
        assert_eq!(lean.len(), 2, "the lean is not broken at its NaN");
        for l in &lean {
            let whole = l.iter().filter(|v| v.fract() == 0.0).count();
            assert!(
                whole * 10 < l.len(),
                "{whole} of {} coordinates whole",
                l.len()
            );
        }
    }
}
