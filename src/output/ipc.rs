//! A resumable Arrow IPC file writer.
//!
//! An IPC file is the magic `ARROW1`, the schema message, the record-batch messages, an end-of-stream
//! marker and a footer that lists where each batch is. A killed writer leaves no footer, so the file is
//! unreadable; but its messages are intact up to the last one flushed. [`IpcFileWriter::resume`] walks
//! the messages of such a file up to a known length (the end of the last complete chunk), rebuilds the
//! list of batches, truncates the rest and goes on appending, so a resumed run writes each batch once
//! and produces the same bytes as an uninterrupted one. The footer is built as
//! `arrow_ipc::writer::FileWriter::finish` builds it (format version V5, the schema with its metadata,
//! no dictionaries).
//!
//! Batches are encoded ([`encode`]) by the workers, in parallel; the writer only appends bytes.

use std::fs::{File, OpenOptions};
use std::io::{BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use arrow_array::RecordBatch;
use arrow_ipc::writer::{
    DictionaryTracker, EncodedData, FileWriter, IpcDataGenerator, IpcWriteContext, IpcWriteOptions,
    write_message,
};
use arrow_schema::{ArrowError, SchemaRef};

use super::TableError;

/// The magic at both ends of an IPC file.
const MAGIC: &[u8; 6] = b"ARROW1";

/// Encodes `batch` as an IPC record-batch message (no dictionaries: the tables have none).
///
/// # Errors
///
/// Arrow's encoding errors (a bug).
pub fn encode(batch: &RecordBatch) -> Result<EncodedData, ArrowError> {
    let (dicts, data) = IpcDataGenerator::default().encode(
        batch,
        &mut DictionaryTracker::new(true),
        &IpcWriteOptions::default(),
        &mut IpcWriteContext::default(),
    )?;
    if !dicts.is_empty() {
        return Err(ArrowError::IpcError(
            "dictionary columns are not supported".to_string(),
        ));
    }
    Ok(data)
}

/// The bytes an IPC file of `schema` starts with: magic, padding, the schema message.
fn header(schema: &SchemaRef) -> Result<Vec<u8>, ArrowError> {
    let w = FileWriter::try_new(Vec::new(), schema)?;
    Ok(w.get_ref().clone())
}

/// An Arrow IPC file being written, that can be resumed after an interruption.
#[derive(Debug)]
pub struct IpcFileWriter {
    path: PathBuf,
    file: BufWriter<File>,
    schema: SchemaRef,
    /// Bytes written so far.
    len: u64,
    /// The record batches: (offset, metadata length with prefix and padding, body length).
    blocks: Vec<arrow_ipc::Block>,
}

/// What went wrong, as the [`TableError`] of a file.
trait At {
    fn at(self, path: &Path) -> TableError;
}

impl At for std::io::Error {
    fn at(self, path: &Path) -> TableError {
        TableError::io(path, self)
    }
}

impl At for ArrowError {
    fn at(self, path: &Path) -> TableError {
        TableError::arrow(path, self)
    }
}

impl At for String {
    fn at(self, path: &Path) -> TableError {
        TableError::damaged(path, self)
    }
}

impl At for &str {
    fn at(self, path: &Path) -> TableError {
        TableError::damaged(path, self)
    }
}

fn err(path: &Path, e: impl At) -> TableError {
    e.at(path)
}

impl IpcFileWriter {
    /// Creates (or truncates) the file at `path` and writes its header.
    ///
    /// # Errors
    ///
    /// I/O errors, with the path.
    pub fn create(path: &Path, schema: &SchemaRef) -> Result<Self, TableError> {
        let head = header(schema).map_err(|e| err(path, e))?;
        let mut file = BufWriter::new(File::create(path).map_err(|e| err(path, e))?);
        file.write_all(&head).map_err(|e| err(path, e))?;
        Ok(IpcFileWriter {
            path: path.to_path_buf(),
            file,
            schema: schema.clone(),
            len: head.len() as u64,
            blocks: Vec::new(),
        })
    }

    /// Reopens a file written by [`IpcFileWriter`] for `schema`, keeping its first `len` bytes (which
    /// must end after a record batch) and dropping the rest.
    ///
    /// # Errors
    ///
    /// I/O errors; a file that does not start with the header of `schema`, or whose messages do not
    /// end exactly at `len`.
    pub fn resume(path: &Path, schema: &SchemaRef, len: u64) -> Result<Self, TableError> {
        let head = header(schema).map_err(|e| err(path, e))?;
        let f = File::open(path).map_err(|e| err(path, e))?;
        let size = f.metadata().map_err(|e| err(path, e))?.len();
        if size < len || len < head.len() as u64 {
            return Err(err(path, format!("{size} bytes, expected at least {len}")));
        }
        let mut r = BufReader::new(f);
        let mut start = vec![0u8; head.len()];
        r.read_exact(&mut start).map_err(|e| err(path, e))?;
        if start != head {
            return Err(err(path, "not the header of this table's schema"));
        }
        let mut blocks = Vec::new();
        let mut offset = head.len() as u64;
        while offset < len {
            let mut prefix = [0u8; 8];
            r.read_exact(&mut prefix).map_err(|e| err(path, e))?;
            if prefix[..4] != [0xff; 4] {
                return Err(err(path, format!("no message at byte {offset}")));
            }
            let meta_len = i32::from_le_bytes([prefix[4], prefix[5], prefix[6], prefix[7]]);
            if meta_len <= 0 {
                return Err(err(path, format!("end of stream at byte {offset}")));
            }
            let mut meta = vec![0u8; meta_len as usize];
            r.read_exact(&mut meta).map_err(|e| err(path, e))?;
            let message = arrow_ipc::root_as_message(&meta)
                .map_err(|e| err(path, format!("bad message at byte {offset}: {e}")))?;
            if message.header_type() != arrow_ipc::MessageHeader::RecordBatch {
                return Err(err(path, format!("not a record batch at byte {offset}")));
            }
            let body = message.bodyLength();
            if body < 0 {
                return Err(err(path, format!("bad body length at byte {offset}")));
            }
            blocks.push(arrow_ipc::Block::new(offset as i64, 8 + meta_len, body));
            r.seek_relative(body).map_err(|e| err(path, e))?;
            offset += 8 + meta_len as u64 + body as u64;
        }
        if offset != len {
            return Err(err(
                path,
                format!("the messages end at byte {offset}, not at {len}"),
            ));
        }
        drop(r);
        let f = OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| err(path, e))?;
        f.set_len(len).map_err(|e| err(path, e))?;
        let mut file = BufWriter::new(f);
        file.seek(SeekFrom::Start(len)).map_err(|e| err(path, e))?;
        Ok(IpcFileWriter {
            path: path.to_path_buf(),
            file,
            schema: schema.clone(),
            len,
            blocks,
        })
    }

    /// Appends an encoded record batch (from [`encode`]).
    ///
    /// # Errors
    ///
    /// I/O errors, with the path.
    pub fn write_encoded(&mut self, data: EncodedData) -> Result<(), TableError> {
        let (meta, body) = write_message(&mut self.file, data, &IpcWriteOptions::default())
            .map_err(|e| err(&self.path, e))?;
        self.blocks.push(arrow_ipc::Block::new(
            self.len as i64,
            meta as i32,
            body as i64,
        ));
        self.len += (meta + body) as u64;
        Ok(())
    }

    /// Encodes and appends a record batch.
    ///
    /// # Errors
    ///
    /// Encoding and I/O errors, with the path.
    pub fn write(&mut self, batch: &RecordBatch) -> Result<(), TableError> {
        let data = encode(batch).map_err(|e| err(&self.path, e))?;
        self.write_encoded(data)
    }

    /// Writes out the buffered bytes; returns the file's length.
    ///
    /// # Errors
    ///
    /// I/O errors, with the path.
    pub fn flush(&mut self) -> Result<u64, TableError> {
        self.file.flush().map_err(|e| err(&self.path, e))?;
        Ok(self.len)
    }

    /// The number of bytes written.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Whether nothing but the header was written.
    pub fn is_empty(&self) -> bool {
        self.blocks.is_empty()
    }

    /// Writes the end-of-stream marker and the footer, and closes the file.
    ///
    /// # Errors
    ///
    /// I/O errors, with the path.
    pub fn finish(mut self) -> Result<(), TableError> {
        let path = self.path.clone();
        // End of stream: continuation marker and a zero length.
        self.file
            .write_all(&[0xff, 0xff, 0xff, 0xff, 0, 0, 0, 0])
            .map_err(|e| err(&path, e))?;
        let mut fbb = flatbuffers::FlatBufferBuilder::new();
        let dictionaries = fbb.create_vector::<arrow_ipc::Block>(&[]);
        let record_batches = fbb.create_vector(&self.blocks);
        let schema =
            arrow_ipc::convert::IpcSchemaEncoder::new().schema_to_fb_offset(&mut fbb, &self.schema);
        let root = {
            let mut fb = arrow_ipc::FooterBuilder::new(&mut fbb);
            fb.add_version(arrow_ipc::MetadataVersion::V5);
            fb.add_schema(schema);
            fb.add_dictionaries(dictionaries);
            fb.add_recordBatches(record_batches);
            fb.finish()
        };
        fbb.finish(root, None);
        let footer = fbb.finished_data();
        self.file.write_all(footer).map_err(|e| err(&path, e))?;
        self.file
            .write_all(&(footer.len() as i32).to_le_bytes())
            .map_err(|e| err(&path, e))?;
        self.file.write_all(MAGIC).map_err(|e| err(&path, e))?;
        self.file.flush().map_err(|e| err(&path, e))?;
        Ok(())
    }
}

