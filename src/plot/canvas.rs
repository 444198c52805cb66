//! The one surface every figure is drawn on: a plotters backend that writes an SVG scene
//! ([`Canvas`]), from which the SVG file, the PDF (`pdf.rs`) and the PNG (rasterized by resvg, with
//! anti-aliasing) are all made, so the three show the same picture.
//!
//! plotters hands a backend whole layout pixels; what the figures compute in floating point (data
//! curves, markers, wheels, surfaces, heat-map cells) they draw as [`Fine`] elements, whose
//! coordinates reach the SVG unrounded (two decimals of a layout pixel). [`Map2d`] maps a chart's
//! data to those coordinates exactly as plotters maps them to whole pixels, less the rounding.
//!
//! Text is written as SVG text in the family the font file names itself (`DejaVu Sans`), placed as
//! `text::text_box` measures it: the left end (or centre, or right end) at the anchor, the baseline
//! where the capitals are centred in plotters' layout box, the size such that the font's ascent to
//! descent is plotters' size in layout pixels (as ab_glyph scales it).

use super::font;
use super::text::xml_text;
use ab_glyph::Font as _;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters::style::RGBColor;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind, FontTransform,
};
use std::fmt::Write as _;

/// The error a canvas never returns (writing into a `String` cannot fail).
#[derive(Debug)]
pub(crate) struct Never;

impl std::fmt::Display for Never {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("no error")
    }
}

impl std::error::Error for Never {}

/// An SVG scene of `size` layout pixels, written into a string (see the module documentation).
pub(crate) struct Canvas<'a> {
    size: (u32, u32),
    body: &'a mut String,
    line_scale: f64,
}

/// What a figure's drawing code may be generic over: a backend that is a [`Canvas`].
pub(crate) trait Backend: DrawingBackend {
    /// Draws a [`Fine`] element, unrounded.
    fn fine(&mut self, element: &Fine);
}

impl Backend for Canvas<'_> {
    fn fine(&mut self, element: &Fine) {
        let col = |c: &RGBColor, alpha: f64| BackendColor {
            alpha,
            rgb: (c.0, c.1, c.2),
        };
        match element {
            Fine::Path {
                pts,
                color,
                alpha,
                width,
            } => self.polyline(pts, col(color, *alpha), *width),
            Fine::Polygon { pts, color, alpha } => self.polygon(pts, col(color, *alpha)),
            Fine::Patch { pts, color } => self.patch(pts, col(color, 1.0)),
            Fine::Circle {
                c,
                r,
                color,
                alpha,
                fill,
                width,
            } => self.circle(*c, *r, col(color, *alpha), *fill, *width),
        }
    }
}

/// `x` for an SVG attribute: at most two decimals, no trailing zeros, no `-0`.
fn num(x: f64) -> String {
    let r = (x * 100.0).round() / 100.0;
    if r == 0.0 {
        return "0".to_string();
    }
    let s = format!("{r:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn color(c: BackendColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.rgb.0, c.rgb.1, c.rgb.2)
}

/// ` opacity="a"` unless opaque.
fn opacity(c: BackendColor) -> String {
    if c.alpha >= 1.0 {
        String::new()
    } else {
        format!(" opacity=\"{}\"", num_fine(c.alpha))
    }
}

fn num_fine(x: f64) -> String {
    let s = format!("{:.3}", x.clamp(0.0, 1.0));
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn points<I: IntoIterator<Item = (f64, f64)>>(pts: I) -> String {
    let mut out = String::new();
    for (i, (x, y)) in pts.into_iter().enumerate() {
        if i > 0 {
            out.push(' ');
        }
        let _ = write!(out, "{},{}", num(x), num(y));
    }
    out
}

fn whole(p: BackendCoord) -> (f64, f64) {
    (f64::from(p.0), f64::from(p.1))
}

/// The SVG document of the scene `body` of `size` layout pixels on a page `width_pt` × `height_pt`
/// points.
pub(crate) fn document(body: &str, size: (u32, u32), width_pt: f64, height_pt: f64) -> String {
    let (w, h) = size;
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}pt\" height=\"{}pt\" \
         viewBox=\"0 0 {w} {h}\">\n{body}</svg>\n",
        num(width_pt),
        num(height_pt),
    )
}

