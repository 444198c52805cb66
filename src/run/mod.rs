//! The parallel runner: a study's designs in chunks, across rayon workers, into the results folder,
//! resumable after an interruption.
//!
//! **Chunks.** Designs are split into chunks of [`Study::chunk`] consecutive indices, and each chunk
//! into 16 blocks (both fixed by the study, independent of the thread count). The rayon workers of the
//! current pool compute the blocks of a chunk (cloning the base bike once per block) and turn each into
//! an Arrow batch, already encoded, and CSV text; one thread appends them, in index order, to the
//! tables in `partial/` while the workers compute the next chunk. So at most two chunks are in memory
//! whatever the design count, and every byte of a table is written once.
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

pub use design::evaluate;

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Instant, SystemTime};

use arrow_array::RecordBatch;
use arrow_ipc::writer::EncodedData;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::output::ipc::{self, IpcFileWriter};
use crate::output::manifest::{ColumnInfo, FileInfo, Manifest, StatusCounts, rfc3339, sha256_hex};
use crate::output::{self, DesignTable, EigenTable, Format, ParquetWriter, Rows};
use crate::study::Study;

/// The folder of an unfinished run, inside the results folder.
pub const PARTIAL: &str = "partial";

/// Blocks per chunk: the unit of parallel work, and the Arrow batch.
pub const BLOCKS_PER_CHUNK: u64 = 16;

/// An error that stops a run (exit status 2): I/O, or a results folder that must not be replaced.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// Reading or writing a file failed.
    #[error("{0}")]
    Io(String),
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

fn io_err(path: &Path, e: impl std::fmt::Display) -> RunError {
    RunError::Io(format!("{}: {e}", path.display()))
}

/// Options of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Options {
    /// Remove earlier outputs (complete or partial, of any study) in the results folder first.
    pub fresh: bool,
}

/// What `partial/state.json` records, to refuse resuming a different study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct State {
    version: String,
    study_sha256: String,
    bike_sha256: String,
    designs: u64,
    chunk: u64,
}

/// One line of `partial/progress.log`: a complete chunk and the file lengths after it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
struct Entry {
    chunk: u64,
    design_arrow: u64,
    design_csv: u64,
    eigen_arrow: u64,
    eigen_csv: u64,
    counts: StatusCounts,
    eigen_rows: u64,
}

impl Entry {
    fn line(&self) -> String {
        format!(
            "{} {} {} {} {} {} {} {} {}\n",
            self.chunk,
            self.design_arrow,
            self.design_csv,
            self.eigen_arrow,
            self.eigen_csv,
            self.counts.ok,
            self.counts.invalid,
            self.counts.failed,
            self.eigen_rows
        )
    }

