//! `whipple design`: one design of a finished study run as a bike file, rebuilt from the texts that
//! the run's manifest recorded (`run::design_bike`).

use super::format::full;
use super::{Digits, Target, print_warnings, write_bike};
use anyhow::Result;
use std::path::PathBuf;
use whipple::run::{Which, design_bike};
use whipple::stability::MarginOptions;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The results folder of a finished run (with its manifest.json)
    results: PathBuf,
    /// The design: its index (the `design` column), or search:ROW for a row of the run's search table
    #[arg(value_parser = parse_which, allow_hyphen_values = true)]
    index: Which,
    /// The description or format to write [default: the base bike's description, benchmark or jbike6]
    #[arg(long, value_enum)]
    to: Option<Target>,
    /// Digits of a JBini file: full (shortest round-trip decimals) or jbike6 (eight decimals, as JBike6)
    #[arg(long, value_enum, default_value_t = Digits::Full)]
    precision: Digits,
    /// Write to this file instead of standard output
    #[arg(short = 'o', long)]
    out: Option<PathBuf>,
}

/// `INDEX`: a design index, or `search:ROW`.
fn parse_which(s: &str) -> Result<Which, String> {
    let number = |t: &str| t.parse::<u64>().ok();
    match s.strip_prefix("search:") {
        Some(row) => number(row).map(Which::Search),
        None => number(s).map(Which::Design),
    }
    .ok_or_else(|| {
        "must be a design index (0, 1, 2, …) or search:ROW (a row of the run's search table)"
            .to_string()
    })
}

pub fn run(args: Args) -> Result<()> {
    let design = design_bike(&args.results, args.index)?;
    for n in &design.notes {
        eprintln!("note: {n}");
    }
    let bike = &design.bike;
    match bike.validate() {
        Ok(warnings) => print_warnings(bike, &warnings),
        Err(violations) => {
            let rules: Vec<String> = violations.iter().map(|v| v.to_string()).collect();
            eprintln!(
                "warning: design {} breaks validity rules (its row is `invalid`); written all the same:\n{}",
                design.index,
                rules.join("\n")
            );
        }
    }
    let a = &design.study.analysis;
    if (a.speed_from, a.speed_to) != (0.0, 10.0) {
        eprintln!(
            "note: the run's speed range is {}:{} m/s: give `whipple analyze` `--speeds {}:{}` for its \
             numbers",
            full(a.speed_from),
            full(a.speed_to),
            full(a.speed_from),
            full(a.speed_to)
        );
    }
    let radius = a.margin_options.bounded_radius;
    if a.margins && radius != MarginOptions::default().bounded_radius {
        eprintln!(
            "note: the run's bounded-growth columns use bounded_radius = {} 1/s; `whipple analyze` \
             uses {} 1/s",
            full(radius),
            full(MarginOptions::default().bounded_radius)
        );
    }
    let to = args.to.unwrap_or(match bike.format() {
        "jbike6" => Target::Jbike6,
        _ => Target::Benchmark,
    });
    write_bike(bike, to, args.precision, args.out.as_deref())
}
