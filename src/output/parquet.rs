//! The Parquet tables: Snappy (or zstd: [`ParquetCompression`]), row groups of [`PARQUET_ROW_GROUP`]
//! rows, the Arrow schema embedded, no dictionary for the `Float64` and `UInt64` columns (their values
//! are all or nearly all distinct, and a dictionary that fills up and falls back to plain encoding
//! only costs time).
//!
//! Every file also carries, as its own key-value metadata (what readers that do not decode the
//! `ARROW:schema` blob see: DuckDB's `parquet_kv_metadata`), the schema's `whipple.version` and
//! `whipple.study`, then per column in schema order `whipple.unit.<column>` (columns with a unit) and
//! `whipple.description.<column>`, then `ARROW:schema`: a function of the schema alone.
//!
//! Writing is split in two so that the workers do the encoding: a [`ParquetEncoder`] turns record
//! batches into the column chunks of finished row groups (the columns encoded in parallel on the
//! current rayon pool), and the [`ParquetFile`] only appends those, in order. The row groups are a
//! function of the row sequence (every [`PARQUET_ROW_GROUP`] rows, whatever the batches), and each
//! column writer is given the same slices for the same batches, so the file does not depend on the
//! thread count, nor on whether its batches were encoded one by one (a resumed run rebuilding its
//! Parquet file from the Arrow file) or a chunk at a time.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use ::parquet::arrow::ArrowWriter;
use ::parquet::arrow::arrow_writer::{
    ArrowColumnChunk, ArrowColumnWriter, ArrowRowGroupWriterFactory, compute_leaves,
};
use ::parquet::basic::{Compression, ZstdLevel};
use ::parquet::errors::ParquetError;
use ::parquet::file::metadata::KeyValue;
use ::parquet::file::properties::WriterProperties;
use ::parquet::file::writer::SerializedFileWriter;
use ::parquet::schema::types::ColumnPath;
use arrow_array::RecordBatch;
use arrow_schema::{DataType, SchemaRef};
use rayon::prelude::*;

use super::TableError;

/// The number of rows per Parquet row group: a function of the row sequence only, so the file does not
/// depend on how the rows were batched.
pub const PARQUET_ROW_GROUP: usize = 65_536;

/// The prefix of the key-value metadata keys that hold a column's unit.
pub const META_UNIT_PREFIX: &str = "whipple.unit.";
/// The prefix of the key-value metadata keys that hold a column's meaning.
pub const META_DESCRIPTION_PREFIX: &str = "whipple.description.";

/// The compression of a Parquet file's pages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ParquetCompression {
    /// Snappy: the single-file tables (`designs.parquet`), as always.
    #[default]
    Snappy,
    /// zstd at its default level (3): smaller files, a little slower to write.
    Zstd,
}

impl ParquetCompression {
    fn codec(self) -> Compression {
        match self {
            ParquetCompression::Snappy => Compression::SNAPPY,
            ParquetCompression::Zstd => Compression::ZSTD(ZstdLevel::default()),
        }
    }
}

/// The file's own key-value metadata of a table of `schema` (before `ARROW:schema`, which the writer
/// appends): `whipple.version` and `whipple.study` from the schema's metadata, then per column, in
/// schema order, `whipple.unit.<column>` (when it has a unit) and `whipple.description.<column>`
/// (when it has one) from the fields' `unit` and `description` metadata.
pub fn parquet_key_values(schema: &SchemaRef) -> Vec<KeyValue> {
    let mut kv = Vec::new();
    for key in [super::META_VERSION, super::META_STUDY] {
        if let Some(v) = schema.metadata().get(key) {
            kv.push(KeyValue::new(key.to_string(), v.clone()));
        }
    }
    for f in schema.fields() {
        let md = f.metadata();
        for (prefix, key) in [
            (META_UNIT_PREFIX, "unit"),
            (META_DESCRIPTION_PREFIX, "description"),
        ] {
            if let Some(v) = md.get(key) {
                kv.push(KeyValue::new(format!("{prefix}{}", f.name()), v.clone()));
            }
        }
    }
    kv
}

/// The writer settings of a table of `schema`: Snappy, row groups of [`PARQUET_ROW_GROUP`] rows, no
/// dictionary for `Float64` and `UInt64` columns (the strings and counts keep theirs), the
/// key-value metadata of [`parquet_key_values`].
pub fn parquet_properties(schema: &SchemaRef) -> WriterProperties {
    parquet_properties_with(schema, ParquetCompression::Snappy)
}

