//! A study's derived columns (`[output] derived`) and constraints (`[constraints] where`).
//!
//! A constraint compares two expressions ([`crate::expr`]) over names, looked up in this order:
//! the varied parameters by their names in the study (the file's units: degrees for `_deg` names),
//! the 25 benchmark parameters and g ([`Benchmark::NAMES`], SI units), then the derived quantities
//! ([`crate::derived`]). A design that breaks one is not analysed: its row stays, with status
//! `excluded`, the first broken constraint as its reason and no results (its derived columns are
//! still written), so design indices do not depend on the constraints.

use crate::benchmark::Benchmark;
use crate::bike::Bike;
use crate::derived::{self, Quantity};
use crate::doc::{DocError, Item, Table, closest};
use crate::expr::{CompiledConstraint, Constraint};
use crate::stability::SensParam;

use super::keys::keep;

/// A checked constraint.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyConstraint {
    /// As written.
    pub text: String,
    /// Over the slots of [`slots_into`].
    pub compiled: CompiledConstraint,
}

/// The slot of `name` for a study varying `params` (see the module documentation).
pub fn slot_of(name: &str, params: &[&str]) -> Option<usize> {
    let n = params.len();
    params
        .iter()
        .position(|p| *p == name)
        .or_else(|| {
            Benchmark::NAMES
                .iter()
                .position(|p| *p == name)
                .map(|i| n + i)
        })
        .or_else(|| derived::index_of(name).map(|i| n + Benchmark::COUNT + i))
}

/// The values of every slot: the varied parameters' `values`, then the benchmark parameters and the
/// derived quantities of `b`, into `out` (cleared).
pub fn slots_into(values: &[f64], b: &Benchmark, out: &mut Vec<f64>) {
    out.clear();
    out.extend_from_slice(values);
    out.extend_from_slice(&b.to_array());
    out.extend_from_slice(&derived::values(b));
}

/// `[output] derived`: the derived quantities to write as columns, after the results; `"all"` for
/// every one but those that are a varied parameter's column already (`varied`, where known: a
/// JBike6 bike's `trail`, `head_angle_deg`), which a list may not name.
pub(super) fn parse_derived(
    root: &Table<'_, '_>,
    varied: Option<&[&str]>,
    errs: &mut Vec<DocError>,
) -> Option<Vec<&'static Quantity>> {
    let is_varied = |name: &str| varied.is_some_and(|v| v.contains(&name));
    let Ok(Some(t)) = root.opt_table("output") else {
        // No table, or not a table (parse_output says so).
        return Some(Vec::new());
    };
    let Some(item) = t.get("derived") else {
        return Some(Vec::new());
    };
    if let Ok("all") = item.as_str() {
        return Some(
            derived::QUANTITIES
                .iter()
                .filter(|q| !is_varied(q.name))
                .collect(),
        );
    }
    let names = keep(errs, item.as_str_array())?;
    let mut out: Vec<&'static Quantity> = Vec::new();
    let before = errs.len();
    for name in names {
        match derived::named(name) {
            Some(q) if out.iter().any(|o| o.name == q.name) => {
                errs.push(item.error(format!("`{name}` is named twice")));
            }
            Some(q) if is_varied(q.name) => errs.push(item.error(format!(
                "`{name}` is a varied parameter of this study: its column is in the table already, \
                 with the same value; leave it out"
            ))),
            Some(q) => out.push(q),
            None if name == "all" => errs.push(item.error(
                "for every derived quantity write `derived = \"all\"`, a string, not a list",
            )),
            None => {
                let hint = derived::closest(name)
                    .map(|c| format!("; did you mean `{c}`?"))
                    .unwrap_or_default();
                errs.push(item.error(format!(
                    "`{name}` is not a derived quantity (they are {}){hint}",
                    derived::NAMES.join(", ")
                )));
            }
        }
    }
    (errs.len() == before).then_some(out)
}

/// `[analysis] sensitivities`: the parameters whose derivatives of the weave and capsize speeds and
/// the stable width are written as columns, each resolved on the base bike (benchmark symbols and
/// `lam_deg`; `"all"` for the 26 benchmark parameters).
pub(super) fn parse_sensitivities(
    root: &Table<'_, '_>,
    base: Option<&Bike>,
    errs: &mut Vec<DocError>,
) -> Option<Vec<SensParam>> {
    let Ok(Some(t)) = root.opt_table("analysis") else {
        return Some(Vec::new());
    };
    let Some(item) = t.get("sensitivities") else {
        return Some(Vec::new());
    };
    if let Ok("all") = item.as_str() {
        return Some(SensParam::ALL.to_vec());
    }
    let names = keep(errs, item.as_str_array())?;
    let base = base?;
    let mut out: Vec<SensParam> = Vec::new();
    let before = errs.len();
    for name in names {
        match base.sensitivity_param(name) {
            Ok(p) if out.contains(&p) => errs.push(item.error(format!("`{name}` is named twice"))),
            Ok(p) => out.push(p),
            Err(e) => errs.push(item.error(e.to_string())),
        }
    }
    (errs.len() == before).then_some(out)
}

/// `[constraints] where`: each constraint parsed and its names resolved against the varied
/// parameters `params` (when the axes parsed) and the fixed names.
pub(super) fn parse_constraints(
    root: &Table<'_, '_>,
    params: Option<&[&str]>,
    errs: &mut Vec<DocError>,
) -> Option<Vec<StudyConstraint>> {
    let t = keep(errs, root.opt_table("constraints"))?;
    let Some(t) = t else {
        return Some(Vec::new());
    };
    let unknown = t.unknown_keys(&["where"], &[("constraints", "where")]);
    let ok = unknown.is_empty();
    errs.extend(unknown);
    let item = keep(errs, t.require("where"))?;
    let texts = keep(errs, item.as_str_array())?;
    let params = params?;
    let mut out = Vec::with_capacity(texts.len());
    let before = errs.len();
    for text in texts {
        match constraint(&item, text, params) {
            Ok(c) => out.push(c),
            Err(e) => errs.push(e),
        }
    }
    (ok && errs.len() == before).then_some(out)
}

fn constraint(
    item: &Item<'_, '_>,
    text: &str,
    params: &[&str],
) -> Result<StudyConstraint, DocError> {
    let at = |rule: String| item.error(format!("`{text}`: {rule}"));
    let c = Constraint::parse(text).map_err(|e| at(e.to_string()))?;
    let compiled = c.resolve(|n| slot_of(n, params)).map_err(|e| {
        let all = params
            .iter()
            .copied()
            .chain(Benchmark::NAMES)
            .chain(derived::NAMES);
        let hint = if crate::analysis::ResultColumn::named(&e.name).is_some() {
            format!(
                "; `{}` is a result, and constraints are checked before a design is analysed \
                 (a search's objective or a plot can use it)",
                e.name
            )
        } else {
            closest(&e.name, all)
                .map(|c| format!("; did you mean `{c}`?"))
                .unwrap_or_default()
        };
        at(format!(
            "{e}: a constraint names varied parameters, benchmark parameters or derived \
             quantities{hint}"
        ))
    })?;
    Ok(StudyConstraint {
        text: text.to_string(),
        compiled,
    })
}
