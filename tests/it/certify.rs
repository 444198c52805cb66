//! Certified signs against an independent 96-digit evaluation (`oracle.rs`) of the same `f64`
//! inputs, on designs placed exactly on, or within 1e-15 of, each kind of stability boundary:
//!
//! - two-mass skates whose capsize eigenvalue is exactly 0 at every speed (λ = 0 and the front
//!   frame's centre of mass over the front contact, on the steer axis, with an inertia about it so
//!   that the mass matrix is regular: a0 ≡ 0), which must be neutral, never stable;
//! - skates within a few ulps of that boundary with a tilted axis (a0 of either sign, |a0| ~ 1e-16);
//! - zero-trail designs without gyroscopic effects (e2 ≡ 0);
//! - the weave and capsize speeds, to the last ulp: the conditions' signs at the ulps around them;
//! - a double root at the end of the speed range;
//! - kinks, where two branches have equal real parts: the shifted conditions at the kink's value
//!   and the ulps around it.
//!
//! Every sign the engine certifies (`Decider::signs`) must be the oracle's, an exact zero included:
//! where the engine says `Equal` (neutral) the oracle's value is zero to 60 digits, and where the
//! oracle's is, the engine says `Equal`.

use std::cmp::Ordering;

use whipple::analysis;
use whipple::ball::Ball;
use whipple::bike::Benchmark;
use whipple::charpoly::base_coefficients_of;
use whipple::linear::{Matrices, appendix_a};
use whipple::stability::{
    self, Certified, CharPoly, Conditions, Decider, Decision, ExtremeKind, MarginOptions, Shifted,
};

use crate::oracle::{Model, model};
use crate::support::{num, reference};

/// A small deterministic generator (xorshift64*), uniform in [a, b).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn in_(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

/// The f64 `k` ulps from `x`.
fn ulps(x: f64, k: i64) -> f64 {
    let bits = x.to_bits() as i64;
    f64::from_bits(if x >= 0.0 { bits + k } else { bits - k } as u64)
}

/// Counts of what the comparisons saw, to show the test reached every case.
#[derive(Default, Debug)]
struct Seen {
    compared: usize,
    zero: usize,
    negative: usize,
    /// Signs the double-precision bound left open (decided in double-double or exactly).
    beyond_f64: usize,
}

/// The engine's certified signs of the five conditions at `v` against the oracle's.
fn compare_conditions(p: &[f64; 26], o: &Model, v: f64, seen: &mut Seen) {
    let cp = CharPoly::new(&Matrices::from_benchmark(&Benchmark::from_array(*p)));
    let got = Decider::new(&cp).signs(&Conditions(v));
    seen.beyond_f64 += Conditions(v)
        .eval(&cp.balls())
        .iter()
        .filter(|b| b.sign().is_none())
        .count();
    let want = o.hurwitz_signs(v);
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert_eq!(
            *g,
            Some(w),
            "condition {k} (a3, a2, a1, a0, Δ3) at v = {v:e} of {p:?}: engine {g:?}, oracle {w:?}"
        );
        seen.compared += 1;
        seen.zero += usize::from(w == Ordering::Equal);
        seen.negative += usize::from(w == Ordering::Less);
    }
}

/// The engine's certified signs of the shifted conditions at (v, σ) against the oracle's.
fn compare_shifted(p: &[f64; 26], o: &Model, v: f64, sigma: f64, seen: &mut Seen) {
    let cp = CharPoly::new(&Matrices::from_benchmark(&Benchmark::from_array(*p)));
    let got = Decider::new(&cp).signs(&Shifted { v, sigma });
    seen.beyond_f64 += Shifted { v, sigma }
        .eval(&cp.balls())
        .iter()
        .filter(|b| b.sign().is_none())
        .count();
    let want = o.shifted_signs(v, sigma);
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert_eq!(
            *g,
            Some(w),
            "shifted condition {k} at v = {v}, σ = {sigma:e} of {p:?}: engine {g:?}, oracle {w:?}"
        );
        seen.compared += 1;
        seen.zero += usize::from(w == Ordering::Equal);
        seen.negative += usize::from(w == Ordering::Less);
    }
}

