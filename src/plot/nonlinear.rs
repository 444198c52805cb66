//! `plot nonlinear-check`: the seed's comparison of the eigenvalues of the nonlinear equations with
//! those of the linear ones ("Eigenvalues from non-linear equations"), the nonlinear model
//! linearized by automatic differentiation ([`crate::nonlinear::linearize`]) where the seed took
//! finite differences.
//!
//! Two charts side by side, Re λ and Im λ against speed: the linear equations' eigenvalues as
//! `plot eig` draws them (a line per branch in its mode's colour, the stable speeds shaded, the
//! critical speeds as vertical lines) and the nonlinear model's over them as black rings, at every
//! speed or, where the speeds are dense, at every k-th (the legend says which). Below them, across
//! the page, log10 of the largest difference between the two at each speed (1/s, paired as
//! [`linearize::distance`] pairs them), with the rounding level ε·max|λ| for scale and the largest
//! difference ringed. A difference below [`FLOOR`] (zero included) has no logarithm on the axis: it
//! is drawn on the floor, as a dot, and the legend says so.

use super::canvas::{Fine, Map2d};
use super::eig::{Dash, Data, LineLook, SpeedRange, draw_eigenvalues, draw_speed_lines};
use super::eig::{draw_speed_view, mesh, value_axis};
use super::font::Font;
use super::frame::{Chart2d, Frame, Margins};
use super::legend::{Entry, Symbol};
use super::marks::{self, Pen};
use super::style::{INK, NOTE, WARN};
use super::{DrawResult, Figure, Format, Look, Page, PlotError, check_size, de, render};
use crate::benchmark::Benchmark;
use crate::linear::Matrices;
use crate::nonlinear::Whipple;
use crate::nonlinear::linearize::{self, Compared};
use crate::plot::Backend;
use crate::plot::DrawError;
use crate::stability::CharPoly;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};

/// The smallest difference the log axis shows (1/s): a smaller one (zero included) is drawn here.
/// Two closed-form roots of one quartic in double precision differ by at least an ulp of the
/// largest eigenvalue (ε·|λ| ≈ 1e-15 1/s for a bicycle) unless they are equal, so only exact
/// agreement lies below.
pub const FLOOR: f64 = 1e-17;

/// The figure's size at the screen style (layout pixels); on paper it is two columns wide.
const REFERENCE: (u32, u32) = (1200, 900);

/// The smallest layout (pixels) that holds the figure's text.
const MIN_LAYOUT: (u32, u32) = (840, 630);

/// The closest the rings of the nonlinear model come along the speed axis (layout pixels).
const RING_SPACING: f64 = 15.0;

/// Options of [`nonlinear_check`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NonlinearOptions {
    /// The page: size, dpi, font size, line width, title (default: the screen style, 1200 × 900
    /// px; paper: 7 in, two journal columns).
    pub look: Look,
    /// The TrueType font file; `None` draws with the embedded DejaVu Sans.
    pub font: Option<PathBuf>,
}

/// What [`nonlinear_check`] drew.
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearInfo {
    /// The file format written.
    pub format: Format,
    /// The PNG's size in pixels at the page's dpi.
    pub size: (u32, u32),
    /// The largest difference between the two methods' eigenvalues (1/s; NaN where one is not a
    /// number).
    pub max_difference: f64,
    /// The speed where it occurs (m/s).
    pub speed: f64,
    /// How many speeds had a difference below [`FLOOR`] (drawn on the floor).
    pub floored: usize,
}

