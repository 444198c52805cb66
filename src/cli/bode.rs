//! `whipple control --bode FROM:TO:COUNT`: the frequency response of the chosen transfer function as a
//! table `omega`, `magnitude_db`, `phase_deg` (text, CSV, JSON or Arrow; `--out FILE`).

use super::format::full;
use anyhow::{Context, Result};
use arrow_array::{ArrayRef, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use std::collections::HashMap;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;
use whipple::control::{FrequencyPoint, TransferFunction, frequency_response, log_frequencies};

/// A frequency list `FROM:TO:COUNT` (rad/s), log-spaced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodeList {
    pub from: f64,
    pub to: f64,
    pub count: usize,
}

/// Parses `FROM:TO:COUNT` (rad/s): FROM and TO finite and above 0, FROM < TO with COUNT ≥ 2 (or
/// FROM = TO with COUNT = 1), COUNT at most [`whipple::control::frequency::MAX_FREQUENCIES`].
pub fn parse_bode(s: &str) -> Result<BodeList, String> {
    let parts: Vec<&str> = s.split(':').collect();
    let [from, to, count] = parts.as_slice() else {
        return Err(format!(
            "`{s}` is not FROM:TO:COUNT (rad/s, log-spaced), e.g. 0.1:100:200"
        ));
    };
    let num = |t: &str, what: &str| -> Result<f64, String> {
        t.trim()
            .parse::<f64>()
            .map_err(|_| format!("{what} `{t}` is not a number"))
    };
    let (from, to) = (num(from, "FROM")?, num(to, "TO")?);
    let count: usize = count
        .trim()
        .parse()
        .map_err(|_| format!("COUNT `{count}` is not a whole number"))?;
    log_frequencies(from, to, count).map_err(|e| e.to_string())?;
    Ok(BodeList { from, to, count })
}

/// The formats of the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodeFormat {
    Text,
    Csv,
    Json,
    Arrow,
}

/// Writes the frequency response of `tf` at the frequencies of `list` in `format`, to `out` or
/// standard output.
pub fn write(
    tf: &TransferFunction,
    name: &str,
    list: BodeList,
    format: BodeFormat,
    out: Option<&Path>,
) -> Result<()> {
    let omegas = log_frequencies(list.from, list.to, list.count)?;
    let rows = frequency_response(tf, &omegas)?;
    if format == BodeFormat::Arrow {
        let path =
            out.context("`--format arrow` writes a binary file: give it with `--out FILE`")?;
        return write_arrow(path, &rows, tf, name);
    }
    let text = table(&rows, format)?;
    match out {
        None => super::out(&text),
        Some(path) => {
            let mut f = std::fs::File::create(path)
                .with_context(|| format!("cannot write {}", path.display()))?;
            f.write_all(text.as_bytes())
                .and_then(|()| f.flush())
                .with_context(|| format!("cannot write {}", path.display()))
        }
    }
}

fn table(rows: &[FrequencyPoint], format: BodeFormat) -> Result<String> {
    Ok(match format {
        BodeFormat::Json => format!(
            "{}\n",
            super::format::without_negative_zeros(&serde_json::to_string_pretty(rows)?)
        ),
        BodeFormat::Csv => {
            let mut w = csv::Writer::from_writer(Vec::new());
            w.write_record(["omega", "magnitude_db", "phase_deg"])?;
            for r in rows {
                w.write_record([
                    r.omega.to_string(),
                    r.magnitude_db.to_string(),
                    r.phase_deg.to_string(),
                ])?;
            }
            String::from_utf8(w.into_inner()?)?
        }
        BodeFormat::Text | BodeFormat::Arrow => {
            let mut s = format!(
                "{:>24} {:>24} {:>24}\n",
                "omega (rad/s)", "magnitude (dB)", "phase (deg)"
            );
            for r in rows {
                s += &format!(
                    "{:>24} {:>24} {:>24}\n",
                    full(r.omega),
                    full(r.magnitude_db),
                    full(r.phase_deg)
                );
            }
            s
        }
    })
}

fn write_arrow(
    path: &Path,
    rows: &[FrequencyPoint],
    tf: &TransferFunction,
    name: &str,
) -> Result<()> {
    let unit = |u: &str| HashMap::from([("unit".to_string(), u.to_string())]);
    let schema = Arc::new(Schema::new_with_metadata(
        vec![
            Field::new("omega", DataType::Float64, false).with_metadata(unit("rad/s")),
            Field::new("magnitude_db", DataType::Float64, false).with_metadata(unit("dB")),
            Field::new("phase_deg", DataType::Float64, false).with_metadata(unit("deg")),
        ],
        HashMap::from([
            ("bike".to_string(), name.to_string()),
            ("speed".to_string(), full(tf.speed)),
            ("whipple".to_string(), env!("CARGO_PKG_VERSION").to_string()),
        ]),
    ));
    let col = |f: fn(&FrequencyPoint) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from_iter_values(rows.iter().map(f)))
    };
    let batch = RecordBatch::try_new(
        schema.clone(),
        vec![
            col(|r| r.omega),
            col(|r| r.magnitude_db),
            col(|r| r.phase_deg),
        ],
    )?;
    whipple::output::ipc::write_file(path, &schema, &[batch])?;
    Ok(())
}
