//! Bikes from the other tools: JBike6's `JBini*.m` and BicycleParameters' `*Benchmark.txt`, in and out;
//! uncertainties and the spread of the critical speeds; the eigenvalue exports.

use std::path::{Path, PathBuf};
use std::process::Command;

use whipple::bike::{Benchmark, Bike, BikeError, FileFormat, Jbike6, OutputFormat, Precision};
use whipple::linear::Matrices;
use whipple::stability::{CharPoly, CriticalSpeeds, critical_speeds};

use crate::schur::{max_re, schur};
use crate::support::{num, reference, root};

/// The speed range of the critical speeds in these tests (m/s), as `whipple analyze` by default.
const RANGE: (f64, f64) = (0.0, 10.0);

fn speeds(bike: &Bike) -> CriticalSpeeds {
    let m = Matrices::from_benchmark(&bike.benchmark());
    critical_speeds(&CharPoly::new(&m), RANGE.0, RANGE.1)
}

/// A fresh scratch folder for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("whipple-import-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn shipped() -> Vec<(PathBuf, Bike)> {
    let mut out: Vec<(PathBuf, Bike)> = std::fs::read_dir(root().join("bikes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().and_then(|e| e.to_str()) == Some("toml"))
        .map(|p| {
            let b = Bike::load(&p).unwrap();
            (p, b)
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    assert!(out.len() >= 4, "the shipped bikes");
    out
}

const FORMATS: [OutputFormat; 4] = [
    OutputFormat::Benchmark,
    OutputFormat::Jbike6,
    OutputFormat::Jbini,
    OutputFormat::BicycleParameters,
];

/// The output format of a bike's own description.
fn own_format(bike: &Bike) -> OutputFormat {
    match bike.format() {
        "benchmark" => OutputFormat::Benchmark,
        _ => OutputFormat::Jbike6,
    }
}

/// Parse a written file under a name without extension, so that only its content tells its kind.
fn reparse(text: &str) -> Bike {
    Bike::parse(text, "written-file").unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// The largest relative difference of two parameter sets (0 for equal zeros).
///
/// The steer axis tilt is measured against the larger of λ and the head angle π/2 − λ: a JBike6
/// description stores the head angle, whose ulp (2.2e-16 near π/2) bounds how well it can give back a
/// small λ (the two-mass skate's 5° comes back to 1.1e-15 of itself, 7.5e-17 of its head angle).
fn worst_relative(a: &Benchmark, b: &Benchmark) -> (f64, &'static str) {
    let mut worst = (0.0, "");
    for (i, (x, y)) in a.to_array().iter().zip(b.to_array()).enumerate() {
        let mut scale = x.abs().max(y.abs());
        if Benchmark::NAMES[i] == "lam" {
            scale = scale.max((std::f64::consts::FRAC_PI_2 - x).abs());
        }
        let r = if scale == 0.0 {
            0.0
        } else {
            (x - y).abs() / scale
        };
        if r > worst.0 {
            worst = (r, Benchmark::NAMES[i]);
        }
    }
    worst
}

#[track_caller]
fn assert_same_speeds(a: &Bike, b: &Bike, tol: f64, what: &str) {
    let (sa, sb) = (speeds(a), speeds(b));
    for (x, y, name) in [
        (sa.weave, sb.weave, "weave"),
        (sa.capsize, sb.capsize, "capsize"),
    ] {
        match (x, y) {
            (Some(x), Some(y)) => assert!((x - y).abs() <= tol, "{what}: {name} {x} vs {y}"),
            (None, None) => {}
            _ => panic!("{what}: {name} {x:?} vs {y:?}"),
        }
    }
}

// ---------------------------------------------------------------------------------------------------
// Round trips

#[test]
fn every_shipped_bike_round_trips_through_every_format() {
    for (path, bike) in shipped() {
        let own = own_format(&bike);
        for to in FORMATS {
            let there = reparse(&bike.export(to, Precision::Full).text);
            let back = reparse(&there.export(own, Precision::Full).text);
            assert_eq!(back.format(), bike.format());
            let what = format!("{} -> {to:?} -> back", path.display());
            let (r, name) = worst_relative(&bike.benchmark(), &back.benchmark());
            assert!(r <= 1e-15, "{what}: `{name}` differs by {r:e} relative");
            // The file of the other format holds the same benchmark parameters too.
            let (r, name) = worst_relative(&bike.benchmark(), &there.benchmark());
            assert!(
                r <= 1e-15,
                "{what}: `{name}` differs by {r:e} relative in {to:?}"
            );
            assert_same_speeds(&bike, &back, 1e-12, &what);
            assert_same_speeds(&bike, &there, 1e-12, &what);
        }
    }
}

#[test]
fn formats_of_the_same_description_round_trip_bit_identically() {
    for (path, bike) in shipped() {
        let same: &[OutputFormat] = if bike.format() == "benchmark" {
            &[OutputFormat::Benchmark, OutputFormat::BicycleParameters]
        } else {
            &[OutputFormat::Jbike6, OutputFormat::Jbini]
        };
        for &to in same {
            let back = reparse(&bike.export(to, Precision::Full).text);
            for (x, y) in bike
                .benchmark()
                .to_array()
                .iter()
                .zip(back.benchmark().to_array())
            {
                assert_eq!(x.to_bits(), y.to_bits(), "{} via {to:?}", path.display());
            }
            assert_eq!(back.description, bike.description, "{}", path.display());
        }
    }
}

#[test]
fn a_chain_through_all_four_formats_keeps_the_parameters() {
    let bike = Bike::meijaard2007();
    let mut b = bike.clone();
    for to in [
        OutputFormat::Jbini,
        OutputFormat::BicycleParameters,
        OutputFormat::Jbike6,
        OutputFormat::Jbini,
        OutputFormat::Benchmark,
    ] {
        b = reparse(&b.export(to, Precision::Full).text);
    }
    let (r, name) = worst_relative(&bike.benchmark(), &b.benchmark());
    assert!(r <= 1e-15, "`{name}` differs by {r:e}");
    assert_eq!(b.name, bike.name);
}

#[test]
fn benchmark_to_jbike6_makes_one_rear_and_one_front_body_in_uv() {
    let b = Benchmark::meijaard2007();
    let j = Jbike6::from_benchmark(&b);
    assert_eq!(j.rider.mass, b.mB);
    assert_eq!((j.rider.x, j.rider.y), (b.xB, -b.zB));
    assert_eq!(j.rider.Izz, b.IByy);
    // B's in-plane tensor [[9.2, -2.4], [-2.4, 2.8]] (JBike6 xy, Ixy = -IBxz) has the principal moments
    // 10 and 2; axis 1 (I11 = 10) is 18.43 degrees clockwise from x.
    assert!((j.rider.I11 - 10.0).abs() < 1e-14 && (j.rider.I22 - 2.0).abs() < 1e-14);
    assert!((j.rider.alpha - (-(1.0_f64 / 3.0).atan())).abs() < 1e-15);
    assert_eq!(j.frame.mass + j.rack.mass + j.basket.mass, 0.0);
    assert_eq!(j.fork.mass, b.mH);
    match j.fork.position {
        whipple::bike::FrontPosition::SteerAxis { .. } => {}
        other => panic!("the fork is in u, v: {other:?}"),
    }
    let (x, y) = j.front_xy(&j.fork);
    assert!((x - b.xH).abs() < 1e-15 && (y + b.zH).abs() < 1e-15);
    assert!((j.head_angle - 0.4 * std::f64::consts::PI).abs() < 1e-15);
    assert_eq!(j.rear_wheel.diameter, 2.0 * b.rR);
}

// ---------------------------------------------------------------------------------------------------
// JBini files

/// The Schwinn Crown as the JBike6 thesis lists it under "Parameters" (its appendix on the two
/// implementations), variable for variable.
const SEED_LISTING: &str = "\
wheelbase = 1.01600000;
head_angle = 1.23879599;
trail = 0.09096800;

% rear wheel
Drearwheel = 0.68580000;
mrearwheel = 1.81818200;
Irearwheel = [0.08551300 0.08551300 0.17102600];
alphaIrearwheel = 0.00000000;

% front wheel
Dfrontwheel = 0.68580000;
mfrontwheel = 1.81818200;
Ifrontwheel = [0.08551300 0.08551300 0.17102600];
alphaIfrontwheel = 0.00000000;

% rider
mrider = 80.00000000;
xcmrider = 0.30000000;
ycmrider = 1.20000000;
Iriders = [10.53112900 2.46887100 12.00000000];
alphaIriders = -0.25957299;

% frame
mframe = 2.50000000;
xcmframe = 0.30000000;
ycmframe = 0.50000000;
Iframes = [0.05857900 0.34142100 0.40000000];
alphaIframes = 0.39269899;

% front fork
mfork = 1.50000000;
ucmfork = 0.00000000;
vcmfork = 0.68580000;
Iforks = [0.05879000 0.00058800 0.05879000];
alphaIforks = 0.33200000;

% front basket
mbasket = 1.50000000;
ucmbasket = 0.15000000;
vcmbasket = 0.80000000;
Ibaskets = [0.01000000 0.01000000 0.01000000];
alphaIbaskets = 0.00000000;

% rear rack
mrack = 2.00000000;
xcmrack = -0.10000000;
ycmrack = 0.80000000;
Itracks = [0.02000000 0.02000000 0.02000000];
alphaTrack = 0.00000000;
";

/// The weave and capsize speeds of the eight-decimal Schwinn Crown at g = 9.80665 (m/s), pinned.
const SCHWINN_8_DECIMALS: (f64, f64) = (5.276951580288051, 7.980738590567184);

fn schwinn() -> Bike {
    Bike::load(root().join("bikes/schwinn-crown.toml")).unwrap()
}

#[test]
fn the_jbike6_mode_writes_the_seed_listing() {
    let text = schwinn().to_jbini_string(Precision::Jbike6);
    let start = text.find("wheelbase =").unwrap();
    let end = text.find("alphaTrack").unwrap();
    let end = end + text[end..].find('\n').unwrap() + 1;
    assert_eq!(&text[start..end], SEED_LISTING);
    assert!(text.contains("name = 'Schwinn Crown';\n"));
    assert!(text.contains("\n% g = 9.80665000;\n"));
    assert!(text.contains("\n% vweave = 5.27695158;\n% vcapsize = 7.98073859;\n"));
}

#[test]
fn the_eight_decimal_schwinn_crown_gives_jbike6_speeds_to_1e_9() {
    let dir = scratch("schwinn8");
    let path = dir.join("JBiniSchwinn_Crown.m");
    std::fs::write(&path, schwinn().to_jbini_string(Precision::Jbike6)).unwrap();
    let bike = Bike::load(&path).unwrap();
    assert_eq!(bike.name, "Schwinn Crown");
    assert_eq!(bike.format(), "jbike6");
    assert!(bike.validate().is_ok());
    let s = speeds(&bike);
    let full = speeds(&schwinn());
    let (w, c) = (s.weave.unwrap(), s.capsize.unwrap());
    // Within 1e-9 of the full-precision description: the file's own rounding (5e-9 on each value).
    assert!(
        (w - full.weave.unwrap()).abs() < 1e-9,
        "{w} vs {:?}",
        full.weave
    );
    assert!(
        (c - full.capsize.unwrap()).abs() < 1e-9,
        "{c} vs {:?}",
        full.capsize
    );
    assert!((w - SCHWINN_8_DECIMALS.0).abs() < 1e-13, "{w:?}");
    assert!((c - SCHWINN_8_DECIMALS.1).abs() < 1e-13, "{c:?}");
    // And the thesis's listing itself, with neither name nor g, is the same bike (g: JBike6's default).
    let seed = Bike::from_jbini_str(SEED_LISTING, "JBiniSchwinn_Crown.m").unwrap();
    assert_eq!(seed.description, bike.description);
    assert_eq!(seed.name, "Schwinn Crown");
    assert_eq!(seed.benchmark().g, 9.80665);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn hand_written_matlab_is_understood() {
    let text = SEED_LISTING
        .replace(
            "head_angle = 1.23879599;",
            "head_angle = 72*pi/180; % degrees to radians",
        )
        .replace(
            "Iriders = [10.53112900 2.46887100 12.00000000];",
            "Iriders = [10.531129, 2.468871, ...\n           12.0];",
        )
        .replace("Itracks", "Iracks")
        .replace("alphaTrack", "alphaIracks")
        .replace("mframe = 2.50000000;", "mframe = 2.5, xcmframe2 = 1;")
        .replace(
            "trail = 0.09096800;",
            "trail = 9.0968d-2;\ncolour = [1 0 0]; version = 'x';\ng = 9.81;",
        );
    let bike = Bike::from_jbini_str(&text, "JBiniHand.m").unwrap();
    let Some(j) = (match &bike.description {
        whipple::bike::Description::Jbike6(j) => Some(*j),
        _ => None,
    }) else {
        panic!("a jbike6 bike")
    };
    assert_eq!(j.head_angle, 72.0 * std::f64::consts::PI / 180.0);
    assert_eq!(j.rider.Izz, 12.0);
    assert_eq!(j.rack.I11, 0.02);
    assert_eq!(j.trail, 0.090968);
    assert_eq!(j.g, 9.81);
    assert_eq!(bike.name, "Hand");
}

#[test]
fn jbini_uncertainties_and_names_round_trip() {
    let mut bike = schwinn();
    bike.set_uncertainty("rider.mass", 2.0).unwrap();
    bike.set_uncertainty("rider.I22", 0.1).unwrap();
    bike.set_uncertainty("head_angle_deg", 0.5).unwrap();
    bike.set_uncertainty("rear_wheel.Ixx", 0.001).unwrap();
    let text = bike.to_jbini_string(Precision::Full);
    assert!(text.contains("% uncertainty: mrider = 2.0;"), "{text}");
    assert!(text.contains("% uncertainty: Iriders(2) = 0.1;"), "{text}");
    assert!(
        text.contains("% uncertainty: Irearwheel(1) = 0.001;"),
        "{text}"
    );
    let back = reparse(&text);
    assert_eq!(back.uncertainties(), bike.uncertainties());
    assert_eq!(back.description, bike.description);
    assert_eq!(back.about, bike.about);
}

// ---------------------------------------------------------------------------------------------------
// BicycleParameters files and uncertainties

/// The benchmark bike with uncertainties on a few values, as whipple writes it.
fn uncertain_benchmark() -> Bike {
    let mut bike = Bike::meijaard2007();
    for (name, sigma) in [
        ("w", 0.005),
        ("c", 0.002),
        ("lam_deg", 0.2),
        ("mB", 1.0),
        ("zB", 0.01),
        ("IBxx", 0.1),
        ("IFyy", 0.005),
    ] {
        bike.set_uncertainty(name, sigma).unwrap();
    }
    bike
}

#[test]
fn a_bicycleparameters_file_of_the_benchmark_gives_the_benchmark_speeds() {
    let dir = scratch("bp");
    let path = dir.join("BenchmarkBenchmark.txt");
    let written = uncertain_benchmark().export(OutputFormat::BicycleParameters, Precision::Full);
    assert!(written.dropped.is_empty());
    assert!(
        written.text.contains("\nc = 0.08+/-0.002\n"),
        "{}",
        written.text
    );
    assert!(
        written.text.contains("\nIBxz = 2.4+/-0.0\n"),
        "{}",
        written.text
    );
    std::fs::write(&path, &written.text).unwrap();
    let bike = Bike::load(&path).unwrap();
    assert_eq!(bike.name, "Benchmark bicycle (Meijaard et al. 2007)");
    assert_eq!(bike.benchmark(), Benchmark::meijaard2007());
    assert_eq!(bike.uncertainties(), uncertain_benchmark().uncertainties());
    let hp = &reference("benchmark.toml")["computed_hp"]["characteristic_speeds"];
    let s = speeds(&bike);
    assert!((s.weave.unwrap() - num(&hp["v_w"])).abs() < 1e-12);
    assert!((s.capsize.unwrap() - num(&hp["v_c"])).abs() < 1e-12);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn the_real_bicycleparameters_layouts_load() {
    // BenchmarkBenchmark.txt's layout (lam to 21 digits), a file without uncertainties (TmsBenchmark.txt)
    // and one sorted as BicycleParameters writes (uppercase first), with averaged values and comments.
    let full = "w = 1.02+/-0.0\nc = 0.08+/-0.0\nlam = 0.314159265358979323846+/-0.0\ng = 9.81+/-0.0\n\
        rR = 0.3+/-0.0\nmR = 2.0+/-0.0\nIRxx = 0.0603+/-0.0\nIRyy = 0.12+/-0.0\nxB = 0.3+/-0.0\n\
        zB = -0.9+/-0.0\nmB = 85.0+/-0.0\nIBxx = 9.2+/-0.0\nIByy = 11.0+/-0.0\nIBzz = 2.8+/-0.0\n\
        IBxz = 2.4+/-0.0\nxH = 0.9+/-0.0\nzH = -0.7+/-0.0\nmH = 4.0+/-0.0\nIHxx = 0.05892+/-0.0\n\
        IHyy = 0.06+/-0.0\nIHzz = 0.00708+/-0.0\nIHxz = -0.00756+/-0.0\nrF = 0.35+/-0.0\nmF = 3.0+/-0.0\n\
        IFxx = 0.1405+/-0.0\nIFyy = 0.28+/-0.0\n";
    let bike = Bike::parse(full, "BenchmarkBenchmark.txt").unwrap();
    assert_eq!(bike.benchmark(), Benchmark::meijaard2007());
    assert_eq!(bike.name, "Benchmark");
    assert!(!bike.has_uncertainties());
    let plain = full.replace("+/-0.0", "");
    assert_eq!(
        Bike::parse(&plain, "x").unwrap().benchmark(),
        Benchmark::meijaard2007()
    );
    let mut lines: Vec<&str> = full.lines().collect();
    lines.sort();
    let mut sorted = lines
        .join("\n")
        .replace("mB = 85.0+/-0.0", "mB = 84.0+/-0.3, 86.0+/-0.4");
    sorted = format!("# measured\n{sorted}  # end\nyB = 0.0+/-0.0\n");
    let bike = Bike::parse(&sorted, "CrescendoBenchmark.txt").unwrap();
    assert_eq!(bike.name, "Crescendo");
    assert_eq!(bike.benchmark(), Benchmark::meijaard2007());
    assert!((bike.uncertainty("mB").unwrap() - 0.25).abs() < 1e-15);
    // IByy and IHyy may be left out, as in BicycleParameters.
    let without = full.replace("IByy = 11.0+/-0.0\n", "");
    assert_eq!(
        Bike::parse(&without, "x.txt").unwrap().benchmark().IByy,
        0.0
    );
}

/// A small deterministic generator of standard normal numbers (splitmix64 and Box–Muller).
struct Normal(u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn sample(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// The sample standard deviation of the weave and capsize speeds over `n` designs drawn with every
/// uncertain parameter normal and independent.
fn sampled_sigmas(bike: &Bike, n: usize) -> (f64, f64) {
    let mut rng = Normal(20_250_601);
    let (mut w, mut c) = (Vec::new(), Vec::new());
    let sigmas = bike.uncertainties();
    for _ in 0..n {
        let mut b = bike.clone();
        for (name, s) in &sigmas {
            let x = bike.get_param(name).unwrap();
            b.set_param(name, x + s * rng.sample()).unwrap();
        }
        let cs = speeds(&b);
        w.push(cs.weave.unwrap());
        c.push(cs.capsize.unwrap());
    }
    let sd = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    };
    (sd(&w), sd(&c))
}

/// The weave and capsize speeds of a design near the benchmark bicycle by the Schur eigenvalues of
/// A(v) alone (no characteristic polynomial): bisection, to adjacent doubles, on the sign of the
/// largest real part over 3.5..5 m/s (unstable below the weave speed, stable above) and 5.5..7 m/s
/// (stable below the capsize speed, unstable above).
fn schur_critical_speeds(b: &Benchmark) -> (f64, f64) {
    let m = Matrices::from_benchmark(b);
    let stable = |v: f64| max_re(&schur(&m, v).expect("Schur converges").0) < 0.0;
    let cross = |lo: f64, hi: f64| {
        let (mut a, mut b) = (lo, hi);
        let below = stable(a);
        assert!(below != stable(b), "no stability change in {lo}..{hi}");
        loop {
            let mid = 0.5 * (a + b);
            if mid <= a || mid >= b {
                return 0.5 * (a + b);
            }
            if stable(mid) == below {
                a = mid
            } else {
                b = mid
            }
        }
    };
    (cross(3.5, 5.0), cross(5.5, 7.0))
}

/// ∂(weave speed)/∂p and ∂(capsize speed)/∂p of the benchmark parameter `name` by
/// [`schur_critical_speeds`]: central differences with steps h and h/2, h = σ/5, combined by
/// Richardson extrapolation, (4 D(h/2) − D(h)) / 3, which cancels the h² term.
fn richardson_derivatives(b: &Benchmark, name: &str, sigma: f64) -> (f64, f64) {
    let i = Benchmark::index_of(name).unwrap();
    let at = |x: f64| {
        let mut a = b.to_array();
        a[i] = x;
        schur_critical_speeds(&Benchmark::from_array(a))
    };
    let p = b.to_array()[i];
    let central = |h: f64| {
        let (plus, minus) = (at(p + h), at(p - h));
        (
            (plus.0 - minus.0) / (2.0 * h),
            (plus.1 - minus.1) / (2.0 * h),
        )
    };
    let h = sigma / 5.0;
    let (d1, d2) = (central(h), central(h / 2.0));
    ((4.0 * d2.0 - d1.0) / 3.0, (4.0 * d2.1 - d1.1) / 3.0)
}

/// The first-order spread describes the real one: the speeds are nearly linear in the parameters over
/// their uncertainties, so 4000 designs sampled with independent normal parameters spread as much,
/// within 5 % (the formula itself is checked exactly below).
#[test]
fn the_propagated_spread_agrees_with_sampling() {
    let bike = reparse(&uncertain_benchmark().to_bicycleparameters_string());
    let spread = bike.critical_speed_spread(RANGE.0, RANGE.1).unwrap();
    let (w1, c1) = (spread.weave_sigma.unwrap(), spread.capsize_sigma.unwrap());
    assert_eq!(spread.terms.len(), 7);
    assert!(w1 > 0.01 && c1 > 0.03, "{w1} {c1}");
    let (ws, cs) = sampled_sigmas(&bike, 4000);
    // 4000 samples estimate a standard deviation to about 1.1 % (one sigma); the spread is small enough
    // for the speeds to be nearly linear in the parameters.
    assert!(
        (ws / w1 - 1.0).abs() < 0.05,
        "weave: first order {w1}, sampled {ws}"
    );
    assert!(
        (cs / c1 - 1.0).abs() < 0.05,
        "capsize: first order {c1}, sampled {cs}"
    );
}

/// The first-order spread, exactly: σ_v = √(Σ (∂v/∂p · σ_p)²) with σ_p from the file and each ∂v/∂p
/// computed independently of the engine ([`richardson_derivatives`] on Schur critical speeds), term
/// by term and in total.
///
/// Tolerances, in m/s of a term ∂v/∂p · σ_p: the engine's central difference has the step
/// h = 1e-3 σ_p, so a rounding error δv of its speeds (a few ulps, up to about 2e-13 m/s) makes an
/// error δv σ_p / (2h) = 500 δv ≤ 1e-10 m/s, and its h² error is far smaller; the reference's own
/// error, seen as the change from steps σ_p/5 to σ_p/10, must stay below 2e-11 m/s (seen: 4e-12).
/// So each term must agree to 1e-10 m/s (seen: 1.6e-11) and the totals, roots of sums of 7 squares,
/// to √7 · 1e-10 ≈ 3e-10 m/s (seen: 1.6e-12 and 1.0e-11, of 0.043 and 0.089 m/s).
#[test]
fn the_propagated_spread_is_the_first_order_formula_with_independent_derivatives() {
    let bike = reparse(&uncertain_benchmark().to_bicycleparameters_string());
    let spread = bike.critical_speed_spread(RANGE.0, RANGE.1).unwrap();
    let nominal = bike.benchmark();
    let (vw, vc) = schur_critical_speeds(&nominal);
    assert!(
        (spread.weave.unwrap() - vw).abs() < 1e-12,
        "{spread:?} {vw}"
    );
    assert!(
        (spread.capsize.unwrap() - vc).abs() < 1e-12,
        "{spread:?} {vc}"
    );
    let sigmas = bike.uncertainties();
    assert_eq!(spread.terms.len(), sigmas.len());
    let (mut var_w, mut var_c) = (0.0, 0.0);
    for (t, (name, sigma)) in spread.terms.iter().zip(&sigmas) {
        assert_eq!((&t.param, t.sigma), (name, *sigma));
        let (dw, dc) = richardson_derivatives(&nominal, name, *sigma);
        let (dw2, dc2) = richardson_derivatives(&nominal, name, sigma / 2.0);
        for (what, lib, want, check) in [
            ("weave", t.d_weave.unwrap(), dw, dw2),
            ("capsize", t.d_capsize.unwrap(), dc, dc2),
        ] {
            assert!(
                (want - check).abs() * sigma <= 2e-11,
                "{name}: the reference ∂v/∂p {want} moves to {check} with half the steps"
            );
            assert!(
                (lib - want).abs() * sigma <= 1e-10,
                "{name}: ∂({what} speed)/∂p is {lib}, the reference {want} (σ = {sigma})"
            );
        }
        var_w += (dw * sigma).powi(2);
        var_c += (dc * sigma).powi(2);
    }
    let (w, c) = (spread.weave_sigma.unwrap(), spread.capsize_sigma.unwrap());
    assert!(
        (w - var_w.sqrt()).abs() <= 3e-10,
        "weave σ {w} vs {}",
        var_w.sqrt()
    );
    assert!(
        (c - var_c.sqrt()).abs() <= 3e-10,
        "capsize σ {c} vs {}",
        var_c.sqrt()
    );
}

#[test]
fn toml_files_carry_uncertainties() {
    let bike = uncertain_benchmark();
    let text = bike.to_toml_string();
    assert!(text.contains("\n[uncertainty]\n"), "{text}");
    let back = reparse(&text);
    assert_eq!(back, bike);
    let mut j = schwinn();
    j.set_uncertainty("fork.v", 0.01).unwrap();
    j.set_uncertainty("g", 0.001).unwrap();
    let text = j.to_toml_string();
    assert!(text.contains("\nfork.v = 0.01"), "{text}");
    assert_eq!(reparse(&text).uncertainties(), j.uncertainties());
    // Degrees.
    let t = Bike::meijaard2007().to_toml_string();
    let with = format!("{t}\n[uncertainty]\nlam_deg = 0.5\nc = 0.001\n");
    let b = Bike::from_toml_str(&with, "b.toml").unwrap();
    assert!((b.uncertainty("lam").unwrap() - 0.5_f64.to_radians()).abs() < 1e-18);
    let bad = |extra: &str| {
        Bike::from_toml_str(&format!("{t}\n[uncertainty]\n{extra}\n"), "b.toml")
            .unwrap_err()
            .to_string()
    };
    let e = bad("cc = 0.1");
    assert!(
        e.contains("unknown key `uncertainty.cc`") && e.contains("did you mean `c`?"),
        "{e}"
    );
    let e = bad("c = -0.1");
    assert!(e.contains("must be >= 0"), "{e}");
    let e = bad("lam = 0.01\nlam_deg = 0.5");
    assert!(e.contains("already given as `lam`"), "{e}");
}

#[test]
fn conversions_say_which_uncertainties_they_cannot_carry() {
    let e = uncertain_benchmark().export(OutputFormat::Jbini, Precision::Full);
    // The fork (4 kg) is in u, v, so w, c and lam move it; IBxx mixes into I11, I22 and alpha.
    assert_eq!(e.dropped, ["w", "c", "lam", "IBxx"]);
    let back = reparse(&e.text);
    assert_eq!(back.uncertainty("rider.mass"), Some(1.0));
    assert_eq!(back.uncertainty("rider.y"), Some(0.01));
    assert_eq!(back.uncertainty("front_wheel.Izz"), Some(0.005));
    let again = back.export(OutputFormat::BicycleParameters, Precision::Full);
    assert!(again.dropped.is_empty());
    let bp = reparse(&again.text);
    assert_eq!(bp.uncertainty("mB"), Some(1.0));
    assert_eq!(bp.uncertainty("zB"), Some(0.01));
}

#[test]
fn front_bodies_in_xy_are_saved_in_uv_as_jbike6_does() {
    let mut bike = schwinn();
    let whipple::bike::Description::Jbike6(mut j) = bike.description else {
        panic!("a jbike6 bike")
    };
    let (x, y) = j.front_xy(&j.basket);
    j.basket.position = whipple::bike::FrontPosition::Ground { x, y };
    bike.description = whipple::bike::Description::Jbike6(j);
    bike.set_uncertainty("basket.x", 0.01).unwrap();
    bike.set_uncertainty("basket.mass", 0.1).unwrap();
    let e = bike.export(OutputFormat::Jbini, Precision::Full);
    // In u, v the basket moves with the steer axis: its x and the axis parameters no longer stand alone.
    assert_eq!(e.dropped, ["basket.x"]);
    let back = reparse(&e.text);
    let whipple::bike::Description::Jbike6(b) = back.description else {
        panic!("a jbike6 bike")
    };
    match b.basket.position {
        whipple::bike::FrontPosition::SteerAxis { u, v } => {
            assert!(
                (u - 0.15).abs() < 1e-15 && (v - 0.8).abs() < 1e-15,
                "{u} {v}"
            );
        }
        other => panic!("the basket is in u, v: {other:?}"),
    }
    assert_eq!(back.uncertainty("basket.mass"), Some(0.1));
    let (r, name) = worst_relative(&bike.benchmark(), &back.benchmark());
    assert!(r <= 1e-15, "`{name}` differs by {r:e}");
}

// ---------------------------------------------------------------------------------------------------
// Content detection

#[test]
fn files_are_recognised_by_content_whatever_their_extension() {
    let jbini = schwinn().to_jbini_string(Precision::Jbike6);
    let bp = Bike::meijaard2007().to_bicycleparameters_string();
    let toml = Bike::meijaard2007().to_toml_string();
    for ext in ["m", "txt", "toml", "dat"] {
        let p = format!("bike.{ext}");
        let p = Path::new(&p);
        assert_eq!(FileFormat::detect(&jbini, p), FileFormat::Jbini, "{ext}");
        assert_eq!(
            FileFormat::detect(&bp, p),
            FileFormat::BicycleParameters,
            "{ext}"
        );
        assert_eq!(FileFormat::detect(&toml, p), FileFormat::Toml, "{ext}");
        assert_eq!(
            FileFormat::detect(SEED_LISTING, p),
            FileFormat::Jbini,
            "{ext}"
        );
        assert_eq!(
            FileFormat::detect(&bp.replace("+/-0.0", ""), p),
            FileFormat::BicycleParameters
        );
    }
    // Only an empty file goes by its extension.
    assert_eq!(FileFormat::detect("", Path::new("a.m")), FileFormat::Jbini);
    assert_eq!(
        FileFormat::detect("", Path::new("a.txt")),
        FileFormat::BicycleParameters
    );
    assert_eq!(
        FileFormat::detect("", Path::new("a.toml")),
        FileFormat::Toml
    );
    // A TOML file that forgot `format` is still TOML, for the right error.
    let e = Bike::parse(&toml.replace("format = \"benchmark\"\n", ""), "a.txt")
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing key `format`"), "{e}");
    // Bike::load detects too.
    let dir = scratch("detect");
    let path = dir.join("bike.txt");
    std::fs::write(&path, &jbini).unwrap();
    assert_eq!(Bike::load(&path).unwrap().format(), "jbike6");
    let _ = std::fs::remove_dir_all(dir);
}

// ---------------------------------------------------------------------------------------------------
// Malformed files

#[track_caller]
fn line_error(
    result: Result<Bike, BikeError>,
    path: &str,
    line: usize,
    text: &str,
    parts: &[&str],
) {
    let e = result.expect_err("an error");
    let msg = e.to_string();
    assert!(matches!(e, BikeError::Line { .. }), "{msg}");
    assert!(
        msg.starts_with(&format!("{path}:{line}: cannot read `{text}`: ")),
        "{msg}"
    );
    for p in parts {
        assert!(msg.contains(p), "{msg}\nlacks: {p}");
    }
}

fn nth_line(text: &str, prefix: &str) -> usize {
    text.lines().position(|l| l.starts_with(prefix)).unwrap() + 1
}

#[test]
fn malformed_jbini_files_say_where_and_what() {
    const P: &str = "JBiniBad.m";
    let good = schwinn().to_jbini_string(Precision::Jbike6);
    let parse = |t: &str| Bike::from_jbini_str(t, P);
    assert!(parse(&good).is_ok());

    // Truncated inside a vector.
    let cut = &good[..good.find("Iriders = [10.53112900 2.4").unwrap() + 26];
    line_error(
        parse(cut),
        P,
        nth_line(&good, "Iriders"),
        "Iriders = [10.53112900 2.4",
        &["unclosed bracket"],
    );
    // Truncated at a line: the variables after it are missing, each named.
    let cut = &good[..good.find("% frame").unwrap()];
    let e = parse(cut).unwrap_err().to_string();
    assert!(
        e.starts_with(
            "JBiniBad.m: missing variables of a JBini file: `mframe` (frame mass, kg), `xcmframe`"
        ),
        "{e}"
    );
    assert!(
        e.contains("`alphaTrack` (rear rack principal axis angle, rad)"),
        "{e}"
    );
    // A non-number.
    let t = good.replace("mrider = 80.00000000;", "mrider = eighty;");
    line_error(
        parse(&t),
        P,
        nth_line(&t, "mrider"),
        "mrider = eighty;",
        &["unknown name `eighty`"],
    );
    let t = good.replace("mrider = 80.00000000;", "mrider = '80';");
    line_error(
        parse(&t),
        P,
        nth_line(&t, "mrider"),
        "mrider = '80';",
        &["`mrider` must be one number, found a string"],
    );
    // A missing parameter.
    let t = good.replace("trail = 0.09096800;\n", "");
    let e = parse(&t).unwrap_err().to_string();
    assert_eq!(
        e,
        "JBiniBad.m: missing variables of a JBini file: `trail` (trail, m)"
    );
    // A unit suffix.
    let t = good.replace("wheelbase = 1.01600000;", "wheelbase = 1.016 m;");
    line_error(
        parse(&t),
        P,
        nth_line(&t, "wheelbase"),
        "wheelbase = 1.016 m;",
        &["unexpected `m` after the number", "without units"],
    );
    let t = good.replace("Iforks = [0.05879000", "Iforks = [0.05879kg");
    line_error(
        parse(&t),
        P,
        nth_line(&t, "Iforks"),
        t.lines().find(|l| l.starts_with("Iforks")).unwrap(),
        &["unexpected `kg`"],
    );
    // A duplicate key.
    let t = good.replace("mrack = 2.00000000;", "mrack = 2.00000000;\nmrider = 81;");
    line_error(
        parse(&t),
        P,
        nth_line(&t, "mrider = 81"),
        "mrider = 81;",
        &[&format!(
            "`mrider` is given twice: `mrider` is already given on line {}",
            nth_line(&t, "mrider")
        )],
    );
    let t = good.replace(
        "alphaTrack = 0.00000000;",
        "alphaTrack = 0;\nalphaIracks = 0;",
    );
    line_error(
        parse(&t),
        P,
        nth_line(&t, "alphaIracks"),
        "alphaIracks = 0;",
        &["given twice"],
    );
    // Wrong shapes, asymmetric wheels, statements that are not assignments.
    let t = good.replace(
        "Iframes = [0.05857900 0.34142100 0.40000000];",
        "Iframes = [0.05857900 0.34142100];",
    );
    line_error(
        parse(&t),
        P,
        nth_line(&t, "Iframes"),
        "Iframes = [0.05857900 0.34142100];",
        &["vector of 3 numbers [I11 I22 Izz], found 2"],
    );
    let t = good.replacen("[0.08551300 0.08551300", "[0.08551300 0.09", 1);
    line_error(
        parse(&t),
        P,
        nth_line(&t, "Irearwheel"),
        "Irearwheel = [0.08551300 0.09 0.17102600];",
        &["needs Ixx = Iyy"],
    );
    let t = good.replace("% rider\n", "% rider\nJBike6\n");
    line_error(
        parse(&t),
        P,
        nth_line(&t, "JBike6"),
        "JBike6",
        &["expected an assignment"],
    );
    let e = parse("% nothing but comments\n").unwrap_err().to_string();
    assert!(e.starts_with("JBiniBad.m: the file is empty"), "{e}");
}

#[test]
fn malformed_bicycleparameters_files_say_where_and_what() {
    const P: &str = "BadBenchmark.txt";
    let good = Bike::meijaard2007().to_bicycleparameters_string();
    let parse = |t: &str| Bike::from_bicycleparameters_str(t, P);
    assert!(parse(&good).is_ok());

    // Truncated: inside a line, and at a line.
    let cut = &good[..good.find("IFyy = ").unwrap() + 4];
    line_error(
        parse(cut),
        P,
        nth_line(&good, "IFyy"),
        "IFyy",
        &["expected `symbol = value`"],
    );
    let cut = &good[..good.find("IFyy = ").unwrap() + 7];
    line_error(
        parse(cut),
        P,
        nth_line(&good, "IFyy"),
        "IFyy =",
        &["a number is missing"],
    );
    let cut = &good[..good.find("xH = ").unwrap()];
    let e = parse(cut).unwrap_err().to_string();
    assert!(
        e.starts_with(
            "BadBenchmark.txt: missing parameters of a BicycleParameters file: `xH` (handlebar/fork centre of mass x, m), `zH`"
        ),
        "{e}"
    );
    // A non-number.
    let t = good.replace("c = 0.08+/-0.0", "c = abc+/-0.001");
    line_error(
        parse(&t),
        P,
        nth_line(&t, "c ="),
        "c = abc+/-0.001",
        &["`abc` is not a number"],
    );
    let t = good.replace("c = 0.08+/-0.0", "c = 0.08+/-small");
    line_error(
        parse(&t),
        P,
        nth_line(&t, "c ="),
        "c = 0.08+/-small",
        &["`small` is not a number"],
    );
    // A missing parameter.
    let t = good.replace("mB = 85.0+/-0.0\n", "");
    let e = parse(&t).unwrap_err().to_string();
    assert_eq!(
        e,
        "BadBenchmark.txt: missing parameters of a BicycleParameters file: `mB` (frame/rider mass, kg)"
    );
    // A unit suffix.
    let t = good.replace("w = 1.02+/-0.0", "w = 1.02 m+/-0.0");
    line_error(
        parse(&t),
        P,
        nth_line(&t, "w ="),
        "w = 1.02 m+/-0.0",
        &["unexpected `m` after the number 1.02", "without units"],
    );
    let t = good.replace("lam = 0.3141592653589793+/-0.0", "lam = 18 deg");
    line_error(
        parse(&t),
        P,
        nth_line(&t, "lam"),
        "lam = 18 deg",
        &["unexpected `deg`"],
    );
    // A duplicate key.
    let t = good.replace("IFyy = 0.28+/-0.0", "IFyy = 0.28+/-0.0\nc = 0.09");
    line_error(
        parse(&t),
        P,
        nth_line(&t, "c = 0.09"),
        "c = 0.09",
        &[&format!(
            "`c` is given twice: first on line {}",
            nth_line(&t, "c =")
        )],
    );
    // Unknown and out-of-plane symbols.
    let t = good.replace("IBxz = 2.4+/-0.0", "IBxy = 2.4+/-0.0");
    line_error(
        parse(&t),
        P,
        nth_line(&t, "IBxy"),
        "IBxy = 2.4+/-0.0",
        &["`IBxy` must be 0"],
    );
    let t = good.replace("IBxz = 2.4+/-0.0", "IBzx = 2.4+/-0.0");
    line_error(
        parse(&t),
        P,
        nth_line(&t, "IBzx"),
        "IBzx = 2.4+/-0.0",
        &["unknown parameter `IBzx`"],
    );
    let t = good.replace("c = 0.08+/-0.0", "c = 0.08+/--0.1");
    line_error(
        parse(&t),
        P,
        nth_line(&t, "c ="),
        "c = 0.08+/--0.1",
        &["must be >= 0"],
    );
}

#[test]
fn no_malformed_file_makes_the_readers_panic() {
    let files = [
        schwinn().to_jbini_string(Precision::Jbike6),
        uncertain_benchmark().to_jbini_string(Precision::Full),
        uncertain_benchmark().to_bicycleparameters_string(),
        uncertain_benchmark().to_toml_string(),
    ];
    let mut rng = Normal(7);
    let junk = [
        "[", "]", "'", "\"", "%", "#", "=", "+/-", ";", ",", "...", "e", "(", "{", "-", "\n", "é",
    ];
    for text in &files {
        let chars: Vec<(usize, char)> = text.char_indices().collect();
        for &(i, _) in chars.iter().step_by(3) {
            let _ = Bike::parse(&text[..i], "x");
            let _ = Bike::from_jbini_str(&text[..i], "x.m");
            let _ = Bike::from_bicycleparameters_str(&text[..i], "x.txt");
        }
        for _ in 0..300 {
            let k = (rng.uniform() * chars.len() as f64) as usize % chars.len();
            let j = (rng.uniform() * junk.len() as f64) as usize % junk.len();
            let at = chars[k].0;
            let mangled = format!("{}{}{}", &text[..at], junk[j], &text[at..]);
            let _ = Bike::parse(&mangled, "x");
            let _ = Bike::from_jbini_str(&mangled, "x.m");
            let _ = Bike::from_bicycleparameters_str(&mangled, "x.txt");
        }
    }
}

// ---------------------------------------------------------------------------------------------------
// The command line: convert, analyze's spread, eig's exports

fn whipple(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_whipple"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn convert_writes_every_format_and_analyze_reads_it() {
    let dir = scratch("cli-convert");
    for (to, file) in [
        ("benchmark", "b.toml"),
        ("jbike6", "j.toml"),
        ("jbini", "JBiniSchwinn_Crown.m"),
        ("bicycleparameters", "SchwinnBenchmark.txt"),
    ] {
        let out = dir.join(file);
        let (ok, _, err) = whipple(&[
            "convert",
            "bikes/schwinn-crown.toml",
            "--to",
            to,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(ok, "{to}: {err}");
        let (ok, text, err) = whipple(&["analyze", out.to_str().unwrap()]);
        assert!(ok, "{to}: {err}");
        assert!(
            text.contains("weave speed   = 5.27695157998013"),
            "{to}: {text}"
        );
    }
    let (ok, text, _) = whipple(&[
        "convert",
        "bikes/benchmark.toml",
        "--to",
        "jbini",
        "--precision",
        "jbike6",
    ]);
    assert!(
        ok && text.contains("\nhead_angle = 1.25663706;\n"),
        "{text}"
    );
    let (ok, _, err) = whipple(&[
        "convert",
        "bikes/benchmark.toml",
        "--to",
        "benchmark",
        "--precision",
        "jbike6",
    ]);
    assert!(!ok && err.contains("applies only to `--to jbini`"), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn analyze_reports_the_spread_when_there_are_uncertainties() {
    let dir = scratch("cli-spread");
    let path = dir.join("UncertainBenchmark.txt");
    std::fs::write(&path, uncertain_benchmark().to_bicycleparameters_string()).unwrap();
    let (ok, json, err) = whipple(&["analyze", path.to_str().unwrap(), "--format", "json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let spread = uncertain_benchmark()
        .critical_speed_spread(RANGE.0, RANGE.1)
        .unwrap();
    assert_eq!(v["weave_speed_sigma"].as_f64(), spread.weave_sigma);
    assert_eq!(v["capsize_speed_sigma"].as_f64(), spread.capsize_sigma);
    assert_eq!(v["uncertainty"]["method"], "first-order");
    assert_eq!(v["uncertainty"]["parameters"][1]["name"], "c");
    let (ok, text, _) = whipple(&["analyze", path.to_str().unwrap()]);
    assert!(
        ok && text.contains("weave_speed_sigma   = ") && text.contains("first-order"),
        "{text}"
    );
    let (ok, json, _) = whipple(&["analyze", "bikes/benchmark.toml", "--format", "json"]);
    assert!(ok && !json.contains("sigma"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn eig_writes_jbike6_ascii_and_arrow_with_the_csv_values() {
    let dir = scratch("cli-eig");
    let args = ["eig", "bikes/schwinn-crown.toml", "--speeds", "0:10:21"];
    let (ok, csv, err) = whipple(&[&args[..], &["--format", "csv"]].concat());
    assert!(ok, "{err}");
    let csv_rows: Vec<Vec<String>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(csv_rows.len(), 84);
    let value = |s: &str| s.parse::<f64>().unwrap();

    // JBike6's ASCII layout: % comments, then v and Re, Im of the four eigenvalues on each line.
    let (ok, ascii, err) = whipple(&[&args[..], &["--format", "jbike6"]].concat());
    assert!(ok, "{err}");
    assert!(
        ascii.starts_with("% JBike6 eigenvalues of Schwinn Crown"),
        "{ascii}"
    );
    let rows: Vec<Vec<f64>> = ascii
        .lines()
        .filter(|l| !l.starts_with('%'))
        .map(|l| l.split_whitespace().map(value).collect())
        .collect();
    assert_eq!(rows.len(), 21);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), 9);
        for k in 0..4 {
            let c = &csv_rows[4 * i + k];
            assert_eq!(row[0], value(&c[0]));
            assert_eq!(
                (row[1 + 2 * k], row[2 + 2 * k]),
                (value(&c[2]), value(&c[3])),
                "{i} {k}"
            );
        }
    }
    assert!(
        ascii
            .lines()
            .nth(3)
            .unwrap()
            .starts_with("   0.0000000000000000e+00   ")
    );

    // Arrow IPC: the CSV's columns and values, units in the metadata.
    let path = dir.join("eig.arrow");
    let (ok, _, err) = whipple(
        &[
            &args[..],
            &["--format", "arrow", "--out", path.to_str().unwrap()],
        ]
        .concat(),
    );
    assert!(ok, "{err}");
    let reader =
        arrow_ipc::reader::FileReader::try_new(std::fs::File::open(&path).unwrap(), None).unwrap();
    let schema = reader.schema();
    let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
    assert_eq!(names, ["speed", "mode", "re", "im"]);
    assert_eq!(schema.field(0).metadata()["unit"], "m/s");
    assert_eq!(schema.metadata()["bike"], "Schwinn Crown");
    let batches: Vec<_> = reader.map(|b| b.unwrap()).collect();
    let batch = arrow_select_concat(&batches);
    assert_eq!(batch.len(), 84);
    for (i, c) in csv_rows.iter().enumerate() {
        assert_eq!(batch[i].0, value(&c[0]));
        assert_eq!(batch[i].1, c[1]);
        assert_eq!((batch[i].2, batch[i].3), (value(&c[2]), value(&c[3])));
    }
    let (ok, _, err) = whipple(&[&args[..], &["--format", "arrow"]].concat());
    assert!(!ok && err.contains("--out"), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}

/// The rows (speed, mode, re, im) of record batches.
fn arrow_select_concat(batches: &[arrow_array::RecordBatch]) -> Vec<(f64, String, f64, f64)> {
    use arrow_array::cast::AsArray;
    use arrow_array::types::Float64Type;
    let mut out = Vec::new();
    for b in batches {
        let f = |k: usize| b.column(k).as_primitive::<Float64Type>().clone();
        let (speed, re, im) = (f(0), f(2), f(3));
        let mode = b.column(1).as_string::<i32>();
        for i in 0..b.num_rows() {
            out.push((
                speed.value(i),
                mode.value(i).to_string(),
                re.value(i),
                im.value(i),
            ));
        }
    }
    out
}
