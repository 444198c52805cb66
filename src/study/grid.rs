//! The values of one axis of a study, computed from their index, never accumulated.
//!
//! - `values`: given explicitly;
//! - `linspace = { from, to, count }`: `from + i (to − from)/(count − 1)`, the last exactly `to`;
//! - `logspace = { from, to, count }`: `from (to/from)^(i/(count − 1))`, evenly spaced in log between the
//!   values `from` and `to` (not exponents: numpy's `geomspace`), the last exactly `to`;
//! - `range = { from, to, step }`: `from + i step` while it does not pass `to` (with a relative tolerance
//!   of 1e-9 of a step, so that `to` is reached despite rounding), the last exactly `to` when reached.
//!
//! An axis varying several parameters together holds one such generator per parameter, with one count.

/// How the values of an axis are generated, for `k` parameters varied together.
#[derive(Debug, Clone, PartialEq)]
pub enum Grid {
    /// Explicit values, row-major: the value of parameter `j` at step `i` is `values[i * k + j]`.
    Values {
        /// Number of parameters.
        k: usize,
        /// The values, `k` per step.
        values: Vec<f64>,
    },
    /// Evenly spaced from `from` to `to` (one entry per parameter), `n` values.
    Linspace {
        /// First values.
        from: Vec<f64>,
        /// Last values.
        to: Vec<f64>,
        /// Number of values (≥ 2).
        n: u64,
    },
    /// Evenly spaced in log from `from` to `to` (same sign, nonzero), `n` values.
    Logspace {
        /// First values.
        from: Vec<f64>,
        /// Last values.
        to: Vec<f64>,
        /// Number of values (≥ 2).
        n: u64,
    },
    /// `from + i step` for `i < n`; the last value is `last`.
    Range {
        /// First values.
        from: Vec<f64>,
        /// Steps (nonzero, towards `to`).
        step: Vec<f64>,
        /// Last values: exactly `to` when the range reaches it, else `from + (n − 1) step`.
        last: Vec<f64>,
        /// Number of values (≥ 1).
        n: u64,
    },
}

impl Grid {
    /// The number of values.
    pub fn len(&self) -> u64 {
        match self {
            Grid::Values { k, values } => (values.len() / (*k).max(1)) as u64,
            Grid::Linspace { n, .. } | Grid::Logspace { n, .. } | Grid::Range { n, .. } => *n,
        }
    }

    /// Whether the grid has no values (never, for a grid of a loaded study).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The value of parameter `j` at step `i` (`i < len`).
    #[inline]
    pub fn value(&self, j: usize, i: u64) -> f64 {
        match self {
            Grid::Values { k, values } => values[i as usize * *k + j],
            Grid::Linspace { from, to, n } => crate::grid::linspace_at(from[j], to[j], i, *n),
            Grid::Logspace { from, to, n } => {
                if i + 1 == *n {
                    to[j]
                } else {
                    from[j] * (to[j] / from[j]).powf(i as f64 / (*n - 1) as f64)
                }
            }
            Grid::Range {
                from,
                step,
                last,
                n,
            } => {
                if i + 1 == *n {
                    last[j]
                } else {
                    from[j] + i as f64 * step[j]
                }
            }
        }
    }

    /// The kind as written in study files.
    pub fn kind(&self) -> &'static str {
        match self {
            Grid::Values { .. } => "values",
            Grid::Linspace { .. } => "linspace",
            Grid::Logspace { .. } => "logspace",
            Grid::Range { .. } => "range",
        }
    }
}

/// The number of values of `range = { from, to, step }` and whether it reaches `to`; `None` when the
/// range is empty (`step` away from `to`, or `from = to`) or `step` is zero.
pub fn range_count(from: f64, to: f64, step: f64) -> Option<(f64, bool)> {
    if step == 0.0 || from == to {
        return None;
    }
    let q = (to - from) / step;
    if q.is_nan() || q <= 0.0 || q.is_infinite() {
        return None;
    }
    let r = q.round();
    if (q - r).abs() <= 1e-9 * r.max(1.0) {
        Some((r + 1.0, true))
    } else {
        Some((q.floor() + 1.0, false))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linspace_ends_exactly() {
        let g = Grid::Linspace {
            from: vec![0.9],
            to: vec![1.3],
            n: 21,
        };
        assert_eq!(g.len(), 21);
        assert_eq!(g.value(0, 0), 0.9);
        assert_eq!(g.value(0, 20), 1.3);
        assert_eq!(g.value(0, 10), 0.9 + (1.3 - 0.9) * 10.0 / 20.0);
    }

    #[test]
    fn range_reaches_its_end_despite_rounding() {
        // (0.12 + 0.02) / 0.005 is 28.000000000000004 in binary floating point.
        let (n, hit) = range_count(-0.02, 0.12, 0.005).unwrap();
        assert_eq!((n, hit), (29.0, true));
        assert_eq!(range_count(0.0, 1.0, 0.3), Some((4.0, false)));
        assert_eq!(range_count(1.0, 0.0, -0.25), Some((5.0, true)));
        assert_eq!(range_count(0.0, 1.0, -0.1), None);
        assert_eq!(range_count(0.0, 1.0, 0.0), None);
        assert_eq!(range_count(1.0, 1.0, 0.1), None);
        let g = Grid::Range {
            from: vec![-0.02],
            step: vec![0.005],
            last: vec![0.12],
            n: 29,
        };
        assert_eq!(g.value(0, 28), 0.12);
        assert_eq!(g.value(0, 4), -0.02 + 4.0 * 0.005);
    }

    #[test]
    fn logspace_is_geometric() {
        let g = Grid::Logspace {
            from: vec![0.01],
            to: vec![100.0],
            n: 5,
        };
        assert_eq!(g.value(0, 0), 0.01);
        assert!((g.value(0, 2) - 1.0).abs() < 1e-15);
        assert_eq!(g.value(0, 4), 100.0);
    }

    #[test]
    fn values_are_row_major() {
        let g = Grid::Values {
            k: 2,
            values: vec![0.12, 0.28, 0.0, 0.0],
        };
        assert_eq!(g.len(), 2);
        assert_eq!(g.value(1, 0), 0.28);
        assert_eq!(g.value(0, 1), 0.0);
    }
}
