//! `[search]`: Nelder–Mead refinements of the best designs of a finished sample or grid.
//!
//! The search moves in the unit cube of the study's continuous axes: each sampled axis and each
//! `linspace`, `logspace` or `range` grid axis is one coordinate y in [0, 1], mapped to its
//! parameters' values linearly (`uniform`, `linspace`, `range`) or in the logarithm (`loguniform`,
//! `logspace`), between the axis's ends; a `values` axis keeps the start design's value. A point
//! outside the cube, an invalid or excluded design, one whose objective has no value (no weave
//! speed, say), or one without the margin `min_stability` at any speed (certified: see
//! [`stable_enough`]) costs +∞, so the best point of a simplex is always a design of the space that
//! a person could build. The starts are the `starts` best designs of the designs table (ties by
//! index) that have the margin, each refined on its own
//! by argmin's Nelder–Mead (initial simplex: the start and a step of 0.05 along each coordinate,
//! inward at an end) until the standard deviation of its simplex's values is below `tolerance` or
//! `budget` evaluations are spent. The starts run in parallel, each sequentially: the result does not
//! depend on the thread count.
//!
//! The trace keeps, per start, the start design (step 0, status `start`), each iteration that
//! improved its best point (`improved`) and the last (`converged` or `budget`): the objective of its
//! rows never gets worse. The distinct optima (their coordinates more than 0.01 apart in the cube: 1 % of an axis)
//! are ranked, best first.

use std::cell::Cell;
use std::collections::BinaryHeap;
use std::path::Path;

use argmin::core::{CostFunction, Error as ArgminError, IterState, Problem, Solver, State};
use argmin::solver::neldermead::NelderMead;
use rayon::prelude::*;

use crate::analysis::{AnalysisSpec, Record, ResultColumn, Status};
use crate::bike::Bike;
use crate::linear::Matrices;
use crate::output::TableError;
use crate::stability::{CharPoly, Decider};
use crate::study::{Direction, Grid, SearchSpec, Study};

/// The step of the initial simplex along each coordinate of the unit cube.
const SIMPLEX_STEP: f64 = 0.05;

/// Two optima closer than this in every coordinate of the unit cube (1 % of each axis) are one.
const DISTINCT: f64 = 1e-2;

/// One coordinate of the search: a continuous axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Its parameters' places in the study's column order ([`Study::params`]).
    pub columns: Vec<usize>,
    /// Their values at y = 0.
    pub from: Vec<f64>,
    /// Their values at y = 1.
    pub to: Vec<f64>,
    /// Mapped in the logarithm.
    pub log: bool,
}

impl Variable {
    /// The value of its parameter `k` at `y`.
    fn value(&self, k: usize, y: f64) -> f64 {
        let (a, b) = (self.from[k], self.to[k]);
        if y == 1.0 {
            b
        } else if self.log {
            a * (b / a).powf(y)
        } else {
            a + y * (b - a)
        }
    }

    /// The parameter that gives the coordinate: the one whose ends are farthest apart (another
    /// may not move at all: `from = [0.9, 0.0]`, `to = [0.9, 0.16]`).
    fn lead(&self) -> usize {
        let span = |j: usize| {
            if self.log {
                (self.to[j] / self.from[j]).ln().abs()
            } else {
                (self.to[j] - self.from[j]).abs()
            }
        };
        (0..self.columns.len())
            .max_by(|&i, &j| span(i).total_cmp(&span(j)).then(j.cmp(&i)))
            .unwrap_or(0)
    }

    /// The coordinate, in [0, 1], of the design whose varied values are `values` (column order).
    fn coordinate_of(&self, values: &[f64]) -> f64 {
        let j = self.lead();
        self.coordinate(j, values[self.columns[j]])
    }

