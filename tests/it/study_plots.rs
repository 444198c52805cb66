//! The study plots' keys (`kind = "line"`, `group`, `levels`, `colormap`): parsed, checked with
//! errors naming file, line, key and rule (exit 2), and drawn.

use crate::support::{benchmark_study, run_study, stderr, whipple};

/// A 5 × 5 × 2 study over trail, tilt and the front frame mass; `plots` appended.
fn study(plots: &str) -> String {
    format!(
        "[[axis]]\nparam = \"c\"\nlinspace = {{ from = 0.0, to = 0.16, count = 5 }}\n\
         [[axis]]\nparam = \"lam_deg\"\nlinspace = {{ from = 0.0, to = 36.0, count = 5 }}\n\
         [[axis]]\nparam = \"mH\"\nvalues = [2.0, 4.0]\n\
         [analysis]\nspeeds = {{ from = 0.0, to = 10.0 }}\nmargins = true\n\
         [output]\nformats = [\"arrow\"]\n{plots}"
    )
}

/// The line of the study text where the `[[plot]]` tables start (1-based) plus `k`.
fn plot_line(k: usize) -> usize {
    study("").lines().count() + 3 + k
}

#[test]
fn new_plot_keys_parse_and_bad_values_name_file_line_key_and_rule() {
    let dir = tempfile::tempdir().unwrap();
    let good = "[[plot]]\nkind = \"line\"\nx = \"c\"\ny = [\"weave_speed\", \"capsize_speed\"]\n\
                at = { lam_deg = 17, mH = 4 }\n\
                [[plot]]\nkind = \"line\"\nx = \"lam_deg\"\ny = \"max_stability\"\ngroup = \"mH\"\nat = { c = 0.08 }\n\
                [[plot]]\nkind = \"map\"\nx = \"c\"\ny = \"lam_deg\"\nat = { mH = 4 }\nlevels = [4, 5, 6]\ncolormap = \"cividis\"\n";
    let s = benchmark_study(dir.path(), "s", &study(good));
    let o = whipple().arg("check").arg(&s).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    // Each bad value: (the plot table's lines after its `[[plot]]` line, the key, the rule).
    let cases: [(&str, &str, &str); 9] = [
        (
            "kind = \"lines\"\nx = \"c\"\ny = \"weave_speed\"\n",
            "plot[0].kind",
            "did you mean `line`?",
        ),
        (
            "kind = \"line\"\nx = \"weave_speed\"\ny = \"capsize_speed\"\n",
            "plot[0].x",
            "not a varied parameter",
        ),
        (
            "kind = \"line\"\nx = \"c\"\ny = [\"weave_speed\", \"mH\"]\n",
            "plot[0].y",
            "`mH` is a varied parameter",
        ),
        (
            "kind = \"line\"\nx = \"c\"\ny = \"weave_speed\"\ngroup = \"c\"\n",
            "plot[0].group",
            "another axis",
        ),
        (
            "kind = \"line\"\nx = \"c\"\ny = \"weave_speed\"\nat = { lam_deg = 40, mH = 4 }\n",
            "plot[0].at.lam_deg",
            "outside the axis of `lam_deg` (its values: 0, 9, 18, 27, 36)",
        ),
        (
            "kind = \"line\"\nx = \"c\"\ny = \"weave_speed\"\nat = { mH = 4 }\n",
            "plot[0].at",
            "the study also varies `lam_deg`",
        ),
        (
            "kind = \"map\"\nx = \"c\"\ny = \"lam_deg\"\nat = { mH = 4 }\nlevels = [5, 4]\n",
            "plot[0].levels",
            "ascending",
        ),
        (
            "kind = \"map\"\nx = \"c\"\ny = \"lam_deg\"\nat = { mH = 4 }\ncolormap = \"jet\"\n",
            "plot[0].colormap",
            "one of: green, viridis, cividis, diverging",
        ),
        (
            "kind = \"surface\"\nx = \"c\"\ny = \"lam_deg\"\nat = { mH = 4 }\ngroup = \"mH\"\n",
            "plot[0].group",
            "`group` is for kind = \"line\"",
        ),
    ];
    for (body, key, rule) in cases {
        let bad = format!("[[plot]]\n{body}");
        let s = benchmark_study(dir.path(), "bad", &study(&bad));
        let o = whipple().arg("check").arg(&s).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{body}");
        let e = stderr(&o);
        // The key's line: the plot table's line of that key; a missing key: the table's own line.
        let first = key.split('.').nth(1).unwrap();
        let k = match rule.contains("also varies") {
            true => 0,
            false => body.lines().position(|l| l.starts_with(first)).unwrap() + 1,
        };
        let at = format!("bad.toml:{}", plot_line(k));
        assert!(e.contains(&at), "{e}\nlacks {at}");
        assert!(e.contains(&format!("`{key}`")), "{e}\nlacks {key}");
        assert!(e.contains(rule), "{e}\nlacks {rule}");
        assert!(!e.contains("panicked"), "{e}");
    }
}