    fn parse(line: &str) -> Option<Entry> {
        let v: Vec<u64> = line
            .split(' ')
            .map(|x| x.parse().ok())
            .collect::<Option<_>>()?;
        let [
            chunk,
            design_arrow,
            design_csv,
            eigen_arrow,
            eigen_csv,
            ok,
            invalid,
            failed,
            eigen_rows,
        ] = v[..]
        else {
            return None;
        };
        Some(Entry {
            chunk,
            design_arrow,
            design_csv,
            eigen_arrow,
            eigen_csv,
            counts: StatusCounts {
                ok,
                invalid,
                failed,
            },
            eigen_rows,
        })
    }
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

/// Checks the results folder `out` for `study`, takes its lock, and finds where to start.
///
/// # Errors
///
/// I/O errors; [`RunError::Conflict`] when the folder holds results of another study, bike or tool
/// version (or tables without a manifest) and `opts.fresh` is not set; [`RunError::Busy`] when
/// another run holds the lock.
pub fn prepare<'s>(study: &'s Study, out: &Path, opts: Options) -> Result<Prepared<'s>, RunError> {
    fs::create_dir_all(out).map_err(|e| io_err(out, e))?;
    let dir = out.display().to_string();
    let lock = File::open(out).map_err(|e| io_err(out, e))?;
    match lock.try_lock() {
        Ok(()) => {}
        Err(fs::TryLockError::WouldBlock) => return Err(RunError::Busy { dir }),
        Err(fs::TryLockError::Error(e)) => return Err(io_err(out, e)),
    }
    let state = State {
        version: env!("CARGO_PKG_VERSION").to_string(),
        study_sha256: sha256_hex(study.text.as_bytes()),
        bike_sha256: sha256_hex(study.bike_text.as_bytes()),
        designs: study.designs(),
        chunk: study.chunk,
    };
    if opts.fresh {
        remove_outputs(out)?;
    }

    // Completed results?
    let manifest_path = out.join("manifest.json");
    if manifest_path.exists() {
        let text = fs::read_to_string(&manifest_path).map_err(|e| io_err(&manifest_path, e))?;
        let m: Manifest = serde_json::from_str(&text).map_err(|_| RunError::Conflict {
            dir: dir.clone(),
            what: "its manifest.json is not a whipple manifest".to_string(),
        })?;
        let same = m.version == state.version
            && m.study.sha256 == state.study_sha256
            && m.bike.sha256 == state.bike_sha256;
        if !same {
            return Err(RunError::Conflict {
                dir,
                what: format!(
                    "it holds the complete results of study `{}` (study sha256 {}, bike sha256 {}, \
                     whipple {}), not of this study file, bike file and version (study sha256 {}, \
                     bike sha256 {})",
                    m.name,
                    short(&m.study.sha256),
                    short(&m.bike.sha256),
                    m.version,
                    short(&state.study_sha256),
                    short(&state.bike_sha256)
                ),
            });
        }
        if m.tables.iter().all(|t| out.join(t).exists()) {
            return Ok(Prepared::UpToDate(Box::new(m)));
        }
        // A table of this very study was removed: compute everything again.
        remove_outputs(out)?;
    }

    let partial = out.join(PARTIAL);
    let state_path = partial.join("state.json");
    let mut entries = Vec::new();
    if state_path.exists() {
        let text = fs::read_to_string(&state_path).map_err(|e| io_err(&state_path, e))?;
        let old: Option<State> = serde_json::from_str(&text).ok();
        if old.as_ref() != Some(&state) {
            let what = match old {
                Some(o) => format!(
                    "it holds an interrupted run of another study file, bike file or version (study \
                     sha256 {}, bike sha256 {}, whipple {}; this study file has {}, its bike file {})",
                    short(&o.study_sha256),
                    short(&o.bike_sha256),
                    o.version,
                    short(&state.study_sha256),
                    short(&state.bike_sha256)
                ),
                None => "its partial/state.json is unreadable".to_string(),
            };
            return Err(RunError::Conflict { dir, what });
        }
        let log = partial.join("progress.log");
        if let Ok(text) = fs::read_to_string(&log) {
            // Complete lines only, for consecutive chunks from 0.
            for line in text.split_inclusive('\n') {
                let Some(e) = line.strip_suffix('\n').and_then(Entry::parse) else {
                    break;
                };
                if e.chunk != entries.len() as u64 || e.chunk >= study.chunks() {
                    break;
                }
                entries.push(e);
            }
        }
    } else {
        let stray: Vec<String> = owned_files()
            .into_iter()
            .filter(|f| !f.ends_with(".tmp") && out.join(f).exists())
            .collect();
        if !stray.is_empty() {
            return Err(RunError::Conflict {
                dir,
                what: format!(
                    "it holds {} without a manifest (not from a completed run)",
                    stray.join(", ")
                ),
            });
        }
        if partial.exists() {
            return Err(RunError::Conflict {
                dir,
                what: "it holds a partial/ folder without state.json".to_string(),
            });
        }
        fs::create_dir_all(&partial).map_err(|e| io_err(&partial, e))?;
        let json = serde_json::to_string_pretty(&state).unwrap_or_default();
        write_atomic(&state_path, json.as_bytes())?;
    }

    let eigen = !study.analysis.eigen_speeds.is_empty();
    let files = Files {
        arrow: study.formats.contains(&Format::Arrow) || study.formats.contains(&Format::Parquet),
        csv: study.formats.contains(&Format::Csv),
        parquet: study.formats.contains(&Format::Parquet),
        eigen,
    };
    let mut plan = Plan {
        study,
        out: out.to_path_buf(),
        partial,
        entries: Vec::new(),
        resumed_chunks: 0,
        resumed_designs: 0,
        restarted: None,
        designs: DesignTable::new(study),
        eigen: EigenTable::new(&study.text),
        files,
        sinks: Mutex::new(None),
        _lock: lock,
    };
    // Keep the longest prefix of chunks whose bytes are all in the files.
    let lengths = |p: &Path| fs::metadata(p).map(|m| m.len()).unwrap_or(0);
    let have = [
        lengths(&plan.path("designs", "arrow")),
        lengths(&plan.path("designs", "csv")),
        lengths(&plan.path("eigenvalues", "arrow")),
        lengths(&plan.path("eigenvalues", "csv")),
    ];
    let kept = entries
        .iter()
        .take_while(|e| {
            (!files.arrow || e.design_arrow <= have[0])
                && (!files.csv || e.design_csv <= have[1])
                && (!(files.eigen && files.arrow) || e.eigen_arrow <= have[2])
                && (!(files.eigen && files.csv) || e.eigen_csv <= have[3])
        })
        .count();
    entries.truncate(kept);
    // Open the files where the interrupted run stopped, or anew when that fails.
    let sinks = match plan.open(entries.last()) {
        Ok(s) => s,
        Err(e) if !entries.is_empty() => {
            plan.restarted = Some(e.to_string());
            entries.clear();
            plan.open(None)?
        }
        Err(e) => return Err(e),
    };
    plan.sinks = Mutex::new(Some(sinks));
    plan.resumed_chunks = entries.len() as u64;
    plan.resumed_designs = (entries.len() as u64 * study.chunk).min(study.designs());
    plan.entries = entries;
    Ok(Prepared::Ready(Box::new(plan)))
}

