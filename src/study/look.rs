//! How a picture is to look on its page, as a user writes it (`--size`, `--dpi`, `--font-size`,
//! `--line-width`, `--title`, `--style`, and the same keys in a study's `[[plot]]`): [`Look`], with
//! [`Size`] and its [`Unit`], [`Style`] and [`Title`]. The pictures resolve it for a figure
//! (`crate::plot`'s page); a study checks its values here, with the rest of the file.

use std::fmt;
use std::str::FromStr;

/// The tick labels' height in layout pixels (the unit every figure's drawing code counts in).
pub const BASE_PX: f64 = 17.0;

/// A unit of [`Size`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// Pixels: of the PNG, and 1/`dpi` in on paper.
    Px,
    /// Points, 1/72 in.
    Pt,
    /// Millimetres.
    Mm,
    /// Centimetres.
    Cm,
    /// Inches.
    In,
}

impl Unit {
    /// Points in one of this unit; `None` for pixels (which depend on the dpi).
    pub fn points(self) -> Option<f64> {
        match self {
            Unit::Px => None,
            Unit::Pt => Some(1.0),
            Unit::Mm => Some(72.0 / 25.4),
            Unit::Cm => Some(720.0 / 25.4),
            Unit::In => Some(72.0),
        }
    }

    /// How a size writes the unit (`px`, `mm`, ...).
    pub fn suffix(self) -> &'static str {
        match self {
            Unit::Px => "px",
            Unit::Pt => "pt",
            Unit::Mm => "mm",
            Unit::Cm => "cm",
            Unit::In => "in",
        }
    }
}

/// A picture's size as written: `89mm`, `3.5in`, `1200px` (the width; the height follows the
/// figure's aspect), or `WxH` with a unit (`1200x800px`, `180x120mm`); a bare `WxH` is in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Size {
    /// The width, in `unit`.
    pub width: f64,
    /// The height, in `unit`; `None`: the figure's aspect.
    pub height: Option<f64>,
    /// The unit of both.
    pub unit: Unit,
}

impl Size {
    /// `width × height` pixels.
    pub fn px(width: u32, height: u32) -> Size {
        Size {
            width: f64::from(width),
            height: Some(f64::from(height)),
            unit: Unit::Px,
        }
    }
}

impl fmt::Display for Size {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.height {
            Some(h) => write!(f, "{}x{}{}", self.width, h, self.unit.suffix()),
            None => write!(f, "{}{}", self.width, self.unit.suffix()),
        }
    }
}

/// The rule a size must follow, as an error says it.
pub const SIZE_RULE: &str = "a width like 89mm, 3.5in, 8.9cm, 252pt or 1200px, or WIDTHxHEIGHT \
     with a unit (180x120mm; a bare 1200x800 is in pixels)";

/// A size or style that cannot be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LookError {
    /// Not a size with a unit.
    #[error("`{0}` is not a picture size: {SIZE_RULE}")]
    NotASize(String),
    /// A size of zero, a negative or an infinite one.
    #[error("`{0}`: a size must be positive and finite")]
    NotPositive(String),
    /// Neither `screen` nor `paper`.
    #[error("`{0}` is not a style: screen or paper")]
    NotAStyle(String),
}

impl FromStr for Size {
    type Err = LookError;

    fn from_str(s: &str) -> Result<Size, LookError> {
        let t = s.trim();
        let bad = || LookError::NotASize(s.to_string());
        let lower = t.to_ascii_lowercase();
        let (body, unit) = [Unit::Px, Unit::Pt, Unit::Mm, Unit::Cm, Unit::In]
            .into_iter()
            .find_map(|u| lower.strip_suffix(u.suffix()).map(|b| (b, Some(u))))
            .unwrap_or((lower.as_str(), None));
        let number = |x: &str| -> Result<f64, LookError> {
            let v: f64 = x.trim().parse().map_err(|_| bad())?;
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(LookError::NotPositive(s.to_string()))
            }
        };
        let (width, height) = match body.split_once('x') {
            Some((w, h)) => (number(w)?, Some(number(h)?)),
            None => (number(body)?, None),
        };
        let unit = match (unit, height) {
            (Some(u), _) => u,
            // A bare `1200x800` is in pixels, as it always was; a bare width says nothing.
            (None, Some(_)) => Unit::Px,
            (None, None) => return Err(bad()),
        };
        Ok(Size {
            width,
            height,
            unit,
        })
    }
}

