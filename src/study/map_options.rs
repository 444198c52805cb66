//! A map's `levels` and `colormap` keys (`[[plot]]` of kind `map`).

use crate::doc::{DocError, Table, closest};

use super::plot_spec::{Colormap, PlotKind};

/// A map's `levels` (finite numbers, ascending, at least one) and `colormap` (one of
/// [`Colormap::NAMES`]); either on another kind is an error.
pub(super) fn map_options(
    t: &Table<'_, '_>,
    kind: PlotKind,
) -> Result<(Option<Vec<f64>>, Option<Colormap>), DocError> {
    let mut levels = None;
    if let Some(it) = t.get("levels") {
        if kind != PlotKind::Map {
            return Err(it.error("`levels` is for kind = \"map\" (its contour levels)"));
        }
        let v = it.as_f64_array()?;
        if v.is_empty() || v.iter().any(|x| !x.is_finite()) || v.windows(2).any(|w| w[1] <= w[0]) {
            return Err(it.error("contour levels must be finite numbers, at least one, ascending"));
        }
        levels = Some(v);
    }
    let mut colormap = None;
    if let Some(it) = t.get("colormap") {
        if kind != PlotKind::Map {
            return Err(it.error("`colormap` is for kind = \"map\""));
        }
        let n = it.as_str()?;
        colormap = Some(Colormap::named(n).ok_or_else(|| {
            let hint = closest(n, Colormap::NAMES)
                .map(|s| format!("did you mean `{s}`? "))
                .unwrap_or_default();
            it.error(format!(
                "not a colour scale ({hint}one of: {})",
                Colormap::NAMES.join(", ")
            ))
        })?);
    }
    Ok((levels, colormap))
}
