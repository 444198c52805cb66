//! Pictures as a journal takes them: anti-aliased PNG lines, unrounded vector coordinates, physical
//! page sizes and font sizes that stay the size they say (`whipple plot … --size 89mm`,
//! `--font-size`). The PDF rendered beside the PNG of the same figure is `tests/pictures.py`'s
//! (`.ci/run`, with PyMuPDF).

use crate::support::{ok, root, whipple};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("whipple-figures-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `whipple plot ARGS… --out OUT` (the bike path relative to the repository).
fn plot(args: &[&str], out: &Path) {
    ok(whipple()
        .current_dir(root())
        .arg("plot")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap());
}

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let end = tag[start..].find('"')? + start;
    Some(&tag[start..end])
}

/// The `<svg …>` tag's width and height (pt) and its view box's width (layout units).
fn page(svg: &str) -> (f64, f64, f64) {
    let head = &svg[svg.find("<svg").unwrap()..];
    let head = &head[..head.find('>').unwrap()];
    let pt = |v: &str| v.strip_suffix("pt").unwrap().parse::<f64>().unwrap();
    let vb: Vec<f64> = attr(head, "viewBox")
        .unwrap()
        .split(' ')
        .map(|x| x.parse().unwrap())
        .collect();
    (
        pt(attr(head, "width").unwrap()),
        pt(attr(head, "height").unwrap()),
        vb[2],
    )
}

/// The `(font-size, content)` of every `<text>` of `svg`.
fn texts(svg: &str) -> Vec<(f64, String)> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find("<text ") {
        rest = &rest[i..];
        let close = rest.find('>').unwrap();
        let end = rest.find("</text>").unwrap();
        let size = attr(&rest[..close], "font-size").unwrap().parse().unwrap();
        out.push((size, rest[close + 1..end].to_string()));
        rest = &rest[end..];
    }
    out
}

