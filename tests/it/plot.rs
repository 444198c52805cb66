//! Pictures through the binary: `whipple plot eig`, `eig4`, `bike` and `study`. Each file must exist
//! and decode, a PNG must have plotted pixels in its plot area, an SVG the axis labels and the weave and
//! capsize labels with their values; a missing font is a clear error that writes nothing.
//! The text is drawn with the embedded DejaVu Sans: no test needs a system font.

use std::path::{Path, PathBuf};

use crate::support::{ok, root, whipple};

fn bike(name: &str) -> PathBuf {
    root().join("bikes").join(name)
}

/// Runs `whipple ARGS…`, which must succeed and print the file it wrote.
#[track_caller]
fn draw(args: &[&str], out: &Path) {
    let o = ok(whipple().args(args).arg("--out").arg(out).output().unwrap());
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(stdout.trim(), out.display().to_string());
    assert!(out.is_file(), "{} not written", out.display());
}

/// The PNG at `path`, decoded.
fn png(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

/// The share of pixels in the rectangle (fractions of width and height) that are not white.
fn inked(img: &image::RgbImage, (x0, x1, y0, y1): (f64, f64, f64, f64)) -> f64 {
    let (w, h) = img.dimensions();
    let (x0, x1) = ((x0 * f64::from(w)) as u32, (x1 * f64::from(w)) as u32);
    let (y0, y1) = ((y0 * f64::from(h)) as u32, (y1 * f64::from(h)) as u32);
    let mut n = 0usize;
    for y in y0..y1 {
        for x in x0..x1 {
            if img.get_pixel(x, y).0 != [255, 255, 255] {
                n += 1;
            }
        }
    }
    n as f64 / f64::from((x1 - x0) * (y1 - y0))
}

/// Pixels of `img` within `tol` of colour `c` per channel.
fn count_color(img: &image::RgbImage, c: [u8; 3], tol: u8) -> usize {
    img.pixels()
        .filter(|p| (0..3).all(|k| p.0[k].abs_diff(c[k]) <= tol))
        .count()
}

/// The text elements of an SVG: (fill colour, text), with the XML escapes undone.
fn svg_texts(svg: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for part in svg.split("<text").skip(1) {
        let Some((attrs, rest)) = part.split_once('>') else {
            continue;
        };
        let fill = attrs
            .split("fill=\"")
            .nth(1)
            .and_then(|f| f.split('"').next())
            .unwrap_or("")
            .to_string();
        let text = rest.split("</text>").next().unwrap_or("").trim();
        let text = text
            .replace("&lt;", "<")
            .replace("&gt;", ">")
            .replace("&quot;", "\"")
            .replace("&apos;", "'")
            .replace("&amp;", "&");
        out.push((fill, text));
    }
    out
}

#[track_caller]
fn has_texts(svg: &Path, want: &[&str]) {
    let text = std::fs::read_to_string(svg).unwrap();
    let texts = svg_texts(&text);
    for w in want {
        assert!(
            texts.iter().any(|(_, t)| t.contains(w)),
            "{} has no text {w:?}; it has {:?}",
            svg.display(),
            texts.iter().map(|t| &t.1).collect::<Vec<_>>()
        );
    }
}

#[test]
fn plot_eig_png_and_svg_of_the_benchmark_bike() {
    let dir = tempfile::tempdir().unwrap();
    let b = bike("benchmark.toml");
    let b = b.to_str().unwrap();
    let p = dir.path().join("eig.png");
    draw(&["plot", "eig", b], &p);
    let img = png(&p);
    assert_eq!(img.dimensions(), (1200, 800));
    // The plot area (left of the legend column, between the label strip and the x labels).
    assert!(inked(&img, (0.1, 0.7, 0.2, 0.85)) > 0.15);
    let s = dir.path().join("eig.svg");
    draw(&["plot", "eig", b, "--imag", "--speeds", "0:10:101"], &s);
    has_texts(
        &s,
        &[
            "Benchmark bicycle (Meijaard et al. 2007)",
            "speed v (m/s)",
            "Re λ (1/s)",
            "|Im λ| (rad/s)",
            "weave 4.2924 m/s",
            "capsize 6.0243 m/s",
            "double root 0.6843 m/s",
        ],
    );
}

#[test]
fn plot_eig4_of_the_schwinn_crown() {
    let dir = tempfile::tempdir().unwrap();
    let b = bike("schwinn-crown.toml");
    let b = b.to_str().unwrap();
    let p = dir.path().join("eig4.png");
    draw(&["plot", "eig4", b, "--size", "1200x900"], &p);
    let img = png(&p);
    assert_eq!(img.dimensions(), (1200, 900));
    for quadrant in [
        (0.05, 0.5, 0.15, 0.5),
        (0.55, 1.0, 0.15, 0.5),
        (0.05, 0.5, 0.55, 0.9),
        (0.55, 1.0, 0.55, 0.9),
    ] {
        assert!(inked(&img, quadrant) > 0.05, "{quadrant:?}");
    }
    let s = dir.path().join("eig4.svg");
    draw(&["plot", "eig4", b], &s);
    // JBike6's speeds for its default bike (g = 9.80665): 5.2769515799801381 and 7.9807385913961602.
    has_texts(
        &s,
        &[
            "Schwinn Crown",
            "speed v (m/s)",
            "Im λ (rad/s)",
            "weave 5.2770 m/s",
            "capsize 7.9807 m/s",
        ],
    );
}

#[test]
fn plot_bike_draws_the_diagram_of_both_descriptions() {
    let dir = tempfile::tempdir().unwrap();
    // A jbike6 bike: every body, with the coordinate frames.
    let b = bike("schwinn-crown.toml");
    let p = dir.path().join("crown.png");
    draw(&["plot", "bike", b.to_str().unwrap(), "--axes"], &p);
    let img = png(&p);
    assert!(inked(&img, (0.1, 0.7, 0.15, 0.85)) > 0.05);
    // The rider's disks (its colour, translucent on white) and the ground below y = 0.
    // (Scaled down together so that the largest is 4.5% of the wheelbase: 2002 pixels.)
    assert!(count_color(&img, [235, 201, 220], 12) > 1500);
    assert!(count_color(&img, [238, 232, 220], 3) > 10_000);
    let s = dir.path().join("crown.svg");
    draw(&["plot", "bike", b.to_str().unwrap(), "--axes"], &s);
    has_texts(
        &s,
        &[
            "Schwinn Crown",
            "x: forward from the rear contact (m)",
            "y: height (m)",
            "wheelbase 1.016 m",
            "trail 0.09097 m",
            "head angle 70.98°",
            "rider, 80 kg",
            "frame, 2.5 kg",
            "rack, 2 kg",
            "fork, 1.5 kg",
            "basket, 1.5 kg",
            "total, 91.14 kg",
            "u, v: steer-axis frame",
        ],
    );
    // A benchmark bike: bodies B and H.
    let s = dir.path().join("bench.svg");
    draw(
        &["plot", "bike", bike("benchmark.toml").to_str().unwrap()],
        &s,
    );
    has_texts(
        &s,
        &[
            "B: rear frame and rider, 85 kg",
            "H: front frame and handlebar, 4 kg",
            "wheelbase 1.02 m",
            "trail 0.08 m",
            "head angle 72°",
        ],
    );
}

#[test]
fn plot_bike_inertia_ellipse_parses_and_changes_the_picture() {
    let dir = tempfile::tempdir().unwrap();
    let b = bike("benchmark.toml");
    // A bad style: a usage error, exit status 2, nothing written.
    let bad = dir.path().join("bad.svg");
    let o = whipple()
        .args(["plot", "bike"])
        .arg(&b)
        .args(["--inertia", "circles", "--out"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("disks") && stderr.contains("ellipse"),
        "{stderr}"
    );
    assert!(!bad.exists());
    let mut svgs = Vec::new();
    for style in [None, Some("disks"), Some("ellipse")] {
        let s = dir.path().join(format!("{style:?}.svg"));
        let mut args = vec!["plot", "bike", b.to_str().unwrap()];
        if let Some(st) = style {
            args.extend(["--inertia", st]);
        }
        draw(&args, &s);
        svgs.push(std::fs::read_to_string(&s).unwrap());
    }
    // The default is the disks; the ellipses differ, and say what they are.
    assert_eq!(svgs[0], svgs[1]);
    assert_ne!(svgs[1], svgs[2]);
    assert!(svgs[2].contains("inertia ellipse"));
}

#[test]
fn plot_bike_makes_a_wrong_input_visible() {
    let dir = tempfile::tempdir().unwrap();
    // The Schwinn Crown with its rider under the ground and its basket far ahead of the front wheel.
    let text = std::fs::read_to_string(bike("schwinn-crown.toml")).unwrap();
    let text = text
        .replace("y = 1.2                   # m", "y = -0.4")
        .replace("u = 0.15\n", "u = 0.9\n");
    let odd = dir.path().join("odd.toml");
    std::fs::write(&odd, text).unwrap();
    let s = dir.path().join("odd.svg");
    let o = ok(whipple()
        .args(["plot", "bike"])
        .arg(&odd)
        .arg("--out")
        .arg(&s)
        .output()
        .unwrap());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("rider: centre of mass under the ground"),
        "{stderr}"
    );
    has_texts(
        &s,
        &[
            "warning: rider: centre of mass under the ground (y = -0.4 m)",
            "warning: basket: centre of mass ahead of the front wheel",
        ],
    );
}

#[test]
fn plot_errors_exit_2_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let b = bike("benchmark.toml");
    // No such font file.
    let p = dir.path().join("x.png");
    let o = whipple()
        .args(["plot", "eig"])
        .arg(&b)
        .arg("--out")
        .arg(&p)
        .arg("--font")
        .arg(dir.path().join("none.ttf"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("none.ttf: no such file"), "{stderr}");
    assert!(!p.exists());
    // An extension that names no picture format.
    let p = dir.path().join("x.jpg");
    let o = whipple()
        .args(["plot", "bike"])
        .arg(&b)
        .arg("--out")
        .arg(&p)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains(".png, .svg or .pdf"));
    assert!(!p.exists());
    // A bad speed range.
    let o = whipple()
        .args(["plot", "eig"])
        .arg(&b)
        .args(["--speeds", "5:1:10"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    // Not a results folder.
    let o = whipple()
        .args(["plot", "study"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("designs.arrow"));
}

/// A small study of the benchmark bike over trail and steer-axis tilt and, at three values, the front
/// frame mass; `plots` is appended (the `[[plot]]` tables).
fn small_study(plots: &str) -> String {
    let bike = bike("benchmark.toml");
    format!(
        "name = \"plot-test\"\nbike = {:?}\n\n\
         [[axis]]\nparam = \"c\"\nlinspace = {{ from = 0.0, to = 0.2, count = 11 }}\n\n\
         [[axis]]\nparam = \"lam_deg\"\nlinspace = {{ from = 5.0, to = 35.0, count = 7 }}\n\n\
         [[axis]]\nparam = \"mH\"\nvalues = [2.0, 4.0, 6.0]\n\n\
         [analysis]\nspeeds = {{ from = 0.0, to = 10.0 }}\n\n\
         [output]\nformats = [\"arrow\", \"csv\"]\n{plots}",
        bike.display().to_string()
    )
}

/// Runs the small study without `[[plot]]` tables into `dir/res` and returns that folder.
fn run_plain_study(dir: &Path) -> PathBuf {
    let plain = dir.join("plain.toml");
    std::fs::write(&plain, small_study("")).unwrap();
    let res = dir.join("res");
    ok(whipple()
        .arg("run")
        .arg(&plain)
        .arg("--out")
        .arg(&res)
        .arg("--quiet")
        .output()
        .unwrap());
    res
}

const PLOTS: &str = "\n[[plot]]\nkind = \"surface\"\nx = \"c\"\ny = \"lam_deg\"\nat = { mH = 4 }\n\n\
                     [[plot]]\nkind = \"map\"\nx = \"c\"\ny = \"lam_deg\"\nat = { mH = 4 }\nname = \"map\"\n";

#[test]
fn plot_study_redraws_surfaces_and_maps_from_the_table() {
    let dir = tempfile::tempdir().unwrap();
    // Run the study without [[plot]] tables, so the pictures below come from `plot study` alone.
    let res = run_plain_study(dir.path());
    // Redraw with the [[plot]]s of the study file.
    let with_plots = dir.path().join("plot-test.toml");
    std::fs::write(&with_plots, small_study(PLOTS)).unwrap();
    let o = ok(whipple()
        .args(["plot", "study"])
        .arg(&res)
        .arg("--study")
        .arg(&with_plots)
        .output()
        .unwrap());
    let listed: Vec<String> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(str::to_string)
        .collect();
    let plots = res.join("plots");
    let want = [
        plots.join("surface-c-lam_deg-mH-4.png"),
        plots.join("surface-c-lam_deg-mH-4.svg"),
        plots.join("map.png"),
        plots.join("map.svg"),
    ];
    assert_eq!(
        listed,
        want.iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
    );
    for p in want.iter().filter(|p| p.extension().unwrap() == "png") {
        let img = png(p);
        assert_eq!(img.dimensions(), (1200, 900));
        assert!(inked(&img, (0.15, 0.75, 0.2, 0.8)) > 0.1, "{}", p.display());
    }
    has_texts(
        &want[1],
        &[
            "plot-test: weave and capsize speeds",
            "at front frame mass mH = 4 kg",
            "trail c (m)",
            "steer axis tilt λ (deg)",
            "speed (m/s)",
            "capsize speed (solid surface)",
            "weave speed (mesh)",
            // The colour bar of the solid's height colours.
            "capsize speed (m/s)",
        ],
    );
    has_texts(
        &want[3],
        &[
            "plot-test: map of stable speed width (m/s)",
            "trail c (m)",
            "steer axis tilt λ (deg)",
            "stable speed width (m/s)",
            "stable region (stable width > 0)",
            "weave speed (m/s)",
            "capsize speed (m/s)",
        ],
    );
    // The contour labels: numbers in the weave and capsize colours, each within the range of that speed
    // over the slice drawn (mH = 4 in the CSV table).
    let csv = std::fs::read_to_string(res.join("designs.csv")).unwrap();
    let mut rows = csv.lines();
    let header: Vec<&str> = rows.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (mh, weave, capsize) = (col("mH"), col("weave_speed"), col("capsize_speed"));
    let range = |k: usize| {
        let v: Vec<f64> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|f| f[mh].parse::<f64>() == Ok(4.0))
            .filter_map(|f| f[k].parse::<f64>().ok())
            .collect();
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    };
    let svg = std::fs::read_to_string(&want[3]).unwrap();
    let texts = svg_texts(&svg);
    // The label colours: the weave and capsize colours darkened by a fifth.
    for (fill, k, what) in [("#005B8E", weave, "weave"), ("#AA4B00", capsize, "capsize")] {
        let (lo, hi) = range(k);
        let labels: Vec<f64> = texts
            .iter()
            .filter(|(f, _)| f.eq_ignore_ascii_case(fill))
            .map(|(_, t)| {
                t.parse::<f64>()
                    .unwrap_or_else(|_| panic!("{what} label {t:?}"))
            })
            .collect();
        assert!(!labels.is_empty(), "no {what} contour label");
        for v in labels {
            assert!(v > lo && v < hi, "{what} label {v} outside {lo}..{hi}");
        }
    }
}

#[test]
fn plot_study_checks_the_plot_tables() {
    let dir = tempfile::tempdir().unwrap();
    let res = run_plain_study(dir.path());
    // The slice left open: the third axis is not fixed.
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        small_study("\n[[plot]]\nkind = \"map\"\nx = \"c\"\ny = \"lam_deg\"\n"),
    )
    .unwrap();
    let o = whipple()
        .args(["plot", "study"])
        .arg(&res)
        .arg("--study")
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("bad.toml:") && e.contains("missing key `plot[0].at`"),
        "{e}"
    );
    assert!(e.contains("mH"), "{e}");
    // A value that is not on its axis.
    std::fs::write(
        &bad,
        small_study("\n[[plot]]\nkind = \"map\"\nx = \"c\"\ny = \"lam_deg\"\nat = { mH = 5 }\n"),
    )
    .unwrap();
    let o = whipple()
        .args(["plot", "study"])
        .arg(&res)
        .arg("--study")
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("the nearest are 4 and 6"), "{e}");
    // The run's own study has no [[plot]]: nothing drawn, a note.
    let o = ok(whipple()
        .args(["plot", "study"])
        .arg(&res)
        .output()
        .unwrap());
    assert!(o.stdout.is_empty());
    assert!(String::from_utf8_lossy(&o.stderr).contains("no [[plot]]"));
}

