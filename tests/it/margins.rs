//! The exact margins against an independent dense evaluation.
//!
//! `max_stability` (the minimum over a speed range of the largest real part of the eigenvalues) is
//! computed by the engine from a list of candidate speeds (range ends, double roots, kinks, smooth
//! minima of one branch) found as roots of polynomials. Here it is checked against a reference that
//! shares nothing with that computation but the matrices M0, C1, K0, K2: the eigenvalues of the 4×4
//! state matrix A(v) by nalgebra's real Schur decomposition ([`crate::schur`]; no characteristic
//! polynomial, no quartic solver), on a scan of 20 001 speeds refined by golden-section search
//! around every local minimum of the scan, on random designs of four families: bicycles around real
//! ones (negative trail, steep and slack heads), zero-trail designs without gyroscopic effects,
//! two-mass skates, and the benchmark bicycle with scaled parameters. The bounded-growth set's ends
//! are checked against a bracketing of its indicator on the same scan (the same Schur eigenvalues),
//! bisected to rounding. Every candidate kind must win somewhere. A design on which the capped Schur
//! decomposition fails is skipped, never counted as a pass.

use crate::schur::{max_re, schur, state_matrix};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRng, TestRunner};
use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};
use whipple::bike::Benchmark;
use whipple::eigen::C64;
use whipple::linear::Matrices;
use whipple::stability::{
    self, CharPoly, EndKind, ExtremeKind, MarginOptions, bounded_intervals, max_stability,
};

/// Speeds of the independent scan.
const SCAN: usize = 20_001;

/// The Schur eigenvalues of A(v); a design where the capped decomposition fails is rejected.
fn eig(m: &Matrices, v: f64) -> Result<[C64; 4], TestCaseError> {
    schur(m, v)
        .map(|(e, _)| e)
        .ok_or_else(|| TestCaseError::reject("capped Schur decomposition failed"))
}

/// The largest real part of the Schur eigenvalues at `v`.
fn f(m: &Matrices, v: f64) -> Result<f64, TestCaseError> {
    Ok(max_re(&eig(m, v)?))
}

/// ‖A(v)‖, the largest absolute entry.
fn norm_at(m: &Matrices, v: f64) -> f64 {
    state_matrix(m, v).expect("M0 is invertible").amax()
}

/// The tolerance of a simple eigenvalue's real part `x` computed by Schur from A(v) of norm `norm`.
fn simple_tol(x: f64, norm: f64) -> f64 {
    1e-10 * (1.0 + x.abs()) + 64.0 * f64::EPSILON * norm
}

/// The scan: `SCAN` speeds over `[lo, hi]` (the last one `hi` itself) and their Schur eigenvalues,
/// computed once for both the minimum and the bounded set.
struct Scan {
    speeds: Vec<f64>,
    eigs: Vec<[C64; 4]>,
    h: f64,
}

impl Scan {
    fn new(m: &Matrices, lo: f64, hi: f64) -> Result<Scan, TestCaseError> {
        let h = (hi - lo) / (SCAN - 1) as f64;
        let speeds: Vec<f64> = (0..SCAN)
            .map(|i| if i + 1 == SCAN { hi } else { lo + i as f64 * h })
            .collect();
        let eigs = speeds
            .iter()
            .map(|&v| eig(m, v))
            .collect::<Result<_, _>>()?;
        Ok(Scan { speeds, eigs, h })
    }
}

/// The minimum of `f` over `[a, b]`: 64 sub-cells, then golden-section search around the best.
fn refine(m: &Matrices, a: f64, b: f64) -> Result<(f64, f64), TestCaseError> {
    let k = 64;
    let sub = |j: usize| a + (b - a) * j as f64 / k as f64;
    let (mut jbest, mut fbest) = (0, f64::INFINITY);
    for j in 0..=k {
        let x = f(m, sub(j))?;
        if x < fbest {
            (jbest, fbest) = (j, x);
        }
    }
    let (mut a, mut b) = (sub(jbest.saturating_sub(1)), sub((jbest + 1).min(k)));
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
    let (mut f1, mut f2) = (f(m, x1)?, f(m, x2)?);
    for _ in 0..90 {
        if f1 < f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = f(m, x1)?;
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = f(m, x2)?;
        }
    }
    Ok([(f1, x1), (f2, x2), (fbest, sub(jbest))]
        .into_iter()
        .fold((f64::INFINITY, a), |b, x| if x.0 < b.0 { x } else { b }))
}

