//! A study's `[[plot]]` tables: the pictures of a finished run, parsed and checked with the rest of
//! the study file (the drawing is [`crate::plot::study`]'s).
//!
//! ```toml
//! [[plot]]
//! kind = "surface"              # or "map"; "scatter" is `scatter.rs`'s
//! x = "trail"                   # a varied parameter
//! y = "head_angle_deg"          # another one, varied by another axis
//! z = ["capsize_speed", "weave_speed"]   # result columns (defaults: see `crate::plot::study`)
//! at = { wheelbase = 1.016 }    # fixes the other axes: a value of each axis
//! name = "surface-trail-head"   # file name, without extension (default below)
//! title = "free text"           # default: the study name and what is drawn
//! formats = ["png", "svg"]      # the default; also "pdf"
//! ```
//!
//! A study with more axes than x's and y's picks its slice with `at`: every other axis (with more than
//! one value) must be fixed by naming one of its parameters and one of its values. The value must be
//! one of the axis's values up to rounding (1e-9 of the axis's span, so `1.1` matches the
//! `1.1000000000000003` a linspace computes); a value between two axis values is an error that names
//! the nearest ones. The default name is `surface-<x>-<y>` or `map-<z>-<x>-<y>`, followed by
//! `-<param>-<value>` for each `at`.

use crate::analysis::col;
use crate::doc::{DocError, Table, closest};

use super::error::first;
use super::keys::keep;
use super::map_options::map_options;
pub use super::plot_spec::{
    AxisValues, Colormap, ImageFormat, PlotKind, PlotParam, PlotSpec, distinct, plot_params, snap,
};
use super::plot_spec::{default_name, parse_files};

/// The keys of a `[[plot]]` table.
const PLOT_KEYS: [&str; 16] = [
    "kind",
    "x",
    "y",
    "z",
    "at",
    "name",
    "title",
    "formats",
    "group",
    "levels",
    "colormap",
    "size",
    "dpi",
    "font_size",
    "line_width",
    "style",
];

/// The study's `[[plot]]` tables, checked: `params` are the varied parameters (with their axes and
/// values, [`plot_params`]) and `results` the result columns the study writes
/// ([`crate::analysis::ResultColumn::of`]). No `plot` key: no plots.
///
/// # Errors
///
/// A [`DocError`] with the file, line, key, value and the rule broken: an unknown key (with the closest
/// valid one), a `kind` other than `surface` or `map`, an `x` or `y` that is not a varied parameter, `x`
/// and `y` on one axis, a `z` that is not a result column of the study, an `at` naming something other
/// than a varied parameter of another axis or a value not on its axis, an axis left unfixed, a bad
/// `name` or `formats`, two plots with one name.
pub fn parse_plots(
    root: &Table<'_, '_>,
    params: &[PlotParam],
    results: &[&str],
) -> Result<Vec<PlotSpec>, DocError> {
    parse_plots_with(root, params, results, &[])
}

/// [`parse_plots`] for a designs table with the numeric columns `extra` besides `params` and
/// `results` (the sampled parameters, derived and sensitivity columns), which a `scatter` may draw.
///
/// # Errors
///
/// As [`parse_plots`]; a scatter's `x`, `y` or `z` that is no numeric column of the table.
pub fn parse_plots_with(
    root: &Table<'_, '_>,
    params: &[PlotParam],
    results: &[&str],
    extra: &[&str],
) -> Result<Vec<PlotSpec>, DocError> {
    let mut errs = Vec::new();
    let specs = check_plots(root, params, results, Some(extra), &mut errs);
    match (specs, first(errs)) {
        (_, Some(e)) => Err(e),
        (Some(specs), None) => Ok(specs),
        (None, None) => Ok(Vec::new()),
    }
}

