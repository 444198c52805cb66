//! The dataset layout and shards: a run that writes its tables as parts,
//! `designs/part-<first chunk>.<ext>` (and `eigenvalues/…`), each part a fixed run of
//! [`Study::part_chunks`] chunks.
//!
//! A part is written to a temporary name beside its final one (`designs/.part-….<tag>.tmp`, which
//! dataset readers skip), finished (footers, SHA-256) and renamed into place, then logged in the
//! run's `progress.log`; from then on it is never touched again. So resuming keeps every finished
//! part and computes the rest, with no second copy of anything: the peak disk use is the final
//! size plus the parts being written.
//!
//! A shard (`--shard K/N`) computes the parts `p` with `p mod N = K` (interleaved, so shards of an
//! uneven design space take about equal time), keeps its bookkeeping in `partial/shard-K-of-N/`
//! and ends with its manifest in `shards/shard-K-of-N.json`; shards may share one results folder
//! (each holds the folder's lock shared and its own bookkeeping's exclusively) or use their own.
//! `whipple merge` ([`super::merge`]) puts them together. A run without `--shard` in the dataset
//! layout is the one shard of itself, its manifest `manifest.json`.

use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::folder::{SHARDS, complete_results};
use super::log::{PartEntry, Session, Sessions, State, files_of};
use super::shard::{Parts, Shard, part_chunks, part_count, part_designs, parts_state};
use super::sinks::{ChunkOut, Running, Sinks};
use super::{
    Options, PARTIAL, Plan, Prepared, RunError, Steps, design_table, io_err, remove_file,
    remove_outputs, remove_partial, short, write_atomic,
};
use crate::output::ipc::IpcFileWriter;
use crate::output::manifest::{self, Manifest, ManifestError, ShardInfo, StatusCounts};
use crate::output::{
    CsvFileWriter, EigenTable, Format, Layout, ParquetCompression, parquet_file_with, part_file,
    part_width,
};
use crate::study::Study;

/// The tables of a run, as named in the results folder.
const TABLES: [&str; 2] = ["designs", "eigenvalues"];

/// The temporary file of the part file `rel` (relative to the results folder) while `tag` writes
/// it: `designs/.part-00000000.parquet.<tag>.tmp`.
fn temporary(out: &Path, rel: &str, tag: &str) -> PathBuf {
    let (dir, name) = rel.rsplit_once('/').unwrap_or(("", rel));
    out.join(dir).join(format!(".{name}.{tag}.tmp"))
}

/// Whether `name` is a file whipple writes in a table's part folder (a part, or a part being
/// written).
fn is_part_file(name: &str) -> bool {
    let stem = name
        .strip_prefix('.')
        .and_then(|n| n.strip_suffix(".tmp"))
        .and_then(|n| n.rsplit_once('.').map(|(n, _)| n))
        .unwrap_or(name);
    let Some(rest) = stem.strip_prefix("part-") else {
        return false;
    };
    let Some((digits, ext)) = rest.split_once('.') else {
        return false;
    };
    !digits.is_empty()
        && digits.bytes().all(|b| b.is_ascii_digit())
        && Format::from_name(ext).is_some()
}

/// Removes whipple's part files in `out` for which `keep` is false (all of them, the temporary ones
/// too, with `|_| false`), then, with `prune`, each part folder left empty. Only a run that holds
/// the folder's lock alone prunes: a shard must never remove a folder that another shard sharing
/// it may be about to write into.
fn remove_parts(out: &Path, keep: &dyn Fn(&str) -> bool, prune: bool) -> Result<(), RunError> {
    for table in TABLES {
        let dir = out.join(table);
        let Ok(entries) = fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if is_part_file(&name) && !keep(&name) {
                remove_file(&e.path())?;
            }
        }
        if prune {
            let _ = fs::remove_dir(&dir);
        }
    }
    Ok(())
}

/// The manifests of the finished shards in `out` (`shards/shard-K-of-N.json`), with their file
/// names, in name order; an unreadable one is an error.
pub(super) fn shard_manifests(out: &Path) -> Result<Vec<(PathBuf, Manifest)>, RunError> {
    let dir = out.join(SHARDS);
    let Ok(entries) = fs::read_dir(&dir) else {
        return Ok(Vec::new());
    };
    let mut paths: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("shard-") && n.ends_with(".json"))
        })
        .collect();
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let m = manifest::read(&p).map_err(|e| match e {
                ManifestError::Read { path, err } => io_err(&path, err),
                ManifestError::Parse { err, .. } => RunError::Conflict {
                    dir: out.display().to_string(),
                    what: format!("{} is not a whipple shard manifest ({err})", p.display()),
                },
            })?;
            Ok((p, m))
        })
        .collect()
}

