//! The eigenvalue plots: [`eig`] (Re λ against speed) and [`eig4`] (four views in one figure).
//!
//! This file owns their options, what they report and the checks both make before drawing; the rest
//! is in the submodules: `data` (the speeds and what is computed at them), `clip` (the eigenvalue
//! axes and what they leave out), `layers` (what every eigenvalue chart draws), `v_re` (the figure
//! of [`eig`]) and `four` (the figure of [`eig4`]).

mod clip;
mod data;
mod four;
mod layers;
mod lines;
mod tags;
#[cfg(test)]
mod tests;
mod v_re;

pub use data::SpeedRange;

use super::font::Font;
use super::frame::Frame;
use super::{Format, Look, Page, PlotError, check_size, render};
use crate::linear::Matrices;
use crate::plot::Backend;
use crate::plot::DrawError;
use clip::Clip;
// What `plot nonlinear-check` draws the linear equations' eigenvalues with.
pub(super) use clip::value_axis;
pub(super) use data::Data;
use four::Eig4Figure;
pub(super) use layers::{
    Look as LineLook, draw_eigenvalues, draw_speed_lines, draw_speed_view, mesh,
};
pub(super) use lines::Dash;
use plotters::coord::Shift;
use plotters::prelude::DrawingArea;
use std::path::{Path, PathBuf};
use v_re::EigFigure;

/// Options of [`eig`] and [`eig4`].
#[derive(Debug, Clone, PartialEq)]
pub struct EigOptions {
    /// [`eig`] only: also draw |Im λ| of each complex pair (rad/s), as dashed curves in the mode's
    /// colour ([`eig4`] always shows Im λ).
    pub imag: bool,
    /// The window (lo, hi) the eigenvalue axes are clipped to (1/s for Re λ, rad/s for Im λ):
    /// an axis spans the data with a margin, but no further than the window; what lies outside is not
    /// drawn and the subtitle says so. `None` shows everything, as JBike6 did. Default: −10 to 10,
    /// which shows the weave and capsize region of an ordinary bicycle while the castor mode, far
    /// below at higher speeds, would squash it.
    pub window: Option<(f64, f64)>,
    /// The page: size, dpi, font size, line width, title (default: the screen style, 1200 × 800
    /// px for [`eig`], 1600 × 1200 for [`eig4`]).
    pub look: Look,
    /// The TrueType font file; `None` draws with the embedded DejaVu Sans.
    pub font: Option<PathBuf>,
    /// A marker at every sample too (without it, only where the samples are sparse).
    pub markers: bool,
    /// [`eig`]: a legend of the symbols below the plot (the curves carry their modes' names; an
    /// overlay always has its legend of bikes).
    pub legend: bool,
    /// A subtitle under the title line.
    pub subtitle: Option<String>,
}

impl Default for EigOptions {
    fn default() -> Self {
        EigOptions {
            imag: false,
            window: Some((-10.0, 10.0)),
            look: Look::default(),
            font: None,
            markers: false,
            legend: false,
            subtitle: None,
        }
    }
}

/// What a plot function drew.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotInfo {
    /// The file format written.
    pub format: Format,
    /// The PNG's size in pixels (width, height) at the page's dpi.
    pub size: (u32, u32),
    /// The font file the text was drawn with; `None` for the embedded DejaVu Sans.
    pub font: Option<PathBuf>,
    /// The range of the Re λ axis (for [`eig`] with `imag`, the axis shared with |Im λ|).
    pub value_range: (f64, f64),
    /// How many eigenvalue values fell outside the axes (the window) and were not drawn: for [`eig`]
    /// Re λ and |Im λ| values, for [`eig4`] eigenvalues with Re λ or Im λ outside.
    pub hidden: usize,
}

/// The eigenvalue plot of JBike6: the real parts of the eigenvalues against speed, written to `out`
/// (`.png` or `.svg`), titled `name`.
///
/// Each mode (weave, capsize, castor and the pair names, labelled along its branch by
/// [`crate::eigen::labelled_table`]) is a thin line in its colour, joined along speed where the
/// branch continues (never across a gap, the window's edge or a jump), and its name is written on
/// the curve where the curve is clear of the others; markers only where the samples are sparse or
/// with `opts.markers`. With `opts.imag`, |Im λ| of each pair is a dashed curve in the mode's colour.
/// The stable speeds are shaded light green; the weave, capsize and double-root speeds are vertical
/// lines labelled with their values ("weave 4.2924 m/s") in a strip above the plot area, and the
/// double eigenvalues are diamonds. The zero line lies under the data. One title line, the
/// subtitle `opts.subtitle` if any, a small grey note on what the window clipped, a legend below
/// with `opts.legend`.
pub fn eig(
    m: &Matrices,
    name: &str,
    speeds: &SpeedRange,
    opts: &EigOptions,
    out: &Path,
) -> Result<PlotInfo, PlotError> {
    eig_overlay(&[(m, name)], name, speeds, opts, out)
}

