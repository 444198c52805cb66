//! The measured bicycles and riders of BicycleParameters 1.5.2 (`tests/data/bicycleparameters/`, see
//! its README): every bicycle loads; its matrices agree with BicycleParameters' canonical matrices, and
//! its eigenvalues, weave and capsize speeds with an evaluation of the benchmark equations written
//! here, independently of the library (Meijaard et al. 2007, Appendix A, transcribed from
//! BicycleParameters' `benchmark_par_to_canonical`; roots by the Durand–Kerner iteration; speeds by a
//! scan and bisection); each rider with its bicycle gives BicycleParameters' `add_rider` parameters;
//! and the warnings and notes, with their text.

use std::path::PathBuf;

use whipple::bike::{Benchmark, Bike, BikeError, Rider, Severity, Warning};
use whipple::linear::Matrices;
use whipple::poly::C64;
use whipple::stability::{CharPoly, critical_speeds};

use crate::support::{list, mat, root, whipple};

/// The bicycles of BicycleParameters' `data/bicycles/`.
const BICYCLES: [&str; 12] = [
    "Balanceassistv1",
    "Benchmark",
    "Browser",
    "Browserins",
    "Crescendo",
    "Fisher",
    "Pista",
    "Rigid",
    "Silver",
    "Tms",
    "Yellow",
    "Yellowrev",
];

fn data(file: &str) -> PathBuf {
    root().join("tests/data/bicycleparameters").join(file)
}

