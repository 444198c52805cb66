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

mod contour;
pub mod control;
mod diagram;
mod eig;
mod error;
mod font;
mod frame;
mod legend;
mod marks;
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
pub use simulate::{SimulateOptions, simulate};
pub use text::{TextBox, text_box};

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

/// A picture that can be drawn on any plotters backend.
pub(crate) trait Figure {
    /// Draws the whole picture on `root` (already filled white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult;
}

/// Draws `fig` into the file `out` of `size` pixels, in the format its extension names.
///
/// The picture is drawn into a temporary file beside `out` and renamed over it once complete
/// ([`crate::output::staged::Staged`]): a failure leaves the old picture, not half of a new one.
pub(crate) fn render(fig: &impl Figure, out: &Path, size: (u32, u32)) -> Result<Format, PlotError> {
    let format = Format::from_path(out)?;
    let wrap = |reason: DrawError| PlotError::Draw {
        path: out.to_path_buf(),
        reason,
    };
    let write = |source: std::io::Error| PlotError::Write {
        path: out.to_path_buf(),
        source,
    };
    let staged = crate::output::staged::Staged::new(out);
    let file = staged.path();
    // The file is made first, so that a folder that does not exist or cannot be written is said as
    // such, not as whatever the backend makes of it (the PNG encoder's `Debug` text).
    if !staged.is_direct() {
        std::fs::File::create(file).map_err(write)?;
    }
    match format {
        Format::Png => {
            // Drawn into memory and encoded here, so that a failed write is an I/O error with its
            // cause (plotters' own PNG writer reports it as a `Debug` value).
            let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
            {
                let backend = BitMapBackend::with_buffer(&mut pixels, size);
                let root = text::CrispText::new(backend).into_drawing_area();
                root.fill(&WHITE).map_err(de).map_err(wrap)?;
                fig.draw(&root).map_err(wrap)?;
                root.present().map_err(de).map_err(wrap)?;
            }
            let (w, h) = size;
            let (rgb, png) = (image::ColorType::Rgb8, image::ImageFormat::Png);
            image::save_buffer_with_format(file, &pixels, w, h, rgb, png).map_err(|e| match e {
                image::ImageError::IoError(e) => write(e),
                other => wrap(DrawError(other.to_string())),
            })?;
        }
        Format::Svg => {
            let root = text::XmlText::new(SVGBackend::new(file, size)).into_drawing_area();
            root.fill(&WHITE).map_err(de).map_err(wrap)?;
            fig.draw(&root).map_err(wrap)?;
            root.present().map_err(de).map_err(wrap)?;
        }
        Format::Pdf => {
            let mut svg = String::new();
            {
                let root =
                    text::XmlText::new(SVGBackend::with_string(&mut svg, size)).into_drawing_area();
                root.fill(&WHITE).map_err(de).map_err(wrap)?;
                fig.draw(&root).map_err(wrap)?;
                root.present().map_err(de).map_err(wrap)?;
            }
            let bytes = pdf::from_svg(&svg).map_err(wrap)?;
            std::fs::write(file, bytes).map_err(write)?;
        }
    }
    staged.commit().map_err(write)?;
    Ok(format)
}

/// Checks a picture size against the smallest that holds the text.
pub(crate) fn check_size(size: (u32, u32), min: (u32, u32)) -> Result<(), PlotError> {
    if size.0 < min.0 || size.1 < min.1 {
        return Err(PlotError::Size {
            width: size.0,
            height: size.1,
            min_width: min.0,
            min_height: min.1,
        });
    }
    Ok(())
}