/// A CSV table being written.
#[derive(Debug)]
struct CsvSink {
    path: PathBuf,
    file: BufWriter<File>,
    len: u64,
}

impl CsvSink {
    fn create(path: PathBuf, header: &[u8]) -> Result<Self, RunError> {
        let mut file = BufWriter::new(File::create(&path).map_err(|e| io_err(&path, e))?);
        file.write_all(header).map_err(|e| io_err(&path, e))?;
        Ok(CsvSink {
            path,
            file,
            len: header.len() as u64,
        })
    }

    fn resume(path: PathBuf, len: u64) -> Result<Self, RunError> {
        let mut f = OpenOptions::new()
            .write(true)
            .open(&path)
            .map_err(|e| io_err(&path, e))?;
        f.set_len(len).map_err(|e| io_err(&path, e))?;
        f.seek(SeekFrom::Start(len)).map_err(|e| io_err(&path, e))?;
        Ok(CsvSink {
            path,
            file: BufWriter::new(f),
            len,
        })
    }

    fn write(&mut self, bytes: &[u8]) -> Result<(), RunError> {
        self.file
            .write_all(bytes)
            .map_err(|e| io_err(&self.path, e))?;
        self.len += bytes.len() as u64;
        Ok(())
    }

    fn flush(&mut self) -> Result<u64, RunError> {
        self.file.flush().map_err(|e| io_err(&self.path, e))?;
        Ok(self.len)
    }
}

/// The files of one table being written.
#[derive(Debug, Default)]
struct Sinks {
    arrow: Option<IpcFileWriter>,
    csv: Option<CsvSink>,
    parquet: Option<ParquetWriter>,
}

