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
//! theirs, and `manifest.json` is written *inside* `partial/`: from then on the run is complete. Then
//! the tables move from `partial/` to the results folder, the manifest last, and `partial/` is
//! removed. Every step can be interrupted: a run that finds `partial/manifest.json` of this study only
//! completes the moves (nothing is computed again); one that fails before it (a full disk) keeps every
//! chunk in `partial/` and resumes after the last, so the tables never take twice their room. A stale
//! `partial/` beside a complete manifest is removed. Only the manifest holds times, so the tables are
//! byte-identical on any thread count and after any interruption.
//!
//! **The results folder.** A run writes only `manifest.json`, `designs.*`, `eigenvalues.*` and
//! `partial/` (with its own files, [`partial_files`]), and removes only those (with `fresh`; a
//! `partial/` that holds other files is left, with them). It refuses, unless `fresh`, to replace completed
//! results of another study, bike or tool version, or tables without a manifest. Completed results of
//! the same study are left as they are (the run reports them up to date). A lock (`flock` on the
//! folder) keeps two runs from writing one folder.
//!
//! The runner never prints: progress goes through a callback, `&(dyn Fn(u64) + Sync)`, called with
//! the number of designs just finished.

mod design;
mod estimate;
mod execute;
mod export;
pub mod folder;
mod join;
mod log;
mod merge;
mod merge_error;
mod parts;
mod prepare;
pub mod search;
mod search_out;
mod shard;
mod sinks;
mod sizes;
mod tables;
mod verify;

pub use design::{evaluate, evaluate_design};
pub use estimate::{
    ESTIMATE_FIRST_DESIGNS, ESTIMATE_MIN_SECONDS, Estimate, SearchEstimate, estimate,
    estimate_searches,
};
pub use export::{DesignBike, ExportError, Which, design_bike};
pub use folder::SHARDS;
pub use merge::{Merged, merge, merge_until};
pub use merge_error::MergeError;
pub use prepare::prepare;
pub use shard::{Shard, part_count};
pub use sizes::{check_space, expected_sizes, expected_table_sizes, free_space};
pub use verify::{TableCheck, verify};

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
use sinks::Sinks;

/// The folder of an unfinished run, inside the results folder.
pub const PARTIAL: &str = "partial";

/// Blocks per chunk: the unit of parallel work, and the Arrow batch.
pub const BLOCKS_PER_CHUNK: u64 = 16;

