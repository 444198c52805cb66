//! Crisp text for bitmap pictures, and text that XML allows for SVG ([`XmlText`]).
//!
//! plotters' `ab_glyph` text renderer places each glyph at its integer advance but ignores the glyph's
//! left side bearing, so letters sit unevenly ("cap size"). [`CrispText`] wraps a backend and draws
//! the text of fonts registered by [`super::Font`] itself, with ab_glyph at sub-pixel positions,
//! kerning and the same anchors and rotations as plotters. Sizes are measured as plotters measures
//! them (advances and kerning), so layouts computed with `estimate_text_size` still hold. Everything
//! else is passed to the wrapped backend unchanged.

use super::font;
use ab_glyph::{Font as _, ScaleFont as _, point};
use plotters::prelude::DrawingBackend;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};

/// A backend whose text is drawn by ab_glyph directly (see the module documentation).
pub struct CrispText<B> {
    inner: B,
}

impl<B> CrispText<B> {
    /// Wraps `inner`.
    pub fn new(inner: B) -> Self {
        CrispText { inner }
    }
}

type Res<B> = Result<(), DrawingErrorKind<<B as DrawingBackend>::ErrorType>>;

/// The methods of a text-wrapping backend that pass everything but text to `self.inner` unchanged.
macro_rules! forward_drawing {
    () => {
        fn get_size(&self) -> (u32, u32) {
            self.inner.get_size()
        }

        fn ensure_prepared(&mut self) -> Res<B> {
            self.inner.ensure_prepared()
        }

        fn present(&mut self) -> Res<B> {
            self.inner.present()
        }

        fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> Res<B> {
            self.inner.draw_pixel(point, color)
        }

        fn draw_line<S: BackendStyle>(
            &mut self,
            from: BackendCoord,
            to: BackendCoord,
            style: &S,
        ) -> Res<B> {
            self.inner.draw_line(from, to, style)
        }

        fn draw_rect<S: BackendStyle>(
            &mut self,
            ul: BackendCoord,
            br: BackendCoord,
            style: &S,
            fill: bool,
        ) -> Res<B> {
            self.inner.draw_rect(ul, br, style, fill)
        }

        fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
            &mut self,
            path: I,
            style: &S,
        ) -> Res<B> {
            self.inner.draw_path(path, style)
        }

        fn draw_circle<S: BackendStyle>(
            &mut self,
            center: BackendCoord,
            radius: u32,
            style: &S,
            fill: bool,
        ) -> Res<B> {
            self.inner.draw_circle(center, radius, style, fill)
        }

        fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
            &mut self,
            vert: I,
            style: &S,
        ) -> Res<B> {
            self.inner.fill_polygon(vert, style)
        }

        fn blit_bitmap(&mut self, pos: BackendCoord, size: (u32, u32), src: &[u8]) -> Res<B> {
            self.inner.blit_bitmap(pos, size, src)
        }
    };
}

impl<B: DrawingBackend> DrawingBackend for CrispText<B> {
    type ErrorType = B::ErrorType;

    forward_drawing!();

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        self.inner.estimate_text_size(text, style)
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Res<B> {
        let Some(f) = font::glyphs(style.family().as_str()) else {
            return self.inner.draw_text(text, style, pos);
        };
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let size = style.size() as f32;
        let sf = f.as_scaled(size);
        let (w, h) = self.inner.estimate_text_size(text, style)?;
        let (w, h) = (w as i32, h as i32);
        let anchor = (style.anchor().h_pos, style.anchor().v_pos);
        let Layout {
            dx, dy, baseline, ..
        } = layout(&f, size, (w, h), anchor);
        let mut pixels: Vec<(i32, i32, f32)> = Vec::new();
        let mut caret = 0.0f32;
        let mut prev = None;
        for c in text.chars() {
            let id = sf.glyph_id(c);
            if let Some(p) = prev {
                caret += sf.kern(p, id);
            }
            let g = id.with_scale_and_position(size, point(caret, baseline));
            if let Some(o) = f.outline_glyph(g) {
                let b = o.px_bounds();
                let (bx, by) = (b.min.x as i32, b.min.y as i32);
                o.draw(|x, y, cov| pixels.push((bx + x as i32, by + y as i32, cov)));
            }
            caret += sf.h_advance(id);
            prev = Some(id);
        }
        let trans = style.transform();
        let (cw, ch) = self.inner.get_size();
        for (x, y, cov) in pixels {
            if cov <= 0.0 {
                continue;
            }
            let (tx, ty) = trans.transform(x + dx, y + dy);
            let (px, py) = (pos.0 + tx, pos.1 + ty);
            if px >= 0 && py >= 0 && (px as u32) < cw && (py as u32) < ch {
                let alpha = color.alpha * f64::from(cov.min(1.0));
                self.inner.draw_pixel(
                    (px, py),
                    BackendColor {
                        alpha,
                        rgb: color.rgb,
                    },
                )?;
            }
        }
        Ok(())
    }
}

/// A backend whose text has its control characters made visible (`\x1b`, see
/// [`crate::doc::visible_controls`]) and the noncharacters U+FFFE and U+FFFF replaced by U+FFFD,
/// for SVG: XML 1.0 forbids them, and a name from a file may hold them. plotters escapes `<`, `>`
/// and `&` itself. Everything else is passed to the wrapped backend unchanged.
pub struct XmlText<B> {
    inner: B,
}