impl Sinks {
    fn write(&mut self, out: &mut BlockTable) -> Result<(), RunError> {
        if let (Some(w), Some(e)) = (self.arrow.as_mut(), out.encoded.take()) {
            w.write_encoded(e).map_err(RunError::Io)?;
        }
        if let (Some(w), Some(b)) = (self.parquet.as_mut(), out.batch.as_ref()) {
            w.write(b)
                .map_err(|e| RunError::Io(format!("writing Parquet: {e}")))?;
        }
        if let Some(w) = self.csv.as_mut() {
            w.write(&out.csv)?;
        }
        Ok(())
    }

    /// Flushes the resumable files; returns the Arrow and CSV lengths.
    fn flush(&mut self) -> Result<(u64, u64), RunError> {
        let a = match self.arrow.as_mut() {
            Some(w) => w.flush().map_err(RunError::Io)?,
            None => 0,
        };
        let c = match self.csv.as_mut() {
            Some(w) => w.flush()?,
            None => 0,
        };
        Ok((a, c))
    }
}

/// One table's part of a computed block.
#[derive(Default)]
struct BlockTable {
    encoded: Option<EncodedData>,
    batch: Option<RecordBatch>,
    csv: Vec<u8>,
}

/// A computed block, ready to be appended.
#[derive(Default)]
struct BlockOut {
    designs: BlockTable,
    eigen: BlockTable,
    counts: StatusCounts,
    eigen_rows: u64,
}