/// [`eig`] of several bikes in one plot, titled `title`: one line style per bike (solid, dashed,
/// dotted, in turn), one colour per mode, a legend of the bikes below; the stable speeds of the
/// first bike alone are shaded, every bike's critical speeds are lines in its style.
pub fn eig_overlay(
    bikes: &[(&Matrices, &str)],
    title: &str,
    speeds: &SpeedRange,
    opts: &EigOptions,
    out: &Path,
) -> Result<PlotInfo, PlotError> {
    let Some(((m, _), rest)) = bikes.split_first() else {
        return Err(PlotError::NoData);
    };
    let p = prepare(m, speeds, opts, out, (1200, 800), (420, 280))?;
    let mut others = Vec::with_capacity(rest.len());
    for (m, _) in rest {
        others.push(Data::new(m, speeds)?);
    }
    let all: Vec<&Data> = std::iter::once(&p.data).chain(others.iter()).collect();
    let (yr, clip) = clip::eig_axis(&all, p.window, opts.imag);
    let fig = EigFigure {
        plot: Plot {
            p: &p,
            name: title,
            clip: &clip,
            subtitle: opts.subtitle.as_deref(),
        },
        bikes: all.iter().zip(bikes).map(|(d, (_, n))| (*d, *n)).collect(),
        imag: opts.imag,
        markers: opts.markers,
        legend: opts.legend || bikes.len() > 1,
        symbols: opts.legend,
        yr,
    };
    render(&fig, out, &p.page)?;
    Ok(p.info(yr, clip.hidden))
}

/// JBike6's four eigenvalue views in one 2 × 2 figure, written to `out` (`.png` or `.svg`), titled
/// `name`: v–Re λ, v–Im λ, Re λ–Im λ (the eigenvalues in the complex plane, traced over speed) and
/// the 3-D curve (v, Re λ, Im λ).
///
/// Markers as in [`eig`]: mode colours, filled dots for real eigenvalues, rings on light lines for
/// the members of complex pairs (both members in the Im views). The v–Im view shows only the complex
/// pairs (a real eigenvalue would sit on Im λ = 0); the complex-plane and 3-D views show all. The v
/// views shade the stable speeds and draw the critical-speed lines, whose values are in the legend
/// below the views. Both eigenvalue axes use `opts.window` (Im λ symmetric about 0).
/// `opts.imag` is ignored.
pub fn eig4(
    m: &Matrices,
    name: &str,
    speeds: &SpeedRange,
    opts: &EigOptions,
    out: &Path,
) -> Result<PlotInfo, PlotError> {
    let p = prepare(m, speeds, opts, out, (1600, 1200), (840, 630))?;
    let (rer, imr, clip) = clip::eig4_axes(&p.data, p.window);
    let fig = Eig4Figure {
        plot: Plot {
            p: &p,
            name,
            clip: &clip,
            subtitle: opts.subtitle.as_deref(),
        },
        markers: opts.markers,
        rer,
        imr,
    };
    render(&fig, out, &p.page)?;
    Ok(p.info(rer, clip.hidden))
}

/// What both eigenvalue plots need once their inputs are checked.
struct Prepared {
    page: Page,
    format: Format,
    window: Option<(f64, f64)>,
    font: Font,
    data: Data,
}

/// The checks both eigenvalue plots make before drawing, in their documented order (format,
/// speeds, window, font, page and size, data), so an error writes nothing; `reference` is the figure's
/// screen size, `min_size` the smallest layout (px) that holds its text.
fn prepare(
    m: &Matrices,
    speeds: &SpeedRange,
    opts: &EigOptions,
    out: &Path,
    reference: (u32, u32),
    min_size: (u32, u32),
) -> Result<Prepared, PlotError> {
    let format = Format::from_path(out)?;
    speeds.check()?;
    let window = checked_window(opts.window)?;
    let font = Font::load(opts.font.as_deref())?;
    // The four views of eig4 take two journal columns on paper; eig one.
    let columns = if reference.0 > 1200 { 2 } else { 1 };
    let page = opts.look.page_in_columns(reference, columns, &font)?;
    check_size(&page, min_size)?;
    let data = Data::new(m, speeds)?;
    Ok(Prepared {
        page,
        format,
        window,
        font,
        data,
    })
}

fn checked_window(w: Option<(f64, f64)>) -> Result<Option<(f64, f64)>, PlotError> {
    match w {
        Some((lo, hi)) if !(lo.is_finite() && hi.is_finite() && lo < hi) => {
            Err(PlotError::Window { lo, hi })
        }
        w => Ok(w),
    }
}

impl Prepared {
    /// What was drawn, for a picture whose Re λ axis is `value_range` and which left `hidden`
    /// values out.
    fn info(&self, value_range: (f64, f64), hidden: usize) -> PlotInfo {
        PlotInfo {
            format: self.format,
            size: self.page.pixels(),
            font: self.font.path().map(Path::to_path_buf),
            value_range,
            hidden,
        }
    }
}

/// What both figures draw from: the checked inputs, the title, what the eigenvalue axes clip.
struct Plot<'a> {
    p: &'a Prepared,
    name: &'a str,
    clip: &'a Clip,
    subtitle: Option<&'a str>,
}

impl Plot<'_> {
    /// Opens the frame of the figure: the title line and the subtitle, if any.
    fn open<'r, DB: Backend>(
        &'r self,
        root: &'r DrawingArea<DB, Shift>,
    ) -> Result<Frame<'r, DB>, DrawError> {
        Frame::open_lines(root, &self.p.font, &self.p.page, self.name, self.subtitle)
    }

    /// The note on what the window clipped, if anything.
    fn note(&self) -> Option<String> {
        self.clip.note(&self.p.font, self.p.window)
    }
}
