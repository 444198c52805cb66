//! `whipple eig`: the eigenvalue table of one bike, with mode labels and optionally eigenvectors.
//!
//! Formats: aligned text, CSV, JSON, Arrow IPC (the same rows and columns), and JBike6's "Save
//! eigenvalues" ASCII text: one row per speed, `v` then the real and imaginary parts of the four
//! eigenvalues, in MATLAB's `save -ascii -double` number layout (with 17 significant digits), after
//! `%` comment lines that MATLAB's `load` skips.

use super::format::{SpeedList, full, parse_list};
use anyhow::{Context, Result};
use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use clap::ValueEnum;
use serde::Serialize;
use std::collections::HashMap;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use whipple::eigen::{self, C64, LabelStream, LabelledEigenvalues, Mode, Speeds};
use whipple::linear::Matrices;
use whipple::output::ipc::{IpcFileWriter, PlacedRows};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The bike file (TOML, JBini .m or BicycleParameters .txt, recognised by content), or `-` for
    /// standard input
    bike: PathBuf,
    /// A rider file (BicycleParameters' <Rider><Bike>Benchmark.txt), added to the rear frame B (`-`:
    /// standard input, when the bike file is not)
    #[arg(short = 'r', long, value_name = "FILE")]
    rider: Option<PathBuf>,
    #[command(flatten)]
    edits: super::input::Edits,
    /// Speeds MIN:MAX:COUNT (m/s), evenly spaced, computed from their index (MIN:MAX: 11 speeds)
    #[arg(short = 's', long, default_value = "0:10:11", value_parser = parse_list, allow_hyphen_values = true)]
    speeds: SpeedList,
    /// Output format
    #[arg(short = 'f', long, value_enum, default_value_t = Format::Text)]
    format: Format,
    /// Also print the eigenvectors, state order [phi, delta, phidot, deltadot], largest component 1
    #[arg(long)]
    vectors: bool,
    /// Write to this file instead of standard output (required for arrow)
    #[arg(short = 'o', long)]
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

/// Speeds per batch of the text formats (a few MB of text per batch at most) and of Arrow.
const TEXT_BATCH: u64 = 1024;
const ARROW_BATCH: u64 = 2048;

pub fn run(mut args: Args) -> Result<()> {
    // Written whole or not at all: to a temporary name beside --out, renamed once complete.
    let out = args.out.take();
    super::staged(out.as_deref(), |path| {
        args.out = path.map(Path::to_path_buf);
        run_to(args)
    })
}

fn run_to(args: Args) -> Result<()> {
    let bike = super::load_bike(&args.bike, args.rider.as_deref(), &args.edits)?;
    let m = Matrices::from_benchmark(&bike.benchmark());
    if args.format == Format::Arrow && args.out.is_none() {
        anyhow::bail!("`--format arrow` writes a binary file: give it with `--out FILE`");
    }
    if args.format == Format::Jbike6 && args.vectors {
        anyhow::bail!(
            "`--vectors` does not fit JBike6's eigenvalue layout: use csv, json or arrow"
        );
    }
    let list = args.speeds;
    let speeds = Speeds {
        from: list.min,
        to: list.max,
        count: list.count as u64,
    };
    let stream = LabelStream::new(&m, speeds);
    let table = Table {
        m,
        vectors: args.vectors,
        name: args.edits.titled(&bike.name),
        mode_width: mode_width(&stream),
    };
    if let (Format::Arrow, Some(path)) = (args.format, &args.out) {
        // Created here first so that a file that cannot be made says so as before; the writer's own
        // errors name the file.
        let mut file = std::fs::File::create(path)
            .with_context(|| format!("cannot write {}", path.display()))?;
        // Rows are placed in the file; a pipe (`--out /dev/stdout`) cannot be written out of order,
        // so it gets the whole table at once, as before.
        if file.stream_position().is_ok() {
            let stream = || LabelStream::new(&m, speeds).with_block(ARROW_BATCH);
            return write_arrow(path, stream, &table, speeds.count);
        }
        return write_arrow_whole(path, stream.with_block(ARROW_BATCH), &table);
    }
    let mut out: Box<dyn Write> = match &args.out {
        Some(path) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(path)
                .with_context(|| format!("cannot write {}", path.display()))?,
        )),
        None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
    };
    let target = match &args.out {
        Some(path) => path.display().to_string(),
        None => "to standard output".to_string(),
    };
    write_text(&mut out, stream.with_block(TEXT_BATCH), &table, args.format)
        .and_then(|()| Ok(out.flush()?))
        .with_context(|| format!("cannot write {target}"))
}