/// The minimum of the largest real part over the scan's range, refined ([`refine`]) in the two
/// cells around each local minimum of the scan.
fn dense_min(m: &Matrices, scan: &Scan) -> Result<(f64, f64), TestCaseError> {
    let speed = |i: usize| scan.speeds[i];
    let vals: Vec<f64> = scan.eigs.iter().map(max_re).collect();
    let (lo, hi) = (speed(0), speed(SCAN - 1));
    let mut best = (vals[0], lo);
    if vals[SCAN - 1] < best.0 {
        best = (vals[SCAN - 1], hi);
    }
    let global = vals.iter().copied().fold(f64::INFINITY, f64::min);
    for i in 0..SCAN {
        let left = if i == 0 { f64::INFINITY } else { vals[i - 1] };
        let right = if i + 1 == SCAN {
            f64::INFINITY
        } else {
            vals[i + 1]
        };
        // Local minima of the scan within reach of the global one.
        if vals[i] > left || vals[i] > right || vals[i] > global + 1e-3 * (1.0 + global.abs()) {
            continue;
        }
        let x = refine(m, speed(i.saturating_sub(1)), speed((i + 1).min(SCAN - 1)))?;
        if x.0 < best.0 {
            best = x;
        }
    }
    Ok(best)
}

fn bounded_in(e: &[C64; 4], r: f64) -> bool {
    e.iter().all(|z| z.re <= 0.0 || z.norm() <= r)
}

/// The speeds where the bounded-growth indicator changes on the scan, bisected to rounding.
fn scan_bounded_changes(m: &Matrices, scan: &Scan, r: f64) -> Result<Vec<f64>, TestCaseError> {
    let mut out = Vec::new();
    let mut prev = bounded_in(&scan.eigs[0], r);
    for i in 1..SCAN {
        let now = bounded_in(&scan.eigs[i], r);
        if now != prev {
            let (mut a, mut b) = (scan.speeds[i - 1], scan.speeds[i]);
            while b - a > 4.0 * f64::EPSILON * (1.0 + a.abs().max(b.abs())) {
                let mid = 0.5 * (a + b);
                if mid <= a || mid >= b {
                    break;
                }
                if bounded_in(&eig(m, mid)?, r) == prev {
                    a = mid
                } else {
                    b = mid
                }
            }
            out.push(0.5 * (a + b));
        }
        prev = now;
    }
    Ok(out)
}

static WINS: [AtomicUsize; 4] = [const { AtomicUsize::new(0) }; 4];
static CHECKED: AtomicUsize = AtomicUsize::new(0);

