//! The labelled eigenvalues of an evenly spaced speed list, block by block, in bounded memory: the
//! same values and labels as [`labelled_table`](super::labelled_table) over the whole list, in
//! batches.
//!
//! A speed's labels depend on the bicycle and that speed alone ([`LabelMap`], made once for the
//! list's highest speed), so the blocks are computed by the workers independently, a window of them
//! at a time, and delivered in index order: `make` runs in the workers and `consume` on the caller's
//! thread, in index order, while the next blocks are computed. Nothing but the window is held.

use std::sync::mpsc;

use rayon::prelude::*;

use super::{LabelMap, LabelledEigenvalues, labelled_at};
use crate::charpoly::CharPoly;
use crate::grid::linspace_at;
use crate::linear::Matrices;

/// Speeds per block unless [`LabelStream::with_block`] says otherwise.
pub const BLOCK: u64 = 2048;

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

/// The labelled eigenvalues of an evenly spaced speed list, to be delivered in batches.
pub struct LabelStream {
    cp: CharPoly,
    map: LabelMap,
    speeds: Speeds,
    block: u64,
}

impl LabelStream {
    /// The stream of the bicycle `m` at `speeds`.
    pub fn new(m: &Matrices, speeds: Speeds) -> LabelStream {
        let cp = CharPoly::new(m);
        let vmax = if speeds.count == 0 {
            0.0
        } else {
            speeds.from.abs().max(speeds.to.abs())
        };
        LabelStream {
            map: LabelMap::new(&cp, vmax),
            cp,
            speeds,
            block: BLOCK,
        }
    }

    /// Speeds per block and per batch (at least 1).
    pub fn with_block(mut self, block: u64) -> LabelStream {
        self.block = block.max(1);
        self
    }

    /// The length of the label texts ([`super::Mode::as_str`]) of the speeds `first..last`, as
    /// [`LabelMap::label_bytes`] predicts them: exact but within rounding of a double root, where a
    /// speed may take the labels of the interval beyond it (a writer that places the texts checks).
    pub fn predicted_label_bytes(&self, first: u64, last: u64) -> u64 {
        if first >= last {
            return 0;
        }
        let (a, b) = (self.speeds.at(first), self.speeds.at(last - 1));
        let (ja, jb) = (self.map.interval(a.abs()), self.map.interval(b.abs()));
        if ja == jb && (a >= 0.0) == (b >= 0.0) {
            // One sign, so |v| is monotone over the run: all in one interval.
            return (last - first) * self.map.label_bytes(ja);
        }
        (first..last)
            .map(|i| {
                self.map
                    .label_bytes(self.map.interval(self.speeds.at(i).abs()))
            })
            .sum()
    }

    /// Every label the list's speeds can take ([`LabelMap::modes_between`]).
    pub fn modes(&self) -> Vec<super::Mode> {
        let (a, b) = (self.speeds.from, self.speeds.to);
        let (lo, hi) = if self.speeds.count == 0 {
            (0.0, 0.0)
        } else if (a < 0.0) != (b < 0.0) {
            (0.0, a.abs().max(b.abs()))
        } else {
            (a.abs().min(b.abs()), a.abs().max(b.abs()))
        };
        self.map.modes_between(lo, hi)
    }

    /// The speeds per block.
    pub fn block(&self) -> u64 {
        self.block
    }

    /// Delivers the rows in index order: `make(first, rows)` on consecutive batches of at most the
    /// block size (`first` is the index of `rows[0]`), in the workers; `consume(first, made)` in
    /// index order on this thread. Stops at the first error of `consume`.
    ///
    /// # Errors
    ///
    /// The first error of `consume`.
    pub fn in_order<T: Send, E>(
        self,
        make: impl Fn(u64, &[LabelledEigenvalues]) -> T + Sync,
        consume: impl FnMut(u64, T) -> Result<(), E>,
    ) -> Result<(), E> {
        let window = 2 * rayon::current_num_threads().max(1) as u64;
        let (n, block) = (self.speeds.count, self.block);
        let nb = n.div_ceil(block);
        let make = &make;
        let this = &self;
        let produce = move |send: &dyn Fn(Vec<(u64, T)>) -> bool| {
            let mut b0 = 0;
            while b0 < nb {
                let items = (b0..(b0 + window).min(nb))
                    .into_par_iter()
                    .map(|b| {
                        let (first, last) = (b * block, ((b + 1) * block).min(n));
                        let rows: Vec<LabelledEigenvalues> = (first..last)
                            .map(|i| labelled_at(&this.cp, &this.map, this.speeds.at(i)))
                            .collect();
                        (first, make(first, &rows))
                    })
                    .collect();
                if !send(items) {
                    return;
                }
                b0 += window;
            }
        };
        pipeline(produce, consume)
    }

    /// Delivers every row once, in runs of consecutive indices, for writers that put each row in its
    /// place; the same as [`Self::in_order`] now that no speed's labels wait on another's.
    ///
    /// # Errors
    ///
    /// The first error of `consume`.
    pub fn in_any_order<T: Send, E>(
        self,
        make: impl Fn(u64, &[LabelledEigenvalues]) -> T + Sync,
        consume: impl FnMut(u64, T) -> Result<(), E>,
    ) -> Result<(), E> {
        self.in_order(make, consume)
    }
}

/// Runs `produce` on a thread of its own, handing what it sends to `consume` here, in order; at most
/// one batch of items waits between them. An error of `consume` stops both.
fn pipeline<T: Send, E>(
    produce: impl FnOnce(&dyn Fn(Vec<(u64, T)>) -> bool) + Send,
    mut consume: impl FnMut(u64, T) -> Result<(), E>,
) -> Result<(), E> {
    let (tx, rx) = mpsc::sync_channel::<Vec<(u64, T)>>(1);
    std::thread::scope(|s| {
        s.spawn(move || produce(&|items| tx.send(items).is_ok()));
        let result = (|| {
            for items in &rx {
                for (first, t) in items {
                    consume(first, t)?;
                }
            }
            Ok(())
        })();
        // A producer still running finds the channel closed at its next send and stops.
        drop(rx);
        result
    })
}

#[cfg(test)]
mod tests;
