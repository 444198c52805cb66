//! A study's `[[axis]]` tables: each checked on its own (its keys, its parameters resolved on the
//! base bike and claimed once, its grid), so that every bad axis gives its error.

use crate::bike::Bike;
use crate::doc::{DocError, Document, Item, Table};

use super::error::StudyError;
use super::keys::{claim, keep, numbers, param_unit, resolve};
use super::sample::{Dist, Sample, SampledAxis};
use super::{Axis, Grid, Limits, Param, range_count};

const AXIS_KEYS: [&str; 8] = [
    "param",
    "params",
    "values",
    "linspace",
    "logspace",
    "range",
    "uniform",
    "loguniform",
];

/// The ways of giving an axis's values: a grid's four, then a sample's two.
const KINDS: [&str; 6] = [
    "values",
    "linspace",
    "logspace",
    "range",
    "uniform",
    "loguniform",
];

/// A checked `[[axis]]` table: a grid, or a dimension of the sample.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum AnyAxis {
    /// `values`, `linspace`, `logspace` or `range`.
    Grid(Axis),
    /// `uniform` or `loguniform`.
    Sampled(SampledAxis),
}

/// The parameter names of an `[[axis]]` table, and the item that names them.
fn axis_names<'a, 'i>(t: &Table<'a, 'i>) -> Result<(Vec<String>, Item<'a, 'i>), DocError> {
    match (t.get("param"), t.get("params")) {
        (Some(_), Some(p)) => Err(p.error("give `param` (one) or `params` (several), not both")),
        (Some(p), None) => Ok((vec![p.as_str()?.to_string()], p)),
        (None, Some(p)) => {
            let v = p.as_str_array()?;
            if v.is_empty() {
                return Err(p.error("must name at least one parameter"));
            }
            Ok((v.into_iter().map(str::to_string).collect(), p))
        }
        (None, None) => Err(t.missing("param", " (or `params` for several varied together)")),
    }
}

/// The `[[axis]]` tables of a study (none without the key).
fn axis_tables<'a, 'i>(root: &Table<'a, 'i>) -> Result<Vec<Table<'a, 'i>>, DocError> {
    let Some(item) = root.get("axis") else {
        return Ok(Vec::new());
    };
    if matches!(item.value(), toml::de::DeValue::Table(_)) {
        return Err(item.error("write each axis as an `[[axis]]` table (two brackets)"));
    }
    item.as_table_array()
}

/// The `[[axis]]` tables, each checked on its own, their errors kept in `errs`; `None` when one has
/// an error. Without a bike (`base` is `None`: it failed to load) only what needs no bike is checked
/// (keys, `param` or `params`, the grid), and the axes have no `params`. The grid axes and the
/// sampled axes, each in file order.
pub(super) fn parse_axes(
    root: &Table<'_, '_>,
    base: Option<&Bike>,
    used: &mut Vec<(usize, String, String)>,
    errs: &mut Vec<DocError>,
) -> Option<(Vec<Axis>, Vec<SampledAxis>)> {
    let axes = checked_axes(root, base, used, errs)?;
    let mut grid = Vec::new();
    let mut sampled = Vec::new();
    for (_, a) in axes {
        match a {
            AnyAxis::Grid(a) => grid.push(a),
            AnyAxis::Sampled(a) => sampled.push(a),
        }
    }
    Some((grid, sampled))
}

/// The parameter names of each axis, checked without a bike, as [`parse_axes`] checks them.
pub(super) fn axis_names_of(
    root: &Table<'_, '_>,
    errs: &mut Vec<DocError>,
) -> Option<Vec<Vec<String>>> {
    let axes = checked_axes(root, None, &mut Vec::new(), errs)?;
    Some(axes.into_iter().map(|(names, _)| names).collect())
}

fn checked_axes(
    root: &Table<'_, '_>,
    base: Option<&Bike>,
    used: &mut Vec<(usize, String, String)>,
    errs: &mut Vec<DocError>,
) -> Option<Vec<(Vec<String>, AnyAxis)>> {
    let tables = keep(errs, axis_tables(root))?;
    let mut axes = Vec::with_capacity(tables.len());
    let mut ok = true;
    for (n, t) in tables.iter().enumerate() {
        match check_axis(t, n, base, used, errs) {
            Some(a) => axes.push(a),
            None => ok = false,
        }
    }
    ok.then_some(axes)
}

