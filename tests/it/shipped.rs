//! The README's findings from the shipped sampled studies, computed again from their tables:
//! `studies/two-mass-skate.toml` and `studies/no-trail-no-gyro.toml`. Each number the README states
//! is checked here and must appear in the README as written.

use std::collections::HashMap;
use std::path::Path;

use crate::support::{csv_maps, root, run_study};

type Row = HashMap<String, String>;

fn run(study: &str, out: &Path) -> Vec<Row> {
    run_study(&root().join("studies").join(study), out, &["--quiet"]);
    csv_maps(&out.join("designs.csv"))
}

fn f(r: &Row, k: &str) -> f64 {
    r[k].parse().unwrap_or(f64::NAN)
}

fn stable(r: &Row) -> bool {
    r["status"] == "ok" && r["stable_intervals"] != "0"
}

/// The area under the ROC curve of `x` for telling stable from unstable designs: the chance that a
/// random stable design has a larger value than a random unstable one (ties count half).
fn auc(rows: &[&Row], k: &str) -> f64 {
    let mut v: Vec<(f64, bool)> = rows.iter().map(|r| (f(r, k), stable(r))).collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let pos = v.iter().filter(|x| x.1).count() as f64;
    let neg = v.len() as f64 - pos;
    let (mut rank_sum, mut i) = (0.0, 0);
    while i < v.len() {
        let j = i + v[i..].iter().take_while(|x| x.0 == v[i].0).count();
        let mid = (i + j + 1) as f64 / 2.0;
        rank_sum += mid * v[i..j].iter().filter(|x| x.1).count() as f64;
        i = j;
    }
    (rank_sum - pos * (pos + 1.0) / 2.0) / (pos * neg)
}

/// Every best design of every search is certified stable over its reported speeds and has the
/// margin its search asks for: max_stability ≤ −min_stability, proved by the shifted Hurwitz
/// conditions in certified arithmetic and checked again by the 96-digit oracle of `oracle.rs`.
fn every_best_design_is_certified(out: &Path, m: &serde_json::Value, text: &str) {
    use whipple::bike::Bike;
    use whipple::linear::Matrices;
    use whipple::stability::{self, Certified, CharPoly, Decider};
    let mut checked = 0;
    for search in m["searches"].as_array().unwrap() {
        let x = search["min_stability"].as_f64().unwrap();
        assert_eq!(x, 1e-6);
        for best in search["best"].as_array().unwrap() {
            let bike = Bike::load(out.join(best["file"].as_str().unwrap())).unwrap();
            let b = bike.benchmark();
            let mat = Matrices::from_benchmark(&b);
            let cp = CharPoly::new(&mat);
            let a = whipple::analysis::analyze(&mat, 0.0, 30.0, Default::default());
            assert_eq!(a.certified, Certified::Double, "{}", bike.name);
            // Stable from its weave speed to the end of the range, no capsize speed.
            assert_eq!(a.stable_intervals.len(), 1, "{}", bike.name);
            let i = a.stable_intervals[0];
            let w = a.critical.weave.unwrap();
            assert_eq!((i.from, i.to, a.critical.capsize), (w, 30.0, None));
            let o = crate::oracle::model(&b.to_array());
            for k in 1..=50 {
                let v = w + (30.0 - w) * (k as f64 / 50.0).powi(3);
                assert!(cp.is_stable(v), "{} at {v}", bike.name);
                assert!(
                    o.hurwitz_signs(v)
                        .iter()
                        .all(|s| *s == std::cmp::Ordering::Greater),
                    "{} at {v}: the oracle says not stable",
                    bike.name
                );
            }
            // The margin: every eigenvalue below −min_stability at max_stability_speed.
            let (ms, at) = (a.margins.max_stability, a.margins.max_stability_speed);
            assert!(ms <= -x, "{}: {ms}", bike.name);
            assert!(Decider::new(&cp).all_below(at, -x), "{}", bike.name);
            assert!(
                o.shifted_signs(at, -x)
                    .iter()
                    .all(|s| *s == std::cmp::Ordering::Greater),
                "{}: the oracle finds an eigenvalue above −{x} at {at}",
                bike.name
            );
            assert!(
                stability::max_stability(&cp, 0.0, 30.0, &stability::double_roots(&cp, 0.0, 30.0))
                    .value
                    <= -x
            );
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked}");
    // The README's figure for the best one.
    let best = Bike::load(out.join("best/minimize-weave_speed/1.toml")).unwrap();
    let a = whipple::analysis::analyze(
        &Matrices::from_benchmark(&best.benchmark()),
        0.0,
        30.0,
        Default::default(),
    );
    says(
        text,
        &format!(
            "its `max_stability` is {:.1}·10⁻⁵ 1/s",
            a.margins.max_stability * 1e5
        )
        .replace('-', "−"),
    );
}

fn readme() -> String {
    std::fs::read_to_string(root().join("README.md")).unwrap()
}

#[track_caller]
fn says(readme: &str, text: &str) {
    assert!(readme.contains(text), "the README does not say {text:?}");
}

fn range(rows: &[&Row], k: &str) -> (f64, f64) {
    rows.iter()
        .map(|r| f(r, k))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        })
}

