//! PDF pictures: the figure's SVG, converted by `usvg` and `svg2pdf` into a one-page vector PDF.
//!
//! The SVG names each text's font by the family it was registered under with plotters
//! ([`super::Font::family`], e.g. `DejaVuSans, sans-serif`), which no font database knows. Every
//! registered font whose family the SVG names is loaded into usvg's font database from its bytes
//! (never a system font), and the SVG's family is replaced by the name the font file gives itself,
//! so the PDF's text is set in the same font as the PNG's and the SVG's: real text, the font
//! embedded as a subset. The bytes are a function of the SVG alone: svg2pdf writes no date and no
//! random document id, only its name as the producer; it does write the entries of a resource
//! dictionary (`/XObject << /xo4 16 0 R … >>`) in the order of a randomly seeded hash map, so
//! [`sort_resource_entries`] puts them in one order (the same lines, so no byte offset moves).

use super::{DrawError, font};
use std::sync::Arc;

/// The PDF of the SVG document `svg`, whose text is set in fonts registered by [`super::Font`].
pub(crate) fn from_svg(svg: &str) -> Result<Vec<u8>, DrawError> {
    let mut db = usvg::fontdb::Database::new();
    let mut text = svg.to_string();
    let mut fallback_name = None;
    for f in font::registered() {
        let attr = format!("font-family=\"{}\"", f.family());
        if !text.contains(&attr) {
            continue;
        }
        let ids = db.load_font_source(usvg::fontdb::Source::Binary(Arc::new(f.bytes())));
        let name = ids
            .first()
            .and_then(|id| db.face(*id))
            .and_then(|face| face.families.first())
            .map(|(name, _)| name.clone())
            .ok_or_else(|| DrawError(format!("font {}: no family name", f.describe())))?;
        text = text.replace(&attr, &format!("font-family=\"{}\"", xml_attr(&name)));
        fallback_name.get_or_insert(name);
    }
    // Any other family (there is none) falls back to the first font, never to a system font.
    let mut options = usvg::Options::default();
    if let Some(name) = fallback_name {
        db.set_sans_serif_family(name.clone());
        options.font_family = name;
    }
    options.fontdb = Arc::new(db);
    let tree = usvg::Tree::from_str(&text, &options).map_err(|e| DrawError(e.to_string()))?;
    let mut pdf = svg2pdf::to_pdf(
        &tree,
        svg2pdf::ConversionOptions::default(),
        svg2pdf::PageOptions::default(),
    )
    .map_err(|e| DrawError(format!("PDF conversion: {e}")))?;
    sort_resource_entries(&mut pdf);
    Ok(pdf)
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

/// `s` escaped for an XML attribute in double quotes.
fn xml_attr(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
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
