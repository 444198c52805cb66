//! A study's `[search]` (or `[[search]]`, several): Nelder–Mead refinements of the best designs of
//! the sample or grid, each table checked on its own.
//!
//! | key | meaning |
//! | --- | --- |
//! | `objective`* | `"maximize COLUMN"` or `"minimize COLUMN"`: a numeric result column or a derived quantity |
//! | `starts` | how many of the best designs to start from (default 16) |
//! | `method` | `"nelder-mead"` (argmin's), the only one |
//! | `budget` | cost evaluations per start (default 1000) |
//! | `tolerance` | stop a start when the standard deviation of its simplex's objective values is below this (default 1e-12) |
//! | `min_stability` | 1/s: a design counts only where some speed has every eigenvalue's real part below −`min_stability`, certified (`max_stability ≤ −min_stability`; default 1e-6) |

use crate::doc::{DocError, Table, closest};

use super::keys::keep;

const SEARCH_KEYS: [&str; 6] = [
    "objective",
    "starts",
    "method",
    "budget",
    "tolerance",
    "min_stability",
];

/// The default `min_stability` (1/s): a margin far above rounding (the search's optima otherwise sit
/// on a stability boundary, with margins of 1e-13 1/s: neutral, not a bike anyone can build) and far
/// below any margin that matters to a rider (a time constant of 10⁶ s).
pub const DEFAULT_MIN_STABILITY: f64 = 1e-6;

/// The default number of starts.
pub const DEFAULT_STARTS: u64 = 16;

/// The default budget: cost evaluations per start.
pub const DEFAULT_BUDGET: u64 = 1000;

/// The most starts of one search.
pub const MAX_STARTS: u64 = 10_000;

/// The largest budget of one start.
pub const MAX_BUDGET: u64 = 10_000_000;

/// Whether a search maximizes or minimizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// The largest value.
    Maximize,
    /// The smallest value.
    Minimize,
}

impl Direction {
    /// `maximize` or `minimize`.
    pub fn as_str(self) -> &'static str {
        match self {
            Direction::Maximize => "maximize",
            Direction::Minimize => "minimize",
        }
    }

    /// Whether `a` is better than `b` (NaN is never better; anything beats NaN).
    pub fn better(self, a: f64, b: f64) -> bool {
        match self {
            _ if a.is_nan() => false,
            _ if b.is_nan() => true,
            Direction::Maximize => a > b,
            Direction::Minimize => a < b,
        }
    }
}

/// One checked `[search]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchSpec {
    /// Maximize or minimize.
    pub direction: Direction,
    /// The column or derived quantity.
    pub objective: String,
    /// How many of the best designs to start from.
    pub starts: u64,
    /// Cost evaluations per start.
    pub budget: u64,
    /// The standard deviation of the simplex's values below which a start stops.
    pub tolerance: f64,
    /// The margin (1/s) every design the search counts must have: at some speed every eigenvalue's
    /// real part is below −`min_stability`, certified.
    pub min_stability: f64,
    /// The line of the table.
    pub line: usize,
}

impl SearchSpec {
    /// `maximize stable_width`.
    pub fn describe(&self) -> String {
        format!("{} {}", self.direction.as_str(), self.objective)
    }

    /// The folder name of its `best/` bikes when a study has several searches: `maximize-stable_width`.
    pub fn slug(&self) -> String {
        format!("{}-{}", self.direction.as_str(), self.objective)
    }
}

/// The `[search]` tables (`[search]` or `[[search]]`), each checked on its own; `known` lists the
/// names an objective may take (the numeric result columns of the analysis and the derived
/// quantities). An empty list without the key.
pub(super) fn parse_searches(
    root: &Table<'_, '_>,
    known: &[&str],
    errs: &mut Vec<DocError>,
) -> Option<Vec<SearchSpec>> {
    let Some(item) = root.get("search") else {
        return Some(Vec::new());
    };
    let tables = match item.value() {
        toml::de::DeValue::Table(_) => keep(errs, item.as_table().map(|t| vec![t]))?,
        _ => keep(errs, item.as_table_array())?,
    };
    let mut out = Vec::with_capacity(tables.len());
    let mut ok = true;
    for t in &tables {
        match parse_search(t, known, errs) {
            Some(s) => {
                if let Some(prev) = out.iter().find(|p: &&SearchSpec| p.slug() == s.slug()) {
                    let at = t.get("objective").map(|i| {
                        i.error(format!(
                            "the same objective as the search at line {}: each search needs its own",
                            prev.line
                        ))
                    });
                    errs.extend(at);
                    ok = false;
                }
                out.push(s)
            }
            None => ok = false,
        }
    }
    ok.then_some(out)
}