/// [`parquet_properties`] with the given compression.
pub fn parquet_properties_with(
    schema: &SchemaRef,
    compression: ParquetCompression,
) -> WriterProperties {
    let mut b = WriterProperties::builder()
        .set_compression(compression.codec())
        .set_max_row_group_row_count(Some(PARQUET_ROW_GROUP))
        .set_key_value_metadata(Some(parquet_key_values(schema)));
    for f in schema.fields() {
        if matches!(f.data_type(), DataType::Float64 | DataType::UInt64) {
            b = b.set_column_dictionary_enabled(ColumnPath::from(f.name().as_str()), false);
        }
    }
    b.build()
}

/// The record batches of the Parquet file at `path`, in row order, a row group's worth at a time
/// (what `whipple merge` re-encodes into one file).
///
/// # Errors
///
/// An unreadable or damaged file, with the path.
pub fn read_parquet(
    path: &Path,
) -> Result<impl Iterator<Item = Result<RecordBatch, TableError>> + use<>, TableError> {
    let at = |err| TableError::Parquet {
        path: path.to_path_buf(),
        err,
    };
    let file = File::open(path).map_err(|e| TableError::io(path, e))?;
    let reader = ::parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)
        .and_then(|b| b.with_batch_size(PARQUET_ROW_GROUP).build())
        .map_err(at)?;
    let p = path.to_path_buf();
    Ok(reader.map(move |b| b.map_err(|e| TableError::arrow(&p, e))))
}

/// A finished row group: its column chunks, in column order.
#[derive(Debug)]
pub struct RowGroup(Vec<ArrowColumnChunk>);

/// A Parquet file being written: the row groups are appended as they come, already encoded.
pub struct ParquetFile {
    path: PathBuf,
    writer: SerializedFileWriter<BufWriter<File>>,
}

impl std::fmt::Debug for ParquetFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParquetFile")
            .field("path", &self.path)
            .finish_non_exhaustive()
    }
}

/// Creates (or truncates) the Parquet file at `path` for `schema`, Snappy-compressed, and the encoder
/// of its row groups.
///
/// # Errors
///
/// I/O errors, with the path.
pub fn parquet_file(
    path: &Path,
    schema: &SchemaRef,
) -> Result<(ParquetFile, ParquetEncoder), TableError> {
    parquet_file_with(path, schema, ParquetCompression::Snappy)
}

/// [`parquet_file`] with the given compression (zstd for the parts of a dataset-layout run).
///
/// # Errors
///
/// I/O errors, with the path.
pub fn parquet_file_with(
    path: &Path,
    schema: &SchemaRef,
    compression: ParquetCompression,
) -> Result<(ParquetFile, ParquetEncoder), TableError> {
    let at = |err| TableError::Parquet {
        path: path.to_path_buf(),
        err,
    };
    let file = File::create(path).map_err(|e| TableError::io(path, e))?;
    // The high-level writer sets up the Parquet schema and embeds the Arrow schema; its parts do the
    // rest.
    let props = parquet_properties_with(schema, compression);
    let (writer, factory) = ArrowWriter::try_new(BufWriter::new(file), schema.clone(), Some(props))
        .and_then(ArrowWriter::into_serialized_writer)
        .map_err(at)?;
    let file = ParquetFile {
        path: path.to_path_buf(),
        writer,
    };
    let encoder = ParquetEncoder {
        factory,
        schema: schema.clone(),
        open: None,
        rows: 0,
        groups: 0,
    };
    Ok((file, encoder))
}

/// An encoder of row groups for `schema` that belong to no file: what encoding them costs, without
/// writing (`whipple check`'s time estimate).
///
/// # Errors
///
/// Parquet's errors (a schema it cannot write: a bug).
pub fn parquet_encoder(
    schema: &SchemaRef,
    compression: ParquetCompression,
) -> Result<ParquetEncoder, ParquetError> {
    let props = parquet_properties_with(schema, compression);
    let (_, factory) = ArrowWriter::try_new(std::io::sink(), schema.clone(), Some(props))?
        .into_serialized_writer()?;
    Ok(ParquetEncoder {
        factory,
        schema: schema.clone(),
        open: None,
        rows: 0,
        groups: 0,
    })
}

