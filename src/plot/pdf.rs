//! PDF and PNG pictures, both made from the figure's SVG scene (`canvas.rs`): `usvg` parses it with
//! a font database that holds the registered fonts alone (never a system font), then `svg2pdf`
//! converts it into a one-page vector PDF (real text, the font embedded as a subset) and `resvg`
//! rasterizes it, anti-aliased, into the PNG. The SVG names each text's font by the family the font
//! file gives itself ([`super::Font::family_name`]), which is how the database (and a browser's) knows
//! it; any other family falls back to the first registered font.
//!
//! The bytes are a function of the SVG alone: svg2pdf writes no date and no random document id,
//! only its name as the producer; it does write the entries of a resource dictionary
//! (`/XObject << /xo4 16 0 R … >>`) in the order of a randomly seeded hash map, so
//! [`sort_resource_entries`] puts them in one order (the same lines, so no byte offset moves).

use super::{DrawError, font};
use std::sync::Arc;

/// The SVG document `svg` parsed with the registered fonts.
pub(crate) fn tree(svg: &str) -> Result<usvg::Tree, DrawError> {
    let mut db = usvg::fontdb::Database::new();
    let mut fallback = None;
    for f in font::registered() {
        db.load_font_source(usvg::fontdb::Source::Binary(Arc::new(f.bytes())));
        fallback.get_or_insert(f.family_name());
    }
    let mut options = usvg::Options::default();
    if let Some(name) = fallback {
        db.set_sans_serif_family(name);
        options.font_family = name.to_string();
    }
    options.fontdb = Arc::new(db);
    usvg::Tree::from_str(svg, &options).map_err(|e| DrawError(e.to_string()))
}

/// The PDF of the SVG document `svg`: a page of the size its `width` and `height` say.
pub(crate) fn from_svg(svg: &str) -> Result<Vec<u8>, DrawError> {
    let tree = tree(svg)?;
    // usvg gives the size in CSS pixels (96 to the inch); the page is in points.
    let page = svg2pdf::PageOptions { dpi: 96.0 };
    let mut pdf = svg2pdf::to_pdf(&tree, svg2pdf::ConversionOptions::default(), page)
        .map_err(|e| DrawError(format!("PDF conversion: {e}")))?;
    sort_resource_entries(&mut pdf);
    Ok(pdf)
}

/// The PNG of the SVG document `svg`, `pixels` wide and high, anti-aliased, on white, with its
/// resolution `dpi` recorded (the `pHYs` chunk, in pixels per metre).
pub(crate) fn png(svg: &str, pixels: (u32, u32), dpi: f64) -> Result<Vec<u8>, DrawError> {
    let (w, h) = pixels;
    // Opaque (on white), so the premultiplied RGBA is RGB.
    let rgb: Vec<u8> = rgba(svg, pixels)?
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let ppm = (dpi / 0.0254).round() as u32;
        enc.set_pixel_dims(Some(png::PixelDimensions {
            xppu: ppm,
            yppu: ppm,
            unit: png::Unit::Meter,
        }));
        let mut writer = enc.write_header().map_err(|e| DrawError(e.to_string()))?;
        writer
            .write_image_data(&rgb)
            .map_err(|e| DrawError(e.to_string()))?;
    }
    Ok(out)
}

/// The SVG document `svg` rasterized, anti-aliased, on white: `pixels` wide and high, RGBA (opaque,
/// so premultiplied or not alike).
pub(crate) fn rgba(svg: &str, pixels: (u32, u32)) -> Result<Vec<u8>, DrawError> {
    let tree = tree(svg)?;
    let (w, h) = pixels;
    let mut map = resvg::tiny_skia::Pixmap::new(w, h)
        .ok_or_else(|| DrawError(format!("a {w} x {h} pixel image")))?;
    map.fill(resvg::tiny_skia::Color::WHITE);
    let size = tree.size();
    let scale =
        resvg::tiny_skia::Transform::from_scale(w as f32 / size.width(), h as f32 / size.height());
    resvg::render(&tree, scale, &mut map.as_mut());
    Ok(map.take())
}

/// Sorts, in place, every run of dictionary entries `/name N 0 R` (one a line, the same indent,
/// after a line that opens a dictionary) outside the PDF's streams. The runs keep their bytes'
/// total, so the cross-reference table stays right.
fn sort_resource_entries(pdf: &mut [u8]) {
    let mut at = 0;
    while at < pdf.len() {
        let end = find(pdf, at, b"\nstream\n").map_or(pdf.len(), |s| s + 1);
        sort_runs(&mut pdf[at..end]);
        match find(pdf, end, b"\nendstream") {
            Some(e) => at = e + 1,
            None => break,
        }
    }
}

fn find(hay: &[u8], from: usize, needle: &[u8]) -> Option<usize> {
    hay.get(from..)?
        .windows(needle.len())
        .position(|w| w == needle)
        .map(|p| p + from)
}

/// Whether `line` is an entry `/name N 0 R`, and its indent.
fn entry_indent(line: &[u8]) -> Option<usize> {
    let indent = line.iter().take_while(|&&b| b == b' ').count();
    let rest = line[indent..].strip_prefix(b"/")?;
    let name = rest
        .iter()
        .take_while(|b| b.is_ascii_alphanumeric())
        .count();
    let rest = rest[name..].strip_prefix(b" ")?;
    let num = rest.iter().take_while(|b| b.is_ascii_digit()).count();
    (name > 0 && num > 0 && &rest[num..] == b" 0 R").then_some(indent)
}

fn sort_runs(text: &mut [u8]) {
    // Line starts and ends (without the newline).
    let mut lines = Vec::new();
    let mut start = 0;
    for (i, &b) in text.iter().enumerate() {
        if b == b'\n' {
            lines.push((start, i));
            start = i + 1;
        }
    }
    let mut k = 1;
    while k < lines.len() {
        let (ps, pe) = lines[k - 1];
        let indent = entry_indent(&text[lines[k].0..lines[k].1]);
        if indent.is_none() || !text[ps..pe].ends_with(b"<<") {
            k += 1;
            continue;
        }
        let mut j = k;
        while j < lines.len() && entry_indent(&text[lines[j].0..lines[j].1]) == indent {
            j += 1;
        }
        let (from, to) = (lines[k].0, lines[j - 1].1);
        let mut run: Vec<Vec<u8>> = lines[k..j]
            .iter()
            .map(|&(s, e)| text[s..e].to_vec())
            .collect();
        run.sort();
        let joined = run.join(&b'\n');
        text[from..to].copy_from_slice(&joined);
        k = j;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_entries_are_put_in_one_order() {
        let a = b"4 0 obj\n<<\n  /XObject <<\n    /xo4 16 0 R\n    /xo0 8 0 R\n  >>\n>>\nstream\n/b 2 0 R\n/a 1 0 R\nendstream\n";
        let b = b"4 0 obj\n<<\n  /XObject <<\n    /xo0 8 0 R\n    /xo4 16 0 R\n  >>\n>>\nstream\n/b 2 0 R\n/a 1 0 R\nendstream\n";
        let (mut a, mut b) = (a.to_vec(), b.to_vec());
        sort_resource_entries(&mut a);
        sort_resource_entries(&mut b);
        assert_eq!(a, b);
        // A stream's bytes are left alone.
        assert!(find(&a, 0, b"/b 2 0 R\n/a 1 0 R").is_some());
    }
}
