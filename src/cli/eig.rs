//! `whipple eig`: the eigenvalue table of one bike, with mode labels and optionally eigenvectors.

use super::format::{SpeedList, full, parse_list};
use anyhow::Result;
use clap::ValueEnum;
use serde::Serialize;
use std::io::Write;
use std::path::PathBuf;
use whipple::eigen::{self, C64};
use whipple::linear::Matrices;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The bike file (TOML)
    bike: PathBuf,
    /// Speeds MIN:MAX:COUNT (m/s), evenly spaced, computed from their index
    #[arg(long, default_value = "0:10:11", value_parser = parse_list, allow_hyphen_values = true)]
    speeds: SpeedList,
    /// Output format
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
    /// Also print the eigenvectors, state order [phi, delta, phidot, deltadot], largest component 1
    #[arg(long)]
    vectors: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Format {
    /// Aligned text, full precision (shortest round-trip decimals, 16-17 significant digits)
    Text,
    /// Comma-separated values with a header row, full precision
    Csv,
    /// A JSON array of rows, full precision
    Json,
}

/// One row of the table: one eigenvalue at one speed.
#[derive(Debug, Serialize)]
struct Row {
    speed: f64,
    mode: &'static str,
    re: f64,
    im: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    vector: Option<[[f64; 2]; 4]>,
}

const VECTOR_COLUMNS: [&str; 8] = [
    "phi_re",
    "phi_im",
    "delta_re",
    "delta_im",
    "phidot_re",
    "phidot_im",
    "deltadot_re",
    "deltadot_im",
];

pub fn run(args: Args) -> Result<()> {
    let bike = super::load_bike(&args.bike)?;
    let m = Matrices::from_benchmark(&bike.benchmark());
    let table = eigen::labelled_table(&m, &args.speeds.speeds());
    let mut rows = Vec::with_capacity(4 * table.len());
    for t in &table {
        for k in 0..4 {
            let z = t.values[k];
            let vector = args
                .vectors
                .then(|| eigen::eigenvector(&m, t.speed, z).map(|c: C64| [c.re, c.im]));
            rows.push(Row {
                speed: t.speed,
                mode: t.modes[k].as_str(),
                re: z.re,
                im: z.im,
                vector,
            });
        }
    }
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    match args.format {
        Format::Json => writeln!(out, "{}", serde_json::to_string_pretty(&rows)?)?,
        Format::Csv => {
            let mut w = csv::Writer::from_writer(&mut out);
            let mut header = vec!["speed", "mode", "re", "im"];
            if args.vectors {
                header.extend(VECTOR_COLUMNS);
            }
            w.write_record(&header)?;
            for r in &rows {
                let mut rec = vec![
                    r.speed.to_string(),
                    r.mode.to_string(),
                    r.re.to_string(),
                    r.im.to_string(),
                ];
                if let Some(v) = r.vector {
                    rec.extend(v.iter().flatten().map(|x| x.to_string()));
                }
                w.write_record(&rec)?;
            }
            w.flush()?;
        }
        Format::Text => {
            write!(
                out,
                "{:>24} {:>8} {:>24} {:>24}",
                "speed (m/s)", "mode", "re (1/s)", "im (rad/s)"
            )?;
            if args.vectors {
                for c in VECTOR_COLUMNS {
                    write!(out, " {c:>24}")?;
                }
            }
            writeln!(out)?;
            for r in &rows {
                write!(
                    out,
                    "{:>24} {:>8} {:>24} {:>24}",
                    full(r.speed),
                    r.mode,
                    full(r.re),
                    full(r.im)
                )?;
                if let Some(v) = r.vector {
                    for x in v.iter().flatten() {
                        write!(out, " {:>24}", full(*x))?;
                    }
                }
                writeln!(out)?;
            }
        }
    }
    out.flush()?;
    Ok(())
}