impl ParquetFile {
    /// Appends finished row groups, in order.
    ///
    /// # Errors
    ///
    /// I/O errors, with the path.
    pub fn append(&mut self, groups: Vec<RowGroup>) -> Result<(), TableError> {
        let at = |err| TableError::Parquet {
            path: self.path.clone(),
            err,
        };
        for g in groups {
            let mut rg = self.writer.next_row_group().map_err(at)?;
            for c in g.0 {
                c.append_to_row_group(&mut rg).map_err(at)?;
            }
            rg.close().map_err(at)?;
        }
        Ok(())
    }

    /// Appends the last row group (the encoder's rest), writes the footer and closes the file.
    ///
    /// # Errors
    ///
    /// I/O errors, with the path.
    pub fn finish(mut self, encoder: ParquetEncoder) -> Result<(), TableError> {
        let path = self.path.clone();
        let at = |err| TableError::Parquet {
            path: path.clone(),
            err,
        };
        let rest = encoder.finish().map_err(at)?;
        self.append(rest.into_iter().collect())?;
        let mut inner = self.writer.into_inner().map_err(at)?;
        inner.flush().map_err(|e| TableError::io(&path, e))
    }
}

/// The encoder of a Parquet file's row groups: the column writers of the row group being filled.
pub struct ParquetEncoder {
    factory: ArrowRowGroupWriterFactory,
    schema: SchemaRef,
    /// The column writers of the open row group, if one is open.
    open: Option<Vec<ArrowColumnWriter>>,
    /// Rows in the open row group.
    rows: usize,
    /// Row groups begun so far.
    groups: usize,
}

impl std::fmt::Debug for ParquetEncoder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParquetEncoder")
            .field("rows", &self.rows)
            .field("groups", &self.groups)
            .finish_non_exhaustive()
    }
}

/// A run of rows of one batch that go to one row group.
#[derive(Debug, Clone, Copy)]
struct Segment {
    batch: usize,
    offset: usize,
    len: usize,
    /// Whether the row group is full after it.
    closes: bool,
}

impl ParquetEncoder {
    /// Encodes `batches` (of the file's schema, in row order), the columns in parallel; returns the
    /// row groups that they complete, in order. The rows after the last complete row group stay in
    /// the encoder.
    ///
    /// # Errors
    ///
    /// Parquet's encoding errors (batches that do not fit the schema: a bug).
    pub fn encode(&mut self, batches: &[&RecordBatch]) -> Result<Vec<RowGroup>, ParquetError> {
        let mut segments = Vec::new();
        let mut rows = self.rows;
        for (b, batch) in batches.iter().enumerate() {
            let n = batch.num_rows();
            let mut offset = 0;
            while offset < n {
                let len = (PARQUET_ROW_GROUP - rows).min(n - offset);
                rows = (rows + len) % PARQUET_ROW_GROUP;
                segments.push(Segment {
                    batch: b,
                    offset,
                    len,
                    closes: rows == 0,
                });
                offset += len;
            }
        }
        if segments.is_empty() {
            return Ok(Vec::new());
        }
        self.rows = rows;
        // The column writers of every row group these rows go to, by column.
        let sets = 1 + segments[..segments.len() - 1]
            .iter()
            .filter(|s| s.closes)
            .count();
        let mut columns: Vec<Vec<ArrowColumnWriter>> = Vec::new();
        for k in 0..sets {
            let set = match self.open.take() {
                Some(set) if k == 0 => set,
                _ => {
                    self.groups += 1;
                    self.factory.create_column_writers(self.groups - 1)?
                }
            };
            if columns.is_empty() {
                columns = set.into_iter().map(|w| vec![w]).collect();
            } else {
                for (c, w) in columns.iter_mut().zip(set) {
                    c.push(w);
                }
            }
        }
        let fields = self.schema.fields();
        if fields.len() != columns.len() {
            return Err(ParquetError::General(
                "nested columns are not supported".to_string(),
            ));
        }
        // Each column: its slices of the segments, a row group's writer closed when it is full.
        let encoded: Vec<(Vec<ArrowColumnChunk>, Option<ArrowColumnWriter>)> = columns
            .into_par_iter()
            .enumerate()
            .map(|(j, writers)| {
                let mut writers = writers.into_iter();
                let mut current = writers.next();
                let mut done = Vec::new();
                for s in &segments {
                    let Some(w) = current.as_mut() else {
                        return Err(ParquetError::General("no column writer".to_string()));
                    };
                    let array = batches[s.batch].column(j).slice(s.offset, s.len);
                    for leaf in compute_leaves(&fields[j], &array)? {
                        w.write(&leaf)?;
                    }
                    if s.closes
                        && let Some(w) = std::mem::replace(&mut current, writers.next())
                    {
                        done.push(w.close()?);
                    }
                }
                Ok((done, current))
            })
            .collect::<Result<_, ParquetError>>()?;
        // Back to row groups.
        let mut groups: Vec<Vec<ArrowColumnChunk>> = Vec::new();
        let mut open = Vec::new();
        for (done, current) in encoded {
            for (k, chunk) in done.into_iter().enumerate() {
                if groups.len() <= k {
                    groups.push(Vec::new());
                }
                groups[k].push(chunk);
            }
            open.extend(current);
        }
        self.open = (!open.is_empty()).then_some(open);
        Ok(groups.into_iter().map(RowGroup).collect())
    }

