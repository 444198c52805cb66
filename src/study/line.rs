//! The `[[plot]]` tables of kind `line`: result or derived columns against one varied parameter
//! (the drawing is [`crate::plot::study`]'s).
//!
//! ```toml
//! [[plot]]
//! kind = "line"
//! x = "c"                                 # a varied parameter
//! y = ["weave_speed", "capsize_speed"]    # result or derived columns (one or more)
//! at = { lam_deg = 18 }                   # the other axes: the axis value nearest each
//! group = "w"                             # optional: one line per value of another axis
//! ```
//!
//! Unlike a map's, a line's `at` value is matched to the nearest value of its axis (the benchmark's
//! trail 0.08 m on a 200-value linspace); a value outside the axis is an error naming the axis and
//! its values.

use crate::doc::{DocError, Table, closest};

use super::plot_spec::{PlotKind, PlotParam, PlotSpec, default_name, parse_files};

/// The most `y` columns of one line plot, and the most lines (columns × group values).
const MOST_COLUMNS: usize = 8;
const MOST_LINES: usize = 24;

/// One `[[plot]]` table of kind `line`: `params` are the varied parameters, `columns` the result,
/// derived and sensitivity columns, `specs` the plots before it (for their names).
pub(super) fn parse_line(
    t: &Table<'_, '_>,
    params: &[PlotParam],
    columns: &[&str],
    specs: &[PlotSpec],
) -> Result<PlotSpec, DocError> {
    let kind_item = t.require("kind")?;
    for key in ["z", "levels", "colormap"] {
        if let Some(it) = t.get(key) {
            let rule = if key == "z" {
                "a line plot names its columns in `y`".to_string()
            } else {
                format!("`{key}` is for kind = \"map\"")
            };
            return Err(it.error(rule));
        }
    }
    let names: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
    let param = |key: &str| -> Result<Option<&PlotParam>, DocError> {
        let Some(it) = t.get(key) else {
            return Ok(None);
        };
        let n = it.as_str()?;
        let Some(p) = params.iter().find(|p| p.name == n) else {
            let hint = closest(n, names.iter().copied())
                .map(|s| format!("did you mean `{s}`? "))
                .unwrap_or_default();
            return Err(it.error(format!(
                "not a varied parameter of the study ({hint}varied: {})",
                names.join(", ")
            )));
        };
        if p.values.len() < 2 {
            return Err(it.error(format!(
                "`{n}` has only one value in this study; a line needs at least 2 along `{key}`"
            )));
        }
        Ok(Some(p))
    };
    t.require("x")?;
    let px = param("x")?.expect("x is required");
    let group = param("group")?;
    if let Some(g) = group
        && g.axis == px.axis
    {
        let it = t.require("group")?;
        return Err(it.error(format!(
            "`{}` is varied with `x` (`{}`) by one axis; `group` must be a parameter of another axis",
            g.name, px.name
        )));
    }
    // y: one or more columns.
    let it = t.require("y")?;
    let ys: Vec<&str> = match it.value() {
        toml::de::DeValue::String(_) => vec![it.as_str()?],
        _ => it.as_str_array()?,
    };
    if ys.is_empty() || ys.len() > MOST_COLUMNS {
        return Err(it.error(format!(
            "a line plot takes 1 to {MOST_COLUMNS} result or derived columns"
        )));
    }
    for (k, n) in ys.iter().enumerate() {
        if !columns.contains(n) {
            let hint = closest(n, columns.iter().copied())
                .map(|s| format!("did you mean `{s}`? "))
                .unwrap_or_default();
            let what = if names.contains(n) {
                "is a varied parameter; `y` takes result or derived columns"
            } else {
                "is not a result or derived column of this study"
            };
            return Err(it.error(format!(
                "`{n}` {what} ({hint}columns: {})",
                columns.join(", ")
            )));
        }
        if ys[..k].contains(n) {
            return Err(it.error(format!("`{n}` is named twice")));
        }
    }
    if let Some(g) = group
        && ys.len() * g.values.len() > MOST_LINES
    {
        return Err(t.require("group")?.error(format!(
            "{} values of `{}` × {} column(s) would draw more than {MOST_LINES} lines; \
             slice that axis with `at` or a smaller grid",
            g.values.len(),
            g.name,
            ys.len()
        )));
    }
    // at: the nearest value of each other axis.
    let mut at: Vec<(String, f64)> = Vec::new();
    let mut fixed: Vec<usize> = vec![px.axis];
    fixed.extend(group.map(|g| g.axis));
    if let Some(it) = t.get("at") {
        let at_t = it.as_table()?;
        for (k, line) in at_t.keys() {
            let Some(p) = params.iter().find(|p| p.name == k) else {
                return Err(DocError::UnknownKey {
                    location: at_t.doc().location(Some(line)),
                    key: at_t.path_of(k),
                    suggestion: closest(k, names.iter().copied()).map(str::to_string),
                });
            };
            let vi = at_t.require(k)?;
            let v = vi.as_f64()?;
            if fixed.contains(&p.axis) {
                return Err(vi.error(format!(
                    "`{k}` is varied by the axis of `x` or `group`, or fixed twice; `at` fixes each \
                     other axis once"
                )));
            }
            let v = p.values.nearest(v).map_err(|_| {
                vi.error(format!(
                    "outside the axis of `{k}` (its values: {})",
                    p.values.list()
                ))
            })?;
            fixed.push(p.axis);
            at.push((k.to_string(), v));
        }
    }
    if let Some(p) = params
        .iter()
        .find(|p| !fixed.contains(&p.axis) && p.values.len() > 1)
    {
        return Err(t.missing(
            "at",
            &format!(
                ": the study also varies `{}` ({}); fix it, e.g. at = {{ {} = … }}",
                p.name,
                p.values.list(),
                p.name
            ),
        ));
    }
    let z: Vec<String> = ys.iter().map(|s| s.to_string()).collect();
    let gname = group.map(|g| g.name.clone());
    let default = default_name(
        PlotKind::Line,
        &px.name,
        gname.as_deref().unwrap_or(""),
        &z,
        &at,
    );
    let (name, title, formats, look) = parse_files(t, &kind_item, default, specs)?;
    Ok(PlotSpec {
        kind: PlotKind::Line,
        x: px.name.clone(),
        y: String::new(),
        z,
        group: gname,
        levels: None,
        colormap: None,
        at,
        name,
        title,
        formats,
        look,
    })
}
