//! The gallery's text, checked for collisions as a renderer lays it out (`tests/it/gallery.rs` draws
//! every gallery picture also as SVG: the commands of `results/gallery/README.md` with `--out x.svg`,
//! the studies' own `[[plot]]` SVGs). The SVG is parsed by usvg with a font database that holds the
//! embedded DejaVu Sans alone: each text must name a family the database knows by that name (the
//! name a browser's font lookup resolves: a family it does not know would be drawn in some other
//! font, not the one measured), and its box is usvg's layout box (the advances with kerning, from
//! the font's ascent to its descent), the box resvg fills in the PNG and svg2pdf in the PDF. A
//! failure names two boxes that overlap, or a box that leaves the picture.

use std::path::Path;
use std::sync::Arc;
use whipple::plot::EMBEDDED_FONT;

/// Overlaps of at most this many square units (1/96 in) are anti-aliased edges touching, not a
/// collision.
const TOUCH: f64 = 1.0;

/// One text of an SVG: its content and its box on the page (x0, y0, x1, y1).
#[derive(Debug)]
struct Text {
    content: String,
    bbox: (f64, f64, f64, f64),
}

fn overlap(a: (f64, f64, f64, f64), b: (f64, f64, f64, f64)) -> f64 {
    let w = a.2.min(b.2) - a.0.max(b.0);
    let h = a.3.min(b.3) - a.1.max(b.1);
    if w > 0.0 && h > 0.0 { w * h } else { 0.0 }
}

/// The texts of `group` and its children, each family that no face of `db` has appended to
/// `unknown`.
fn gather(
    group: &usvg::Group,
    db: &usvg::fontdb::Database,
    out: &mut Vec<Text>,
    unknown: &mut Vec<String>,
) {
    for node in group.children() {
        match node {
            usvg::Node::Group(g) => gather(g, db, out, unknown),
            usvg::Node::Text(t) => {
                let content: String = t.chunks().iter().map(|c| c.text()).collect();
                for span in t.chunks().iter().flat_map(|c| c.spans()) {
                    let first = span.font().families().first();
                    let known = match first {
                        Some(usvg::FontFamily::Named(name)) => db
                            .faces()
                            .any(|f| f.families.iter().any(|(n, _)| n == name)),
                        _ => false,
                    };
                    if !known {
                        unknown.push(format!("{content:?} names the family {first:?}"));
                    }
                }
                let b = t.abs_bounding_box();
                let bbox = (
                    f64::from(b.left()),
                    f64::from(b.top()),
                    f64::from(b.right()),
                    f64::from(b.bottom()),
                );
                out.push(Text { content, bbox });
            }
            _ => {}
        }
    }
}

/// Every collision of the picture `svg`, as lines of text.
fn collisions(svg: &str) -> Vec<String> {
    let mut db = usvg::fontdb::Database::new();
    db.load_font_data(EMBEDDED_FONT.to_vec());
    let db = Arc::new(db);
    let options = usvg::Options {
        // No fallback: a family the database lacks is reported, never replaced.
        font_family: "no such family".to_string(),
        fontdb: db.clone(),
        ..usvg::Options::default()
    };
    let tree = match usvg::Tree::from_str(svg, &options) {
        Ok(t) => t,
        Err(e) => return vec![format!("not an SVG usvg reads: {e}")],
    };
    let (w, h) = (
        f64::from(tree.size().width()),
        f64::from(tree.size().height()),
    );
    let mut texts = Vec::new();
    let mut found = Vec::new();
    gather(tree.root(), &db, &mut texts, &mut found);
    // usvg leaves out a text whose family it cannot find at all.
    let written = svg.matches("<text ").count();
    let laid_out = texts.len();
    if laid_out < written {
        found.push(format!(
            "{} of the {written} texts name a family the font database does not have",
            written - laid_out
        ));
    }
    texts.retain(|t| !t.content.trim().is_empty());
    for (i, a) in texts.iter().enumerate() {
        let b = a.bbox;
        if b.0 < -0.5 || b.1 < -0.5 || b.2 > w + 0.5 || b.3 > h + 0.5 {
            found.push(format!("{:?} leaves the {w}x{h} picture: {b:?}", a.content));
        }
        for c in &texts[i + 1..] {
            let area = overlap(a.bbox, c.bbox);
            if area > TOUCH {
                found.push(format!(
                    "{:?} and {:?} overlap ({area:.0} square units)",
                    a.content, c.content
                ));
            }
        }
    }
    found
}

/// Panics with every collision of the SVG file `svg` (a picture of the gallery, `name`).
#[track_caller]
pub fn check_svg(name: &str, svg: &Path) {
    let found = collisions(&std::fs::read_to_string(svg).unwrap());
    assert!(
        found.is_empty(),
        "text collisions in {name}:\n  {}",
        found.join("\n  ")
    );
}

#[test]
fn the_checker_finds_a_collision_text_off_the_picture_and_an_unknown_family() {
    // Two labels at one place collide; a label at the right edge anchored on its left leaves.
    let t = |x: u32, y: u32, s: &str| {
        format!(
            "<text x=\"{x}\" y=\"{y}\" font-family=\"DejaVu Sans\" font-size=\"14.6\">{s}</text>"
        )
    };
    let svg = |body: String| {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"400\" height=\"300\" \
             viewBox=\"0 0 400 300\">{body}</svg>"
        )
    };
    let found = collisions(&svg(t(10, 20, "weave") + &t(40, 25, "capsize")));
    assert!(
        found.len() == 1 && found[0].contains("overlap"),
        "{found:?}"
    );
    assert!(collisions(&svg(t(10, 20, "weave") + &t(10, 50, "capsize"))).is_empty());
    let off = collisions(&svg(t(390, 20, "castor")));
    assert!(off.len() == 1 && off[0].contains("leaves"), "{off:?}");
    // A text turned by 90° about its anchor is tall, not wide.
    let turned = String::from(
        "<text x=\"20\" y=\"100\" font-family=\"DejaVu Sans\" font-size=\"14.6\" \
         transform=\"rotate(270 20 100)\">vertical label</text>",
    );
    assert!(collisions(&svg(turned.clone())).is_empty());
    assert!(!collisions(&svg(turned + &t(10, 95, "x"))).is_empty());
    // The family plotters used to write, which no font database knows.
    let old = "<text x=\"10\" y=\"20\" font-family=\"DejaVuSans, sans-serif\" \
               font-size=\"14.6\">weave</text>";
    let found = collisions(&svg(old.to_string()));
    assert!(
        found.len() == 1 && found[0].contains("a family the font database does not have"),
        "{found:?}"
    );
}
