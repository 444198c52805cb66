//! Sampled design spaces (`[sample]` with `uniform` / `loguniform` axes): the same designs on any
//! thread count, after a resume and in a larger sample; Latin hypercube strata; Sobol nets; the
//! errors of a bad `[sample]`.

use std::path::Path;

use crate::support::{benchmark_study, read, run_study, whipple};
use whipple::study::{Limits, Study};

fn sample_body(method: &str, count: u64, grid: bool) -> String {
    let mut b = format!(
        "[sample]\nmethod = \"{method}\"\ncount = {count}\nseed = 2011\n\
         [[axis]]\nparam = \"xH\"\nuniform = {{ from = 0.6, to = 1.4 }}\n\
         [[axis]]\nparams = [\"mH\", \"mB\"]\nloguniform = {{ from = [0.5, 50.0], to = [20.0, 120.0] }}\n\
         [analysis]\nmargins = true\n[output]\nformats = [\"arrow\", \"csv\", \"parquet\"]\n\
         [run]\nchunk = 7\n"
    );
    if grid {
        b.push_str("[[axis]]\nparam = \"c\"\nvalues = [0.0, 0.04, 0.08]\n");
    }
    b
}

fn load(path: &Path) -> Study {
    Study::load(path, Limits::default()).unwrap()
}

#[test]
fn sampled_tables_are_identical_on_one_and_two_threads_and_after_a_resume() {
    let dir = tempfile::tempdir().unwrap();
    let s = benchmark_study(dir.path(), "s", &sample_body("sobol", 20, true));
    let (a, b, c) = (
        dir.path().join("a"),
        dir.path().join("b"),
        dir.path().join("c"),
    );
    run_study(&s, &a, &["--quiet", "--threads", "1"]);
    run_study(&s, &b, &["--quiet", "--threads", "2"]);
    // Killed after a few chunks (the fault hook stops at a write step), then resumed.
    let killed = whipple()
        .arg("run")
        .arg(&s)
        .arg("--out")
        .arg(&c)
        .arg("--quiet")
        .env("WHIPPLE_TEST_ABORT_AT_STEP", "6")
        .output()
        .unwrap();
    assert!(
        !killed.status.success(),
        "the fault hook did not stop the run"
    );
    assert!(c.join("partial").exists());
    run_study(&s, &c, &["--quiet"]);
    for t in ["designs.arrow", "designs.csv", "designs.parquet"] {
        assert!(read(&a.join(t)) == read(&b.join(t)), "{t}: threads differ");
        assert!(
            read(&a.join(t)) == read(&c.join(t)),
            "{t}: the resume differs"
        );
    }
}

#[test]
fn a_larger_sample_begins_with_the_smaller_one_for_random_and_sobol() {
    let dir = tempfile::tempdir().unwrap();
    for method in ["random", "sobol"] {
        let small = load(&benchmark_study(
            dir.path(),
            "small",
            &sample_body(method, 40, true),
        ));
        let large = load(&benchmark_study(
            dir.path(),
            "large",
            &sample_body(method, 1000, true),
        ));
        assert_eq!(small.designs(), 120);
        assert_eq!(large.designs(), 3000);
        for i in 0..small.designs() {
            assert_eq!(small.values(i), large.values(i), "{method}: design {i}");
        }
        // The sample is slower than the grid: designs 3k, 3k + 1, 3k + 2 share their point.
        let v = |i| large.values(i);
        assert_eq!(v(6)[..3], v(8)[..3]);
        assert_ne!(v(6)[..3], v(9)[..3]);
        assert_eq!([v(6)[3], v(7)[3], v(8)[3]], [0.0, 0.04, 0.08]);
    }
}

/// The Kolmogorov–Smirnov statistic of `x` against the distribution function `cdf`: the largest
/// distance between the sample's empirical distribution function and `cdf`.
fn ks(x: &[f64], cdf: impl Fn(f64) -> f64) -> f64 {
    let mut u: Vec<f64> = x.iter().map(|&x| cdf(x)).collect();
    u.sort_by(f64::total_cmp);
    let n = u.len() as f64;
    u.iter()
        .enumerate()
        .map(|(i, &u)| ((i + 1) as f64 / n - u).max(u - i as f64 / n))
        .fold(0.0, f64::max)
}

