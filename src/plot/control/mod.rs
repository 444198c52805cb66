//! The control pictures of one bike (the seed's JBike6Control): [`bode`] (magnitude and phase against
//! frequency, one line per speed), [`root_locus`] (the closed-loop poles of u = −k·y in the complex
//! plane, one panel per speed) and [`poles`] (the eigenvalues' real parts against speed with the
//! transfer function's poles and zeros over them, "for confirmation").
//!
//! This file owns their options, what they report, the checks they make before drawing, the speed
//! colours and the log-frequency ticks; each figure is in its own file.

mod bode;
mod locus;
mod poles;

pub use super::error::{ControlPlotError, MAX_SPEEDS};
use super::font::Font;
use super::style;
use super::{Format, Look, Page, PlotError, check_size, render};
use crate::control::{self, Input, Output, TransferFunction};
use crate::linear::Matrices;
use plotters::style::RGBColor;
use std::path::{Path, PathBuf};

pub use poles::PolesData;

/// Options of the control pictures.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlOptions {
    /// The input of the transfer function.
    pub input: Input,
    /// The output of the transfer function (and, for [`root_locus`], the quantity fed back).
    pub output: Output,
    /// The page: size, dpi, font size, line width, title (default: the screen style, 1200 × 800
    /// px).
    pub look: Look,
    /// The TrueType font file; `None` draws with the embedded DejaVu Sans.
    pub font: Option<PathBuf>,
}

impl Default for ControlOptions {
    fn default() -> Self {
        ControlOptions {
            input: Input::SteerTorque,
            output: Output::Lean,
            look: Look::default(),
            font: None,
        }
    }
}

/// What a control picture drew.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlInfo {
    /// The file format written.
    pub format: Format,
    /// The PNG's size in pixels at the page's dpi.
    pub size: (u32, u32),
    /// The font file the text was drawn with; `None` for the embedded DejaVu Sans.
    pub font: Option<PathBuf>,
}

/// The transfer functions at `speeds`, checked.
fn transfer_functions(
    m: &Matrices,
    speeds: &[f64],
    opts: &ControlOptions,
) -> Result<Vec<TransferFunction>, ControlPlotError> {
    if speeds.is_empty() {
        return Err(ControlPlotError::NoSpeed);
    }
    if speeds.len() > MAX_SPEEDS {
        return Err(ControlPlotError::TooManySpeeds(speeds.len()));
    }
    Ok(speeds
        .iter()
        .map(|&v| control::transfer_function(m, v, opts.input, opts.output))
        .collect::<Result<_, _>>()?)
}

/// The checks every control picture makes first (format, font, page and size); `min` is the
/// smallest layout (px) that holds the figure's text.
fn prepare(
    opts: &ControlOptions,
    out: &Path,
    min: (u32, u32),
) -> Result<(Page, Format, Font), PlotError> {
    let format = Format::from_path(out)?;
    let font = Font::load(opts.font.as_deref())?;
    let page = opts.look.page((1200, 800), &font)?;
    check_size(&page, min)?;
    Ok((page, format, font))
}

/// The colour of the `i`-th speed.
fn speed_color(i: usize) -> RGBColor {
    const COLORS: [RGBColor; MAX_SPEEDS] = [
        style::WEAVE,
        style::CAPSIZE,
        style::CAPSIZE_CASTOR,
        style::CASTOR,
        style::WEAVE_CAPSIZE,
        style::WEAVE_CASTOR,
        RGBColor(120, 120, 120),
        RGBColor(0, 0, 0),
    ];
    COLORS[i % MAX_SPEEDS]
}

/// The words of an input and an output, for titles.
fn io_words(input: Input, output: Output) -> String {
    let i = match input {
        Input::SteerTorque => "steer torque",
        Input::LeanTorque => "lean torque",
        Input::SteerAngle => "steer angle (case A)",
    };
    let o = match output {
        Output::Lean => "lean angle",
        Output::Steer => "steer angle",
        Output::LeanRate => "lean rate",
        Output::SteerRate => "steer rate",
    };
    format!("{i} to {o}")
}

