//! The eigenvalue plots draw their data unrounded: the SVG's curves, markers and diamonds have the
//! coordinates the data map to, not whole layout pixels.

use super::{EigOptions, SpeedRange, eig, eig4};
use crate::bike::Benchmark;
use crate::linear::Matrices;
use crate::plot::style::{CAPSIZE, CASTOR, DOUBLE, WEAVE};
use plotters::style::RGBColor;

fn benchmark() -> Matrices {
    Matrices::from_benchmark(&Benchmark::meijaard2007())
}

/// `c` as the SVG writes it.
fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// The value of the attribute `name` in the element `el`.
fn attr<'a>(el: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = el.find(&key)? + key.len();
    el[start..].split('"').next()
}

/// The coordinates (x and y, each) of the elements `tag` of `svg` whose `paint` attribute is `c`:
/// the `points` of polylines and polygons, the centres of circles.
fn coordinates(svg: &str, tag: &str, paint: &str, c: RGBColor) -> Vec<Vec<f64>> {
    let c = hex(c);
    svg.lines()
        .filter(|l| l.starts_with(&format!("<{tag} ")) && attr(l, paint) == Some(c.as_str()))
        .map(|l| match tag {
            "circle" => ["cx", "cy"]
                .iter()
                .filter_map(|a| attr(l, a)?.parse().ok())
                .collect(),
            _ => attr(l, "points")
                .unwrap_or("")
                .split([' ', ','])
                .filter_map(|v| v.parse().ok())
                .collect(),
        })
        .collect()
}

/// The share of `values` that are whole numbers.
fn whole_share(values: &[f64]) -> f64 {
    let whole = values.iter().filter(|v| v.fract() == 0.0).count();
    whole as f64 / values.len().max(1) as f64
}

/// The SVG of `draw` into a scratch file.
fn svg_of(test: &str, draw: impl Fn(&std::path::Path)) -> String {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join(format!("{test}.svg"));
    draw(&out);
    std::fs::read_to_string(&out).unwrap()
}

#[test]
fn the_eig_svg_draws_its_curves_markers_and_diamonds_unrounded() {
    let opts = EigOptions {
        imag: true,
        markers: true,
        ..EigOptions::default()
    };
    let range = SpeedRange::default();
    let svg = svg_of("eig", |out| {
        eig(&benchmark(), "b", &range, &opts, out).unwrap();
    });
    for (mode, c) in [("weave", WEAVE), ("capsize", CAPSIZE), ("castor", CASTOR)] {
        let lines = coordinates(&svg, "polyline", "stroke", c);
        // The long polylines are the curves (the critical-speed lines and dashes are short).
        let curves: Vec<&Vec<f64>> = lines.iter().filter(|l| l.len() > 40).collect();
        assert!(!curves.is_empty(), "{mode}: no curve");
        for l in &curves {
            // Two decimals of a pixel: about one coordinate in a hundred falls on a whole pixel.
            assert!(whole_share(l) < 0.1, "{mode}: {:.2} whole", whole_share(l));
        }
        // The critical-speed line (from the bottom of the plot area to its top, whole pixels) at the
        // speed's unrounded x.
        if mode != "castor" {
            let vertical = lines
                .iter()
                .find(|l| l.len() == 4 && l[0] == l[2])
                .unwrap_or_else(|| panic!("{mode}: no critical-speed line"));
            assert_ne!(vertical[0].fract(), 0.0, "{mode}: {vertical:?}");
        }
        // |Im λ| of the weave as dashes, every one of whose ends lies between pixels.
        if mode == "weave" {
            let dashes = lines
                .iter()
                .filter(|l| l.len() <= 10 && whole_share(l) == 0.0)
                .count();
            assert!(dashes > 30, "{dashes} unrounded dashes");
        }
        let rings = coordinates(
            &svg,
            "circle",
            "stroke",
            crate::plot::style::lighten(c, 0.2),
        );
        let dots = coordinates(&svg, "circle", "fill", c);
        let centres: Vec<f64> = rings.iter().chain(&dots).flatten().copied().collect();
        assert!(centres.len() > 40, "{mode}: no markers");
        assert!(whole_share(&centres) < 0.1, "{mode}: markers rounded");
    }
    // The double root's diamond.
    let diamonds = coordinates(&svg, "polygon", "fill", DOUBLE);
    assert_eq!(diamonds.len(), 1);
    assert!(whole_share(&diamonds[0]) < 1.0, "{:?}", diamonds[0]);
}

#[test]
fn the_eig4_svg_draws_all_four_views_unrounded_the_3d_one_too() {
    let range = SpeedRange::default();
    let svg = svg_of("eig4", |out| {
        eig4(&benchmark(), "b", &range, &EigOptions::default(), out).unwrap();
    });
    let lines = coordinates(&svg, "polyline", "stroke", WEAVE);
    let curves: Vec<&Vec<f64>> = lines.iter().filter(|l| l.len() > 40).collect();
    // The pair above the double root: its Re λ in the v–Re view, its two members in v–Im, in the
    // complex plane and in the 3-D view.
    assert!(curves.len() >= 7, "{}", curves.len());
    for l in &curves {
        assert!(whole_share(l) < 0.1, "{:.2} whole", whole_share(l));
    }
}
