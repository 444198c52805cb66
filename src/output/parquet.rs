//! The Parquet writer of the tables: Snappy, fixed row groups, the Arrow schema embedded.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use arrow_schema::SchemaRef;

use super::TableError;

/// A Parquet writer over a buffered file.
pub type ParquetWriter = ::parquet::arrow::ArrowWriter<BufWriter<File>>;

/// The number of rows per Parquet row group: a function of the row sequence only, so the file does not
/// depend on how the rows were batched.
pub const PARQUET_ROW_GROUP: usize = 65_536;

/// A Parquet writer at `path` for `schema`: Snappy compression, row groups of [`PARQUET_ROW_GROUP`]
/// rows, the Arrow schema (with its metadata) embedded.
///
/// # Errors
///
/// I/O errors, with the path.
pub fn parquet_writer(path: &Path, schema: &SchemaRef) -> Result<ParquetWriter, TableError> {
    use ::parquet::basic::Compression;
    use ::parquet::file::properties::WriterProperties;
    let file = File::create(path).map_err(|e| TableError::io(path, e))?;
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_max_row_group_row_count(Some(PARQUET_ROW_GROUP))
        .build();
    ::parquet::arrow::ArrowWriter::try_new(BufWriter::new(file), schema.clone(), Some(props))
        .map_err(|err| TableError::Parquet {
            path: path.to_path_buf(),
            err,
        })
}