/// The width of the text format's mode column: 8, or the longest label the speeds can take.
fn mode_width(stream: &LabelStream) -> usize {
    stream
        .modes()
        .iter()
        .map(|m| m.as_str().len())
        .fold(8, usize::max)
}

/// The table in a text `format`, formatted by the workers a batch at a time and written in order.
fn write_text(
    out: &mut dyn Write,
    stream: LabelStream,
    table: &Table,
    format: Format,
) -> Result<()> {
    stream.in_order(
        |first, rows| table.text(format, first, rows),
        |_, text| -> Result<()> {
            out.write_all(&text?)?;
            Ok(())
        },
    )?;
    if format == Format::Json {
        // The array's end (it always has rows: a speed list is never empty).
        writeln!(out, "\n]")?;
    }
    Ok(())
}

/// What every batch of the table needs.
struct Table {
    m: Matrices,
    vectors: bool,
    name: String,
    /// The width of the text format's mode column.
    mode_width: usize,
}

impl Table {
    /// The four rows of each speed, with eigenvectors if asked for.
    fn rows(&self, table: &[LabelledEigenvalues]) -> Vec<Row> {
        let mut rows = Vec::with_capacity(4 * table.len());
        for t in table {
            for k in 0..4 {
                let z = t.values[k];
                let vector = self
                    .vectors
                    .then(|| eigen::eigenvector(&self.m, t.speed, z).map(|c: C64| [c.re, c.im]));
                rows.push(Row {
                    speed: t.speed,
                    mode: t.modes[k].as_str(),
                    re: z.re,
                    im: z.im,
                    vector,
                });
            }
        }
        rows
    }