/// Axis `n`: an unknown key is its only error (the grid may be under a misspelt name); else the
/// names, then each parameter and the grid, independently.
fn check_axis(
    t: &Table<'_, '_>,
    n: usize,
    base: Option<&Bike>,
    used: &mut Vec<(usize, String, String)>,
    errs: &mut Vec<DocError>,
) -> Option<(Vec<String>, AnyAxis)> {
    let unknown = t.unknown_keys(&AXIS_KEYS, &[]);
    if !unknown.is_empty() {
        errs.extend(unknown);
        return None;
    }
    let line = t.line().unwrap_or(1);
    let (names, names_item) = keep(errs, axis_names(t))?;
    let before = errs.len();
    let mut params = Vec::with_capacity(names.len());
    if let Some(base) = base {
        for name in &names {
            let r = resolve(base, name, &names_item).and_then(|id| {
                let place = format!("varied by axis[{n}] (line {line})");
                claim(used, id, name, place, &names_item).map(|()| id)
            });
            if let Some(id) = keep(errs, r) {
                params.push(Param {
                    name: name.clone(),
                    id,
                    unit: param_unit(base, id),
                });
            }
        }
    }
    let sampled = t.contains("uniform") || t.contains("loguniform");
    let any = if sampled && kinds_given(t).len() == 1 {
        keep(errs, Dist::parse(t, names.len())).map(|dist| {
            AnyAxis::Sampled(SampledAxis {
                params: params.clone(),
                dist,
                line,
            })
        })
    } else {
        keep(errs, parse_grid(t, names.len(), t.get("params").is_some())).map(|grid| {
            AnyAxis::Grid(Axis {
                params: params.clone(),
                grid,
                line,
            })
        })
    };
    match any {
        Some(any) if errs.len() == before => Some((names, any)),
        _ => None,
    }
}

/// The keys of [`KINDS`] that `t` has.
fn kinds_given(t: &Table<'_, '_>) -> Vec<&'static str> {
    KINDS.into_iter().filter(|key| t.contains(key)).collect()
}

