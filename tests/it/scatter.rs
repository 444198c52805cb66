//! `[[plot]] kind = "scatter"`: every design of a sampled study as a point over any two numeric
//! columns (a parameter, a result, a derived or a sensitivity column), coloured by stability or by a
//! third column (one point each, binned above 20 000 designs). Written by `whipple run`, drawn again
//! byte for byte by `whipple plot study`; a name that is no column of the designs table is an error
//! with the file, line and the closest name, at load time and when `plot study --study` reads the
//! columns from a run's table.

use std::path::{Path, PathBuf};

use crate::support::{ok, read, root, whipple};

/// 256 Sobol designs over the trail and the steer-axis tilt of the benchmark bike, with the front
/// offset and the sensitivities to `c` as columns, and `plots` after them.
fn study_file(dir: &Path, plots: &str) -> PathBuf {
    let bike = root().join("bikes/benchmark.toml");
    let path = dir.join("s.toml");
    let text = format!(
        "name = \"s\"\nbike = \"{}\"\n\
         [sample]\nmethod = \"sobol\"\ncount = 256\n\
         [[axis]]\nparam = \"c\"\nuniform = {{ from = 0.0, to = 0.15 }}\n\
         [[axis]]\nparam = \"lam_deg\"\nuniform = {{ from = 5.0, to = 30.0 }}\n\
         [analysis]\nsensitivities = [\"c\"]\n\
         [output]\nformats = [\"arrow\"]\nderived = [\"front_offset\"]\n{plots}",
        bike.display()
    );
    std::fs::write(&path, text).unwrap();
    path
}

const PLOTS: &str = "[[plot]]\nkind = \"scatter\"\nx = \"front_offset\"\ny = \"lam_deg\"\n\
     [[plot]]\nkind = \"scatter\"\nx = \"c\"\ny = \"lam_deg\"\nz = \"stable_width\"\nformats = [\"png\"]\n\
     [[plot]]\nkind = \"scatter\"\nx = \"c\"\ny = \"weave_speed\"\nz = \"d_weave_speed_d_c\"\nname = \"sens\"\n";

/// The width and height of a PNG, from its header.
fn png_size(path: &Path) -> (u32, u32) {
    let b = read(path);
    assert_eq!(&b[1..4], b"PNG", "{}", path.display());
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

#[test]
fn a_sampled_study_draws_its_scatters_and_plot_study_redraws_them_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let s = study_file(dir.path(), PLOTS);
    let out = dir.path().join("out");
    let o = ok(whipple()
        .arg("run")
        .arg(&s)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap());
    let stderr = String::from_utf8_lossy(&o.stderr);
    let plots = out.join("plots");
    let files = [
        "scatter-front_offset-lam_deg.png",
        "scatter-front_offset-lam_deg.svg",
        "scatter-stable_width-c-lam_deg.png",
        "sens.png",
        "sens.svg",
    ];
    for f in files {
        assert!(plots.join(f).is_file(), "{f} not written:\n{stderr}");
        assert!(stderr.contains(f), "{f} not reported:\n{stderr}");
    }
    assert!(!plots.join("scatter-stable_width-c-lam_deg.svg").exists());
    for f in files.iter().filter(|f| f.ends_with(".png")) {
        assert_eq!(png_size(&plots.join(f)), (1200, 900), "{f}");
        // Colour in the plot area: the points are drawn.
        let img = image::open(plots.join(f)).unwrap().to_rgb8();
        let coloured = img
            .pixels()
            .filter(|p| {
                let [r, g, b] = p.0;
                r.max(g).max(b) - r.min(g).min(b) > 60
            })
            .count();
        assert!(coloured > 2_000, "{f}: {coloured} coloured pixels");
    }
    let svg = String::from_utf8(read(&plots.join("scatter-front_offset-lam_deg.svg"))).unwrap();
    for want in [
        "front offset (m)",
        "steer axis tilt λ (deg)",
        "256 designs",
        "a stable speed interval (",
        "no stable speed (",
        "<circle",
    ] {
        assert!(svg.contains(want), "the SVG lacks {want:?}");
    }
    let svg = String::from_utf8(read(&plots.join("sens.svg"))).unwrap();
    for want in [
        "trail c (m)",
        "weave speed (m/s)",
        "d(weave speed)/dc ((m/s)/m)",
    ] {
        assert!(svg.contains(want), "the SVG lacks {want:?}");
    }
    // `plot study` draws the same bytes again, from the table alone.
    let before: Vec<Vec<u8>> = files.iter().map(|f| read(&plots.join(f))).collect();
    std::fs::remove_dir_all(&plots).unwrap();
    ok(whipple()
        .args(["plot", "study"])
        .arg(&out)
        .output()
        .unwrap());
    for (f, b) in files.iter().zip(&before) {
        assert!(read(&plots.join(f)) == *b, "{f} differs when drawn again");
    }
}

/// The errors of `whipple check` on the study with `plots`.
#[track_caller]
fn check_fails(plots: &str, want: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let s = study_file(dir.path(), plots);
    let o = whipple().arg("check").arg(&s).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    for w in want {
        assert!(stderr.contains(w), "{stderr}\n lacks {w:?}");
    }
}

