//! What the eigenvalue plots show: the speeds ([`SpeedRange`]) and, computed from the matrices at
//! those speeds, the eigenvalues labelled by mode, the stable speeds, the critical speeds and the
//! double roots ([`Data`]), with the texts made of them (subtitle, critical-speed labels, legend).

use super::super::PlotError;
use super::super::font::Font;
use super::super::legend::{Entry, Symbol};
use super::super::style::{self, CAPSIZE, DOUBLE, INK, STABLE, WEAVE};
use crate::eigen::{self, C64, Mode};
use crate::linear::Matrices;
use crate::stability::{self, CharPoly, CriticalSpeeds, DoubleRoot, Interval};

/// The speeds to compute eigenvalues at: `count` equally spaced speeds from `min` to `max` (m/s),
/// both included.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedRange {
    /// Lowest speed (m/s).
    pub min: f64,
    /// Highest speed (m/s).
    pub max: f64,
    /// Number of speeds (at least 2).
    pub count: usize,
}

impl Default for SpeedRange {
    /// 0 to 10 m/s, 201 speeds (every 0.05 m/s).
    fn default() -> Self {
        SpeedRange {
            min: 0.0,
            max: 10.0,
            count: 201,
        }
    }
}

impl SpeedRange {
    /// A checked speed range: `min < max`, both finite, `count >= 2`, else [`PlotError::Speeds`].
    pub fn new(min: f64, max: f64, count: usize) -> Result<Self, PlotError> {
        let r = SpeedRange { min, max, count };
        r.check()?;
        Ok(r)
    }

    pub(in crate::plot) fn check(&self) -> Result<(), PlotError> {
        if !(self.min.is_finite() && self.max.is_finite() && self.min < self.max && self.count >= 2)
        {
            return Err(PlotError::Speeds {
                min: self.min,
                max: self.max,
                count: self.count,
            });
        }
        Ok(())
    }

    /// The speeds, ascending; the first is exactly `min` and the last exactly `max`.
    pub fn values(&self) -> Vec<f64> {
        crate::grid::linspace(self.min, self.max, self.count.max(2))
    }
}

/// One eigenvalue at one speed.
#[derive(Debug, Clone, Copy)]
pub(in crate::plot) struct Pt {
    /// Index of the speed in the speed list (one more from v = 0 on, when the range has negative
    /// speeds too: curves are broken there).
    pub(in crate::plot) k: usize,
    pub(in crate::plot) v: f64,
    pub(in crate::plot) z: C64,
    pub(in crate::plot) mode: Mode,
    /// Im λ is exactly zero.
    pub(in crate::plot) real: bool,
    /// Stands for its conjugate pair in the Re λ and |Im λ| views: real, or the member with positive
    /// imaginary part of a pair within one mode (a pair split between two modes keeps both).
    pub(in crate::plot) rep: bool,
}

/// Everything the eigenvalue pictures show, computed from the matrices.
pub(in crate::plot) struct Data {
    pub(in crate::plot) speeds: SpeedRange,
    pub(in crate::plot) pts: Vec<Pt>,
    pub(in crate::plot) stable: Vec<Interval>,
    pub(in crate::plot) critical: CriticalSpeeds,
    pub(in crate::plot) doubles: Vec<DoubleRoot>,
}

