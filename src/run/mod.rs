//! The parallel runner: a study's designs in chunks, across rayon workers, into the results folder,
//! resumable after an interruption.
//!
//! **Chunks.** Designs are split into chunks of [`Study::chunk`] consecutive indices, and each chunk
//! into 16 blocks (both fixed by the study, independent of the thread count). The rayon workers of the
//! current pool compute the blocks of a chunk (cloning the base bike once per block) and turn each into
//! an Arrow batch, already encoded, and CSV text, then encode the chunk's Parquet column chunks (the
//! columns in parallel); one thread only appends these bytes, in index order, to the tables in
//! `partial/` while the workers compute the next chunk. So at most two chunks are in memory (and one
//! open Parquet row group per table) whatever the design count, and every byte of a table is written
//! once.
//!
//! **Progress log.** After each chunk, once its bytes are written out, a line of `partial/progress.log`
//! records the chunk and the length of every table file after it (and its counts by status). Only
//! then is the chunk complete.
//!
//! **Resume.** An interrupted run (Ctrl-C, kill -9, power loss) leaves the tables in `partial/` with
//! complete chunks and perhaps part of the next. Running again reads the log, checks the files, cuts
//! each back to the end of the last complete chunk (the Arrow IPC file by walking its messages, see
//! [`crate::output::ipc`]; Parquet, which cannot be cut, is rebuilt from the Arrow file) and goes on
//! from the next chunk: the final tables are byte-identical to those of an uninterrupted run.
//! `partial/state.json` records the SHA-256 of the study and bike files and the tool version: a run of
//! a changed study, bike or tool is refused unless [`Options::fresh`].
//!
//! **Finishing.** When every chunk is written, the Arrow files get their footers, the Parquet files
//! theirs, the tables move from `partial/` to the results folder, `manifest.json` is written and
//! `partial/` removed. Only the manifest holds times, so the tables are byte-identical on any thread
//! count and after any interruption.
//!
//! **The results folder.** A run writes only `manifest.json`, `designs.*`, `eigenvalues.*` and
//! `partial/`, and removes only those (with `fresh`). It refuses, unless `fresh`, to replace completed
//! results of another study, bike or tool version, or tables without a manifest. Completed results of
//! the same study are left as they are (the run reports them up to date). A lock (`flock` on the
//! folder) keeps two runs from writing one folder.
//!
//! The runner never prints: progress goes through a callback, `&(dyn Fn(u64) + Sync)`, called with
//! the number of designs just finished.

mod design;
mod execute;
mod log;
mod prepare;
mod sizes;
mod tables;

pub use design::evaluate;
pub use prepare::prepare;
pub use sizes::expected_sizes;

use std::fs::{self, File};
use std::io;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use arrow_schema::ArrowError;
use parquet::errors::ParquetError;

use crate::output::manifest::Manifest;
use crate::output::{DesignTable, EigenTable, Format, ParamColumn, TableError};
use crate::study::Study;
use log::Entry;
use tables::Sinks;

/// The folder of an unfinished run, inside the results folder.
pub const PARTIAL: &str = "partial";

/// Blocks per chunk: the unit of parallel work, and the Arrow batch.
pub const BLOCKS_PER_CHUNK: u64 = 16;

/// An error that stops a run (exit status 2): I/O, or a results folder that must not be replaced.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Reading or writing a file of the results folder failed.
    #[error("{}: {err}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the operating system said.
        err: io::Error,
    },
    /// Writing or reading back a table failed.
    #[error(transparent)]
    Table(#[from] TableError),
    /// A block of rows did not fit its schema (a bug).
    #[error("encoding designs {first}..: {err}")]
    Encode {
        /// The first design of the block.
        first: u64,
        /// Arrow's error.
        err: ArrowError,
    },
    /// Appending to a Parquet table failed.
    #[error("writing Parquet: {err}")]
    Parquet {
        /// The Parquet writer's error.
        err: ParquetError,
    },
    /// The results folder holds results that this run must not replace.
    #[error(
        "{dir}: {what}; run again with --fresh to replace them, or choose another folder with --out"
    )]
    Conflict {
        /// The results folder.
        dir: String,
        /// What is there.
        what: String,
    },
    /// Another run holds the folder's lock.
    #[error("{dir}: another whipple run is writing this folder")]
    Busy {
        /// The results folder.
        dir: String,
    },
}

