//! The helpers of the section parsers, below all of them: keep an error and go on ([`keep`]), a
//! section's table with its unknown keys ([`section`]), a parameter name resolved on the base bike
//! ([`resolve`]) with its unit ([`param_unit`]) and claimed once ([`claim`]), and the numbers of a
//! key given once or per parameter ([`numbers`]).

use std::fmt::Write as _;

use crate::bike::{Bike, BikeError, Description, ParamId};
use crate::doc::{DocError, Item, Table};

/// The value of `r`, or `None` with its error kept in `errs`.
pub(super) fn keep<T>(errs: &mut Vec<DocError>, r: Result<T, DocError>) -> Option<T> {
    r.map_err(|e| errs.push(e)).ok()
}

/// The table `key` of `root` (`None` inside when absent), its unknown keys kept in `errs`; `None`
/// when `key` is not a table.
pub(super) fn section<'a, 'i>(
    root: &Table<'a, 'i>,
    key: &str,
    allowed: &[&str],
    errs: &mut Vec<DocError>,
) -> Option<Option<Table<'a, 'i>>> {
    let t = keep(errs, root.opt_table(key))?;
    if let Some(t) = &t {
        errs.extend(t.unknown_keys(allowed, &[]));
    }
    Some(t)
}

/// The unit of a parameter in the file's units.
pub(super) fn param_unit(bike: &Bike, id: ParamId) -> &'static str {
    if id.degrees() {
        return "deg";
    }
    match &bike.description {
        Description::Benchmark(_) => crate::bike::Benchmark::UNITS
            .get(id.slot())
            .copied()
            .unwrap_or(""),
        Description::Jbike6(_) => {
            let names = bike.param_names();
            let name = names.get(id.slot()).map(String::as_str).unwrap_or("");
            let last = name.rsplit('.').next().unwrap_or(name);
            match last {
                "g" => "m/s^2",
                "mass" => "kg",
                "head_angle" | "alpha" => "rad",
                "Ixx" | "Izz" | "I11" | "I22" => "kg m^2",
                _ => "m",
            }
        }
    }
}

/// Resolve a parameter name on the base bike; an unknown name is an error at `item`.
pub(super) fn resolve(bike: &Bike, name: &str, item: &Item<'_, '_>) -> Result<ParamId, DocError> {
    bike.param_id(name).map_err(|e| match e {
        BikeError::UnknownParam {
            format, suggestion, ..
        } => {
            let mut rule = format!("unknown parameter of a {format} bike");
            if let Some(s) = suggestion {
                let _ = write!(rule, "; did you mean `{s}`?");
            } else {
                let _ = write!(
                    rule,
                    " (the names are those of its bike file: {}, with `_deg` for angles in degrees)",
                    bike.param_names().join(", ")
                );
            }
            item.error(rule)
        }
        other => item.error(other.to_string()),
    })
}

/// Check that a parameter is not used twice (by slot), and record it.
pub(super) fn claim(
    used: &mut Vec<(usize, String, String)>,
    id: ParamId,
    name: &str,
    place: String,
    item: &Item<'_, '_>,
) -> Result<(), DocError> {
    if let Some((_, other, at)) = used.iter().find(|(s, _, _)| *s == id.slot()) {
        let same = if other == name {
            format!("`{name}`")
        } else {
            format!("`{name}` (the same parameter as `{other}`)")
        };
        return Err(item.error(format!(
            "duplicate: {same} is already {at}; a parameter may be set or varied only once"
        )));
    }
    used.push((id.slot(), name.to_string(), place));
    Ok(())
}

/// `key` of `t` as `k` numbers: one number (the same for every parameter) or an array of `k`.
pub(super) fn numbers(t: &Table<'_, '_>, key: &str, k: usize) -> Result<Vec<f64>, DocError> {
    let item = t.require(key)?;
    if let toml::de::DeValue::Array(_) = item.value() {
        let v = item.as_f64_array()?;
        if v.len() != k {
            return Err(item.error(format!(
                "must have {k} numbers, one per parameter of the axis (or be one number for all)"
            )));
        }
        Ok(v)
    } else {
        Ok(vec![item.as_f64()?; k])
    }
}
