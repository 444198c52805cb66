//! Evenly spaced values: the one formula behind every speed list (`whipple eig --speeds`, `plot eig`,
//! a study's eigenvalue speeds, the margin scan) and every `linspace` axis.
//!
//! Value `i` of `n` from `from` to `to` is `from + (to − from) i/(n − 1)`, computed from its index
//! alone (no accumulated step), the last exactly `to`, and a single value is `from`.

/// Value `i` (`0 ≤ i < n`) of `n` evenly spaced values from `from` to `to`.
#[inline]
pub fn linspace_at(from: f64, to: f64, i: u64, n: u64) -> f64 {
    if n <= 1 || i == 0 {
        from
    } else if i + 1 == n {
        to
    } else if (to - from).is_finite() {
        from + (to - from) * i as f64 / (n - 1) as f64
    } else {
        // A span wider than the largest double (-1e308 to 1e308): the weighted mean, which cannot
        // overflow between two finite ends.
        let t = i as f64 / (n - 1) as f64;
        from * (1.0 - t) + to * t
    }
}

/// `n` evenly spaced values from `from` to `to` (see [`linspace_at`]).
pub fn linspace(from: f64, to: f64, n: usize) -> Vec<f64> {
    (0..n as u64)
        .map(|i| linspace_at(from, to, i, n as u64))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_are_exact_and_values_come_from_their_index() {
        let v = linspace(0.1, 0.7, 7);
        assert_eq!(v.len(), 7);
        assert_eq!(v[0], 0.1);
        assert_eq!(v[6], 0.7);
        assert_eq!(v[3], 0.1 + 0.6 * 3.0 / 6.0);
        assert_eq!(linspace(5.0, 9.0, 1), vec![5.0]);
        assert!(linspace(0.0, 1.0, 0).is_empty());
        assert_eq!(linspace_at(-10.0, 10.0, 100, 201), 0.0);
        // A span that overflows: finite values, the middle one 0.
        let wide = linspace(-1e308, 1e308, 5);
        assert_eq!(wide, vec![-1e308, -5e307, 0.0, 5e307, 1e308]);
    }
}