    /// The coordinate of the value `x` of its parameter `j`, in [0, 1].
    fn coordinate(&self, j: usize, x: f64) -> f64 {
        let (a, b) = (self.from[j], self.to[j]);
        let y = if self.log {
            (x / a).ln() / (b / a).ln()
        } else {
            (x - a) / (b - a)
        };
        if y.is_finite() {
            y.clamp(0.0, 1.0)
        } else {
            0.0
        }
    }
}

/// The coordinates of a study's search: its sampled axes, then its continuous grid axes.
pub fn variables(study: &Study) -> Vec<Variable> {
    let mut out = Vec::new();
    let mut column = 0;
    for a in study.sample.iter().flat_map(|s| &s.axes) {
        let k = a.params.len();
        let (from, to) = (0..k).map(|j| (a.dist.value(j, 0.0), end(a, j))).unzip();
        out.push(Variable {
            columns: (column..column + k).collect(),
            from,
            to,
            log: a.dist.kind() == "loguniform",
        });
        column += k;
    }
    for a in &study.axes {
        let k = a.params.len();
        let n = a.len();
        if !matches!(a.grid, Grid::Values { .. }) && n > 1 {
            let (from, to) = (0..k)
                .map(|j| (a.grid.value(j, 0), a.grid.value(j, n - 1)))
                .unzip();
            out.push(Variable {
                columns: (column..column + k).collect(),
                from,
                to,
                log: matches!(a.grid, Grid::Logspace { .. }),
            });
        }
        column += k;
    }
    out
}

/// The value of a sampled axis's parameter `j` at u = 1 (its `to`).
fn end(a: &crate::study::SampledAxis, j: usize) -> f64 {
    let (lo, hi) = a.dist.bounds(j);
    if a.dist.value(j, 0.0) == lo { hi } else { lo }
}

/// One row of the search table.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchRow {
    /// The search (its place among the study's `[search]` tables).
    pub search: u32,
    /// The start (0: from the best design).
    pub start: u32,
    /// The design it started from.
    pub start_design: u64,
    /// The Nelder–Mead iteration (0: the start design).
    pub step: u32,
    /// Cost evaluations so far.
    pub evaluations: u64,
    /// The varied parameters' values, in column order (the file's units).
    pub values: Vec<f64>,
    /// The objective at these values.
    pub objective: f64,
    /// `start`, `improved`, `converged` or `budget`.
    pub status: &'static str,
}

/// A distinct optimum of a search.
#[derive(Debug, Clone, PartialEq)]
pub struct Optimum {
    /// Its rank (1: the best).
    pub rank: u32,
    /// The row of the search table that holds it (the last of its start).
    pub row: u64,
    /// The objective.
    pub objective: f64,
    /// The varied parameters' values.
    pub values: Vec<f64>,
}

/// What one search found: its rows, and its distinct optima, best first.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The trace.
    pub rows: Vec<SearchRow>,
    /// The distinct optima.
    pub optima: Vec<Optimum>,
}

/// The objective of the design with the varied parameters at `values`: NaN when it is invalid,
/// failed, excluded by a constraint, not stable enough (see [`stable_enough`]), or has no value of
/// the objective (a result column or a derived quantity).
pub fn objective(study: &Study, spec: &SearchSpec, values: &[f64]) -> f64 {
    let bike = design_at(study, values);
    // The eigenvalue table is not needed; the margins are, for `min_stability`.
    let analysis = AnalysisSpec {
        eigen_speeds: Vec::new(),
        margins: true,
        ..study.analysis.clone()
    };
    let record: Record =
        super::design::evaluate_design(study, &analysis, &bike, values, 0, &mut Vec::new(), None);
    if record.status != Status::Ok || !stable_enough(&bike, &record, spec.min_stability) {
        return f64::NAN;
    }
    match ResultColumn::named(&spec.objective) {
        Some(c) => c.get(&record).unwrap_or(f64::NAN),
        None => crate::derived::value(&spec.objective, &bike.benchmark()).unwrap_or(f64::NAN),
    }
}