impl<B> XmlText<B> {
    /// Wraps `inner`.
    pub fn new(inner: B) -> Self {
        XmlText { inner }
    }
}

/// `text` as XML 1.0 allows it in character data (see [`XmlText`]).
pub(crate) fn xml_text(text: &str) -> std::borrow::Cow<'_, str> {
    let text = crate::doc::visible_controls(text, true);
    if text.contains(['\u{fffe}', '\u{ffff}']) {
        text.replace(['\u{fffe}', '\u{ffff}'], "\u{fffd}").into()
    } else {
        text
    }
}

impl<B: DrawingBackend> DrawingBackend for XmlText<B> {
    type ErrorType = B::ErrorType;

    forward_drawing!();

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        self.inner.estimate_text_size(&xml_text(text), style)
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Res<B> {
        self.inner.draw_text(&xml_text(text), style, pos)
    }
}

/// The box a text occupies in a picture, in pixels (x right, y down): `x0 <= x1`, `y0 <= y1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextBox {
    /// Left edge.
    pub x0: f64,
    /// Top edge.
    pub y0: f64,
    /// Right edge.
    pub x1: f64,
    /// Bottom edge.
    pub y1: f64,
}

impl TextBox {
    /// The area the two boxes share, 0 if they do not overlap.
    pub fn overlap(&self, other: &TextBox) -> f64 {
        let w = self.x1.min(other.x1) - self.x0.max(other.x0);
        let h = self.y1.min(other.y1) - self.y0.max(other.y0);
        if w > 0.0 && h > 0.0 { w * h } else { 0.0 }
    }
}

/// Where [`CrispText`] puts a text of layout box `(w, h)` (plotters' `estimate_text_size`) anchored
/// at `anchor`: the box's offset from the anchor point, and the baseline and capital height in it.
struct Layout {
    dx: i32,
    dy: i32,
    baseline: f32,
    cap: f32,
}

fn layout(
    f: &ab_glyph::FontRef<'_>,
    size: f32,
    (w, h): (i32, i32),
    anchor: (HPos, VPos),
) -> Layout {
    let sf = f.as_scaled(size);
    let dx = match anchor.0 {
        HPos::Left => 0,
        HPos::Center => -w / 2,
        HPos::Right => -w,
    };
    let dy = match anchor.1 {
        VPos::Top => 0,
        VPos::Center => -h / 2,
        VPos::Bottom => -h,
    };
    // Capitals centred in the layout box (of height `h`, as plotters lays text out).
    let cap = f
        .outline_glyph(sf.scaled_glyph('H'))
        .map(|o| o.px_bounds().height())
        .unwrap_or(0.7 * sf.ascent());
    let baseline = 0.5 * (h as f32 + cap);
    Layout {
        dx,
        dy,
        baseline,
        cap,
    }
}

/// The box of `text` drawn as [`CrispText`] draws it: at `pos`, `px` pixels (plotters' font size,
/// as the SVG's `font-size` × 1.24), anchored at `anchor`, turned clockwise by `quarter_turns` × 90°
/// about `pos`, with `font`'s metrics. Horizontally the box is the text's advance (with kerning);
/// vertically it runs from the top of the capitals to the bottom of the descenders, whatever the
/// letters, so that two lines of text closer than a line height collide.
pub fn text_box(
    font: &super::Font,
    text: &str,
    px: f64,
    anchor: (HPos, VPos),
    quarter_turns: u8,
    pos: (f64, f64),
) -> TextBox {
    let Ok(f) = ab_glyph::FontRef::try_from_slice(font.bytes()) else {
        // Not reached: a font is only registered once it parses.
        return TextBox {
            x0: pos.0,
            y0: pos.1,
            x1: pos.0,
            y1: pos.1,
        };
    };
    let sf = f.as_scaled(px as f32);
    // The layout box, as plotters measures it (`estimate_text_size`, whole pixels).
    let mut width = 0.0f32;
    let mut prev = None;
    for c in text.chars() {
        let id = sf.glyph_id(c);
        width += sf.h_advance(id);
        if let Some(p) = prev {
            width += sf.kern(p, id);
        }
        prev = Some(id);
    }
    let (w, h) = (width as i32, (px / 1.24) as i32);
    let Layout {
        dx,
        dy,
        baseline,
        cap,
    } = layout(&f, px as f32, (w, h), anchor);
    let (x0, x1) = (f64::from(dx), f64::from(dx + w));
    let y0 = f64::from(dy) + f64::from(baseline - cap);
    let y1 = f64::from(dy) + f64::from(baseline - sf.descent());
    // plotters' FontTransform: 90° maps (x, y) to (−y, x), 180° to (−x, −y), 270° to (y, −x).
    let corners = [(x0, y0), (x1, y1)].map(|(x, y)| match quarter_turns % 4 {
        1 => (-y, x),
        2 => (-x, -y),
        3 => (y, -x),
        _ => (x, y),
    });
    let [(ax, ay), (bx, by)] = corners;
    TextBox {
        x0: pos.0 + ax.min(bx),
        y0: pos.1 + ay.min(by),
        x1: pos.0 + ax.max(bx),
        y1: pos.1 + ay.max(by),
    }
}
