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
//!
//! A batch too large to hold can be *placed* instead ([`IpcFileWriter::placed_batch`]): its size is
//! given first, its message header written as `IpcDataGenerator` would write it for those sizes, and
//! then its rows arrive in pieces, in any order, each written straight to its place in every column
//! ([`PlacedRows`], encoded by the workers). The file is the same, byte for byte, as the one the
//! whole batch would have made.

use std::fs::{File, OpenOptions};
use std::io::{BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::ops::Range;
use std::os::unix::fs::OpenOptionsExt;
use std::path::{Path, PathBuf};

use arrow_array::RecordBatch;
use arrow_ipc::writer::{
    DictionaryTracker, EncodedData, FileWriter, IpcDataGenerator, IpcWriteContext, IpcWriteOptions,
    write_message,
};
use arrow_schema::{ArrowError, DataType, SchemaRef};

use super::TableError;
use crate::analysis::col;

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

/// The bytes an IPC file of `schema` takes besides its rows: the header and the footer, each with
/// the schema (its field metadata and the study text it carries) — for the size estimates: a part
/// of the dataset layout has these bytes too.
pub fn file_overhead(schema: &SchemaRef) -> u64 {
    let mut w = match FileWriter::try_new(Vec::new(), schema) {
        Ok(w) => w,
        Err(_) => return 0,
    };
    if w.finish().is_err() {
        return 0;
    }
    w.get_ref().len() as u64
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
            let Some((meta_len, body)) = next_message(&mut r, path, offset, None)? else {
                return Err(err(path, format!("end of stream at byte {offset}")));
            };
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
            .custom_flags(libc::O_NOFOLLOW)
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

    /// Appends the record batches of the complete file at `from`, written by an [`IpcFileWriter`]
    /// for the same schema, byte for byte (a part of a dataset into one file).
    ///
    /// # Errors
    ///
    /// I/O errors; a file of another schema, or damaged, with its path.
    pub fn append_file(&mut self, from: &Path) -> Result<(), TableError> {
        let head = header(&self.schema).map_err(|e| err(from, e))?;
        let f = File::open(from).map_err(|e| err(from, e))?;
        let mut r = BufReader::new(f);
        let mut start = vec![0u8; head.len()];
        r.read_exact(&mut start).map_err(|e| err(from, e))?;
        if start != head {
            return Err(err(from, "not the header of this table's schema"));
        }
        let mut offset = head.len() as u64;
        let mut meta = Vec::new();
        while let Some((meta_len, body)) = next_message(&mut r, from, offset, Some(&mut meta))? {
            self.file.write_all(&meta).map_err(|e| err(&self.path, e))?;
            let copied = std::io::copy(&mut (&mut r).take(body as u64), &mut self.file)
                .map_err(|e| err(from, e))?;
            if copied != body as u64 {
                return Err(err(
                    from,
                    format!("the message at byte {offset} is cut short"),
                ));
            }
            self.blocks
                .push(arrow_ipc::Block::new(self.len as i64, 8 + meta_len, body));
            let n = 8 + meta_len as u64 + body as u64;
            self.len += n;
            offset += n;
        }
        Ok(())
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

/// The body alignment of `IpcWriteOptions::default()`.
const ALIGN: u64 = 64;

fn padded(len: u64) -> u64 {
    len.div_ceil(ALIGN) * ALIGN
}

/// Where a placed column's buffers are in the body of its message: (offset, length).
#[derive(Debug, Clone)]
enum Place {
    F64 {
        values: (u64, u64),
    },
    Utf8 {
        offsets: (u64, u64),
        values: (u64, u64),
    },
}

/// A record batch being placed into an [`IpcFileWriter`]'s file (see the module documentation).
#[derive(Debug)]
pub struct PlacedBatch<'w> {
    w: &'w mut IpcFileWriter,
    rows: u64,
    places: Vec<Place>,
    /// Where the message starts, its padded header length and its body length.
    start: u64,
    header: u64,
    body: u64,
    /// Rows and string bytes written so far, to check that every row came.
    rows_written: u64,
    bytes_written: u64,
    bytes_expected: u64,
}

/// Rows `first..first + len` of a placed batch, each column encoded in its IPC layout.
#[derive(Debug, Clone, Default)]
pub struct PlacedRows {
    first: u64,
    len: u64,
    columns: Vec<Encoded>,
}

#[derive(Debug, Clone)]
enum Encoded {
    F64(Vec<u8>),
    Utf8 {
        /// The byte offset of the first string in the column's values.
        start: u64,
        /// The end offset of each string (the column's offsets after the first).
        ends: Vec<u8>,
        bytes: Vec<u8>,
    },
}

impl PlacedRows {
    /// Rows from `first` (the batch's row index), `len` of them; the columns follow, in order.
    pub fn new(first: u64, len: u64) -> PlacedRows {
        PlacedRows {
            first,
            len,
            columns: Vec::new(),
        }
    }

    /// The next column, `Float64`: its values for these rows.
    pub fn f64(mut self, values: impl IntoIterator<Item = f64>) -> PlacedRows {
        let mut out = Vec::with_capacity(8 * self.len as usize);
        for x in values {
            out.extend_from_slice(&x.to_le_bytes());
        }
        self.columns.push(Encoded::F64(out));
        self
    }

    /// The next column, `Float64`, already encoded: its values' little-endian bytes, 8 per row (what
    /// [`Self::f64`] makes), for a caller that builds them without an iterator of values.
    pub fn f64_encoded(mut self, bytes: Vec<u8>) -> PlacedRows {
        self.columns.push(Encoded::F64(bytes));
        self
    }

    /// The next column, `Utf8`: its strings for these rows, the first starting at byte `start` of
    /// the column's values (the total length of the strings of the rows before `first`).
    pub fn utf8<'a>(self, start: u64, values: impl IntoIterator<Item = &'a str>) -> PlacedRows {
        let len = self.len as usize;
        let (mut ends, mut bytes) = (Vec::with_capacity(4 * len), Vec::with_capacity(8 * len));
        for s in values {
            bytes.extend_from_slice(s.as_bytes());
            ends.extend_from_slice(&((start + bytes.len() as u64) as i32).to_le_bytes());
        }
        self.utf8_encoded(start, ends, bytes)
    }

    /// The next column, `Utf8`, already encoded (what [`Self::utf8`] makes): the first string's
    /// byte offset `start` in the column's values, the end offset of each string after it (`i32`,
    /// little-endian, 4 bytes per row) and the strings' bytes.
    pub fn utf8_encoded(mut self, start: u64, ends: Vec<u8>, bytes: Vec<u8>) -> PlacedRows {
        self.columns.push(Encoded::Utf8 { start, ends, bytes });
        self
    }
}

impl IpcFileWriter {
    /// Starts a record batch of `rows` rows to be written in place, one piece of rows at a time
    /// ([`PlacedBatch::write`]). The schema's columns must be `Float64` or `Utf8`, without nulls;
    /// `utf8_bytes` gives the total length of the strings of each `Utf8` column, in order.
    ///
    /// # Errors
    ///
    /// Another column type, a wrong count of string lengths, or a string column over 2 GiB; I/O
    /// errors, with the path.
    pub fn placed_batch(
        &mut self,
        rows: u64,
        utf8_bytes: &[u64],
    ) -> Result<PlacedBatch<'_>, TableError> {
        let path = self.path.clone();
        let bad = |what: String| err(&path, ArrowError::InvalidArgumentError(what));
        let mut places = Vec::new();
        let (mut buffers, mut nodes) = (Vec::new(), Vec::new());
        let mut offset = 0u64;
        let mut put = |len: u64, buffers: &mut Vec<arrow_ipc::Buffer>| {
            buffers.push(arrow_ipc::Buffer::new(offset as i64, len as i64));
            let at = (offset, len);
            offset += padded(len);
            at
        };
        let mut strings = utf8_bytes.iter();
        for field in self.schema.fields() {
            nodes.push(arrow_ipc::FieldNode::new(rows as i64, 0));
            // The validity buffer: empty, as there are no nulls.
            put(0, &mut buffers);
            match field.data_type() {
                DataType::Float64 => places.push(Place::F64 {
                    values: put(8 * rows, &mut buffers),
                }),
                DataType::Utf8 => {
                    let total = *strings
                        .next()
                        .ok_or_else(|| bad("a string length for each Utf8 column".into()))?;
                    if total > i32::MAX as u64 {
                        return Err(bad(format!("{total} bytes of strings in one column")));
                    }
                    let offsets = put(4 * (rows + 1), &mut buffers);
                    places.push(Place::Utf8 {
                        offsets,
                        values: put(total, &mut buffers),
                    });
                }
                t => return Err(bad(format!("a placed column of type {t}"))),
            }
        }
        if strings.next().is_some() {
            return Err(bad("more string lengths than Utf8 columns".into()));
        }
        let body = offset;
        // The message, built as `IpcDataGenerator::record_batch_to_bytes` builds it.
        let mut fbb = flatbuffers::FlatBufferBuilder::new();
        let buffers = fbb.create_vector(&buffers);
        let nodes = fbb.create_vector(&nodes);
        let batch = {
            let mut b = arrow_ipc::RecordBatchBuilder::new(&mut fbb);
            b.add_length(rows as i64);
            b.add_nodes(nodes);
            b.add_buffers(buffers);
            b.finish()
        };
        let root = {
            let mut m = arrow_ipc::MessageBuilder::new(&mut fbb);
            m.add_version(arrow_ipc::MetadataVersion::V5);
            m.add_header_type(arrow_ipc::MessageHeader::RecordBatch);
            m.add_bodyLength(body as i64);
            m.add_header(batch.as_union_value());
            m.finish()
        };
        fbb.finish(root, None);
        let meta = fbb.finished_data();
        let header = padded(meta.len() as u64 + 8);
        let mut head = Vec::with_capacity(header as usize);
        head.extend_from_slice(&[0xff; 4]);
        head.extend_from_slice(&((header - 8) as i32).to_le_bytes());
        head.extend_from_slice(meta);
        head.resize(header as usize, 0);
        self.file.write_all(&head).map_err(|e| err(&path, e))?;
        Ok(PlacedBatch {
            start: self.len,
            w: self,
            rows,
            places,
            header,
            body,
            rows_written: 0,
            bytes_written: 0,
            bytes_expected: utf8_bytes.iter().sum(),
        })
    }
}

