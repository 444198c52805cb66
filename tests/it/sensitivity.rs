//! The exact sensitivities of the critical speeds (`stability::sensitivities`) against central
//! differences of the exact critical speeds, and `analyze --sensitivities`.

use crate::support::{ok, root, whipple};
use whipple::benchmark::Benchmark;
use whipple::bike::{Bike, validate_benchmark};
use whipple::linear::Matrices;
use whipple::stability::{CharPoly, SensParam, critical_speeds, sensitivities, stable_summary};

/// The weave speed, capsize speed and stable width of a design.
fn speeds(b: &Benchmark, lo: f64, hi: f64) -> (Option<f64>, Option<f64>, f64) {
    let cp = CharPoly::new(&Matrices::from_benchmark(b));
    let c = critical_speeds(&cp, lo, hi);
    (c.weave, c.capsize, stable_summary(&cp, lo, hi).width)
}

/// Checks one exact derivative against a central difference with step `h` of values of size about
/// `scale`: within 1e-6 relative, or the rounding of the difference.
#[track_caller]
fn close(what: &str, exact: f64, plus: f64, minus: f64, h: f64, scale: f64) {
    let fd = (plus - minus) / (2.0 * h);
    let tol = 1e-6 * exact.abs() + 200.0 * f64::EPSILON * scale / h;
    assert!(
        (exact - fd).abs() <= tol,
        "{what}: exact {exact}, central difference {fd} (tolerance {tol})"
    );
}

/// Every parameter's exact derivatives of the design `b` against central differences; returns how
/// many derivatives were compared.
fn check_design(name: &str, b: &Benchmark, lo: f64, hi: f64) -> usize {
    let s = sensitivities(b, lo, hi);
    let (w0, c0, _) = speeds(b, lo, hi);
    assert_eq!((s.critical.weave, s.critical.capsize), (w0, c0), "{name}");
    let mut compared = 0;
    for p in SensParam::ALL {
        let x = b.to_array()[p.index];
        let h = 1e-6 * if x == 0.0 { 1e-2 } else { x.abs() };
        let at = |dx: f64| {
            let mut q = *b;
            *q.get_mut(p.index).unwrap() = x + dx;
            speeds(&q, lo, hi)
        };
        let ((wp, cp, sp), (wm, cm, sm)) = (at(h), at(-h));
        let d = s.get(p);
        let what = |k: &str| format!("{name}: d({k})/d{}", p.symbol());
        if let (Some(e), Some(a), Some(m), Some(v)) = (d.weave, wp, wm, w0) {
            close(&what("weave"), e, a, m, h, v);
            compared += 1;
        }
        if let (Some(e), Some(a), Some(m), Some(v)) = (d.capsize, cp, cm, c0) {
            close(&what("capsize"), e, a, m, h, v);
            compared += 1;
        }
        close(&what("stable width"), d.stable_width, sp, sm, h, hi.abs());
        compared += 1;
    }
    compared
}

fn shipped(file: &str) -> Benchmark {
    Bike::load(root().join("bikes").join(file))
        .unwrap()
        .benchmark()
}

#[test]
fn the_benchmark_bike_and_the_schwinn_crown_match_central_differences() {
    for file in ["benchmark.toml", "schwinn-crown-benchmark.toml"] {
        let b = shipped(file);
        let s = sensitivities(&b, 0.0, 10.0);
        assert!(
            s.critical.weave.is_some() && s.critical.capsize.is_some(),
            "{file}"
        );
        // 26 parameters, weave, capsize and width each.
        assert_eq!(check_design(file, &b, 0.0, 10.0), 3 * Benchmark::COUNT);
    }
    // The paper's bike: the trail raises both speeds (Meijaard et al. 2007, Fig. 5 direction).
    let s = sensitivities(&Benchmark::meijaard2007(), 0.0, 10.0);
    let c = s.get(SensParam::by_name("c").unwrap());
    assert!(c.weave.unwrap() > 0.0 && c.capsize.unwrap() > 0.0);
}

#[test]
fn random_valid_perturbations_match_central_differences() {
    let base = Benchmark::meijaard2007().to_array();
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut uniform = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut designs = 0;
    for _ in 0..200 {
        let a: [f64; Benchmark::COUNT] = std::array::from_fn(|k| base[k] * (1.0 + 0.2 * uniform()));
        let b = Benchmark::from_array(a);
        if validate_benchmark(&b).is_err() {
            continue;
        }
        let (w, c, _) = speeds(&b, 0.0, 20.0);
        if w.is_none() || c.is_none() {
            continue;
        }
        check_design("random design", &b, 0.0, 20.0);
        designs += 1;
    }
    assert!(
        designs >= 50,
        "only {designs} valid designs with both speeds"
    );
}

