//! A study's sampled design space: the `[sample]` table (method, count, seed) and the `[[axis]]`
//! tables that give `uniform` or `loguniform` instead of a grid, one dimension of the sample each.
//!
//! Design `i` of a study with a grid of `G` designs and a sample is sample point `i / G` with grid
//! design `i % G`: the sample is the slowest "axis", so the first `N G` designs of a study with a
//! larger `count` are the designs of the same study with `count = N` (for `random` and `sobol`,
//! whose point `k` does not depend on the count).

use crate::doc::{DocError, Table};
use crate::sampling::{Method, Sampler};

use super::Param;
use super::keys::{keep, numbers};

/// The keys of `[sample]`.
const SAMPLE_KEYS: [&str; 3] = ["method", "count", "seed"];

/// How a sampled axis maps a coordinate u in [0, 1) to its values, one per parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum Dist {
    /// `from + u (to − from)`.
    Uniform {
        /// The values at u = 0.
        from: Vec<f64>,
        /// The values at u = 1.
        to: Vec<f64>,
    },
    /// `from (to/from)^u`: uniform in the logarithm (`from`, `to` nonzero, of one sign).
    LogUniform {
        /// The values at u = 0.
        from: Vec<f64>,
        /// The values at u = 1.
        to: Vec<f64>,
    },
}

/// `from + u (to − from)`; where the span overflows (−1e308 to 1e308), the weighted mean
/// `from (1 − u) + to u`, which stays finite between finite ends.
#[inline]
fn uniform(from: f64, to: f64, u: f64) -> f64 {
    let span = to - from;
    if span.is_finite() {
        from + u * span
    } else {
        from * (1.0 - u) + to * u
    }
}

/// `from (to/from)^u`; where the ratio overflows or underflows (5e-324 to 1e308), through the
/// logarithms: `±exp(ln|from| + u (ln|to| − ln|from|))`.
#[inline]
fn log_uniform(from: f64, to: f64, u: f64) -> f64 {
    let ratio = to / from;
    if ratio.is_finite() && ratio != 0.0 {
        from * ratio.powf(u)
    } else {
        let (a, b) = (from.abs().ln(), to.abs().ln());
        (a + u * (b - a)).exp().copysign(from)
    }
}

impl Dist {
    /// The value of parameter `j` at the coordinate `u`.
    #[inline]
    pub fn value(&self, j: usize, u: f64) -> f64 {
        match self {
            Dist::Uniform { from, to } => uniform(from[j], to[j], u),
            Dist::LogUniform { from, to } => log_uniform(from[j], to[j], u),
        }
    }

    /// The bounds of parameter `j`: (smallest, largest).
    pub fn bounds(&self, j: usize) -> (f64, f64) {
        let (Dist::Uniform { from, to } | Dist::LogUniform { from, to }) = self;
        (from[j].min(to[j]), from[j].max(to[j]))
    }

    /// The key that gives it.
    pub fn kind(&self) -> &'static str {
        match self {
            Dist::Uniform { .. } => "uniform",
            Dist::LogUniform { .. } => "loguniform",
        }
    }

    /// The `uniform` or `loguniform` of an axis table of `k` parameters.
    pub(super) fn parse(t: &Table<'_, '_>, k: usize) -> Result<Dist, DocError> {
        let kind = if t.contains("uniform") {
            "uniform"
        } else {
            "loguniform"
        };
        let item = t.require(kind)?;
        let s = item.as_table()?;
        s.check_keys(&["from", "to"])?;
        let from = numbers(&s, "from", k)?;
        let to = numbers(&s, "to", k)?;
        for (j, (a, b)) in from.iter().zip(&to).enumerate() {
            let which = if k > 1 {
                format!(" (parameter {j})")
            } else {
                String::new()
            };
            if a == b {
                return Err(item.error(format!(
                    "empty range: `from` = `to` = {a}{which}; a sampled axis needs two different \
                     ends (use [set] for a fixed value)"
                )));
            }
            if kind == "loguniform" && (*a == 0.0 || *b == 0.0 || (*a < 0.0) != (*b < 0.0)) {
                return Err(item.error(format!(
                    "a loguniform axis needs nonzero `from` and `to` of the same sign{which}: they \
                     are the ends of the range (not exponents)"
                )));
            }
        }
        Ok(if kind == "uniform" {
            Dist::Uniform { from, to }
        } else {
            Dist::LogUniform { from, to }
        })
    }
}

