//! A picture's page: its size on paper, the PNG's resolution, the text size in points, the title, the
//! line width ([`Look`], as the user gives them; [`Page`], resolved for one figure).
//!
//! A figure is laid out in *layout pixels*, the unit its drawing code counts in: the tick labels are
//! [`BASE_PX`] layout pixels from ascent to descent (an em of 14.6 for DejaVu Sans), so the
//! layout's size in those pixels is the page's size in points times that em over the font size.
//! The SVG maps the layout onto the page with its view box (the file's `width` and `height` are in
//! pt); the PDF's page is the same size; the PNG is the page at `dpi` pixels per inch. The text then
//! stays the size it says at any figure size: a 7 in figure at 8 pt has twice the room of a 3.5 in
//! one, not twice the text.
//!
//! Two styles give the defaults: `screen` (1200 × 800 px at 96 dpi, 10.95 pt text, which is the 17
//! px labels whipple always drew, with a title) and `paper` (a single journal column, 3.5 in wide,
//! height by the figure's aspect, 300 dpi, 8 pt text, no title). Without `style`, a size in mm,
//! cm, in or pt chooses `paper`, and a size in px (or none) `screen`.

use super::error::PlotError;
use super::font::Font;
pub(crate) use crate::study::look::BASE_PX;
use crate::study::look::{DPIS, FONT_SIZES, LINE_WIDTHS, MAX_PIXELS};
pub use crate::study::look::{Look, Size, Style, Title, Unit};

/// The width of the data curves in layout pixels, which `line_width` sets in pt (every other line
/// keeps its proportion to it).
pub(crate) const BASE_LINE_PX: f64 = 2.0;

impl Look {
    /// The page of a figure whose own size is `reference` pixels at the screen style (its aspect
    /// gives a missing height); at the paper style one journal column wide.
    pub(crate) fn page(&self, reference: (u32, u32), font: &Font) -> Result<Page, PlotError> {
        self.page_in_columns(reference, 1, font)
    }

    /// [`Look::page`] of a figure that a paper sets `columns` journal columns wide (3.5 in each,
    /// 7 in for two: the four panels of `eig4`).
    pub(crate) fn page_in_columns(
        &self,
        reference: (u32, u32),
        columns: u8,
        font: &Font,
    ) -> Result<Page, PlotError> {
        // The tick labels' em (the font size) in layout pixels: [`BASE_PX`] is their ascent to
        // descent, as plotters and ab_glyph scale text.
        let em_px = BASE_PX * font.em_ratio();
        let style = self.effective_style();
        let bad = |what: &str, value: String, rule: String| PlotError::Page {
            what: what.to_string(),
            value,
            rule,
        };
        let dpi = self.dpi.unwrap_or(match style {
            Style::Screen => 96.0,
            Style::Paper => 300.0,
        });
        if !(dpi.is_finite() && (DPIS.0..=DPIS.1).contains(&dpi)) {
            return Err(bad(
                "dpi",
                dpi.to_string(),
                format!("from {} to {}", DPIS.0, DPIS.1),
            ));
        }
        let font_pt = self.font_size.unwrap_or(match style {
            // The layout pixel is a pixel at 96 dpi: the pictures whipple always drew.
            Style::Screen => em_px * 72.0 / 96.0,
            Style::Paper => 8.0,
        });
        if !(font_pt.is_finite() && (FONT_SIZES.0..=FONT_SIZES.1).contains(&font_pt)) {
            return Err(bad(
                "font size",
                format!("{font_pt} pt"),
                format!("from {} to {} pt", FONT_SIZES.0, FONT_SIZES.1),
            ));
        }
        let aspect = f64::from(reference.1) / f64::from(reference.0);
        let size = self.size.unwrap_or(match style {
            Style::Screen => Size::px(reference.0, reference.1),
            Style::Paper => Size {
                width: 3.5 * f64::from(columns.max(1)),
                height: None,
                unit: Unit::In,
            },
        });
        let to_pt = |x: f64| match size.unit.points() {
            Some(p) => x * p,
            None => x * 72.0 / dpi,
        };
        let width_pt = to_pt(size.width);
        let height_pt = size.height.map_or(width_pt * aspect, to_pt);
        let px = |pt: f64| pt * dpi / 72.0;
        if px(width_pt).round() < 1.0 || px(height_pt).round() < 1.0 {
            return Err(bad(
                "size",
                size.to_string(),
                format!("at least one pixel each way at {dpi} dpi"),
            ));
        }
        if px(width_pt) > MAX_PIXELS || px(height_pt) > MAX_PIXELS {
            return Err(bad(
                "size",
                format!("{size} at {dpi} dpi"),
                format!(
                    "at most {MAX_PIXELS} pixels each way (this is {:.0} x {:.0})",
                    px(width_pt),
                    px(height_pt)
                ),
            ));
        }
        let scale = em_px / font_pt;
        let layout = (
            (width_pt * scale).round().max(1.0) as u32,
            (height_pt * scale).round().max(1.0) as u32,
        );
        if f64::from(layout.0) > MAX_PIXELS || f64::from(layout.1) > MAX_PIXELS {
            return Err(bad(
                "size",
                format!("{size} with {font_pt} pt text"),
                format!("at most {MAX_PIXELS} font-size/17 units each way"),
            ));
        }
        let line_scale = match self.line_width {
            None => 1.0,
            Some(w) if w.is_finite() && (LINE_WIDTHS.0..=LINE_WIDTHS.1).contains(&w) => {
                w * scale / BASE_LINE_PX
            }
            Some(w) => {
                return Err(bad(
                    "line width",
                    format!("{w} pt"),
                    format!("from {} to {} pt", LINE_WIDTHS.0, LINE_WIDTHS.1),
                ));
            }
        };
        let title = match (&self.title, style) {
            (Title::Default, Style::Paper) => Title::None,
            (t, _) => t.clone(),
        };
        Ok(Page {
            width_pt,
            height_pt,
            dpi,
            font_pt,
            layout,
            line_scale,
            title,
        })
    }
}

