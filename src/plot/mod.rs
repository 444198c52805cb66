//! Pictures, as PNG, SVG or PDF files: the eigenvalue plots of JBike6, the bike diagram, and the surfaces
//! and maps of a study run.
//!
//! - [`eig()`]: the real parts of the eigenvalues against speed (JBike6's main eigenvalue plot), per
//!   mode colour, filled markers for real eigenvalues and hollow ones for the real part of a complex
//!   pair, optionally |Im λ| as dashed curves; the stable speeds shaded, the weave, capsize and
//!   double-root speeds as labelled vertical lines.
//! - [`eig4`]: JBike6's "additional eigenvalue plots", four views in one figure: v–Re λ, v–Im λ,
//!   Re λ–Im λ (the root locus over speed) and a 3-D curve (v, Re λ, Im λ).
//! - [`diagram()`]: the bike diagram (JBike6 thesis, "The Bike Diagram"): ground, wheels with rim depth
//!   from their mass, the steer axis, each body's mass and inertia as a six-disk dumbbell on its
//!   principal axes, the total centre of mass, wheelbase and trail.
//! - [`study`]: a study's `[[plot]]`s, drawn from its results table (never recomputed): 3-D surfaces of
//!   the weave and capsize speeds over two parameters (JBike6Batch) and maps of the stable speed width
//!   with the stable region outlined and weave and capsize contours; scatters of any two columns of
//!   the results table (a sampled study's picture).
//! - [`nonlinear_check`]: the seed's check of the nonlinear equations, their eigenvalues at upright
//!   straight-ahead motion against the linear equations' over speed, and the difference.
//! - [`animate`]: a run of the nonlinear bicycle as an animated GIF or numbered SVG or PNG frames, a
//!   3-D view of the four bodies with the contact points' tracks (JBike6's animated simulations).
//!
//! The format follows the output file's extension (`.png`, `.svg` or `.pdf`, see [`Format`]). Text is
//! drawn with a TrueType font ([`Font`]): the caller's file if given, else DejaVu Sans, embedded in
//! the binary ([`EMBEDDED_FONT`]), so no picture depends on the system's fonts. The module never
//! reads environment variables and never prints.
//!
//! Pictures are deterministic: the same inputs, options and font give byte-identical files.
//!
//! PNG text is drawn by the crate's own ab_glyph renderer (`text::CrispText`, wrapping plotters'
//! bitmap backend), because plotters' places glyphs unevenly; SVG text stays text.
//!
//! The shared pieces: [`Format`], [`Font`] and [`PlotError`]; the crate-internal `Figure` trait and
//! `render`, which opens the backend the path's extension names and draws any `Figure` on it; `frame`
//! (what every figure's drawing starts from: text sizes, title lines, the plotting area with a legend
//! column or band, 2-D and 3-D axes); `legend` (entries drawn outside the data, in a column or wrapped
//! rows); `style` (colours, marker and line styles, number formats); `marks` (eigenvalue markers on any
//! 2-D or 3-D chart); `contour` (marching squares and round levels). Each figure draws itself in named
//! steps on its frame.

pub mod animate;
mod canvas;
mod contour;
pub mod control;
mod diagram;
mod eig;
mod error;
mod font;
mod frame;
mod legend;
mod marks;
mod nonlinear;
mod page;
mod pdf;
mod simulate;
mod style;
#[cfg(test)]
mod tests;
mod text;

pub mod study;

pub use diagram::{
    DiagramInfo, DiagramOptions, Inertia, diagram, disk_radius, dumbbell_arms, rim_inner_radius,
};
pub use eig::{EigOptions, PlotInfo, SpeedRange, eig, eig_overlay, eig4};
pub use error::{DrawError, FontProblem, PlotError};
pub use font::{EMBEDDED_FONT, EMBEDDED_FONT_NAME, Font};
pub use nonlinear::{FLOOR, NonlinearInfo, NonlinearOptions, nonlinear_check};
pub use page::{Look, Size, Style, Title, Unit};
pub use simulate::{FallMark, SimulateOptions, Trace, simulate};
pub use text::{TextBox, text_box};

pub(crate) use canvas::Backend;
pub(crate) use page::Page;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// A picture file format, chosen by the output file's extension (case-insensitive).
pub use crate::study::plot::ImageFormat as Format;

impl Format {
    /// The format for the output path `path`: `.png`, `.svg` or `.pdf`, anything else is [`PlotError::Format`].
    pub fn from_path(path: &Path) -> Result<Format, PlotError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("svg") => Ok(Format::Svg),
            Some("pdf") => Ok(Format::Pdf),
            _ => Err(PlotError::Format {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// What drawing a figure, or a step of one, returns.
pub(crate) type DrawResult = Result<(), DrawError>;

/// Converts any plotters error to a [`DrawError`].
pub(crate) fn de<E: std::fmt::Display>(e: E) -> DrawError {
    DrawError(e.to_string())
}

/// A picture, drawn on the [`canvas::Canvas`] every format is made from.
pub(crate) trait Figure {
    /// Draws the whole picture on `root` (already filled white).
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult;
}

/// The SVG document of `fig` drawn on `page`.
pub(crate) fn scene(fig: &impl Figure, page: &Page) -> Result<String, DrawError> {
    let mut body = String::new();
    {
        let root = canvas::Canvas::new(&mut body, page.layout, page.line_scale).into_drawing_area();
        root.fill(&WHITE).map_err(de)?;
        fig.draw(&root)?;
        root.present().map_err(de)?;
    }
    Ok(canvas::document(
        &body,
        page.layout,
        page.width_pt,
        page.height_pt,
    ))
}

/// Draws `fig` on `page` into the file `out`, in the format its extension names: the SVG scene
/// as it is, converted to PDF, or rasterized to PNG at the page's dpi.
///
/// The picture is drawn into a temporary file beside `out` and renamed over it once complete
/// ([`crate::output::staged::Staged`]): a failure leaves the old picture, not half of a new one.
pub(crate) fn render(fig: &impl Figure, out: &Path, page: &Page) -> Result<Format, PlotError> {
    let format = Format::from_path(out)?;
    let wrap = |reason: DrawError| PlotError::Draw {
        path: out.to_path_buf(),
        reason,
    };
    let write = |source: std::io::Error| PlotError::Write {
        path: out.to_path_buf(),
        source,
    };
    let svg = scene(fig, page).map_err(wrap)?;
    let bytes = match format {
        Format::Svg => svg.into_bytes(),
        Format::Pdf => pdf::from_svg(&svg).map_err(wrap)?,
        Format::Png => pdf::png(&svg, page.pixels(), page.dpi).map_err(wrap)?,
    };
    let staged = crate::output::staged::Staged::new(out);
    std::fs::write(staged.path(), bytes).map_err(write)?;
    staged.commit().map_err(write)?;
    Ok(format)
}

/// Checks a page against the smallest layout (in layout pixels) that holds the figure's text.
pub(crate) fn check_size(page: &Page, min: (u32, u32)) -> Result<(), PlotError> {
    let (w, h) = page.layout;
    if w < min.0 || h < min.1 {
        let per_pt = f64::from(w) / page.width_pt;
        let pt = |px: u32| f64::from(px) / per_pt;
        return Err(PlotError::Size {
            width: page.width_pt,
            height: page.height_pt,
            font_pt: page.font_pt,
            min_width: pt(min.0),
            min_height: pt(min.1),
        });
    }
    Ok(())
}