/// An error that stops a run (exit status 2): I/O, or a results folder that must not be replaced.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Reading or writing a file of the results folder failed.
    #[error("{}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        err: io::Error,
    },
    /// Writing or reading back a table failed.
    #[error(transparent)]
    Table(#[from] TableError),
    /// A block of rows did not fit its schema (a bug).
    #[error("encoding designs {first}..")]
    Encode {
        /// The first design of the block.
        first: u64,
        /// Arrow's error.
        #[source]
        err: ArrowError,
    },
    /// Appending to a Parquet table failed.
    #[error("writing Parquet")]
    Parquet {
        /// The Parquet writer's error.
        #[source]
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
    /// Something at one of whipple's names in a results folder is not a plain file or folder.
    #[error(
        "{path} is {what}; whipple reads and writes only plain files and folders at its own names \
         in a results folder and follows no link there: remove it (`--fresh` removes the link or \
         FIFO itself, never what it points to), or choose another folder with --out"
    )]
    NotPlain {
        /// The entry.
        path: String,
        /// What it is.
        what: String,
    },
    /// The results folder holds files of another study that a shard must not touch.
    #[error(
        "{dir}: {what}; choose another folder with --out (a shard's --fresh removes only that \
 shard's own files)"
    )]
    Foreign {
        /// The results folder.
        dir: String,
        /// What is there.
        what: String,
    },
    /// The results folder holds a `best/` folder that no completed run of this study wrote: the
    /// run could not move its best designs there, so it does not start.
    #[error(
        "{dir}: it holds a best/ folder ({files}) that is not from a completed run of this study; \
 whipple writes a search's best designs there: move the folder away (`--fresh` removes \
 only whipple's own, `<rank>.toml`), or choose another folder with --out"
    )]
    StrayBest {
        /// The results folder.
        dir: String,
        /// The first few names in `best/`.
        files: String,
    },
    /// Finishing a run whose every chunk is complete failed (a full disk): the chunks are kept.
    #[error(
        "finishing the run failed (every chunk is complete and kept in {partial}: run the same \
 command again, after freeing disk space if the disk is full, to finish without computing them again)"
    )]
    Finishing {
        /// The `partial/` folder.
        partial: String,
        /// What failed.
        #[source]
        err: Box<RunError>,
    },
    /// The run was asked to stop (a signal): the chunks before `chunks` are complete and kept.
    #[error(
        "stopped after {chunks} of {of} chunks ({designs} of {of_designs} designs), kept in {partial}; \
 run the same command again to resume"
    )]
    Stopped {
        /// Complete chunks.
        chunks: u64,
        /// All chunks.
        of: u64,
        /// Designs in the complete chunks.
        designs: u64,
        /// All designs.
        of_designs: u64,
        /// The `partial/` folder.
        partial: String,
    },
    /// The run was asked to stop (a signal) after every chunk was complete, while finishing: the
    /// chunks are kept, and a rerun does only what was left (the search again, say).
    #[error(
        "stopped while {phase}, after every chunk was complete; the chunks are kept in {partial}: \
         run the same command again to finish without computing them again"
    )]
    StoppedFinishing {
        /// What the run was doing.
        phase: &'static str,
        /// The `partial/` folder.
        partial: String,
    },
    /// A file of an interrupted run is not what its log records (changed in place since).
    #[error(
        "{path} changed since chunk {chunk} was written (its SHA-256 is not the one \
         partial/progress.log records)"
    )]
    Changed {
        /// The file.
        path: String,
        /// The last chunk the log records.
        chunk: u64,
    },
    /// The run's `partial/` folder was removed while the run was writing into it.
    #[error(
        "{partial} was removed while the run was writing into it (the results folder deleted or \
         moved?): nothing of this run is kept; run the same command again to start over"
    )]
    Vanished {
        /// The `partial/` folder.
        partial: String,
    },
    /// The fault injected by [`Options::fault`] (tests).
    #[error("injected fault at write step {step} ({what})")]
    Fault {
        /// The step (from 1).
        step: u64,
        /// What the step writes.
        what: &'static str,
    },
    /// A table of complete results is not what the manifest records: nothing was removed.
    #[error(
        "{dir}: {table} is damaged ({what} that manifest.json records); nothing was removed: run \
         again with --fresh to compute the results again, or restore {table} from a copy"
    )]
    Damaged {
        /// The results folder.
        dir: String,
        /// The table file.
        table: String,
        /// What differs.
        what: String,
    },
    /// `--verify` found nothing it can check.
    #[error("{dir}: nothing to verify: {why}")]
    NothingToVerify {
        /// The results folder.
        dir: String,
        /// Why.
        why: String,
    },
    /// The tables the run would write do not fit the free space of the results folder's disk.
    #[error(
        "{dir}: the run needs about {} for its tables but the disk has {} free; free some space, \
         choose another folder with --out, or run with --no-space-check if the estimate is too high",
        human_bytes(*needed),
        human_bytes(*free)
    )]
    NoSpace {
        /// The results folder.
        dir: String,
        /// The estimated bytes still to write.
        needed: u64,
        /// The bytes available.
        free: u64,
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
    /// Remove earlier outputs (complete or partial, of any study) in the results folder first; for
    /// a shard, only that shard's.
    pub fresh: bool,
    /// For tests: stop at one write step of the run (see [`Fault`]).
    pub fault: Option<Fault>,
    /// Compute only this shard of the study's parts, in the dataset layout (`--shard K/N`).
    pub shard: Option<Shard>,
}

/// How a run was started, for its manifest: what the CLI knows of the process and the machine.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Invocation {
    /// The command line.
    pub command: Vec<String>,
    /// The machine.
    pub host: crate::output::manifest::Host,
}

/// A fault injected at a write step, to test that a run survives an interruption at every step.
///
/// The write steps of a run are numbered from 1 in the order they happen: creating `partial/`,
/// writing `state.json`, the progress log, each chunk's tables, each chunk's log line, each table's
/// footers, the manifest in `partial/`, each move to the results folder, the removal of `partial/`
/// (and, when a run completes an interrupted finish, its moves and the removal).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fault {
    /// The step at which to stop, from 1; the step does not happen.
    pub step: u64,
    /// Abort the process there (as a kill would) rather than return [`RunError::Fault`].
    pub abort: bool,
}

