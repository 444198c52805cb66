//! Mode labels are a function of the design and the speed alone.
//!
//! Over random designs (those of the margins test, and as many again zero-trail designs without
//! gyroscopic effects that have two oscillatory pairs somewhere in their range): the labels at the
//! common speeds of grids of 3, 11, 201 and 10 001 speeds, of a shuffled random subset, and of
//! single-speed requests are the same; the two members of a complex pair share a label; a speed and
//! its mirror image share labels; and along the 10 001-speed grid each label follows one branch
//! wherever the branches are apart (an independent nearest-value matching of neighbouring speeds).

use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRng, TestRunner};
use std::collections::HashMap;
use std::sync::Mutex;
use whipple::bike::Benchmark;
use whipple::eigen::{LabelledEigenvalues, Mode, labelled_table};
use whipple::grid::linspace_at;
use whipple::linear::Matrices;

/// Designs with two oscillatory pairs at some speed of their range, and the modes seen.
static SEEN: Mutex<(usize, usize, Vec<Mode>)> = Mutex::new((0, 0, Vec::new()));

fn grid(lo: f64, hi: f64, n: u64) -> Vec<f64> {
    (0..n).map(|i| linspace_at(lo, hi, i, n)).collect()
}

fn labels_by_speed(rows: &[LabelledEigenvalues]) -> HashMap<u64, Vec<(Mode, u64, u64)>> {
    rows.iter()
        .map(|t| {
            let mut l: Vec<(Mode, u64, u64)> = (0..4)
                .map(|k| {
                    (
                        t.modes[k],
                        t.values[k].re.to_bits(),
                        t.values[k].im.to_bits(),
                    )
                })
                .collect();
            l.sort();
            (t.speed.to_bits(), l)
        })
        .collect()
}

fn pairs(t: &LabelledEigenvalues) -> usize {
    t.values.iter().filter(|z| z.im > 0.0).count()
}

fn check(b: &Benchmark, lo: f64, hi: f64, pick: &[usize]) -> Result<(), TestCaseError> {
    let m = Matrices::from_benchmark(b);
    if m.det_m0().is_nan() || m.det_m0() <= 0.0 {
        return Ok(());
    }
    let fine = labelled_table(&m, &grid(lo, hi, 10_001));
    let reference = labels_by_speed(&fine);
    let mut common = 0;
    for n in [3, 11, 201] {
        for (v, l) in labels_by_speed(&labelled_table(&m, &grid(lo, hi, n))) {
            if let Some(want) = reference.get(&v) {
                prop_assert_eq!(want, &l, "{}-speed grid at {} m/s", n, f64::from_bits(v));
                common += 1;
            }
        }
    }
    prop_assert!(common >= 6, "grids share only {common} speeds");
    // A shuffled subset, and single speeds (each with a label map made for it alone).
    let subset: Vec<f64> = pick.iter().map(|&i| fine[i % fine.len()].speed).collect();
    for (v, l) in labels_by_speed(&labelled_table(&m, &subset)) {
        prop_assert_eq!(&reference[&v], &l, "subset at {} m/s", f64::from_bits(v));
    }
    for &v in subset.iter().take(40) {
        let one = labels_by_speed(&labelled_table(&m, &[v]));
        prop_assert_eq!(
            &reference[&v.to_bits()],
            &one[&v.to_bits()],
            "alone at {} m/s",
            v
        );
    }
    for t in &fine {
        // Conjugates share a label.
        for (k, z) in t.values.iter().enumerate() {
            if z.im != 0.0 {
                let partner = t.values.iter().position(|w| *w == z.conj());
                prop_assert!(partner.is_some(), "no exact conjugate at {} m/s", t.speed);
                prop_assert_eq!(
                    t.modes[k],
                    t.modes[partner.unwrap()],
                    "pair at {} m/s",
                    t.speed
                );
            }
        }
        // The mirror image (v = 0 is its own, where the labels cannot be symmetric).
        if t.speed == 0.0 {
            continue;
        }
        let mirror = labelled_table(&m, &[-t.speed])[0];
        let mut a: Vec<(Mode, u64)> = (0..4)
            .map(|k| (t.modes[k], t.values[k].re.to_bits()))
            .collect();
        let mut b: Vec<(Mode, u64)> = (0..4)
            .map(|k| (mirror.modes[k], (-mirror.values[k].re).to_bits()))
            .collect();
        a.sort();
        b.sort();
        prop_assert_eq!(a, b, "mirror of {} m/s", t.speed);
    }
    check_continuity(&fine)?;
    let mut seen = SEEN.lock().unwrap();
    seen.0 += 1;
    seen.1 += usize::from(fine.iter().any(|t| pairs(t) == 2));
    for t in &fine {
        for mode in t.modes {
            if !seen.2.contains(&mode) {
                seen.2.push(mode);
            }
        }
    }
    Ok(())
}