#[test]
fn plot_study_takes_a_file_of_plot_tables_alone() {
    let dir = tempfile::tempdir().unwrap();
    let res = run_plain_study(dir.path());
    // Only [[plot]] tables: the axes, speeds and name are the run's own.
    let only = dir.path().join("only-plots.toml");
    let plots = "[[plot]]\nkind = \"map\"\nx = \"c\"\ny = \"lam_deg\"\nat = { mH = 4 }\n\
                 name = \"m\"\nformats = [\"svg\"]\n";
    std::fs::write(&only, plots).unwrap();
    let o = ok(whipple()
        .args(["plot", "study"])
        .arg(&res)
        .arg("--study")
        .arg(&only)
        .output()
        .unwrap());
    let svg = res.join("plots/m.svg");
    assert_eq!(
        String::from_utf8_lossy(&o.stdout).trim(),
        svg.display().to_string()
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("plot-test: map of"),
        "title names the run's study"
    );
    assert!(
        text.contains("speeds 0 to 10 m/s"),
        "subtitle has the run's speeds"
    );
    // A bad key of a [[plot]] table is still an error, with the file and line.
    std::fs::write(&only, format!("{plots}colour = \"red\"\n")).unwrap();
    let o = whipple()
        .args(["plot", "study"])
        .arg(&res)
        .arg("--study")
        .arg(&only)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("only-plots.toml:8") && err.contains("colour"),
        "{err}"
    );
}