/// Counts the write steps of a run and injects the fault of [`Options::fault`].
#[derive(Debug, Default)]
struct Steps {
    fault: Option<Fault>,
    done: std::sync::atomic::AtomicU64,
}

impl Steps {
    fn new(fault: Option<Fault>) -> Self {
        Steps {
            fault,
            done: Default::default(),
        }
    }

    /// Called before each write step.
    fn next(&self, what: &'static str) -> Result<(), RunError> {
        let step = self.done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
        match self.fault {
            Some(f) if f.step == step && f.abort => std::process::abort(),
            Some(f) if f.step == step => Err(RunError::Fault { step, what }),
            _ => Ok(()),
        }
    }
}

/// The outcome of [`prepare`].
#[derive(Debug)]
pub enum Prepared<'s> {
    /// The folder already holds the complete results of this study, bike and tool version.
    UpToDate(Box<Manifest>),
    /// An interrupted run had computed and finished every table: its finish is completed now (the
    /// tables moved to the results folder), nothing computed again.
    Completed(Box<Manifest>),
    /// Ready to run (possibly resuming).
    Ready(Box<Plan<'s>>),
}

/// Which files a study writes.
#[derive(Debug, Clone, Copy)]
struct Files {
    /// Arrow IPC for the tables (in the `files` layout also as the source to rebuild Parquet on
    /// resume).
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
    /// Chunks taken over from an interrupted run (or, for a dataset run, in parts already done).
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
    steps: Steps,
    /// The sessions of an interrupted run before this one.
    sessions: log::Sessions,
    /// The command line and machine, for the manifest ([`Plan::invoked`]).
    invocation: Invocation,
    /// The dataset layout's parts (a shard's, or every part), when the run writes parts.
    parts: Option<shard::Parts>,
    _lock: File,
}

impl Plan<'_> {
    /// Records how the run was started (the command line, the machine), for its manifest.
    pub fn invoked(&mut self, invocation: Invocation) {
        self.invocation = invocation;
    }

    /// The chunks this run computes in all (a shard's, or the study's).
    pub fn chunks_in_all(&self) -> u64 {
        match &self.parts {
            Some(_) => self.chunks_of_parts(),
            None => self.study.chunks(),
        }
    }

    /// The designs this run computes in all (a shard's, or the study's).
    pub fn designs_in_all(&self) -> u64 {
        match &self.parts {
            Some(_) => self.designs_of_parts(),
            None => self.study.designs(),
        }
    }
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
    if !study.searches.is_empty() {
        out.extend(SEARCH_TABLES.map(String::from));
    }
    out
}

/// The tables of a study's searches.
const SEARCH_TABLES: [&str; 2] = ["search.arrow", "search.csv"];

/// The table files of every format.
fn all_tables() -> Vec<String> {
    let mut v = Vec::new();
    for table in ["designs", "eigenvalues"] {
        for f in Format::ALL {
            v.push(format!("{table}.{}", f.extension()));
        }
    }
    v
}

/// The files of the results folder that runs write (and `fresh` removes): the manifest and the tables
/// in every format.
fn owned_files() -> Vec<String> {
    let mut v = vec!["manifest.json".to_string(), "manifest.json.tmp".to_string()];
    v.extend(all_tables());
    v.extend(SEARCH_TABLES.map(String::from));
    v.push("search.csv.tmp".to_string());
    v
}

/// The files that runs write in `partial/` (and remove, with it): the bookkeeping, the finished
/// manifest, the tables. `state.json` comes last: it is removed last.
pub fn partial_files() -> Vec<String> {
    let mut v = owned_files();
    v.extend(
        [
            "progress.log",
            "progress.log.tmp",
            "state.json.tmp",
            "state.json",
        ]
        .map(String::from),
    );
    v
}

fn remove_file(p: &Path) -> Result<(), RunError> {
    match fs::remove_file(p) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(io_err(p, e)),
    }
}

/// Removes whipple's files in `partial/`, then the folder unless it holds other files.
fn remove_partial(partial: &Path) -> Result<(), RunError> {
    for f in partial_files() {
        remove_file(&partial.join(f))?;
    }
    remove_best(partial)?;
    match fs::remove_dir(partial) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
        // Someone else's files are there: leave them, with the folder.
        Err(_) if fs::read_dir(partial).is_ok_and(|mut d| d.next().is_some()) => Ok(()),
        Err(e) => Err(io_err(partial, e)),
    }
}