fn parse_search(t: &Table<'_, '_>, known: &[&str], errs: &mut Vec<DocError>) -> Option<SearchSpec> {
    let unknown = t.unknown_keys(
        &SEARCH_KEYS,
        &[("goal", "objective"), ("evaluations", "budget")],
    );
    let before = errs.len();
    errs.extend(unknown);
    let line = t.line().unwrap_or(1);
    let objective = t.require("objective").and_then(|item| {
        let text = item.as_str()?;
        let mut words = text.split_whitespace();
        let (Some(dir), Some(name), None) = (words.next(), words.next(), words.next()) else {
            return Err(item.error(
                "write `maximize NAME` or `minimize NAME`, NAME a result column or a derived \
                 quantity, e.g. \"maximize stable_width\"",
            ));
        };
        let direction = match dir {
            "maximize" | "maximise" | "max" => Direction::Maximize,
            "minimize" | "minimise" | "min" => Direction::Minimize,
            _ => {
                return Err(item.error(format!(
                    "`{dir}`: the objective starts with `maximize` or `minimize`"
                )));
            }
        };
        if !known.contains(&name) {
            let column = crate::analysis::ResultColumn::named(name);
            let hint = match column.map(|c| c.presence) {
                Some(crate::analysis::Presence::Margins) => {
                    "; it needs `[analysis] margins = true`".to_string()
                }
                Some(crate::analysis::Presence::DoubleRoots) => {
                    "; it needs `[analysis] double_roots = true`".to_string()
                }
                _ => closest(name, known.iter().copied())
                    .map(|c| format!(" (did you mean `{c}`?)"))
                    .unwrap_or_default(),
            };
            return Err(item.error(format!(
                "`{name}` is not a numeric result column of this analysis nor a derived \
                 quantity{hint}"
            )));
        }
        Ok((direction, name.to_string()))
    });
    let objective = keep(errs, objective);
    let count = |key: &str, default: u64, max: u64, errs: &mut Vec<DocError>| -> Option<u64> {
        let Some(item) = t.get(key) else {
            return Some(default);
        };
        let n = keep(errs, item.as_i64())?;
        if n < 1 || n as u64 > max {
            errs.push(item.error(format!("must be a whole number from 1 to {max}")));
            return None;
        }
        Some(n as u64)
    };
    let starts = count("starts", DEFAULT_STARTS, MAX_STARTS, errs);
    let budget = count("budget", DEFAULT_BUDGET, MAX_BUDGET, errs);
    if let Some(item) = t.get("method") {
        let m = keep(errs, item.as_str());
        if let Some(m) = m
            && m != "nelder-mead"
        {
            errs.push(item.error("the only search method is \"nelder-mead\""));
        }
    }
    let tolerance = match t.get("tolerance") {
        None => Some(1e-12),
        Some(item) => keep(errs, item.as_f64()).and_then(|x| {
            if x >= 0.0 {
                Some(x)
            } else {
                errs.push(item.error("must be 0 or more"));
                None
            }
        }),
    };
    let min_stability = match t.get("min_stability") {
        None => Some(DEFAULT_MIN_STABILITY),
        Some(item) => keep(errs, item.as_f64()).and_then(|x| {
            if x >= 0.0 && x.is_finite() {
                Some(x)
            } else {
                errs.push(item.error(
                    "must be 0 or more (1/s): the margin every design the search reports has, \
                     max_stability <= -min_stability",
                ));
                None
            }
        }),
    };
    let (direction, objective) = objective?;
    if errs.len() != before {
        return None;
    }
    Some(SearchSpec {
        direction,
        objective,
        starts: starts?,
        budget: budget?,
        tolerance: tolerance?,
        min_stability: min_stability?,
        line,
    })
}