/// The comparison of the nonlinear model's eigenvalues (linearized at upright, straight-ahead
/// motion by dual numbers) with the linear equations' at `speeds`, for the bike of benchmark
/// parameters `b`, titled `name`, written to `out` (`.png`, `.svg` or `.pdf`).
///
/// # Errors
/// As [`super::eig`] for the format, speeds, font and page; [`PlotError::Nonlinear`] where the
/// nonlinear model has no motion at a speed. Nothing is written then.
pub fn nonlinear_check(
    b: &Benchmark,
    name: &str,
    speeds: &SpeedRange,
    opts: &NonlinearOptions,
    out: &Path,
) -> Result<NonlinearInfo, PlotError> {
    let format = Format::from_path(out)?;
    speeds.check()?;
    let font = Font::load(opts.font.as_deref())?;
    let page = opts.look.page_in_columns(REFERENCE, 2, &font)?;
    check_size(&page, MIN_LAYOUT)?;
    let m = Matrices::from_benchmark(b);
    let data = Data::new(&m, speeds)?;
    let rows = linearize::compare(&Whipple::new(b), &CharPoly::new(&m), &speeds.values())?;
    let worst = *linearize::largest(&rows).ok_or(PlotError::NoData)?;
    let fig = CheckFigure {
        font,
        page: page.clone(),
        name,
        data: &data,
        rows: &rows,
        worst,
    };
    render(&fig, out, &page)?;
    Ok(NonlinearInfo {
        format,
        size: page.pixels(),
        max_difference: worst.difference,
        speed: worst.speed,
        floored: fig.floored(),
    })
}

/// The figure.
struct CheckFigure<'a> {
    font: Font,
    page: Page,
    name: &'a str,
    /// The linear equations' eigenvalues, as `plot eig` has them.
    data: &'a Data,
    /// Both methods at every speed.
    rows: &'a [Compared],
    /// The speed of the largest difference.
    worst: Compared,
}

impl Figure for CheckFigure<'_> {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let sub = format!(
            "the nonlinear model linearized by automatic differentiation against the linear \
             equations, {} speeds",
            self.rows.len()
        );
        let frame = Frame::open(root, &self.font, &self.page, self.name, &sub, &[])?;
        let sz = frame.sz;
        let margins = Margins::new([10, 30, 4, 8], sz, (4.6, 3.6));
        let xr = self.data.speed_axis();
        // The rings' stride from the plotting width of a top chart (half the page).
        let (half_w, _) = margins.plot_size(&frame.above_band(0).split_evenly((1, 2))[0]);
        let stride = self.ring_stride(half_w);
        let entries = self.legend(&frame, stride);
        let band_h = frame.band_legend_height(&entries)? + 16;
        let body = frame.above_band(band_h);
        let (_, body_h) = body.dim_in_pixel();
        let (top, bottom) = body.split_vertically(body_h as i32 * 11 / 20);
        let top = top.split_evenly((1, 2));
        let look = LineLook {
            width: (2.0 * frame.s).round().max(2.0),
            dash: Dash::Solid,
            markers: false,
            r: f64::from((sz.marker - 1).max(2)),
        };
        let l = frame.font.lambda();
        let re = |z: &crate::poly::C64| Some(z.re);
        let im = |z: &crate::poly::C64| (z.im != 0.0).then_some(z.im);
        for (panel, part, symmetric) in [(&top[0], "Re", false), (&top[1], "Im", true)] {
            let pick: &dyn Fn(&crate::poly::C64) -> Option<f64> = if symmetric { &im } else { &re };
            let (caption, unit) = if symmetric {
                (
                    format!("Im {l} of the complex pairs against speed"),
                    "rad/s",
                )
            } else {
                (format!("Re {l} against speed"), "1/s")
            };
            let area = caption_strip(&frame, panel, &caption)?;
            let vals: Vec<f64> = self
                .rows
                .iter()
                .flat_map(|r| r.nonlinear.iter().chain(&r.linear))
                .filter_map(pick)
                .filter(|x| x.is_finite())
                .collect();
            let yr = value_axis(&vals, None, symmetric);
            let mut chart = margins.build(&area, xr, yr)?;
            let y_desc = format!("{part} {l} ({unit})");
            draw_speed_view(&frame, &mut chart, self.data, (xr, yr), &y_desc)?;
            if symmetric {
                draw_eigenvalues(
                    root,
                    &mut chart,
                    self.data,
                    |p| !p.real,
                    |p| (p.v, p.z.im),
                    |d| (d.speed, 0.0),
                    (xr, yr),
                    look,
                )?;
            } else {
                draw_eigenvalues(
                    root,
                    &mut chart,
                    self.data,
                    |p| p.rep,
                    |p| (p.v, p.z.re),
                    |d| (d.speed, d.eigenvalue),
                    (xr, yr),
                    look,
                )?;
            }
            self.draw_rings(root, &chart, (xr, yr), pick, stride, look.r + 2.0)?;
        }
        let (_, d) = greek(l);
        let caption = format!("the largest difference |{d}{l}| between the two at each speed");
        let area = caption_strip(&frame, &bottom, &caption)?;
        self.draw_difference(&frame, &area, &margins, xr, look.width)?;
        frame.draw_band_legend(&entries, band_h, 8)
    }
}

