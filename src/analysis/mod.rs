//! The analysis of one design as a study asks for it (the README's "What `whipple analyze`
//! prints"), and the result columns it fills (`columns.rs`): what a row of the designs table holds,
//! declared once.
//!
//! [`AnalysisSpec`] says what is computed (speed range, margins, double roots, eigenvalue speeds);
//! [`Summary`] is what the engine found for one design; [`Record`] is its row, taken from the summary
//! column by column as [`RESULT_COLUMNS`] declares. The speeds-only path (no margins, no double
//! roots) allocates nothing.
//!
//! [`Analysis`] and [`analyze`] are the full analysis of one bike, every interval and double root, as
//! `whipple analyze` prints it.

mod columns;

pub use columns::{
    CERTIFIED_EXACT, CERTIFIED_NEUTRAL, Presence, RESULT_COLUMNS, Record, ResultColumn, Status,
    ValueType, certified_reason, col,
};

use serde::Serialize;

use crate::benchmark::Benchmark;
use crate::charpoly::CharPoly;
use crate::control::{self, ControlSpec, ControlSummary, Kick, KickSpec};
use crate::eigen::Mode;
use crate::linear::Matrices;
use crate::nonlinear::Whipple;
use crate::nonlinear::recovery::{self, Basin, BasinSpec, Recovery, RecoverySpec};
use crate::stability::{
    self, BoundedInterval, Certified, CriticalSpeeds, DoubleRoot, Interval, MarginOptions, Margins,
    StableSummary,
};

pub use crate::charpoly::MAX_SPEED;

/// What is computed for every design.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalysisSpec {
    /// Lowest speed of the stable set, margins and double roots (m/s).
    pub speed_from: f64,
    /// Highest speed (m/s).
    pub speed_to: f64,
    /// Whether to compute the margins (max_stability, bounded speeds).
    pub margins: bool,
    /// Whether to compute the double-root speeds.
    pub double_roots: bool,
    /// Speeds of the eigenvalue table (m/s); empty: no table.
    pub eigen_speeds: Vec<f64>,
    /// Options of the margins.
    pub margin_options: MarginOptions,
    /// `[analysis] control`: the transfer function and weave columns at one speed.
    pub control: Option<ControlSpec>,
    /// `[analysis] simulate`: the kick-response columns.
    pub simulate: Option<KickSpec>,
    /// `[analysis] nonlinear`: the nonlinear recovery columns.
    pub nonlinear: Option<RecoverySpec>,
    /// `[analysis] basin`: the largest kick the nonlinear bicycle recovers from.
    pub basin: Option<BasinSpec>,
}

/// What the engine found for one design over the speed range of an [`AnalysisSpec`]: the source of
/// every result column.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// The first (lowest) stable interval, if any.
    pub first: Option<Interval>,
    /// The number of stable intervals.
    pub count: usize,
    /// The total length of the stable set (m/s).
    pub width: f64,
    /// The weave and capsize speeds.
    pub critical: CriticalSpeeds,
    /// |Im λ| of the weave pair at the weave speed (rad/s); `None` without a weave speed.
    pub weave_frequency: Option<f64>,
    /// The margins, when asked for.
    pub margins: Option<Margins>,
    /// The lowest double root in the range, when double roots are asked for and there is one.
    pub double_root: Option<DoubleRoot>,
    /// The control columns, when asked for (`None` inside where the transfer function has none).
    pub control: Option<Option<ControlSummary>>,
    /// The kick response, when asked for (`None` inside where it overflows).
    pub kick: Option<Option<Kick>>,
    /// The nonlinear recovery, when asked for and computed by [`Summary::nonlinear`] (`None`
    /// inside where the run could not be made).
    pub recovery: Option<Option<Recovery>>,
    /// The nonlinear basin, likewise.
    pub basin: Option<Option<Basin>>,
    /// How the stable set (and the sign of `max_stability`) was certified.
    pub certified: Certified,
}

