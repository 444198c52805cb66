//! The tables of a study run: their schema with units, the rows, and the Arrow IPC, CSV and Parquet
//! writers; the run's manifest ([`manifest`]).
//!
//! Two tables (see the README's column reference):
//! - **designs**: one row per design, in index order: `design`, one column per varied parameter (its
//!   value in the study file's units), `status`, `reason`, then the results ([`ResultColumn`]; the
//!   margin columns only with `margins = true`, `double_root_speed` only with `double_roots = true`);
//! - **eigenvalues** (when the study asks for it): `design, speed, mode, re, im`, four rows per design
//!   and speed.
//!
//! Arrow fields carry their unit (`unit`) and meaning (`description`) as field metadata; the schema
//! carries the tool version (`whipple.version`) and the study file's text (`whipple.study`) and
//! nothing else, so tables are byte-identical on any thread count and on a rerun. CSV has a header row
//! in the same column order; an absent value is an empty field (null in Arrow and Parquet); numbers are
//! written in their shortest round-trip form.

pub mod ipc;
pub mod manifest;

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::sync::Arc;

use arrow_array::builder::{Float64Builder, StringBuilder, UInt32Builder, UInt64Builder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{ArrowError, DataType, Field, Metadata, Schema, SchemaRef};

use crate::eigen::Mode;
use crate::study::{AnalysisSpec, Study};

/// A table format of the outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// Arrow IPC file (`.arrow`, "Feather v2"): pyarrow, polars, pandas, R arrow, MATLAB.
    Arrow,
    /// Comma-separated values with a header row (`.csv`).
    Csv,
    /// Apache Parquet, Snappy-compressed (`.parquet`): DuckDB, Spark, pandas, polars.
    Parquet,
}

impl Format {
    /// Every format, in the order they are written.
    pub const ALL: [Format; 3] = [Format::Arrow, Format::Csv, Format::Parquet];

    /// The name used in study files: `arrow`, `csv`, `parquet`.
    pub fn name(self) -> &'static str {
        match self {
            Format::Arrow => "arrow",
            Format::Csv => "csv",
            Format::Parquet => "parquet",
        }
    }

    /// The format of a name used in study files.
    pub fn from_name(name: &str) -> Option<Format> {
        Format::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The file extension (without the dot), the same as the name.
    pub fn extension(self) -> &'static str {
        self.name()
    }
}

/// The outcome of one design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Status {
    /// Analysed.
    #[default]
    Ok,
    /// A validity rule is broken (`DESIGN.md` §2): not analysed; `reason` says which.
    Invalid,
    /// The analysis failed (non-finite coefficients, or an internal error): `reason` says why.
    Failed,
}

impl Status {
    /// Every status.
    pub const ALL: [Status; 3] = [Status::Ok, Status::Invalid, Status::Failed];

    /// The value of the `status` column: `ok`, `invalid`, `failed`.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Invalid => "invalid",
            Status::Failed => "failed",
        }
    }

    /// The status of a `status` column value.
    pub fn from_name(s: &str) -> Option<Status> {
        Status::ALL.into_iter().find(|x| x.as_str() == s)
    }
}

/// The results of one design: one row of the designs table, less the index and parameter values.
///
/// `None` is an absent value: not computed (margins or double roots not requested, invalid design), or
/// not there (no weave speed in the range).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Record {
    /// The outcome.
    pub status: Status,
    /// Why the design is invalid or failed; `None` when ok.
    pub reason: Option<String>,
    /// Weave speed (m/s).
    pub weave_speed: Option<f64>,
    /// Capsize speed (m/s).
    pub capsize_speed: Option<f64>,
    /// Lower end of the first stable interval (m/s).
    pub stable_from: Option<f64>,
    /// Upper end of the first stable interval (m/s).
    pub stable_to: Option<f64>,
    /// Number of stable intervals in the speed range.
    pub stable_intervals: Option<u32>,
    /// Total length of the stable set in the range (m/s).
    pub stable_width: Option<f64>,
    /// Minimum over the range of the largest real part of the eigenvalues (1/s).
    pub max_stability: Option<f64>,
    /// Where `max_stability` is reached (m/s).
    pub max_stability_speed: Option<f64>,
    /// |Im λ| of the weave pair at the weave speed (rad/s).
    pub weave_frequency: Option<f64>,
    /// The lowest double-root speed in the range (m/s).
    pub double_root_speed: Option<f64>,
    /// Lower end of the first bounded-growth interval (m/s).
    pub bounded_from: Option<f64>,
    /// Upper end of the first bounded-growth interval (m/s).
    pub bounded_to: Option<f64>,
}