    /// Closes the open row group; returns it if it holds rows.
    ///
    /// # Errors
    ///
    /// Parquet's encoding errors.
    pub fn finish(self) -> Result<Option<RowGroup>, ParquetError> {
        match self.open {
            Some(set) if self.rows > 0 => Ok(Some(RowGroup(
                set.into_iter()
                    .map(ArrowColumnWriter::close)
                    .collect::<Result<_, _>>()?,
            ))),
            _ => Ok(None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ::parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    use ::parquet::basic::Encoding;
    use ::parquet::file::reader::{FileReader, SerializedFileReader};
    use arrow_array::{Float64Array, StringArray, UInt64Array};
    use arrow_schema::{Field, Schema};
    use std::sync::Arc;

    fn schema() -> SchemaRef {
        Arc::new(Schema::new(vec![
            Field::new("design", DataType::UInt64, false),
            Field::new("x", DataType::Float64, true),
            Field::new("status", DataType::Utf8, false),
        ]))
    }

    fn batch(start: u64, n: u64) -> RecordBatch {
        let r = start..start + n;
        RecordBatch::try_new(
            schema(),
            vec![
                Arc::new(UInt64Array::from_iter_values(r.clone())),
                Arc::new(Float64Array::from_iter(
                    r.clone().map(|i| (i % 7 != 0).then_some((i as f64).sqrt())),
                )),
                Arc::new(StringArray::from_iter_values(
                    r.map(|i| if i % 5 == 0 { "invalid" } else { "ok" }),
                )),
            ],
        )
        .unwrap()
    }

    /// Writes `batches` with `threads` threads, handing the encoder `per_call` batches at a time.
    fn write(path: &Path, batches: &[RecordBatch], threads: usize, per_call: usize) -> Vec<u8> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let (mut file, mut encoder) = parquet_file(path, &schema()).unwrap();
            for group in batches.chunks(per_call) {
                let refs: Vec<&RecordBatch> = group.iter().collect();
                file.append(encoder.encode(&refs).unwrap()).unwrap();
            }
            file.finish(encoder).unwrap();
        });
        std::fs::read(path).unwrap()
    }

    #[test]
    fn threads_and_calls_do_not_change_the_file_and_floats_have_no_dictionary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.parquet");
        // 230 000 rows in batches of uneven sizes: row groups end inside batches.
        let sizes = [30_000, 1, 65_535, 50_000, 64_464, 0, 20_000];
        let mut batches = Vec::new();
        let mut start = 0;
        for n in sizes {
            batches.push(batch(start, n));
            start += n;
        }
        let whole = write(&path, &batches, 1, batches.len());
        assert!(whole == write(&path, &batches, 3, batches.len()));
        assert!(whole == write(&path, &batches, 2, 1));
        assert!(whole == write(&path, &batches, 1, 3));