/// The first shard manifest (`shards/shard-K-of-M.json`) or shard bookkeeping folder
/// (`partial/shard-K-of-M/`) in `out` of a split into M ≠ `count` shards, as a path relative to
/// `out`.
fn shard_of_another_count(out: &Path, count: u64) -> Option<String> {
    let of = |name: &str| -> Option<u64> {
        let rest = name.strip_prefix("shard-")?;
        let rest = rest.strip_suffix(".json").unwrap_or(rest);
        let (k, m) = rest.split_once("-of-")?;
        k.parse::<u64>().ok()?;
        m.parse().ok()
    };
    let mut found: Vec<String> = [SHARDS, PARTIAL]
        .iter()
        .flat_map(|dir| {
            fs::read_dir(out.join(dir))
                .into_iter()
                .flatten()
                .flatten()
                .map(move |e| format!("{dir}/{}", e.file_name().to_string_lossy()))
        })
        .filter(|p| {
            let name = p.rsplit('/').next().unwrap_or("");
            of(name).is_some_and(|m| m != count)
        })
        .collect();
    found.sort();
    found.into_iter().next()
}

/// Whether `m` is of the study, bike, rider and version of `state`.
pub(super) fn same_run(m: &Manifest, state: &State) -> bool {
    m.version == state.version
        && m.study.sha256 == state.study_sha256
        && m.bike.sha256 == state.bike_sha256
        && m.rider.as_ref().map(|r| &r.sha256) == state.rider_sha256.as_ref()
}

