//! The tables of a study run: their schema with units, the rows, and the Arrow IPC, CSV and Parquet
//! writers; the run's manifest ([`manifest`]). The writers are given their schema and rows: nothing
//! here knows a study file.
//!
//! Two tables (see the README's column reference):
//! - **designs**: one row per design, in index order: `design`, one column per varied parameter (its
//!   value in the study file's units), `status`, `reason`, then the results ([`RESULT_COLUMNS`]; the
//!   margin columns only with `margins = true`, `double_root_speed` only with `double_roots = true`);
//! - **eigenvalues** (when the study asks for it): `design, speed, mode, re, im`, four rows per design
//!   and speed.
//!
//! Arrow fields carry their unit (`unit`) and meaning (`description`) as field metadata; the schema
//! carries the tool version (`whipple.version`) and the study file's text (`whipple.study`) and
//! nothing else, so tables are byte-identical on any thread count and on a rerun. CSV has a header row
//! in the same column order; an absent value is an empty field (null in Arrow and Parquet); numbers are
//! written in their shortest round-trip form.

mod csv_file;
mod designs;
mod eigen;
mod error;
pub mod ipc;
pub mod manifest;
mod parquet;
pub mod staged;

pub use csv_file::{CsvFileWriter, CsvRows, Float, for_each_ok_value as for_each_ok_csv_value};
pub use designs::{DesignTable, FIRST_RESULT, ParamColumn, param_columns};
pub use eigen::EigenTable;
pub use error::TableError;
pub use parquet::{
    META_DESCRIPTION_PREFIX, META_UNIT_PREFIX, PARQUET_ROW_GROUP, ParquetCompression,
    ParquetEncoder, ParquetFile, RowGroup, parquet_encoder, parquet_file, parquet_file_with,
    parquet_key_values, parquet_properties, parquet_properties_with, read_parquet,
};

use std::sync::Arc;

use arrow_schema::{DataType, Field, Metadata, Schema, SchemaRef};

#[cfg(doc)]
use crate::analysis::RESULT_COLUMNS;
use crate::analysis::{EigenRow, Record};

/// A table format of the outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// Arrow IPC file (`.arrow`, "Feather v2"): pyarrow, polars, pandas, R arrow, MATLAB.
    Arrow,
    /// Comma-separated values with a header row (`.csv`).
    Csv,
    /// Apache Parquet, Snappy-compressed (`.parquet`; zstd for the parts of a dataset): DuckDB,
    /// Spark, pandas, polars. The units, meanings, version and study text are also the file's own
    /// key-value metadata.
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

/// How a run lays its tables out in the results folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Layout {
    /// One file per table and format: `designs.arrow`, `designs.csv`, `designs.parquet`.
    #[default]
    Files,
    /// A folder of parts per table, `designs/part-<first chunk>.parquet` (and `.arrow`, `.csv`),
    /// each a fixed run of chunks, written once and never touched again: what a dataset reader
    /// (`pyarrow.dataset`, `polars.scan_parquet`, DuckDB's `read_parquet`) reads as one table.
    Dataset,
}

impl Layout {
    /// The name used in study files and the manifest: `files`, `dataset`.
    pub fn name(self) -> &'static str {
        match self {
            Layout::Files => "files",
            Layout::Dataset => "dataset",
        }
    }

    /// The layout of a name.
    pub fn from_name(name: &str) -> Option<Layout> {
        [Layout::Files, Layout::Dataset]
            .into_iter()
            .find(|l| l.name() == name)
    }
}

/// The file of part `first` (its first chunk) of a dataset-layout table, relative to the results
/// folder: `designs/part-00000128.parquet`. The number has at least 8 digits, and as many as the
/// study's last chunk needs (`width`), so that the names sort in index order.
pub fn part_file(table: &str, first: u64, width: usize, format: Format) -> String {
    format!("{table}/part-{first:0width$}.{}", format.extension())
}

