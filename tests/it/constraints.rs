//! Constraints (`[constraints] where`), derived columns (`[output] derived`) and sensitivity
//! columns (`[analysis] sensitivities`) of a study's designs table.

use crate::support::{benchmark_study, csv_maps, ok, read, run_study, whipple};
use whipple::study::{Limits, Study};

const AXES: &str = "[[axis]]\nparam = \"xH\"\nvalues = [0.8, 0.9, 1.0, 1.2]\n\
    [[axis]]\nparam = \"lam_deg\"\nvalues = [10.0, 18.0, 25.0]\n";

const EXTRAS: &str = "[output]\nderived = [\"front_offset\", \"head_angle_deg\", \"total_com_x\", \
    \"spin_momentum\"]\nformats = [\"arrow\", \"csv\", \"parquet\"]\n\
    [analysis]\nsensitivities = [\"c\", \"lam_deg\", \"mH\"]\n";

#[test]
fn excluded_designs_keep_their_rows_and_are_counted() {
    let dir = tempfile::tempdir().unwrap();
    let constrained = benchmark_study(
        dir.path(),
        "c",
        &format!(
            "{AXES}{EXTRAS}[constraints]\nwhere = [\"front_offset > 0\", \"lam_deg < 0.75 * 30\"]\n"
        ),
    );
    let free = benchmark_study(dir.path(), "f", &format!("{AXES}{EXTRAS}"));
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    run_study(&constrained, &a, &["--quiet"]);
    run_study(&free, &b, &["--quiet"]);
    let (with, without) = (
        csv_maps(&a.join("designs.csv")),
        csv_maps(&b.join("designs.csv")),
    );
    assert_eq!(with.len(), 12);
    let study = Study::load(&constrained, Limits::default()).unwrap();
    let mut excluded = 0;
    for (i, (w, f)) in with.iter().zip(&without).enumerate() {
        // The same design at the same index, the same derived values.
        for k in [
            "design",
            "xH",
            "lam_deg",
            "front_offset",
            "head_angle_deg",
            "total_com_x",
        ] {
            assert_eq!(w[k], f[k], "design {i}: {k}");
        }
        let b = study.design(i as u64).benchmark();
        let offset = whipple::derived::value("front_offset", &b).unwrap();
        assert_eq!(w["front_offset"].parse::<f64>().unwrap(), offset);
        let lam: f64 = w["lam_deg"].parse().unwrap();
        if offset > 0.0 && lam < 22.5 {
            assert_eq!(w["status"], f["status"], "design {i}");
            assert_eq!(w["weave_speed"], f["weave_speed"], "design {i}");
            assert_eq!(
                w["d_capsize_speed_d_mH"], f["d_capsize_speed_d_mH"],
                "design {i}"
            );
        } else {
            excluded += 1;
            assert_eq!(w["status"], "excluded", "design {i}");
            let which = if offset > 0.0 {
                "lam_deg < 0.75 * 30"
            } else {
                "front_offset > 0"
            };
            assert_eq!(
                w["reason"],
                format!("the constraint `{which}` does not hold")
            );
            for k in ["weave_speed", "stable_width", "d_weave_speed_d_c"] {
                assert_eq!(w[k], "", "design {i}: {k}");
            }
        }
    }
    assert!(excluded >= 4, "{excluded}");
    let m: serde_json::Value = serde_json::from_slice(&read(&a.join("manifest.json"))).unwrap();
    assert_eq!(m["status"]["excluded"], excluded);
    assert_eq!(m["status"]["ok"], 12 - excluded);
    // Without constraints the manifest has no `excluded`.
    let m: serde_json::Value = serde_json::from_slice(&read(&b.join("manifest.json"))).unwrap();
    assert!(m["status"].get("excluded").is_none());
    // The columns carry their units.
    let cols = m["design_columns"].as_array().unwrap();
    let unit = |name: &str| {
        cols.iter()
            .find(|c| c["name"] == name)
            .and_then(|c| c["unit"].as_str())
            .unwrap_or("")
            .to_string()
    };
    assert_eq!(unit("front_offset"), "m");
    assert_eq!(unit("spin_momentum"), "kg m");
    assert_eq!(unit("d_weave_speed_d_lam_deg"), "(m/s)/deg");
    assert_eq!(unit("d_stable_width_d_mH"), "(m/s)/kg");
}

#[test]
fn sensitivity_columns_are_those_of_analyze() {
    let dir = tempfile::tempdir().unwrap();
    let s = benchmark_study(dir.path(), "s", &format!("{AXES}{EXTRAS}"));
    let out = dir.path().join("out");
    run_study(&s, &out, &["--quiet"]);
    let table = csv_maps(&out.join("designs.csv"));
    let study = Study::load(&s, Limits::default()).unwrap();
    for i in [4usize, 7, 10] {
        let bike = dir.path().join(format!("{i}.toml"));
        std::fs::write(&bike, study.design(i as u64).to_toml_string()).unwrap();
        let o = ok(whipple()
            .arg("analyze")
            .arg(&bike)
            .args(["--sensitivities", "c,lam_deg,mH", "--format", "json"])
            .output()
            .unwrap());
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let sens = &v["sensitivities"];
        for p in ["c", "lam_deg", "mH"] {
            for q in ["weave_speed", "capsize_speed", "stable_width"] {
                let key = format!("d_{q}_d_{p}");
                let row: f64 = table[i][&key].parse().unwrap();
                let printed = sens[&key].as_f64().unwrap();
                // serde_json reads a float to within an ulp.
                assert!(
                    (row - printed).abs() <= 4e-16 * row.abs(),
                    "design {i} {key}: {row} vs {printed}"
                );
            }
        }
    }
}

#[test]
fn bad_constraints_derived_and_sensitivities_are_errors_naming_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "[constraints]\nwhere = [\"front_ofset > 0\"]\n",
            "unknown name `front_ofset`",
            "did you mean `front_offset`?",
        ),
        (
            "[constraints]\nwhere = [\"front_offset >> 0\"]\n",
            "`front_offset >> 0`: column 15",
            "expected a number",
        ),
        (
            "[constraints]\nwhere = [\"front_offset + 1\"]\n",
            "front_offset + 1",
            "comparison",
        ),
        (
            "[constraints]\nwhere_ = [\"w > 0\"]\n",
            "constraints",
            "where",
        ),
        (
            "[constraints]\nwhere = [\"stable_width > 1\"]\n",
            "`stable_width` is a result",
            "checked before a design is analysed",
        ),
        (
            "[output]\nderived = [\"front_ofset\"]\n",
            "not a derived quantity",
            "did you mean `front_offset`?",
        ),
        ("[analysis]\nsensitivities = [\"lamm\"]\n", "lamm", "lam"),
    ];
    for (body, a, b) in cases {
        let path = benchmark_study(dir.path(), "bad", &format!("{AXES}{body}"));
        let out = whipple().arg("check").arg(&path).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{body}\n{err}");
        assert!(err.contains("bad.toml:"), "{err}");
        assert!(
            err.contains(a) && err.contains(b),
            "wanted {a:?} and {b:?} in\n{err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
}
