//! The gallery's text, checked for collisions (`tests/it/gallery.rs` draws every gallery picture
//! also as SVG: the commands of `results/gallery/README.md` with `--out x.svg`, the studies' own
//! `[[plot]]` SVGs): each `<text>` element's box computed from the embedded font's metrics
//! (`whipple::plot::text_box`, the box the PNG's text occupies), and a failure when two boxes
//! overlap or a box leaves the picture.

use plotters::style::text_anchor::{HPos, VPos};
use std::path::Path;
use whipple::plot::{Font, TextBox, text_box};

/// Overlaps of at most this many square pixels are anti-aliased edges touching, not a collision.
const TOUCH: f64 = 1.0;

/// One `<text>` of an SVG.
#[derive(Debug)]
struct Text {
    content: String,
    bbox: TextBox,
}

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let end = tag[start..].find('"')? + start;
    Some(&tag[start..end])
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// The picture's size and its texts.
fn texts(svg: &str, font: &Font) -> ((f64, f64), Vec<Text>) {
    let head = &svg[svg.find("<svg").expect("an <svg> element")..];
    let head = &head[..head.find('>').unwrap()];
    let size = (
        attr(head, "width").unwrap().parse().unwrap(),
        attr(head, "height").unwrap().parse().unwrap(),
    );
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find("<text ") {
        rest = &rest[i..];
        let close = rest.find('>').unwrap();
        let tag = &rest[..close];
        let end = rest.find("</text>").unwrap();
        let content = unescape(rest[close + 1..end].trim_matches('\n'));
        rest = &rest[end..];
        let num = |n: &str| -> f64 { attr(tag, n).unwrap().parse().unwrap() };
        let h = match attr(tag, "text-anchor").unwrap() {
            "start" => HPos::Left,
            "middle" => HPos::Center,
            "end" => HPos::Right,
            a => panic!("text-anchor {a}"),
        };
        let v = match attr(tag, "dy").unwrap() {
            "0.76em" => VPos::Top,
            "0.5ex" => VPos::Center,
            "-0.5ex" => VPos::Bottom,
            d => panic!("dy {d}"),
        };
        let turns = match attr(tag, "transform") {
            None => 0,
            Some(t) if t.starts_with("rotate(90,") => 1,
            Some(t) if t.starts_with("rotate(180,") => 2,
            Some(t) if t.starts_with("rotate(270,") => 3,
            Some(t) => panic!("transform {t}"),
        };
        // plotters writes the font size divided by 1.24 (its pixel size per em).
        let px = (num("font-size") * 1.24 * 1e6).round() / 1e6;
        if content.trim().is_empty() {
            continue;
        }
        let bbox = text_box(font, &content, px, (h, v), turns, (num("x"), num("y")));
        out.push(Text { content, bbox });
    }
    (size, out)
}

/// Every collision of the picture `svg`, as lines of text.
fn collisions(svg: &str) -> Vec<String> {
    let font = Font::load(None).unwrap();
    let ((w, h), texts) = texts(svg, &font);
    let mut found = Vec::new();
    for (i, a) in texts.iter().enumerate() {
        let b = a.bbox;
        if b.x0 < -0.5 || b.y0 < -0.5 || b.x1 > w + 0.5 || b.y1 > h + 0.5 {
            found.push(format!("{:?} leaves the {w}x{h} picture: {b:?}", a.content));
        }
        for c in &texts[i + 1..] {
            let area = a.bbox.overlap(&c.bbox);
            if area > TOUCH {
                found.push(format!(
                    "{:?} and {:?} overlap ({area:.0} px²)",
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
fn the_checker_finds_a_collision_and_text_off_the_picture() {
    // Two labels at one place collide; a label at the right edge anchored on its left leaves.
    let t = |x: u32, y: u32, s: &str| {
        format!(
            "<text x=\"{x}\" y=\"{y}\" dy=\"0.76em\" text-anchor=\"start\" \
             font-family=\"DejaVuSans, sans-serif\" font-size=\"16.129032258064516\">{s}\n</text>"
        )
    };
    let svg = |body: String| {
        format!("<svg width=\"400\" height=\"300\" viewBox=\"0 0 400 300\">{body}</svg>")
    };
    assert!(collisions(&svg(t(10, 10, "weave") + &t(40, 15, "capsize"))).len() == 1);
    assert!(collisions(&svg(t(10, 10, "weave") + &t(10, 40, "capsize"))).is_empty());
    let off = collisions(&svg(t(390, 10, "castor")));
    assert!(off.len() == 1 && off[0].contains("leaves"), "{off:?}");
    // A text turned by 90° about its anchor is tall, not wide.
    let turned = String::from(
        "<text x=\"20\" y=\"100\" dy=\"0.5ex\" text-anchor=\"middle\" font-size=\"16.129\" \
         transform=\"rotate(270, 20, 100)\">vertical label\n</text>",
    );
    assert!(collisions(&svg(turned.clone())).is_empty());
    assert!(!collisions(&svg(turned + &t(15, 95, "x"))).is_empty());
}