impl Record {
    /// A row for a design that breaks a validity rule.
    pub fn invalid(reason: String) -> Record {
        Record {
            status: Status::Invalid,
            reason: Some(reason),
            ..Record::default()
        }
    }

    /// A row for a design whose analysis failed.
    pub fn failed(reason: String) -> Record {
        Record {
            status: Status::Failed,
            reason: Some(reason),
            ..Record::default()
        }
    }
}

/// One row of the eigenvalue table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EigenRow {
    /// Design index.
    pub design: u64,
    /// Speed (m/s).
    pub speed: f64,
    /// The mode the eigenvalue belongs to.
    pub mode: Mode,
    /// Real part (1/s).
    pub re: f64,
    /// Imaginary part (rad/s).
    pub im: f64,
}

/// Consecutive rows of the designs table (and their eigenvalue rows), as computed by one worker.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rows {
    /// Index of the first design.
    pub first: u64,
    /// Number of varied parameters.
    pub params: usize,
    /// The varied parameters' values, `params` per row.
    pub values: Vec<f64>,
    /// The results, one per row.
    pub records: Vec<Record>,
    /// The eigenvalue rows of these designs, in design order.
    pub eigen: Vec<EigenRow>,
}

impl Rows {
    /// Empty rows starting at design `first`, with room for `n` designs.
    pub fn with_capacity(first: u64, params: usize, n: usize) -> Rows {
        Rows {
            first,
            params,
            values: Vec::with_capacity(n * params),
            records: Vec::with_capacity(n),
            eigen: Vec::new(),
        }
    }

    /// The number of design rows.
    pub fn len(&self) -> usize {
        self.records.len()
    }

    /// Whether there are no design rows.
    pub fn is_empty(&self) -> bool {
        self.records.is_empty()
    }
}

/// A column of a table: name, unit, meaning.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Column {
    /// The column name.
    pub name: String,
    /// The Arrow type.
    pub data_type: DataType,
    /// Whether the column may hold nulls.
    pub nullable: bool,
    /// The unit (empty for none).
    pub unit: String,
    /// What the column holds.
    pub description: String,
}

impl Column {
    fn new(name: &str, data_type: DataType, nullable: bool, unit: &str, description: &str) -> Self {
        Column {
            name: name.to_string(),
            data_type,
            nullable,
            unit: unit.to_string(),
            description: description.to_string(),
        }
    }

    fn field(&self) -> Field {
        let mut md = Metadata::new();
        if !self.unit.is_empty() {
            md.insert("unit", self.unit.clone());
        }
        md.insert("description", self.description.clone());
        Field::new(&self.name, self.data_type.clone(), self.nullable).with_metadata(md)
    }
}

/// A result column of the designs table (after `design`, the parameters, `status` and `reason`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ResultColumn {
    /// `weave_speed` (m/s).
    WeaveSpeed,
    /// `capsize_speed` (m/s).
    CapsizeSpeed,
    /// `stable_from` (m/s).
    StableFrom,
    /// `stable_to` (m/s).
    StableTo,
    /// `stable_intervals` (count, unsigned integer).
    StableIntervals,
    /// `stable_width` (m/s).
    StableWidth,
    /// `max_stability` (1/s), with margins only.
    MaxStability,
    /// `max_stability_speed` (m/s), with margins only.
    MaxStabilitySpeed,
    /// `weave_frequency` (rad/s).
    WeaveFrequency,
    /// `double_root_speed` (m/s), with double roots only.
    DoubleRootSpeed,
    /// `bounded_from` (m/s), with margins only.
    BoundedFrom,
    /// `bounded_to` (m/s), with margins only.
    BoundedTo,
}