/// The `[[plot]]` tables as [`parse_plots`] checks them, each on its own, every error kept in
/// `errs`: an unknown key is a table's only error (what it misspells would be missing); else its
/// first error. `None` when a table has an error. `extra`: the table's other numeric columns (see
/// [`parse_plots_with`]); `None` when a section they come from has failed, and then a scatter is not
/// checked (and makes the result `None`: the error is that section's).
pub(super) fn check_plots(
    root: &Table<'_, '_>,
    params: &[PlotParam],
    results: &[&str],
    extra: Option<&[&str]>,
    errs: &mut Vec<DocError>,
) -> Option<Vec<PlotSpec>> {
    let Some(item) = root.get("plot") else {
        return Some(Vec::new());
    };
    if matches!(item.value(), toml::de::DeValue::Table(_)) {
        errs.push(item.error("write each plot as a `[[plot]]` table (two brackets)"));
        return None;
    }
    let tables = keep(errs, item.as_table_array())?;
    let mut specs: Vec<PlotSpec> = Vec::new();
    let mut ok = true;
    for t in tables {
        let unknown = t.unknown_keys(&PLOT_KEYS, &[]);
        if !unknown.is_empty() {
            errs.extend(unknown);
            ok = false;
            continue;
        }
        let kind = t.get("kind").and_then(|k| k.as_str().ok());
        let (scatter, line) = (kind == Some("scatter"), kind == Some("line"));
        let parsed = match (scatter || line, extra) {
            (false, _) => parse_plot(&t, params, results, &specs),
            (true, Some(extra)) if line => {
                let columns = results
                    .iter()
                    .copied()
                    .chain(extra.iter().copied())
                    .collect::<Vec<_>>();
                super::line::parse_line(&t, params, &columns, &specs)
            }
            (true, Some(extra)) => {
                let columns = params
                    .iter()
                    .map(|p| p.name.as_str())
                    .chain(results.iter().copied())
                    .chain(extra.iter().copied())
                    .collect::<Vec<_>>();
                super::scatter::parse_scatter(&t, &columns, &specs)
            }
            (true, None) => {
                ok = false;
                continue;
            }
        };
        match parsed {
            Ok(spec) => specs.push(spec),
            Err(e) => {
                errs.push(e);
                ok = false;
            }
        }
    }
    ok.then_some(specs)
}

