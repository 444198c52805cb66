//! Designs whose equations double precision cannot hold: the matrices or the characteristic
//! polynomial overflow (`IBxx = 1e200`, `g = 1e308`), or det M0 cancels to rounding (`mB = 1e23`),
//! with the parameters responsible.

use super::Benchmark;
use crate::charpoly::coefficients_of;
use crate::linear::Matrices;

/// Whether every entry of the matrices `m` and every coefficient of their characteristic polynomial
/// (as `f64` computes them from the matrices) is a finite number.
pub(crate) fn equations_finite(m: &Matrices) -> bool {
    let entries = [m.M0, m.C1, m.K0, m.K2];
    entries.iter().flatten().flatten().all(|x| x.is_finite())
        && coefficients_of(&entries, m.g).iter().all(|x| x.is_finite())
}

/// Whether det M0 of `m` is zero to rounding: its two products cancel to within a few units of
/// rounding of their size, so its sign means nothing.
pub(crate) fn det_cancels(m: &Matrices) -> bool {
    let (a, b) = (m.M0[0][0] * m.M0[1][1], m.M0[0][1] * m.M0[1][0]);
    let size = a.abs() + b.abs();
    size > 0.0 && (a - b).abs() <= 16.0 * f64::EPSILON * size
}

/// The parameters responsible where `fails` holds for `b`: those that, set back to the benchmark
/// bicycle's value alone, make it fail no more (or, where no single one does, the three largest in
/// magnitude), with their values, in Table 1 order.
pub(crate) fn culprits(
    b: &Benchmark,
    fails: impl Fn(&Benchmark) -> bool,
) -> Vec<(&'static str, f64)> {
    let reference = Benchmark::meijaard2007().to_array();
    let values = b.to_array();
    let mut out: Vec<(&'static str, f64)> = (0..Benchmark::COUNT)
        .filter(|&i| values[i] != reference[i])
        .filter(|&i| {
            let mut a = values;
            a[i] = reference[i];
            !fails(&Benchmark::from_array(a))
        })
        .map(|i| (Benchmark::NAMES[i], values[i]))
        .collect();
    if out.is_empty() {
        let mut idx: Vec<usize> = (0..Benchmark::COUNT).collect();
        idx.sort_by(|&i, &j| values[j].abs().total_cmp(&values[i].abs()));
        idx.truncate(3);
        idx.sort_unstable();
        out = idx
            .iter()
            .map(|&i| (Benchmark::NAMES[i], values[i]))
            .collect();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parameter_that_overflows_is_named() {
        let mut b = Benchmark::meijaard2007();
        b.IBxx = 1e200;
        let fails = |b: &Benchmark| !equations_finite(&Matrices::from_benchmark(b));
        assert!(fails(&b));
        assert_eq!(culprits(&b, fails), vec![("IBxx", 1e200)]);
        let mut b = Benchmark::meijaard2007();
        b.g = 1e308;
        assert!(fails(&b));
        assert_eq!(culprits(&b, fails), vec![("g", 1e308)]);
        assert!(!fails(&Benchmark::meijaard2007()));
    }

    #[test]
    fn a_cancelling_det_m0_is_found_and_named() {
        let mut b = Benchmark::meijaard2007();
        b.mB = 1e23;
        let m = Matrices::from_benchmark(&b);
        assert!(det_cancels(&m), "det M0 = {}", m.det_m0());
        let fails = |b: &Benchmark| det_cancels(&Matrices::from_benchmark(b));
        assert_eq!(culprits(&b, fails), vec![("mB", 1e23)]);
        assert!(!det_cancels(&Matrices::from_benchmark(
            &Benchmark::meijaard2007()
        )));
    }
}
