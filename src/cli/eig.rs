//! `whipple eig`: the eigenvalue table of one bike, with mode labels and optionally eigenvectors.
//!
//! Formats: aligned text, CSV, JSON, Arrow IPC (the same rows and columns), and JBike6's "Save
//! eigenvalues" ASCII text: one row per speed, `v` then the real and imaginary parts of the four
//! eigenvalues, in MATLAB's `save -ascii -double` number layout (with 17 significant digits), after
//! `%` comment lines that MATLAB's `load` skips.

use super::format::{SpeedList, full, parse_list};
use anyhow::{Context, Result};
use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use clap::ValueEnum;
use serde::Serialize;
use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use whipple::eigen::{self, C64, LabelledEigenvalues};
use whipple::linear::Matrices;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The bike file (TOML, JBini .m or BicycleParameters .txt)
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
    /// Write to this file instead of standard output (required for arrow)
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Format {
    /// Aligned text, full precision (shortest round-trip decimals, 16-17 significant digits)
    Text,
    /// Comma-separated values with a header row, full precision
    Csv,
    /// A JSON array of rows, full precision
    Json,
    /// An Arrow IPC file (needs --out): the CSV columns, units in the field metadata
    Arrow,
    /// JBike6's "Save eigenvalues" ASCII text: one row per speed, v then Re, Im of the 4 eigenvalues
    Jbike6,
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
    if args.format == Format::Arrow {
        let Some(path) = &args.out else {
            anyhow::bail!("`--format arrow` writes a binary file: give it with `--out FILE`");
        };
        // Created here first so that a file that cannot be made says so as before; the writer's own
        // errors name the file.
        std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
        write_arrow(path, &rows, args.vectors, &bike.name, m.g)?;
        return Ok(());
    }
    if args.format == Format::Jbike6 && args.vectors {
        anyhow::bail!(
            "`--vectors` does not fit JBike6's eigenvalue layout: use csv, json or arrow"
        );
    }
    let mut out: Box<dyn Write> = match &args.out {
        Some(path) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?,
        )),
        None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
    };
    match args.format {
        Format::Arrow => unreachable!("handled above"),
        Format::Jbike6 => write_jbike6(&mut out, &table, &bike.name, m.g)?,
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

/// A number as MATLAB's `save -ascii -double` writes it (`   1.0000000000000000e+00`, three leading
/// spaces before a positive number), with 17 significant digits so that it reads back exactly.
fn matlab_e(x: f64) -> String {
    if x.is_nan() {
        return format!("{:>25}", "NaN");
    }
    if x.is_infinite() {
        return format!("{:>25}", if x > 0.0 { "Inf" } else { "-Inf" });
    }
    let s = format!("{x:.16e}");
    let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let sign = if exp < 0 { '-' } else { '+' };
    format!("{:>25}", format!("{mantissa}e{sign}{:02}", exp.abs()))
}

/// JBike6's "Save eigenvalues" ASCII layout: `%` header lines, then one row per speed with `v` and the
/// real and imaginary parts of the four eigenvalues, in the table's order (weave, weave, capsize,
/// castor). MATLAB reads it with `load(file, '-ascii')` as a matrix of 9 columns.
fn write_jbike6(
    out: &mut dyn Write,
    table: &[LabelledEigenvalues],
    name: &str,
    g: f64,
) -> Result<()> {
    let modes = table
        .first()
        .map(|t| t.modes.map(|m| m.as_str()).join(", "))
        .unwrap_or_default();
    writeln!(
        out,
        "% JBike6 eigenvalues of {}, written by whipple {} (g = {} m/s^2)",
        name.replace(['\n', '\r'], " "),
        env!("CARGO_PKG_VERSION"),
        full(g)
    )?;
    writeln!(
        out,
        "% one row per speed: v (m/s), then Re and Im (1/s) of eigenvalues 1 to 4 ({modes})"
    )?;
    writeln!(out, "% columns: v re1 im1 re2 im2 re3 im3 re4 im4")?;
    for t in table {
        let mut line = matlab_e(t.speed);
        for z in &t.values {
            line += &matlab_e(z.re);
            line += &matlab_e(z.im);
        }
        writeln!(out, "{line}")?;
    }
    Ok(())
}

/// The rows as an Arrow IPC file: `speed`, `mode`, `re`, `im` (and the vector columns), units in the
/// field metadata, the bike's name and g in the schema metadata.
fn write_arrow(path: &Path, rows: &[Row], vectors: bool, name: &str, g: f64) -> Result<()> {
    let unit = |u: &str| HashMap::from([("unit".to_string(), u.to_string())]);
    let mut fields = vec![
        Field::new("speed", DataType::Float64, false).with_metadata(unit("m/s")),
        Field::new("mode", DataType::Utf8, false),
        Field::new("re", DataType::Float64, false).with_metadata(unit("1/s")),
        Field::new("im", DataType::Float64, false).with_metadata(unit("rad/s")),
    ];
    let mut columns: Vec<ArrayRef> = vec![
        Arc::new(Float64Array::from_iter_values(rows.iter().map(|r| r.speed))),
        Arc::new(StringArray::from_iter_values(rows.iter().map(|r| r.mode))),
        Arc::new(Float64Array::from_iter_values(rows.iter().map(|r| r.re))),
        Arc::new(Float64Array::from_iter_values(rows.iter().map(|r| r.im))),
    ];
    if vectors {
        for (k, c) in VECTOR_COLUMNS.iter().enumerate() {
            fields.push(Field::new(*c, DataType::Float64, false).with_metadata(unit("1")));
            columns.push(Arc::new(Float64Array::from_iter_values(
                rows.iter()
                    .map(|r| r.vector.map_or(f64::NAN, |v| v[k / 2][k % 2])),
            )));
        }
    }
    let schema = Arc::new(Schema::new_with_metadata(
        fields,
        HashMap::from([
            ("bike".to_string(), name.to_string()),
            ("g".to_string(), full(g)),
            ("whipple".to_string(), env!("CARGO_PKG_VERSION").to_string()),
        ]),
    ));
    let batch = RecordBatch::try_new(schema.clone(), columns)?;
    whipple::output::ipc::write_file(path, &schema, &[batch])?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matlab_numbers() {
        assert_eq!(matlab_e(1.0), "   1.0000000000000000e+00");
        assert_eq!(matlab_e(-0.5), "  -5.0000000000000000e-01");
        assert_eq!(matlab_e(-1e100), " -1.0000000000000000e+100");
        let x = 5.276951579980138;
        assert_eq!(matlab_e(x).trim().parse::<f64>().unwrap(), x);
    }
}