/// `plot eig BIKE BIKE` overlays the bikes: both names in the legend, the second bike's curves
/// dashed (many short strokes in the weave colour) beside the first's solid ones; `--subtitle`,
/// `--legend` and `--markers` parse and change the picture; a bad second bike file is an error that
/// names it (exit status 2) and writes nothing.
#[test]
fn plot_eig_overlays_bikes_and_its_new_flags_change_the_picture() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (bike("benchmark.toml"), bike("schwinn-crown.toml"));
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    let one = dir.path().join("one.svg");
    draw(&["plot", "eig", a], &one);
    let two = dir.path().join("two.svg");
    draw(&["plot", "eig", a, b], &two);
    let svg = std::fs::read_to_string(&two).unwrap();
    has_texts(
        &two,
        &[
            "Benchmark bicycle (Meijaard et al. 2007)",
            "weave",
            "capsize",
        ],
    );
    assert!(
        svg.contains("Schwinn"),
        "the second bike is not in the legend"
    );
    // The weave colour #0072b2 (as the canvas writes it; any case): a long solid polyline (bike 1)
    // and many short dashes (bike 2), each through the few samples it spans (at most 6 points).
    let weave_line =
        |l: &str| l.contains("<polyline") && l.to_ascii_lowercase().contains("#0072b2");
    let weave: Vec<&str> = svg.lines().filter(|l| weave_line(l)).collect();
    let points = |l: &str| {
        l.split("points=\"")
            .nth(1)
            .map_or(0, |p| p.split(' ').count())
    };
    assert!(weave.iter().any(|l| points(l) > 50), "no solid weave line");
    let dashes = weave.iter().filter(|l| points(l) <= 6).count();
    let dashes_one = std::fs::read_to_string(&one)
        .unwrap()
        .lines()
        .filter(|l| weave_line(l) && points(l) <= 6)
        .count();
    assert!(
        dashes > dashes_one + 50,
        "{dashes} vs {dashes_one}: no dashed bike"
    );
    // The new flags.
    let base = std::fs::read(&one).unwrap();
    for flags in [
        &["--subtitle", "Fig. 3 redrawn"][..],
        &["--legend"][..],
        &["--markers"][..],
    ] {
        let p = dir.path().join("flag.svg");
        let mut args = vec!["plot", "eig", a];
        args.extend_from_slice(flags);
        draw(&args, &p);
        assert_ne!(
            std::fs::read(&p).unwrap(),
            base,
            "{flags:?} changed nothing"
        );
    }
    let p = dir.path().join("sub.svg");
    draw(&["plot", "eig", a, "--subtitle", "Fig. 3 redrawn"], &p);
    has_texts(&p, &["Fig. 3 redrawn"]);
    // A bad second file.
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "this is not a bike\n").unwrap();
    let out = dir.path().join("bad.png");
    let o = whipple()
        .args(["plot", "eig", a])
        .arg(&bad)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("bad.toml"), "{stderr}");
    assert!(!out.exists());
    // eig4 draws one bike.
    let o = whipple().args(["plot", "eig4", a, b]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// Every picture command, with its arguments, on the benchmark bike.
fn every_picture_command() -> Vec<(&'static str, Vec<&'static str>)> {
    vec![
        ("eig", vec!["--speeds", "0:10:21"]),
        ("eig4", vec!["--speeds", "0:10:21"]),
        ("bike", vec![]),
        ("bode", vec!["--speed", "5", "--frequencies", "0.1:100:20"]),
        ("root-locus", vec!["--speed", "5"]),
        ("poles", vec!["--speeds", "0:10:11"]),
        ("nonlinear-check", vec!["--speeds", "0:10:21"]),
        (
            "simulate",
            vec![
                "--speed",
                "5",
                "--initial",
                "lean-rate=0.5",
                "--duration",
                "2",
                "--step",
                "0.01",
            ],
        ),
    ]
}

#[test]
fn every_picture_command_writes_a_deterministic_vector_pdf() {
    let dir = tempfile::tempdir().unwrap();
    let b = bike("benchmark.toml");
    for (cmd, args) in every_picture_command() {
        let draw = |name: &str| {
            let p = dir.path().join(format!("{cmd}-{name}.pdf"));
            ok(whipple()
                .args(["plot", cmd])
                .arg(&b)
                .args(&args)
                .arg("--out")
                .arg(&p)
                .output()
                .unwrap());
            std::fs::read(&p).unwrap()
        };
        let (a, again) = (draw("a"), draw("b"));
        assert!(a.starts_with(b"%PDF-"), "{cmd}");
        assert!(a == again, "{cmd}: two runs gave different PDF bytes");
        // The text is text, in the embedded DejaVu Sans (a subset of it, in the file).
        let has = |s: &[u8]| a.windows(s.len()).any(|w| w == s);
        assert!(
            has(b"DejaVuSans") && has(b"/FontFile2"),
            "{cmd}: no embedded font"
        );
        assert!(
            !has(b"/CreationDate") && !has(b"/ID ["),
            "{cmd}: a date or an id"
        );
    }
    // A study's [[plot]] formats may name "pdf".
    let res = run_plain_study(dir.path());
    let only = dir.path().join("pdf-plots.toml");
    std::fs::write(
        &only,
        small_study(
            "\n[[plot]]\nkind = \"map\"\nx = \"c\"\ny = \"lam_deg\"\nat = { mH = 4.0 }\nformats = [\"pdf\"]\n",
        ),
    )
    .unwrap();
    ok(whipple()
        .args(["plot", "study"])
        .arg(&res)
        .arg("--study")
        .arg(&only)
        .output()
        .unwrap());
    let pdf = std::fs::read(res.join("plots/map-stable_width-c-lam_deg-mH-4.pdf")).unwrap();
    assert!(pdf.starts_with(b"%PDF-"));
}

#[test]
fn pictures_need_no_system_font() {
    // Without --font the embedded DejaVu Sans draws the text: the same bytes as the font's file in
    // the source tree passed explicitly, whatever the machine has installed, and no warning.
    let dir = tempfile::tempdir().unwrap();
    let b = bike("benchmark.toml");
    let copy = root().join("src/plot/fonts/DejaVuSans.ttf");
    for (cmd, args) in every_picture_command() {
        let (a, e) = (dir.path().join("a.png"), dir.path().join("e.png"));
        let o = ok(whipple()
            .args(["plot", cmd])
            .arg(&b)
            .args(&args)
            .arg("--out")
            .arg(&a)
            .output()
            .unwrap());
        assert!(
            !String::from_utf8_lossy(&o.stderr).contains("font"),
            "{cmd}"
        );
        ok(whipple()
            .args(["plot", cmd])
            .arg(&b)
            .args(&args)
            .arg("--out")
            .arg(&e)
            .arg("--font")
            .arg(&copy)
            .output()
            .unwrap());
        assert_eq!(
            std::fs::read(&a).unwrap(),
            std::fs::read(&e).unwrap(),
            "{cmd}"
        );
    }
}
