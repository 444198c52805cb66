//! The labelled eigenvalues of an evenly spaced speed list, block by block, in bounded memory: the
//! same values and labels as [`labelled_table`] over the whole list, in batches.
//!
//! Labels are carried by continuation from one reference speed, in the order of |v| ([`Order`]), up
//! to the highest speed and down to the lowest. The list is cut into blocks of consecutive positions
//! in that order. A block's eigenvalues, and for each step the best matching and whether it holds
//! whatever the labels ([`super::clear_for_any_labels`]), need no labels: the workers compute them
//! in parallel. Labelling a block is then a cheap sequential pass from the labels of its neighbour
//! towards the reference (a *checkpoint*: the last state of that block), which repeats
//! [`super::carry_rec`] exactly where a step is ambiguous. The checkpoints (a few numbers per block)
//! are the only state kept; a block labelled before its neighbours are delivered (the part of the
//! list below the reference, delivered in index order after it was walked down from the reference)
//! is computed again from its checkpoint.
//!
//! Two deliveries: [`LabelStream::in_order`], batches in index order (for sequential writers), and
//! [`LabelStream::in_any_order`], runs of consecutive indices in the order labelling reaches them
//! (each block once, for writers that place rows themselves). Either way `make` runs in the workers
//! and `consume` on the caller's thread, in delivery order, while the next blocks are computed.
//!
//! A list whose speeds repeat (a step below the rounding of the speeds) is labelled whole by
//! [`labelled_table`], as before, and then delivered the same way.

use std::collections::HashMap;
use std::sync::mpsc;

use rayon::prelude::*;

use super::order::{Order, Speeds};
use super::{
    C64, LabelledEigenvalues, Mode, arrange, carry_rec, clear_step, eigenvalues, labelled_table,
    one_pair, permuted, reference_labels,
};
use crate::charpoly::CharPoly;
use crate::linear::Matrices;

/// Speeds per block unless [`LabelStream::with_block`] says otherwise.
pub const BLOCK: u64 = 2048;

/// The eigenvalues at a position with their labels, unarranged: what the next step carries on.
#[derive(Debug, Clone, Copy)]
struct State {
    /// |v| (m/s).
    speed: f64,
    values: [C64; 4],
    modes: [Mode; 4],
}

/// The step into a position from its neighbour towards the reference.
#[derive(Debug, Clone, Copy)]
struct Step {
    /// The best matching's index in `PERMS`.
    best: u8,
    /// Whether the best matching holds whatever the labels.
    clear: bool,
}

/// A block's positions with what needs no labels.
struct Pre {
    j: usize,
    p0: u64,
    index: Vec<u64>,
    /// The speeds, signed (m/s).
    v: Vec<f64>,
    /// |v| (m/s).
    speed: Vec<f64>,
    values: Vec<[C64; 4]>,
    step: Vec<Step>,
}

/// A labelled block.
struct Folded {
    pre: Pre,
    modes: Vec<[Mode; 4]>,
}

/// The blocks of a list, the reference and the checkpoints found so far.
struct Blocks {
    cp: CharPoly,
    order: Order,
    block: u64,
    nb: usize,
    /// The reference position and its block.
    r: u64,
    rb: usize,
    reference: State,
    /// `up[t]`: the state at the last position of block `rb + t`; `down[t]`: at the first of `rb − t`.
    up: Vec<State>,
    down: Vec<State>,
    /// Blocks computed at once by each parallel step.
    window: usize,
}

/// The labelled eigenvalues of an evenly spaced speed list, to be delivered in batches.
pub struct LabelStream {
    m: Matrices,
    speeds: Speeds,
    block: u64,
    /// `None` for a list the merge cannot order (repeated speeds).
    start: Option<(Order, u64, State)>,
}

impl LabelStream {
    /// The stream of the bicycle `m` at `speeds`. Finds the reference speed (computing eigenvalues
    /// outwards from the middle of the range until one has exactly one complex pair).
    pub fn new(m: &Matrices, speeds: Speeds) -> LabelStream {
        let cp = CharPoly::new(m);
        let start = (speeds.count > 0)
            .then(|| Order::new(speeds))
            .flatten()
            .map(|order| {
                let (r, values) = find_reference(&cp, &order);
                let state = State {
                    speed: order.at(r).1,
                    values,
                    modes: reference_labels(&values),
                };
                (order, r, state)
            });
        LabelStream {
            m: *m,
            speeds,
            block: BLOCK,
            start,
        }
    }

    /// Speeds per block and per batch (at least 1).
    pub fn with_block(mut self, block: u64) -> LabelStream {
        self.block = block.max(1);
        self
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
        self.deliver(true, make, consume)
    }

