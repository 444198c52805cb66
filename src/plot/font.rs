//! The TrueType font the pictures' text is drawn with: the embedded DejaVu Sans, or a file the caller
//! names (`--font`).
//!
//! plotters (with its `ab_glyph` feature) draws text only with fonts registered at run time, under a
//! family name, from bytes that live for the rest of the process. A font file is therefore read once
//! per process and path, leaked, and registered under a family name of its own (the file stem, then
//! `sans-serif`, which is also what an SVG viewer falls back to); the embedded font is registered as
//! `DejaVuSans, sans-serif`.

use super::error::{FontProblem, MAX_FONT_BYTES, PlotError};
use plotters::style::text_anchor::Pos;
use plotters::style::{Color, FontFamily, FontStyle, IntoFont, RGBColor, TextStyle};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The font every picture is drawn with unless the caller names another: DejaVu Sans 2.37
/// (Debian's `fonts-dejavu-core`, byte for byte its `DejaVuSans.ttf`), embedded in the binary so
/// that every machine draws the same pixels. Its licence is `src/plot/fonts/DejaVuSans-LICENSE.txt`.
pub const EMBEDDED_FONT: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");

/// The name the embedded font is reported under.
pub const EMBEDDED_FONT_NAME: &str = "DejaVu Sans 2.37 (embedded)";

/// A TrueType font registered with plotters, ready to draw text.
#[derive(Debug, Clone)]
pub struct Font {
    /// The file, or `None` for [`EMBEDDED_FONT`].
    path: Option<PathBuf>,
    bytes: &'static [u8],
    family: &'static str,
    name: &'static str,
    face: &'static str,
    greek: bool,
}

/// The fonts registered so far in this process, by path.
static REGISTERED: Mutex<Vec<Font>> = Mutex::new(Vec::new());

/// The fonts registered so far, in order.
pub(crate) fn registered() -> Vec<Font> {
    REGISTERED.lock().unwrap_or_else(|e| e.into_inner()).clone()
}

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
    /// TrueType/OpenType font), otherwise the embedded DejaVu Sans ([`EMBEDDED_FONT`]). Reads no
    /// environment variables and no system font.
    ///
    /// Errors: [`PlotError::NoFont`] for an explicit file that does not exist, or
    /// [`PlotError::BadFont`] for one that exists but cannot be used.
    pub fn load(explicit: Option<&Path>) -> Result<Font, PlotError> {
        let Some(path) = explicit else {
            return Ok(Font::embedded());
        };
        // What is there but is no file (a folder, a device, a FIFO) is a bad font, said as such by
        // `read_font`; only a path with nothing there is a missing one.
        if !path.exists() {
            return Err(PlotError::NoFont {
                tried: vec![path.to_path_buf()],
            });
        }
        register(Some(path)).map_err(|reason| PlotError::BadFont {
            path: path.to_path_buf(),
            reason,
        })
    }

    /// The embedded DejaVu Sans ([`EMBEDDED_FONT`]), registered once per process.
    pub fn embedded() -> Font {
        register(None).expect("the embedded DejaVu Sans is a usable font")
    }

    /// The font file; `None` for the embedded font.
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// What the font is: its file, or [`EMBEDDED_FONT_NAME`].
    pub fn describe(&self) -> String {
        match &self.path {
            Some(p) => p.display().to_string(),
            None => EMBEDDED_FONT_NAME.to_string(),
        }
    }

    /// The font's bytes (a TrueType/OpenType file), for a PDF's font database.
    pub fn bytes(&self) -> &'static [u8] {
        self.bytes
    }

    /// The family name it is registered under with plotters (unique to this font file; never
    /// written into a picture).
    pub fn family(&self) -> &'static str {
        self.family
    }

    /// The family the font file gives itself (`DejaVu Sans` for the embedded font): what an SVG
    /// names, since it is what font databases (a browser's, usvg's) know the font by.
    pub fn family_name(&self) -> &'static str {
        self.name
    }

    /// The em (the font size) against the ascent-to-descent height that plotters and ab_glyph
    /// scale text by (0.859 for DejaVu Sans).
    pub fn em_ratio(&self) -> f64 {
        use ab_glyph::Font as _;
        ab_glyph::FontRef::try_from_slice(self.bytes).map_or(1.0, |f| {
            f64::from(f.units_per_em().unwrap_or(2048.0)) / f64::from(f.height_unscaled())
        })
    }

    /// The face within its family as SVG attributes (` font-weight="700"`, ` font-style="italic"`;
    /// empty for the regular face, as the embedded font is).
    pub fn face_attributes(&self) -> &'static str {
        self.face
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

