//! Text: what XML allows of it ([`xml_text`]), where a text is placed in its layout box ([`place`])
//! and the box it covers ([`text_box`]), which the canvas (`canvas.rs`) and the figures' label
//! placement share, so a label is measured where the SVG puts it.

use ab_glyph::{Font as _, ScaleFont as _};
use plotters_backend::text_anchor::{HPos, VPos};

/// `text` as XML 1.0 allows it in character data: control characters made visible (`\x1b`, see
/// [`crate::doc::visible_controls`]) and the noncharacters U+FFFE and U+FFFF replaced by U+FFFD, since
/// a name from a file may hold them.
pub(crate) fn xml_text(text: &str) -> std::borrow::Cow<'_, str> {
    let text = crate::doc::visible_controls(text, true);
    if text.contains(['\u{fffe}', '\u{ffff}']) {
        text.replace(['\u{fffe}', '\u{ffff}'], "\u{fffd}").into()
    } else {
        text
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

/// Where a text of layout box `(w, h)` (plotters' `estimate_text_size`) anchored at `anchor` is
/// drawn: the box's offset from the anchor point, and the baseline and capital height in it.
pub(crate) struct Layout {
    /// The box's left edge from the anchor point.
    pub(crate) dx: i32,
    /// The box's top edge from the anchor point.
    pub(crate) dy: i32,
    /// The baseline from the box's top.
    pub(crate) baseline: f32,
    /// The capitals' height.
    pub(crate) cap: f32,
}

/// The [`Layout`] of a text `size` px (ab_glyph's scale) in `f`.
pub(crate) fn place(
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

/// The box of `text` drawn as the canvas draws it: at `pos`, `px` pixels (plotters' font size,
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
    } = place(&f, px as f32, (w, h), anchor);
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
