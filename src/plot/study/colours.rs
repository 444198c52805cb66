//! The colour scales of maps (`colormap`): YlGn (the default of an unsigned column), viridis,
//! cividis, and a blue–white–red diverging scale whose centre (t = 0.5) is white, for signed columns
//! (the value 0 at the centre).

use crate::analysis::col;
use crate::plot::style::ramp;
use crate::study::plot::Colormap;
use plotters::style::RGBColor;

/// Pale yellow to dark green (ColorBrewer YlGn).
const GREEN: [(u8, u8, u8); 8] = [
    (247, 252, 185),
    (217, 240, 163),
    (173, 221, 142),
    (120, 198, 121),
    (65, 171, 93),
    (35, 132, 67),
    (0, 104, 55),
    (0, 69, 41),
];

/// Viridis (matplotlib's, van der Walt and Smith), 9 stops.
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// Cividis (Nuñez, Anderton and Renslow 2018), 10 stops.
const CIVIDIS: [(u8, u8, u8); 10] = [
    (0, 34, 78),
    (18, 53, 112),
    (59, 73, 108),
    (87, 93, 109),
    (112, 113, 115),
    (138, 134, 120),
    (165, 156, 116),
    (195, 180, 105),
    (225, 205, 84),
    (254, 232, 56),
];

/// Blue (t = 0) through white (t = 0.5) to red (t = 1) (ColorBrewer RdBu, 11 classes, reversed).
const DIVERGING: [(u8, u8, u8); 11] = [
    (5, 48, 97),
    (33, 102, 172),
    (67, 147, 195),
    (146, 197, 222),
    (209, 229, 240),
    (247, 247, 247),
    (253, 219, 199),
    (244, 165, 130),
    (214, 96, 77),
    (178, 24, 43),
    (103, 0, 31),
];

/// The colour of `map` at `t` in [0, 1].
pub(super) fn colour(map: Colormap, t: f64) -> RGBColor {
    match map {
        Colormap::Green => ramp(&GREEN, t),
        Colormap::Viridis => ramp(&VIRIDIS, t),
        Colormap::Cividis => ramp(&CIVIDIS, t),
        Colormap::Diverging => ramp(&DIVERGING, t),
    }
}

/// The default scale of the column `name` whose values span `lo`..`hi`: diverging for a signed
/// column (`max_stability`, a sensitivity `d_…`, or values of both signs), else YlGn.
pub(super) fn default_for(name: &str, lo: f64, hi: f64) -> Colormap {
    let signed = name == col::max_stability || name.starts_with("d_") || (lo < 0.0 && hi > 0.0);
    if signed {
        Colormap::Diverging
    } else {
        Colormap::Green
    }
}

/// The range of a diverging scale over `lo`..`hi`: symmetric about 0, so that 0 is its centre.
pub(super) fn centred(lo: f64, hi: f64) -> (f64, f64) {
    let m = lo.abs().max(hi.abs());
    if m > 0.0 { (-m, m) } else { (-1.0, 1.0) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_diverging_scale_maps_0_to_its_white_centre() {
        let (lo, hi) = centred(-0.3, 2.0);
        assert_eq!((lo, hi), (-2.0, 2.0));
        let t = (0.0 - lo) / (hi - lo);
        assert_eq!(t, 0.5);
        assert_eq!(colour(Colormap::Diverging, t), RGBColor(247, 247, 247));
        // Negative blue, positive red.
        let (b, r) = (
            colour(Colormap::Diverging, 0.1),
            colour(Colormap::Diverging, 0.9),
        );
        assert!(b.2 > b.0 && r.0 > r.2);
        assert_eq!(
            default_for("max_stability", -3.0, -1.0),
            Colormap::Diverging
        );
        assert_eq!(default_for("stable_width", 0.0, 4.0), Colormap::Green);
        assert_eq!(colour(Colormap::Green, 0.0), RGBColor(247, 252, 185));
    }
}