    /// The text of the speeds `first..first + table.len()` in `format`, with the header (or the
    /// JSON array's start) before the first speed of the list and the JSON separator before the
    /// others.
    fn text(&self, format: Format, first: u64, table: &[LabelledEigenvalues]) -> Result<Vec<u8>> {
        let mut out = Vec::new();
        match format {
            Format::Arrow => unreachable!("arrow is written in place"),
            Format::Jbike6 => write_jbike6(&mut out, first, table, &self.name, self.m.g)?,
            Format::Json => {
                // Each batch as a pretty array, less its brackets: the elements and their
                // separators come out as in the whole array.
                let json = serde_json::to_string_pretty(&self.rows(table))?;
                let inner = json
                    .strip_prefix("[\n")
                    .and_then(|j| j.strip_suffix("\n]"))
                    .context("a JSON array of rows")?;
                out.extend_from_slice(if first == 0 { b"[\n" } else { b",\n" });
                out.extend_from_slice(inner.as_bytes());
            }
            Format::Csv => {
                let mut w = csv::Writer::from_writer(&mut out);
                if first == 0 {
                    let mut header = vec!["speed", "mode", "re", "im"];
                    if self.vectors {
                        header.extend(VECTOR_COLUMNS);
                    }
                    w.write_record(&header)?;
                }
                for r in &self.rows(table) {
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
                if first == 0 {
                    write!(
                        out,
                        "{:>24} {:>w$} {:>24} {:>24}",
                        "speed (m/s)",
                        "mode",
                        "re (1/s)",
                        "im (rad/s)",
                        w = self.mode_width
                    )?;
                    if self.vectors {
                        for c in VECTOR_COLUMNS {
                            write!(out, " {c:>24}")?;
                        }
                    }
                    writeln!(out)?;
                }
                for r in &self.rows(table) {
                    write!(
                        out,
                        "{:>24} {:>w$} {:>24} {:>24}",
                        full(r.speed),
                        r.mode,
                        full(r.re),
                        full(r.im),
                        w = self.mode_width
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
        Ok(out)
    }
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

/// JBike6's "Save eigenvalues" ASCII layout: `%` header lines (before the first speed of the list,
/// `first` = 0), then one row per speed with `v` and the real and imaginary parts of the four
/// eigenvalues, in the table's order (weave, weave, capsize, castor). MATLAB reads it with
/// `load(file, '-ascii')` as a matrix of 9 columns.
fn write_jbike6(
    out: &mut dyn Write,
    first: u64,
    table: &[LabelledEigenvalues],
    name: &str,
    g: f64,
) -> Result<()> {
    if first == 0 {
        let modes = table
            .first()
            .map(|t| t.modes.map(|m| m.as_str()).join(", "))
            .unwrap_or_default();
        writeln!(
            out,
            "% JBike6 eigenvalues of {}, written by whipple {} (g = {} m/s^2)",
            super::format::shown(&name.replace(['\n', '\r'], " ")),
            env!("CARGO_PKG_VERSION"),
            full(g)
        )?;
        writeln!(
            out,
            "% one row per speed: v (m/s), then Re and Im (1/s) of eigenvalues 1 to 4 ({modes})"
        )?;
        writeln!(out, "% columns: v re1 im1 re2 im2 re3 im3 re4 im4")?;
    }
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

/// A block whose label texts are not as long as predicted (a speed within rounding of a double root
/// took the labels of the interval beyond it): the file is written again with the lengths counted.
#[derive(Debug)]
struct Mispredicted;

impl std::fmt::Display for Mispredicted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("mode labels of another length than predicted")
    }
}

impl std::error::Error for Mispredicted {}

/// The rows as an Arrow IPC file of one record batch: `speed`, `mode`, `re`, `im` (and the vector
/// columns), units in the field metadata, the bike's name and g in the schema metadata. The batch is
/// placed: its size is known from the number of speeds and the labels' lengths, predicted from the
/// intervals between double roots ([`LabelStream::predicted_label_bytes`]), so each run of rows goes
/// straight to its place in the file. Where a block's labels are not as predicted, the file is
/// written again with the lengths counted first.
fn write_arrow(
    path: &Path,
    stream: impl Fn() -> LabelStream,
    table: &Table,
    count: u64,
) -> Result<()> {
    let predicted = {
        let s = stream();
        let block = s.block();
        (0..count.div_ceil(block))
            .map(|b| s.predicted_label_bytes(b * block, ((b + 1) * block).min(count)))
            .collect::<Vec<u64>>()
    };
    write_arrow_predicted(path, stream, table, count, &predicted)
}

/// [`write_arrow`] with the label bytes of each block predicted as `predicted`.
fn write_arrow_predicted(
    path: &Path,
    stream: impl Fn() -> LabelStream,
    table: &Table,
    count: u64,
    predicted: &[u64],
) -> Result<()> {
    match write_placed(path, stream(), table, count, predicted) {
        Err(e) if e.is::<Mispredicted>() => {
            let mut counted = Vec::with_capacity(predicted.len());
            stream().in_order(
                |_, rows| {
                    rows.iter()
                        .flat_map(|t| t.modes)
                        .map(|m| m.as_str().len() as u64)
                        .sum::<u64>()
                },
                |_, bytes| -> Result<()> {
                    counted.push(bytes);
                    Ok(())
                },
            )?;
            write_placed(path, stream(), table, count, &counted)
        }
        r => r,
    }
}

/// [`write_arrow`] with the label bytes of each block given.
fn write_placed(
    path: &Path,
    stream: LabelStream,
    table: &Table,
    count: u64,
    block_bytes: &[u64],
) -> Result<()> {
    let block = stream.block();
    let starts: Vec<u64> = block_bytes
        .iter()
        .scan(0, |at, &b| {
            let start = *at;
            *at += b;
            Some(start)
        })
        .collect();
    let total: u64 = block_bytes.iter().sum();
    let schema = arrow_schema(table.vectors, &table.name, table.m.g);
    let mut w = IpcFileWriter::create(path, &schema)?;
    let mut batch = w.placed_batch(4 * count, &[total])?;
    stream.in_any_order(
        |first, speeds| -> Result<PlacedRows> {
            let b = (first / block) as usize;
            let mut placed = arrow_rows(first, speeds, starts[b], block_bytes[b])?;
            if table.vectors {
                let rows = || speeds.iter().flat_map(|t| (0..4).map(move |k| (t, k)));
                let vectors: Vec<[C64; 4]> = rows()
                    .map(|(t, k)| eigen::eigenvector(&table.m, t.speed, t.values[k]))
                    .collect();
                for c in 0..VECTOR_COLUMNS.len() {
                    let part = |z: &C64| if c % 2 == 0 { z.re } else { z.im };
                    placed = placed.f64(vectors.iter().map(|v| part(&v[c / 2])));
                }
            }
            Ok(placed)
        },
        |_, placed| -> Result<()> {
            batch.write(&placed?)?;
            Ok(())
        },
    )?;
    batch.finish()?;
    w.finish()?;
    Ok(())
}

/// The `speed`, `mode`, `re` and `im` columns of the rows of the speeds `first..`, encoded straight
/// into their bytes, four rows per speed; the label texts start at byte `start` of the column and
/// fill `bytes` ([`Mispredicted`] otherwise).
fn arrow_rows(
    first: u64,
    speeds: &[LabelledEigenvalues],
    start: u64,
    bytes: u64,
) -> Result<PlacedRows> {
    const ARRANGED: [Mode; 4] = [Mode::Weave, Mode::Weave, Mode::Capsize, Mode::Castor];
    const LABELS: &[u8] = b"weaveweavecapsizecastor";
    const ENDS: [u64; 4] = [5, 10, 17, 23];
    let n = speeds.len();
    let (mut speed, mut re, mut im) = (
        Vec::with_capacity(32 * n),
        Vec::with_capacity(32 * n),
        Vec::with_capacity(32 * n),
    );
    let (mut ends, mut labels) = (
        Vec::with_capacity(16 * n),
        Vec::with_capacity(bytes as usize),
    );
    for t in speeds {
        speed.extend_from_slice([t.speed.to_le_bytes(); 4].as_flattened());
        re.extend_from_slice(t.values.map(|z| z.re.to_le_bytes()).as_flattened());
        im.extend_from_slice(t.values.map(|z| z.im.to_le_bytes()).as_flattened());
        let at = start + labels.len() as u64;
        if t.modes == ARRANGED {
            // The labels of most speeds, as `arrange` orders them.
            labels.extend_from_slice(LABELS);
            ends.extend_from_slice(ENDS.map(|e| ((at + e) as i32).to_le_bytes()).as_flattened());
        } else {
            for m in t.modes {
                labels.extend_from_slice(m.as_str().as_bytes());
                let end = (start + labels.len() as u64) as i32;
                ends.extend_from_slice(&end.to_le_bytes());
            }
        }
    }
    if labels.len() as u64 != bytes {
        return Err(Mispredicted.into());
    }
    Ok(PlacedRows::new(4 * first, 4 * n as u64)
        .f64_encoded(speed)
        .utf8_encoded(start, ends, labels)
        .f64_encoded(re)
        .f64_encoded(im))
}

/// The Arrow file of [`write_arrow`] from one batch held whole, written in order.
fn write_arrow_whole(path: &Path, stream: LabelStream, table: &Table) -> Result<()> {
    let mut speeds = Vec::new();
    stream.in_order(
        |_, rows| rows.to_vec(),
        |_, rows| -> Result<()> {
            speeds.extend(rows);
            Ok(())
        },
    )?;
    let rows = table.rows(&speeds);
    let schema = arrow_schema(table.vectors, &table.name, table.m.g);
    let mut columns: Vec<ArrayRef> = vec![
        Arc::new(Float64Array::from_iter_values(rows.iter().map(|r| r.speed))),
        Arc::new(StringArray::from_iter_values(rows.iter().map(|r| r.mode))),
        Arc::new(Float64Array::from_iter_values(rows.iter().map(|r| r.re))),
        Arc::new(Float64Array::from_iter_values(rows.iter().map(|r| r.im))),
    ];
    if table.vectors {
        for k in 0..VECTOR_COLUMNS.len() {
            columns.push(Arc::new(Float64Array::from_iter_values(
                rows.iter()
                    .map(|r| r.vector.map_or(f64::NAN, |v| v[k / 2][k % 2])),
            )));
        }
    }
    let batch = RecordBatch::try_new(schema.clone(), columns)?;
    whipple::output::ipc::write_file(path, &schema, &[batch])?;
    Ok(())
}

/// The schema of the Arrow table.
fn arrow_schema(vectors: bool, name: &str, g: f64) -> SchemaRef {
    let unit = |u: &str| HashMap::from([("unit".to_string(), u.to_string())]);
    let mut fields = vec![
        Field::new("speed", DataType::Float64, false).with_metadata(unit("m/s")),
        Field::new("mode", DataType::Utf8, false),
        Field::new("re", DataType::Float64, false).with_metadata(unit("1/s")),
        Field::new("im", DataType::Float64, false).with_metadata(unit("rad/s")),
    ];
    if vectors {
        for c in VECTOR_COLUMNS {
            fields.push(Field::new(c, DataType::Float64, false).with_metadata(unit("1")));
        }
    }
    Arc::new(Schema::new_with_metadata(
        fields,
        HashMap::from([
            ("bike".to_string(), name.to_string()),
            ("g".to_string(), full(g)),
            ("whipple".to_string(), env!("CARGO_PKG_VERSION").to_string()),
        ]),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use whipple::bike::Benchmark;

    /// The benchmark bicycle, and one without trail or gyroscopic effect whose capsize and castor
    /// eigenvalues merge into a second pair (labels of other lengths).
    fn tables(vectors: bool) -> [Table; 2] {
        let mut two = Benchmark::meijaard2007();
        (two.mH, two.xH, two.zH, two.lam, two.c, two.IRyy, two.IFyy) =
            (4.0, 1.02, -1.6, (-2f64).to_radians(), 0.0, 0.0, 0.0);
        [Benchmark::meijaard2007(), two].map(|b| {
            let m = Matrices::from_benchmark(&b);
            let s = LabelStream::new(
                &m,
                Speeds {
                    from: -10.0,
                    to: 10.0,
                    count: 3,
                },
            );
            Table {
                m,
                vectors,
                name: "benchmark".to_string(),
                mode_width: mode_width(&s),
            }
        })
    }

    fn stream(table: &Table, (from, to, count): (f64, f64, u64), block: u64) -> LabelStream {
        LabelStream::new(&table.m, Speeds { from, to, count }).with_block(block)
    }

    const GRIDS: [(f64, f64, u64); 4] = [
        (0.0, 10.0, 11),
        (-10.0, 10.0, 201),
        (0.0, 10.0, 101),
        (5.0, 5.0, 1),
    ];

    /// Batches of any size write what one batch of the whole list writes (the table formatted at
    /// once, as before streaming), and the JSON stays one valid array.
    #[test]
    fn text_batches_join_into_the_whole_table() {
        for format in [Format::Text, Format::Csv, Format::Json, Format::Jbike6] {
            for vectors in [false, true] {
                if format == Format::Jbike6 && vectors {
                    continue;
                }
                for (table, grid) in tables(vectors).iter().flat_map(|t| GRIDS.map(|g| (t, g))) {
                    let text = |block| {
                        let mut out = Vec::new();
                        write_text(&mut out, stream(table, grid, block), table, format).unwrap();
                        out
                    };
                    let whole = text(grid.2);
                    for block in [1, 2, 3, 7, 64] {
                        assert!(
                            text(block) == whole,
                            "{format:?} vectors {vectors} {grid:?} in batches of {block}"
                        );
                    }
                    if format == Format::Json {
                        let rows: Vec<serde_json::Value> = serde_json::from_slice(&whole).unwrap();
                        assert_eq!(rows.len() as u64, 4 * grid.2);
                    }
                }
            }
        }
    }

    /// Rows placed run by run, in the order labelling reaches them, make the file that the whole
    /// batch makes.
    #[test]
    fn placed_arrow_is_the_whole_batch() {
        let dir = tempfile::tempdir().unwrap();
        for vectors in [false, true] {
            for (table, grid) in tables(vectors).iter().flat_map(|t| GRIDS.map(|g| (t, g))) {
                let whole = dir.path().join("whole.arrow");
                write_arrow_whole(&whole, stream(table, grid, 5), table).unwrap();
                for block in [1, 3, 64] {
                    let placed = dir.path().join("placed.arrow");
                    let make = || stream(table, grid, block);
                    write_arrow(&placed, make, table, grid.2).unwrap();
                    assert!(
                        std::fs::read(&placed).unwrap() == std::fs::read(&whole).unwrap(),
                        "vectors {vectors} {grid:?} in runs of {block}"
                    );
                    // A wrong prediction (as within rounding of a double root) is found and the
                    // file written again.
                    let wrong = vec![1; grid.2.div_ceil(block) as usize];
                    write_arrow_predicted(&placed, make, table, grid.2, &wrong).unwrap();
                    assert!(
                        std::fs::read(&placed).unwrap() == std::fs::read(&whole).unwrap(),
                        "vectors {vectors} {grid:?} in runs of {block}, mispredicted"
                    );
                }
            }
        }
    }

    #[test]
    fn matlab_numbers() {
        assert_eq!(matlab_e(1.0), "   1.0000000000000000e+00");
        assert_eq!(matlab_e(-0.5), "  -5.0000000000000000e-01");
        assert_eq!(matlab_e(-1e100), " -1.0000000000000000e+100");
        let x = 5.276951579980138;
        assert_eq!(matlab_e(x).trim().parse::<f64>().unwrap(), x);
    }
}