impl CheckFigure<'_> {
    /// Every how many speeds the nonlinear model has a ring, on charts `plot_w` pixels wide.
    fn ring_stride(&self, plot_w: i32) -> usize {
        let n = self.rows.len().max(2);
        let per = f64::from(plot_w.max(1)) / (n - 1) as f64;
        (RING_SPACING / per).ceil().max(1.0) as usize
    }

    /// How many speeds have a difference below [`FLOOR`].
    fn floored(&self) -> usize {
        self.rows.iter().filter(|r| r.difference < FLOOR).count()
    }

    /// The legend: the linear equations' modes, the nonlinear rings, the stable speeds and the
    /// critical speeds with their values, the difference, the rounding level, the floor.
    fn legend<DB: Backend>(&self, frame: &Frame<'_, DB>, stride: usize) -> Vec<Entry> {
        let l = frame.font.lambda();
        let (eps, d) = greek(l);
        let mut e: Vec<Entry> = self
            .data
            .legend(frame.font, false, true)
            .into_iter()
            .map(|mut entry| {
                if let Symbol::Line(..) = entry.symbol {
                    entry.text = format!("linear: {}", entry.text);
                }
                entry
            })
            .collect();
        let every = match stride {
            1 => String::new(),
            k => format!(", one speed in {k}"),
        };
        // After the modes' lines, before the stable speeds and critical speeds.
        let modes = e
            .iter()
            .take_while(|x| matches!(x.symbol, Symbol::Line(..)))
            .count();
        e.insert(
            modes,
            Entry::new(Symbol::Ring(INK), format!("nonlinear model, by AD{every}")),
        );
        e.push(Entry::new(
            Symbol::Line(INK, 2),
            format!("|{d}{l}|: the largest |{l} nonlinear − {l} linear|"),
        ));
        e.push(Entry::new(
            Symbol::Dashed(NOTE),
            format!("rounding level {eps}·max|{l}| ({eps} = 2.2e-16)"),
        ));
        e.push(Entry::new(
            Symbol::Ring(WARN),
            format!(
                "largest: {} 1/s at {} m/s",
                sci(self.worst.difference),
                super::style::sig4(self.worst.speed)
            ),
        ));
        let floored = self.floored();
        if floored > 0 {
            let speeds = if floored == 1 { "speed" } else { "speeds" };
            e.push(Entry::new(
                Symbol::Dot(INK),
                format!(
                    "|{d}{l}| < {} 1/s (0 included), drawn at {}: {floored} {speeds}",
                    sci(FLOOR),
                    sci(FLOOR)
                ),
            ));
        }
        e
    }

    /// The nonlinear model's values `pick` at every `stride`-th speed from the first as rings of
    /// radius `r` on `chart`.
    fn draw_rings<DB: Backend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        chart: &Chart2d<'_, DB>,
        (xr, yr): ((f64, f64), (f64, f64)),
        pick: &dyn Fn(&crate::poly::C64) -> Option<f64>,
        stride: usize,
        r: f64,
    ) -> DrawResult {
        let map = Map2d::of(chart.plotting_area());
        let inside = |x: f64, (a, b): (f64, f64)| x >= a && x <= b;
        for row in self.rows.iter().step_by(stride) {
            for y in row.nonlinear.iter().filter_map(pick) {
                if inside(row.speed, xr) && inside(y, yr) {
                    let ring = Fine::circle(map.at((row.speed, y)), r, INK, false, 1.5);
                    root.draw(&ring).map_err(de)?;
                }
            }
        }
        Ok(())
    }

    /// The bottom chart: log10 of the difference at every speed, the rounding level, the critical
    /// speeds, the largest difference ringed.
    fn draw_difference<DB: Backend>(
        &self,
        frame: &Frame<'_, DB>,
        area: &DrawingArea<DB, Shift>,
        margins: &Margins,
        xr: (f64, f64),
        width: f64,
    ) -> DrawResult {
        let log = |d: f64| d.max(FLOOR).log10();
        let rounding: Vec<(f64, f64)> = self
            .rows
            .iter()
            .map(|r| {
                let big = r.linear.iter().map(|z| z.norm()).fold(0.0, f64::max);
                (r.speed, log(f64::EPSILON * big))
            })
            .filter(|p| p.1.is_finite())
            .collect();
        let diffs: Vec<(f64, f64)> = self
            .rows
            .iter()
            .filter(|r| !r.difference.is_nan())
            .map(|r| (r.speed, log(r.difference)))
            .collect();
        let all = diffs.iter().chain(&rounding).map(|p| p.1);
        let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
        let (mut lo, mut hi) = if lo.is_finite() {
            (lo.floor(), hi.ceil())
        } else {
            (FLOOR.log10(), 0.0)
        };
        if hi - lo < 2.0 {
            lo -= 1.0;
            hi += 1.0;
        }
        let yr = (lo - 0.2, hi + 0.2);
        let mut chart = margins.build(area, xr, yr)?;
        let labels = (hi - lo) as usize + 1;
        let (_, d) = greek(frame.font.lambda());
        let y_desc = format!("log10 |{d}{}| (1/s)", frame.font.lambda());
        let mut grid = mesh("speed v (m/s)", &y_desc);
        grid.labels = (12, labels.clamp(3, 12));
        frame.draw_mesh(&mut chart, &grid)?;
        draw_speed_lines(frame.root, &mut chart, self.data, yr, frame.sz, Dash::Solid)?;
        let map = Map2d::of(chart.plotting_area());
        let px = |pts: &[(f64, f64)]| pts.iter().map(|&p| map.at(p)).collect::<Vec<_>>();
        marks::dashed(frame.root, &px(&rounding), 5.0, 5.0, Pen::new(NOTE, 1.5))?;
        marks::line(frame.root, &px(&diffs), Pen::new(INK, width))?;
        for r in self.rows.iter().filter(|r| r.difference < FLOOR) {
            let dot = Fine::circle(map.at((r.speed, log(r.difference))), 3.0, INK, true, 1.0);
            frame.root.draw(&dot).map_err(de)?;
        }
        if !self.worst.difference.is_nan() {
            let at = map.at((self.worst.speed, log(self.worst.difference)));
            let ring = Fine::circle(at, 7.0, WARN, false, 2.0);
            frame.root.draw(&ring).map_err(de)?;
        }
        Ok(())
    }
}