#[test]
fn a_column_wide_pdf_is_252_pt_and_its_tick_labels_are_the_pt_they_say() {
    let d = scratch("sizes");
    let pdf = d.join("col.pdf");
    plot(&["eig", "bikes/benchmark.toml", "--size", "89mm"], &pdf);
    let bytes = std::fs::read(&pdf).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    let at = text.find("/MediaBox [").expect("a MediaBox");
    let rest = &text[at + "/MediaBox [".len()..];
    let nums: Vec<f64> = rest[..rest.find(']').unwrap()]
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    assert!((nums[2] - 252.28).abs() < 0.05, "page width {} pt", nums[2]);
    assert!(
        (nums[3] - 252.28 * 2.0 / 3.0).abs() < 0.05,
        "page height {}",
        nums[3]
    );
    // The tick labels (the texts that are numbers) at the stated size, at 3.5 and at 7 in.
    for (size, pt) in [
        ("3.5in", "8"),
        ("7in", "8"),
        ("7in", "6.5"),
        ("180x120mm", "10"),
    ] {
        let svg_path = d.join(format!("eig-{size}-{pt}.svg"));
        plot(
            &[
                "eig",
                "bikes/benchmark.toml",
                "--size",
                size,
                "--font-size",
                pt,
            ],
            &svg_path,
        );
        let svg = std::fs::read_to_string(&svg_path).unwrap();
        let (w_pt, _, vb_w) = page(&svg);
        let ticks: Vec<f64> = texts(&svg)
            .into_iter()
            .filter(|(_, t)| t.parse::<f64>().is_ok())
            .map(|(s, _)| s * w_pt / vb_w)
            .collect();
        assert!(ticks.len() >= 6, "{size}: tick labels {ticks:?}");
        let want: f64 = pt.parse().unwrap();
        for t in &ticks {
            assert!(
                (t - want).abs() < 0.02 * want,
                "{size} at {pt} pt: a tick label of {t} pt"
            );
        }
    }
    // Twice the width at the same text size is twice the layout, not twice the text.
    let (_, _, narrow) = page(&std::fs::read_to_string(d.join("eig-3.5in-8.svg")).unwrap());
    let (_, _, wide) = page(&std::fs::read_to_string(d.join("eig-7in-8.svg")).unwrap());
    assert!((wide / narrow - 2.0).abs() < 0.01, "{narrow} and {wide}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_png_has_the_size_and_resolution_of_its_page() {
    let d = scratch("dpi");
    let png = d.join("col.png");
    plot(
        &[
            "eig",
            "bikes/benchmark.toml",
            "--style",
            "paper",
            "--dpi",
            "600",
        ],
        &png,
    );
    let decoder = png_decoder(&png);
    let info = decoder.info();
    // 3.5 in at 600 dpi, 2:3.
    assert_eq!((info.width, info.height), (2100, 1400));
    let dims = info.pixel_dims.expect("a pHYs chunk");
    assert_eq!(dims.unit, png::Unit::Meter);
    assert_eq!(dims.xppu, (600.0f64 / 0.0254).round() as u32);
    let _ = std::fs::remove_dir_all(&d);
}

fn png_decoder(path: &Path) -> png::Reader<std::fs::File> {
    png::Decoder::new(std::fs::File::open(path).unwrap())
        .read_info()
        .unwrap()
}

/// The colour of the weave curves (Okabe–Ito blue).
const WEAVE: [u8; 3] = [0, 114, 178];

#[test]
fn png_lines_are_anti_aliased() {
    let d = scratch("aa");
    let png = d.join("eig.png");
    plot(&["eig", "bikes/benchmark.toml"], &png);
    let img = image::open(&png).unwrap().to_rgb8();
    // A pixel on the weave curve has, beside it, pixels of the colours between the curve's and the
    // white background's: the edge of a line drawn with coverage, not stair steps of two colours.
    let blend = |p: &image::Rgb<u8>| -> Option<f64> {
        let t = (255.0 - f64::from(p[0])) / 255.0;
        let ok = (0..3).all(|k| {
            let want = 255.0 + (f64::from(WEAVE[k]) - 255.0) * t;
            (f64::from(p[k]) - want).abs() <= 4.0
        });
        (ok && t > 0.15 && t < 0.85).then_some(t)
    };
    let (w, h) = img.dimensions();
    let mut solid = 0;
    let mut edges = 0;
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            if img.get_pixel(x, y).0 != WEAVE {
                continue;
            }
            solid += 1;
            let around = [(0, 1), (1, 0), (0, -1i32), (-1i32, 0)];
            if around.iter().any(|&(dx, dy)| {
                blend(img.get_pixel((x as i32 + dx) as u32, (y as i32 + dy) as u32)).is_some()
            }) {
                edges += 1;
            }
        }
    }
    assert!(solid > 200, "{solid} pixels of the weave colour");
    assert!(
        edges * 4 > solid,
        "{edges} of {solid} weave pixels have an intermediate colour beside them"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Whether any vertex in `svg`'s polylines and polygons has a coordinate that is not a whole layout
/// pixel.
fn fractional_vertices(svg: &str) -> (usize, usize) {
    let (mut all, mut frac) = (0, 0);
    let mut rest = svg;
    while let Some(i) = rest.find(" points=\"") {
        rest = &rest[i + " points=\"".len()..];
        let end = rest.find('"').unwrap();
        for xy in rest[..end].split([' ', ',']) {
            all += 1;
            if xy.contains('.') {
                frac += 1;
            }
        }
        rest = &rest[end..];
    }
    (all, frac)
}

#[test]
fn vector_coordinates_are_not_rounded_to_pixels() {
    let d = scratch("fine");
    for (args, name) in [
        (&["bike", "bikes/benchmark.toml"][..], "bike"),
        (&["eig", "bikes/benchmark.toml", "--imag"][..], "eig"),
        (
            &[
                "simulate",
                "bikes/benchmark.toml",
                "--speed",
                "4.6",
                "--initial",
                "lean-rate=0.5",
                "--duration",
                "5",
                "--step",
                "0.01",
            ][..],
            "simulate",
        ),
        (
            &["bode", "bikes/benchmark.toml", "--speed", "4.6"][..],
            "bode",
        ),
        (
            &["root-locus", "bikes/benchmark.toml", "--speed", "6"][..],
            "locus",
        ),
    ] {
        let out = d.join(format!("{name}.svg"));
        plot(args, &out);
        let (all, frac) = fractional_vertices(&std::fs::read_to_string(&out).unwrap());
        // Most data vertices fall between pixels; whole ones are the frame's and the grid's.
        assert!(
            frac * 3 > all,
            "{name}: {frac} of {all} vertex coordinates are not whole pixels"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_page_options_are_refused_with_the_rule() {
    for (args, says) in [
        (&["--size", "89"][..], "is not a picture size"),
        (&["--size", "3.5furlongs"][..], "is not a picture size"),
        (
            &["--font-size", "0.5"][..],
            "font size 0.5 pt: must be from 2 to 72 pt",
        ),
        (&["--dpi", "5"][..], "dpi 5: must be from 10 to 2400"),
        (
            &["--size", "1in", "--font-size", "8"][..],
            "is too small for this figure",
        ),
        (&["--style", "poster"][..], "poster"),
    ] {
        let out = whipple()
            .current_dir(root())
            .args([
                "plot",
                "eig",
                "bikes/benchmark.toml",
                "--out",
                "/nonexistent/x.png",
            ])
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}