    /// Delivers every row once, in runs of consecutive indices (at most the block size) in the order
    /// the labels reach them: `make(first, rows)` in the workers, `consume(first, made)` on this
    /// thread. For writers that put each row in its place; cheaper than [`Self::in_order`], which
    /// labels the speeds below the reference twice.
    ///
    /// # Errors
    ///
    /// The first error of `consume`.
    pub fn in_any_order<T: Send, E>(
        self,
        make: impl Fn(u64, &[LabelledEigenvalues]) -> T + Sync,
        consume: impl FnMut(u64, T) -> Result<(), E>,
    ) -> Result<(), E> {
        self.deliver(false, make, consume)
    }

    fn deliver<T: Send, E>(
        self,
        in_order: bool,
        make: impl Fn(u64, &[LabelledEigenvalues]) -> T + Sync,
        consume: impl FnMut(u64, T) -> Result<(), E>,
    ) -> Result<(), E> {
        let window = 2 * rayon::current_num_threads().max(1);
        let block = self.block;
        let make = &make;
        let produce = move |send: &dyn Fn(Vec<(u64, T)>) -> bool| match self.start {
            None => whole(&self.m, self.speeds, block, window, make, send),
            Some((order, r, reference)) => {
                let mut b = Blocks::new(CharPoly::new(&self.m), order, block, r, reference);
                b.window = window;
                if in_order {
                    b.in_order(make, send);
                } else {
                    b.in_any_order(make, send);
                }
            }
        };
        pipeline(produce, consume)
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

/// The whole table of a list that the merge cannot order, delivered in index order.
fn whole<T: Send>(
    m: &Matrices,
    speeds: Speeds,
    block: u64,
    window: usize,
    make: &(impl Fn(u64, &[LabelledEigenvalues]) -> T + Sync),
    send: &dyn Fn(Vec<(u64, T)>) -> bool,
) {
    let table = labelled_table(m, &speeds.to_vec());
    let batches: Vec<&[LabelledEigenvalues]> = table.chunks(block as usize).collect();
    for (w, group) in batches.chunks(window).enumerate() {
        let first = (w * window) as u64 * block;
        let items = group
            .par_iter()
            .enumerate()
            .map(|(k, rows)| {
                let i = first + k as u64 * block;
                (i, make(i, rows))
            })
            .collect();
        if !send(items) {
            return;
        }
    }
}

/// The reference position of [`super::label_speeds`] and its eigenvalues: among the positions with
/// exactly one complex pair, the one nearest the middle of the range of |v| (the first on ties),
/// else the last. Positions are tried in order of (distance, position), a growing batch at a time.
fn find_reference(cp: &CharPoly, order: &Order) -> (u64, [C64; 4]) {
    let n = order.len();
    let (lo, hi) = (order.at(0).1, order.at(n - 1).1);
    let centre = 0.5 * (lo + hi);
    let dist = |p: u64| (order.at(p).1 - centre).abs();
    // Below `m` the speeds are under the centre (their distance falls with position), from `m` on
    // they are not (it rises).
    let m = {
        let (mut a, mut b) = (0, n);
        while a < b {
            let mid = a + (b - a) / 2;
            if order.at(mid).1 < centre {
                a = mid + 1;
            } else {
                b = mid;
            }
        }
        a
    };
    let (mut left, mut right) = (m, m);
    let mut next_candidates = |count: usize| -> Vec<u64> {
        let mut out = Vec::new();
        while out.len() < count && (left > 0 || right < n) {
            let dl = (left > 0).then(|| dist(left - 1));
            let dr = (right < n).then(|| dist(right));
            match (dl, dr) {
                (Some(dl), dr) if dr.is_none_or(|dr| dl <= dr) => {
                    // The left run of this distance, lowest position first.
                    let mut q = left - 1;
                    while q > 0 && dist(q - 1) == dl {
                        q -= 1;
                    }
                    out.extend(q..left);
                    left = q;
                }
                _ => {
                    out.push(right);
                    right += 1;
                }
            }
        }
        out
    };
    let mut count = 1;
    loop {
        let batch = next_candidates(count);
        if batch.is_empty() {
            break;
        }
        let found: Vec<Option<[C64; 4]>> = batch
            .par_iter()
            .map(|&p| {
                let e = eigenvalues(cp, order.at(p).1);
                one_pair(&e).then_some(e)
            })
            .collect();
        if let Some(k) = found.iter().position(Option::is_some) {
            return (batch[k], found[k].expect("found"));
        }
        count = (count * 4).min(1 << 14);
    }
    (n - 1, eigenvalues(cp, hi))
}

impl Blocks {
    fn new(cp: CharPoly, order: Order, block: u64, r: u64, reference: State) -> Blocks {
        Blocks {
            cp,
            order,
            block,
            nb: order.len().div_ceil(block) as usize,
            r,
            rb: (r / block) as usize,
            reference,
            up: Vec::new(),
            down: Vec::new(),
            window: 2,
        }
    }

    fn range(&self, j: usize) -> (u64, u64) {
        let p0 = j as u64 * self.block;
        (p0, (p0 + self.block).min(self.order.len()))
    }

    /// The neighbour a position's labels come from (towards the reference), if any.
    fn pred(&self, p: u64) -> Option<u64> {
        use std::cmp::Ordering::*;
        match p.cmp(&self.r) {
            Greater => Some(p - 1),
            Less => Some(p + 1),
            Equal => None,
        }
    }

    /// Block `j`'s eigenvalues and steps (no labels needed).
    fn pre(&self, j: usize) -> Pre {
        let (p0, p1) = self.range(j);
        let (index, v): (Vec<u64>, Vec<f64>) = self.order.walk_signed(p0, p1).unzip();
        let speed: Vec<f64> = v.iter().map(|v| v.abs()).collect();
        let values: Vec<[C64; 4]> = speed.iter().map(|&s| eigenvalues(&self.cp, s)).collect();
        let step = (p0..p1)
            .map(|p| {
                let Some(q) = self.pred(p) else {
                    return Step {
                        best: 0,
                        clear: true,
                    };
                };
                let (sq, prev) = if (p0..p1).contains(&q) {
                    (speed[(q - p0) as usize], values[(q - p0) as usize])
                } else {
                    let sq = self.order.at(q).1;
                    (sq, eigenvalues(&self.cp, sq))
                };
                let t = (p - p0) as usize;
                let (best, clear) = clear_step(&prev, &values[t], sq, speed[t]);
                Step {
                    best: best as u8,
                    clear,
                }
            })
            .collect();
        Pre {
            j,
            p0,
            index,
            v,
            speed,
            values,
            step,
        }
    }

    /// The state at local position `t` of `pre`, from the state of its neighbour.
    fn advance(&self, pre: &Pre, from: &State, t: usize) -> State {
        let (speed, values, step) = (pre.speed[t], pre.values[t], pre.step[t]);
        let modes = if step.clear {
            permuted(step.best as usize, &from.modes)
        } else {
            carry_rec(
                &self.cp,
                from.speed,
                from.values,
                from.modes,
                speed,
                values,
                0,
            )
            .1
        };
        State {
            speed,
            values,
            modes,
        }
    }

    /// The checkpoint block `j` starts from: `Some(None)` for the reference's block, `None` where it
    /// is not known yet.
    fn incoming(&self, j: usize) -> Option<Option<State>> {
        use std::cmp::Ordering::*;
        match j.cmp(&self.rb) {
            Equal => Some(None),
            Greater => self.up.get(j - self.rb - 1).copied().map(Some),
            Less => self.down.get(self.rb - j - 1).copied().map(Some),
        }
    }

    /// Labels a block from its checkpoint, keeping the checkpoints it yields if they are new.
    fn fold(&mut self, pre: Pre) -> Folded {
        let incoming = self.incoming(pre.j).expect("the checkpoint was walked to");
        let len = pre.values.len();
        let mut modes = vec![[Mode::Castor; 4]; len];
        let run = |st: State, ts: &mut dyn Iterator<Item = usize>, modes: &mut [[Mode; 4]]| {
            let mut st = st;
            for t in ts {
                st = self.advance(&pre, &st, t);
                modes[t] = st.modes;
            }
            st
        };
        let (mut up, mut down) = (None, None);
        match incoming {
            None => {
                let tr = (self.r - pre.p0) as usize;
                modes[tr] = self.reference.modes;
                up = Some(run(self.reference, &mut (tr + 1..len), &mut modes));
                down = Some(run(self.reference, &mut (0..tr).rev(), &mut modes));
            }
            Some(st) if pre.j > self.rb => up = Some(run(st, &mut (0..len), &mut modes)),
            Some(st) => down = Some(run(st, &mut (0..len).rev(), &mut modes)),
        }
        let j = pre.j;
        if let Some(st) = up
            && j >= self.rb
            && self.up.len() == j - self.rb
        {
            self.up.push(st);
        }
        if let Some(st) = down
            && j <= self.rb
            && self.down.len() == self.rb - j
        {
            self.down.push(st);
        }
        Folded { pre, modes }
    }

    /// Walks (labels and drops) the blocks between the last checkpoint and block `j`.
    fn walk_to(&mut self, j: usize) {
        while self.incoming(j).is_none() {
            let todo: Vec<usize> = if j > self.rb {
                let next = self.rb + self.up.len();
                (next..j.min(next + self.window)).collect()
            } else {
                let next = self.rb - self.down.len();
                (j + 1..=next).rev().take(self.window).collect()
            };
            let pres: Vec<Pre> = todo.par_iter().map(|&k| self.pre(k)).collect();
            for pre in pres {
                self.fold(pre);
            }
        }
    }

    /// Labels the blocks `js` (distinct), walking to their checkpoints where needed.
    fn fold_blocks(&mut self, js: &[usize]) -> Vec<Folded> {
        let mut js = js.to_vec();
        // Chain order: the reference's block, the blocks above it rising, those below falling.
        let rb = self.rb;
        js.sort_by_key(|&j| (j != rb, j < rb, j.abs_diff(rb)));
        let pres: Vec<Pre> = js.par_iter().map(|&j| self.pre(j)).collect();
        let mut out = Vec::with_capacity(pres.len());
        for pre in pres {
            self.walk_to(pre.j);
            out.push(self.fold(pre));
        }
        out
    }

    /// The arranged row of local position `t` of a labelled block.
    fn row(&self, f: &Folded, t: usize) -> LabelledEigenvalues {
        let v = f.pre.v[t];
        let values = f.pre.values[t];
        if v < 0.0 {
            arrange(v, values.map(|z| -z), f.modes[t])
        } else {
            arrange(v, values, f.modes[t])
        }
    }

    /// The runs of consecutive indices of a labelled block (its negative speeds, then the others),
    /// each in index order.
    fn runs(&self, f: &Folded) -> Vec<(u64, Vec<LabelledEigenvalues>)> {
        let neg = self.order.neg;
        let index = &f.pre.index;
        let (mut a, mut b) = (Vec::new(), Vec::with_capacity(index.len()));
        for (t, &i) in index.iter().enumerate() {
            if i < neg {
                a.push(self.row(f, t));
            } else {
                b.push(self.row(f, t));
            }
        }
        // The negative speeds come in falling index order, interleaved with the others.
        a.reverse();
        let first_b = index.iter().copied().find(|&i| i >= neg);
        let last_a = index.iter().copied().rfind(|&i| i < neg);
        [(last_a, a), (first_b, b)]
            .into_iter()
            .filter_map(|(first, rows)| Some((first?, rows)))
            .collect()
    }

    fn in_any_order<T: Send>(
        &mut self,
        make: &(impl Fn(u64, &[LabelledEigenvalues]) -> T + Sync),
        send: &dyn Fn(Vec<(u64, T)>) -> bool,
    ) {
        let rb = self.rb;
        let chain: Vec<usize> = (rb..self.nb).chain((0..rb).rev()).collect();
        for js in chain.chunks(self.window) {
            let folded = self.fold_blocks(js);
            let this = &*self;
            let items: Vec<Vec<(u64, T)>> = folded
                .par_iter()
                .map(|f| {
                    this.runs(f)
                        .into_iter()
                        .map(|(first, rows)| (first, make(first, &rows)))
                        .collect()
                })
                .collect();
            if !send(items.into_iter().flatten().collect()) {
                return;
            }
        }
    }

    fn in_order<T: Send>(
        &mut self,
        make: &(impl Fn(u64, &[LabelledEigenvalues]) -> T + Sync),
        send: &dyn Fn(Vec<(u64, T)>) -> bool,
    ) {
        let (n, neg, block) = (self.order.len(), self.order.neg, self.block);
        // Batches of consecutive indices, cut at the block size and where the speeds turn positive.
        let mut cuts: Vec<u64> = (0..n).step_by(block as usize).chain([neg, n]).collect();
        cuts.sort_unstable();
        cuts.dedup();
        let batches: Vec<(u64, u64)> = cuts.windows(2).map(|w| (w[0], w[1])).collect();
        let mut cache: HashMap<usize, Folded> = HashMap::new();
        for group in batches.chunks(self.window) {
            // The blocks holding the positions of each batch: a batch's positions are in one run
            // between those of its ends.
            let mut need: Vec<usize> = Vec::new();
            for &(i0, i1) in group {
                let (a, b) = (self.order.position(i0), self.order.position(i1 - 1));
                let (lo, hi) = (a.min(b) / block, a.max(b) / block);
                need.extend(lo as usize..=hi as usize);
            }
            need.sort_unstable();
            need.dedup();
            cache.retain(|j, _| need.contains(j));
            let missing: Vec<usize> = need
                .iter()
                .copied()
                .filter(|j| !cache.contains_key(j))
                .collect();
            for f in self.fold_blocks(&missing) {
                cache.insert(f.pre.j, f);
            }
            let this = &*self;
            let cache = &cache;
            let items: Vec<(u64, T)> = group
                .par_iter()
                .map(|&(i0, i1)| {
                    let rows: Vec<LabelledEigenvalues> = (i0..i1)
                        .map(|i| {
                            let p = this.order.position(i);
                            let f = &cache[&((p / block) as usize)];
                            this.row(f, (p - f.pre.p0) as usize)
                        })
                        .collect();
                    (i0, make(i0, &rows))
                })
                .collect();
            if !send(items) {
                return;
            }
        }
    }
}

#[cfg(test)]
mod tests;