/// One `[[plot]]` table, its keys checked; `specs` are the plots before it (for their names).
fn parse_plot(
    t: &Table<'_, '_>,
    params: &[PlotParam],
    results: &[&str],
    specs: &[PlotSpec],
) -> Result<PlotSpec, DocError> {
    let names: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
    let param_list = names.join(", ");
    let find = |n: &str| params.iter().find(|p| p.name == n);
    let kind_item = t.require("kind")?;
    let kind = match kind_item.as_str()? {
        "surface" => PlotKind::Surface,
        "map" => PlotKind::Map,
        other => {
            let hint = closest(other, ["surface", "map", "scatter", "line"])
                .map(|s| format!("; did you mean `{s}`?"))
                .unwrap_or_default();
            return Err(kind_item.error(format!(
                "must be \"surface\", \"map\", \"scatter\" or \"line\"{hint}"
            )));
        }
    };
    if let Some(g) = t.get("group") {
        return Err(g.error("`group` is for kind = \"line\" (one line per value of an axis)"));
    }
    let (levels, colormap) = map_options(t, kind)?;
    // x and y: varied parameters of two different axes.
    let mut xy: Vec<&PlotParam> = Vec::with_capacity(2);
    for key in ["x", "y"] {
        let it = t.require(key)?;
        let n = it.as_str()?;
        let Some(p) = find(n) else {
            let rule = if results.contains(&n) {
                format!(
                    "is a result column; `{key}` must be a varied parameter of the study (one of: {param_list})"
                )
            } else {
                let hint = closest(n, names.iter().copied())
                    .map(|s| format!("did you mean `{s}`? "))
                    .unwrap_or_default();
                format!("not a varied parameter of the study ({hint}varied: {param_list})")
            };
            return Err(it.error(rule));
        };
        if p.values.len() < 2 {
            return Err(it.error(format!(
                "`{n}` has only one value in this study; a {} needs at least 2 along `{key}`",
                kind.as_str()
            )));
        }
        if let Some(x) = xy.first() {
            if x.name == p.name {
                return Err(it.error("must differ from `x`"));
            }
            if x.axis == p.axis {
                return Err(it.error(format!(
                    "`{}` and `{n}` are varied together by one axis, so they span no surface; \
                     pick parameters of two different axes",
                    x.name
                )));
            }
        }
        xy.push(p);
    }
    let (px, py) = (xy[0], xy[1]);
    // z: result columns.
    let z: Vec<String> = match t.get("z") {
        None => match kind {
            PlotKind::Surface => vec![col::capsize_speed.into(), col::weave_speed.into()],
            PlotKind::Map | PlotKind::Scatter | PlotKind::Line => vec![col::stable_width.into()],
        },
        Some(it) => {
            let zs: Vec<&str> = match it.value() {
                toml::de::DeValue::String(_) => vec![it.as_str()?],
                _ => it.as_str_array()?,
            };
            let most = match kind {
                PlotKind::Surface => 2,
                PlotKind::Map | PlotKind::Scatter | PlotKind::Line => 1,
            };
            if zs.is_empty() || zs.len() > most {
                return Err(it.error(match kind {
                    PlotKind::Surface => {
                        "a surface takes one or two result columns: the solid surface, then the mesh"
                    }
                    PlotKind::Map | PlotKind::Scatter | PlotKind::Line => "a map takes one result column",
                }));
            }
            for n in &zs {
                if !results.contains(n) {
                    let hint = closest(n, results.iter().copied())
                        .map(|s| format!("did you mean `{s}`? "))
                        .unwrap_or_default();
                    let what = if find(n).is_some() {
                        "is a varied parameter; `z` must be a result column".to_string()
                    } else {
                        "not a result column of this study".to_string()
                    };
                    return Err(it.error(format!(
                        "`{n}` {what} ({hint}results: {})",
                        results.join(", ")
                    )));
                }
            }
            if zs.len() == 2 && zs[0] == zs[1] {
                return Err(it.error("the two columns must differ"));
            }
            zs.into_iter().map(str::to_string).collect()
        }
    };
    // at: one value for each other axis.
    let mut at: Vec<(String, f64)> = Vec::new();
    let mut fixed_axes: Vec<usize> = Vec::new();
    if let Some(it) = t.get("at") {
        let at_t = it.as_table()?;
        for (k, line) in at_t.keys() {
            let Some(p) = find(k) else {
                return Err(DocError::UnknownKey {
                    location: at_t.doc().location(Some(line)),
                    key: at_t.path_of(k),
                    suggestion: closest(k, names.iter().copied()).map(str::to_string),
                });
            };
            let vi = at_t.require(k)?;
            let v = vi.as_f64()?;
            if p.axis == px.axis || p.axis == py.axis {
                let which = if p.axis == px.axis { "x" } else { "y" };
                return Err(vi.error(format!(
                    "`{k}` is varied by the axis of `{which}` (`{}`), which the plot spans; `at` fixes the other axes",
                    if which == "x" { &px.name } else { &py.name }
                )));
            }
            if fixed_axes.contains(&p.axis) {
                return Err(vi.error(format!(
                    "`{k}` is varied together with another parameter of `at`; give one of them"
                )));
            }
            let v = p.values.snap(v).map_err(|(lo, hi)| {
                let near = match (lo, hi) {
                    (Some(a), Some(b)) => format!("the nearest are {a} and {b}"),
                    (Some(a), None) | (None, Some(a)) => format!("the nearest is {a}"),
                    (None, None) => "the axis has no values".to_string(),
                };
                vi.error(format!(
                    "not a value of the axis of `{k}` ({near}; the axis: {})",
                    p.values.list()
                ))
            })?;
            fixed_axes.push(p.axis);
            at.push((k.to_string(), v));
        }
    }
    let mut loose: Vec<&PlotParam> = Vec::new();
    for p in params {
        let axis_done = p.axis == px.axis
            || p.axis == py.axis
            || fixed_axes.contains(&p.axis)
            || loose.iter().any(|q| q.axis == p.axis);
        if !axis_done && p.values.len() > 1 {
            loose.push(p);
        }
    }
    if let Some(p) = loose.first() {
        let example = p.values.at(p.values.len() / 2);
        return Err(t.missing(
            "at",
            &format!(
                ": the study also varies `{}` ({}); pick the slice, e.g. at = {{ {} = {example} }}",
                p.name,
                p.values.list(),
                p.name
            ),
        ));
    }
    let default = default_name(kind, &px.name, &py.name, &z, &at);
    let (name, title, formats, look) = parse_files(t, &kind_item, default, specs)?;
    Ok(PlotSpec {
        kind,
        x: px.name.clone(),
        y: py.name.clone(),
        z,
        group: None,
        levels,
        colormap,
        at,
        name,
        title,
        formats,
        look,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::ResultColumn;
    use crate::doc::Document;
    use std::path::Path;

    fn params() -> Vec<PlotParam> {
        vec![
            PlotParam {
                name: "wheelbase".into(),
                axis: 0,
                values: vec![0.9, 1.0, 1.1000000000000003, 1.2].into(),
            },
            PlotParam {
                name: "trail".into(),
                axis: 1,
                values: vec![0.0, 0.05, 0.1].into(),
            },
            PlotParam {
                name: "head_angle_deg".into(),
                axis: 2,
                values: vec![68.0, 71.0, 74.0].into(),
            },
            PlotParam {
                name: "rider.mass".into(),
                axis: 2,
                values: vec![60.0, 80.0, 100.0].into(),
            },
        ]
    }

    const RESULTS: [&str; 4] = [
        "weave_speed",
        "capsize_speed",
        "stable_width",
        "stable_intervals",
    ];

    fn parse(text: &str) -> Result<Vec<PlotSpec>, DocError> {
        let doc = Document::parse("s.toml", text).unwrap();
        parse_plots(&doc.root(), &params(), &RESULTS)
    }

    #[test]
    fn plot_tables_parse_with_defaults() {
        let specs = parse(
            "[[plot]]\nkind = \"surface\"\nx = \"trail\"\ny = \"wheelbase\"\nat = { head_angle_deg = 71 }\n\
             [[plot]]\nkind = \"map\"\nx = \"wheelbase\"\ny = \"head_angle_deg\"\nat = { trail = 0.05 }\nformats = [\"svg\"]\n\
             [[plot]]\nkind = \"map\"\nx = \"trail\"\ny = \"wheelbase\"\nz = \"weave_speed\"\nat = { \"rider.mass\" = 80 }\nname = \"w\"\n",
        )
        .unwrap();
        assert_eq!(specs.len(), 3);
        assert_eq!(specs[0].z, ["capsize_speed", "weave_speed"]);
        assert_eq!(specs[0].at, [("head_angle_deg".to_string(), 71.0)]);
        assert_eq!(specs[0].name, "surface-trail-wheelbase-head_angle_deg-71");
        assert_eq!(specs[0].formats, [ImageFormat::Png, ImageFormat::Svg]);
        assert_eq!(specs[1].z, ["stable_width"]);
        assert_eq!(specs[1].formats, [ImageFormat::Svg]);
        assert_eq!(
            specs[1].name,
            "map-stable_width-wheelbase-head_angle_deg-trail-0.05"
        );
        assert_eq!(specs[2].name, "w");
        // No [[plot]]: nothing.
        assert!(parse("name = \"x\"\n").unwrap().is_empty());
        // An at value is matched to the axis value it rounds to; the file name has the short form.
        let s = parse("[[plot]]\nkind = \"map\"\nx = \"trail\"\ny = \"head_angle_deg\"\nat = { wheelbase = 1.1 }\n")
            .unwrap();
        assert_eq!(s[0].at[0].1, 1.1000000000000003);
        assert_eq!(
            s[0].name,
            "map-stable_width-trail-head_angle_deg-wheelbase-1.1"
        );
    }

    #[track_caller]
    fn fails(text: &str, want: &[&str]) {
        let e = parse(text).unwrap_err().to_string();
        for w in want {
            assert!(e.contains(w), "{e}\n lacks {w:?}");
        }
    }

    #[test]
    fn bad_plot_tables_say_where_and_why() {
        let head = "[[plot]]\nkind = \"map\"\n";
        fails(
            "[[plot]]\nkind = \"mpa\"\nx = \"trail\"\ny = \"wheelbase\"\n",
            &["s.toml:2", "plot[0].kind", "\"mpa\"", "did you mean `map`"],
        );
        fails(
            &format!("{head}x = \"trial\"\ny = \"wheelbase\"\n"),
            &["s.toml:3", "plot[0].x", "did you mean `trail`"],
        );
        fails(
            &format!("{head}x = \"weave_speed\"\ny = \"wheelbase\"\n"),
            &["is a result column"],
        );
        fails(
            &format!("{head}x = \"trail\"\ny = \"wheelbase\"\n"),
            &["s.toml:1", "missing key `plot[0].at`", "head_angle_deg"],
        );
        fails(
            &format!("{head}x = \"head_angle_deg\"\ny = \"rider.mass\"\n"),
            &["varied together by one axis"],
        );
        fails(
            &format!(
                "{head}x = \"trail\"\ny = \"wheelbase\"\nz = \"weave_sped\"\nat = {{ head_angle_deg = 71 }}\n"
            ),
            &["plot[0].z", "did you mean `weave_speed`"],
        );
        fails(
            &format!("{head}x = \"trail\"\ny = \"wheelbase\"\nat = {{ head_angle_deg = 70 }}\n"),
            &[
                "s.toml:5",
                "plot[0].at.head_angle_deg",
                "not a value",
                "68 and 71",
            ],
        );
        fails(
            &format!("{head}x = \"trail\"\ny = \"wheelbase\"\nat = {{ head_angel_deg = 71 }}\n"),
            &[
                "unknown key `plot[0].at.head_angel_deg`",
                "did you mean `head_angle_deg`",
            ],
        );
        fails(
            &format!("{head}x = \"trail\"\ny = \"wheelbase\"\nat = {{ trail = 0.05 }}\n"),
            &["the axis of `x`"],
        );
        fails(
            &format!(
                "{head}x = \"trail\"\ny = \"wheelbase\"\nat = {{ head_angle_deg = 71 }}\ncolour = 1\n"
            ),
            &["unknown key `plot[0].colour`"],
        );
        fails(
            &format!(
                "{head}x = \"trail\"\ny = \"wheelbase\"\nat = {{ head_angle_deg = 71 }}\nformats = [\"jpg\"]\n"
            ),
            &["`jpg` is not"],
        );
        fails(
            &format!(
                "{head}x = \"trail\"\ny = \"wheelbase\"\nat = {{ head_angle_deg = 71 }}\n{head}x = \"trail\"\ny = \"wheelbase\"\nat = {{ head_angle_deg = 71 }}\n"
            ),
            &["two plots would be written"],
        );
        fails("[plot]\nkind = \"map\"\n", &["two brackets"]);
    }

    #[test]
    fn a_scatter_names_any_column_and_waits_for_the_sections_it_needs() {
        let text = "[[plot]]\nkind = \"scatter\"\nx = \"front_offset\"\ny = \"weave_speed\"\nz = \"trail\"\n\
                    [[plot]]\nkind = \"scatter\"\nx = \"trail\"\ny = \"wheelbase\"\nformats = [\"svg\"]\n";
        let doc = Document::parse("s.toml", text).unwrap();
        let specs = parse_plots_with(&doc.root(), &params(), &RESULTS, &["front_offset"]).unwrap();
        assert_eq!(specs[0].kind, PlotKind::Scatter);
        assert_eq!(
            (specs[0].x.as_str(), specs[0].y.as_str(), &specs[0].z[..]),
            ("front_offset", "weave_speed", &["trail".to_string()][..])
        );
        assert_eq!(specs[0].name, "scatter-trail-front_offset-weave_speed");
        assert!(specs[1].z.is_empty() && specs[1].at.is_empty());
        assert_eq!(specs[1].name, "scatter-trail-wheelbase");
        assert_eq!(specs[1].formats, [ImageFormat::Svg]);
        // Without the extra columns a derived name is unknown.
        let e = parse_plots(&doc.root(), &params(), &RESULTS)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("s.toml:3") && e.contains("`front_offset` is not a numeric column"),
            "{e}"
        );
        // A section the columns come from has failed: no plots, and no error of their own.
        let mut errs = Vec::new();
        assert!(check_plots(&doc.root(), &params(), &RESULTS, None, &mut errs).is_none());
        assert!(errs.is_empty());
    }

    #[test]
    fn a_loaded_study_gives_the_plot_params_of_its_axes() {
        use crate::study::{Limits, Study};
        let text = "name = \"t\"\nbike = \"../bikes/benchmark.toml\"\n\
                    [[axis]]\nparam = \"c\"\nlinspace = { from = 0.0, to = 0.1, count = 11 }\n\
                    [[axis]]\nparams = [\"mH\", \"xH\"]\nvalues = [[2.0, 0.8], [4.0, 0.9]]\n\
                    [[axis]]\nparam = \"lam_deg\"\nrange = { from = 10.0, to = 30.0, step = 10.0 }\n";
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/t.toml");
        let study = Study::from_toml_str(text, &path, Limits::default()).unwrap();
        let params = plot_params(&study.axes);
        let names: Vec<(&str, usize, usize)> = params
            .iter()
            .map(|p| (p.name.as_str(), p.axis, p.values.len()))
            .collect();
        assert_eq!(
            names,
            [("c", 0, 11), ("mH", 1, 2), ("xH", 1, 2), ("lam_deg", 2, 3)]
        );
        let results: Vec<&str> = ResultColumn::of(&study.analysis)
            .into_iter()
            .map(|c| c.name)
            .collect();
        let plots = "[[plot]]\nkind = \"map\"\nx = \"c\"\ny = \"lam_deg\"\nat = { xH = 0.9 }\n";
        let doc = Document::parse("p.toml", plots).unwrap();
        let specs = parse_plots(&doc.root(), &params, &results).unwrap();
        assert_eq!(specs[0].at, [("xH".to_string(), 0.9)]);
        // c = 0.07 of the linspace is 0.07 up to rounding.
        let plots =
            "[[plot]]\nkind = \"surface\"\nx = \"mH\"\ny = \"lam_deg\"\nat = { c = 0.07 }\n";
        let doc = Document::parse("p.toml", plots).unwrap();
        let specs = parse_plots(&doc.root(), &params, &results).unwrap();
        assert!((specs[0].at[0].1 - 0.07).abs() < 1e-15);
    }
}
