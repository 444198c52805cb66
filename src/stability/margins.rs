//! Stability margins over a speed range: the stable width, `max_stability` and where it is reached,
//! the weave frequency, and the bounded-growth interval.

use serde::Serialize;

use super::Interval;
use crate::charpoly::CharPoly;
use crate::poly::{C64, Poly};

/// Options for [`margins`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarginOptions {
    /// Speeds scanned for the minimum of the largest real part and for the bounded-growth set.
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

/// Stability margins over a speed range (`DESIGN.md` §3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Margins {
    /// Total length of the stable set in the range (m/s).
    pub stable_width: f64,
    /// The minimum over the range of the largest real part of the eigenvalues (1/s).
    pub max_stability: f64,
    /// The speed where `max_stability` is reached (m/s).
    pub max_stability_speed: f64,
    /// |Im λ| of the weave pair at the weave speed (rad/s); None without a weave speed.
    pub weave_frequency: Option<f64>,
    /// The first interval of speeds where every eigenvalue in the right half plane has
    /// |λ| ≤ the bounded radius (m/s); None if there is none.
    pub bounded: Option<(f64, f64)>,
}

/// The largest real part of the eigenvalues at `v` (1/s).
pub fn largest_real_part(cp: &CharPoly, v: f64) -> f64 {
    cp.eigenvalues(v)
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The weave frequency (rad/s) at a weave speed `v`: there Δ3 = 0 and the quartic has the factor
/// s² + a1/a3, so the weave pair is ±i √(a1/a3).
pub fn weave_frequency(cp: &CharPoly, v: f64) -> f64 {
    let u = v * v;
    ((cp.a1[0] + u * cp.a1[1]) / cp.a3).max(0.0).sqrt()
}

/// Whether the growth is bounded at `v`: every eigenvalue with positive real part has |λ| ≤ radius.
fn bounded_at(e: &[C64; 4], radius: f64) -> bool {
    e.iter().all(|z| z.re <= 0.0 || z.norm() <= radius)
}

/// The stability margins over `[lo, hi]` (m/s), given the stable intervals and weave speed there.
///
/// `max_stability` is found by a scan of `opts.scan` speeds refined by golden-section search to
/// 1e-12 m/s around the best scan point. The bounded set's ends are found among the stability
/// boundaries (exact), the speeds where a real eigenvalue equals the radius (roots of p(radius, v),
/// exact), and sign changes seen by the scan, refined by bisection to 1e-12 m/s.
pub fn margins(
    cp: &CharPoly,
    lo: f64,
    hi: f64,
    intervals: &[Interval],
    weave: Option<f64>,
    opts: MarginOptions,
) -> Margins {
    let stable_width = intervals.iter().map(|i| i.to - i.from).sum();
    let n = opts.scan.max(2);
    let speeds = crate::grid::linspace(lo, hi, n);
    let eig: Vec<[C64; 4]> = speeds.iter().map(|&v| cp.eigenvalues(v)).collect();
    let maxre = |e: &[C64; 4]| e.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);

    // Minimum of the largest real part.
    let (ibest, _) =
        eig.iter()
            .map(maxre)
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |(bi, bv), (i, x)| if x < bv { (i, x) } else { (bi, bv) },
            );
    let (mut a, mut b) = (
        speeds[ibest.saturating_sub(1)],
        speeds[(ibest + 1).min(n - 1)],
    );
    let f = |v: f64| largest_real_part(cp, v);
    let invphi = (5f64.sqrt() - 1.0) / 2.0;
    let mut x1 = b - invphi * (b - a);
    let mut x2 = a + invphi * (b - a);
    let (mut f1, mut f2) = (f(x1), f(x2));
    while b - a > 1e-12 * (1.0 + a.abs().max(b.abs())) {
        if f1 < f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - invphi * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + invphi * (b - a);
            f2 = f(x2);
        }
    }
    let mut best = (speeds[ibest], maxre(&eig[ibest]));
    for v in [0.5 * (a + b), lo, hi] {
        let x = f(v);
        if x < best.1 {
            best = (v, x);
        }
    }

    // Bounded growth set: candidate knots, then classify the pieces between them.
    let radius = opts.bounded_radius;
    let mut knots: Vec<f64> = vec![lo, hi];
    for i in intervals {
        knots.push(i.from);
        knots.push(i.to);
    }
    let polys = cp.coefficient_polys();
    let at_radius = (0..5).fold(Poly::default(), |acc, k| {
        acc.add(&polys[k].scale(radius.powi(k as i32)))
    });
    knots.extend(at_radius.real_roots(lo, hi));
    let bnd = |v: f64| bounded_at(&cp.eigenvalues(v), radius);
    for w in 0..n - 1 {
        let (ba, bb) = (bounded_at(&eig[w], radius), bounded_at(&eig[w + 1], radius));
        if ba != bb {
            let (mut x, mut y) = (speeds[w], speeds[w + 1]);
            while y - x > 1e-12 * (1.0 + x.abs().max(y.abs())) {
                let m = 0.5 * (x + y);
                if bnd(m) == ba { x = m } else { y = m }
            }
            knots.push(0.5 * (x + y));
        }
    }
    knots.sort_by(f64::total_cmp);
    knots.dedup();
    let mut bounded = None;
    let mut start: Option<f64> = None;
    for w in knots.windows(2) {
        let ok = bnd(0.5 * (w[0] + w[1]));
        match (start, ok) {
            (None, true) => start = Some(w[0]),
            (Some(s), false) => {
                bounded = Some((s, w[0]));
                break;
            }
            _ => {}
        }
    }
    if bounded.is_none()
        && let Some(s) = start
    {
        bounded = Some((s, hi));
    }
    Margins {
        stable_width,
        max_stability: best.1,
        max_stability_speed: best.0,
        weave_frequency: weave.map(|v| weave_frequency(cp, v)),
        bounded,
    }
}
