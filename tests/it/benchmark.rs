//! Known answers: the benchmark bicycle of Meijaard, Papadopoulos, Ruina & Schwab (2007).

use crate::support::{list, mat, num, reference, root};
use whipple::bike::{Benchmark, Bike};
use whipple::eigen;
use whipple::linear::Matrices;
use whipple::stability::{self, CharPoly, EndKind};

/// The benchmark bicycle as shipped in `bikes/benchmark.toml`: every number below comes from that file.
fn benchmark_bike() -> Benchmark {
    let bike = Bike::load(root().join("bikes/benchmark.toml")).unwrap();
    assert_eq!(bike.benchmark(), Benchmark::meijaard2007());
    bike.benchmark()
}

#[track_caller]
fn assert_mat(got: [[f64; 2]; 2], want: [[f64; 2]; 2], tol: f64, what: &str) {
    for i in 0..2 {
        for j in 0..2 {
            let d = (got[i][j] - want[i][j]).abs();
            assert!(
                d <= tol,
                "{what}[{i}][{j}]: {} vs {} (diff {d:e})",
                got[i][j],
                want[i][j]
            );
        }
    }
}

#[test]
fn matrices_match_the_paper_and_the_high_precision_values() {
    let r = reference("benchmark.toml");
    let m = Matrices::from_benchmark(&benchmark_bike());
    for (name, got) in [("M0", m.M0), ("C1", m.C1), ("K0", m.K0), ("K2", m.K2)] {
        assert_mat(got, mat(&r["published"]["matrices"][name]), 1e-14, name);
        assert_mat(got, mat(&r["computed_hp"][name]), 1e-14, name);
    }
}

#[test]
fn eigenvalue_table_matches_to_1e12() {
    let r = reference("benchmark.toml");
    let m = Matrices::from_benchmark(&benchmark_bike());
    for (table, tol) in [("computed_hp", 5e-14), ("published", 1e-12)] {
        let t = &r[table]["eigenvalues"];
        let speeds = list(&t["v"]);
        let rows = eigen::labelled_table(&m, &speeds);
        let weave_re = list(&t["weave_re"]);
        let weave_im = list(&t["weave_im"]);
        let capsize = list(&t["capsize"]);
        let castor = list(&t["castering"]);
        for (k, row) in rows.iter().enumerate() {
            let get = |mode: eigen::Mode| -> Vec<eigen::C64> {
                (0..4)
                    .filter(|&i| row.modes[i] == mode)
                    .map(|i| row.values[i])
                    .collect()
            };
            let (w, c, f) = (
                get(eigen::Mode::Weave),
                get(eigen::Mode::Capsize),
                get(eigen::Mode::Castor),
            );
            assert_eq!((w.len(), c.len(), f.len()), (2, 1, 1), "v = {}", speeds[k]);
            if k == 0 {
                let v0 = list(&t["v0_real"]);
                assert!(
                    (f[0].re - v0[0]).abs() < tol && (c[0].re - v0[1]).abs() < tol,
                    "{row:?}"
                );
                assert!(
                    (w[1].re - v0[2]).abs() < tol && (w[0].re - v0[3]).abs() < tol,
                    "{row:?}"
                );
                continue;
            }
            assert!(
                (w[0].re - weave_re[k]).abs() < tol,
                "{table} weave re v={}: {:?}",
                speeds[k],
                w[0]
            );
            assert!(
                (w[0].im - weave_im[k]).abs() < tol,
                "{table} weave im v={}: {:?}",
                speeds[k],
                w[0]
            );
            assert_eq!(w[1], w[0].conj());
            assert!(
                (c[0].re - capsize[k]).abs() < tol && c[0].im == 0.0,
                "{table} capsize v={}: {:?}",
                speeds[k],
                c[0]
            );
            assert!(
                (f[0].re - castor[k]).abs() < tol && f[0].im == 0.0,
                "{table} castor v={}: {:?}",
                speeds[k],
                f[0]
            );
        }
    }
}

#[test]
fn critical_and_bifurcation_speeds_match_to_1e12() {
    let r = reference("benchmark.toml");
    let hp = &r["computed_hp"]["characteristic_speeds"];
    let published = &r["published"]["characteristic_speeds"];
    let m = Matrices::from_benchmark(&benchmark_bike());
    let cp = CharPoly::new(&m);
    let crit = stability::critical_speeds(&cp, 0.0, 10.0);
    let (vw, vc) = (crit.weave.unwrap(), crit.capsize.unwrap());
    for (got, key) in [(vw, "v_w"), (vc, "v_c")] {
        assert!(
            (got - num(&hp[key])).abs() < 1e-12,
            "{key}: {got} vs {}",
            num(&hp[key])
        );
        assert!((got - num(&published[key])).abs() < 1e-12, "{key}: {got}");
    }
    let iv = stability::stable_intervals(&cp, 0.0, 10.0);
    assert_eq!(iv.len(), 1);
    assert_eq!(
        (iv[0].from_kind, iv[0].to_kind),
        (EndKind::Weave, EndKind::Capsize)
    );
    let omega = stability::weave_frequency(&cp, vw);
    assert!(
        (omega - num(&hp["weave_omega_at_v_w"])).abs() < 1e-12,
        "omega {omega}"
    );

    let d = stability::double_roots(&cp, 0.0, 10.0);
    assert_eq!(d.len(), 1, "{d:?}");
    assert!((d[0].speed - num(&hp["v_d"])).abs() < 1e-12, "{:?}", d[0]);
    assert!(
        (d[0].eigenvalue - num(&hp["lambda_at_v_d"])).abs() < 1e-12,
        "{:?}",
        d[0]
    );
    assert!((d[0].speed - num(&published["v_d"])).abs() < 1e-12);
}
