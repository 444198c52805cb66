//! The order in which labels are carried along an evenly spaced speed list: by |v|, ties (a speed and
//! its mirror image) by index, as [`super::labelled_table`] sorts its speeds, but computed from the
//! index, without sorting or storing the list.
//!
//! A list from `from` to `to` is the negative speeds `A` (a prefix of the indices, |v| falling) and the
//! others `B` (|v| rising). Position `p` in the order is the `p`-th of the merge of `A` taken from its
//! end and `B` taken from its start; on equal |v| the speed of `A` (the lower index) comes first.

use rayon::prelude::*;

use crate::grid::linspace_at;

/// Evenly spaced speeds: `count` values from `from` to `to` (m/s), as [`linspace_at`] gives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Speeds {
    /// The first speed (m/s).
    pub from: f64,
    /// The last speed (m/s).
    pub to: f64,
    /// How many speeds.
    pub count: u64,
}

impl Speeds {
    /// Speed `i` (m/s).
    #[inline]
    pub fn at(&self, i: u64) -> f64 {
        linspace_at(self.from, self.to, i, self.count)
    }

    /// All the speeds, in index order.
    pub fn to_vec(&self) -> Vec<f64> {
        (0..self.count).map(|i| self.at(i)).collect()
    }
}

/// The speeds of a strictly increasing list in the order of |v|.
#[derive(Debug, Clone, Copy)]
pub(super) struct Order {
    pub(super) speeds: Speeds,
    /// How many speeds are negative (they come first in index order).
    pub(super) neg: u64,
}

impl Order {
    /// The order of `speeds`, or `None` where they are not strictly increasing (a list whose step is
    /// below the rounding of its values repeats some), which the merge cannot order as a sort would.
    pub(super) fn new(speeds: Speeds) -> Option<Order> {
        let n = speeds.count;
        const CHUNK: u64 = 1 << 16;
        let increasing = (0..n.div_ceil(CHUNK) as usize).into_par_iter().all(|c| {
            let (a, b) = (c as u64 * CHUNK, ((c as u64 + 1) * CHUNK + 1).min(n));
            (a + 1..b).all(|i| speeds.at(i - 1) < speeds.at(i))
        });
        if !increasing {
            return None;
        }
        let neg = partition_point(n, |i| speeds.at(i) < 0.0);
        Some(Order { speeds, neg })
    }

    /// The number of speeds.
    pub(super) fn len(&self) -> u64 {
        self.speeds.count
    }

    /// |v| of the `k`-th negative speed from the end (index `neg − 1 − k`).
    #[inline]
    fn abs_a(&self, k: u64) -> f64 {
        self.speeds.at(self.neg - 1 - k).abs()
    }

    /// |v| of the `k`-th other speed (index `neg + k`).
    #[inline]
    fn abs_b(&self, k: u64) -> f64 {
        self.speeds.at(self.neg + k).abs()
    }

    /// How many negative speeds come before position `p`.
    fn split(&self, p: u64) -> u64 {
        let (na, nb) = (self.neg, self.len() - self.neg);
        let (mut lo, mut hi) = (p.saturating_sub(nb), p.min(na));
        // The largest `a` whose last negative speed comes before the first other speed not taken.
        while lo < hi {
            let a = (lo + hi).div_ceil(2);
            let b = p - a;
            if b >= nb || self.abs_a(a - 1) <= self.abs_b(b) {
                lo = a;
            } else {
                hi = a - 1;
            }
        }
        lo
    }