#[test]
fn a_clipped_end_does_not_move_and_a_missing_speed_has_no_derivative() {
    let b = Benchmark::meijaard2007();
    // Inside the stable interval (4.29…6.02 m/s): both ends of [5, 5.5] are the range's.
    let s = sensitivities(&b, 5.0, 5.5);
    assert_eq!((s.critical.weave, s.critical.capsize), (None, None));
    for p in SensParam::ALL {
        let d = s.get(p);
        assert_eq!((d.weave, d.capsize, d.stable_width), (None, None, 0.0));
    }
    // A capsize root exactly at the range's upper limit: the end is not differentiable.
    let capsize = sensitivities(&b, 0.0, 10.0).critical.capsize.unwrap();
    let s = sensitivities(&b, 0.0, capsize);
    assert_eq!(s.critical.capsize, Some(capsize));
    let d = s.get(SensParam::by_name("c").unwrap());
    assert!(d.capsize.unwrap().is_nan() && d.stable_width.is_nan());
    assert!(d.weave.unwrap().is_finite());
    // No stable interval at all below the weave speed.
    let d = sensitivities(&b, 0.0, 1.0).get(SensParam::by_name("mH").unwrap());
    assert_eq!((d.weave, d.capsize, d.stable_width), (None, None, 0.0));
}

fn analyze(args: &[&str]) -> std::process::Output {
    let bike = root().join("bikes/benchmark.toml");
    whipple()
        .arg("analyze")
        .arg(&bike)
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn analyze_prints_the_table_and_the_json_keys() {
    let out = ok(analyze(&["--sensitivities", "c,lam_deg,mH"]));
    let text = String::from_utf8(out.stdout).unwrap();
    let b = Benchmark::meijaard2007();
    let s = sensitivities(&b, 0.0, 10.0);
    let c = s.get(SensParam::by_name("c").unwrap());
    let row = text
        .lines()
        .find(|l| l.trim_start().starts_with("c "))
        .unwrap();
    let cells: Vec<&str> = row.split_whitespace().collect();
    assert_eq!(cells[1], "(m/s)/m");
    assert_eq!(cells[2].parse::<f64>().unwrap(), c.weave.unwrap());
    assert_eq!(cells[3].parse::<f64>().unwrap(), c.capsize.unwrap());
    assert_eq!(cells[4].parse::<f64>().unwrap(), c.stable_width);
    assert!(text.contains("(m/s)/deg"), "{text}");
    // Without the flag, the text is the same as before the table.
    let plain = String::from_utf8(ok(analyze(&[])).stdout).unwrap();
    assert!(text.starts_with(&plain) && !plain.contains("sensitivities"));

    let out = ok(analyze(&[
        "--sensitivities",
        "c,lam_deg",
        "--format",
        "json",
    ]));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let d = j["sensitivities"].as_object().unwrap();
    let keys: Vec<&str> = d.keys().map(String::as_str).collect();
    for k in [
        "d_weave_speed_d_c",
        "d_capsize_speed_d_c",
        "d_stable_width_d_c",
        "d_weave_speed_d_lam_deg",
        "d_capsize_speed_d_lam_deg",
        "d_stable_width_d_lam_deg",
    ] {
        assert!(keys.contains(&k), "{k} missing from {keys:?}");
    }
    assert_eq!(keys.len(), 6);
    // (serde_json reads floats to within an ulp.)
    let json_c = d["d_weave_speed_d_c"].as_f64().unwrap();
    assert!((json_c - c.weave.unwrap()).abs() <= 4e-16 * json_c.abs());
    assert_eq!(j["sensitivity_units"]["lam_deg"], "(m/s)/deg");
    let plain: serde_json::Value =
        serde_json::from_slice(&ok(analyze(&["--format", "json"])).stdout).unwrap();
    assert!(plain.get("sensitivities").is_none());

    // Without a list: every benchmark parameter.
    let out = ok(analyze(&["--format", "json", "--sensitivities"]));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        j["sensitivities"].as_object().unwrap().len(),
        3 * Benchmark::COUNT
    );
}

#[test]
fn a_bad_parameter_name_is_an_error_with_the_closest_name() {
    let out = analyze(&["--sensitivities", "c,lamm"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("`lamm`") && err.contains("`lam`"), "{err}");
    assert!(out.stdout.is_empty());
    // A JBike6 path of a JBike6 bike: the rule.
    let out = whipple()
        .arg("analyze")
        .arg(root().join("bikes/schwinn-crown.toml"))
        .args(["--sensitivities", "fork.u"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("`fork.u`") && err.contains("benchmark parameters"),
        "{err}"
    );
}