/// Where the stream of messages starts in a file of `schema`: after the magic and its padding.
fn stream_start(schema: &SchemaRef) -> Result<u64, ArrowError> {
    let head = header(schema)?;
    Ok(head
        .windows(4)
        .position(|w| w == [0xff; 4])
        .unwrap_or(head.len()) as u64)
}

/// The record batches in the first `len` bytes of an IPC file of `schema` being written (no footer
/// needed), in order, as an iterator.
///
/// # Errors
///
/// I/O errors and undecodable messages, with the path.
pub fn read_prefix(
    path: &Path,
    schema: &SchemaRef,
    len: u64,
) -> Result<impl Iterator<Item = Result<RecordBatch, TableError>>, TableError> {
    let start = stream_start(schema).map_err(|e| err(path, e))?;
    let mut f = File::open(path).map_err(|e| err(path, e))?;
    f.seek(SeekFrom::Start(start)).map_err(|e| err(path, e))?;
    let r = BufReader::new(f).take(len.saturating_sub(start));
    let reader = arrow_ipc::reader::StreamReader::try_new(r, None).map_err(|e| err(path, e))?;
    let p = path.to_path_buf();
    Ok(reader.map(move |b| b.map_err(|e| err(&p, e))))
}

/// Writes `batches` as a complete Arrow IPC file of `schema` at `path` (what [`IpcFileWriter`] writes
/// without a resume).
///
/// # Errors
///
/// I/O and encoding errors, with the path.
pub fn write_file(
    path: &Path,
    schema: &SchemaRef,
    batches: &[RecordBatch],
) -> Result<(), TableError> {
    let mut w = IpcFileWriter::create(path, schema)?;
    for b in batches {
        w.write(b)?;
    }
    w.finish()
}