impl<'a> Canvas<'a> {
    /// An empty scene of `size` layout pixels written into `body`, whose strokes are `line_scale`
    /// times the widths the drawing code asks for.
    pub(crate) fn new(body: &'a mut String, size: (u32, u32), line_scale: f64) -> Canvas<'a> {
        Canvas {
            size,
            body,
            line_scale,
        }
    }

    fn stroke_width(&self, w: f64) -> String {
        num(w * self.line_scale)
    }

    fn polyline(&mut self, pts: &[(f64, f64)], c: BackendColor, width: f64) {
        if c.alpha == 0.0 || pts.len() < 2 {
            return;
        }
        let _ = writeln!(
            self.body,
            "<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\" \
             stroke-linecap=\"round\"{} points=\"{}\"/>",
            color(c),
            self.stroke_width(width),
            opacity(c),
            points(pts.iter().copied())
        );
    }

    fn polygon(&mut self, pts: &[(f64, f64)], c: BackendColor) {
        if c.alpha == 0.0 || pts.len() < 3 {
            return;
        }
        let _ = writeln!(
            self.body,
            "<polygon fill=\"{}\"{} points=\"{}\"/>",
            color(c),
            opacity(c),
            points(pts.iter().copied())
        );
    }

    fn patch(&mut self, pts: &[(f64, f64)], c: BackendColor) {
        if pts.len() < 3 {
            return;
        }
        let _ = writeln!(
            self.body,
            "<polygon fill=\"{0}\" stroke=\"{0}\" stroke-width=\"0.33\" \
             stroke-linejoin=\"round\" points=\"{1}\"/>",
            color(c),
            points(pts.iter().copied())
        );
    }

    fn circle(&mut self, c: (f64, f64), r: f64, col: BackendColor, fill: bool, width: f64) {
        if col.alpha == 0.0 {
            return;
        }
        let paint = if fill {
            format!("fill=\"{}\" stroke=\"none\"", color(col))
        } else {
            format!(
                "fill=\"none\" stroke=\"{}\" stroke-width=\"{}\"",
                color(col),
                self.stroke_width(width)
            )
        };
        let _ = writeln!(
            self.body,
            "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" {paint}{}/>",
            num(c.0),
            num(c.1),
            num(r),
            opacity(col)
        );
    }
}

impl DrawingBackend for Canvas<'_> {
    type ErrorType = Never;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Never>> {
        Ok(())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Never>> {
        Ok(())
    }

    fn draw_pixel(
        &mut self,
        p: BackendCoord,
        c: BackendColor,
    ) -> Result<(), DrawingErrorKind<Never>> {
        if c.alpha > 0.0 {
            let _ = writeln!(
                self.body,
                "<rect x=\"{}\" y=\"{}\" width=\"1\" height=\"1\" fill=\"{}\"{}/>",
                p.0,
                p.1,
                color(c),
                opacity(c)
            );
        }
        Ok(())
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Never>> {
        let c = style.color();
        if c.alpha > 0.0 {
            let _ = writeln!(
                self.body,
                "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-width=\"{}\"{}/>",
                from.0,
                from.1,
                to.0,
                to.1,
                color(c),
                self.stroke_width(f64::from(style.stroke_width())),
                opacity(c)
            );
        }
        Ok(())
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        ul: BackendCoord,
        br: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Never>> {
        let c = style.color();
        if c.alpha == 0.0 {
            return Ok(());
        }
        let paint = if fill {
            format!("fill=\"{}\"", color(c))
        } else {
            format!(
                "fill=\"none\" stroke=\"{}\" stroke-width=\"{}\"",
                color(c),
                self.stroke_width(f64::from(style.stroke_width()))
            )
        };
        let _ = writeln!(
            self.body,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" {paint}{}/>",
            ul.0.min(br.0),
            ul.1.min(br.1),
            (br.0 - ul.0).abs(),
            (br.1 - ul.1).abs(),
            opacity(c)
        );
        Ok(())
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Never>> {
        let pts: Vec<(f64, f64)> = path.into_iter().map(whole).collect();
        self.polyline(&pts, style.color(), f64::from(style.stroke_width()));
        Ok(())
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Never>> {
        let w = f64::from(style.stroke_width());
        self.circle(whole(center), f64::from(radius), style.color(), fill, w);
        Ok(())
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Never>> {
        let pts: Vec<(f64, f64)> = vert.into_iter().map(whole).collect();
        self.polygon(&pts, style.color());
        Ok(())
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Never>> {
        let text = xml_text(text);
        let ((x0, y0), (x1, y1)) = style
            .layout_box(&text)
            .map_err(|_| DrawingErrorKind::FontError(Box::new(Never)))?;
        Ok(((x1 - x0) as u32, (y1 - y0) as u32))
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Never>> {
        let c = style.color();
        if c.alpha == 0.0 || text.trim().is_empty() {
            return Ok(());
        }
        let family = style.family();
        let Some(f) = font::glyphs(family.as_str()) else {
            // Every font is registered by `Font`, under the family the figures name.
            return Err(DrawingErrorKind::FontError(Box::new(Never)));
        };
        let (name, face) = font::registered()
            .into_iter()
            .find(|r| r.family() == family.as_str())
            .map_or(("sans-serif", ""), |r| {
                (r.family_name(), r.face_attributes())
            });
        let size = style.size();
        let (w, h) = self.estimate_text_size(text, style)?;
        let anchor = (style.anchor().h_pos, style.anchor().v_pos);
        let place = super::text::place(&f, size as f32, (w as i32, h as i32), anchor);
        // ab_glyph scales the ascent-to-descent height to `size`; SVG's font-size is the em.
        let em =
            size * f64::from(f.units_per_em().unwrap_or(2048.0)) / f64::from(f.height_unscaled());
        let (x, y) = (
            f64::from(pos.0 + place.dx),
            f64::from(pos.1 + place.dy) + f64::from(place.baseline),
        );
        let turn = match style.transform() {
            FontTransform::Rotate90 => 90,
            FontTransform::Rotate180 => 180,
            FontTransform::Rotate270 => 270,
            _ => 0,
        };
        let rotate = if turn == 0 {
            String::new()
        } else {
            format!(" transform=\"rotate({turn} {} {})\"", pos.0, pos.1)
        };
        let _ = writeln!(
            self.body,
            "<text x=\"{}\" y=\"{}\" font-family=\"{}\"{face} font-size=\"{}\" fill=\"{}\"{}{}>{}</text>",
            num(x),
            num(y),
            xml_attr(name),
            num(em),
            color(c),
            opacity(c),
            rotate,
            escape(&xml_text(text))
        );
        Ok(())
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        (w, _): (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Never>> {
        // Not used by the figures; drawn pixel by pixel, as plotters' SVG backend would.
        for (i, p) in src.chunks_exact(3).enumerate() {
            let (x, y) = ((i as u32 % w.max(1)) as i32, (i as u32 / w.max(1)) as i32);
            let c = BackendColor {
                alpha: 1.0,
                rgb: (p[0], p[1], p[2]),
            };
            self.draw_pixel((pos.0 + x, pos.1 + y), c)?;
        }
        Ok(())
    }
}

/// `s` with `&`, `<` and `>` escaped, for SVG character data.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// `s` escaped for an XML attribute in double quotes.
pub(crate) fn xml_attr(s: &str) -> String {
    escape(s).replace('"', "&quot;")
}

/// A shape whose coordinates are layout pixels of the whole picture in floating point, drawn
/// unrounded (see the module documentation). Drawn on any area, it ignores the area's coordinates.
#[derive(Debug, Clone)]
pub(crate) enum Fine {
    /// An open polyline of `width` layout pixels.
    Path {
        /// The vertices.
        pts: Vec<(f64, f64)>,
        /// Its colour.
        color: RGBColor,
        /// Its opacity.
        alpha: f64,
        /// Its width (layout pixels).
        width: f64,
    },
    /// A cell of a heat map or a binned scatter: a filled polygon edged in its own colour, a
    /// third of a layout pixel wide, so that where two cells meet, or four at a corner, no
    /// anti-aliased renderer lets the background through (the overlaps alone leave a corner open
    /// at some scales).
    Patch {
        /// The vertices.
        pts: Vec<(f64, f64)>,
        /// Its colour.
        color: RGBColor,
    },
    /// A filled polygon.
    Polygon {
        /// The vertices.
        pts: Vec<(f64, f64)>,
        /// Its colour.
        color: RGBColor,
        /// Its opacity.
        alpha: f64,
    },
    /// A circle, filled or outlined with `width` layout pixels.
    Circle {
        /// The centre.
        c: (f64, f64),
        /// The radius.
        r: f64,
        /// Its colour.
        color: RGBColor,
        /// Its opacity.
        alpha: f64,
        /// Filled (else outlined).
        fill: bool,
        /// The outline's width.
        width: f64,
    },
}

impl Fine {
    /// An opaque polyline.
    pub(crate) fn path(pts: Vec<(f64, f64)>, color: RGBColor, width: f64) -> Fine {
        Fine::Path {
            pts,
            color,
            alpha: 1.0,
            width,
        }
    }

    /// An opaque filled polygon.
    pub(crate) fn polygon(pts: Vec<(f64, f64)>, color: RGBColor) -> Fine {
        Fine::Polygon {
            pts,
            color,
            alpha: 1.0,
        }
    }

    /// An opaque circle: filled, or outlined `width` layout pixels wide (`fill` false).
    pub(crate) fn circle(c: (f64, f64), r: f64, color: RGBColor, fill: bool, width: f64) -> Fine {
        Fine::Circle {
            c,
            r,
            color,
            alpha: 1.0,
            fill,
            width,
        }
    }

    /// A circle in the colour and fill of a plotters style (a marker's).
    pub(crate) fn styled_circle(c: (f64, f64), r: f64, style: &ShapeStyle) -> Fine {
        Fine::Circle {
            c,
            r,
            color: RGBColor(style.color.0, style.color.1, style.color.2),
            alpha: style.color.3,
            fill: style.filled,
            width: f64::from(style.stroke_width),
        }
    }
}

impl<'a, C: 'a> PointCollection<'a, C> for &'a Fine {
    type Point = &'a C;
    type IntoIter = std::iter::Empty<&'a C>;

    fn point_iter(self) -> Self::IntoIter {
        std::iter::empty()
    }
}

impl<DB: Backend> Drawable<DB> for Fine {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        _: I,
        backend: &mut DB,
        _: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        backend.fine(self);
        Ok(())
    }
}

/// The map of a 2-D chart's data to layout pixels, as plotters maps them less the rounding.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Map2d {
    x: (f64, f64),
    y: (f64, f64),
    px: (f64, f64),
    py: (f64, f64),
}

impl Map2d {
    /// The map of `area`, a chart's plotting area over linear f64 axes.
    pub(crate) fn of<DB: Backend>(
        area: &DrawingArea<
            DB,
            plotters::coord::cartesian::Cartesian2d<
                plotters::coord::types::RangedCoordf64,
                plotters::coord::types::RangedCoordf64,
            >,
        >,
    ) -> Map2d {
        use plotters::coord::ranged1d::Ranged as _;
        let spec = area.as_coord_spec();
        let (xr, yr) = (spec.x_spec().range(), spec.y_spec().range());
        let lo = area.map_coordinate(&(xr.start, yr.start));
        let hi = area.map_coordinate(&(xr.end, yr.end));
        Map2d {
            x: (xr.start, xr.end),
            y: (yr.start, yr.end),
            px: (f64::from(lo.0), f64::from(hi.0)),
            py: (f64::from(lo.1), f64::from(hi.1)),
        }
    }

    /// The layout pixel of the data point `(x, y)`.
    pub(crate) fn at(&self, (x, y): (f64, f64)) -> (f64, f64) {
        let f = |v: f64, (a, b): (f64, f64), (pa, pb): (f64, f64)| {
            if b == a {
                0.5 * (pa + pb)
            } else {
                pa + (v - a) / (b - a) * (pb - pa)
            }
        };
        (f(x, self.x, self.px), f(y, self.y, self.py))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_two_decimals() {
        assert_eq!(num(3.0), "3");
        assert_eq!(num(1.23456), "1.23");
        assert_eq!(num(-0.001), "0");
        assert_eq!(num(2.5), "2.5");
    }

    #[test]
    fn the_map_is_plotters_less_the_rounding() {
        let mut body = String::new();
        let root = Canvas::new(&mut body, (400, 300), 1.0).into_drawing_area();
        let area = root.margin(10, 20, 30, 40);
        let chart = ChartBuilder::on(&area)
            .build_cartesian_2d(0.0..10.0, -1.0..1.0)
            .unwrap();
        let plot = chart.plotting_area();
        let m = Map2d::of(plot);
        for &(x, y) in &[(0.0, -1.0), (10.0, 1.0), (3.3, 0.25), (7.77, -0.6)] {
            let (fx, fy) = m.at((x, y));
            let (ix, iy) = plot.map_coordinate(&(x, y));
            assert!((fx - f64::from(ix)).abs() <= 1.0 && (fy - f64::from(iy)).abs() <= 1.0);
        }
        assert_eq!(m.at((0.0, -1.0)), whole(plot.map_coordinate(&(0.0, -1.0))));
    }
}