/// The viridis stops of the binned scatter's colour scale (`src/plot/study/scatter.rs`).
const VIRIDIS: [[f64; 3]; 8] = [
    [68.0, 1.0, 84.0],
    [70.0, 50.0, 126.0],
    [54.0, 92.0, 141.0],
    [39.0, 127.0, 142.0],
    [31.0, 161.0, 135.0],
    [74.0, 193.0, 109.0],
    [160.0, 218.0, 57.0],
    [253.0, 231.0, 37.0],
];

/// The stable fraction a pixel of a binned scatter shows: the value of the viridis colour nearest
/// it, if one is near (not the grey, white, grid or text).
fn fraction_shown(p: [u8; 3]) -> Option<f64> {
    let at = |t: f64| {
        let x = t * 7.0;
        let k = (x.floor() as usize).min(6);
        let f = x - k as f64;
        [0, 1, 2].map(|c| VIRIDIS[k][c] + (VIRIDIS[k + 1][c] - VIRIDIS[k][c]) * f)
    };
    (0..=128)
        .map(|k| {
            let t = f64::from(k) / 128.0;
            let c = at(t);
            let d: f64 = (0..3).map(|i| (f64::from(p[i]) - c[i]).powi(2)).sum();
            (d, t)
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .filter(|(d, _)| *d <= 300.0)
        .map(|(_, t)| t)
}

/// The boxes (x0, y0, x1, y1) and fills of the SVG's polygons, less those of the colour bar's strip
/// (the rows that share one x range).
fn cell_boxes(svg: &str) -> Vec<((f64, f64, f64, f64), String)> {
    let attr = |l: &str, k: &str| -> String {
        let key = format!(" {k}=\"");
        let at = l.find(&key).unwrap() + key.len();
        l[at..at + l[at..].find('"').unwrap()].to_string()
    };
    let all: Vec<((f64, f64, f64, f64), String)> = svg
        .lines()
        .filter(|l| l.starts_with("<polygon "))
        .map(|l| {
            let b = attr(l, "points").split(' ').fold(
                (f64::MAX, f64::MAX, f64::MIN, f64::MIN),
                |b, p| {
                    let (x, y) = p.split_once(',').unwrap();
                    let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
                    (b.0.min(x), b.1.min(y), b.2.max(x), b.3.max(y))
                },
            );
            (b, attr(l, "fill"))
        })
        .collect();
    let shared =
        |b: &(f64, f64, f64, f64)| all.iter().filter(|(o, _)| o.0 == b.0 && o.2 == b.2).count();
    all.iter()
        .filter(|(b, _)| shared(b) < 100)
        .cloned()
        .collect()
}

/// The scatter of steer-axis tilt against front offset (`png`, and its `svg` for where the cells
/// are) shows in each quadrant the stable share of its analysed designs (within a factor of 1.5;
/// under 1 % where there is none): the referee's complaint was a quadrant where 8.6 % of the
/// designs are stable and 42 % of the coloured pixels were green. Binned, a pixel shows its cell's
/// stable fraction; the quadrants are split at the middle of the excluded strip around zero offset
/// (light grey cells) and of the tilts (±20°).
fn the_scatter_shows_the_stable_share(rows: &[Row], png: &Path) {
    let quadrant = |fo: f64, lam: f64| usize::from(fo > 0.0) + 2 * usize::from(lam > 0.0);
    let (mut stables, mut ok) = ([0usize; 4], [0usize; 4]);
    for r in rows.iter().filter(|r| r["status"] == "ok") {
        let q = quadrant(f(r, "front_offset"), f(r, "lam_deg"));
        ok[q] += 1;
        stables[q] += usize::from(stable(r));
    }
    let cells = cell_boxes(&std::fs::read_to_string(png.with_extension("svg")).unwrap());
    let union = |pick: &dyn Fn(&str) -> bool| {
        cells
            .iter()
            .filter(|(_, f)| pick(f))
            .fold((f64::MAX, f64::MAX, f64::MIN, f64::MIN), |u, (b, _)| {
                (u.0.min(b.0), u.1.min(b.1), u.2.max(b.2), u.3.max(b.3))
            })
    };
    let all = union(&|_| true);
    let grey = union(&|f| f == "#D4D4D4");
    let (x0, y0) = (0.5 * (grey.0 + grey.2), 0.5 * (all.1 + all.3));
    let img = image::open(png).unwrap().to_rgb8();
    // The PNG is the layout at 1:1 (the screen style).
    assert_eq!(img.width(), 1200);
    let (mut sum, mut n) = ([0.0; 4], [0usize; 4]);
    for y in (all.1.ceil() as u32)..(all.3.floor() as u32) {
        for x in (all.0.ceil() as u32)..(all.2.floor() as u32) {
            if let Some(t) = fraction_shown(img.get_pixel(x, y).0) {
                let q = quadrant(f64::from(x) + 0.5 - x0, y0 - f64::from(y) - 0.5);
                sum[q] += t;
                n[q] += 1;
            }
        }
    }
    for q in 0..4 {
        let want = stables[q] as f64 / ok[q] as f64;
        let got = sum[q] / n[q] as f64;
        if want == 0.0 {
            assert!(got < 0.01, "quadrant {q}: {got} shown, no stable design");
        } else {
            assert!(
                got > want / 1.5 && got < want * 1.5,
                "quadrant {q}: a stable share of {want} shown as {got}"
            );
        }
    }
}

#[test]
fn the_two_mass_skate_findings_of_the_readme() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tms");
    let rows = run("two-mass-skate.toml", &out);
    the_scatter_shows_the_stable_share(&rows, &out.join("plots/scatter-front_offset-lam_deg.png"));
    crate::gallery::check_study_pictures("two-mass-skate", &out);
    let text = readme();
    assert_eq!(rows.len(), 131_072);
    let excluded = rows.iter().filter(|r| r["status"] == "excluded").count();
    let ok_rows: Vec<&Row> = rows.iter().filter(|r| r["status"] == "ok").collect();
    let st: Vec<&Row> = ok_rows.iter().copied().filter(|r| stable(r)).collect();
    assert_eq!((excluded, ok_rows.len(), st.len()), (8449, 122_623, 8576));
    says(&text, "excludes 8 449 designs. Of the 122 623 analysed:");
    says(&text, "8 576 (6.99 %) are self-stable");
    assert_eq!(
        format!("{:.2}", 100.0 * st.len() as f64 / ok_rows.len() as f64),
        "6.99"
    );
    assert!(rows.iter().all(|r| r["capsize_speed"].is_empty()));
    // bikes/tms.toml: weave speed 2.841 m/s; the share of stable designs weaving stably lower.
    let lower = st
        .iter()
        .filter(|r| f(r, "weave_speed") < 2.8410083233664256)
        .count();
    assert_eq!(
        format!("{:.1}", 100.0 * lower as f64 / st.len() as f64),
        "16.9"
    );
    says(&text, "16.9 % of the stable sampled designs");
    assert_eq!(format!("{:.3}", range(&st, "weave_speed").0), "0.578");
    // The searches, as the manifest and the best bikes give them.
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
    // serde_json reads floats to within an ulp: the digits are those of search.csv.
    let mut trace = csv::Reader::from_path(out.join("search.csv")).unwrap();
    let objective_at = trace
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == "objective")
        .unwrap();
    let trace: Vec<csv::StringRecord> = trace.records().map(Result::unwrap).collect();
    let best = |k: usize| {
        let row = m["searches"][k]["best"][0]["search_row"].as_u64().unwrap() as usize;
        trace[row][objective_at].to_string()
    };
    assert_eq!(best(0), "29.772356320779462");
    assert_eq!(best(1), "0.22764367922053824");
    says(&text, "ends at 0.22764367922053824 m/s");
    says(&text, "at 29.772356320779462 m/s");
    // Where it is: xB, zB, xH, zH, mH, lam_deg.
    let v: Vec<f64> = m["searches"][1]["best"][0]["values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let place = format!(
        "the rear mass at x = {:.3} m and {:.3} m up, the front mass at x = {:.3} m, {:.3} m up and \
         {:.2} kg, tilt −{:.2}°",
        v[0], -v[1], v[2], -v[3], v[4], -v[5]
    );
    assert!(v[5] < 0.0);
    says(&text, &place);
    // Both searches end at the same design: a stable range to the end of the speed range is
    // widest where it starts lowest.
    assert_eq!(
        m["searches"][0]["best"][0]["values"],
        m["searches"][1]["best"][0]["values"]
    );
    every_best_design_is_certified(&out, &m, &text);
    // The separating quantity.
    let scores: Vec<(String, f64)> = [
        "steer_gravity_stiffness",
        "xB",
        "total_com_x",
        "front_offset",
        "lam_deg",
    ]
    .iter()
    .map(|k| {
        let a = auc(&ok_rows, k);
        (k.to_string(), a.max(1.0 - a))
    })
    .collect();
    // The directions the README gives: stable designs have lower K0δδ, higher xB and total_com_x,
    // lower front_offset and tilt (an AUC below 1/2 is "lower is stable").
    let raw: Vec<bool> = [
        "steer_gravity_stiffness",
        "xB",
        "total_com_x",
        "front_offset",
        "lam_deg",
    ]
    .iter()
    .map(|k| auc(&ok_rows, k) > 0.5)
    .collect();
    assert_eq!(raw, [false, true, true, false, false]);
    let shown: Vec<String> = scores.iter().map(|(_, a)| format!("{a:.3}")).collect();
    assert_eq!(
        shown,
        ["0.646", "0.637", "0.632", "0.564", "0.558"],
        "{scores:?}"
    );
    let all = [
        "steer_gravity_stiffness",
        "front_assembly_offset",
        "total_com_height",
        "front_mass_fraction",
        "front_load_fraction",
        "head_angle_deg",
        "xH",
        "zH",
        "zB",
        "mH",
    ];
    for k in all.iter().skip(1) {
        let a = auc(&ok_rows, k);
        assert!(a.max(1.0 - a) < scores[0].1, "{k} separates better");
    }
    says(
        &text,
        "it scores 0.646, ahead of the rear mass's position xB (0.637",
    );
    says(
        &text,
        "`front_offset` alone scores 0.564 and the tilt 0.558",
    );
    // K0δδ < 0 is necessary, not sufficient; its sign is that of front_offset × tilt.
    assert!(st.iter().all(|r| f(r, "steer_gravity_stiffness") < 0.0));
    let negative = ok_rows
        .iter()
        .filter(|r| f(r, "steer_gravity_stiffness") < 0.0)
        .count();
    assert_eq!(negative, 85_067);
    assert_eq!(
        format!("{:.1}", 100.0 * st.len() as f64 / negative as f64),
        "10.1"
    );
    says(&text, "10.1 % of the 85 067 analysed designs with K0δδ < 0");
    let back: Vec<&Row> = st
        .iter()
        .copied()
        .filter(|r| f(r, "lam_deg") > 0.0)
        .collect();
    let fwd: Vec<&Row> = st
        .iter()
        .copied()
        .filter(|r| f(r, "lam_deg") < 0.0)
        .collect();
    assert_eq!((back.len(), fwd.len()), (3651, 4925));
    let (a, b) = range(&back, "front_offset");
    assert_eq!(format!("{a:.3}–{b:.3}"), "0.020–0.576");
    let (a, b) = range(&fwd, "front_offset");
    assert_eq!(format!("{a:.3} to {b:.3}"), "-0.658 to -0.020");
    says(
        &text,
        "all 3 651 stable designs with a backward-tilted axis have the front mass ahead of it (0.020–0.576 m), and all 4 925",
    );
}

