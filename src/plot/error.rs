//! The errors of the pictures: [`PlotError`], and the errors it wraps (of a font, a drawing backend,
//! a control picture's checks). Below every other file of `plot`, so that none of them and this one
//! import each other.

use std::path::PathBuf;

use crate::control::{ControlError, FrequencyError};

/// What can go wrong while making a picture.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Stopped by a signal (`stop` of [`plot_study_dir_until`](super::study::plot_study_dir_until)) before every picture was
    /// drawn.
    #[error("stopped after {drawn} of the study's pictures")]
    Stopped {
        /// The pictures drawn before.
        drawn: usize,
    },
    /// The caller's font file does not exist.
    #[error(
        "font {}: no such file (--font FILE takes a TrueType font file; without --font the \
         embedded DejaVu Sans is used)",
        display_paths(.tried)
    )]
    NoFont {
        /// The paths tried, in order.
        tried: Vec<PathBuf>,
    },
    /// The font file exists but cannot be used.
    #[error("font {}", .path.display())]
    BadFont {
        /// The font file.
        path: PathBuf,
        /// Why it cannot be used.
        #[source]
        reason: FontProblem,
    },
    /// The output file's extension names no supported format.
    #[error("{}: unsupported picture format; the file name must end in .png, .svg or .pdf", .path.display())]
    Format {
        /// The output path.
        path: PathBuf,
    },
    /// The output path of an animation names no supported form.
    #[error(
        "{}: unsupported animation file; the name must end in .gif (an animated GIF), .svg or \
         .png (numbered frames beside it: NAME-0001.svg, …), or in / (a folder of \
         frame-0001.svg, …)",
        .path.display()
    )]
    AnimationFormat {
        /// The output path.
        path: PathBuf,
    },
    /// The playback speed is not a positive number.
    #[error("playback speed {0}: must be a finite number greater than 0 (1 is real time)")]
    Playback(f64),
    /// An animation of too many frames.
    #[error("an animation of {count} frames: at most {max}")]
    Frames {
        /// The frames it would have.
        count: usize,
        /// The most allowed.
        max: usize,
    },
    /// The bicycle cannot be placed upright (no pitch puts its front wheel on the ground).
    #[error("the upright bicycle has no configuration with both wheels on the ground")]
    Unplaceable,
    /// The speed range is empty, reversed or not finite, or has fewer than two speeds.
    #[error(
        "invalid speed range {min} to {max} m/s with {count} speeds (need min < max, both finite, count >= 2)"
    )]
    Speeds {
        /// Lowest speed (m/s).
        min: f64,
        /// Highest speed (m/s).
        max: f64,
        /// Number of speeds.
        count: usize,
    },
    /// The y window is empty, reversed or not finite.
    #[error("invalid y window {lo} to {hi} (need lo < hi, both finite)")]
    Window {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// The picture is too small to hold its text.
    #[error(
        "picture size {width:.1} x {height:.1} pt with {font_pt} pt text is too small for this \
         figure: at {font_pt} pt it needs at least {min_width:.1} x {min_height:.1} pt (give a larger \
         --size or a smaller --font-size)"
    )]
    Size {
        /// Requested width (pt).
        width: f64,
        /// Requested height (pt).
        height: f64,
        /// The text size (pt).
        font_pt: f64,
        /// Smallest width accepted at that text size (pt).
        min_width: f64,
        /// Smallest height accepted at that text size (pt).
        min_height: f64,
    },
    /// A page option (size, dpi, font size, line width) is outside its range.
    #[error("picture {what} {value}: must be {rule}")]
    Page {
        /// The option.
        what: String,
        /// The value given.
        value: String,
        /// The rule it breaks.
        rule: String,
    },
    /// The mass matrix is singular or not finite: the equations have no eigenvalues to plot.
    #[error("the mass matrix is singular (det M0 = {det_m0}): no eigenvalues to plot")]
    Singular {
        /// det M0 (kg² m⁴).
        det_m0: f64,
    },
    /// Nothing finite to plot.
    #[error("nothing to plot: no finite eigenvalue in the speed range")]
    NoData,
    /// A results table that cannot be read (missing, damaged, not a designs table).
    #[error("{}: {reason}", .path.display())]
    Table {
        /// The table (or manifest) file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A `[[plot]]` table of the study is wrong (the message names the file, line, key and rule).
    #[error(transparent)]
    Spec(#[from] crate::doc::DocError),
    /// The rows a study plot asks for do not form a grid.
    #[error("plot `{plot}`: {reason}")]
    Slice {
        /// The plot's name.
        plot: String,
        /// What is wrong.
        reason: String,
    },
    /// A control picture's transfer functions or frequencies cannot be made.
    #[error(transparent)]
    Control(#[from] ControlPlotError),
    /// The nonlinear model has no motion at a speed of `plot nonlinear-check`.
    #[error(transparent)]
    Nonlinear(#[from] crate::nonlinear::linearize::LostAt),
    /// The drawing backend failed.
    #[error("drawing {}", .path.display())]
    Draw {
        /// The output path.
        path: PathBuf,
        /// The backend's message.
        #[source]
        reason: DrawError,
    },
    /// The picture file cannot be written (no such folder, no permission, a full disk).
    #[error("cannot write {}", .path.display())]
    Write {
        /// The output path.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
}

fn display_paths(paths: &[PathBuf]) -> String {
    if paths.is_empty() {
        return "nothing".to_string();
    }
    paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// An error of a drawing backend, kept as its message: the PNG and SVG backends' error types
/// differ, and a figure is generic over the backend.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct DrawError(pub String);

/// Why a font file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum FontProblem {
    /// The file cannot be read.
    #[error("cannot read it")]
    Unreadable(#[source] std::io::Error),
    /// It is not a plain file (a folder, a device, a FIFO).
    #[error("it is not a plain file (--font FILE takes a TrueType or OpenType font file)")]
    NotPlain,
    /// It is not a TrueType or OpenType font.
    #[error("not a TrueType/OpenType font")]
    NotAFont,
    /// It is larger than any font.
    #[error(
        "{0}: a font file is a plain file of at most {MAX_FONT_BYTES} bytes (the largest CJK fonts \
         are about 30 MB)"
    )]
    TooLarge(String),
    /// It lacks characters the pictures use.
    #[error("lacks the characters {0:?}")]
    Lacks(String),
    /// plotters refuses it.
    #[error("plotters cannot use this font")]
    Refused,
}

/// The largest font file read: 64 MiB (a font of every CJK character is about 30 MB).
pub const MAX_FONT_BYTES: u64 = 64 << 20;

/// What the control pictures refuse before drawing.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlPlotError {
    /// No speed given.
    #[error("no speed given: name at least one with --speed V")]
    NoSpeed,
    /// More speeds than the picture can tell apart.
    #[error("{0} speeds: at most {MAX_SPEEDS} lines (or panels) fit one picture")]
    TooManySpeeds(usize),
    /// The transfer function cannot be made.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// The frequencies cannot be made.
    #[error(transparent)]
    Frequency(#[from] FrequencyError),
}

/// The most speeds of one [`bode`](super::control::bode) or [`root_locus`](super::control::root_locus) picture.
pub const MAX_SPEEDS: usize = 8;