/// A two-mass skate (Kooijman et al. 2011): wheelbase 1 m, no trail, wheels of no mass, radius or
/// spin, a 10 kg rear mass and a front mass, both points.
fn skate(xb: f64, zb: f64, xh: f64, zh: f64, mh: f64, lam: f64) -> [f64; 26] {
    let mut b = Benchmark::from_array([0.0; 26]);
    b.w = 1.0;
    b.g = 9.81;
    b.lam = lam;
    b.xB = xb;
    b.zB = zb;
    b.mB = 10.0;
    b.xH = xh;
    b.zH = zh;
    b.mH = mh;
    b.to_array()
}

#[test]
fn the_oracle_reproduces_the_benchmark_matrices() {
    let r = reference("benchmark.toml");
    let hp = &r["computed_hp"];
    let got = crate::oracle::matrices_f64(&Benchmark::meijaard2007().to_array());
    for (name, m) in ["M0", "C1", "K0", "K2"].iter().zip(got) {
        for i in 0..2 {
            for j in 0..2 {
                let want = num(&hp[*name][i][j]);
                // The reference is from the exact parameters (λ = π/10), the oracle from their f64s.
                assert!(
                    (m[i][j] - want).abs() <= 1e-14 * (1.0 + want.abs()),
                    "{name}[{i}][{j}]: {} vs {want}",
                    m[i][j]
                );
            }
        }
    }
}

#[test]
fn skates_with_a_capsize_eigenvalue_exactly_zero_are_neutral() {
    let mut rng = Rng(0x5eed_0001);
    let mut seen = Seen::default();
    for _ in 0..300 {
        // λ = 0 and the front frame's mass right above the front contact: SA = 0, so a0 ≡ 0; its
        // inertia keeps the steer from being massless (det M0 > 0).
        let mut p = skate(
            rng.in_(0.0, 1.5),
            rng.in_(-1.2, -0.1),
            1.0,
            rng.in_(-1.2, -0.05),
            rng.in_(0.1, 10.0),
            0.0,
        );
        let mut b = Benchmark::from_array(p);
        b.IHxx = rng.in_(0.01, 0.5);
        b.IHzz = rng.in_(0.01, 0.5);
        p = b.to_array();
        let o = model(&p);
        let m = Matrices::from_benchmark(&Benchmark::from_array(p));
        let cp = CharPoly::new(&m);
        assert!(cp.a4 > 0.0);
        assert_eq!(cp.a0, [0.0; 3], "{p:?}");
        let (intervals, certified) = stability::stable_set(&cp, 0.0, 30.0);
        assert!(intervals.is_empty(), "{p:?}: {intervals:?}");
        assert_eq!(certified, Certified::Neutral, "{p:?}");
        let a = analysis::analyze(&m, 0.0, 30.0, MarginOptions::default());
        assert!(a.margins.max_stability >= 0.0, "{p:?}: {:?}", a.margins);
        assert_eq!(a.margins.stable_width, 0.0);
        for _ in 0..4 {
            compare_conditions(&p, &o, rng.in_(0.05, 30.0), &mut seen);
        }
    }
    assert!(seen.zero >= 1200, "{seen:?}");
}

/// a0 ≡ 0 with a tilted axis and trail, where only exact arithmetic sees the zero: a massless rear
/// (mB = mR = 0, the rear wheel without spin) and the front frame's centre of mass above the front
/// contact (xH = w). Then mT zT = mA zA and mT xT = mA w, so SA + mT zT sin λ = 0 and
/// mT zT SF sin λ + SA ST = −mT zT SR sin λ = 0 for every λ and c: e0 = e2 = e4 = 0.
#[test]
fn a_capsize_eigenvalue_exactly_zero_with_a_tilted_axis_is_neutral() {
    let mut rng = Rng(0x5eed_0007);
    let mut seen = Seen::default();
    let mut cubic_stable = 0;
    for _ in 0..60 {
        let mut b = Benchmark::meijaard2007();
        (b.mB, b.IBxx, b.IBzz, b.IBxz) = (0.0, 0.0, 0.0, 0.0);
        (b.mR, b.IRyy) = (0.0, 0.0);
        b.xH = b.w;
        b.zH = rng.in_(-1.2, -0.3);
        b.mH = rng.in_(1.0, 10.0);
        b.IFyy = rng.in_(0.05, 0.4);
        b.c = rng.in_(-0.05, 0.2);
        b.lam = rng.in_(-20.0, 30.0).to_radians();
        let p = b.to_array();
        let m = Matrices::from_benchmark(&b);
        let cp = CharPoly::new(&m);
        assert!(cp.a4 > 0.0);
        assert_eq!(cp.a0, [0.0; 3], "{p:?}");
        assert!(cp.exact, "{p:?}: the zero needs exact arithmetic");
        let (intervals, certified) = stability::stable_set(&cp, 0.0, 10.0);
        assert!(intervals.is_empty(), "{p:?}: {intervals:?}");
        assert_eq!(certified, Certified::Neutral, "{p:?}");
        let o = model(&p);
        for _ in 0..3 {
            let v = rng.in_(0.05, 10.0);
            compare_conditions(&p, &o, v, &mut seen);
            // The other four conditions hold at some of these speeds: rounded to either side, a0
            // would have made such a design "stable" (or not) there.
            let w = o.hurwitz_signs(v);
            cubic_stable += usize::from(w.iter().filter(|s| **s == Ordering::Greater).count() == 4);
        }
    }
    assert!(seen.zero >= 180, "{seen:?}");
    assert!(
        cubic_stable > 10,
        "only {cubic_stable} speeds with the other conditions positive"
    );
}