impl ResultColumn {
    /// Every result column, in table order.
    pub const ALL: [ResultColumn; 12] = [
        ResultColumn::WeaveSpeed,
        ResultColumn::CapsizeSpeed,
        ResultColumn::StableFrom,
        ResultColumn::StableTo,
        ResultColumn::StableIntervals,
        ResultColumn::StableWidth,
        ResultColumn::MaxStability,
        ResultColumn::MaxStabilitySpeed,
        ResultColumn::WeaveFrequency,
        ResultColumn::DoubleRootSpeed,
        ResultColumn::BoundedFrom,
        ResultColumn::BoundedTo,
    ];

    /// The columns a study writes: all but the margin columns without `margins = true` and
    /// `double_root_speed` without `double_roots = true`.
    pub fn of(spec: &AnalysisSpec) -> Vec<ResultColumn> {
        use ResultColumn::*;
        ResultColumn::ALL
            .into_iter()
            .filter(|c| match c {
                MaxStability | MaxStabilitySpeed | BoundedFrom | BoundedTo => spec.margins,
                DoubleRootSpeed => spec.double_roots,
                _ => true,
            })
            .collect()
    }

    /// Name, unit and meaning.
    pub fn info(self) -> (&'static str, &'static str, &'static str) {
        use ResultColumn::*;
        match self {
            WeaveSpeed => (
                "weave_speed",
                "m/s",
                "lower end of the first stable interval where a complex pair (the weave) crosses; null if none",
            ),
            CapsizeSpeed => (
                "capsize_speed",
                "m/s",
                "upper end of the first stable interval where a real eigenvalue (the capsize) crosses; null if none",
            ),
            StableFrom => (
                "stable_from",
                "m/s",
                "lower end of the first stable speed interval in the range; null if none",
            ),
            StableTo => (
                "stable_to",
                "m/s",
                "upper end of the first stable speed interval in the range; null if none",
            ),
            StableIntervals => (
                "stable_intervals",
                "",
                "number of stable speed intervals in the range",
            ),
            StableWidth => (
                "stable_width",
                "m/s",
                "total length of the stable speeds in the range",
            ),
            MaxStability => (
                "max_stability",
                "1/s",
                "minimum over the range of the largest real part of the eigenvalues",
            ),
            MaxStabilitySpeed => (
                "max_stability_speed",
                "m/s",
                "speed where max_stability is reached",
            ),
            WeaveFrequency => (
                "weave_frequency",
                "rad/s",
                "|Im| of the weave pair at the weave speed; null without a weave speed",
            ),
            DoubleRootSpeed => (
                "double_root_speed",
                "m/s",
                "lowest speed in the range where two real eigenvalues meet; null if none",
            ),
            BoundedFrom => (
                "bounded_from",
                "m/s",
                "lower end of the first interval where every eigenvalue in the right half plane has |λ| <= bounded_radius; null if none",
            ),
            BoundedTo => (
                "bounded_to",
                "m/s",
                "upper end of that interval; null if none",
            ),
        }
    }

    /// The column name.
    pub fn name(self) -> &'static str {
        self.info().0
    }

    /// The value of this column in a record (the count converted to a float).
    #[inline]
    pub fn get(self, r: &Record) -> Option<f64> {
        use ResultColumn::*;
        match self {
            WeaveSpeed => r.weave_speed,
            CapsizeSpeed => r.capsize_speed,
            StableFrom => r.stable_from,
            StableTo => r.stable_to,
            StableIntervals => r.stable_intervals.map(f64::from),
            StableWidth => r.stable_width,
            MaxStability => r.max_stability,
            MaxStabilitySpeed => r.max_stability_speed,
            WeaveFrequency => r.weave_frequency,
            DoubleRootSpeed => r.double_root_speed,
            BoundedFrom => r.bounded_from,
            BoundedTo => r.bounded_to,
        }
    }
}

