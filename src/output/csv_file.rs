//! A CSV table file written in appended pieces, that can be cut back and resumed.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::PathBuf;

use super::TableError;

/// A CSV table file being written: the header, then rows appended as bytes.
#[derive(Debug)]
pub struct CsvFileWriter {
    path: PathBuf,
    file: BufWriter<File>,
    len: u64,
}

impl CsvFileWriter {
    /// Creates (or truncates) the file at `path` and writes `header`.
    ///
    /// # Errors
    ///
    /// I/O errors, with the path.
    pub fn create(path: PathBuf, header: &[u8]) -> Result<Self, TableError> {
        let mut file = BufWriter::new(File::create(&path).map_err(|e| TableError::io(&path, e))?);
        file.write_all(header)
            .map_err(|e| TableError::io(&path, e))?;
        Ok(CsvFileWriter {
            path,
            file,
            len: header.len() as u64,
        })
    }

    /// Reopens the file at `path`, keeping its first `len` bytes and appending after them.
    ///
    /// # Errors
    ///
    /// I/O errors, with the path.
    pub fn resume(path: PathBuf, len: u64) -> Result<Self, TableError> {
        let mut f = OpenOptions::new()
            .write(true)
            .open(&path)
            .map_err(|e| TableError::io(&path, e))?;
        f.set_len(len).map_err(|e| TableError::io(&path, e))?;
        f.seek(SeekFrom::Start(len))
            .map_err(|e| TableError::io(&path, e))?;
        Ok(CsvFileWriter {
            path,
            file: BufWriter::new(f),
            len,
        })
    }

    /// Appends `bytes` (whole rows).
    ///
    /// # Errors
    ///
    /// I/O errors, with the path.
    pub fn write(&mut self, bytes: &[u8]) -> Result<(), TableError> {
        self.file
            .write_all(bytes)
            .map_err(|e| TableError::io(&self.path, e))?;
        self.len += bytes.len() as u64;
        Ok(())
    }

    /// Flushes what was written; returns the file's length.
    ///
    /// # Errors
    ///
    /// I/O errors, with the path.
    pub fn flush(&mut self) -> Result<u64, TableError> {
        self.file
            .flush()
            .map_err(|e| TableError::io(&self.path, e))?;
        Ok(self.len)
    }
}