#[test]
fn the_no_trail_no_gyro_findings_of_the_readme() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ntng");
    let rows = run("no-trail-no-gyro.toml", &out);
    crate::gallery::check_study_pictures("no-trail-no-gyro", &out);
    let text = readme();
    assert_eq!(rows.len(), 524_288);
    let st: Vec<&Row> = rows.iter().filter(|r| stable(r)).collect();
    assert_eq!(st.len(), 1185);
    says(&text, "1 185 designs (0.23 %) are self-stable");
    let (a, b) = range(&st, "weave_speed");
    assert_eq!(format!("{a:.2} to {b:.3}"), "3.19 to 9.995");
    assert!(rows.iter().all(|r| r["capsize_speed"].is_empty()));
    let (a, b) = range(&st, "lam_deg");
    assert_eq!(format!("{a:.2}° to {b:.2}°"), "-6.56° to -0.21°");
    let (a, b) = range(&st, "front_offset");
    assert_eq!(format!("{a:.3} to {b:.4}"), "-0.499 to -0.0099");
    let (a, b) = range(&st, "front_assembly_offset");
    assert_eq!(format!("{a:.2} to {b:.3}"), "-0.18 to -0.010");
    let (a, b) = range(&st, "zH");
    assert_eq!(format!("{:.2}–{:.1}", -b, -a), "1.12–1.8");
    assert!(st.iter().all(|r| f(r, "steer_gravity_stiffness") < 0.0));
    let lowest = st
        .iter()
        .min_by(|a, b| f(a, "weave_speed").total_cmp(&f(b, "weave_speed")))
        .unwrap();
    assert_eq!(lowest["design"], "36446");
    assert_eq!(lowest["weave_speed"], "3.1934844055477782");
    says(&text, "design 36446");
    says(&text, "3.1934844055477782 m/s");
    let most = st
        .iter()
        .min_by(|a, b| f(a, "max_stability").total_cmp(&f(b, "max_stability")))
        .unwrap();
    assert_eq!(most["design"], "94549");
    assert_eq!(format!("{:.3}", f(most, "max_stability")), "-0.334");
    assert_eq!(format!("{:.3}", f(most, "weave_speed")), "3.671");
    says(&text, "design 94549");
}

