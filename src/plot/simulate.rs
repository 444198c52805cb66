//! `plot simulate`: a time response of the linear model ([`crate::control::simulate`]): the lean and
//! steer angles against time (solid), optionally their rates (dashed, in the same colours), the
//! legend in a column beside the chart.

use super::canvas::Map2d;
use super::font::Font;
use super::frame::{Frame, Margins, Mesh};
use super::legend::{Entry, Symbol};
use super::marks::{self, Pen};
use super::style::{self, GRID_BOLD, GRID_LIGHT, ZERO};
use super::{DrawResult, Figure, Format, PlotError, check_size, de, render};
use crate::control::simulate::Sample;
use crate::plot::Backend;
use crate::plot::{Look, Page};
use plotters::coord::Shift;
use plotters::prelude::*;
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

struct SimFigure<'a> {
    font: Font,
    page: Page,
    title: &'a str,
    sub: &'a str,
    pts: Vec<Sample>,
    rates: bool,
    xr: (f64, f64),
    yr: (f64, f64),
}

/// Draws the response `samples` (in time order) to `out` (`.png` or `.svg`), titled `title` with
/// the subtitle `sub` (the speed, the initial state and the input); returns the format written.
pub fn simulate(
    samples: &[Sample],
    title: &str,
    sub: &str,
    opts: &SimulateOptions,
    out: &Path,
) -> Result<Format, PlotError> {
    Format::from_path(out)?;
    let font = Font::load(opts.font.as_deref())?;
    let page = opts.look.page((1200, 800), &font)?;
    check_size(&page, (420, 280))?;
    let stride = samples.len().div_ceil(MAX_POINTS).max(1);
    let mut pts: Vec<Sample> = samples.iter().step_by(stride).copied().collect();
    if let (Some(last), Some(p)) = (samples.last(), pts.last())
        && p.t != last.t
    {
        pts.push(*last);
    }
    let cols: &[usize] = if opts.rates { &[0, 1, 2, 3] } else { &[0, 1] };
    let (lo, hi) = pts
        .iter()
        .flat_map(|p| cols.iter().map(move |&i| p.x[i]))
        .filter(|x| x.is_finite())
        .fold((0.0f64, 0.0f64), |(lo, hi), x| (lo.min(x), hi.max(x)));
    let pad = if hi > lo { 0.06 * (hi - lo) } else { 1.0 };
    let t_end = pts.last().map_or(1.0, |p| p.t);
    let fig = SimFigure {
        font,
        page: page.clone(),
        title,
        sub,
        pts,
        rates: opts.rates,
        xr: (0.0, if t_end > 0.0 { t_end } else { 1.0 }),
        yr: (lo - pad, hi + pad),
    };
    render(&fig, out, &page)
}

impl Figure for SimFigure<'_> {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let frame = Frame::open(root, &self.font, &self.page, self.title, self.sub, &[])?;
        let sz = frame.sz;
        let legend_w = (260.0 * frame.s).max(220.0).round() as i32;
        let width = (sz.marker - 2).max(2) as u32;
        let curves = [
            (0, style::WEAVE, "lean φ (rad)", false),
            (1, style::CAPSIZE, "steer δ (rad)", false),
            (2, style::WEAVE, "lean rate dφ/dt (rad/s)", true),
            (3, style::CAPSIZE, "steer rate dδ/dt (rad/s)", true),
        ];
        let curves: Vec<_> = curves
            .into_iter()
            .filter(|&(_, _, _, dashed)| self.rates || !dashed)
            .collect();
        let entries: Vec<Entry> = curves
            .iter()
            .map(|&(_, c, label, dashed)| {
                if dashed {
                    Entry::new(Symbol::Dashed(c), label)
                } else {
                    Entry::new(Symbol::Line(c, width), label)
                }
            })
            .collect();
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
        for (i, c, _, dashed) in curves {
            let pen = Pen::new(c, f64::from(width));
            // Broken where a value is not finite (a response that blew up), which has no pixel.
            for run in self.pts.split(|p| !p.x[i].is_finite()) {
                let px: Vec<(f64, f64)> = run.iter().map(|p| map.at((p.t, p.x[i]))).collect();
                if dashed {
                    marks::dashed(root, &px, 9.0, 6.0, pen)?;
                } else {
                    marks::line(root, &px, pen)?;
                }
            }
        }
        let (_, rows) = chart.plotting_area().get_pixel_range();
        frame.draw_side_legend(&side, &entries, rows.start)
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
        simulate(samples, "t", "s", &opts, &out).unwrap();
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