fn bicycle(name: &str) -> Bike {
    Bike::load(data(&format!("{name}Benchmark.txt"))).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn reference() -> toml::Value {
    let text = std::fs::read_to_string(data("reference.toml")).unwrap();
    toml::from_str(&text).unwrap()
}

/// |a - b| <= tol max(1, |b|) for every entry.
#[track_caller]
fn close_mat(a: [[f64; 2]; 2], b: [[f64; 2]; 2], tol: f64, what: &str) -> f64 {
    let mut worst = 0.0_f64;
    for i in 0..2 {
        for j in 0..2 {
            let d = (a[i][j] - b[i][j]).abs() / b[i][j].abs().max(1.0);
            assert!(d <= tol, "{what}[{i}][{j}]: {} vs {}", a[i][j], b[i][j]);
            worst = worst.max(d);
        }
    }
    worst
}

/// The canonical matrices, written out here from the benchmark's Appendix A (as BicycleParameters'
/// `benchmark_par_to_canonical`), independently of `whipple::linear`; `I/r` is 0 for a skate.
fn canonical(b: &Benchmark) -> [[[f64; 2]; 2]; 4] {
    let (sl, cl) = b.lam.sin_cos();
    let mt = b.mR + b.mB + b.mH + b.mF;
    let xt = (b.xB * b.mB + b.xH * b.mH + b.w * b.mF) / mt;
    let zt = (-b.rR * b.mR + b.zB * b.mB + b.zH * b.mH - b.rF * b.mF) / mt;
    let itxx = b.IRxx
        + b.IBxx
        + b.IHxx
        + b.IFxx
        + b.mR * b.rR * b.rR
        + b.mB * b.zB * b.zB
        + b.mH * b.zH * b.zH
        + b.mF * b.rF * b.rF;
    let itxz = b.IBxz + b.IHxz - b.mB * b.xB * b.zB - b.mH * b.xH * b.zH + b.mF * b.w * b.rF;
    let itzz = b.IRxx
        + b.IBzz
        + b.IHzz
        + b.IFxx
        + b.mB * b.xB * b.xB
        + b.mH * b.xH * b.xH
        + b.mF * b.w * b.w;
    let ma = b.mH + b.mF;
    let xa = (b.xH * b.mH + b.w * b.mF) / ma;
    let za = (b.zH * b.mH - b.rF * b.mF) / ma;
    let iaxx = b.IHxx + b.IFxx + b.mH * (b.zH - za).powi(2) + b.mF * (b.rF + za).powi(2);
    let iaxz = b.IHxz - b.mH * (b.xH - xa) * (b.zH - za) + b.mF * (b.w - xa) * (b.rF + za);
    let iazz = b.IHzz + b.IFxx + b.mH * (b.xH - xa).powi(2) + b.mF * (b.w - xa).powi(2);
    let ua = (xa - b.w - b.c) * cl - za * sl;
    let iall = ma * ua * ua + iaxx * sl * sl + 2.0 * iaxz * sl * cl + iazz * cl * cl;
    let ialx = -ma * ua * za + iaxx * sl + iaxz * cl;
    let ialz = ma * ua * xa + iaxz * sl + iazz * cl;
    let mu = b.c / b.w * cl;
    let spin = |i: f64, r: f64| if i == 0.0 { 0.0 } else { i / r };
    let (sr, sf) = (spin(b.IRyy, b.rR), spin(b.IFyy, b.rF));
    let st = sr + sf;
    let sa = ma * ua + mu * mt * xt;
    let m = [
        [itxx, ialx + mu * itxz],
        [ialx + mu * itxz, iall + 2.0 * mu * ialz + mu * mu * itzz],
    ];
    let k0 = [[mt * zt, -sa], [-sa, -sa * sl]];
    let k2 = [
        [0.0, (st - mt * zt) / b.w * cl],
        [0.0, (sa + sf * sl) / b.w * cl],
    ];
    let c1 = [
        [0.0, mu * st + sf * cl + itxz / b.w * cl - mu * mt * zt],
        [
            -(mu * st + sf * cl),
            ialz / b.w * cl + mu * (sa + itzz / b.w * cl),
        ],
    ];
    [m, c1, k0, k2]
}

/// The eigenvalues at speed `v`: the roots of det(M s² + v C1 s + g K0 + v² K2), a quartic whose
/// coefficients are expanded here, by the Durand–Kerner iteration.
fn eigenvalues(mats: &[[[f64; 2]; 2]; 4], g: f64, v: f64) -> Vec<C64> {
    let [m, c1, k0, k2] = mats;
    // Each entry as a quadratic in s: [s^0, s^1, s^2].
    let e = |i: usize, j: usize| [g * k0[i][j] + v * v * k2[i][j], v * c1[i][j], m[i][j]];
    let mul = |a: [f64; 3], b: [f64; 3]| {
        let mut p = [0.0; 5];
        for (x, ax) in a.iter().enumerate() {
            for (y, by) in b.iter().enumerate() {
                p[x + y] += ax * by;
            }
        }
        p
    };
    let (p, q) = (mul(e(0, 0), e(1, 1)), mul(e(0, 1), e(1, 0)));
    let c: Vec<f64> = (0..5).map(|k| p[k] - q[k]).collect();
    let monic: Vec<f64> = c.iter().map(|x| x / c[4]).collect();
    let eval = |z: C64| {
        let mut r = C64::new(1.0, 0.0);
        for k in (0..4).rev() {
            r = r * z + monic[k];
        }
        r
    };
    let mut z: Vec<C64> = (0..4)
        .map(|k| C64::new(0.4, 0.9).powu(k as u32) * 3.0)
        .collect();
    for _ in 0..2000 {
        for i in 0..4 {
            let mut d = C64::new(1.0, 0.0);
            for j in 0..4 {
                if j != i {
                    d *= z[i] - z[j];
                }
            }
            let step = eval(z[i]) / d;
            z[i] -= step;
        }
    }
    z
}

/// The largest real part of the eigenvalues at `v`.
fn growth(mats: &[[[f64; 2]; 2]; 4], g: f64, v: f64) -> f64 {
    eigenvalues(mats, g, v)
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The first stable interval of 0..10 m/s by a scan in steps of 0.01 m/s and bisection of its ends.
fn stable_interval(mats: &[[[f64; 2]; 2]; 4], g: f64) -> Option<(f64, f64)> {
    let stable = |v: f64| growth(mats, g, v) < 0.0;
    let bisect = |mut a: f64, mut b: f64| {
        let sa = stable(a);
        for _ in 0..60 {
            let mid = 0.5 * (a + b);
            if stable(mid) == sa {
                a = mid;
            } else {
                b = mid;
            }
        }
        0.5 * (a + b)
    };
    let vs: Vec<f64> = (0..=1000).map(|k| k as f64 * 0.01).collect();
    let start = vs.iter().position(|&v| stable(v))?;
    let lo = if start == 0 {
        0.0
    } else {
        bisect(vs[start - 1], vs[start])
    };
    let end = vs[start..]
        .iter()
        .position(|&v| !stable(v))
        .map(|k| k + start);
    let hi = end.map_or(10.0, |e| bisect(vs[e - 1], vs[e]));
    Some((lo, hi))
}

/// The largest distance from each of `a` to the closest of `b`, relative to max(1, |b|).
fn match_roots(a: &[C64], b: &[C64]) -> f64 {
    a.iter()
        .map(|x| {
            b.iter()
                .map(|y| (x - y).norm() / y.norm().max(1.0))
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

#[test]
fn every_measured_bicycle_loads_and_agrees_with_bicycleparameters() {
    let r = reference();
    let mut worst_matrix = 0.0_f64;
    let mut worst_eigen = 0.0_f64;
    for name in BICYCLES {
        let bike = bicycle(name);
        assert!(bike.validate().is_ok(), "{name}: {:?}", bike.validate());
        let b = bike.benchmark();
        let m = Matrices::from_benchmark(&b);
        let ours = [m.M0, m.C1, m.K0, m.K2];
        // The independent evaluation here.
        let mats = canonical(&b);
        for (k, what) in ["M", "C1", "K0", "K2"].iter().enumerate() {
            close_mat(ours[k], mats[k], 1e-12, &format!("{name} {what} (here)"));
        }
        // BicycleParameters' canonical matrices (all but Tms, for which it divides 0 by 0).
        let bp = &r["bicycles"][name];
        if bp.get("M").is_some() {
            for (k, what) in ["M", "C1", "K0", "K2"].iter().enumerate() {
                let d = close_mat(ours[k], mat(&bp[*what]), 1e-10, &format!("{name} {what}"));
                worst_matrix = worst_matrix.max(d);
            }
        } else {
            assert_eq!(name, "Tms");
        }
        // Eigenvalues at 0..10 m/s: the library's closed form, the iteration here, and numpy's.
        let cp = CharPoly::new(&m);
        for k in 0..=10 {
            let v = k as f64;
            let lib = cp.eigenvalues(v);
            let here = eigenvalues(&mats, b.g, v);
            let d = match_roots(&lib, &here).max(match_roots(&here, &lib));
            assert!(d < 1e-9, "{name} at {v} m/s: {lib:?} vs {here:?}");
            if let Some(rows) = bp.get("eigenvalues") {
                let row = list(&rows[k]);
                let np: Vec<C64> = row.chunks(2).map(|p| C64::new(p[0], p[1])).collect();
                let d = match_roots(&lib, &np).max(match_roots(&np, &lib));
                assert!(d < 1e-9, "{name} at {v} m/s: {lib:?} vs numpy {np:?}");
                worst_eigen = worst_eigen.max(d);
            }
        }
        // Weave and capsize speeds.
        let s = critical_speeds(&cp, 0.0, 10.0);
        let (lo, hi) = stable_interval(&mats, b.g).expect("a stable interval");
        assert!(
            (s.weave.expect("a weave speed") - lo).abs() < 1e-9,
            "{name} weave {:?} vs {lo}",
            s.weave
        );
        match s.capsize {
            Some(c) => assert!((c - hi).abs() < 1e-9, "{name} capsize {c} vs {hi}"),
            None => assert_eq!(hi, 10.0, "{name}: no capsize speed but unstable at {hi}"),
        }
    }
    assert!(worst_matrix < 1e-12, "{worst_matrix}");
    assert!(worst_eigen < 1e-11, "{worst_eigen}");
}

#[test]
fn riders_combine_as_bicycleparameters_add_rider() {
    let r = reference();
    let riders = r["riders"].as_table().unwrap();
    assert_eq!(riders.len(), 3);
    for (file, expected) in riders {
        let name = expected["bike"].as_str().unwrap();
        let rider = Rider::load(data(&format!("{file}Benchmark.txt"))).unwrap();
        let bike = bicycle(name).with_rider(&rider);
        assert_eq!(bike.name, format!("{name} with rider Jason"));
        let b = bike.benchmark();
        for symbol in ["mB", "xB", "zB", "IBxx", "IBxz", "IByy", "IBzz"] {
            let pair = list(&expected[symbol]);
            let value = b.to_array()[Benchmark::index_of(symbol).unwrap()];
            assert!(
                (value - pair[0]).abs() <= 1e-12 * pair[0].abs().max(1.0),
                "{file} {symbol}: {value} vs {}",
                pair[0]
            );
            let sigma = bike.uncertainty(symbol).unwrap_or(0.0);
            assert!(
                (sigma - pair[1]).abs() <= 1e-9 * pair[1].max(1e-300),
                "{file} sigma {symbol}: {sigma} vs {}",
                pair[1]
            );
        }
        let m = Matrices::from_benchmark(&b);
        for (k, what) in ["M", "C1", "K0", "K2"].iter().enumerate() {
            let ours = [m.M0, m.C1, m.K0, m.K2][k];
            close_mat(
                ours,
                mat(&expected[*what]),
                1e-10,
                &format!("{file} {what}"),
            );
        }
        // The diagram's bodies: the rider and the bare frame, as given.
        let mounted = bike.rider().unwrap();
        assert_eq!(mounted.rider, rider.body);
        assert_eq!(mounted.frame.m, bicycle(name).benchmark().mB);
    }
}

/// whipple's stderr and exit status for `args`.
fn run(args: &[&str]) -> (i32, String, String) {
    let out = whipple().args(args).current_dir(root()).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const DIR: &str = "tests/data/bicycleparameters";

#[test]
fn the_refused_bicycles_now_load_with_warnings() {
    let (code, _, err) = run(&["analyze", &format!("{DIR}/BrowserBenchmark.txt")]);
    assert_eq!(code, 0);
    assert_eq!(
        err,
        format!(
            "warning: {DIR}/BrowserBenchmark.txt:3: parameter `IByy` = 1.3163960125: principal moments \
             of inertia should obey the triangle inequality IByy <= IBxx + IBzz = 1.286415801612 (off by \
             2.33 %); IByy does not enter the linearized equations, which are formed all the same\n"
        )
    );
    for (name, value, bound, off) in [
        ("Yellow", "0.120010862686", "0.12228187643644625", "1.86"),
        ("Yellowrev", "0.119511786484", "0.12301565546813528", "2.85"),
    ] {
        let (code, _, err) = run(&["analyze", &format!("{DIR}/{name}Benchmark.txt")]);
        assert_eq!(code, 0);
        assert_eq!(
            err,
            format!(
                "warning: {DIR}/{name}Benchmark.txt:9: parameter `IHyy` = {value}: principal moments of \
                 inertia should obey the triangle inequality IHyy >= the difference of the in-plane \
                 principal moments, sqrt((IHxx - IHzz)^2 + 4 IHxz^2) = {bound} (off by {off} %); IHyy \
                 does not enter the linearized equations, which are formed all the same\n"
            )
        );
    }
    // Silver's IRzz and IFzz equal the diametral moments: nothing to say.
    let (code, _, err) = run(&["analyze", &format!("{DIR}/SilverBenchmark.txt")]);
    assert_eq!((code, err.as_str()), (0, ""));
    // Rigid's split front frame agrees with H.
    let (code, _, err) = run(&["analyze", &format!("{DIR}/RigidBenchmark.txt")]);
    assert_eq!(code, 0);
    assert_eq!(
        err,
        format!(
            "note: {DIR}/RigidBenchmark.txt: the front frame is also given split into the handlebar G \
             and the fork S; G + S combined by the parallel-axis theorem agree with H within the \
             uncertainties, and the model uses H\n"
        )
    );
}

fn parse_text(text: &str, path: &str) -> Bike {
    Bike::parse(text, path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn redundant_values_that_disagree_are_warnings() {
    let silver = std::fs::read_to_string(data("SilverBenchmark.txt")).unwrap();
    let t = silver.replace("IRzz = 0.078+/-0.0", "IRzz = 0.08+/-0.001");
    let bike = parse_text(&t, "SilverBenchmark.txt");
    let notes = bike.file_notes();
    assert_eq!(notes.len(), 1);
    assert_eq!(notes[0].severity, Severity::Warning);
    assert_eq!(
        notes[0].to_string(),
        "SilverBenchmark.txt:9: `IRzz` = 0.08 +/- 0.001 differs from the diametral moment `IRxx` = \
         0.078 by 0.0020000000000000018, more than their uncertainty 0.001: the model takes the wheel as \
         symmetric about its axle and uses `IRxx`"
    );
    assert_eq!(bike.benchmark().IRxx, 0.078);
    // Within the uncertainty: no warning.
    let t = silver.replace("IRzz = 0.078+/-0.0", "IRzz = 0.0785+/-0.001");
    assert!(parse_text(&t, "x.txt").file_notes().is_empty());

    let rigid = std::fs::read_to_string(data("RigidBenchmark.txt")).unwrap();
    let t = rigid.replace(
        "IHxx = 0.343873849682+/-0.00300081291905",
        "IHxx = 0.36+/-0.003",
    );
    let bike = parse_text(&t, "RigidBenchmark.txt");
    let notes = bike.file_notes();
    assert_eq!(notes.len(), 1);
    assert_eq!(notes[0].severity, Severity::Warning);
    let text = notes[0].to_string();
    assert!(
        text.starts_with(
            "RigidBenchmark.txt:11: the split front frame gives `IHxx` = 0.3438738496"
        ),
        "{text}"
    );
    assert!(
        text.contains(
            "(the handlebar G and the fork S combined by the parallel-axis theorem), but the \
                       file has `IHxx` = 0.36 +/- 0.003: they differ by 0.01612615"
        ) && text.ends_with("the model uses H"),
        "{text}"
    );
    assert_eq!(bike.benchmark().IHxx, 0.36);
    // A split front frame with a value missing is an error naming it.
    let t = rigid.replace("mS = 2.05+/-0.01\n", "");
    let e = Bike::parse(&t, "RigidBenchmark.txt")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "RigidBenchmark.txt: missing parameters of the split front frame (handlebar G and fork S; or \
         leave them all out): `mS`"
    );
}

#[test]
fn out_of_plane_values_near_zero_are_read_as_zero_with_a_note() {
    let rider = Rider::load(data("JasonRigidBenchmark.txt")).unwrap();
    assert_eq!(rider.notes.len(), 1);
    assert_eq!(rider.notes[0].severity, Severity::Note);
    let n = rider.notes[0].to_string();
    assert!(
        n.ends_with(
            "JasonRigidBenchmark.txt:7: `yB` = 2.77335755173e-8 is read as 0: the model is symmetric \
             about the bicycle's plane, and an out-of-plane value within 1e-6 of 0 is taken as rounding"
        ),
        "{n}"
    );
    // In a bicycle file too; farther from 0 it is an error.
    let bench = std::fs::read_to_string(data("BenchmarkBenchmark.txt")).unwrap();
    let bike = parse_text(&format!("{bench}yH = -3e-7\n"), "b.txt");
    assert_eq!(bike.benchmark(), Benchmark::meijaard2007());
    assert_eq!(bike.file_notes().len(), 1);
    let e = Bike::parse(&format!("{bench}yH = 2e-6\n"), "b.txt")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "b.txt:27: cannot read `yH = 2e-6`: `yH` must be 0 (it is 2e-6; values within 1e-6 of 0 are \
         read as 0): the Whipple model here is symmetric about the bicycle's plane"
    );
}

#[test]
fn a_rider_file_where_a_bike_is_expected_suggests_rider() {
    let path = format!("{DIR}/JasonBrowserBenchmark.txt");
    let e = Bike::load(root().join(&path)).unwrap_err();
    assert!(matches!(e, BikeError::RiderOnly { .. }), "{e}");
    let (code, _, err) = run(&["analyze", &path]);
    assert_eq!(code, 2);
    assert_eq!(
        err,
        format!(
            "error: {path}: this file holds only a rider (the body B alone: mB, xB, zB, IBxx, IBxz, IByy, \
             IBzz, as BicycleParameters' <Rider><Bike>Benchmark.txt files do), not a bicycle: give it \
             with `--rider {path}` beside the bicycle's file (in a study, `rider = \"…\"` beside `bike =`)\n"
        )
    );
}

#[test]
fn bad_rider_files_are_errors_that_say_why() {
    let browser = format!("{DIR}/BrowserBenchmark.txt");
    let analyze = |rider: &str| run(&["analyze", &browser, "--rider", rider]);
    let (code, _, err) = analyze("tests/data/bicycleparameters/NoSuchRider.txt");
    assert_eq!(code, 2);
    assert!(
        err.starts_with(
            "error: tests/data/bicycleparameters/NoSuchRider.txt: cannot read the rider file: No \
             such file"
        ),
        "{err}"
    );
    let (code, _, err) = analyze(&format!("{DIR}/FisherBenchmark.txt"));
    assert_eq!(code, 2);
    assert!(
        err.starts_with(&format!(
            "error: {DIR}/FisherBenchmark.txt:5: not a rider file: `IFxx` is not a parameter of the \
             rider's body; this looks like a bicycle file, to be given as the bike"
        )),
        "{err}"
    );
    let (code, _, err) = analyze("bikes/benchmark.toml");
    assert_eq!(code, 2);
    assert!(
        err.starts_with(
            "error: bikes/benchmark.toml: not a rider file: it reads as a TOML bike file; a rider file \
             is a BicycleParameters file"
        ),
        "{err}"
    );
    let e = Rider::parse(
        "mB = -72\nxB = 0.3\nzB = -1.1\nIBxx = 8\nIBxz = -2\nIBzz = 2.4\n",
        "r.txt",
    )
    .unwrap_err()
    .to_string();
    assert_eq!(e, "r.txt:1: parameter `mB` = -72: masses must be >= 0");
    let e = Rider::parse("mB = 72\nxB = 0.3\n", "r.txt")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "r.txt: missing values of the rider's body: `zB`, `IBxx`, `IBxz`, `IBzz`"
    );
}

#[test]
fn a_rider_with_a_broken_triangle_inequality_is_a_warning() {
    let text =
        "mB = 72.0+/-2.0\nxB = 0.29\nzB = -1.1\nIBxx = 7.9\nIBxz = -1.9\nIByy = 12.0\nIBzz = 2.3\n";
    let rider = Rider::parse(text, "TriRider.txt").unwrap();
    assert_eq!(rider.notes.len(), 1);
    assert_eq!(
        rider.notes[0].to_string(),
        "TriRider.txt:6: rider: parameter `IByy` = 12: principal moments of inertia should obey the \
         triangle inequality IByy <= IBxx + IBzz = 10.2 (off by 17.65 %); IByy does not enter the \
         linearized equations, which are formed all the same"
    );
    let bike = bicycle("Browser").with_rider(&rider);
    let warnings = bike.validate().unwrap();
    assert!(
        matches!(warnings[..], [Warning::Triangle { param: "IByy", .. }]),
        "{warnings:?}"
    );
}

#[test]
fn rider_works_on_every_one_bike_command_and_in_studies() {
    let bike = format!("{DIR}/BrowserBenchmark.txt");
    let rider = format!("{DIR}/JasonBrowserBenchmark.txt");
    let dir = std::env::temp_dir().join(format!("whipple-bp-rider-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (code, out, err) = run(&["analyze", &bike, "--rider", &rider, "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    let expected = {
        let r = Rider::load(root().join(&rider)).unwrap();
        let b = Bike::load(root().join(&bike)).unwrap().with_rider(&r);
        critical_speeds(
            &CharPoly::new(&Matrices::from_benchmark(&b.benchmark())),
            0.0,
            10.0,
        )
    };
    assert_eq!(json["weave_speed"].as_f64(), expected.weave);
    assert!(
        err.contains("the rider Jason (72 kg) is added to the rear frame B (9.86 kg)"),
        "{err}"
    );
    let (code, out, _) = run(&["eig", &bike, "--rider", &rider, "--format", "csv"]);
    assert_eq!(code, 0);
    assert!(out.lines().count() > 40);
    let (code, out, _) = run(&["convert", &bike, "--rider", &rider, "--to", "benchmark"]);
    assert_eq!(code, 0);
    assert!(
        out.starts_with("name = \"Browser with rider Jason\"\n"),
        "{out}"
    );
    let back = Bike::from_toml_str(&out, "x.toml").unwrap();
    assert!((back.benchmark().mB - 81.86).abs() < 1e-12);
    for (what, file) in [("bike", "b.svg"), ("eig", "e.svg")] {
        let out_file = dir.join(file);
        let (code, _, err) = run(&[
            "plot",
            what,
            &bike,
            "--rider",
            &rider,
            "--out",
            out_file.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        let svg = std::fs::read_to_string(&out_file).unwrap();
        assert!(svg.contains("Browser with rider Jason"));
        if what == "bike" {
            assert!(svg.contains("rider, 72 kg") && svg.contains("B: rear frame, 9.86 kg"));
        }
    }
    // A JBini bike: converted to the benchmark parameters, with a warning about its own rider body.
    let jbini = dir.join("JBiniSchwinn.m");
    let (code, _, _) = run(&[
        "convert",
        "bikes/schwinn-crown.toml",
        "--to",
        "jbini",
        "--out",
        jbini.to_str().unwrap(),
    ]);
    assert_eq!(code, 0);
    let (code, _, err) = run(&["analyze", jbini.to_str().unwrap(), "--rider", &rider]);
    assert_eq!(code, 0);
    assert!(
        err.contains("the bike already has a rider body (`rider.mass` = 80 kg)")
            && err.contains("the JBike6 bike is converted to the benchmark parameters"),
        "{err}"
    );
    // A study's `rider =`, relative to the study file.
    let study = dir.join("rider.toml");
    std::fs::copy(
        data("BrowserBenchmark.txt"),
        dir.join("BrowserBenchmark.txt"),
    )
    .unwrap();
    std::fs::copy(
        data("JasonBrowserBenchmark.txt"),
        dir.join("JasonBrowserBenchmark.txt"),
    )
    .unwrap();
    std::fs::write(
        &study,
        "name = \"rider\"\nbike = \"BrowserBenchmark.txt\"\nrider = \"JasonBrowserBenchmark.txt\"\n\
         [[axis]]\nparam = \"c\"\nvalues = [0.0685808540382]\n",
    )
    .unwrap();
    let results = dir.join("results");
    let (code, out, err) = run(&["check", study.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("(benchmark, \"Browser with rider Jason\")") && out.contains("  rider "));
    let (code, _, err) = run(&[
        "run",
        study.to_str().unwrap(),
        "--out",
        results.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(results.join("designs.csv")).unwrap();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(row[4].parse::<f64>().ok(), expected.weave);
    let manifest = std::fs::read_to_string(results.join("manifest.json")).unwrap();
    assert!(manifest.contains("\"rider\": {"));
    std::fs::write(
        &study,
        "name = \"rider\"\nbike = \"BrowserBenchmark.txt\"\nrider = \"BrowserBenchmark.txt\"\n",
    )
    .unwrap();
    let (code, _, err) = run(&["check", study.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("rider.toml:3: rider `") && err.contains("not a rider file"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