fn io_err(path: &Path, err: io::Error) -> RunError {
    RunError::Io {
        path: path.to_path_buf(),
        err,
    }
}

/// Options of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Options {
    /// Remove earlier outputs (complete or partial, of any study) in the results folder first.
    pub fresh: bool,
}

/// The outcome of [`prepare`].
#[derive(Debug)]
pub enum Prepared<'s> {
    /// The folder already holds the complete results of this study, bike and tool version.
    UpToDate(Box<Manifest>),
    /// Ready to run (possibly resuming).
    Ready(Box<Plan<'s>>),
}

/// Which files a study writes.
#[derive(Debug, Clone, Copy)]
struct Files {
    /// Arrow IPC for the tables (also as the source to rebuild Parquet on resume).
    arrow: bool,
    csv: bool,
    parquet: bool,
    eigen: bool,
}

/// A run ready to execute: the study, its folder, where to start.
#[derive(Debug)]
pub struct Plan<'s> {
    study: &'s Study,
    out: PathBuf,
    partial: PathBuf,
    /// Complete chunks found in `partial/` (from an interrupted run).
    entries: Vec<Entry>,
    /// Chunks taken over from an interrupted run.
    pub resumed_chunks: u64,
    /// Designs in those chunks.
    pub resumed_designs: u64,
    /// Why an interrupted run could not be resumed (it is computed again from the start), if so.
    pub restarted: Option<String>,
    designs: DesignTable,
    eigen: EigenTable,
    files: Files,
    /// The open table files (designs, eigenvalues), taken by [`Plan::execute`].
    sinks: Mutex<Option<(Sinks, Sinks)>>,
    /// CSV buffers already written out, for the workers to fill again: their pages stay mapped.
    buffers: Mutex<Vec<Vec<u8>>>,
    _lock: File,
}

/// The table files a study writes, relative to the results folder.
pub fn table_files(study: &Study) -> Vec<String> {
    let mut out = Vec::new();
    let eigen = !study.analysis.eigen_speeds.is_empty();
    for table in ["designs", "eigenvalues"] {
        if table == "eigenvalues" && !eigen {
            continue;
        }
        for f in Format::ALL {
            if study.formats.contains(&f) {
                out.push(format!("{table}.{}", f.extension()));
            }
        }
    }
    out
}

/// The files of the results folder that runs write (and `fresh` removes): the manifest and the tables
/// in every format.
fn owned_files() -> Vec<String> {
    let mut v = vec!["manifest.json".to_string(), "manifest.json.tmp".to_string()];
    for table in ["designs", "eigenvalues"] {
        for f in Format::ALL {
            v.push(format!("{table}.{}", f.extension()));
        }
    }
    v
}

fn remove_outputs(out: &Path) -> Result<(), RunError> {
    for f in owned_files() {
        let p = out.join(f);
        match fs::remove_file(&p) {
            Ok(()) => {}
            Err(e) if e.kind() == io::ErrorKind::NotFound => {}
            Err(e) => return Err(io_err(&p, e)),
        }
    }
    let partial = out.join(PARTIAL);
    match fs::remove_dir_all(&partial) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(io_err(&partial, e)),
    }
}

/// Write `bytes` to `path` through a temporary file and a rename.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RunError> {
    let mut t = path.as_os_str().to_owned();
    t.push(".tmp");
    let t = PathBuf::from(t);
    fs::write(&t, bytes).map_err(|e| io_err(&t, e))?;
    fs::rename(&t, path).map_err(|e| io_err(path, e))
}

fn short(sha: &str) -> &str {
    sha.get(..12).unwrap_or(sha)
}

/// The designs table of `study`: its parameters and the result columns its analysis fills.
fn design_table(study: &Study) -> DesignTable {
    let params: Vec<ParamColumn> = study
        .params()
        .map(|p| ParamColumn {
            name: p.name.clone(),
            unit: p.unit.to_string(),
        })
        .collect();
    DesignTable::new(
        &params,
        crate::analysis::ResultColumn::of(&study.analysis),
        &study.text,
    )
}