fn remove_outputs(out: &Path) -> Result<(), RunError> {
    for f in owned_files() {
        remove_file(&out.join(f))?;
    }
    remove_best(out)?;
    remove_partial(&out.join(PARTIAL))
}

/// Removes the best designs of a search (`best/`) from `dir`: whipple's files in it
/// (`<rank>.toml`, in `best/` or in a folder `maximize-…` / `minimize-…` of several searches), then
/// each folder unless it holds other files, which stay.
fn remove_best(dir: &Path) -> Result<(), RunError> {
    remove_best_folder(&dir.join(folder::BEST), true)
}

/// Whipple's files in a `best/` folder (at the top, in its `maximize-…`/`minimize-…` folders too),
/// then the folder unless other files remain.
fn remove_best_folder(folder: &Path, top: bool) -> Result<(), RunError> {
    if fs::symlink_metadata(folder).is_ok_and(|m| !m.is_dir()) {
        return Ok(());
    }
    let Ok(entries) = fs::read_dir(folder) else {
        return Ok(());
    };
    for e in entries.flatten() {
        let (p, name) = (e.path(), e.file_name().to_string_lossy().into_owned());
        // A link is never followed (a `maximize-…` link to another folder is not whipple's).
        let dir = e.file_type().is_ok_and(|t| t.is_dir());
        if top && dir && (name.starts_with("maximize-") || name.starts_with("minimize-")) {
            remove_best_folder(&p, false)?;
        } else if is_best_file(&name) {
            remove_file(&p)?;
        }
    }
    let _ = fs::remove_dir(folder);
    Ok(())
}

/// A file name that whipple writes in `best/`: `<rank>.toml`, or its temporary `<rank>.toml.tmp`.
fn is_best_file(name: &str) -> bool {
    let rank = name.strip_suffix(".tmp").unwrap_or(name);
    rank.strip_suffix(".toml")
        .is_some_and(|r| !r.is_empty() && r.bytes().all(|b| b.is_ascii_digit()))
}

/// Write `bytes` to `path` through a temporary file and a rename.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RunError> {
    let mut t = path.as_os_str().to_owned();
    t.push(".tmp");
    let t = PathBuf::from(t);
    let written = crate::output::create_nofollow(&t).and_then(|mut f| {
        use std::io::Write;
        f.write_all(bytes)
    });
    if let Err(e) = written {
        // Do not leave part of a file on a full disk.
        let _ = fs::remove_file(&t);
        return Err(io_err(&t, e));
    }
    fs::rename(&t, path).map_err(|e| io_err(path, e))
}

/// A byte count for people: kB, MB, GB, TB, PB (powers of 1000), and the exact count.
pub fn human_bytes(b: u64) -> String {
    if b < 1000 {
        short_bytes(b)
    } else {
        format!("{} ({b} bytes)", short_bytes(b))
    }
}

/// A byte count for people, one decimal: `57.9 kB`, `946.2 MB` (powers of 1000).
pub fn short_bytes(b: u64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut x = b as f64;
    let mut u = 0;
    while x >= 1000.0 && u + 1 < units.len() {
        x /= 1000.0;
        u += 1;
    }
    if u == 0 {
        format!("{b} B")
    } else {
        format!("{x:.1} {}", units[u])
    }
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
        &study.analysis,
        &extra_columns(study),
        !study.constraints.is_empty(),
        &study.text,
    )
}

/// The extra columns of a study's designs table: its derived quantities (`[output] derived`), then
/// three columns per parameter of `[analysis] sensitivities`.
pub fn extra_columns(study: &Study) -> Vec<crate::output::Column> {
    use arrow_schema::DataType::Float64;
    let mut out: Vec<crate::output::Column> = study
        .derived
        .iter()
        .map(|q| crate::output::Column::new(q.name, Float64, true, q.unit, q.description))
        .collect();
    let what = ["the weave speed", "the capsize speed", "the stable width"];
    for p in &study.sensitivities {
        for (name, what) in p.columns().iter().zip(what) {
            let description = format!(
                "the derivative of {what} by `{}`, exact (implicit differentiation of the condition \
                 at the interval's end); null without the speed, or where it is not differentiable",
                p.name()
            );
            out.push(crate::output::Column::new(
                name,
                Float64,
                true,
                &p.derivative_unit(),
                &description,
            ));
        }
    }
    out
}