/// Creates (or truncates) the file at `path` for writing, failing on a symbolic link there instead of
/// writing through it (`O_NOFOLLOW`): for the files a run writes inside a results folder that others
/// may write to as well (a file a user names, such as `--out /dev/stdout`, is opened as named).
///
/// # Errors
///
/// The operating system's (`ELOOP` for a link).
pub fn create_nofollow(path: &std::path::Path) -> std::io::Result<std::fs::File> {
    use std::os::unix::fs::OpenOptionsExt;
    std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(true)
        .custom_flags(libc::O_NOFOLLOW)
        .open(path)
}

/// Opens `path` for reading if it is a plain file: never through a link, never waiting on a FIFO.
///
/// # Errors
///
/// The operating system's error; `InvalidInput` with what it is for a FIFO, device or socket (a link
/// fails to open, `O_NOFOLLOW`).
pub fn open_plain(path: &std::path::Path) -> std::io::Result<std::fs::File> {
    use std::fs::OpenOptions;
    use std::io;
    use std::os::unix::fs::OpenOptionsExt;
    let f = OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK)
        .open(path)
        .map_err(|e| {
            if e.raw_os_error() == Some(libc::ELOOP) {
                io::Error::new(
                    io::ErrorKind::InvalidInput,
                    "it is a symbolic link, which whipple does not follow in a results folder",
                )
            } else {
                e
            }
        })?;
    if !f.metadata()?.file_type().is_file() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "it is not a plain file (a FIFO, a device or a socket), which whipple does not read in a \
             results folder",
        ));
    }
    Ok(f)
}

/// The most bytes whipple reads of a file it wrote in a results folder (a manifest, `state.json`,
/// `progress.log`): 4 GiB, far above what a run writes (a line of the progress log per chunk), so
/// that a read is bounded without refusing any run's own files.
pub const MAX_RUN_FILE_BYTES: u64 = 4 << 30;

/// The digits of the part numbers of a study of `chunks` chunks: at least 8.
pub fn part_width(chunks: u64) -> usize {
    chunks.saturating_sub(1).to_string().len().max(8)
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
    /// The values of the extra columns (derived quantities, sensitivities), the table's count per
    /// row; NaN is written as null.
    pub extra: Vec<f64>,
    /// The eigenvalue rows of these designs, in design order.
    pub eigen: Vec<EigenRow>,
    /// The design indices of the rows when they are not `first, first + 1, …` (a pilot's spread
    /// designs); empty otherwise.
    pub indices: Vec<u64>,
}

impl Rows {
    /// Empty rows starting at design `first`, with room for `n` designs.
    pub fn with_capacity(first: u64, params: usize, n: usize) -> Rows {
        Rows {
            first,
            params,
            values: Vec::with_capacity(n * params),
            records: Vec::with_capacity(n),
            extra: Vec::new(),
            eigen: Vec::new(),
            indices: Vec::new(),
        }
    }

    /// The design index of row `i`.
    pub fn index(&self, i: usize) -> u64 {
        self.indices
            .get(i)
            .copied()
            .unwrap_or(self.first + i as u64)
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
    /// A column of this name, type, nullability, unit (empty for none) and meaning.
    pub fn new(
        name: &str,
        data_type: DataType,
        nullable: bool,
        unit: &str,
        description: &str,
    ) -> Self {
        Column {
            name: name.to_string(),
            data_type,
            nullable,
            unit: unit.to_string(),
            description: description.to_string(),
        }
    }

    /// The Arrow field: the name and type, the unit and meaning as field metadata.
    pub fn field(&self) -> Field {
        let mut md = Metadata::new();
        if !self.unit.is_empty() {
            md.insert("unit", self.unit.clone());
        }
        md.insert("description", self.description.clone());
        Field::new(&self.name, self.data_type.clone(), self.nullable).with_metadata(md)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_round_trip_their_names() {
        for f in Format::ALL {
            assert_eq!(Format::from_name(f.name()), Some(f));
        }
    }
}