/// Reads the font file at `path`, refusing what is no plain file or larger than [`MAX_FONT_BYTES`]
/// before reading it (`--font /dev/zero` or a 3 GB file would be read whole).
fn read_font(path: &Path) -> Result<Vec<u8>, FontProblem> {
    use std::io::Read;
    let meta = std::fs::metadata(path).map_err(FontProblem::Unreadable)?;
    if !meta.is_file() {
        return Err(FontProblem::NotPlain);
    }
    if meta.len() > MAX_FONT_BYTES {
        return Err(FontProblem::TooLarge(format!(
            "it has {} bytes",
            meta.len()
        )));
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_FONT_BYTES + 1).read_to_end(&mut bytes))
        .map_err(FontProblem::Unreadable)?;
    if bytes.len() as u64 > MAX_FONT_BYTES {
        return Err(FontProblem::TooLarge("it grew while read".to_string()));
    }
    Ok(bytes)
}

/// The family name a font file gives itself (its first, in the name table's order), and its face
/// within the family as SVG attributes (` font-weight="700"`, ` font-style="italic"`; empty for a
/// regular face).
fn own_family(bytes: &[u8]) -> Result<(String, String), FontProblem> {
    let mut db = usvg::fontdb::Database::new();
    db.load_font_data(bytes.to_vec());
    let face = db.faces().next().ok_or(FontProblem::NotAFont)?;
    let name = face
        .families
        .first()
        .map(|(name, _)| name.clone())
        .filter(|name| !name.trim().is_empty())
        .ok_or(FontProblem::NotAFont)?;
    let mut attrs = String::new();
    if face.weight.0 != 400 {
        attrs.push_str(&format!(" font-weight=\"{}\"", face.weight.0));
    }
    match face.style {
        usvg::fontdb::Style::Normal => {}
        usvg::fontdb::Style::Italic => attrs.push_str(" font-style=\"italic\""),
        usvg::fontdb::Style::Oblique => attrs.push_str(" font-style=\"oblique\""),
    }
    Ok((name, attrs))
}

/// Reads, checks and registers the font at `path`, or the embedded font for `None` (once per
/// process and path).
fn register(path: Option<&Path>) -> Result<Font, FontProblem> {
    let key = path.map(|p| p.canonicalize().unwrap_or_else(|_| p.to_path_buf()));
    let mut reg = REGISTERED.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(f) = reg.iter().find(|f| f.path == key) {
        return Ok(f.clone());
    }
    let read;
    let bytes: &[u8] = match path {
        Some(p) => {
            read = read_font(p)?;
            &read
        }
        None => EMBEDDED_FONT,
    };
    let (greek, missing) = {
        use ab_glyph::Font as _;
        let font = ab_glyph::FontRef::try_from_slice(bytes).map_err(|_| FontProblem::NotAFont)?;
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
    // The embedded font takes the family name the system's DejaVuSans.ttf had, so SVG files name
    // the same family as before.
    let stem = key
        .as_deref()
        .and_then(|k| k.file_stem())
        .and_then(|s| s.to_str())
        .unwrap_or(if key.is_none() { "DejaVuSans" } else { "font" })
        .replace([',', '"', '\''], "");
    let mut family = format!("{stem}, sans-serif");
    let mut n = 2;
    while reg.iter().any(|f| f.family == family) {
        family = format!("{stem}-{n}, sans-serif");
        n += 1;
    }
    let bytes: &'static [u8] = match path {
        Some(_) => Box::leak(bytes.to_vec().into_boxed_slice()),
        None => EMBEDDED_FONT,
    };
    let family: &'static str = Box::leak(family.into_boxed_str());
    plotters::style::register_font(family, FontStyle::Normal, bytes)
        .map_err(|_| FontProblem::Refused)?;
    let parsed = ab_glyph::FontRef::try_from_slice(bytes).map_err(|_| FontProblem::NotAFont)?;
    GLYPHS
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .push((family, parsed));
    let (name, face) = own_family(bytes)?;
    let name: &'static str = Box::leak(name.into_boxed_str());
    let face: &'static str = Box::leak(face.into_boxed_str());
    let font = Font {
        path: key,
        bytes,
        family,
        name,
        face,
        greek,
    };
    reg.push(font.clone());
    Ok(font)
}