#[test]
fn skates_within_ulps_of_a_zero_capsize_eigenvalue() {
    let mut rng = Rng(0x5eed_0002);
    let mut seen = Seen::default();
    let (mut pos, mut neg, mut open) = (0, 0, 0);
    for n in 0..600 {
        let lam = rng.in_(-20.0, 20.0).to_radians();
        let (xb, zb, zh, mh) = (
            rng.in_(0.0, 1.5),
            rng.in_(-1.2, -0.1),
            rng.in_(-1.2, -0.05),
            rng.in_(0.1, 10.0),
        );
        // e0 = −g² SA (SA + mT zT sin λ): SA = mH ((xH − 1) cos λ − zH sin λ) vanishes at
        // xH = 1 + zH tan λ, the second factor at xH = 1 + zH tan λ − mT zT tan λ / mH.
        let zt_mt = zb * 10.0 + zh * mh;
        let xh0 = if n % 2 == 0 {
            1.0 + zh * lam.tan()
        } else {
            1.0 + zh * lam.tan() - zt_mt * lam.tan() / mh
        };
        for k in -3..=3 {
            let p = skate(xb, zb, ulps(xh0, k), zh, mh, lam);
            // The matrices' determinants leave e0's sign open: the cancelled forms or more
            // precision decided it.
            let (m, g) = appendix_a(&p.map(Ball::exact));
            open += usize::from(base_coefficients_of(&m, g)[6].sign().is_none());
            let o = model(&p);
            let v = rng.in_(0.05, 30.0);
            compare_conditions(&p, &o, v, &mut seen);
            match o.hurwitz_signs(v)[3] {
                Ordering::Greater => pos += 1,
                Ordering::Less => neg += 1,
                Ordering::Equal => {}
            }
        }
    }
    // Both signs of a0 occur, on the ulps beside the boundary.
    assert!(pos > 300 && neg > 300, "a0 > 0: {pos}, a0 < 0: {neg}");
    assert!(
        open > 2000,
        "{open} of 4200 with e0 open in double precision"
    );
}

#[test]
fn zero_trail_designs_without_gyroscopic_effects() {
    let mut rng = Rng(0x5eed_0003);
    let mut seen = Seen::default();
    for _ in 0..400 {
        let mut b = Benchmark::meijaard2007();
        b.c = 0.0;
        b.IRyy = 0.0;
        b.IFyy = 0.0;
        b.mH = rng.in_(0.5, 30.0);
        b.xH = rng.in_(0.7, 1.3);
        b.zH = rng.in_(-1.8, -0.3);
        b.lam = rng.in_(-20.0, 20.0).to_radians();
        let p = b.to_array();
        let cp = CharPoly::new(&Matrices::from_benchmark(&b));
        // The cancelled forms: e2 and e4 are exactly zero without spin.
        assert_eq!((cp.a0[1], cp.a0[2]), (0.0, 0.0));
        let o = model(&p);
        let mut speeds = vec![rng.in_(0.05, 10.0), rng.in_(0.05, 10.0)];
        for i in stability::stable_intervals(&cp, 0.0, 10.0) {
            for end in [i.from, i.to] {
                if end > 0.0 && end < 10.0 {
                    speeds.extend((-2..=2).map(|k| ulps(end, k)));
                }
            }
        }
        for v in speeds {
            compare_conditions(&p, &o, v, &mut seen);
        }
    }
    assert!(seen.negative > 500, "{seen:?}");
}