#[test]
fn the_kick_recovery_findings_of_the_readme() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("kick");
    let rows = run("kick-recovery.toml", &out);
    crate::gallery::check_study_pictures("kick-recovery", &out);
    let text = readme();
    assert_eq!(rows.len(), 3600);
    let at =
        |r: &Row| r["stable_from"].parse::<f64>().is_ok_and(|a| a < 4.6) && f(r, "stable_to") > 4.6;
    let stable_at: Vec<&Row> = rows.iter().filter(|r| at(r)).collect();
    let rec: Vec<&Row> = rows.iter().filter(|r| r["lean_decays"] == "1").collect();
    assert_eq!((rec.len(), stable_at.len()), (637, 719));
    says(&text, "637 of the 3 600 designs recover");
    says(
        &text,
        "all among the 719 that are stable at 4.6 m/s; the other 82 stable ones",
    );
    for r in &rec {
        assert!(
            at(r),
            "design {} recovers but is not stable at 4.6 m/s",
            r["design"]
        );
        assert!(f(r, "weave_speed") < 4.6 && f(r, "capsize_speed") > 4.6);
    }
    let fastest = rec
        .iter()
        .min_by(|a, b| f(a, "lean_halving_time").total_cmp(&f(b, "lean_halving_time")))
        .unwrap();
    let said = format!(
        "`lean_halving_time` {:.3} s, is at trail {:.4} m and tilt {:.1}°",
        f(fastest, "lean_halving_time"),
        f(fastest, "c"),
        f(fastest, "lam_deg")
    );
    says(&text, &said);
    let mut h: Vec<f64> = rec.iter().map(|r| f(r, "lean_halving_time")).collect();
    h.sort_by(f64::total_cmp);
    let median = (h[h.len() / 2] + h[(h.len() - 1) / 2]) / 2.0;
    says(&text, &format!("the median of the 637 is {median:.2} s"));
}