impl Summary {
    /// The analysis of the bicycle with matrices `m` and characteristic polynomial `cp` (of `m`) as
    /// `spec` asks for it.
    pub fn of(m: &Matrices, cp: &CharPoly, spec: &AnalysisSpec) -> Summary {
        let (lo, hi) = (spec.speed_from, spec.speed_to);
        let doubles =
            (spec.double_roots || spec.margins).then(|| stability::double_roots(cp, lo, hi));
        let st = stability::stable_summary(cp, lo, hi);
        let critical = st.critical();
        let margins = spec.margins.then(|| {
            stability::margins(
                cp,
                lo,
                hi,
                &st,
                critical.weave,
                doubles.as_deref().unwrap_or(&[]),
                spec.margin_options,
            )
        });
        let certified = margins.map_or(st.certified, |m| m.certified.max(st.certified));
        let mut s = Summary {
            first: st.first,
            count: st.count,
            width: st.width,
            critical,
            weave_frequency: critical.weave.map(|v| stability::weave_frequency(cp, v)),
            margins,
            double_root: None,
            control: spec.control.map(|c| control::control_summary(m, &c).ok()),
            kick: spec.simulate.map(|k| control::kick(m, &k).ok()),
            recovery: None,
            basin: None,
            certified,
        };
        if spec.double_roots {
            s.double_root = doubles.and_then(|d| d.first().copied());
        }
        s
    }
}

impl Summary {
    /// Adds the nonlinear columns `spec` asks for (the nonlinear bicycle of benchmark parameters
    /// `b`): a recovery from a kick, a basin.
    pub fn nonlinear(&mut self, b: &Benchmark, spec: &AnalysisSpec) {
        if spec.nonlinear.is_none() && spec.basin.is_none() {
            return;
        }
        let model = Whipple::new(b);
        self.recovery = spec.nonlinear.map(|r| recovery::recovery(&model, &r));
        self.basin = spec.basin.map(|r| recovery::basin(&model, &r));
    }
}

/// One row of the eigenvalue table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EigenRow {
    /// Design index.
    pub design: u64,
    /// Speed (m/s).
    pub speed: f64,
    /// The mode the eigenvalue belongs to.
    pub mode: Mode,
    /// Real part (1/s).
    pub re: f64,
    /// Imaginary part (rad/s).
    pub im: f64,
}

/// Everything computed for one bike over one speed range.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Analysis {
    /// The speed range analysed (m/s).
    pub range: (f64, f64),
    /// The stable intervals in the range.
    pub stable_intervals: Vec<Interval>,
    /// The weave and capsize speeds.
    pub critical: CriticalSpeeds,
    /// The double-root speeds in the range.
    pub double_roots: Vec<DoubleRoot>,
    /// The stability margins.
    pub margins: Margins,
    /// Every bounded-growth interval in the range (the first is `margins.bounded`).
    pub bounded_intervals: Vec<BoundedInterval>,
    /// How the stable set and the sign of `max_stability` were certified.
    pub certified: Certified,
}

/// The full analysis of the bicycle with matrices `m` over `[lo, hi]` (m/s).
pub fn analyze(m: &Matrices, lo: f64, hi: f64, opts: MarginOptions) -> Analysis {
    let cp = CharPoly::new(m);
    let (stable_intervals, certified) = stability::stable_set(&cp, lo, hi);
    let critical = CriticalSpeeds::of_first(stable_intervals.first());
    let doubles = stability::double_roots(&cp, lo, hi);
    let stable = StableSummary::of(&stable_intervals, stable_intervals.len(), certified);
    let bounded_intervals = stability::bounded_intervals(&cp, lo, hi, opts.bounded_radius);
    let margins = stability::margins_with_bounded(
        &cp,
        lo,
        hi,
        &stable,
        critical.weave,
        &doubles,
        &bounded_intervals,
    );
    Analysis {
        range: (lo, hi),
        double_roots: doubles.to_vec(),
        stable_intervals,
        critical,
        certified: margins.certified.max(certified),
        margins,
        bounded_intervals,
    }
}