/// [`super::prepare`] for a run in parts: the dataset layout, or a shard.
pub(super) fn prepare_parts<'s>(
    study: &'s Study,
    out: &Path,
    opts: Options,
) -> Result<Prepared<'s>, RunError> {
    super::folder::not_inside_another(out)?;
    fs::create_dir_all(out).map_err(|e| io_err(out, e))?;
    let dir = out.display().to_string();
    let lock = File::open(out).map_err(|e| io_err(out, e))?;
    let locked = match opts.shard {
        Some(_) => lock.try_lock_shared(),
        None => lock.try_lock(),
    };
    match locked {
        Ok(()) => {}
        Err(fs::TryLockError::WouldBlock) => return Err(RunError::Busy { dir }),
        Err(fs::TryLockError::Error(e)) => return Err(io_err(out, e)),
    }
    super::folder::check(out, opts.fresh)?;
    let state = parts_state(study);
    let steps = Steps::new(opts.fault);
    let book = match opts.shard {
        Some(s) => out.join(PARTIAL).join(s.name()),
        None => out.join(PARTIAL),
    };
    let parts = part_count(study);
    let mine: Vec<u64> = match opts.shard {
        Some(s) => s.parts(parts).collect(),
        None => (0..parts).collect(),
    };
    let width = part_width(study.chunks());
    if let Some(s) = opts.shard
        && let Some(other) = shard_of_another_count(out, s.count)
    {
        return Err(RunError::Foreign {
            dir,
            what: format!(
                "it holds {other}, a shard of a split into another number of shards than this                  run's {} (shard {} of {}); a rerun of one index of a Slurm array (`sbatch                  --array=3`) sees an array of one task: give the split's count with                  `--shard auto --shard-count N`, or `--shard K/N`",
                s.count, s.index, s.count
            ),
        });
    }
    if opts.fresh {
        match opts.shard {
            None => {
                remove_outputs(out)?;
                remove_parts(out, &|_| false, true)?;
                for (p, _) in shard_manifests(out)? {
                    remove_file(&p)?;
                }
                let _ = fs::remove_dir(out.join(SHARDS));
            }
            Some(s) => {
                // Its own files only, never a shared folder (another shard may write there now).
                remove_file(&out.join(s.manifest_file()))?;
                remove_partial(&book)?;
                let names: Vec<String> = mine
                    .iter()
                    .map(|&p| format!("part-{:0width$}.", p * study.part_chunks))
                    .collect();
                remove_parts(
                    out,
                    &|n| {
                        !names
                            .iter()
                            .any(|p| n.starts_with(p.as_str()) || n.starts_with(&format!(".{p}")))
                    },
                    false,
                )?;
            }
        }
    }

    // Complete results of this study (a finished run, or the shards merged)?
    if let Some(m) = complete_results(out, &state)? {
        super::folder::check_lengths(out, &m)?;
        // A run killed after its manifest, before its bookkeeping was removed.
        remove_partial(&book)?;
        return Ok(Prepared::UpToDate(Box::new(m)));
    }
    // Shards of another study, or this shard finished already.
    for (path, m) in shard_manifests(out)? {
        if !same_run(&m, &state) {
            return Err(RunError::Conflict {
                dir,
                what: format!(
                    "it holds {} of study `{}` (study sha256 {}, whipple {}), not of this study \
                     file, bike file and version (study sha256 {})",
                    path.display(),
                    m.name,
                    short(&m.study.sha256),
                    m.version,
                    short(&state.study_sha256)
                ),
            });
        }
        if let (Some(s), Some(info)) = (opts.shard, &m.shard)
            && (info.index, info.count) == (s.index, s.count)
        {
            super::folder::check_lengths(out, &m)?;
            remove_partial(&book)?;
            return Ok(Prepared::UpToDate(Box::new(m)));
        }
    }
    // The bookkeeping of other runs in this folder must be of this study too.
    let others = other_states(out, &book)?;
    if let Some((path, old)) = others.iter().find(|(_, s)| {
        s.study_sha256 != state.study_sha256
            || s.bike_sha256 != state.bike_sha256
            || s.version != state.version
    }) {
        return Err(RunError::Conflict {
            dir,
            what: format!(
                "{} is an unfinished run of another study file, bike file or version (study \
                 sha256 {}, whipple {}; this study file has {})",
                path.display(),
                short(&old.study_sha256),
                old.version,
                short(&state.study_sha256)
            ),
        });
    }

    // This run's bookkeeping.
    let state_path = book.join("state.json");
    let mut done: Vec<PartEntry> = Vec::new();
    let mut sessions = Sessions::default();
    if state_path.exists() {
        let text = super::folder::read_plain(&state_path).map_err(|e| io_err(&state_path, e))?;
        let old: Option<State> = serde_json::from_str(&text).ok();
        if old.as_ref() != Some(&state) {
            return Err(RunError::Conflict {
                dir,
                what: format!(
                    "{} is an unfinished run of another study file, bike file, version or part \
                     size; run again with --fresh to start this one",
                    book.display()
                ),
            });
        }
        if let Ok(text) = super::folder::read_plain(&book.join("progress.log")) {
            sessions = Sessions::of_log(&text);
            for line in text.split_inclusive('\n') {
                let Some(e) = line
                    .strip_suffix('\n')
                    .and_then(|l| serde_json::from_str::<PartEntry>(l).ok())
                else {
                    break;
                };
                let whole = e
                    .files
                    .iter()
                    .all(|f| fs::metadata(out.join(&f.path)).is_ok_and(|m| m.len() == f.bytes));
                if mine.contains(&e.part) && whole && !done.iter().any(|d| d.part == e.part) {
                    done.push(e);
                }
            }
        }
    } else {
        steps.next("creating partial/")?;
        fs::create_dir_all(&book).map_err(|e| io_err(&book, e))?;
        let json = serde_json::to_string_pretty(&state).unwrap_or_default();
        steps.next("writing partial/state.json")?;
        write_atomic(&state_path, json.as_bytes())?;
    }
    let book_lock = match opts.shard {
        Some(s) => {
            let l = File::open(&book).map_err(|e| io_err(&book, e))?;
            match l.try_lock() {
                Ok(()) => Some(l),
                Err(fs::TryLockError::WouldBlock) => {
                    return Err(RunError::Busy {
                        dir: format!("{dir} (shard {}/{})", s.index, s.count),
                    });
                }
                Err(fs::TryLockError::Error(e)) => return Err(io_err(&book, e)),
            }
        }
        None => None,
    };
    done.sort_by_key(|e| e.part);
    let tag = opts.shard.map_or("run".to_string(), Shard::name);
    // A part this run had begun is begun again.
    remove_parts(
        out,
        &|n| !n.ends_with(&format!(".{tag}.tmp")),
        opts.shard.is_none(),
    )?;
    let todo: Vec<u64> = mine
        .iter()
        .copied()
        .filter(|p| !done.iter().any(|d| d.part == *p))
        .collect();
    let resumed_chunks = done.iter().map(|e| e.chunks).sum();
    let resumed_designs = done.iter().map(|e| e.designs).sum();
    let plan = Plan {
        study,
        out: out.to_path_buf(),
        partial: book,
        entries: Vec::new(),
        resumed_chunks,
        resumed_designs,
        restarted: None,
        designs: design_table(study),
        eigen: EigenTable::new(&study.text),
        files: files_of(study, Layout::Dataset),
        sinks: Mutex::new(None),
        buffers: Mutex::new(Vec::new()),
        steps,
        sessions,
        invocation: Default::default(),
        parts: Some(Parts {
            shard: opts.shard,
            todo,
            done,
            tag,
            _lock: book_lock,
        }),
        _lock: lock,
    };
    Ok(Prepared::Ready(Box::new(plan)))
}