/// The designs table of a study: its columns, Arrow schema, and the conversion of rows to Arrow
/// batches and CSV text.
#[derive(Debug, Clone)]
pub struct DesignTable {
    /// The columns, in order.
    pub columns: Vec<Column>,
    /// The Arrow schema (with the version and study text as metadata).
    pub schema: SchemaRef,
    results: Vec<ResultColumn>,
    params: usize,
}

impl DesignTable {
    /// The designs table of `study`.
    pub fn new(study: &Study) -> DesignTable {
        let mut columns = vec![Column::new(
            "design",
            DataType::UInt64,
            false,
            "",
            "design index, row-major over the axes (last axis fastest)",
        )];
        for p in study.params() {
            columns.push(Column::new(
                &p.name,
                DataType::Float64,
                false,
                p.unit,
                &format!("varied parameter `{}` of the base bike", p.name),
            ));
        }
        columns.push(Column::new(
            "status",
            DataType::Utf8,
            false,
            "",
            "ok, invalid (a validity rule is broken: not analysed) or failed (the analysis failed)",
        ));
        columns.push(Column::new(
            "reason",
            DataType::Utf8,
            true,
            "",
            "why the design is invalid or failed; null when ok",
        ));
        let results = ResultColumn::of(&study.analysis);
        for c in &results {
            let (name, unit, desc) = c.info();
            let t = if *c == ResultColumn::StableIntervals {
                DataType::UInt32
            } else {
                DataType::Float64
            };
            columns.push(Column::new(name, t, true, unit, desc));
        }
        DesignTable {
            schema: schema(&columns, &study.text),
            columns,
            results,
            params: study.param_count(),
        }
    }

    /// The Arrow batch of `rows`.
    ///
    /// # Errors
    ///
    /// If the rows do not match the schema (a bug).
    pub fn batch(&self, rows: &Rows) -> Result<RecordBatch, ArrowError> {
        let n = rows.len();
        let p = self.params;
        let mut design = UInt64Builder::with_capacity(n);
        let mut params: Vec<Float64Builder> =
            (0..p).map(|_| Float64Builder::with_capacity(n)).collect();
        let mut status = StringBuilder::with_capacity(n, 2 * n);
        let mut reason = StringBuilder::with_capacity(n, 0);
        let mut count = UInt32Builder::with_capacity(n);
        let mut floats: Vec<(ResultColumn, Float64Builder)> = self
            .results
            .iter()
            .filter(|&&c| c != ResultColumn::StableIntervals)
            .map(|&c| (c, Float64Builder::with_capacity(n)))
            .collect();
        // One pass over the rows, appending to every column.
        for (i, r) in rows.records.iter().enumerate() {
            design.append_value(rows.first + i as u64);
            for (j, col) in params.iter_mut().enumerate() {
                col.append_value(rows.values[i * p + j]);
            }
            status.append_value(r.status.as_str());
            reason.append_option(r.reason.as_deref());
            count.append_option(r.stable_intervals);
            for (c, b) in floats.iter_mut() {
                b.append_option(c.get(r));
            }
        }
        let mut cols: Vec<ArrayRef> = Vec::with_capacity(self.columns.len());
        cols.push(Arc::new(design.finish()));
        for mut c in params {
            cols.push(Arc::new(c.finish()));
        }
        cols.push(Arc::new(status.finish()));
        cols.push(Arc::new(reason.finish()));
        let mut floats = floats.into_iter();
        for &c in &self.results {
            if c == ResultColumn::StableIntervals {
                cols.push(Arc::new(count.finish()));
            } else if let Some((_, mut b)) = floats.next() {
                cols.push(Arc::new(b.finish()));
            }
        }
        RecordBatch::try_new(self.schema.clone(), cols)
    }