/// One sampled axis: one or more parameters varied together by one coordinate of the sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledAxis {
    /// The parameters, in the order of the file.
    pub params: Vec<Param>,
    /// How the coordinate maps to their values.
    pub dist: Dist,
    /// The line of the axis in the study file.
    pub line: usize,
}

/// A study's sample: the sampler (one dimension per sampled axis) and the sampled axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// The points, in the sampled axes' order.
    pub sampler: Sampler,
    /// The sampled axes, in file order.
    pub axes: Vec<SampledAxis>,
    /// The line of `[sample]`.
    pub line: usize,
}

impl Sample {
    /// The number of sample points.
    pub fn count(&self) -> u64 {
        self.sampler.count()
    }

    /// The varied parameters' values of sample point `k`, in column order, into `out` (cleared),
    /// with the point's coordinates into `u` (one per axis).
    #[inline]
    pub fn values_into(&self, k: u64, u: &mut [f64], out: &mut Vec<f64>) {
        self.sampler.point(k, u);
        out.clear();
        for (a, &x) in self.axes.iter().zip(u.iter()) {
            for j in 0..a.params.len() {
                out.push(a.dist.value(j, x));
            }
        }
    }
}

/// The `[sample]` table, checked against the sampled axes (`axes`: their count and first line, when
/// the axes parsed): `Some(None)` for a study without a sample and without sampled axes.
pub(super) fn parse_sample(
    root: &Table<'_, '_>,
    axes: Option<&[SampledAxis]>,
    errs: &mut Vec<DocError>,
) -> Option<Option<(Sampler, usize)>> {
    let t = keep(errs, root.opt_table("sample"))?;
    let Some(t) = t else {
        if let Some(a) = axes.and_then(|a| a.first()) {
            let key = a.dist.kind();
            errs.push(DocError::Invalid {
                location: root.doc().location(Some(a.line)),
                key: format!("axis.{key}"),
                value: "(a table)".to_string(),
                rule: format!(
                    "a `{key}` axis is sampled: add a [sample] table (`method` = \"sobol\", \
                     \"random\" or \"latin\", `count`, `seed`)"
                ),
            });
            return None;
        }
        return Some(None);
    };
    let unknown = t.unknown_keys(&SAMPLE_KEYS, &[("n", "count"), ("samples", "count")]);
    let ok = unknown.is_empty();
    errs.extend(unknown);
    let line = t.line().unwrap_or(1);
    let method = t.require("method").and_then(|item| {
        let name = item.as_str()?;
        Method::from_name(name).ok_or_else(|| {
            let hint = crate::doc::closest(name, Method::NAMES)
                .map(|c| format!(" (did you mean \"{c}\"?)"))
                .unwrap_or_default();
            item.error(format!(
                "unknown sampling method{hint}; use one of {}",
                Method::NAMES.map(|m| format!("\"{m}\"")).join(", ")
            ))
        })
    });
    let method = keep(errs, method);
    let count_item = keep(errs, t.require("count"));
    let count = count_item.and_then(|item| {
        let c = keep(errs, item.as_i64())?;
        if c < 1 {
            errs.push(item.error("must be at least 1 (the number of sample points)"));
            return None;
        }
        Some((c as u64, item))
    });
    let seed = match t.get("seed") {
        None => Some(0),
        Some(item) => keep(errs, item.as_i64()).and_then(|s| {
            if s < 0 {
                errs.push(item.error("must be a whole number from 0 to 2^63 − 1"));
                None
            } else {
                Some(s as u64)
            }
        }),
    };
    let axes = axes?;
    if axes.is_empty() {
        if let Some(item) = root.get("sample") {
            errs.push(item.error(
                "a [sample] needs sampled axes: give an [[axis]] `uniform = { from, to }` or \
                 `loguniform = { from, to }`",
            ));
        }
        return None;
    }
    let (method, (count, count_item), seed) = (method?, count?, seed?);
    if !ok {
        return None;
    }
    let sampler =
        Sampler::new(method, count, axes.len(), seed).map_err(|e| count_item.error(e.to_string()));
    let sampler = keep(errs, sampler)?;
    Some(Some((sampler, line)))
}