/// Every value lies inside its bounds, the parameters of one axis share its coordinate, and each
/// parameter follows its distribution: xH uniform on [0.6, 1.4], mH and mB loguniform on [0.5, 20]
/// and [50, 120], by the Kolmogorov–Smirnov statistic D of each (the seeds are fixed, so each D is
/// too). For `random` (4000 independent points) D must stay below the critical value at α = 0.01,
/// 1.628/√n (Kolmogorov's limit distribution, accurate at this n). The other methods are far more
/// even, and their bounds are exact: a Latin hypercube has one point in each of its n strata of a
/// dimension, so D ≤ 1/n; n points of a Sobol sequence are popcount(n) consecutive aligned blocks of
/// 2^m points, each with one point in every stratum of width 2^−m of a dimension (an Owen scramble
/// keeps that), so D ≤ popcount(n)/n (6/4000).
#[test]
fn values_are_inside_the_bounds_and_follow_their_distribution() {
    let dir = tempfile::tempdir().unwrap();
    let n = 4000u64;
    let mut failures = Vec::new();
    for (method, bound) in [
        ("random", 1.628 / (n as f64).sqrt()),
        ("latin", 1.0 / n as f64),
        ("sobol", n.count_ones() as f64 / n as f64),
    ] {
        let s = load(&benchmark_study(
            dir.path(),
            "s",
            &sample_body(method, n, false),
        ));
        let names: Vec<&str> = s.params().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["xH", "mH", "mB"]);
        assert_eq!(s.designs(), n);
        let mut columns = [vec![], vec![], vec![]];
        for i in 0..n {
            let v = s.values(i);
            assert!((0.6..1.4).contains(&v[0]), "{method}: {v:?}");
            assert!((0.5..20.0).contains(&v[1]), "{method}: {v:?}");
            // One coordinate for the parameters of one axis: mB/50 = (mH/0.5)^(ln 2.4/ln 40).
            let u = (v[1] / 0.5).ln() / 40f64.ln();
            assert!(
                (v[2] - 50.0 * 2.4f64.powf(u)).abs() < 1e-9,
                "{method}: {v:?}"
            );
            for (c, x) in columns.iter_mut().zip(&v) {
                c.push(*x);
            }
        }
        // The distribution functions; 1e-12 allows for the rounding of the values.
        let d = [
            ks(&columns[0], |x| (x - 0.6) / 0.8),
            ks(&columns[1], |x| (x / 0.5).ln() / 40f64.ln()),
            ks(&columns[2], |x| (x / 50.0).ln() / 2.4f64.ln()),
        ];
        for (name, d) in names.iter().zip(d) {
            if d >= bound + 1e-12 {
                failures.push(format!("{method}: {name}: D = {d}, bound {bound}"));
            }
        }
        // The statistic can fail: mH is not uniform in itself.
        let wrong = ks(&columns[1], |x| (x - 0.5) / 19.5);
        assert!(wrong > 0.3, "{method}: D = {wrong} against a uniform mH");
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn latin_hypercube_marginals_are_stratified() {
    let dir = tempfile::tempdir().unwrap();
    for n in [1u64, 7, 64, 1000] {
        let s = load(&benchmark_study(
            dir.path(),
            "l",
            &sample_body("latin", n, false),
        ));
        let mut seen = [vec![false; n as usize], vec![false; n as usize]];
        for i in 0..n {
            let v = s.values(i);
            let u = [(v[0] - 0.6) / 0.8, (v[1] / 0.5).ln() / 40f64.ln()];
            for (d, &u) in u.iter().enumerate() {
                let k = ((u * n as f64).floor() as usize).min(n as usize - 1);
                assert!(!seen[d][k], "n {n}: dimension {d}, stratum {k} twice");
                seen[d][k] = true;
            }
        }
    }
}

#[test]
fn sobol_prefixes_of_a_power_of_two_are_stratified() {
    // An Owen-scrambled Sobol net: the first 2^m points put one point in each of the 2^m strata
    // of every single dimension.
    let dir = tempfile::tempdir().unwrap();
    let s = load(&benchmark_study(
        dir.path(),
        "s",
        &sample_body("sobol", 1 << 10, false),
    ));
    for m in [4u32, 7, 10] {
        let n = 1usize << m;
        let mut seen = [vec![false; n], vec![false; n]];
        for i in 0..n as u64 {
            let v = s.values(i);
            let u = [(v[0] - 0.6) / 0.8, (v[1] / 0.5).ln() / 40f64.ln()];
            for (d, &u) in u.iter().enumerate() {
                let k = ((u * n as f64).floor() as usize).min(n - 1);
                assert!(!seen[d][k], "2^{m}: dimension {d}, stratum {k} twice");
                seen[d][k] = true;
            }
        }
    }
    // A different seed is a different scramble.
    let other = load(&benchmark_study(
        dir.path(),
        "o",
        &sample_body("sobol", 1 << 10, false).replace("seed = 2011", "seed = 7"),
    ));
    assert_ne!(s.values(1), other.values(1));
}

#[test]
fn a_bad_sample_is_an_error_naming_the_line_and_rule() {
    let dir = tempfile::tempdir().unwrap();
    let axis = "[[axis]]\nparam = \"xH\"\nuniform = { from = 0.6, to = 1.4 }\n";
    let cases: [(&str, &str); 10] = [
        (
            &format!(
                "[sample]\nmethod = \"sobol\"\ncount = 10\n{axis}[[axis]]\nparam = \"c\"\n\
                 linspace = {{ from = 0.0, to = 0.1, count = 3 }}\n[[axis]]\nparam = \"w\"\n\
                 linspace = {{ from = 0.9, to = 1.1, count = 3 }}\n\
                 [[plot]]\nkind = \"map\"\nx = \"c\"\ny = \"w\"\n"
            ),
            "a map is drawn over a grid, and this study samples xH: use kind = \"scatter\"",
        ),
        (
            &format!("[sample]\nmethod = \"sobl\"\ncount = 10\n{axis}"),
            "unknown sampling method (did you mean \"sobol\"?)",
        ),
        (axis, "is sampled: add a [sample] table"),
        (
            "[sample]\nmethod = \"sobol\"\ncount = 10\n[[axis]]\nparam = \"c\"\nvalues = [0.0]\n",
            "a [sample] needs sampled axes",
        ),
        (
            &format!("[sample]\nmethod = \"halton\"\ncount = 10\n{axis}"),
            "unknown sampling method; use one of \"random\", \"sobol\", \"latin\"",
        ),
        (
            &format!("[sample]\nmethod = \"sobol\"\ncount = 0\n{axis}"),
            "must be at least 1",
        ),
        (
            &format!("[sample]\nmethod = \"sobol\"\ncount = 5000000000\n{axis}"),
            "at most 2^32",
        ),
        (
            &format!("[sample]\nmethod = \"random\"\ncount = 10\nseed = -1\n{axis}"),
            "from 0 to 2^63",
        ),
        (
            "[sample]\nmethod = \"random\"\ncount = 10\n[[axis]]\nparam = \"mH\"\n\
             loguniform = { from = 0.0, to = 2.0 }\n",
            "nonzero `from` and `to` of the same sign",
        ),
        (
            "[sample]\nmethod = \"random\"\ncount = 10\n[[axis]]\nparam = \"mH\"\n\
             uniform = { from = 1.0, to = 2.0 }\nvalues = [1.0]\n",
            "not both `values` and `uniform`",
        ),
    ];
    for (body, rule) in cases {
        let path = benchmark_study(dir.path(), "bad", body);
        let out = whipple().arg("check").arg(&path).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{body}\n{err}");
        assert!(err.contains("bad.toml:"), "{err}");
        assert!(err.contains(rule), "wanted {rule:?} in\n{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}