        let reader = SerializedFileReader::new(File::open(&path).unwrap()).unwrap();
        let meta = reader.metadata();
        let rows: Vec<i64> = meta.row_groups().iter().map(|g| g.num_rows()).collect();
        assert_eq!(rows, [65_536, 65_536, 65_536, 33_392]);
        for g in meta.row_groups() {
            for c in g.columns() {
                let dict = c.dictionary_page_offset().is_some()
                    || c.encodings().any(|e| {
                        matches!(e, Encoding::PLAIN_DICTIONARY | Encoding::RLE_DICTIONARY)
                    });
                let name = c.column_path().string();
                assert_eq!(dict, name == "status", "{name}");
            }
        }
        // The rows read back.
        let back: Vec<RecordBatch> =
            ParquetRecordBatchReaderBuilder::try_new(File::open(&path).unwrap())
                .unwrap()
                .build()
                .unwrap()
                .map(Result::unwrap)
                .collect();
        let back = columns_of(&back);
        assert_eq!(back, columns_of(&batches));
    }

    /// A table of `super::schema` (units, meanings, version, study text) in either compression.
    fn described(path: &Path, compression: ParquetCompression) {
        let columns = [
            super::super::Column::new("design", DataType::UInt64, false, "", "design index"),
            super::super::Column::new("weave_speed", DataType::Float64, true, "m/s", "weave speed"),
        ];
        let schema = super::super::schema(&columns, "name = \"t\"\n");
        let batch = RecordBatch::try_new(
            schema.clone(),
            vec![
                Arc::new(UInt64Array::from_iter_values(0..10)),
                Arc::new(Float64Array::from_iter_values((0..10).map(f64::from))),
            ],
        )
        .unwrap();
        let (mut file, mut encoder) = parquet_file_with(path, &schema, compression).unwrap();
        file.append(encoder.encode(&[&batch]).unwrap()).unwrap();
        file.finish(encoder).unwrap();
    }

    #[test]
    fn the_file_carries_units_meanings_version_and_study_as_key_values() {
        let dir = tempfile::tempdir().unwrap();
        for (compression, codec) in [
            (ParquetCompression::Snappy, Compression::SNAPPY),
            (
                ParquetCompression::Zstd,
                Compression::ZSTD(ZstdLevel::default()),
            ),
        ] {
            let path = dir.path().join("t.parquet");
            described(&path, compression);
            let bytes = std::fs::read(&path).unwrap();
            described(&path, compression);
            assert!(bytes == std::fs::read(&path).unwrap(), "deterministic");
            let reader = SerializedFileReader::new(File::open(&path).unwrap()).unwrap();
            let meta = reader.metadata();
            let kv = meta.file_metadata().key_value_metadata().unwrap();
            let pairs: Vec<(&str, &str)> = kv
                .iter()
                .map(|k| (k.key.as_str(), k.value.as_deref().unwrap()))
                .collect();
            let keys: Vec<&str> = pairs.iter().map(|p| p.0).collect();
            assert_eq!(
                keys,
                [
                    "whipple.version",
                    "whipple.study",
                    "whipple.description.design",
                    "whipple.unit.weave_speed",
                    "whipple.description.weave_speed",
                    "ARROW:schema",
                ]
            );
            assert_eq!(pairs[0].1, env!("CARGO_PKG_VERSION"));
            assert_eq!(pairs[1].1, "name = \"t\"\n");
            assert_eq!(pairs[2].1, "design index");
            assert_eq!(pairs[3].1, "m/s");
            assert_eq!(pairs[4].1, "weave speed");
            for c in meta.row_group(0).columns() {
                assert_eq!(c.compression(), codec);
            }
            // Arrow readers still get the schema with its metadata.
            let back = ParquetRecordBatchReaderBuilder::try_new(File::open(&path).unwrap())
                .unwrap()
                .schema()
                .clone();
            assert_eq!(back.field(1).metadata()["unit"], "m/s");
            assert_eq!(back.metadata()["whipple.study"], "name = \"t\"\n");
        }
    }

    /// The rows of `batches` as one list per column, to compare across batch boundaries.
    fn columns_of(batches: &[RecordBatch]) -> (Vec<u64>, Vec<Option<f64>>, Vec<String>) {
        let mut out = (Vec::new(), Vec::new(), Vec::new());
        for b in batches {
            let d = b.column(0).as_any().downcast_ref::<UInt64Array>().unwrap();
            let x = b.column(1).as_any().downcast_ref::<Float64Array>().unwrap();
            let s = b.column(2).as_any().downcast_ref::<StringArray>().unwrap();
            out.0.extend(d.iter().flatten());
            out.1.extend(x.iter());
            out.2.extend(s.iter().flatten().map(str::to_string));
        }
        out
    }
}