#[test]
fn the_two_mass_skate_map_findings_of_the_readme() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tmsmap");
    let rows = run("two-mass-skate-map.toml", &out);
    crate::gallery::check_study_pictures("two-mass-skate-map", &out);
    // The hatched cells are excluded designs, and the legend says so.
    let svg = std::fs::read_to_string(out.join("plots/map-stable_width-xH-zH.svg")).unwrap();
    assert!(svg.contains("excluded, invalid or failed design"));
    // No design has a capsize speed below 10 m/s: no capsize contour, none in the legend.
    assert!(rows.iter().all(|r| r["capsize_speed"].is_empty()));
    assert!(!svg.contains("capsize speed"));
    let text = readme();
    assert_eq!(rows.len(), 6400);
    let ok_rows: Vec<&Row> = rows.iter().filter(|r| r["status"] == "ok").collect();
    let st: Vec<&Row> = ok_rows.iter().copied().filter(|r| stable(r)).collect();
    assert_eq!((st.len(), ok_rows.len()), (1720, 5766));
    says(&text, "1 720 of the 5 766 analysed designs are self-stable");
    let (a, b) = range(&st, "front_offset");
    says(&text, &format!("`front_offset` {a:.3} to {b:.3} m"));
    let (_, fwd) = range(&st, "xH");
    let (lo, _) = range(&st, "zH");
    says(
        &text,
        &format!("at most {:.3} m up and at most {fwd:.3} m forward", -lo),
    );
    let lowest = st
        .iter()
        .min_by(|a, b| f(a, "weave_speed").total_cmp(&f(b, "weave_speed")))
        .unwrap();
    says(
        &text,
        &format!(
            "The lowest weave speed, {:.2} m/s, is at xH = {:.3} m, {:.3} m up",
            f(lowest, "weave_speed"),
            f(lowest, "xH"),
            -f(lowest, "zH")
        ),
    );
}