impl Data {
    pub(in crate::plot) fn new(m: &Matrices, speeds: &SpeedRange) -> Result<Data, PlotError> {
        speeds.check()?;
        let det = m.det_m0();
        if !(det.is_finite() && det > 0.0) {
            return Err(PlotError::Singular { det_m0: det });
        }
        let vs = speeds.values();
        let mut pts = Vec::with_capacity(4 * vs.len());
        // The branches connect differently across v = 0 (the weave pair of forward speeds continues
        // into two real eigenvalues that are capsize and castor backwards), so each sign of speed is
        // drawn on its own.
        let split = vs.partition_point(|&v| v < 0.0);
        let mut table = eigen::labelled_table(m, &vs[..split]);
        table.extend(eigen::labelled_table(m, &vs[split..]));
        for (n, row) in table.into_iter().enumerate() {
            // A gap in the index at the split, so no curve joins the two labellings.
            let k = n + usize::from(n >= split && split > 0);
            for i in 0..4 {
                let z = row.values[i];
                if !(z.re.is_finite() && z.im.is_finite()) {
                    continue;
                }
                let partner = (0..4)
                    .any(|j| j != i && row.modes[j] == row.modes[i] && row.values[j] == z.conj());
                pts.push(Pt {
                    k,
                    v: row.speed,
                    z,
                    mode: row.modes[i],
                    real: z.im == 0.0,
                    rep: !(z.im < 0.0 && partner),
                });
            }
        }
        if pts.is_empty() {
            return Err(PlotError::NoData);
        }
        let cp = CharPoly::new(m);
        let (lo, hi) = (speeds.min, speeds.max);
        Ok(Data {
            speeds: *speeds,
            pts,
            stable: stability::stable_intervals(&cp, lo, hi),
            critical: stability::critical_speeds(&cp, lo, hi),
            doubles: stability::double_roots(&cp, lo, hi).to_vec(),
        })
    }

    /// The step between consecutive speeds (m/s).
    pub(in crate::plot) fn step(&self) -> f64 {
        (self.speeds.max - self.speeds.min) / (self.speeds.count.max(2) - 1) as f64
    }

    /// The speed axis: the range with a 1 % margin so edge markers are not cut.
    pub(in crate::plot) fn speed_axis(&self) -> (f64, f64) {
        let pad = 0.01 * (self.speeds.max - self.speeds.min);
        (self.speeds.min - pad, self.speeds.max + pad)
    }

    /// The critical speeds with their labels and line colours, ascending.
    pub(in crate::plot) fn marked_speeds(&self) -> Vec<(f64, String, Symbol)> {
        let mut out = Vec::new();
        if let Some(v) = self.critical.weave {
            out.push((
                v,
                format!("weave {} m/s", style::speed4(v)),
                Symbol::Vertical(WEAVE),
            ));
        }
        if let Some(v) = self.critical.capsize {
            out.push((
                v,
                format!("capsize {} m/s", style::speed4(v)),
                Symbol::Vertical(CAPSIZE),
            ));
        }
        for d in &self.doubles {
            out.push((
                d.speed,
                format!("double root {} m/s", style::speed4(d.speed)),
                Symbol::DoubleRoot(DOUBLE),
            ));
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out
    }

    /// The legend entries shared by both figures.
    pub(in crate::plot) fn legend(&self, font: &Font, imag: bool, with_values: bool) -> Vec<Entry> {
        let l = font.lambda();
        let mut e = vec![
            Entry::new(Symbol::Line(WEAVE, 2), "weave"),
            Entry::new(Symbol::Line(CAPSIZE, 2), "capsize"),
            Entry::new(Symbol::Line(style::CASTOR, 2), "castor"),
        ];
        // The pair names beyond the three, where a pair of this design has one.
        for mode in &Mode::ALL[3..] {
            if self.pts.iter().any(|p| p.mode == *mode) {
                e.push(Entry::new(
                    Symbol::Line(style::mode_color(*mode), 2),
                    mode.as_str(),
                ));
            }
        }
        if imag {
            e.push(Entry::new(
                Symbol::Dashed(INK),
                format!("|Im {l}| of a pair"),
            ));
        }
        if !self.stable.is_empty() {
            e.push(Entry::new(Symbol::Swatch(STABLE), "stable speeds"));
        }
        if with_values {
            e.extend(
                self.marked_speeds()
                    .into_iter()
                    .map(|(_, text, sym)| Entry::new(sym, text)),
            );
        } else {
            if self.critical.weave.is_some() {
                e.push(Entry::new(Symbol::Vertical(WEAVE), "weave speed"));
            }
            if self.critical.capsize.is_some() {
                e.push(Entry::new(Symbol::Vertical(CAPSIZE), "capsize speed"));
            }
            if !self.doubles.is_empty() {
                e.push(Entry::new(Symbol::DoubleRoot(DOUBLE), "double root"));
            }
        }
        e
    }
}