fn check(b: &Benchmark, lo: f64, hi: f64) -> Result<(), TestCaseError> {
    let m = Matrices::from_benchmark(b);
    prop_assume!(m.det_m0() > 0.0);
    let cp = CharPoly::new(&m);
    prop_assume!(cp.a3 != 0.0);
    let doubles = stability::double_roots(&cp, lo, hi);
    let got = max_stability(&cp, lo, hi, &doubles);
    let grid = Scan::new(&m, lo, hi)?;
    let (mut want, mut at) = dense_min(&m, &grid)?;
    // The scan's refinement also looks where the engine says the minimum is, in case the scan's
    // local minimum hid a second, deeper one within a cell.
    let h = grid.h;
    let local = refine(
        &m,
        (got.speed - 2.0 * h).max(lo),
        (got.speed + 2.0 * h).min(hi),
    )?;
    if local.0 < want {
        (want, at) = local;
    }
    // A Schur eigenvalue is exact for a matrix within a few eps ‖A‖ of A(v), so a simple one is good
    // to a small multiple of eps ‖A‖ (seen: up to 5 eps ‖A‖, 2e-11 relative at ‖A‖ = 1.6e4), with
    // room for moderate conditioning: 1e-10 (1 + |value|) + 64 eps ‖A‖. Next to a double root any
    // eigenvalue solver is good to about √eps only, while the engine takes the double eigenvalue
    // from its polished double root: 3e-8 (1 + |value|) there.
    let near_double = doubles
        .iter()
        .any(|d| (d.speed - got.speed).abs() < 1e-6 || (d.speed - at).abs() < 1e-6);
    let norm = norm_at(&m, got.speed).max(norm_at(&m, at));
    let tol = if near_double {
        3e-8 * (1.0 + want.abs())
    } else {
        simple_tol(want, norm)
    };
    prop_assert!(
        (got.value - want).abs() <= tol,
        "max_stability {} at {} ({:?}) but the scan finds {} at {} (range {lo}..{hi}, tol {tol:e})",
        got.value,
        got.speed,
        got.kind,
        want,
        at
    );
    // The largest real part at the engine's speed. At a double root a backward error of eps ‖A‖
    // moves a double eigenvalue by about √(eps ‖A‖ (1 + |λ|)) (seen: up to 5 times that).
    let there = f(&m, got.speed)?;
    let norm = norm_at(&m, got.speed);
    let solver = if got.kind == ExtremeKind::DoubleRoot {
        32.0 * (f64::EPSILON * norm * (1.0 + there.abs())).sqrt()
    } else {
        simple_tol(there, norm)
    };
    prop_assert!(
        (there - got.value).abs() <= solver,
        "the largest real part at {} is {there}, not {} (tol {solver:e})",
        got.speed,
        got.value
    );
    let k = match got.kind {
        ExtremeKind::Range => 0,
        ExtremeKind::DoubleRoot => 1,
        ExtremeKind::Kink => 2,
        ExtremeKind::Smooth => 3,
    };
    WINS[k].fetch_add(1, Ordering::Relaxed);
    CHECKED.fetch_add(1, Ordering::Relaxed);

    // The bounded set.
    let r = MarginOptions::default().bounded_radius;
    let iv = bounded_intervals(&cp, lo, hi, r);
    let mut ends: Vec<(f64, f64)> = Vec::new(); // (end, width of the narrower neighbour piece)
    let mut pieces = vec![lo];
    for i in &iv {
        pieces.push(i.from);
        pieces.push(i.to);
    }
    pieces.push(hi);
    for (j, i) in iv.iter().enumerate() {
        let gap_below = i.from - pieces[2 * j];
        let gap_above = pieces[2 * j + 3] - i.to;
        let w = i.to - i.from;
        if i.from_kind != EndKind::Range {
            ends.push((i.from, w.min(gap_below)));
        }
        if i.to_kind != EndKind::Range {
            ends.push((i.to, w.min(gap_above)));
        }
    }
    let scan = scan_bounded_changes(&m, &grid, r)?;
    let near = |x: f64, list: &[f64]| list.iter().any(|y| (x - y).abs() <= 1e-9 * (1.0 + x.abs()));
    let end_speeds: Vec<f64> = ends.iter().map(|e| e.0).collect();
    let mut marks = vec![lo];
    marks.extend(&scan);
    marks.push(hi);
    for (j, &s) in scan.iter().enumerate() {
        // Windows narrower than 1e-6 m/s (a bounded point at v = 0, say) are not compared.
        if (s - marks[j]).min(marks[j + 2] - s) < 1e-6 {
            continue;
        }
        prop_assert!(
            near(s, &end_speeds),
            "the scan's bounded-set change at {s} is no end of {iv:?}"
        );
    }
    for &(e, w) in &ends {
        if w > 2.0 * h + 1e-6 {
            prop_assert!(
                near(e, &scan),
                "bounded-set end {e} of {iv:?} is not seen by the scan {scan:?}"
            );
        }
    }
    Ok(())
}