/// The grid of an axis of `k` parameters (`multi`: given as `params`).
fn parse_grid(t: &Table<'_, '_>, k: usize, multi: bool) -> Result<Grid, DocError> {
    let kinds = kinds_given(t);
    if kinds.len() > 1 {
        let second = t.get(kinds[1]).ok_or_else(|| t.missing(kinds[1], ""))?;
        return Err(second.error(format!(
            "give one of `values`, `linspace`, `logspace`, `range` (a grid), `uniform` or \
             `loguniform` (sampled), not both `{}` and `{}`",
            kinds[0], kinds[1]
        )));
    }
    let Some(&kind) = kinds.first() else {
        return Err(t.missing(
            "values",
            " (or `linspace`, `logspace`, `range`, or for a sampled axis `uniform` or \
             `loguniform`: the values of the axis)",
        ));
    };
    let item = t.require(kind)?;
    match kind {
        "values" => {
            let values = if multi {
                let rows = item.as_f64_rows().map_err(|_| {
                    item.error(format!(
                        "must be an array of arrays of {k} numbers, one array per step, e.g. [[{}], …]",
                        vec!["x"; k].join(", ")
                    ))
                })?;
                let mut flat = Vec::with_capacity(rows.len() * k);
                for (i, r) in rows.iter().enumerate() {
                    if r.len() != k {
                        return Err(item.error(format!(
                            "element {i} has {} numbers; each must have {k}, one per parameter of `params`",
                            r.len()
                        )));
                    }
                    flat.extend_from_slice(r);
                }
                flat
            } else {
                item.as_f64_array()?
            };
            if values.is_empty() {
                return Err(item.error("empty: give at least one value"));
            }
            Ok(Grid::Values { k, values })
        }
        "linspace" | "logspace" => {
            let s = item.as_table()?;
            s.check_keys(&["from", "to", "count"])?;
            let from = numbers(&s, "from", k)?;
            let to = numbers(&s, "to", k)?;
            let count_item = s.require("count")?;
            let count = count_item.as_i64()?;
            if count < 2 {
                return Err(count_item.error(
                    "must be at least 2 (for a single value, use `values = [x]` or [set])",
                ));
            }
            if from.iter().zip(&to).all(|(a, b)| a == b) {
                return Err(item.error(format!(
                    "empty range: `from` and `to` are equal, so all {count} values would be the same"
                )));
            }
            if kind == "logspace" {
                for (j, (a, b)) in from.iter().zip(&to).enumerate() {
                    if *a == 0.0 || *b == 0.0 || (*a < 0.0) != (*b < 0.0) {
                        let which = if k > 1 {
                            format!(" (parameter {j})")
                        } else {
                            String::new()
                        };
                        return Err(item.error(format!(
                            "a logspace needs nonzero `from` and `to` of the same sign{which}: they are \
                             the first and last values (not exponents)"
                        )));
                    }
                }
                Ok(Grid::Logspace {
                    from,
                    to,
                    n: count as u64,
                })
            } else {
                Ok(Grid::Linspace {
                    from,
                    to,
                    n: count as u64,
                })
            }
        }
        _ => {
            let s = item.as_table()?;
            s.check_keys(&["from", "to", "step"])?;
            let from = numbers(&s, "from", k)?;
            let to = numbers(&s, "to", k)?;
            let step = numbers(&s, "step", k)?;
            let step_item = s.require("step")?;
            let mut n: Option<f64> = None;
            let mut last = Vec::with_capacity(k);
            for j in 0..k {
                let which = if k > 1 {
                    format!(" (parameter {j})")
                } else {
                    String::new()
                };
                if step[j] == 0.0 {
                    return Err(step_item.error(format!("the step must not be 0{which}")));
                }
                // A step towards `to` that the values cannot resolve: say so (not "goes away from
                // `to`"), with the count in scientific form.
                let m = from[j].abs().max(to[j].abs());
                let q = (to[j] - from[j]) / step[j];
                if from[j] != to[j]
                    && (to[j] - from[j]).signum() == step[j].signum()
                    && (m + step[j].abs() == m || q.is_infinite())
                {
                    let count = if q.is_finite() {
                        format!("about {:.3e} values", q + 1.0)
                    } else {
                        "more values than a float can count (over 1.8e308)".to_string()
                    };
                    return Err(step_item.error(format!(
                        "the step is below the rounding of the values ({m} + step rounds to {m}, so \
                         values would repeat){which}; the range would have {count}"
                    )));
                }
                let Some((nj, hits)) = range_count(from[j], to[j], step[j]) else {
                    let rule = if from[j] == to[j] {
                        format!(
                            "empty range: `from` = `to`{which}; use `values = [x]` for one value"
                        )
                    } else {
                        format!(
                            "empty range: the step {} goes away from `to`{which}; its sign must be that of `to` - `from`",
                            short(step[j])
                        )
                    };
                    return Err(item.error(rule));
                };
                if let Some(n0) = n
                    && n0 != nj
                {
                    return Err(item.error(format!(
                        "the parameters of the axis must have the same number of values: parameter 0 \
                         has {n0}, parameter {j} has {nj}"
                    )));
                }
                n = Some(nj);
                last.push(if hits {
                    to[j]
                } else {
                    from[j] + (nj - 1.0) * step[j]
                });
            }
            let n = n.unwrap_or(1.0);
            if n > 1e18 {
                return Err(item.error(format!(
                    "the range has {n:.3e} values, too many (at most 1e18)"
                )));
            }
            Ok(Grid::Range {
                from,
                step,
                last,
                n: n as u64,
            })
        }
    }
}

/// A number as written (`0.01`), or in scientific form when that is shorter (`-1e-300`, not 300
/// digits).
fn short(x: f64) -> String {
    let plain = format!("{x}");
    let sci = format!("{x:e}");
    if sci.len() < plain.len() { sci } else { plain }
}

/// The number of designs, the product of the sample's count and the axis lengths, within `limits`.
pub(super) fn count_designs(
    doc: &Document<'_>,
    axes: &[Axis],
    sample: Option<&Sample>,
    limits: Limits,
) -> Result<u64, StudyError> {
    let lens: Vec<u64> = sample
        .map(Sample::count)
        .into_iter()
        .chain(axes.iter().map(Axis::len))
        .collect();
    let mut designs: Option<u64> = Some(1);
    for &n in &lens {
        designs = designs.and_then(|d| d.checked_mul(n));
    }
    let first_line = sample.map(|s| s.line).or(axes.first().map(|a| a.line));
    let location = doc.location(first_line);
    let factors = || {
        lens.iter()
            .map(u64::to_string)
            .collect::<Vec<_>>()
            .join(" × ")
    };
    match designs {
        Some(d) if d <= limits.max_designs => Ok(d),
        Some(d) => Err(StudyError::TooManyDesigns {
            location,
            designs: if lens.len() > 1 {
                format!("{} = {d}", factors())
            } else {
                d.to_string()
            },
            limit: limits.max_designs,
        }),
        None => Err(StudyError::TooManyDesigns {
            location,
            designs: format!("{} > 2^64", factors()),
            limit: limits.max_designs,
        }),
    }
}