/// Designs around the benchmark bicycle, trail and tilt over JBike6Batch's ranges.
fn around_the_benchmark(rng: &mut Rng) -> Benchmark {
    let mut b = Benchmark::meijaard2007();
    b.c = rng.in_(-0.05, 0.2);
    b.lam = rng.in_(0.0, 40.0).to_radians();
    b.mH = rng.in_(1.0, 10.0);
    b.xH = rng.in_(0.8, 1.1);
    b.zH = rng.in_(-1.0, -0.4);
    b.IFyy = rng.in_(0.0, 0.4);
    b
}

#[test]
fn weave_and_capsize_speeds_to_the_last_ulp() {
    let mut rng = Rng(0x5eed_0004);
    let mut seen = Seen::default();
    let mut ends = 0;
    for _ in 0..1200 {
        let b = around_the_benchmark(&mut rng);
        let p = b.to_array();
        let cp = CharPoly::new(&Matrices::from_benchmark(&b));
        let c = stability::critical_speeds(&cp, 0.0, 10.0);
        let speeds: Vec<f64> = [c.weave, c.capsize]
            .into_iter()
            .flatten()
            .filter(|v| *v > 0.0)
            .flat_map(|v| (-3..=3).map(move |k| ulps(v, k)))
            .collect();
        if speeds.is_empty() {
            continue;
        }
        ends += 1;
        let o = model(&p);
        for v in speeds {
            compare_conditions(&p, &o, v, &mut seen);
        }
    }
    assert!(ends > 600, "{ends}");
    assert!(seen.negative > 1000, "{seen:?}");
}

#[test]
fn a_double_root_at_the_end_of_the_range() {
    let mut rng = Rng(0x5eed_0005);
    let mut seen = Seen::default();
    let mut found = 0;
    for _ in 0..600 {
        let b = around_the_benchmark(&mut rng);
        let p = b.to_array();
        let m = Matrices::from_benchmark(&b);
        let cp = CharPoly::new(&m);
        let Some(d) = stability::double_roots(&cp, 0.0, 10.0).first().copied() else {
            continue;
        };
        found += 1;
        let o = model(&p);
        // The range ends at the double root: the stability there, and the margin's sign.
        compare_conditions(&p, &o, d.speed, &mut seen);
        let a = analysis::analyze(&m, 0.0, d.speed, MarginOptions::default());
        let x = a.margins;
        compare_shifted(&p, &o, x.max_stability_speed, 0.0, &mut seen);
        // max_stability's sign is the stable set's.
        assert_eq!(
            x.max_stability < 0.0,
            !a.stable_intervals.is_empty(),
            "{p:?}: {x:?} {:?}",
            a.stable_intervals
        );
        if x.max_stability_kind == ExtremeKind::DoubleRoot || x.max_stability_speed == d.speed {
            for k in [-1e-9, 1e-9] {
                let sigma = x.max_stability + k * (1.0 + x.max_stability.abs());
                compare_shifted(&p, &o, x.max_stability_speed, sigma, &mut seen);
            }
        }
    }
    assert!(found > 300, "{found}");
}

#[test]
fn kinks_where_two_branches_have_equal_real_parts() {
    let mut rng = Rng(0x5eed_0006);
    let mut seen = Seen::default();
    let mut kinks = 0;
    // The benchmark bicycle's own: the weave pair's real part meets the capsize root at 4.72 m/s.
    let mut designs = vec![Benchmark::meijaard2007()];
    designs.extend((0..600).map(|_| around_the_benchmark(&mut rng)));
    for b in designs {
        let p = b.to_array();
        let m = Matrices::from_benchmark(&b);
        let cp = CharPoly::new(&m);
        let d = stability::double_roots(&cp, 0.0, 10.0);
        let x = stability::max_stability(&cp, 0.0, 10.0, &d);
        if x.kind != ExtremeKind::Kink {
            continue;
        }
        kinks += 1;
        let o = model(&p);
        // At the kink, σ on the ulps around max_stability and a little beyond: every eigenvalue
        // is below σ exactly when σ is above the exact value there.
        for k in [-64, -2, -1, 0, 1, 2, 64] {
            compare_shifted(&p, &o, x.speed, ulps(x.value, k), &mut seen);
        }
    }
    assert!(kinks > 100, "{kinks}");
    assert!(seen.negative > 100, "{seen:?}");
}