    /// Appends the CSV rows (no header) of `rows` to `out`.
    pub fn csv(&self, rows: &Rows, out: &mut Vec<u8>) {
        let mut w = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(std::mem::take(out));
        let mut num = ryu::Buffer::new();
        let mut int = itoa_buf::Buffer::new();
        let p = self.params;
        for (i, r) in rows.records.iter().enumerate() {
            let _ = w.write_field(int.format(rows.first + i as u64));
            for j in 0..p {
                let _ = w.write_field(num.format(rows.values[i * p + j]));
            }
            let _ = w.write_field(r.status.as_str());
            let _ = w.write_field(r.reason.as_deref().unwrap_or(""));
            for &c in &self.results {
                let field = match c.get(r) {
                    None => "",
                    Some(x) if c == ResultColumn::StableIntervals => int.format(x as u64),
                    Some(x) => num.format(x),
                };
                let _ = w.write_field(field);
            }
            let _ = w.write_record(None::<&[u8]>);
        }
        *out = w.into_inner().unwrap_or_default();
    }

    /// The CSV header row.
    pub fn csv_header(&self) -> Vec<u8> {
        csv_header(&self.columns)
    }
}

/// The eigenvalue table: `design, speed, mode, re, im`.
#[derive(Debug, Clone)]
pub struct EigenTable {
    /// The columns, in order.
    pub columns: Vec<Column>,
    /// The Arrow schema (with the version and study text as metadata).
    pub schema: SchemaRef,
}

impl EigenTable {
    /// The eigenvalue table of a study with this text.
    pub fn new(study_text: &str) -> EigenTable {
        let columns = vec![
            Column::new("design", DataType::UInt64, false, "", "design index"),
            Column::new("speed", DataType::Float64, false, "m/s", "forward speed"),
            Column::new(
                "mode",
                DataType::Utf8,
                false,
                "",
                "weave, capsize or castor, followed continuously over speed",
            ),
            Column::new(
                "re",
                DataType::Float64,
                false,
                "1/s",
                "real part of the eigenvalue",
            ),
            Column::new(
                "im",
                DataType::Float64,
                false,
                "rad/s",
                "imaginary part of the eigenvalue",
            ),
        ];
        EigenTable {
            schema: schema(&columns, study_text),
            columns,
        }
    }

    /// The Arrow batch of the eigenvalue rows of `rows`.
    ///
    /// # Errors
    ///
    /// If the rows do not match the schema (a bug).
    pub fn batch(&self, rows: &Rows) -> Result<RecordBatch, ArrowError> {
        let n = rows.eigen.len();
        let mut design = UInt64Builder::with_capacity(n);
        let mut speed = Float64Builder::with_capacity(n);
        let mut mode = StringBuilder::with_capacity(n, 7 * n);
        let mut re = Float64Builder::with_capacity(n);
        let mut im = Float64Builder::with_capacity(n);
        for e in &rows.eigen {
            design.append_value(e.design);
            speed.append_value(e.speed);
            mode.append_value(e.mode.as_str());
            re.append_value(e.re);
            im.append_value(e.im);
        }
        RecordBatch::try_new(
            self.schema.clone(),
            vec![
                Arc::new(design.finish()),
                Arc::new(speed.finish()),
                Arc::new(mode.finish()),
                Arc::new(re.finish()),
                Arc::new(im.finish()),
            ],
        )
    }

    /// Appends the CSV rows (no header) of the eigenvalue rows of `rows` to `out`.
    pub fn csv(&self, rows: &Rows, out: &mut Vec<u8>) {
        let mut w = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(std::mem::take(out));
        let mut num = ryu::Buffer::new();
        let mut int = itoa_buf::Buffer::new();
        for e in &rows.eigen {
            let _ = w.write_field(int.format(e.design));
            let _ = w.write_field(num.format(e.speed));
            let _ = w.write_field(e.mode.as_str());
            let _ = w.write_field(num.format(e.re));
            let _ = w.write_field(num.format(e.im));
            let _ = w.write_record(None::<&[u8]>);
        }
        *out = w.into_inner().unwrap_or_default();
    }

    /// The CSV header row.
    pub fn csv_header(&self) -> Vec<u8> {
        csv_header(&self.columns)
    }
}

/// The schema metadata key holding the tool version.
pub const META_VERSION: &str = "whipple.version";
/// The schema metadata key holding the study file's text.
pub const META_STUDY: &str = "whipple.study";