/// Whether the analysed design `bike` (its row `record`, with margins) has, at some speed, every
/// eigenvalue's real part below −`min_stability`, certified: `max_stability ≤ −min_stability`, and
/// the shifted Hurwitz conditions at `max_stability_speed` positive in certified arithmetic (so a
/// design on a stability boundary, where rounding decides the sign, never counts).
pub fn stable_enough(bike: &Bike, record: &Record, min_stability: f64) -> bool {
    let (Some(x), Some(v)) = (record.max_stability, record.max_stability_speed) else {
        return false;
    };
    // (NaN is never stable enough.)
    if x.is_nan() || x > -min_stability {
        return false;
    }
    let cp = CharPoly::new(&Matrices::from_benchmark(&bike.benchmark()));
    Decider::new(&cp).all_below(v, -min_stability)
}

/// The `count` first of `candidates` (design indices, best first) that are stable enough for the
/// search `spec` (their objective has a value), in order.
pub fn feasible_starts(
    study: &Study,
    spec: &SearchSpec,
    candidates: &[u64],
    count: usize,
) -> Vec<u64> {
    let ok: Vec<bool> = candidates
        .par_iter()
        .map(|&d| !objective(study, spec, &study.values(d)).is_nan())
        .collect();
    candidates
        .iter()
        .zip(ok)
        .filter(|(_, ok)| *ok)
        .map(|(&d, _)| d)
        .take(count)
        .collect()
}

/// The base bike with the varied parameters at `values` (column order), set in the order of
/// [`Study::apply`].
pub fn design_at(study: &Study, values: &[f64]) -> Bike {
    let mut bike = study.base.clone();
    for (p, &x) in study.params().zip(values) {
        bike.set(p.id, x);
    }
    bike
}

/// The `count` best designs of the finished designs table at `table` (an Arrow IPC file or, without
/// one, CSV) by `spec`'s objective, among those analysed (`status` ok) with a value of it: (index,
/// value), best first, ties by index. The table is read as a stream and only `count` designs are
/// kept, so memory does not grow with the table.
///
/// # Errors
///
/// The table cannot be read, or has no column of that name.
pub fn best_designs(
    table: &Path,
    spec: &SearchSpec,
    count: u64,
) -> Result<Vec<(u64, f64)>, TableError> {
    // The kept designs, the worst on top: (key, index), smaller is better.
    let mut kept: BinaryHeap<(Key, u64)> = BinaryHeap::new();
    let direction = spec.direction;
    let mut offer = |row: u64, v: f64| {
        if v.is_nan() || count == 0 {
            return;
        }
        // + 0.0: −0 and +0 are one value (ties by index).
        let k = Key(match direction {
            Direction::Maximize => -v,
            Direction::Minimize => v,
        } + 0.0);
        if (kept.len() as u64) < count {
            kept.push((k, row));
        } else if kept.peek().is_some_and(|top| (k, row) < *top) {
            kept.pop();
            kept.push((k, row));
        }
    };
    if table.extension().is_some_and(|e| e == "arrow") {
        crate::output::ipc::for_each_ok_value(table, &spec.objective, &mut offer)?;
    } else {
        crate::output::for_each_ok_csv_value(table, &spec.objective, &mut offer)?;
    }
    let mut found: Vec<(Key, u64)> = kept.into_vec();
    found.sort();
    Ok(found
        .into_iter()
        .map(|(k, i)| {
            let v = match direction {
                Direction::Maximize => -k.0,
                Direction::Minimize => k.0,
            };
            (i, v)
        })
        .collect())
}

/// A float ordered by `total_cmp`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Key(f64);

impl Eq for Key {}

impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Key {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// Runs search number `k` of the study from the designs `starts` (indices, best first).
pub fn search(study: &Study, k: usize, starts: &[u64]) -> Outcome {
    search_until(study, k, starts, &|| false)
}

/// [`search`], each start ending after the iteration in which `stop` returns true (a signal): the
/// outcome is then incomplete, and the caller discards it.
pub fn search_until(
    study: &Study,
    k: usize,
    starts: &[u64],
    stop: &(dyn Fn() -> bool + Sync),
) -> Outcome {
    let spec = &study.searches[k];
    let vars = variables(study);
    let traces: Vec<Vec<SearchRow>> = starts
        .par_iter()
        .enumerate()
        .map(|(s, &design)| refine(study, spec, &vars, (k as u32, s as u32), design, stop))
        .collect();
    let rows: Vec<SearchRow> = traces.into_iter().flatten().collect();
    let optima = distinct_optima(&rows, &vars, spec.direction);
    Outcome { rows, optima }
}

/// The cost in the unit cube: the negated objective when maximizing, +∞ outside the cube or where
/// the objective has no value.
struct Cost<'a> {
    study: &'a Study,
    spec: &'a SearchSpec,
    vars: &'a [Variable],
    base: Vec<f64>,
    evaluations: Cell<u64>,
}

impl Cost<'_> {
    fn values(&self, y: &[f64]) -> Vec<f64> {
        let mut x = self.base.clone();
        for (v, &y) in self.vars.iter().zip(y) {
            for (j, &c) in v.columns.iter().enumerate() {
                x[c] = v.value(j, y);
            }
        }
        x
    }

    fn objective_at(&self, y: &[f64]) -> f64 {
        self.evaluations.set(self.evaluations.get() + 1);
        if y.iter().any(|y| !(0.0..=1.0).contains(y)) {
            return f64::NAN;
        }
        objective(self.study, self.spec, &self.values(y))
    }

    fn cost_of(&self, objective: f64) -> f64 {
        match self.spec.direction {
            _ if objective.is_nan() => f64::INFINITY,
            Direction::Maximize => -objective,
            Direction::Minimize => objective,
        }
    }
}

impl CostFunction for Cost<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, y: &Vec<f64>) -> Result<f64, ArgminError> {
        Ok(self.cost_of(self.objective_at(y)))
    }
}

/// One start's trace.
fn refine(
    study: &Study,
    spec: &SearchSpec,
    vars: &[Variable],
    (search, start): (u32, u32),
    design: u64,
    stop: &(dyn Fn() -> bool + Sync),
) -> Vec<SearchRow> {
    let base = study.values(design);
    let y0: Vec<f64> = vars.iter().map(|v| v.coordinate_of(&base)).collect();
    let cost = Cost {
        study,
        spec,
        vars,
        base: base.clone(),
        evaluations: Cell::new(0),
    };
    let f0 = objective(study, spec, &base);
    cost.evaluations.set(1);
    let row = |step: u32, values: Vec<f64>, objective: f64, evaluations: u64, status| SearchRow {
        search,
        start,
        start_design: design,
        step,
        evaluations,
        values,
        objective,
        status,
    };
    let mut rows = vec![row(0, base.clone(), f0, 1, "start")];
    let mut simplex = vec![y0.clone()];
    for j in 0..vars.len() {
        let mut y = y0.clone();
        y[j] = if y[j] + SIMPLEX_STEP <= 1.0 {
            y[j] + SIMPLEX_STEP
        } else {
            y[j] - SIMPLEX_STEP
        };
        simplex.push(y);
    }
    // The best design so far, as values (the start's exactly, not through its coordinates).
    let objective_of = |c: f64| match spec.direction {
        Direction::Maximize => -c,
        Direction::Minimize => c,
    };
    let mut best = (base, cost.cost_of(f0));
    let (status, last) = drive(&cost, simplex, spec, stop, |step, y, c| {
        if c < best.1 {
            best = (cost.values(y), c);
            let n = cost.evaluations.get();
            rows.push(row(step, best.0.clone(), objective_of(c), n, "improved"));
        }
    });
    if rows
        .last()
        .is_some_and(|r| r.status == "improved" && r.step == last)
    {
        rows.pop();
    }
    let f = if best.1.is_infinite() {
        f0
    } else {
        objective_of(best.1)
    };
    rows.push(row(last, best.0, f, cost.evaluations.get(), status));
    rows
}

