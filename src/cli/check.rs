//! `whipple check`: validate studies, print what a run would do (designs, axes, first and last
//! designs, sizes, the estimated time), run nothing.

use super::format::full;
use super::study::print_notes;
use super::summary::{CheckJson, CheckedStudy, Format, study_json};
use anyhow::Result;
use std::fmt::Write as _;
use std::path::PathBuf;
use whipple::linear::Matrices;
use whipple::study::{DEFAULT_MAX_DESIGNS, Limits, Study};

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The study files (TOML); `-` for standard input (its `bike` and `rider` paths are then
    /// relative to the current folder)
    #[arg(required = true)]
    studies: Vec<PathBuf>,
    /// Refuse studies with more designs than this
    #[arg(long, default_value_t = DEFAULT_MAX_DESIGNS)]
    max_designs: u64,
    /// The results folder whose disk's free space is shown [default: results/<study name>]
    #[arg(short = 'o', long)]
    out: Option<PathBuf>,
    /// What to print: text, or one JSON object (`studies`: per file its `path`, `ok` and `error`, or
    /// its name, designs, chunks, parts, layout, `estimate` (wall_seconds, designs_per_second),
    /// `files` (path, bytes, upper_bound), plots, free_bytes and warnings); exit status 2 where a
    /// study has errors, as in text
    #[arg(short = 'f', long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

pub fn check(args: CheckArgs) -> Result<()> {
    let mut failed = 0;
    let mut json = CheckJson {
        studies: Vec::new(),
    };
    for path in &args.studies {
        let shown = match super::input::is_stdin(path) {
            true => super::input::STDIN.to_string(),
            false => path.display().to_string(),
        };
        match super::input::study(
            path,
            Limits {
                max_designs: args.max_designs,
            },
        ) {
            Ok(study) => {
                print_notes(&study);
                if args.format == Format::Text {
                    super::out(&describe(&study))?;
                }
                let e = super::estimate::estimate(&study, args.out.as_deref())?;
                match args.format {
                    Format::Text => super::out(&e.text(&study))?,
                    Format::Json => json.studies.push(CheckedStudy {
                        path: shown,
                        ok: true,
                        error: None,
                        errors: Vec::new(),
                        study: Some(study_json(&study, &e, args.out.as_deref())),
                    }),
                }
            }
            // One study: its last line is the command's error.
            Err(e) if args.studies.len() == 1 && args.format == Format::Text => return Err(e),
            Err(e) if args.format == Format::Json => {
                let message = super::message(&e);
                eprintln!("error: {}", whipple::doc::visible_controls(&message, true));
                let errors = match e.downcast_ref::<super::input::Counted>() {
                    Some(c) => c.errors.clone(),
                    None => vec![message.clone()],
                };
                json.studies.push(CheckedStudy {
                    path: shown,
                    ok: false,
                    error: Some(message),
                    errors,
                    study: None,
                });
                failed += 1;
            }
            Err(e) => {
                eprintln!(
                    "error: {}",
                    whipple::doc::visible_controls(&super::message(&e), true)
                );
                failed += 1;
            }
        }
    }
    if args.format == Format::Json {
        super::out(&super::summary::json(&json))?;
    }
    match failed {
        0 => Ok(()),
        1 if args.studies.len() == 1 => Err(anyhow::anyhow!(
            "{} has errors",
            json.studies.first().map_or("", |s| s.path.as_str())
        )),
        n => Err(anyhow::anyhow!(
            "{n} of {} studies have errors",
            args.studies.len()
        )),
    }
}

/// What `check` prints for a valid study.
fn describe(study: &Study) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{}: ok", study.path.display());
    let _ = writeln!(s, "  name        {}", super::format::shown(&study.name));
    if let Some(d) = &study.description {
        let d = whipple::doc::visible_controls(d, true);
        let _ = writeln!(s, "  description {d}");
    }
    let _ = writeln!(
        s,
        "  bike        {} ({}, \"{}\")",
        study.bike_path.display(),
        study.base.format(),
        super::format::shown(&study.base.name)
    );
    if let Some(r) = &study.rider {
        let _ = writeln!(s, "  rider       {}", r.path.display());
    }
    if !study.set.is_empty() {
        let set: Vec<String> = study
            .set
            .iter()
            .map(|(n, x)| format!("{n} = {}", full(*x)))
            .collect();
        let _ = writeln!(s, "  set         {}", set.join(", "));
    }
    let width = study.params().map(|p| p.name.len()).max().unwrap_or(0);
    if let Some(sample) = &study.sample {
        let _ = writeln!(
            s,
            "  sample      {} points, {}, seed {} (slower than the grid)",
            sample.count(),
            sample.sampler.method().name(),
            sample.sampler.seed()
        );
        for a in &sample.axes {
            for (j, p) in a.params.iter().enumerate() {
                let unit = if p.unit.is_empty() {
                    String::new()
                } else {
                    format!("[{}]", p.unit)
                };
                let (lo, hi) = a.dist.bounds(j);
                let _ = writeln!(
                    s,
                    "    {:<width$} {:<9} {:<10} {} … {}",
                    p.name,
                    unit,
                    a.dist.kind(),
                    full(lo),
                    full(hi),
                );
            }
        }
    }
    if study.axes.is_empty() && study.sample.is_some() {
        let _ = writeln!(s, "  axes        none: the sample alone");
    } else {
        let _ = writeln!(
            s,
            "  axes        {} (the last varies fastest)",
            study.axes.len()
        );
    }
    for a in &study.axes {
        for (j, p) in a.params.iter().enumerate() {
            let unit = if p.unit.is_empty() {
                String::new()
            } else {
                format!("[{}]", p.unit)
            };
            let _ = writeln!(
                s,
                "    {:<width$} {:<9} {:<8} {:>8} values  {} … {}",
                p.name,
                unit,
                a.grid.kind(),
                a.len(),
                full(a.grid.value(j, 0)),
                full(a.grid.value(j, a.len() - 1)),
            );
        }
    }
    let n = study.designs();
    let counts = study.sample.iter().map(|s| s.count());
    let counts: Vec<u64> = counts.chain(study.axes.iter().map(|a| a.len())).collect();
    let product = if counts.len() > 1 {
        let f: Vec<String> = counts.iter().map(u64::to_string).collect();
        format!("{} = {n}", f.join(" × "))
    } else {
        n.to_string()
    };
    let _ = writeln!(s, "  designs     {product}");
    for (label, i) in [("first", 0), ("last", n - 1)] {
        let values: Vec<String> = study
            .params()
            .zip(study.values(i))
            .map(|(p, x)| format!("{} = {}", p.name, full(x)))
            .collect();
        let bike = study.design(i);
        let m = Matrices::from_benchmark(&bike.benchmark());
        let mut slots = Vec::new();
        whipple::study::slots_into(&study.values(i), &bike.benchmark(), &mut slots);
        let broken = study.constraints.iter().find(|c| !c.compiled.holds(&slots));
        let validity = if let Some(c) = broken {
            format!("excluded: the constraint `{}` does not hold", c.text)
        } else if bike.is_valid_with(&m) {
            "valid".to_string()
        } else {
            let reasons: Vec<String> = match bike.validate() {
                Err(v) => v
                    .into_iter()
                    .map(|mut v| {
                        v.location = None;
                        v.to_string()
                    })
                    .collect(),
                Ok(_) => Vec::new(),
            };
            format!("invalid: {}", reasons.join("; "))
        };
        let values = if values.is_empty() {
            "the base bike".to_string()
        } else {
            values.join(", ")
        };
        let _ = writeln!(s, "  {label:<11} design {i}: {values} ({validity})");
    }
    let a = &study.analysis;
    let mut what = vec![format!(
        "speeds {} to {} m/s",
        full(a.speed_from),
        full(a.speed_to)
    )];
    if a.margins {
        what.push(format!(
            "margins (exact, bounded radius {} 1/s)",
            full(a.margin_options.bounded_radius)
        ));
    }
    if a.double_roots {
        what.push("double roots".to_string());
    }
    if !a.eigen_speeds.is_empty() {
        what.push(format!(
            "eigenvalues at {} speeds per design",
            a.eigen_speeds.len()
        ));
    }
    if let Some(c) = &a.control {
        what.push(format!(
            "control {} → {} at {} m/s",
            c.input.name(),
            c.output.name(),
            full(c.speed)
        ));
    }
    if let Some(k) = &a.simulate {
        what.push(format!(
            "kick response at {} m/s over {} s",
            full(k.speed),
            full(k.duration)
        ));
    }
    if let Some(k) = &a.nonlinear {
        what.push(format!(
            "nonlinear recovery at {} m/s over {} s (back within {} of its largest lean)",
            full(k.speed),
            full(k.duration),
            full(k.band)
        ));
    }
    if let Some(b) = &a.basin {
        what.push(format!(
            "nonlinear basin along {} at {} m/s up to {} {} (tolerance {})",
            b.direction.name(),
            full(b.speed),
            full(b.max),
            b.direction.unit(),
            full(b.tolerance)
        ));
    }
    if !study.sensitivities.is_empty() {
        let names: Vec<String> = study.sensitivities.iter().map(|p| p.name()).collect();
        what.push(format!("sensitivities to {}", names.join(", ")));
    }
    let _ = writeln!(s, "  analysis    {}", what.join("; "));
    if !study.derived.is_empty() {
        let names: Vec<&str> = study.derived.iter().map(|q| q.name).collect();
        let _ = writeln!(s, "  derived     {}", names.join(", "));
    }
    for c in &study.constraints {
        let _ = writeln!(
            s,
            "  constraint  {} (a design that breaks it is excluded)",
            c.text
        );
    }
    for q in &study.searches {
        let _ = writeln!(
            s,
            "  search      {} from the {} best designs, Nelder–Mead, {} evaluations each, \
             counting designs with max_stability <= -{} 1/s",
            q.describe(),
            q.starts,
            q.budget,
            full(q.min_stability)
        );
    }
    let _ = writeln!(
        s,
        "  chunks      {} of {} designs",
        study.chunks(),
        study.chunk
    );
    let dataset = study.layout == whipple::output::Layout::Dataset;
    let mut tables: Vec<String> = study
        .formats
        .iter()
        .map(|f| match dataset {
            true => format!("designs/*.{}", f.extension()),
            false => format!("designs.{}", f.extension()),
        })
        .collect();
    if !a.eigen_speeds.is_empty() {
        let rows = n.saturating_mul(4 * a.eigen_speeds.len() as u64);
        tables.push(format!("eigenvalues.* ({rows} rows)"));
    }
    let tables = tables.join(", ");
    let _ = writeln!(s, "  output      results/{}/: {tables}", study.name);
    if dataset {
        let _ = writeln!(
            s,
            "  layout      dataset: {} parts of {} chunks ({} designs), Parquet parts zstd",
            whipple::run::part_count(study),
            study.part_chunks,
            study.part_chunks * study.chunk
        );
    }
    if !study.plots.is_empty() {
        let _ = writeln!(s, "  plots       {}", study.plots.len());
    }
    s
}
