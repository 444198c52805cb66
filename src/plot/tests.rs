//! Tests of the pictures: files exist, decode, hold data and the labels with their values; the error
//! paths (no font, bad font, bad format, bad speeds) fail cleanly without writing anything.

use super::*;
use crate::bike::Benchmark;
use crate::linear::Matrices;
use std::path::{Path, PathBuf};

fn benchmark() -> Matrices {
    Matrices::from_benchmark(&Benchmark::meijaard2007())
}

const NAME: &str = "Benchmark bicycle (Meijaard et al. 2007)";

/// A scratch directory for one test, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A fresh scratch directory for one test.
fn scratch(test: &str) -> Scratch {
    let d = std::env::temp_dir().join(format!("whipple-plot-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    Scratch(d)
}

fn svg_text(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap()
}

/// Pixels of `img` inside the rectangle [x0, x1) × [y0, y1) within `tol` of colour `c` per channel.
fn count_near(
    img: &image::RgbImage,
    (x0, x1, y0, y1): (u32, u32, u32, u32),
    c: (u8, u8, u8),
    tol: u8,
) -> usize {
    let mut n = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            let p = img.get_pixel(x, y).0;
            if p[0].abs_diff(c.0) <= tol && p[1].abs_diff(c.1) <= tol && p[2].abs_diff(c.2) <= tol {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn speed_range_values_hit_both_ends() {
    let r = SpeedRange::new(0.0, 10.0, 201).unwrap();
    let v = r.values();
    assert_eq!(v.len(), 201);
    assert_eq!(v[0], 0.0);
    assert_eq!(v[200], 10.0);
    assert!((v[100] - 5.0).abs() < 1e-15);
    assert!(v.windows(2).all(|w| w[0] < w[1]));
}

#[test]
fn bad_speed_ranges_are_errors() {
    for (lo, hi, n) in [
        (1.0, 1.0, 10),
        (2.0, 1.0, 10),
        (0.0, 1.0, 1),
        (f64::NAN, 1.0, 10),
        (0.0, f64::INFINITY, 10),
    ] {
        assert!(
            matches!(SpeedRange::new(lo, hi, n), Err(PlotError::Speeds { .. })),
            "{lo} {hi} {n}"
        );
    }
    // Also when built by hand and passed to a plot: checked before anything is drawn.
    let d = scratch("bad_speeds");
    let out = d.join("eig.png");
    let bad = SpeedRange {
        min: 3.0,
        max: 1.0,
        count: 10,
    };
    let err = eig(&benchmark(), NAME, &bad, &EigOptions::default(), &out);
    assert!(matches!(err, Err(PlotError::Speeds { .. })), "{err:?}");
    assert!(!out.exists());
}

#[test]
fn format_follows_the_extension() {
    assert_eq!(
        Format::from_path(Path::new("a/b.png")).unwrap(),
        Format::Png
    );
    assert_eq!(Format::from_path(Path::new("b.SVG")).unwrap(), Format::Svg);
    assert_eq!(Format::from_path(Path::new("b.pdf")).unwrap(), Format::Pdf);
    for p in ["b.jpg", "b", "b.png.txt", ".png"] {
        assert!(
            matches!(
                Format::from_path(Path::new(p)),
                Err(PlotError::Format { .. })
            ),
            "{p}"
        );
    }
    let d = scratch("format");
    let out = d.join("eig.jpg");
    let err = eig(
        &benchmark(),
        NAME,
        &SpeedRange::default(),
        &EigOptions::default(),
        &out,
    )
    .unwrap_err();
    assert!(matches!(err, PlotError::Format { .. }), "{err:?}");
    assert!(err.to_string().contains(".png, .svg or .pdf"), "{err}");
    assert!(!out.exists());
}

#[test]
fn a_missing_font_file_is_a_clear_error_and_nothing_is_drawn() {
    let d = scratch("no_font");
    let missing = d.join("no-such-font.ttf");
    let err = Font::load(Some(&missing)).unwrap_err();
    match &err {
        PlotError::NoFont { tried } => assert_eq!(tried, &vec![missing.clone()]),
        other => panic!("{other:?}"),
    }
    let msg = err.to_string();
    assert!(msg.contains("no-such-font.ttf"), "{msg}");
    assert!(msg.contains("no such file"), "{msg}");
    assert!(msg.contains("--font"), "{msg}");

    let opts = EigOptions {
        font: Some(missing.clone()),
        ..EigOptions::default()
    };
    for (f, out) in [
        (eig as PlotFn, d.join("eig.png")),
        (eig4 as PlotFn, d.join("eig4.svg")),
    ] {
        let err = f(&benchmark(), NAME, &SpeedRange::default(), &opts, &out).unwrap_err();
        assert!(matches!(err, PlotError::NoFont { .. }), "{err:?}");
        assert!(!out.exists(), "{} written without a font", out.display());
    }
}

type PlotFn = fn(&Matrices, &str, &SpeedRange, &EigOptions, &Path) -> Result<PlotInfo, PlotError>;

#[test]
fn a_file_that_is_no_font_is_a_bad_font() {
    let d = scratch("bad_font");
    let junk = d.join("junk.ttf");
    std::fs::write(&junk, b"this is not a TrueType font").unwrap();
    let err = Font::load(Some(&junk)).unwrap_err();
    assert!(matches!(err, PlotError::BadFont { .. }), "{err:?}");
    assert!(err.to_string().contains("junk.ttf"), "{err}");
}

#[test]
fn without_a_font_file_the_embedded_dejavu_sans_is_used() {
    // No system font is looked for: the default is the font compiled into the binary.
    let f = Font::load(None).unwrap();
    assert_eq!(f.path(), None);
    assert_eq!(f.bytes(), EMBEDDED_FONT);
    assert_eq!(f.describe(), EMBEDDED_FONT_NAME);
    assert_eq!(f.family(), "DejaVuSans, sans-serif");
    assert!(f.has_greek());
    assert_eq!(f.lambda(), "λ");
    // Loading again gives the same registration.
    assert_eq!(Font::load(None).unwrap().family(), f.family());
    // The embedded file is DejaVu Sans 2.37 as Debian ships it (fonts-dejavu-core 2.37-6).
    assert_eq!(EMBEDDED_FONT.len(), 759_720);
    // Its copy in the source tree, passed as --font, is a font of its own family and path.
    let copy = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/plot/fonts/DejaVuSans.ttf");
    let explicit = Font::load(Some(&copy)).unwrap();
    assert!(explicit.path().is_some());
    assert_eq!(explicit.bytes(), EMBEDDED_FONT);
}

#[test]
fn the_embedded_font_draws_the_same_pixels_as_its_file() {
    // A picture with no font named is the picture drawn with the embedded font's file: what a
    // machine has installed plays no part.
    let d = scratch("embedded_pixels");
    let copy = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/plot/fonts/DejaVuSans.ttf");
    let (a, b) = (d.join("a.png"), d.join("b.png"));
    let range = SpeedRange::default();
    let info = eig(&benchmark(), NAME, &range, &EigOptions::default(), &a).unwrap();
    assert_eq!(info.font, None);
    let opts = EigOptions {
        font: Some(copy),
        ..EigOptions::default()
    };
    eig(&benchmark(), NAME, &range, &opts, &b).unwrap();
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn eig_png_decodes_and_has_data_in_the_plot_area() {
    let d = scratch("eig_png");
    let out = d.join("eig.png");
    let info = eig(
        &benchmark(),
        NAME,
        &SpeedRange::default(),
        &EigOptions::default(),
        &out,
    )
    .unwrap();
    assert_eq!(info.format, Format::Png);
    assert_eq!(info.size, (1200, 800));
    // The castor mode leaves the default window −10…10 at higher speeds.
    assert!(info.hidden > 0);
    assert_eq!(info.value_range.0, -10.0);
    let img = image::open(&out).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1200, 800));
    // The plot area (left of the legend column, below the titles, above the x labels).
    let area = (100, 860, 160, 700);
    let total = (area.1 - area.0) as usize * (area.3 - area.2) as usize;
    let white = count_near(&img, area, (255, 255, 255), 0);
    assert!(
        white < total * 9 / 10,
        "plot area nearly empty: {white} of {total} white"
    );
    // Each mode's colour, the stable shading.
    for (what, c) in [
        ("weave", style::WEAVE),
        ("capsize", style::CAPSIZE),
        ("castor", style::CASTOR),
        ("stable shading", style::STABLE),
    ] {
        let n = count_near(&img, area, (c.0, c.1, c.2), 12);
        assert!(n > 50, "{what}: only {n} pixels of its colour");
    }
    // Text was drawn: dark pixels in the title band.
    assert!(count_near(&img, (300, 900, 5, 45), (20, 20, 20), 60) > 200);
}

#[test]
fn eig_svg_has_axis_labels_and_critical_speeds_with_values() {
    let d = scratch("eig_svg");
    let out = d.join("eig.svg");
    let opts = EigOptions {
        imag: true,
        ..EigOptions::default()
    };
    let info = eig(&benchmark(), NAME, &SpeedRange::default(), &opts, &out).unwrap();
    assert_eq!(info.format, Format::Svg);
    let svg = svg_text(&out);
    for s in [
        NAME,
        "speed v (m/s)",
        "Re λ (1/s)",
        "|Im λ| (rad/s)",
        "weave 4.2924 m/s",
        "capsize 6.0243 m/s",
        "double root 0.6843 m/s",
        "4.29",
        "6.02",
        "clipped (window -10 to 10)",
        "castor Re λ down to -24.62 1/s",
        "weave |Im λ| up to 10.91 rad/s",
    ] {
        assert!(svg.contains(s), "SVG lacks {s:?}");
    }
}

#[test]
fn without_a_window_nothing_is_clipped() {
    let d = scratch("no_window");
    let out = d.join("eig.svg");
    let opts = EigOptions {
        window: None,
        ..EigOptions::default()
    };
    let info = eig(&benchmark(), NAME, &SpeedRange::default(), &opts, &out).unwrap();
    assert_eq!(info.hidden, 0);
    assert!(info.value_range.0 < -24.6, "{:?}", info.value_range);
    assert!(!svg_text(&out).contains("clipped"));
    let bad = EigOptions {
        window: Some((1.0, -1.0)),
        ..EigOptions::default()
    };
    assert!(matches!(
        eig(&benchmark(), NAME, &SpeedRange::default(), &bad, &out),
        Err(PlotError::Window { .. })
    ));
}

#[test]
fn eig4_png_and_svg() {
    let d = scratch("eig4");
    let png = d.join("eig4.png");
    let info = eig4(
        &benchmark(),
        NAME,
        &SpeedRange::default(),
        &EigOptions::default(),
        &png,
    )
    .unwrap();
    assert_eq!(info.size, (1600, 1200));
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1600, 1200));
    // Every quadrant holds weave-coloured markers (light rings or dark dots).
    for (x0, y0) in [(0, 100), (800, 100), (0, 620), (800, 620)] {
        let q = (x0, x0 + 800, y0, y0 + 480);
        let n = count_near(
            &img,
            q,
            (style::WEAVE.0, style::WEAVE.1, style::WEAVE.2),
            40,
        ) + count_near(
            &img,
            q,
            {
                let c = style::lighten(style::WEAVE, 0.2);
                (c.0, c.1, c.2)
            },
            40,
        );
        assert!(n > 100, "quadrant at ({x0}, {y0}): {n} weave pixels");
    }
    let svg_path = d.join("eig4.svg");
    eig4(
        &benchmark(),
        NAME,
        &SpeedRange::default(),
        &EigOptions::default(),
        &svg_path,
    )
    .unwrap();
    let svg = svg_text(&svg_path);
    for s in [
        "speed v (m/s)",
        "Re λ (1/s)",
        "Im λ (rad/s)",
        "the eigenvalues in the complex plane",
        "3-D",
        "weave 4.2924 m/s",
        "capsize 6.0243 m/s",
        "double root 0.6843 m/s",
    ] {
        assert!(svg.contains(s), "SVG lacks {s:?}");
    }
}

#[test]
fn pictures_are_deterministic() {
    let d = scratch("determinism");
    let m = benchmark();
    let opts = EigOptions {
        imag: true,
        ..EigOptions::default()
    };
    for (f, name) in [
        (eig as PlotFn, "a.png"),
        (eig as PlotFn, "a.svg"),
        (eig4 as PlotFn, "b.png"),
        (eig4 as PlotFn, "b.svg"),
    ] {
        let (p1, p2) = (d.join(&format!("1{name}")), d.join(&format!("2{name}")));
        f(&m, NAME, &SpeedRange::default(), &opts, &p1).unwrap();
        f(&m, NAME, &SpeedRange::default(), &opts, &p2).unwrap();
        assert!(
            std::fs::read(&p1).unwrap() == std::fs::read(&p2).unwrap(),
            "{name} differs between runs"
        );
    }
}

#[test]
fn speed_ranges_through_zero_and_other_sizes_draw() {
    let d = scratch("ranges");
    let m = benchmark();
    let sp = SpeedRange::new(-10.0, 10.0, 101).unwrap();
    let opts = EigOptions {
        imag: true,
        window: None,
        look: Look::pixels(800, 500),
        ..EigOptions::default()
    };
    eig(&m, "both directions", &sp, &opts, &d.join("a.png")).unwrap();
    eig4(
        &m,
        "both directions",
        &sp,
        &EigOptions {
            look: Look::pixels(1000, 750),
            ..opts.clone()
        },
        &d.join("b.png"),
    )
    .unwrap();
    let small = EigOptions {
        look: Look::pixels(200, 100),
        ..EigOptions::default()
    };
    assert!(matches!(
        eig(&m, "x", &sp, &small, &d.join("c.png")),
        Err(PlotError::Size { .. })
    ));
    // An unwritable destination is a write error naming the path, its cause the operating system's.
    let err = eig(
        &m,
        "x",
        &sp,
        &EigOptions::default(),
        &d.join("no/such/dir/e.png"),
    )
    .unwrap_err();
    assert!(matches!(err, PlotError::Write { .. }), "{err:?}");
    assert_eq!(
        crate::doc::error_chain(&err),
        format!(
            "cannot write {}: No such file or directory (os error 2)",
            d.join("no/such/dir/e.png").display()
        )
    );
}

#[test]
fn a_singular_mass_matrix_is_an_error() {
    let z = [[0.0; 2]; 2];
    let m = Matrices::given(z, z, z, z, 9.81);
    let d = scratch("singular");
    let out = d.join("eig.png");
    let err = eig(
        &m,
        "zero",
        &SpeedRange::default(),
        &EigOptions::default(),
        &out,
    )
    .unwrap_err();
    assert!(matches!(err, PlotError::Singular { .. }), "{err:?}");
    assert!(!out.exists());
}