impl Plan<'_> {
    /// The number of chunks left to compute.
    pub fn chunks_to_compute(&self) -> u64 {
        self.study.chunks() - self.resumed_chunks
    }

    /// The results folder.
    pub fn out(&self) -> &Path {
        &self.out
    }

    fn path(&self, table: &str, ext: &str) -> PathBuf {
        self.partial.join(format!("{table}.{ext}"))
    }

    /// Opens the table files: anew, or cut back to the last complete chunk.
    fn open(&self, entry: Option<&Entry>) -> Result<(Sinks, Sinks), RunError> {
        let f = self.files;
        let mut tables = Vec::new();
        for (table, schema, header, eigen) in [
            (
                "designs",
                &self.designs.schema,
                self.designs.csv_header(),
                false,
            ),
            (
                "eigenvalues",
                &self.eigen.schema,
                self.eigen.csv_header(),
                true,
            ),
        ] {
            let mut s = Sinks::default();
            if eigen && !f.eigen {
                tables.push(s);
                continue;
            }
            let (alen, clen) = match entry {
                Some(e) if eigen => (e.eigen_arrow, e.eigen_csv),
                Some(e) => (e.design_arrow, e.design_csv),
                None => (0, 0),
            };
            let apath = self.path(table, "arrow");
            if f.arrow {
                s.arrow = Some(match entry {
                    Some(_) => IpcFileWriter::resume(&apath, schema, alen).map_err(RunError::Io)?,
                    None => IpcFileWriter::create(&apath, schema).map_err(RunError::Io)?,
                });
            }
            if f.csv {
                let cpath = self.path(table, "csv");
                s.csv = Some(match entry {
                    Some(_) => CsvSink::resume(cpath, clen)?,
                    None => CsvSink::create(cpath, &header)?,
                });
            }
            if f.parquet {
                let ppath = self.path(table, "parquet");
                let mut w = output::parquet_writer(&ppath, schema).map_err(RunError::Io)?;
                if entry.is_some() {
                    // Parquet cannot be cut: rebuild it from the Arrow file.
                    for b in ipc::read_prefix(&apath, schema, alen).map_err(RunError::Io)? {
                        let b = b.map_err(RunError::Io)?;
                        w.write(&b).map_err(|e| io_err(&ppath, e))?;
                    }
                }
                s.parquet = Some(w);
            }
            tables.push(s);
        }
        let eigen = tables.pop().unwrap_or_default();
        let designs = tables.pop().unwrap_or_default();
        Ok((designs, eigen))
    }

    /// Computes the chunks left on the current rayon pool, finishes the tables and writes the
    /// manifest. `progress` is called with the number of designs just finished.
    ///
    /// # Errors
    ///
    /// I/O errors.
    pub fn execute(self, progress: &(dyn Fn(u64) + Sync)) -> Result<Manifest, RunError> {
        let started = SystemTime::now();
        let clock = Instant::now();
        let threads = rayon::current_num_threads();
        let study = self.study;

        let (mut designs, mut eigen) = match self.sinks.lock().ok().and_then(|mut s| s.take()) {
            Some(s) => s,
            None => self.open(None)?,
        };
        let log_path = self.partial.join("progress.log");
        let mut log_text = String::new();
        for e in &self.entries {
            log_text.push_str(&e.line());
        }
        write_atomic(&log_path, log_text.as_bytes())?;
        let mut log = OpenOptions::new()
            .append(true)
            .open(&log_path)
            .map_err(|e| io_err(&log_path, e))?;
        let mut counts = StatusCounts::default();
        let mut eigen_rows = 0;
        for e in &self.entries {
            counts.add_all(&e.counts);
            eigen_rows += e.eigen_rows;
        }

        let mut write = |c: u64, blocks: Vec<BlockOut>| -> Result<(), RunError> {
            let mut entry = Entry {
                chunk: c,
                ..Entry::default()
            };
            for mut b in blocks {
                designs.write(&mut b.designs)?;
                eigen.write(&mut b.eigen)?;
                entry.counts.add_all(&b.counts);
                entry.eigen_rows += b.eigen_rows;
            }
            (entry.design_arrow, entry.design_csv) = designs.flush()?;
            (entry.eigen_arrow, entry.eigen_csv) = eigen.flush()?;
            log.write_all(entry.line().as_bytes())
                .map_err(|e| io_err(&log_path, e))?;
            counts.add_all(&entry.counts);
            eigen_rows += entry.eigen_rows;
            Ok(())
        };
        let first = self.resumed_chunks;
        if threads <= 1 {
            for c in first..study.chunks() {
                let blocks = self.compute_chunk(c, progress)?;
                write(c, blocks)?;
            }
        } else {
            // Write chunk k while computing chunk k + 1.
            let mut pending: Option<(u64, Vec<BlockOut>)> = None;
            for c in first..study.chunks() {
                let prev = pending.take();
                let (written, blocks) = rayon::join(
                    || prev.map_or(Ok(()), |(pc, b)| write(pc, b)),
                    || self.compute_chunk(c, progress),
                );
                written?;
                pending = Some((c, blocks?));
            }
            if let Some((pc, b)) = pending {
                write(pc, b)?;
            }
        }
        self.finish(designs, "designs")?;
        if self.files.eigen {
            self.finish(eigen, "eigenvalues")?;
        }

        let wall = clock.elapsed().as_secs_f64();
        let computed = study.designs() - self.resumed_designs;
        let manifest = Manifest {
            tool: "whipple".to_string(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            name: study.name.clone(),
            description: study.description.clone(),
            study: FileInfo::new(study.path.display().to_string(), &study.text),
            bike: FileInfo::new(study.bike_path.display().to_string(), &study.bike_text),
            designs: study.designs(),
            status: counts,
            eigenvalue_rows: eigen_rows,
            chunk: study.chunk,
            chunks: study.chunks(),
            resumed_chunks: self.resumed_chunks,
            threads,
            started: rfc3339(started),
            finished: rfc3339(SystemTime::now()),
            wall_seconds: wall,
            designs_per_second: if wall > 0.0 {
                computed as f64 / wall
            } else {
                0.0
            },
            tables: table_files(study),
            design_columns: self.designs.columns.iter().map(ColumnInfo::from).collect(),
            eigenvalue_columns: if self.files.eigen {
                self.eigen.columns.iter().map(ColumnInfo::from).collect()
            } else {
                Vec::new()
            },
        };
        let json = serde_json::to_string_pretty(&manifest).unwrap_or_default() + "\n";
        write_atomic(&self.out.join("manifest.json"), json.as_bytes())?;
        fs::remove_dir_all(&self.partial).map_err(|e| io_err(&self.partial, e))?;
        Ok(manifest)
    }

    /// Closes a table's files and moves the requested ones to the results folder.
    fn finish(&self, sinks: Sinks, table: &str) -> Result<(), RunError> {
        let formats = &self.study.formats;
        if let Some(w) = sinks.arrow {
            w.finish().map_err(RunError::Io)?;
        }
        if let Some(w) = sinks.parquet {
            let p = self.path(table, "parquet");
            let mut inner = w.into_inner().map_err(|e| io_err(&p, e))?;
            inner.flush().map_err(|e| io_err(&p, e))?;
        }
        if let Some(mut w) = sinks.csv {
            w.flush()?;
        }
        for f in Format::ALL {
            if formats.contains(&f) {
                let from = self.path(table, f.extension());
                let to = self.out.join(format!("{table}.{}", f.extension()));
                fs::rename(&from, &to).map_err(|e| io_err(&to, e))?;
            }
        }
        Ok(())
    }

    fn compute_chunk(
        &self,
        c: u64,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<BlockOut>, RunError> {
        let study = self.study;
        let range = study.chunk_range(c);
        let block = study.chunk.div_ceil(BLOCKS_PER_CHUNK).max(1);
        let starts: Vec<u64> = (range.start..range.end).step_by(block as usize).collect();
        starts
            .par_iter()
            .map(|&first| {
                let n = block.min(range.end - first);
                let out = self.compute_block(first, n);
                progress(n);
                out
            })
            .collect()
    }

    fn compute_block(&self, first: u64, n: u64) -> Result<BlockOut, RunError> {
        // Each worker reuses its rows from block to block: no fresh pages per block.
        thread_local! {
            static ROWS: std::cell::RefCell<Rows> = std::cell::RefCell::new(Rows::default());
        }
        let mut rows = ROWS.with(|r| r.take());
        rows.first = first;
        rows.params = self.study.param_count();
        rows.values.clear();
        rows.records.clear();
        rows.eigen.clear();
        let out = self.compute_rows(first, n, &mut rows);
        ROWS.with(|r| r.replace(rows));
        out
    }

    fn compute_rows(&self, first: u64, n: u64, rows: &mut Rows) -> Result<BlockOut, RunError> {
        let study = self.study;
        let mut bike = study.base.clone();
        let mut cursor = study.cursor(first);
        study.apply(&cursor, &mut bike);
        rows.values.reserve(n as usize * rows.params);
        rows.records.reserve(n as usize);
        let mut out = BlockOut::default();
        for i in 0..n {
            if i > 0 {
                study.step(&mut cursor, &mut bike);
            }
            study.values_into(&cursor, &mut rows.values);
            let r = evaluate(&bike, &study.analysis, cursor.index, &mut rows.eigen);
            out.counts.add(r.status, 1);
            rows.records.push(r);
        }
        out.eigen_rows = rows.eigen.len() as u64;
        let f = self.files;
        let bad =
            |e: arrow_schema::ArrowError| RunError::Io(format!("encoding designs {first}..: {e}"));
        if f.arrow {
            let batch = self.designs.batch(rows).map_err(bad)?;
            out.designs.encoded = Some(ipc::encode(&batch).map_err(bad)?);
            if f.parquet {
                out.designs.batch = Some(batch);
            }
            if f.eigen {
                let batch = self.eigen.batch(rows).map_err(bad)?;
                out.eigen.encoded = Some(ipc::encode(&batch).map_err(bad)?);
                if f.parquet {
                    out.eigen.batch = Some(batch);
                }
            }
        }
        if f.csv {
            self.designs.csv(rows, &mut out.designs.csv);
            if f.eigen {
                self.eigen.csv(rows, &mut out.eigen.csv);
            }
        }
        Ok(out)
    }
}