impl PlacedBatch<'_> {
    fn put(&mut self, at: u64, bytes: &[u8]) -> Result<(), TableError> {
        let w = &mut *self.w;
        let at = self.start + self.header + at;
        w.file
            .seek(SeekFrom::Start(at))
            .and_then(|_| w.file.write_all(bytes))
            .map_err(|e| err(&w.path, e))
    }

    /// Writes rows in their places.
    ///
    /// # Errors
    ///
    /// Rows past the end or columns that do not match the schema; I/O errors, with the path.
    pub fn write(&mut self, rows: &PlacedRows) -> Result<(), TableError> {
        let path = self.w.path.clone();
        let bad = |what: &str| err(&path, ArrowError::InvalidArgumentError(what.into()));
        let Range { start: r0, end: r1 } = rows.first..rows.first + rows.len;
        if r1 > self.rows || rows.columns.len() != self.places.len() {
            return Err(bad("placed rows that do not fit the batch"));
        }
        for (place, col) in self.places.clone().iter().zip(&rows.columns) {
            match (place, col) {
                (Place::F64 { values }, Encoded::F64(v)) if v.len() as u64 == 8 * rows.len => {
                    self.put(values.0 + 8 * r0, v)?;
                }
                (Place::Utf8 { offsets, values }, Encoded::Utf8 { start, ends, bytes })
                    if ends.len() as u64 == 4 * rows.len
                        && start + bytes.len() as u64 <= values.1 =>
                {
                    self.put(offsets.0 + 4 * (r0 + 1), ends)?;
                    self.put(values.0 + start, bytes)?;
                    self.bytes_written += bytes.len() as u64;
                }
                _ => return Err(bad("placed rows that do not match the columns")),
            }
        }
        self.rows_written += r1 - r0;
        Ok(())
    }

    /// Writes the padding and the first offset of each string column, checks that every row was
    /// written, and lists the batch in the footer.
    ///
    /// # Errors
    ///
    /// Rows missing (or written twice); I/O errors, with the path.
    pub fn finish(mut self) -> Result<(), TableError> {
        if self.rows_written != self.rows || self.bytes_written != self.bytes_expected {
            let what = format!(
                "{} of {} rows and {} of {} string bytes placed",
                self.rows_written, self.rows, self.bytes_written, self.bytes_expected
            );
            return Err(err(&self.w.path, ArrowError::InvalidArgumentError(what)));
        }
        // Zeros: the padding after each buffer, and the first offset of each string column.
        let pad = |(at, len): (u64, u64)| (at + len, padded(len) - len);
        let mut zeros = Vec::new();
        for place in &self.places {
            match place {
                Place::F64 { values } => zeros.push(pad(*values)),
                Place::Utf8 { offsets, values } => {
                    zeros.extend([(offsets.0, 4), pad(*offsets), pad(*values)]);
                }
            }
        }
        for (at, len) in zeros {
            if len > 0 {
                self.put(at, &[0u8; ALIGN as usize][..len as usize])?;
            }
        }
        let end = self.start + self.header + self.body;
        let w = &mut *self.w;
        w.file
            .seek(SeekFrom::Start(end))
            .map_err(|e| err(&w.path, e))?;
        w.blocks.push(arrow_ipc::Block::new(
            self.start as i64,
            self.header as i32,
            self.body as i64,
        ));
        w.len = end;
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

/// Reads the prefix and metadata of the message at `offset` (a record batch) from `r`, leaving `r` at
/// its body: its metadata length (with padding) and body length, or `None` at the end-of-stream
/// marker. With `keep`, the prefix and metadata bytes are put there.
fn next_message(
    r: &mut impl Read,
    path: &Path,
    offset: u64,
    keep: Option<&mut Vec<u8>>,
) -> Result<Option<(i32, i64)>, TableError> {
    let mut prefix = [0u8; 8];
    r.read_exact(&mut prefix).map_err(|e| err(path, e))?;
    if prefix[..4] != [0xff; 4] {
        return Err(err(path, format!("no message at byte {offset}")));
    }
    let meta_len = i32::from_le_bytes([prefix[4], prefix[5], prefix[6], prefix[7]]);
    if meta_len == 0 {
        return Ok(None);
    }
    if meta_len < 0 {
        return Err(err(path, format!("bad message length at byte {offset}")));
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
    if let Some(k) = keep {
        k.clear();
        k.extend_from_slice(&prefix);
        k.extend_from_slice(&meta);
    }
    Ok(Some((meta_len, body)))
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
) -> Result<impl Iterator<Item = Result<RecordBatch, TableError>> + use<>, TableError> {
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

/// The rows of a complete Arrow IPC designs table whose `status` is `ok` and whose numeric column
/// `name` (`Float64` or an unsigned integer type) has a value: `f(row, value)` for each, in row
/// order, read batch by batch with only those two columns decoded, so memory does not grow with the
/// table.
///
/// # Errors
///
/// An unreadable or damaged file, or no `status` or numeric column of that name, with the path.
pub fn for_each_ok_value(
    path: &Path,
    name: &str,
    mut f: impl FnMut(u64, f64),
) -> Result<(), TableError> {
    use arrow_array::cast::AsArray;
    use arrow_array::types::{Float64Type, UInt32Type, UInt64Type};
    use arrow_schema::DataType;
    let open = || File::open(path).map_err(|e| err(path, e));
    let r =
        arrow_ipc::reader::FileReader::try_new_buffered(open()?, None).map_err(|e| err(path, e))?;
    let missing = |what: &str| err(path, format!("no {what} column `{name}`"));
    let at = r.schema().index_of(name).map_err(|_| missing("numeric"))?;
    let status_at = r
        .schema()
        .index_of(col::status)
        .map_err(|_| err(path, "no `status` column: not a designs table"))?;
    let mut columns = vec![at, status_at];
    columns.sort_unstable();
    columns.dedup();
    let r = arrow_ipc::reader::FileReader::try_new_buffered(open()?, Some(columns.clone()))
        .map_err(|e| err(path, e))?;
    let (value_col, status_col) = if at < status_at { (0, 1) } else { (1, 0) };
    let mut row = 0u64;
    for batch in r {
        let batch = batch.map_err(|e| err(path, e))?;
        let status = batch
            .column(status_col)
            .as_string_opt::<i32>()
            .ok_or_else(|| err(path, "the `status` column is not text"))?;
        let col = batch.column(value_col);
        let value = |i: usize| -> Option<f64> {
            if col.is_null(i) {
                return None;
            }
            match col.data_type() {
                DataType::Float64 => Some(col.as_primitive::<Float64Type>().value(i)),
                DataType::UInt32 => Some(f64::from(col.as_primitive::<UInt32Type>().value(i))),
                DataType::UInt64 => Some(col.as_primitive::<UInt64Type>().value(i) as f64),
                _ => None,
            }
        };
        if !matches!(
            col.data_type(),
            DataType::Float64 | DataType::UInt32 | DataType::UInt64
        ) {
            return Err(missing("numeric"));
        }
        for i in 0..batch.num_rows() {
            if status.value(i) == "ok"
                && let Some(v) = value(i)
            {
                f(row + i as u64, v);
            }
        }
        row += batch.num_rows() as u64;
    }
    Ok(())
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
    fn a_placed_batch_is_the_whole_batch() {
        use arrow_array::StringArray;
        let dir = tempfile::tempdir().unwrap();
        let schema: SchemaRef = Arc::new(Schema::new_with_metadata(
            vec![
                Field::new("x", DataType::Float64, false),
                Field::new("name", DataType::Utf8, false),
                Field::new("y", DataType::Float64, false),
            ],
            std::collections::HashMap::from([("k".to_string(), "v".to_string())]),
        ));
        let name = |i: u64| ["a", "bcd", "", "efghij"][(i % 4) as usize];
        let x = |i: u64| i as f64 * 0.25 - 3.0;
        for n in [1u64, 3, 4, 7, 8, 16, 17, 100, 1001] {
            let whole = dir.path().join(format!("whole-{n}.arrow"));
            let batch = RecordBatch::try_new(
                schema.clone(),
                vec![
                    Arc::new(Float64Array::from_iter_values((0..n).map(x))),
                    Arc::new(StringArray::from_iter_values((0..n).map(name))),
                    Arc::new(Float64Array::from_iter_values((0..n).map(|i| -x(i)))),
                ],
            )
            .unwrap();
            write_file(&whole, &schema, &[batch]).unwrap();

            let placed = dir.path().join(format!("placed-{n}.arrow"));
            let bytes_before = |i: u64| (0..i).map(|k| name(k).len() as u64).sum::<u64>();
            let mut w = IpcFileWriter::create(&placed, &schema).unwrap();
            let mut b = w.placed_batch(n, &[bytes_before(n)]).unwrap();
            // Pieces of 3 rows, the last first, then the others from the start.
            let mut pieces: Vec<u64> = (0..n).step_by(3).collect();
            pieces.rotate_right(1);
            for first in pieces {
                let len = 3.min(n - first);
                let rows = PlacedRows::new(first, len)
                    .f64((first..first + len).map(x))
                    .utf8(bytes_before(first), (first..first + len).map(name))
                    .f64((first..first + len).map(|i| -x(i)));
                b.write(&rows).unwrap();
            }
            b.finish().unwrap();
            w.finish().unwrap();
            assert_eq!(
                std::fs::read(&whole).unwrap(),
                std::fs::read(&placed).unwrap(),
                "{n} rows"
            );
        }

        // A row left out is an error, not a file with zeros in it.
        let mut w = IpcFileWriter::create(&dir.path().join("short.arrow"), &schema).unwrap();
        let mut b = w.placed_batch(4, &[4]).unwrap();
        let rows = PlacedRows::new(0, 3)
            .f64([1.0; 3])
            .utf8(0, ["a"; 3])
            .f64([2.0; 3]);
        b.write(&rows).unwrap();
        assert!(b.finish().is_err());
        let mut b = w.placed_batch(4, &[4]).unwrap();
        assert!(b.write(&PlacedRows::new(2, 3).f64([1.0; 3])).is_err());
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