/// ε and Δ, or `eps ` and `d` in a font without Greek (whose `lambda` is the word).
fn greek(lambda: &str) -> (&'static str, &'static str) {
    if lambda == "λ" {
        ("ε", "Δ")
    } else {
        ("eps", "d ")
    }
}

/// `x` with two significant digits and an exponent (`1.5e-5`).
fn sci(x: f64) -> String {
    if x.is_nan() {
        return "NaN".into();
    }
    let s = format!("{x:.1e}");
    s.replace(".0e", "e")
}

/// Draws `text` centred in a strip at the top of `panel`; returns the rest.
fn caption_strip<'a, DB: Backend>(
    frame: &Frame<'a, DB>,
    panel: &DrawingArea<DB, Shift>,
    text: &str,
) -> Result<DrawingArea<DB, Shift>, DrawError> {
    let sz = frame.sz;
    let ch = (sz.desc * 1.7).round() as i32;
    let (cap, rest) = panel.split_vertically(ch);
    let (w, _) = cap.dim_in_pixel();
    let style = frame
        .font
        .text(sz.desc, INK)
        .pos(Pos::new(HPos::Center, VPos::Center));
    cap.draw_text(text, &style, (w as i32 / 2, ch / 2))
        .map_err(de)?;
    Ok(rest)
}
