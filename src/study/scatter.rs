//! The `[[plot]]` tables of kind `scatter`: every design as a point, over any two numeric columns of
//! the designs table (a varied parameter, a result, a derived or a sensitivity column), coloured by
//! stability or by a third column. The picture of a sampled study, which has no grid; drawn by
//! [`crate::plot::study`].
//!
//! ```toml
//! [[plot]]
//! kind = "scatter"
//! x = "front_offset"            # any numeric column of the designs table
//! y = "lam_deg"
//! z = "stable_width"            # optional: colour by this column (default: by stability)
//! name = "scatter-lam-offset"   # default: scatter-<x>-<y>, or scatter-<z>-<x>-<y> with z
//! ```
//!
//! Up to 20 000 designs with values of x and y are drawn as translucent points in one shuffled
//! order, whatever their class; above that the scatter is binned: each cell of the plot coloured
//! by the stable fraction of its analysed designs (with `z`: by their mean of z). The keys are the
//! same for both views (`crate::plot::study`'s `scatter.rs` says how each is drawn).

use crate::doc::{DocError, Table, closest};

use super::plot_spec::{PlotKind, PlotSpec, default_name, parse_files};

/// A short list of column names for messages: all of up to 24, else the first 20 and a count.
fn name_list(columns: &[&str]) -> String {
    if columns.len() <= 24 {
        columns.join(", ")
    } else {
        format!(
            "{}, … ({} columns)",
            columns[..20].join(", "),
            columns.len()
        )
    }
}

/// One `[[plot]]` table of kind `scatter` (its unknown keys of the other kinds already refused):
/// `columns` are the numeric columns of the study's designs table, `specs` the plots before it.
///
/// # Errors
///
/// A [`DocError`] with the file, line, key, value and rule: `at` (a scatter draws every design), an
/// `x`, `y` or `z` that is no numeric column of the table (with the closest one), `y` equal to `x`,
/// a bad `name` or `formats`.
pub(super) fn parse_scatter(
    t: &Table<'_, '_>,
    columns: &[&str],
    specs: &[PlotSpec],
) -> Result<PlotSpec, DocError> {
    let kind_item = t.require("kind")?;
    if let Some(at) = t.get("at") {
        return Err(
            at.error("a scatter draws every design of the table: `at` is for `surface` and `map`")
        );
    }
    for key in ["group", "levels", "colormap"] {
        if let Some(it) = t.get(key) {
            return Err(it.error(format!(
                "a scatter has no `{key}` (it is for `line` or `map`)"
            )));
        }
    }
    let mut names: Vec<String> = Vec::with_capacity(3);
    for key in ["x", "y", "z"] {
        let it = match t.get(key) {
            Some(it) => it,
            None if key == "z" => break,
            None => t.require(key)?,
        };
        let n = it.as_str()?;
        if !columns.contains(&n) {
            let hint = closest(n, columns.iter().copied())
                .map(|s| format!("did you mean `{s}`? "))
                .unwrap_or_default();
            return Err(it.error(format!(
                "`{n}` is not a numeric column of this study's designs table ({hint}columns: {})",
                name_list(columns)
            )));
        }
        if key == "y" && names[0] == n {
            return Err(it.error("must differ from `x`"));
        }
        names.push(n.to_string());
    }
    let z: Vec<String> = names.get(2).cloned().into_iter().collect();
    let default = default_name(PlotKind::Scatter, &names[0], &names[1], &z, &[]);
    let (name, title, formats, look) = parse_files(t, &kind_item, default, specs)?;
    Ok(PlotSpec {
        kind: PlotKind::Scatter,
        x: names[0].clone(),
        y: names[1].clone(),
        z,
        group: None,
        levels: None,
        colormap: None,
        at: Vec::new(),
        name,
        title,
        formats,
        look,
    })
}