/// The frequency response of the transfer function from `opts.input` to `opts.output` at each of
/// `speeds` (m/s), at `count` frequencies log-spaced from `from` to `to` (rad/s), written to `out`:
/// the magnitude (dB) above the phase (deg), one line per speed, a legend of the speeds.
pub fn bode(
    m: &Matrices,
    name: &str,
    speeds: &[f64],
    (from, to, count): (f64, f64, usize),
    opts: &ControlOptions,
    out: &Path,
) -> Result<ControlInfo, PlotError> {
    let (page, format, font) = prepare(opts, out, (420, 280))?;
    let tfs = transfer_functions(m, speeds, opts).map_err(PlotError::Control)?;
    let omegas =
        control::log_frequencies(from, to, count).map_err(|e| PlotError::Control(e.into()))?;
    let mut lines = Vec::with_capacity(tfs.len());
    for tf in &tfs {
        let rows =
            control::frequency_response(tf, &omegas).map_err(|e| PlotError::Control(e.into()))?;
        lines.push((tf.speed, rows));
    }
    let fig = bode::BodeFigure {
        font: &font,
        page: &page,
        name,
        what: io_words(opts.input, opts.output),
        lines,
    };
    render(&fig, out, &page)?;
    Ok(ControlInfo {
        format,
        size: page.pixels(),
        font: font.path().map(Path::to_path_buf),
    })
}

/// The root locus of u = −k·y from `opts.output` to `opts.input` at each of `speeds` (m/s), one
/// panel per speed: the branches for k > 0 solid and k < 0 dashed (|k| log-spaced from 1e-3 to 1e5
/// in the input's and output's units), the open-loop poles as crosses, the zeros as rings.
pub fn root_locus(
    m: &Matrices,
    name: &str,
    speeds: &[f64],
    opts: &ControlOptions,
    out: &Path,
) -> Result<ControlInfo, PlotError> {
    let (page, format, font) = prepare(opts, out, (420, 280))?;
    let tfs = transfer_functions(m, speeds, opts).map_err(PlotError::Control)?;
    let gains = control::gains(1e-3, 1e5, 400);
    let panels = tfs
        .iter()
        .map(|tf| {
            let (pos, neg) = control::root_locus(tf, &gains);
            locus::Panel {
                speed: tf.speed,
                poles: tf.poles.clone(),
                zeros: tf.zeros.clone(),
                pos,
                neg,
            }
        })
        .collect();
    let fig = locus::LocusFigure {
        font: &font,
        page: &page,
        name,
        what: io_words(opts.input, opts.output),
        panels,
    };
    render(&fig, out, &page)?;
    Ok(ControlInfo {
        format,
        size: page.pixels(),
        font: font.path().map(Path::to_path_buf),
    })
}

/// The eigenvalue plot with the transfer function's poles and zeros over speed ("for
/// confirmation"): at each of `count` speeds evenly spaced from `lo` to `hi` (m/s), Re of the
/// eigenvalues (dots), of the poles (crosses: they are the eigenvalues) and of the zeros (rings) of
/// the transfer function from `opts.input` to `opts.output`. Returns what was drawn with the data.
pub fn poles(
    m: &Matrices,
    name: &str,
    (lo, hi, count): (f64, f64, usize),
    opts: &ControlOptions,
    out: &Path,
) -> Result<(ControlInfo, PolesData), PlotError> {
    let (page, format, font) = prepare(opts, out, (420, 280))?;
    if !(lo.is_finite() && hi.is_finite() && lo < hi && count >= 2) {
        return Err(PlotError::Speeds {
            min: lo,
            max: hi,
            count,
        });
    }
    let data = PolesData::new(m, (lo, hi, count), opts.input, opts.output)
        .map_err(|e| PlotError::Control(e.into()))?;
    let fig = poles::PolesFigure {
        font: &font,
        page: &page,
        name,
        what: io_words(opts.input, opts.output),
        data: &data,
    };
    render(&fig, out, &page)?;
    Ok((
        ControlInfo {
            format,
            size: page.pixels(),
            font: font.path().map(Path::to_path_buf),
        },
        data,
    ))
}

/// Tick labels of a log10 axis: 10^x at whole x ("0.01", "1", "100"), nothing between.
fn decade_label(x: f64) -> String {
    let r = x.round();
    if (x - r).abs() > 1e-9 {
        return String::new();
    }
    let v = 10f64.powi(r as i32);
    if (-4.0..=5.0).contains(&r) {
        style::sig4(v)
    } else {
        format!("1e{r}")
    }
}