/// Iterates Nelder–Mead from `simplex`, calling `seen` with each iteration's number, best point and
/// cost, until it converges or the budget is spent: (`converged` or `budget`, the last iteration).
fn drive(
    cost: &Cost<'_>,
    simplex: Vec<Vec<f64>>,
    spec: &SearchSpec,
    stop: &(dyn Fn() -> bool + Sync),
    mut seen: impl FnMut(u32, &[f64], f64),
) -> (&'static str, u32) {
    let Ok(mut solver) = NelderMead::new(simplex).with_sd_tolerance(spec.tolerance) else {
        return ("converged", 0);
    };
    let mut problem = Problem::new(CostRef(cost));
    let state: IterState<Vec<f64>, (), (), (), (), f64> = IterState::new();
    let Ok((mut state, _)) = solver.init(&mut problem, state) else {
        return ("converged", 0);
    };
    let mut step = 0u32;
    loop {
        if let Some(p) = state.get_param() {
            seen(step, p, state.get_cost());
        }
        if cost.evaluations.get() >= spec.budget {
            return ("budget", step);
        }
        if stop() {
            return ("stopped", step);
        }
        if <NelderMead<Vec<f64>, f64> as Solver<CostRef<'_, '_>, _>>::terminate(&mut solver, &state)
            .terminated()
        {
            return ("converged", step);
        }
        match solver.next_iter(&mut problem, state) {
            Ok((next, _)) => state = next,
            Err(_) => return ("converged", step),
        }
        step += 1;
    }
}

/// The cost by reference (argmin's problem owns its operator).
struct CostRef<'a, 'b>(&'a Cost<'b>);

impl CostFunction for CostRef<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, y: &Vec<f64>) -> Result<f64, ArgminError> {
        self.0.cost(y)
    }
}

/// The last row of each start, best first, without those within [`DISTINCT`] of a better one.
fn distinct_optima(rows: &[SearchRow], vars: &[Variable], direction: Direction) -> Vec<Optimum> {
    let mut ends: Vec<(u64, &SearchRow)> = rows
        .iter()
        .enumerate()
        .filter(|(i, r)| {
            rows.get(i + 1).is_none_or(|n| n.start != r.start) && !r.objective.is_nan()
        })
        .map(|(i, r)| (i as u64, r))
        .collect();
    ends.sort_by(|a, b| {
        let (x, y) = (a.1.objective, b.1.objective);
        let order = match direction {
            Direction::Maximize => y.total_cmp(&x),
            Direction::Minimize => x.total_cmp(&y),
        };
        order.then(a.0.cmp(&b.0))
    });
    let coords =
        |r: &SearchRow| -> Vec<f64> { vars.iter().map(|v| v.coordinate_of(&r.values)).collect() };
    // The columns no coordinate moves (`values` axes): optima on two of their values differ.
    let fixed: Vec<usize> = (0..rows.first().map_or(0, |r| r.values.len()))
        .filter(|c| !vars.iter().any(|v| v.columns.contains(c)))
        .collect();
    let mut out: Vec<(Vec<f64>, Optimum)> = Vec::new();
    for (i, r) in ends {
        let c = coords(r);
        let near = out.iter().any(|(o, opt)| {
            o.iter().zip(&c).all(|(a, b)| (a - b).abs() < DISTINCT)
                && fixed.iter().all(|&k| opt.values[k] == r.values[k])
        });
        if !near {
            let rank = out.len() as u32 + 1;
            out.push((
                c,
                Optimum {
                    rank,
                    row: i,
                    objective: r.objective,
                    values: r.values.clone(),
                },
            ));
        }
    }
    out.into_iter().map(|(_, o)| o).collect()
}