#[allow(non_snake_case)]
pub(crate) fn design() -> impl Strategy<Value = (Benchmark, f64, f64)> {
    let ranges = prop_oneof![
        4 => Just((0.0, 10.0)),
        2 => Just((-10.0, 10.0)),
        1 => Just((0.0, 30.0)),
        2 => (-10.0..6.0f64, 0.5..12.0f64).prop_map(|(lo, len)| (lo, lo + len)),
    ];
    let family = prop_oneof![
        // Around real bicycles: trail −0.1…0.2 m, steer axis from steep (−0.2 rad) to slack (0.8 rad).
        3 => (
            0.6..1.4f64, -0.1..0.2f64, -0.2..0.8f64, 0.2..0.45f64, 0.1..0.8f64,
            0.5..8.0f64, -0.3..0.05f64, -1.1..-0.3f64, 50.0..110.0f64, -1.3..-0.6f64,
        )
            .prop_map(|(w, c, lam, r, xb, mH, dxh, zH, mB, zB)| {
                let mut b = Benchmark::meijaard2007();
                b.w = w;
                b.c = c;
                b.lam = lam;
                b.rR = r + 0.05;
                b.rF = r;
                b.xB = xb * w;
                b.zB = zB;
                b.mB = mB;
                b.xH = w + dxh;
                b.zH = zH;
                b.mH = mH;
                b
            }),
        // Zero trail, no gyroscopic effects (the family of the Science paper).
        2 => (-0.3..0.3f64, 0.5..20.0f64, -0.4..0.6f64, -1.6..-0.2f64, 0.6..1.4f64)
            .prop_map(|(lam, mH, dxh, zH, w)| {
                let mut b = Benchmark::meijaard2007();
                b.w = w;
                b.c = 0.0;
                b.lam = lam;
                b.IRyy = 0.0;
                b.IFyy = 0.0;
                b.mH = mH;
                b.xH = w + dxh;
                b.zH = zH;
                b
            }),
        // Two-mass skates: point masses, no wheels.
        1 => (-0.3..0.3f64, 0.5..3.0f64, 0.2..1.4f64, -1.0..-0.1f64, 0.5..20.0f64, 0.6..1.3f64, -0.8..-0.1f64)
            .prop_map(|(lam, mH, xH, zH, mB, xB, zB)| {
                let mut b = Benchmark::meijaard2007();
                b.c = 0.0;
                b.w = 1.0;
                b.lam = lam;
                for p in [&mut b.rR, &mut b.mR, &mut b.IRxx, &mut b.IRyy, &mut b.rF, &mut b.mF, &mut b.IFxx, &mut b.IFyy] {
                    *p = 0.0;
                }
                for p in [&mut b.IBxx, &mut b.IByy, &mut b.IBzz, &mut b.IBxz, &mut b.IHxx, &mut b.IHyy, &mut b.IHzz, &mut b.IHxz] {
                    *p = 0.0;
                }
                b.mB = mB;
                b.xB = xB;
                b.zB = zB;
                b.mH = mH;
                b.xH = xH;
                b.zH = zH;
                b
            }),
        // The benchmark bicycle with every inertia and mass scaled.
        1 => (0.3..3.0f64, 0.3..3.0f64, -PI / 8.0..PI / 4.0).prop_map(|(km, ki, lam)| {
            let mut b = Benchmark::meijaard2007();
            b.lam = lam;
            for p in [&mut b.mB, &mut b.mH] {
                *p *= km;
            }
            for p in [&mut b.IBxx, &mut b.IByy, &mut b.IBzz, &mut b.IBxz, &mut b.IHxx, &mut b.IHyy, &mut b.IHzz, &mut b.IHxz] {
                *p *= ki;
            }
            b
        }),
    ];
    (family, ranges).prop_map(|(b, (lo, hi))| (b, lo, hi))
}

/// `max_stability` agrees with the dense Schur evaluation (to 1e-10 (1 + |value|) + 64 eps ‖A‖; 3e-8
/// next to a double root) and the bounded-set ends with the bracketing (to 1e-9 relative), over
/// 1500 random designs (`WHIPPLE_MARGIN_CASES` for more); every kind of candidate wins somewhere.
/// About 70 s of one core with the test profile's optimized build (the Schur decomposition at
/// 20 001 speeds a design; the engine's own solver made it 8 s).
#[test]
fn exact_margins_agree_with_a_dense_evaluation() {
    let cases: u32 = std::env::var("WHIPPLE_MARGIN_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1500);
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases,
            max_shrink_iters: 200,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::deterministic_rng(proptest::test_runner::RngAlgorithm::ChaCha),
    );
    let result = runner.run(&design(), |(b, lo, hi)| check(&b, lo, hi));
    if let Err(e) = result {
        panic!("{e}");
    }
    let wins: Vec<usize> = WINS.iter().map(|w| w.load(Ordering::Relaxed)).collect();
    let checked = CHECKED.load(Ordering::Relaxed);
    eprintln!("{checked} designs checked; wins (range, double root, kink, smooth): {wins:?}");
    assert!(
        checked > cases as usize / 2,
        "only {checked} designs checked"
    );
    for (kind, n) in ["range end", "double root", "kink", "smooth minimum"]
        .iter()
        .zip(&wins)
    {
        assert!(
            *n > 0,
            "no design had its max_stability at a {kind}: {wins:?}"
        );
    }
}