#[test]
fn a_scatter_of_an_unknown_column_is_an_error_at_load_time() {
    let head = "[[plot]]\nkind = \"scatter\"\n";
    // The plots start on line 17 of the study file.
    check_fails(
        &format!("{head}x = \"front_ofset\"\ny = \"lam_deg\"\n"),
        &[
            "s.toml:19",
            "plot[0].x",
            "front_ofset",
            "not a numeric column",
            "did you mean `front_offset`",
        ],
    );
    check_fails(
        &format!("{head}x = \"c\"\ny = \"lam_dg\"\n"),
        &["s.toml:20", "plot[0].y", "did you mean `lam_deg`"],
    );
    check_fails(
        &format!("{head}x = \"c\"\ny = \"lam_deg\"\nz = \"d_weave_speed_d_lam_deg\"\n"),
        &["s.toml:21", "plot[0].z", "did you mean `d_weave_speed_d_c`"],
    );
    // A derived column the study does not write is no column.
    check_fails(
        &format!("{head}x = \"c\"\ny = \"total_mass\"\n"),
        &["plot[0].y", "`total_mass` is not a numeric column"],
    );
    check_fails(
        &format!("{head}x = \"c\"\ny = \"c\"\n"),
        &["plot[0].y", "must differ from `x`"],
    );
    check_fails(
        &format!("{head}x = \"c\"\ny = \"lam_deg\"\nat = {{ c = 0.1 }}\n"),
        &["plot[0].at", "a scatter draws every design"],
    );
    check_fails(
        "[[plot]]\nkind = \"scater\"\nx = \"c\"\ny = \"lam_deg\"\n",
        &["plot[0].kind", "did you mean `scatter`"],
    );
    // A surface still needs grid axes: a sampled parameter is not one.
    check_fails(
        "[[plot]]\nkind = \"map\"\nx = \"c\"\ny = \"lam_deg\"\n",
        &["plot[0].x", "not a varied parameter"],
    );
}

#[test]
fn plot_study_checks_a_scatter_against_the_columns_of_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let s = study_file(dir.path(), "");
    let out = dir.path().join("out");
    ok(whipple()
        .arg("run")
        .arg(&s)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap());
    let other = dir.path().join("other.toml");
    std::fs::write(
        &other,
        "[[plot]]\nkind = \"scatter\"\nx = \"front_offset\"\ny = \"lam_deg\"\nz = \"d_stable_width_d_cc\"\n",
    )
    .unwrap();
    let o = whipple()
        .args(["plot", "study"])
        .arg(&out)
        .arg("--study")
        .arg(&other)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    for w in [
        "other.toml:5",
        "plot[0].z",
        "d_stable_width_d_cc",
        "did you mean `d_stable_width_d_c`",
    ] {
        assert!(stderr.contains(w), "{stderr}\n lacks {w:?}");
    }
    // The same names that the run's table has are drawn.
    std::fs::write(
        &other,
        "[[plot]]\nkind = \"scatter\"\nx = \"front_offset\"\ny = \"lam_deg\"\nz = \"d_stable_width_d_c\"\nformats = [\"svg\"]\n",
    )
    .unwrap();
    ok(whipple()
        .args(["plot", "study"])
        .arg(&out)
        .arg("--study")
        .arg(&other)
        .output()
        .unwrap());
    let svg = out.join("plots/scatter-d_stable_width_d_c-front_offset-lam_deg.svg");
    let text = String::from_utf8(read(&svg)).unwrap();
    assert!(
        text.contains("d(stable speed width)/dc"),
        "the colour bar's label is missing"
    );
}

#[test]
fn a_large_sample_is_binned_and_counts_every_stable_design() {
    // 210 000 designs, more than the 20 000 drawn as points: each cell coloured by the stable
    // fraction of its designs, every design counted.
    let dir = tempfile::tempdir().unwrap();
    let s = crate::support::benchmark_study(
        dir.path(),
        "big",
        "[sample]\nmethod = \"random\"\ncount = 210_000\nseed = 4\n\
         [[axis]]\nparam = \"c\"\nuniform = { from = -0.02, to = 0.2 }\n\
         [[axis]]\nparam = \"lam_deg\"\nuniform = { from = 0.0, to = 40.0 }\n\
         [output]\nformats = [\"csv\", \"arrow\"]\n\
         [[plot]]\nkind = \"scatter\"\nx = \"c\"\ny = \"lam_deg\"\nformats = [\"svg\"]\n",
    );
    let out = dir.path().join("out");
    crate::support::run_study(&s, &out, &["--quiet"]);
    let rows = crate::support::csv_maps(&out.join("designs.csv"));
    let ok = rows.iter().filter(|r| r["status"] == "ok").count();
    let stable = rows
        .iter()
        .filter(|r| r["status"] == "ok" && r["stable_intervals"] != "0")
        .count();
    assert!(
        stable > 10_000 && stable < 200_000,
        "{stable} stable designs"
    );
    let svg = String::from_utf8(read(&out.join("plots/scatter-c-lam_deg.svg"))).unwrap();
    let legend = format!(
        "{} of {} analysed designs stable",
        thousands(stable),
        thousands(ok)
    );
    assert!(svg.contains(&legend), "no {legend:?} in the SVG");
    assert!(svg.contains("210 000 designs, binned in cells of"));
    assert!(svg.contains("stable fraction of a cell"));
    // A polygon a cell, not a circle a design.
    assert!(!svg.contains("<circle"));
    let elements = svg.lines().filter(|l| l.starts_with('<')).count();
    assert!(elements < 25_000, "{elements} elements");
}