/// Reads every batch of a complete Arrow IPC file.
///
/// # Errors
///
/// An unreadable or damaged file, with the path.
pub fn read_file(path: &Path) -> Result<Vec<RecordBatch>, TableError> {
    let file = File::open(path).map_err(|e| err(path, e))?;
    let r =
        arrow_ipc::reader::FileReader::try_new_buffered(file, None).map_err(|e| err(path, e))?;
    r.collect::<Result<Vec<_>, _>>().map_err(|e| err(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow_array::{Float64Array, UInt64Array};
    use arrow_schema::{DataType, Field, Schema};
    use std::sync::Arc;

    fn batch(schema: &SchemaRef, start: u64, n: u64) -> RecordBatch {
        RecordBatch::try_new(
            schema.clone(),
            vec![
                Arc::new(UInt64Array::from_iter_values(start..start + n)),
                Arc::new(Float64Array::from_iter(
                    (start..start + n).map(|i| (i % 3 != 0).then_some(i as f64 * 0.5)),
                )),
            ],
        )
        .unwrap()
    }

    #[test]
    fn a_resumed_file_is_identical_and_readable() {
        let dir = std::env::temp_dir().join(format!("whipple-ipc-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let schema: SchemaRef = Arc::new(Schema::new(vec![
            Field::new("design", DataType::UInt64, false),
            Field::new("x", DataType::Float64, true),
        ]));
        let whole = dir.join("whole.arrow");
        let mut w = IpcFileWriter::create(&whole, &schema).unwrap();
        for k in 0..4 {
            w.write(&batch(&schema, 10 * k, 10)).unwrap();
        }
        w.finish().unwrap();

        // Interrupted after two batches, with half of a third one written.
        let cut = dir.join("cut.arrow");
        let mut w = IpcFileWriter::create(&cut, &schema).unwrap();
        w.write(&batch(&schema, 0, 10)).unwrap();
        w.write(&batch(&schema, 10, 10)).unwrap();
        let len = w.flush().unwrap();
        w.write(&batch(&schema, 20, 10)).unwrap();
        w.flush().unwrap();
        drop(w);
        let f = OpenOptions::new().write(true).open(&cut).unwrap();
        f.set_len(len + 20).unwrap();
        drop(f);
        let prefix: Vec<RecordBatch> = read_prefix(&cut, &schema, len)
            .unwrap()
            .collect::<Result<_, _>>()
            .unwrap();
        assert_eq!(prefix.len(), 2);
        assert_eq!(prefix[1], batch(&schema, 10, 10));
        let mut w = IpcFileWriter::resume(&cut, &schema, len).unwrap();
        w.write(&batch(&schema, 20, 10)).unwrap();
        w.write(&batch(&schema, 30, 10)).unwrap();
        w.finish().unwrap();

        let (a, b) = (std::fs::read(&whole).unwrap(), std::fs::read(&cut).unwrap());
        assert_eq!(a, b);
        let batches = read_file(&whole).unwrap();
        assert_eq!(batches.len(), 4);
        assert_eq!(batches[3], batch(&schema, 30, 10));
        assert!(IpcFileWriter::resume(&cut, &schema, len + 3).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