#[test]
fn a_line_plot_draws_one_line_per_column_and_group_value() {
    let dir = tempfile::tempdir().unwrap();
    let plots = "[[plot]]\nkind = \"line\"\nx = \"lam_deg\"\ny = [\"weave_speed\", \"capsize_speed\"]\n\
                 group = \"mH\"\nat = { c = 0.08 }\nname = \"l\"\nformats = [\"svg\"]\n";
    let s = benchmark_study(dir.path(), "s", &study(plots));
    let out = dir.path().join("res");
    run_study(&s, &out, &["--quiet"]);
    let svg = std::fs::read_to_string(out.join("plots/l.svg")).unwrap();
    for want in [
        "s: weave and capsize speeds against steer axis tilt λ",
        "at trail c = 0.08 m",
        "speed (m/s)",
        "weave speed, front frame mass mH = 2 kg",
        "capsize speed, front frame mass mH = 4 kg",
    ] {
        assert!(svg.contains(want), "lacks {want:?}");
    }
}

/// The texts of an SVG file's `<text>` elements.
fn texts_of(svg: &std::path::Path) -> Vec<String> {
    let text = std::fs::read_to_string(svg).unwrap();
    text.split("<text")
        .skip(1)
        .filter_map(|p| p.split_once('>'))
        .map(|(_, rest)| {
            rest.split("</text>")
                .next()
                .unwrap_or("")
                .trim()
                .to_string()
        })
        .collect()
}

/// The two-mass-skate map over xH and zH: zH points down, so its axis reads the height of the front
/// frame centre, 0.02 to 0.6 m, upward (no negative tick, no "zH").
#[test]
fn the_two_mass_skate_map_draws_z_down_as_height() {
    let dir = tempfile::tempdir().unwrap();
    let study = crate::support::root().join("studies/two-mass-skate-map.toml");
    run_study(&study, dir.path(), &["--quiet"]);
    let texts = texts_of(&dir.path().join("plots/map-stable_width-xH-zH.svg"));
    assert!(
        texts
            .iter()
            .any(|t| t == "height of front frame centre (m)"),
        "{texts:?}"
    );
    assert!(!texts.iter().any(|t| t.contains("zH")), "{texts:?}");
    for tick in ["0.1", "0.3", "0.6"] {
        assert!(texts.iter().any(|t| t == tick), "no tick {tick}: {texts:?}");
    }
    assert!(
        !texts.iter().any(|t| t.starts_with(['-', '−'])),
        "{texts:?}"
    );
}

/// `at` values of a z-down parameter are given in its own sign (zH = -0.7 is 0.7 m up), and lines
/// over it run over heights.
#[test]
fn at_values_of_z_down_parameters_keep_their_sign() {
    let dir = tempfile::tempdir().unwrap();
    let body = "[[axis]]\nparam = \"c\"\nlinspace = { from = 0.02, to = 0.1, count = 3 }\n\
                [[axis]]\nparam = \"zH\"\nvalues = [-0.7, -0.5]\n\
                [analysis]\nspeeds = { from = 0.0, to = 10.0 }\n[output]\nformats = [\"arrow\"]\n\
                [[plot]]\nkind = \"line\"\nx = \"c\"\ny = [\"weave_speed\"]\nat = { zH = -0.7 }\nformats = [\"svg\"]\n\
                [[plot]]\nkind = \"line\"\nx = \"zH\"\ny = [\"weave_speed\"]\nat = { c = 0.06 }\nformats = [\"svg\"]\n";
    let study = benchmark_study(dir.path(), "zdown", body);
    let out = dir.path().join("out");
    run_study(&study, &out, &["--quiet"]);
    let plots: Vec<_> = std::fs::read_dir(out.join("plots"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    let by_c = plots
        .iter()
        .find(|p| p.to_string_lossy().contains("-c-zH"))
        .unwrap();
    let texts = texts_of(by_c);
    assert!(
        texts
            .iter()
            .any(|t| t.contains("height of front frame centre = 0.7 m")),
        "{texts:?}"
    );
    let by_zh = plots
        .iter()
        .find(|p| p.to_string_lossy().contains("-zH-c"))
        .unwrap();
    let texts = texts_of(by_zh);
    assert!(
        texts
            .iter()
            .any(|t| t == "height of front frame centre (m)"),
        "{texts:?}"
    );
    assert!(
        !texts.iter().any(|t| t.starts_with(['-', '−'])),
        "{texts:?}"
    );
}