/// `1 185`, `12 034`: digits in groups of three, as the legends write counts.
fn thousands(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

/// The value of attribute `name` of the SVG element `line`.
fn attr<'a>(line: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let at = line.find(&key)? + key.len();
    Some(&line[at..at + line[at..].find('"')?])
}

#[test]
fn the_point_view_of_a_two_mass_skate_sample_shows_each_quadrants_stable_share() {
    // The shipped study at 2^14 designs (drawn as points), its first scatter alone.
    let shipped = std::fs::read_to_string(root().join("studies/two-mass-skate.toml")).unwrap();
    let head = &shipped[..shipped.find("[[search]]").unwrap()];
    let bike = root().join("bikes/tms.toml");
    let text = head
        .replace("count = 131_072", "count = 16_384")
        .replace("\"../bikes/tms.toml\"", &format!("\"{}\"", bike.display()))
        + "[[plot]]\nkind = \"scatter\"\nx = \"front_offset\"\ny = \"lam_deg\"\n";
    assert!(text.contains("count = 16_384"));
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("tms.toml");
    std::fs::write(&study, text).unwrap();
    let out = dir.path().join("out");
    crate::support::run_study(&study, &out, &["--quiet"]);
    let rows = crate::support::csv_maps(&out.join("designs.csv"));
    let f = |r: &std::collections::HashMap<String, String>, k: &str| -> f64 {
        r[k].parse().unwrap_or(f64::NAN)
    };
    let quadrant = |fo: f64, lam: f64| usize::from(fo > 0.0) + 2 * usize::from(lam > 0.0);
    let (mut stable, mut ok) = ([0usize; 4], [0usize; 4]);
    for r in rows.iter().filter(|r| r["status"] == "ok") {
        let q = quadrant(f(r, "front_offset"), f(r, "lam_deg"));
        ok[q] += 1;
        stable[q] += usize::from(r["stable_intervals"] != "0");
    }
    // Where the points are (the translucent circles; the legend's are opaque), and the middles of
    // the excluded strip (light grey) and of the tilts (±20°).
    let svg = String::from_utf8(read(&out.join("plots/scatter-front_offset-lam_deg.svg"))).unwrap();
    let points: Vec<(f64, f64, &str)> = svg
        .lines()
        .filter(|l| l.starts_with("<circle") && attr(l, "opacity").is_some())
        .map(|l| {
            let v = |k: &str| attr(l, k).unwrap().parse::<f64>().unwrap();
            (v("cx"), v("cy"), attr(l, "fill").unwrap())
        })
        .collect();
    assert_eq!(points.len(), rows.len());
    let grey: Vec<f64> = points
        .iter()
        .filter(|p| p.2 == "#D4D4D4")
        .map(|p| p.0)
        .collect();
    let x0 = grey.iter().sum::<f64>() / grey.len() as f64;
    let (top, bottom) = points
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let (left, right) = points
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let y0 = 0.5 * (top + bottom);
    // The referee's measure: of the coloured pixels (channels more than 60 apart), the share nearer
    // the stable colour than the unstable one.
    let img = image::open(out.join("plots/scatter-front_offset-lam_deg.png"))
        .unwrap()
        .to_rgb8();
    let d =
        |p: [u8; 3], c: [f64; 3]| -> f64 { (0..3).map(|i| (f64::from(p[i]) - c[i]).powi(2)).sum() };
    let (mut green, mut coloured) = ([0usize; 4], [0usize; 4]);
    for y in (top - 5.0) as u32..(bottom + 5.0) as u32 {
        for x in (left - 5.0) as u32..(right + 5.0) as u32 {
            let p = img.get_pixel(x, y).0;
            if p.iter().max().unwrap() - p.iter().min().unwrap() <= 60 {
                continue;
            }
            let q = quadrant(f64::from(x) + 0.5 - x0, y0 - f64::from(y) - 0.5);
            coloured[q] += 1;
            green[q] += usize::from(d(p, [0.0, 158.0, 115.0]) < d(p, [213.0, 94.0, 0.0]));
        }
    }
    for q in 0..4 {
        let want = stable[q] as f64 / ok[q] as f64;
        let got = green[q] as f64 / coloured[q] as f64;
        if want == 0.0 {
            assert!(got < 0.005, "quadrant {q}: {got} green, no stable design");
        } else {
            assert!(
                got > want / 1.5 && got < want * 1.5,
                "quadrant {q}: a stable share of {want} drawn as {got} of the coloured pixels"
            );
        }
    }
}
