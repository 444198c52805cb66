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
