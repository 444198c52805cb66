//! A map's `levels` and `colormap` keys (`[[plot]]` of kind `map`).

use crate::doc::{DocError, Table, closest};

use super::plot::PlotKind;

/// A map's colour scale (`colormap = "…"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Colormap {
    /// Pale yellow to dark green (ColorBrewer YlGn): the default of an unsigned column.
    Green,
    /// Viridis (perceptually uniform, dark blue to yellow).
    Viridis,
    /// Cividis (perceptually uniform, readable with colour-vision deficiency).
    Cividis,
    /// Blue–white–red, white at 0 (ColorBrewer RdBu): the default of a signed column.
    Diverging,
}

impl Colormap {
    /// The names of `colormap`, in order.
    pub const NAMES: [&'static str; 4] = ["green", "viridis", "cividis", "diverging"];

    /// The colour scale named `name`.
    pub fn named(name: &str) -> Option<Colormap> {
        Some(match name {
            "green" => Colormap::Green,
            "viridis" => Colormap::Viridis,
            "cividis" => Colormap::Cividis,
            "diverging" => Colormap::Diverging,
            _ => return None,
        })
    }
}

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
