//! The tables of complete results against their manifest: each table's length (every rerun, cheap)
//! and SHA-256 (`whipple run --verify`, which reads them all). Nothing here removes a file.

use std::fs::{self, File};
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use sha2::{Digest, Sha256};

use super::{RunError, io_err, prepare};
use crate::output::manifest::{Manifest, TableFile, hex, sha256_reader};
use crate::study::Study;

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

/// [`RunError::Damaged`] for the first table of `m` in `out` whose length is not the recorded one.
pub(super) fn check_lengths(out: &Path, m: &Manifest) -> Result<(), RunError> {
    for t in &m.table_files {
        let path = out.join(&t.path);
        let len = match fs::metadata(&path) {
            Ok(m) => m.len(),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(damaged(
                    out,
                    t,
                    format!("missing, not the file of {} bytes", t.bytes),
                ));
            }
            Err(e) => return Err(io_err(&path, e)),
        };
        if len != t.bytes {
            return Err(damaged(
                out,
                t,
                format!("{len} bytes, not the {} bytes", t.bytes),
            ));
        }
    }
    Ok(())
}

fn damaged(out: &Path, t: &TableFile, what: String) -> RunError {
    RunError::Damaged {
        dir: out.display().to_string(),
        table: t.path.clone(),
        what,
    }
}

/// What [`verify`] found of one table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TableCheck {
    /// The table file, relative to the results folder.
    pub path: String,
    /// Its length in bytes.
    pub bytes: u64,
    /// `None` when its length and SHA-256 are those of the manifest; else what differs.
    pub damage: Option<String>,
}

/// Reads every table of the complete results of `study` in `out` and compares its length and
/// SHA-256 with the manifest's. Reads only.
///
/// # Errors
///
/// [`RunError::NothingToVerify`] when `out` holds no complete results or a manifest without
/// checksums; [`RunError::Conflict`] when they are another study's; I/O errors (a missing table is
/// a damaged one, not an error).
pub fn verify(study: &Study, out: &Path) -> Result<Vec<TableCheck>, RunError> {
    let dir = out.display().to_string();
    super::folder::check(out, false)?;
    let state = prepare::state_of(study);
    let Some(m) = prepare::complete_results(out, &state)? else {
        return Err(RunError::NothingToVerify {
            dir,
            why: "it holds no complete results (no manifest.json)".to_string(),
        });
    };
    if m.table_files.is_empty() && !m.tables.is_empty() {
        return Err(RunError::NothingToVerify {
            dir,
            why: "its manifest.json records no checksums (written by an earlier whipple)"
                .to_string(),
        });
    }
    m.table_files
        .par_iter()
        .map(|t| {
            if !super::folder::inside(&t.path) {
                return Ok(TableCheck {
                    path: t.path.clone(),
                    bytes: 0,
                    damage: Some("the manifest names it outside the results folder".to_string()),
                });
            }
            let path = out.join(&t.path);
            let f = match super::folder::open_plain(&path) {
                Ok(f) => f,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                    return Ok(TableCheck {
                        path: t.path.clone(),
                        bytes: 0,
                        damage: Some("the file is missing".to_string()),
                    });
                }
                Err(e) => return Err(io_err(&path, e)),
            };
            let (sha256, bytes) = sha256_reader(f).map_err(|e| io_err(&path, e))?;
            let damage = if bytes != t.bytes {
                Some(format!("{bytes} bytes, not the {} bytes", t.bytes))
            } else if sha256 != t.sha256 {
                Some(format!(
                    "its SHA-256 is {}, not {}",
                    super::short(&sha256),
                    super::short(&t.sha256)
                ))
            } else {
                None
            };
            Ok(TableCheck {
                path: t.path.clone(),
                bytes,
                damage,
            })
        })
        .collect()
}
