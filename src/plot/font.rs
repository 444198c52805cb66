//! Finding and registering the TrueType font the pictures' text is drawn with.
//!
//! plotters (with its `ab_glyph` feature) draws text only with fonts registered at run time, under a
//! family name, from bytes that live for the rest of the process. A font file is therefore read once
//! per process and path, leaked, and registered under a family name of its own (the file stem, then
//! `sans-serif`, which is also what an SVG viewer falls back to).

use super::PlotError;
use plotters::style::text_anchor::Pos;
use plotters::style::{Color, FontFamily, FontStyle, IntoFont, RGBColor, TextStyle};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Where [`Font::load`] looks for a font when the caller names none, in this order: DejaVu Sans
/// (Debian and Ubuntu `fonts-dejavu-core`, Fedora, Arch, Alpine, FreeBSD), Liberation Sans, Noto
/// Sans, FreeSans, then the usual macOS and Windows Arial.
pub const FONT_SEARCH_PATHS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/ttf-dejavu/DejaVuSans.ttf",
    "/usr/local/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/liberation2/LiberationSans-Regular.ttf",
    "/usr/share/fonts/liberation-sans/LiberationSans-Regular.ttf",
    "/usr/share/fonts/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/noto/NotoSans-Regular.ttf",
    "/usr/share/fonts/noto/NotoSans-Regular.ttf",
    "/usr/share/fonts/google-noto/NotoSans-Regular.ttf",
    "/usr/share/fonts/truetype/freefont/FreeSans.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
    "/Library/Fonts/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

/// A TrueType font registered with plotters, ready to draw text.
#[derive(Debug, Clone)]
pub struct Font {
    path: PathBuf,
    family: &'static str,
    greek: bool,
}

/// The fonts registered so far in this process, by path.
static REGISTERED: Mutex<Vec<Font>> = Mutex::new(Vec::new());

/// The parsed fonts by family name, for [`super::text::CrispText`].
static GLYPHS: Mutex<Vec<(&'static str, ab_glyph::FontRef<'static>)>> = Mutex::new(Vec::new());

/// The parsed font registered under `family`, if it is one of ours.
pub(crate) fn glyphs(family: &str) -> Option<ab_glyph::FontRef<'static>> {
    let g = GLYPHS.lock().unwrap_or_else(|e| e.into_inner());
    g.iter().find(|(f, _)| *f == family).map(|(_, r)| r.clone())
}

/// The characters every label needs; a font lacking one is not used.
const NEEDED: &str = "0123456789.-+()/|: abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ";

impl Font {
    /// The font to draw with: the file `explicit` if given (an error if it is missing or not a usable
    /// TrueType/OpenType font), otherwise the first usable file of [`FONT_SEARCH_PATHS`], preferring
    /// one with Greek letters. Reads no environment variables.
    ///
    /// Errors: [`PlotError::NoFont`] listing the paths tried, or [`PlotError::BadFont`] for an
    /// explicit file that exists but cannot be used.
    pub fn load(explicit: Option<&Path>) -> Result<Font, PlotError> {
        if let Some(path) = explicit {
            if !path.is_file() {
                return Err(PlotError::NoFont {
                    tried: vec![path.to_path_buf()],
                });
            }
            return register(path).map_err(|reason| PlotError::BadFont {
                path: path.to_path_buf(),
                reason,
            });
        }
        let mut tried = Vec::new();
        let mut without_greek = None;
        for p in FONT_SEARCH_PATHS {
            let path = Path::new(p);
            tried.push(path.to_path_buf());
            if !path.is_file() {
                continue;
            }
            match register(path) {
                Ok(f) if f.greek => return Ok(f),
                Ok(f) => {
                    without_greek.get_or_insert(f);
                }
                Err(_) => {}
            }
        }
        without_greek.ok_or(PlotError::NoFont { tried })
    }

    /// The font file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The family name it is registered under with plotters (also the SVG `font-family`).
    pub fn family(&self) -> &'static str {
        self.family
    }

    /// Whether the font has the Greek letters the labels use (λ); without them labels spell
    /// `lambda`.
    pub fn has_greek(&self) -> bool {
        self.greek
    }

    /// "λ", or "lambda" for a font without Greek letters.
    pub(crate) fn lambda(&self) -> &'static str {
        if self.greek { "λ" } else { "lambda" }
    }

    /// A text style of `px` pixels in colour `color`.
    pub(crate) fn text(&self, px: f64, color: RGBColor) -> TextStyle<'static> {
        TextStyle {
            font: (FontFamily::Name(self.family), px).into_font(),
            color: color.to_backend_color(),
            pos: Pos::default(),
        }
    }
}

/// Why a font file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum FontProblem {
    /// The file cannot be read.
    #[error("cannot read: {0}")]
    Unreadable(std::io::Error),
    /// It is not a TrueType or OpenType font.
    #[error("not a TrueType/OpenType font")]
    NotAFont,
    /// It lacks characters the pictures use.
    #[error("lacks the characters {0:?}")]
    Lacks(String),
    /// plotters refuses it.
    #[error("plotters cannot use this font")]
    Refused,
}

/// Reads, checks and registers the font at `path` (once per process and path).
fn register(path: &Path) -> Result<Font, FontProblem> {
    let key = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    let mut reg = REGISTERED.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(f) = reg.iter().find(|f| f.path == key) {
        return Ok(f.clone());
    }
    let bytes = std::fs::read(path).map_err(FontProblem::Unreadable)?;
    let (greek, missing) = {
        use ab_glyph::Font as _;
        let font = ab_glyph::FontRef::try_from_slice(&bytes).map_err(|_| FontProblem::NotAFont)?;
        let has = |c: char| font.glyph_id(c).0 != 0;
        (
            has('λ'),
            NEEDED
                .chars()
                .filter(|&c| c != ' ' && !has(c))
                .collect::<String>(),
        )
    };
    if !missing.is_empty() {
        return Err(FontProblem::Lacks(missing));
    }
    let stem = key
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("font")
        .replace([',', '"', '\''], "");
    let mut family = format!("{stem}, sans-serif");
    let mut n = 2;
    while reg.iter().any(|f| f.family == family) {
        family = format!("{stem}-{n}, sans-serif");
        n += 1;
    }
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    let family: &'static str = Box::leak(family.into_boxed_str());
    plotters::style::register_font(family, FontStyle::Normal, bytes)
        .map_err(|_| FontProblem::Refused)?;
    let parsed = ab_glyph::FontRef::try_from_slice(bytes).map_err(|_| FontProblem::NotAFont)?;
    GLYPHS
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .push((family, parsed));
    let font = Font {
        path: key,
        family,
        greek,
    };
    reg.push(font.clone());
    Ok(font)
}