/// Between neighbouring speeds of one sign whose eigenvalues move by less than a quarter of their
/// least separation, each eigenvalue keeps the label of its nearest neighbour at the other speed.
fn check_continuity(rows: &[LabelledEigenvalues]) -> Result<(), TestCaseError> {
    for w in rows.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if (a.speed < 0.0) != (b.speed < 0.0) || a.speed == 0.0 || b.speed == 0.0 {
            continue;
        }
        let sep = |t: &LabelledEigenvalues| {
            let mut d = f64::INFINITY;
            for i in 0..4 {
                for j in i + 1..4 {
                    d = d.min((t.values[i] - t.values[j]).norm());
                }
            }
            d
        };
        let apart = sep(a).min(sep(b));
        let near = |z: whipple::eigen::C64| {
            (0..4)
                .min_by(|&i, &j| {
                    (a.values[i] - z)
                        .norm()
                        .total_cmp(&(a.values[j] - z).norm())
                })
                .unwrap()
        };
        let moved = (0..4)
            .map(|k| (a.values[near(b.values[k])] - b.values[k]).norm())
            .fold(0.0, f64::max);
        if moved.is_nan() || moved >= 0.25 * apart {
            continue;
        }
        for k in 0..4 {
            prop_assert_eq!(
                b.modes[k],
                a.modes[near(b.values[k])],
                "label of {:?} at {} m/s after {:?} at {} m/s",
                b.values[k],
                b.speed,
                a.values,
                a.speed
            );
        }
    }
    Ok(())
}

/// Zero trail, no gyroscopic effect, around the designs of `studies/no-trail-no-gyro.toml`, kept
/// where two oscillatory pairs exist at some speed of 0…10 m/s.
fn two_pair_design() -> impl Strategy<Value = (Benchmark, f64, f64)> {
    (
        (-8.0..2.0f64),
        (1.0..20.0f64),
        (0.9..1.1f64),
        (-1.6..-1.0f64),
    )
        .prop_map(|(lam_deg, m_h, x_h, z_h)| {
            let mut b = Benchmark::meijaard2007();
            (b.c, b.IRyy, b.IFyy, b.lam, b.mH, b.xH, b.zH) =
                (0.0, 0.0, 0.0, lam_deg.to_radians(), m_h, x_h, z_h);
            b
        })
        .prop_filter("two oscillatory pairs somewhere in 0..10 m/s", |b| {
            let m = Matrices::from_benchmark(b);
            labelled_table(&m, &grid(0.0, 10.0, 101))
                .iter()
                .any(|t| pairs(t) == 2)
        })
        .prop_map(|b| (b, 0.0, 10.0))
}

#[test]
fn labels_depend_on_the_speed_alone() {
    let cases: u32 = std::env::var("WHIPPLE_LABEL_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(240);
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases,
            max_shrink_iters: 100,
            max_global_rejects: 100_000,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::deterministic_rng(proptest::test_runner::RngAlgorithm::ChaCha),
    );
    let designs = prop_oneof![3 => crate::margins::design(), 1 => two_pair_design()];
    let pick = proptest::collection::vec(0usize..10_001, 200);
    let result = runner.run(&(designs, pick), |((b, lo, hi), pick)| {
        check(&b, lo, hi, &pick)
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let seen = SEEN.lock().unwrap();
    eprintln!(
        "{} designs checked, {} with two pairs; modes seen: {:?}",
        seen.0, seen.1, seen.2
    );
    assert!(
        seen.0 > cases as usize / 2,
        "only {} designs checked",
        seen.0
    );
    assert!(
        seen.1 >= cases as usize / 5,
        "only {} designs with two pairs",
        seen.1
    );
    assert!(seen.2.contains(&Mode::CapsizeCastor), "{:?}", seen.2);
}

/// The designs of the issue: labels of 3 and 11 speeds agree, and the slow pair of design 77187 of
/// `studies/no-trail-no-gyro.toml` is the capsize-castor pair, its fast one the weave.
#[test]
fn design_77187_keeps_its_labels_on_every_grid() {
    let mut b = Benchmark::meijaard2007();
    (b.c, b.IRyy, b.IFyy, b.lam, b.mH, b.xH, b.zH) =
        (0.0, 0.0, 0.0, (-2f64).to_radians(), 4.0, 1.02, -1.6);
    let m = Matrices::from_benchmark(&b);
    for n in [3, 11, 201] {
        let rows = labelled_table(&m, &grid(0.0, 10.0, n));
        let last = rows.last().unwrap();
        assert_eq!(last.speed, 10.0);
        assert_eq!(
            last.modes,
            [
                Mode::Weave,
                Mode::Weave,
                Mode::CapsizeCastor,
                Mode::CapsizeCastor
            ],
            "{n} speeds: {last:?}"
        );
        assert!((last.values[0].im - 7.346802592386598).abs() < 1e-12);
        assert!((last.values[2].im - 0.2829362749770998).abs() < 1e-12);
    }
}