/// The benchmark bicycle: the optimum is a kink where the weave pair's real part equals the capsize
/// root (Meijaard et al. 2007 give the bicycle, not this optimum: about −0.5108 1/s at 4.724 m/s).
///
/// The kink is found independently of the engine: bisection to rounding on the sign of
/// Re(weave) − capsize with the Schur eigenvalues over 4.5..5 m/s, where the weave pair is the one
/// complex pair and the capsize root the larger real eigenvalue. A Schur eigenvalue of A(v) (‖A‖ ≈ 20
/// there) is good to a few eps ‖A‖, and the branches fall and rise at more than 1 1/s per m/s (their
/// difference at 2.3), so the tolerance is 64 eps ‖A‖ ≈ 3e-13 in value (1/s) and in speed (m/s);
/// seen: 4e-15 and 3e-15. That it is the minimum over each range is checked by the dense Schur
/// scan of [`dense_min`], to the same tolerance.
#[test]
fn benchmark_max_stability_is_the_kink() {
    let m = Matrices::from_benchmark(&Benchmark::meijaard2007());
    let cp = CharPoly::new(&m);
    // Re(weave) − capsize, and the largest real part.
    let split = |v: f64| {
        let e = eig(&m, v).unwrap();
        let complex: Vec<&C64> = e.iter().filter(|z| z.im > 0.0).collect();
        assert_eq!(complex.len(), 1, "v = {v}: one complex pair, {e:?}");
        let capsize = e
            .iter()
            .filter(|z| z.im == 0.0)
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max);
        (complex[0].re - capsize, max_re(&e))
    };
    let (mut a, mut b) = (4.5, 5.0);
    assert!(split(a).0 > 0.0 && split(b).0 < 0.0);
    loop {
        let mid = 0.5 * (a + b);
        if mid <= a || mid >= b {
            break;
        }
        if split(mid).0 > 0.0 { a = mid } else { b = mid }
    }
    let kink = 0.5 * (a + b);
    let value = split(kink).1;
    let tol = 64.0 * f64::EPSILON * norm_at(&m, kink);
    for (lo, hi) in [
        (0.0, 10.0),
        (0.0, 1e4),
        (-10.0, 10.0),
        (-1e4, 1e4),
        (4.0, 5.0),
    ] {
        let d = stability::double_roots(&cp, lo, hi);
        let x = max_stability(&cp, lo, hi, &d);
        assert!(
            (x.value - value).abs() <= tol,
            "{lo}..{hi}: {x:?}, the Schur kink {value} at {kink}"
        );
        assert!(
            (x.speed - kink).abs() <= tol,
            "{lo}..{hi}: {x:?}, the Schur kink {value} at {kink}"
        );
        assert_eq!(x.kind, ExtremeKind::Kink);
        let (want, at) = dense_min(&m, &Scan::new(&m, lo, hi).unwrap()).unwrap();
        assert!(
            (want - value).abs() <= tol && (at - kink).abs() <= tol,
            "{lo}..{hi}: the scan's minimum {want} at {at}, the kink {value} at {kink}"
        );
    }
}
/// A two-mass skate whose two complex pairs nearly collide near 3.534 m/s (less than 0.1 1/s
/// apart there): the smooth minimum of the top pair there is a cluster of roots of its condition
/// polynomial, found from the bracket the candidates give.
///
/// The reference is the dense Schur evaluation ([`dense_min`]), for the value (to the tolerance of
/// the property above) and for the speed: the minimum is sharp (f rises by about 1.3e-3 1/s 1e-4 m/s
/// to either side, f'' ≈ 2.6e5), so a value error of 1e-12 moves it by √(2e-12 / f'') ≈ 3e-9 m/s; the
/// tolerance is 1e-8 m/s.
#[test]
fn a_minimum_next_to_an_exceptional_point_is_found() {
    let mut b = Benchmark::meijaard2007();
    for p in [
        &mut b.c,
        &mut b.rR,
        &mut b.mR,
        &mut b.IRxx,
        &mut b.IRyy,
        &mut b.IBxx,
        &mut b.IByy,
        &mut b.IBzz,
        &mut b.IBxz,
        &mut b.IHxx,
        &mut b.IHyy,
        &mut b.IHzz,
        &mut b.IHxz,
        &mut b.rF,
        &mut b.mF,
        &mut b.IFxx,
        &mut b.IFyy,
    ] {
        *p = 0.0;
    }
    b.w = 1.0;
    b.lam = -0.2188078562677727;
    b.xB = 0.6783323370807257;
    b.zB = -0.4044497091733995;
    b.mB = 2.7704138760684818;
    b.xH = 0.951934817154554;
    b.zH = -0.9330083239638203;
    b.mH = 2.247077547319991;
    let cp = CharPoly::new(&Matrices::from_benchmark(&b));
    let d = stability::double_roots(&cp, 0.0, 10.0);
    let x = max_stability(&cp, 0.0, 10.0, &d);
    let m = Matrices::from_benchmark(&b);
    let (want, at) = dense_min(&m, &Scan::new(&m, 0.0, 10.0).unwrap()).unwrap();
    let tol = simple_tol(want, norm_at(&m, at));
    assert!(
        (x.value - want).abs() <= tol,
        "{x:?} vs {want} at {at} (tol {tol:e})"
    );
    assert!((x.speed - at).abs() <= 1e-8, "{x:?} vs {want} at {at}");
    // Next to an exceptional point: two complex pairs, their upper eigenvalues less than 0.1 apart.
    let e = eig(&m, x.speed).unwrap();
    let upper: Vec<C64> = e.iter().copied().filter(|z| z.im > 0.0).collect();
    assert_eq!(upper.len(), 2, "{e:?}");
    assert!((upper[0] - upper[1]).norm() < 0.1, "{e:?}");
    assert_eq!(x.kind, ExtremeKind::Smooth);
}