/// A figure's page, resolved from a [`Look`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Page {
    /// The page's width (pt).
    pub(crate) width_pt: f64,
    /// The page's height (pt).
    pub(crate) height_pt: f64,
    /// PNG pixels per inch.
    pub(crate) dpi: f64,
    /// The tick labels' size (pt).
    pub(crate) font_pt: f64,
    /// The figure's size in layout pixels (the page at the tick labels' em in layout pixels /
    /// `font_pt` per pt).
    pub(crate) layout: (u32, u32),
    /// Every stroke's width against the drawing code's (from `line_width`).
    pub(crate) line_scale: f64,
    /// The title: never [`Title::Default`] for the paper style.
    pub(crate) title: Title,
}

impl Page {
    /// The PNG's size in pixels.
    pub(crate) fn pixels(&self) -> (u32, u32) {
        let px = |pt: f64| ((pt * self.dpi / 72.0).round() as u32).max(1);
        (px(self.width_pt), px(self.height_pt))
    }

    /// A layout of `layout` pixels at the screen scale (tests: a figure drawn as before).
    #[cfg(test)]
    pub(crate) fn screen(layout: (u32, u32)) -> Page {
        Look::pixels(layout.0, layout.1)
            .page(layout, &Font::embedded())
            .expect("a screen page")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_their_units() {
        let s: Size = "89mm".parse().unwrap();
        assert_eq!((s.width, s.height, s.unit), (89.0, None, Unit::Mm));
        let s: Size = "1200x800".parse().unwrap();
        assert_eq!((s.width, s.height, s.unit), (1200.0, Some(800.0), Unit::Px));
        let s: Size = "180X120mm".parse().unwrap();
        assert_eq!((s.width, s.height, s.unit), (180.0, Some(120.0), Unit::Mm));
        let s: Size = "3.5in".parse().unwrap();
        assert_eq!(s.unit, Unit::In);
        for bad in [
            "",
            "89",
            "mm",
            "-3in",
            "0x5px",
            "3.5 furlongs",
            "nanin",
            "1e400in",
        ] {
            assert!(bad.parse::<Size>().is_err(), "{bad}");
        }
    }

    #[test]
    fn a_column_is_252_pt_and_keeps_its_font_size() {
        let look = Look {
            size: Some("89mm".parse().unwrap()),
            ..Look::default()
        };
        let p = look.page((1200, 800), &Font::embedded()).unwrap();
        assert!((p.width_pt - 252.283).abs() < 1e-3, "{}", p.width_pt);
        assert!((p.height_pt - p.width_pt * 2.0 / 3.0).abs() < 1e-9);
        assert_eq!(p.font_pt, 8.0);
        assert_eq!(p.title, Title::None);
        assert_eq!(p.pixels(), (1051, 701));
        // The screen default is the picture it always was.
        let p = Look::default()
            .page((1200, 800), &Font::embedded())
            .unwrap();
        assert_eq!((p.layout, p.pixels()), ((1200, 800), (1200, 800)));
        assert_eq!(p.title, Title::Default);
        let p = Look::default()
            .page((1600, 1200), &Font::embedded())
            .unwrap();
        assert_eq!(p.layout, (1600, 1200));
    }

    #[test]
    fn bad_pages_are_refused_with_the_rule() {
        let look = Look {
            font_size: Some(0.5),
            ..Look::default()
        };
        let e = look
            .page((1200, 800), &Font::embedded())
            .unwrap_err()
            .to_string();
        assert!(e.contains("font size") && e.contains("0.5 pt"), "{e}");
        let look = Look {
            size: Some("2m".parse().unwrap_or(Size::px(30000, 10))),
            ..Look::default()
        };
        assert!(look.page((1200, 800), &Font::embedded()).is_err());
        let look = Look {
            dpi: Some(f64::NAN),
            ..Look::default()
        };
        assert!(look.page((1200, 800), &Font::embedded()).is_err());
    }
}