/// The Arrow schema of `columns`, with the tool version and the study text as schema metadata.
pub fn schema(columns: &[Column], study_text: &str) -> SchemaRef {
    let md = Metadata::new()
        .with(META_VERSION, env!("CARGO_PKG_VERSION"))
        .with(META_STUDY, study_text);
    Arc::new(Schema::new_with_metadata(
        columns.iter().map(Column::field).collect::<Vec<_>>(),
        md,
    ))
}

/// The CSV header row of `columns`.
pub fn csv_header(columns: &[Column]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    // Writing to a Vec cannot fail.
    let _ = w.write_record(columns.iter().map(|c| c.name.as_str()));
    w.into_inner().unwrap_or_default()
}

/// Formatting of unsigned integers without allocation.
mod itoa_buf {
    /// A buffer for one formatted integer.
    pub struct Buffer([u8; 20]);

    impl Buffer {
        pub fn new() -> Self {
            Buffer([0; 20])
        }

        /// The decimal digits of `x`.
        pub fn format(&mut self, mut x: u64) -> &str {
            let mut i = self.0.len();
            loop {
                i -= 1;
                self.0[i] = b'0' + (x % 10) as u8;
                x /= 10;
                if x == 0 {
                    break;
                }
            }
            // Only ASCII digits were written.
            std::str::from_utf8(&self.0[i..]).unwrap_or("")
        }
    }
}

/// A Parquet writer over a buffered file.
pub type ParquetWriter = parquet::arrow::ArrowWriter<BufWriter<File>>;

/// The number of rows per Parquet row group: a function of the row sequence only, so the file does not
/// depend on how the rows were batched.
pub const PARQUET_ROW_GROUP: usize = 65_536;

/// A Parquet writer at `path` for `schema`: Snappy compression, row groups of [`PARQUET_ROW_GROUP`]
/// rows, the Arrow schema (with its metadata) embedded.
///
/// # Errors
///
/// I/O errors, with the path.
pub fn parquet_writer(path: &Path, schema: &SchemaRef) -> Result<ParquetWriter, String> {
    use parquet::basic::Compression;
    use parquet::file::properties::WriterProperties;
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let file = File::create(path).map_err(|e| err(&e))?;
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_max_row_group_row_count(Some(PARQUET_ROW_GROUP))
        .build();
    parquet::arrow::ArrowWriter::try_new(BufWriter::new(file), schema.clone(), Some(props))
        .map_err(|e| err(&e))
}

/// The expected size of the designs table in each format (bytes), for `check`: Arrow closely (up to
/// the reasons of invalid rows), CSV roughly, Parquet as an upper bound (the Arrow size; it depends on
/// how well the values compress).
pub fn expected_sizes(study: &Study) -> Vec<(Format, u64)> {
    let n = study.designs();
    let p = study.param_count() as u64;
    let r = ResultColumn::of(&study.analysis).len() as u64;
    // Arrow: u64 index, p floats, status (offset + 2 or 7 bytes), reason (offset), r - 1 floats and a
    // u32, the validity bitmaps of r + 1 nullable columns, per-batch padding.
    let arrow_row = 8 + 8 * p + 4 + 2 + 4 + (r - 1) * 8 + 4 + (r + 1).div_ceil(8);
    // CSV: the digits of the index, ~18 characters per float, the status, commas.
    let csv_row = n.max(1).ilog10() as u64 + 2 + 19 * p + 3 + 1 + r * 14 + 1;
    Format::ALL
        .into_iter()
        .map(|f| {
            (
                f,
                n * match f {
                    Format::Arrow | Format::Parquet => arrow_row,
                    Format::Csv => csv_row,
                },
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers_format_like_display() {
        let mut b = itoa_buf::Buffer::new();
        for x in [0u64, 7, 10, 12345, u64::MAX] {
            assert_eq!(b.format(x), x.to_string());
        }
    }

    #[test]
    fn formats_and_statuses_round_trip_their_names() {
        for f in Format::ALL {
            assert_eq!(Format::from_name(f.name()), Some(f));
        }
        for s in Status::ALL {
            assert_eq!(Status::from_name(s.as_str()), Some(s));
        }
    }
}
