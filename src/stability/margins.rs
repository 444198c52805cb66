//! Stability margins over a speed range: the stable width, `max_stability` and where it is reached
//! ([`super::extremes`]), the weave frequency, and the bounded-growth set ([`super::bounded`]), all
//! exact: no result depends on a speed scan.

use serde::Serialize;

use super::bounded::{BoundedInterval, for_each_bounded};
use super::extremes::{ExtremeKind, largest_real_part, max_stability};
use super::{Certified, DoubleRoot, StableSummary};
use crate::charpoly::CharPoly;

/// Options for [`margins`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarginOptions {
    /// The `margin_scan` key of a study, kept so that study files that set it still load: the
    /// margins are exact and use no scan, so no result depends on it.
    pub scan: usize,
    /// Radius of the rideability semicircle (1/s): the seed's bounded-growth criterion uses 4.
    pub bounded_radius: f64,
}

impl Default for MarginOptions {
    fn default() -> Self {
        MarginOptions {
            scan: 200,
            bounded_radius: 4.0,
        }
    }
}

/// Stability margins over a speed range (the README's "What `whipple analyze` prints").
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Margins {
    /// Total length of the stable set in the range (m/s).
    pub stable_width: f64,
    /// The minimum over the range of the largest real part of the eigenvalues (1/s).
    pub max_stability: f64,
    /// The speed where `max_stability` is reached (m/s).
    pub max_stability_speed: f64,
    /// What kind of speed that is: a range end, a double root, a kink, a smooth minimum.
    pub max_stability_kind: ExtremeKind,
    /// |Im λ| of the weave pair at the weave speed (rad/s); None without a weave speed.
    pub weave_frequency: Option<f64>,
    /// The first interval of speeds where every eigenvalue in the right half plane has
    /// |λ| ≤ the bounded radius (m/s); None if there is none.
    pub bounded: Option<(f64, f64)>,
    /// The total length of the bounded-growth set (m/s).
    pub bounded_width: f64,
    /// The number of bounded-growth intervals.
    pub bounded_count: usize,
    /// How the sign of `max_stability` was certified (with the stable set's).
    #[serde(skip)]
    pub certified: Certified,
}

/// The weave frequency (rad/s) at a weave speed `v`: there Δ3 = 0 and the quartic has the factor
/// s² + a1/a3, so the weave pair is ±i √(a1/a3).
pub fn weave_frequency(cp: &CharPoly, v: f64) -> f64 {
    let u = v * v;
    ((cp.a1[0] + u * cp.a1[1]) / cp.a3).max(0.0).sqrt()
}

/// The stability margins over `[lo, hi]` (m/s), given the stable set there (its total length comes
/// from [`super::stable_summary`] or [`super::stable_intervals`]), the weave speed and the double
/// roots. Allocates nothing.
pub fn margins(
    cp: &CharPoly,
    lo: f64,
    hi: f64,
    stable: &StableSummary,
    weave: Option<f64>,
    double_roots: &[DoubleRoot],
    opts: MarginOptions,
) -> Margins {
    let mut bounded = BoundedSummary::default();
    for_each_bounded(cp, lo, hi, opts.bounded_radius, |i| bounded.add(&i));
    assemble(cp, lo, hi, stable, weave, double_roots, bounded)
}

/// [`margins`] with the bounded-growth intervals already computed (by
/// [`super::bounded_intervals`] with the same radius), so they are not computed twice.
pub fn margins_with_bounded(
    cp: &CharPoly,
    lo: f64,
    hi: f64,
    stable: &StableSummary,
    weave: Option<f64>,
    double_roots: &[DoubleRoot],
    bounded_intervals: &[BoundedInterval],
) -> Margins {
    let mut bounded = BoundedSummary::default();
    for i in bounded_intervals {
        bounded.add(i);
    }
    assemble(cp, lo, hi, stable, weave, double_roots, bounded)
}

/// The first bounded-growth interval, the total width and the count.
#[derive(Default)]
struct BoundedSummary {
    first: Option<(f64, f64)>,
    width: f64,
    count: usize,
}

impl BoundedSummary {
    fn add(&mut self, i: &BoundedInterval) {
        if self.first.is_none() {
            self.first = Some((i.from, i.to));
        }
        self.width += i.to - i.from;
        self.count += 1;
    }
}

fn assemble(
    cp: &CharPoly,
    lo: f64,
    hi: f64,
    stable: &StableSummary,
    weave: Option<f64>,
    double_roots: &[DoubleRoot],
    bounded: BoundedSummary,
) -> Margins {
    let mut best = max_stability(cp, lo, hi, double_roots);
    let certified = stable.certified;
    // The sign of max_stability is the certified stable set's: negative exactly where some speed
    // is stable. Without a stable speed every eigenvalue set has one with Re ≥ 0, so a negative
    // value is rounding (an eigenvalue at or within rounding of 0) and is 0 to within it.
    if stable.count == 0 && best.value < 0.0 {
        best.value = 0.0;
    } else if stable.count > 0
        && best.value >= 0.0
        && let Some(first) = stable.first
    {
        // A stable interval the candidates missed (thin, within rounding of an end): the largest
        // real part at its middle, negative there.
        let v = 0.5 * (first.from + first.to);
        let x = largest_real_part(cp, v);
        if x < best.value {
            best.value = x;
            best.speed = v;
        }
    }
    Margins {
        stable_width: stable.width,
        max_stability: best.value,
        max_stability_speed: best.speed,
        max_stability_kind: best.kind,
        weave_frequency: weave.map(|v| weave_frequency(cp, v)),
        bounded: bounded.first,
        bounded_width: bounded.width,
        bounded_count: bounded.count,
        certified,
    }
}
