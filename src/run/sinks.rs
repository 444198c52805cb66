//! The files of one table while a run writes it ([`Sinks`]: its Arrow, CSV and Parquet writers and
//! each file's running SHA-256) and the computed blocks and chunks appended to them.

use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::PathBuf;

use arrow_array::RecordBatch;
use arrow_ipc::writer::EncodedData;
use sha2::{Digest, Sha256};

use super::{RunError, io_err};
use crate::output::ipc::IpcFileWriter;
use crate::output::manifest::{StatusCounts, TableFile, hex};
use crate::output::{CsvFileWriter, ParquetEncoder, ParquetFile, RowGroup};

/// The files of one table being written.
#[derive(Debug, Default)]
pub(super) struct Sinks {
    pub(super) arrow: Option<IpcFileWriter>,
    pub(super) csv: Option<CsvFileWriter>,
    pub(super) parquet: Option<ParquetFile>,
    /// The encoder of the Parquet file's row groups, taken by the workers while the run goes on.
    pub(super) encoder: Option<ParquetEncoder>,
    /// The SHA-256 of each file (its name, `designs.arrow`, …), kept up after each chunk.
    pub(super) digests: Vec<(String, Running)>,
}

impl Sinks {
    /// Appends a block's Arrow batch and CSV rows.
    pub(super) fn write(&mut self, out: &mut BlockTable) -> Result<(), RunError> {
        if let (Some(w), Some(e)) = (self.arrow.as_mut(), out.encoded.take()) {
            w.write_encoded(e)?;
        }
        if let Some(w) = self.csv.as_mut() {
            w.write(&out.csv)?;
        }
        Ok(())
    }

    /// Appends the Parquet row groups a chunk completed.
    pub(super) fn write_parquet(&mut self, groups: Vec<RowGroup>) -> Result<(), RunError> {
        if let Some(w) = self.parquet.as_mut() {
            w.append(groups)?;
        }
        Ok(())
    }

    /// The SHA-256 so far of the file of this table with extension `ext` (after [`Sinks::flush`]:
    /// of its bytes up to the lengths it returned).
    pub(super) fn digest_of(&self, ext: &str) -> Option<super::log::Sha> {
        self.digests
            .iter()
            .find(|(name, _)| name.ends_with(&format!(".{ext}")))
            .map(|(_, d)| super::log::Sha(d.digest_so_far()))
    }

    /// Flushes the resumable files; returns the Arrow and CSV lengths.
    pub(super) fn flush(&mut self) -> Result<(u64, u64), RunError> {
        let a = match self.arrow.as_mut() {
            Some(w) => w.flush()?,
            None => 0,
        };
        let c = match self.csv.as_mut() {
            Some(w) => w.flush()?,
            None => 0,
        };
        // The bytes flushed are final: every file is only appended to.
        for (_, d) in &mut self.digests {
            d.catch_up(None)?;
        }
        Ok((a, c))
    }
}

/// One table's part of a computed block: its Arrow batch encoded, the batch itself (for Parquet),
/// its CSV rows.
#[derive(Default)]
pub(super) struct BlockTable {
    pub(super) encoded: Option<EncodedData>,
    pub(super) batch: Option<RecordBatch>,
    pub(super) csv: Vec<u8>,
}

/// A computed block, ready to be appended.
#[derive(Default)]
pub(super) struct BlockOut {
    pub(super) designs: BlockTable,
    pub(super) eigen: BlockTable,
    pub(super) counts: StatusCounts,
    pub(super) eigen_rows: u64,
}

/// A computed chunk, ready to be appended: its blocks and the Parquet row groups it completed.
#[derive(Default)]
pub(super) struct ChunkOut {
    pub(super) blocks: Vec<BlockOut>,
    pub(super) design_groups: Vec<RowGroup>,
    pub(super) eigen_groups: Vec<RowGroup>,
}

/// The SHA-256 of a table file that a run appends to, kept up with its bytes as each chunk is
/// flushed (read back from the page cache by the writer thread, while the workers compute the next
/// chunk), so that finishing reads only the footer. On resume the kept prefix is read once.
#[derive(Debug)]
pub(super) struct Running {
    path: PathBuf,
    file: File,
    hasher: Sha256,
    len: u64,
    buf: Vec<u8>,
}

impl Running {
    /// Starts on the file at `path`, hashing its first `prefix` bytes (those a resumed run keeps).
    pub(super) fn open(path: PathBuf, prefix: u64) -> Result<Self, RunError> {
        let file = super::folder::open_plain(&path).map_err(|e| io_err(&path, e))?;
        let mut r = Running {
            path,
            file,
            hasher: Sha256::new(),
            len: 0,
            buf: vec![0; 1 << 20],
        };
        r.catch_up(Some(prefix))?;
        Ok(r)
    }

    /// Hashes the file's bytes from where it stopped up to `to` (or its end).
    pub(super) fn catch_up(&mut self, to: Option<u64>) -> Result<(), RunError> {
        let path = &self.path;
        self.file
            .seek(SeekFrom::Start(self.len))
            .map_err(|e| io_err(path, e))?;
        loop {
            let want = match to {
                Some(t) if t <= self.len => return Ok(()),
                Some(t) => (t - self.len).min(self.buf.len() as u64) as usize,
                None => self.buf.len(),
            };
            let n = match self.file.read(&mut self.buf[..want]) {
                Ok(0) if to.is_none() => return Ok(()),
                Ok(0) => {
                    let e = std::io::Error::new(
                        std::io::ErrorKind::UnexpectedEof,
                        "the file is shorter than what was written",
                    );
                    return Err(io_err(path, e));
                }
                Ok(n) => n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(io_err(path, e)),
            };
            self.hasher.update(&self.buf[..n]);
            self.len += n as u64;
        }
    }

    /// The SHA-256 of the bytes hashed so far (the hash goes on).
    pub(super) fn digest_so_far(&self) -> [u8; 32] {
        self.hasher.clone().finalize().into()
    }

    /// The finished file's length and SHA-256, named `name`.
    pub(super) fn finish(mut self, name: String) -> Result<TableFile, RunError> {
        self.catch_up(None)?;
        Ok(TableFile {
            path: name,
            bytes: self.len,
            sha256: hex(&self.hasher.finalize()),
        })
    }
}