    /// The positions `p0..p1` as (index, |v|), in order.
    pub(super) fn walk(&self, p0: u64, p1: u64) -> impl Iterator<Item = (u64, f64)> + '_ {
        self.walk_signed(p0, p1).map(|(i, v)| (i, v.abs()))
    }

    /// The positions `p0..p1` as (index, v), in order: [`Self::walk`] with the speeds' signs.
    pub(super) fn walk_signed(&self, p0: u64, p1: u64) -> impl Iterator<Item = (u64, f64)> + '_ {
        let mut a = self.split(p0);
        let mut b = p0 - a;
        let (na, nb) = (self.neg, self.len() - self.neg);
        // The next speed of each side (computed once each), while there is one.
        let at = |i: u64| self.speeds.at(i);
        let mut next_a = (a < na).then(|| at(self.neg - 1 - a));
        let mut next_b = (b < nb).then(|| at(self.neg + b));
        (p0..p1).map(move |_| {
            let take_a = match (next_a, next_b) {
                (Some(va), Some(vb)) => va.abs() <= vb.abs(),
                (Some(_), None) => true,
                _ => false,
            };
            if take_a {
                let v = next_a.expect("a negative speed left");
                a += 1;
                next_a = (a < na).then(|| at(self.neg - 1 - a));
                (self.neg - a, v)
            } else {
                let v = next_b.expect("a speed left");
                b += 1;
                next_b = (b < nb).then(|| at(self.neg + b));
                (self.neg + b - 1, v)
            }
        })
    }

    /// The (index, |v|) at position `p`.
    pub(super) fn at(&self, p: u64) -> (u64, f64) {
        self.walk(p, p + 1).next().expect("a position in range")
    }

    /// The position of speed `i`.
    pub(super) fn position(&self, i: u64) -> u64 {
        let nb = self.len() - self.neg;
        if i < self.neg {
            let k = self.neg - 1 - i;
            let x = self.abs_a(k);
            k + partition_point(nb, |b| self.abs_b(b) < x)
        } else {
            let b = i - self.neg;
            let x = self.abs_b(b);
            b + partition_point(self.neg, |a| self.abs_a(a) <= x)
        }
    }
}

/// The first `i` in `0..n` where `pred` turns false (`pred` true then false).
fn partition_point(n: u64, pred: impl Fn(u64) -> bool) -> u64 {
    let (mut lo, mut hi) = (0, n);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if pred(mid) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The order as `labelled_table` makes it: a stable sort of the indices by |v|.
    fn sorted(s: Speeds) -> Vec<u64> {
        let v = s.to_vec();
        let mut idx: Vec<u64> = (0..s.count).collect();
        idx.sort_by(|&i, &j| v[i as usize].abs().total_cmp(&v[j as usize].abs()));
        idx
    }

    #[test]
    fn the_merge_is_the_sort() {
        for (from, to, count) in [
            (0.0, 10.0, 11),
            (-10.0, 10.0, 201),
            (-10.0, 10.0, 200),
            (-3.0, 10.0, 57),
            (-10.0, 0.5, 33),
            (-10.0, -1.0, 10),
            (-10.0, -0.0, 10),
            (-0.0, 4.0, 5),
            (5.0, 5.0, 1),
            (-0.1, 0.1, 2),
            (-7.3, 7.3, 1001),
        ] {
            let s = Speeds { from, to, count };
            let o = Order::new(s).unwrap();
            let want = sorted(s);
            let got: Vec<u64> = o.walk(0, count).map(|(i, _)| i).collect();
            assert_eq!(got, want, "{from}:{to}:{count}");
            for (p, &i) in want.iter().enumerate() {
                assert_eq!(o.position(i), p as u64, "{from}:{to}:{count} index {i}");
                assert_eq!(o.at(p as u64).0, i);
                let tail: Vec<u64> = o.walk(p as u64, count).map(|(i, _)| i).collect();
                assert_eq!(tail, want[p..], "{from}:{to}:{count} from {p}");
            }
        }
    }

    #[test]
    fn repeated_speeds_are_refused() {
        let s = Speeds {
            from: -1.0000000000000002,
            to: -1.0,
            count: 5,
        };
        assert!(s.to_vec().windows(2).any(|w| w[0] == w[1]));
        assert!(Order::new(s).is_none());
        assert!(
            Order::new(Speeds {
                from: 0.0,
                to: 1.0,
                count: 3
            })
            .is_some()
        );
    }
}