/// The benchmark bicycle's bounded-growth set over 0..10 m/s: from where its largest real eigenvalue
/// falls to 4 1/s to the range end. The reference is bisection on the largest real part of the Schur
/// eigenvalues: it is good to about 1e-13 1/s and falls there at about 6 1/s per m/s (the real pair
/// splitting off the weave double root at 0.684 m/s), so its speed is good to about 2e-14 m/s;
/// the tolerance is 1e-12 m/s.
#[test]
fn benchmark_bounded_set() {
    let m = Matrices::from_benchmark(&Benchmark::meijaard2007());
    let cp = CharPoly::new(&m);
    let iv = bounded_intervals(&cp, 0.0, 10.0, 4.0);
    assert_eq!(iv.len(), 1, "{iv:?}");
    assert_eq!(
        (iv[0].from_kind, iv[0].to_kind),
        (EndKind::RadiusReal, EndKind::Range)
    );
    assert_eq!(iv[0].to, 10.0);
    let (mut a, mut b) = (0.5, 0.7);
    let above = |v: f64| f(&m, v).unwrap() > 4.0;
    assert!(above(a) && !above(b));
    for _ in 0..60 {
        let mid = 0.5 * (a + b);
        if above(mid) { a = mid } else { b = mid }
    }
    assert!(
        (iv[0].from - 0.5 * (a + b)).abs() < 1e-12,
        "{} vs {}",
        iv[0].from,
        0.5 * (a + b)
    );
    let m = stability::margins(
        &cp,
        0.0,
        10.0,
        &stability::stable_summary(&cp, 0.0, 10.0),
        None,
        &stability::double_roots(&cp, 0.0, 10.0),
        MarginOptions::default(),
    );
    assert_eq!(m.bounded, Some((iv[0].from, 10.0)));
    assert_eq!(m.bounded_width, 10.0 - iv[0].from);
    assert_eq!(m.bounded_count, 1);
}