/// The `state.json` of every unfinished run in `out` but the one in `book`.
fn other_states(out: &Path, book: &Path) -> Result<Vec<(PathBuf, State)>, RunError> {
    let partial = out.join(PARTIAL);
    let mut paths = vec![partial.join("state.json")];
    if let Ok(entries) = fs::read_dir(&partial) {
        let mut shards: Vec<PathBuf> = entries
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().starts_with("shard-"))
            .map(|e| e.path().join("state.json"))
            .collect();
        shards.sort();
        paths.extend(shards);
    }
    let mut out = Vec::new();
    for p in paths {
        if p.parent() == Some(book) || !p.exists() {
            continue;
        }
        let text = super::folder::read_plain(&p).map_err(|e| io_err(&p, e))?;
        if let Ok(s) = serde_json::from_str::<State>(&text) {
            out.push((p, s));
        }
    }
    Ok(out)
}

impl Plan<'_> {
    /// The designs a run in parts computes in all (its shard's, or every one).
    pub(super) fn designs_of_parts(&self) -> u64 {
        self.parts.as_ref().map_or(0, |p| {
            p.todo
                .iter()
                .map(|&q| {
                    let d = part_designs(self.study, q);
                    d.end - d.start
                })
                .sum::<u64>()
                + p.done.iter().map(|e| e.designs).sum::<u64>()
        })
    }

    /// The chunks a run in parts computes in all (its shard's, or every one).
    pub(super) fn chunks_of_parts(&self) -> u64 {
        self.parts.as_ref().map_or(0, |p| {
            p.todo
                .iter()
                .map(|&q| part_chunks(self.study, q).count() as u64)
                .sum::<u64>()
                + p.done.iter().map(|e| e.chunks).sum::<u64>()
        })
    }

    /// [`Plan::execute_until`] for a run in parts.
    pub(super) fn execute_parts(
        self,
        progress: &(dyn Fn(u64) + Sync),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<Manifest, RunError> {
        let clock = Session::start();
        let study = self.study;
        let Some(parts) = self.parts.as_ref() else {
            unreachable!("execute_parts is called for a run in parts");
        };
        let log_path = self.partial.join("progress.log");
        let kept: String = parts.done.iter().map(PartEntry::line).collect();
        self.steps.next("writing partial/progress.log")?;
        write_atomic(&log_path, kept.as_bytes())?;
        let mut log = OpenOptions::new()
            .append(true)
            .open(&log_path)
            .map_err(|e| io_err(&log_path, e))?;
        for (table, asked) in TABLES.into_iter().zip([true, self.files.eigen]) {
            if asked {
                let d = self.out.join(table);
                fs::create_dir_all(&d).map_err(|e| io_err(&d, e))?;
            }
        }
        let total = self.chunks_of_parts();
        let mut done = parts.done.clone();
        for &p in &parts.todo {
            let range = part_chunks(study, p);
            self.steps.next("opening a part's files")?;
            let (mut designs, mut eigen) = self.open_part(p, &parts.tag)?;
            let mut encoders = (designs.encoder.take(), eigen.encoder.take());
            let mut counts = StatusCounts::default();
            let mut eigen_rows = 0;
            let mut write = |_: u64, chunk: ChunkOut| -> Result<(), RunError> {
                self.steps.next("writing a chunk's tables")?;
                self.write_chunk(
                    chunk,
                    &mut designs,
                    &mut eigen,
                    &mut counts,
                    &mut eigen_rows,
                )?;
                designs.flush()?;
                eigen.flush()?;
                Ok(())
            };
            let stopped =
                self.pipeline(range.clone(), progress, stop, &mut encoders, &mut write)?;
            if stopped.is_some() {
                let chunks = done.iter().map(|e| e.chunks).sum();
                let designs = done.iter().map(|e| e.designs).sum();
                return Err(self.stopped(chunks, total, designs));
            }
            designs.encoder = encoders.0;
            eigen.encoder = encoders.1;
            let mut files = self.finish(designs)?;
            if self.files.eigen {
                files.extend(self.finish(eigen)?);
            }
            self.steps.next("moving a part into place")?;
            for f in &files {
                let to = self.out.join(&f.path);
                fs::rename(temporary(&self.out, &f.path, &parts.tag), &to)
                    .map_err(|e| io_err(&to, e))?;
            }
            let d = part_designs(study, p);
            let entry = PartEntry {
                part: p,
                first_chunk: range.start,
                chunks: range.end - range.start,
                designs: d.end - d.start,
                files,
                status: counts,
                eigenvalue_rows: eigen_rows,
                time: clock.time(self.sessions.count),
            };
            self.steps.next("writing a line of partial/progress.log")?;
            log.write_all(entry.line().as_bytes())
                .map_err(|e| io_err(&log_path, e))?;
            done.push(entry);
        }
        done.sort_by_key(|e| e.part);
        let mut counts = StatusCounts::default();
        let mut eigen_rows = 0;
        for e in &done {
            counts.add_all(&e.status);
            eigen_rows += e.eigenvalue_rows;
        }
        let files = super::join::ordered(done.iter().flat_map(|e| e.files.clone()).collect());
        let tables = files.iter().map(|f| f.path.clone()).collect();
        let mut m = self.manifest(&clock, counts, eigen_rows, tables, files);
        m.layout = Layout::Dataset.name().to_string();
        let json = |m: &Manifest| serde_json::to_string_pretty(m).unwrap_or_default() + "\n";
        match parts.shard {
            Some(s) => {
                m.shard = Some(ShardInfo {
                    index: s.index,
                    count: s.count,
                    parts: done.iter().map(|e| e.part).collect(),
                });
                let dir = self.out.join(SHARDS);
                fs::create_dir_all(&dir).map_err(|e| io_err(&dir, e))?;
                self.steps.next("writing the shard's manifest")?;
                write_atomic(&self.out.join(s.manifest_file()), json(&m).as_bytes())?;
                self.steps.next("removing the shard's partial/ folder")?;
                // Its own folder; `partial/` itself is shared (`whipple merge` removes it).
                remove_partial(&self.partial)?;
            }
            None => {
                self.steps.next("writing manifest.json")?;
                write_atomic(&self.out.join("manifest.json"), json(&m).as_bytes())?;
                self.steps.next("removing partial/")?;
                remove_partial(&self.partial)?;
            }
        }
        Ok(m)
    }

    /// Opens the files of part `p` at their temporary names (tagged `tag`), with their running
    /// SHA-256 named by their final names.
    fn open_part(&self, p: u64, tag: &str) -> Result<(Sinks, Sinks), RunError> {
        let study = self.study;
        let width = part_width(study.chunks());
        let first = p * study.part_chunks;
        let mut tables = Vec::new();
        for (table, schema, header, asked) in [
            (
                "designs",
                &self.designs.schema,
                self.designs.csv_header(),
                true,
            ),
            (
                "eigenvalues",
                &self.eigen.schema,
                self.eigen.csv_header(),
                self.files.eigen,
            ),
        ] {
            let mut s = Sinks::default();
            if !asked {
                tables.push(s);
                continue;
            }
            for f in Format::ALL {
                let wanted = match f {
                    Format::Arrow => self.files.arrow,
                    Format::Csv => self.files.csv,
                    Format::Parquet => self.files.parquet,
                };
                if !wanted {
                    continue;
                }
                let rel = part_file(table, first, width, f);
                let path = temporary(&self.out, &rel, tag);
                match f {
                    Format::Arrow => s.arrow = Some(IpcFileWriter::create(&path, schema)?),
                    Format::Csv => s.csv = Some(CsvFileWriter::create(path.clone(), &header)?),
                    Format::Parquet => {
                        let (w, e) = parquet_file_with(&path, schema, ParquetCompression::Zstd)?;
                        s.parquet = Some(w);
                        s.encoder = Some(e);
                    }
                }
                s.digests.push((rel, Running::open(path, 0)?));
            }
            tables.push(s);
        }
        let eigen = tables.pop().unwrap_or_default();
        let designs = tables.pop().unwrap_or_default();
        Ok((designs, eigen))
    }
}