/// A preset of sizes, text and title.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// 1200 × 800 px (the figure's own size) at 96 dpi, 10.95 pt text (17 px from ascent to descent), a title.
    #[default]
    Screen,
    /// One journal column, 3.5 in wide, 300 dpi, 8 pt text, no title.
    Paper,
}

impl FromStr for Style {
    type Err = LookError;

    fn from_str(s: &str) -> Result<Style, LookError> {
        match s {
            "screen" => Ok(Style::Screen),
            "paper" => Ok(Style::Paper),
            _ => Err(LookError::NotAStyle(s.to_string())),
        }
    }
}

/// The title line of a figure.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Title {
    /// The style's: the figure's own title (and subtitle) for `screen`, none for `paper`.
    #[default]
    Default,
    /// This text instead of the figure's title (the subtitle stays).
    Text(String),
    /// No title and no subtitle (warnings, in red, stay).
    None,
}

/// How a picture is to look on its page, as the user gave it: every field `None` takes the style's
/// default. `Look::default()` is the screen style.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Look {
    /// The preset; `None`: `paper` for a size on paper (mm, cm, in, pt), `screen` otherwise.
    pub style: Option<Style>,
    /// The size; `None`: the style's.
    pub size: Option<Size>,
    /// PNG pixels per inch (and the inch of a size in pixels); `None`: 96 for `screen`, 300 for
    /// `paper`.
    pub dpi: Option<f64>,
    /// The tick labels' size in pt, their em (titles, axis names and legends in proportion);
    /// `None`: 10.95 for `screen`, 8 for `paper`.
    pub font_size: Option<f64>,
    /// The width of the data curves in pt (every other line in proportion); `None`: 2 layout pixels
    /// (1.5 pt at `screen`, 1.1 pt at `paper`).
    pub line_width: Option<f64>,
    /// The title.
    pub title: Title,
}

/// The most pixels a picture (and its layout) has each way.
pub const MAX_PIXELS: f64 = 20_000.0;
/// The font sizes allowed (pt).
pub const FONT_SIZES: (f64, f64) = (2.0, 72.0);
/// The resolutions allowed (dpi).
pub const DPIS: (f64, f64) = (10.0, 2400.0);
/// The line widths allowed (pt).
pub const LINE_WIDTHS: (f64, f64) = (0.05, 20.0);

impl Look {
    /// The look of `style` with nothing else set.
    pub fn style(style: Style) -> Look {
        Look {
            style: Some(style),
            ..Look::default()
        }
    }

    /// A screen picture of `width × height` pixels (what `--size WxH` always gave).
    pub fn pixels(width: u32, height: u32) -> Look {
        Look {
            size: Some(Size::px(width, height)),
            ..Look::default()
        }
    }

    /// The style in effect.
    pub fn effective_style(&self) -> Style {
        self.style.unwrap_or(match self.size {
            Some(s) if s.unit != Unit::Px => Style::Paper,
            _ => Style::Screen,
        })
    }

    /// The first value outside its range, as (what, value, rule); `None` when all are within.
    pub fn out_of_range(&self) -> Option<(&'static str, String, String)> {
        let within = |x: f64, (lo, hi): (f64, f64)| x.is_finite() && (lo..=hi).contains(&x);
        if let Some(d) = self.dpi.filter(|&d| !within(d, DPIS)) {
            return Some((
                "dpi",
                d.to_string(),
                format!("from {} to {}", DPIS.0, DPIS.1),
            ));
        }
        if let Some(f) = self.font_size.filter(|&f| !within(f, FONT_SIZES)) {
            let rule = format!("from {} to {} pt", FONT_SIZES.0, FONT_SIZES.1);
            return Some(("font size", format!("{f} pt"), rule));
        }
        if let Some(w) = self.line_width.filter(|&w| !within(w, LINE_WIDTHS)) {
            let rule = format!("from {} to {} pt", LINE_WIDTHS.0, LINE_WIDTHS.1);
            return Some(("line width", format!("{w} pt"), rule));
        }
        None
    }
}
