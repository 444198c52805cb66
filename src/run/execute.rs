//! Running a plan: the chunks computed in parallel on the current rayon pool and appended in index
//! order, the tables finished, the manifest written in `partial/`, then all moved out of it.

use std::fs::{self, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use rayon::prelude::*;

use super::log::{Entry, Session};
use super::sinks::{BlockOut, ChunkOut, Sinks};
use super::{
    BLOCKS_PER_CHUNK, Plan, RunError, Steps, evaluate_design, io_err, remove_partial, table_files,
    write_atomic,
};
use crate::output::manifest::{
    ColumnInfo, FileInfo, Manifest, PilotInfo, SearchSummary, StatusCounts, TableFile, rfc3339,
};
use crate::output::{Layout, ParquetEncoder, RowGroup, Rows, ipc};

impl Plan<'_> {
    /// The results folder.
    pub fn out(&self) -> &Path {
        &self.out
    }

    pub(super) fn path(&self, table: &str, ext: &str) -> PathBuf {
        self.partial.join(format!("{table}.{ext}"))
    }

    /// Computes the chunks left on the current rayon pool, finishes the tables and writes the
    /// manifest. `progress` is called with the number of designs just finished.
    ///
    /// # Errors
    ///
    /// I/O errors.
    pub fn execute(self, progress: &(dyn Fn(u64) + Sync)) -> Result<Manifest, RunError> {
        self.execute_until(progress, &|| false)
    }

    /// [`Plan::execute`], stopping once `stop` returns true (a signal): the chunk being written is
    /// completed and logged, then the run ends with [`RunError::Stopped`], resumable.
    ///
    /// # Errors
    ///
    /// I/O errors; [`RunError::Stopped`].
    pub fn execute_until(
        self,
        progress: &(dyn Fn(u64) + Sync),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<Manifest, RunError> {
        if self.parts.is_some() {
            return self.execute_parts(progress, stop);
        }
        let clock = Session::start();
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
        self.steps.next("writing partial/progress.log")?;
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

        // The Parquet encoders go with the workers, the files stay with the writer.
        let mut encoders = (designs.encoder.take(), eigen.encoder.take());
        let mut write = |c: u64, chunk: ChunkOut| -> Result<(), RunError> {
            let mut entry = Entry {
                chunk: c,
                ..Entry::default()
            };
            // Removed under the run (`rm -rf` of --out): the files it writes are gone with it.
            if !self.partial.is_dir() {
                return Err(RunError::Vanished {
                    partial: self.partial.display().to_string(),
                });
            }
            self.steps.next("writing a chunk's tables")?;
            self.write_chunk(
                chunk,
                &mut designs,
                &mut eigen,
                &mut entry.counts,
                &mut entry.eigen_rows,
            )?;
            (entry.design_arrow, entry.design_csv) = designs.flush()?;
            (entry.eigen_arrow, entry.eigen_csv) = eigen.flush()?;
            entry.design_arrow_sha = designs.digest_of("arrow");
            entry.design_csv_sha = designs.digest_of("csv");
            entry.eigen_arrow_sha = eigen.digest_of("arrow");
            entry.eigen_csv_sha = eigen.digest_of("csv");
            entry.time = clock.time(self.sessions.count);
            self.steps.next("writing a line of partial/progress.log")?;
            log.write_all(entry.line().as_bytes())
                .map_err(|e| io_err(&log_path, e))?;
            counts.add_all(&entry.counts);
            eigen_rows += entry.eigen_rows;
            Ok(())
        };
        let first = self.resumed_chunks;
        if let Some(c) = self.pipeline(
            first..study.chunks(),
            progress,
            stop,
            &mut encoders,
            &mut write,
        )? {
            return Err(self.stopped(c, study.chunks(), c * study.chunk));
        }
        designs.encoder = encoders.0;
        eigen.encoder = encoders.1;
        // Every chunk is complete: from here on, a failure keeps them for the next run.
        let unfinished = |err| RunError::Finishing {
            partial: self.partial.display().to_string(),
            err: Box::new(err),
        };
        if stop() {
            return Err(stopped_finishing(&self.partial, "closing the tables"));
        }
        let mut digests = self.finish(designs).map_err(unfinished)?;
        if self.files.eigen {
            digests.extend(self.finish(eigen).map_err(unfinished)?);
        }
        let searches = if study.searches.is_empty() {
            Vec::new()
        } else {
            self.steps
                .next("searching from the best designs")
                .map_err(unfinished)?;
            let (files, summaries) = self.search(stop).map_err(|e| match e {
                e @ RunError::StoppedFinishing { .. } => e,
                e => unfinished(e),
            })?;
            digests.extend(files);
            summaries
        };
        let (tables, table_checks) = checked_tables(study, &digests);
        let mut manifest = self.manifest(&clock, counts, eigen_rows, tables, table_checks);
        manifest.searches = searches;
        let json = serde_json::to_string_pretty(&manifest).unwrap_or_default() + "\n";
        // The manifest goes in `partial/` first: once it is there, the run is complete and a rerun
        // only moves the files.
        self.steps
            .next("writing partial/manifest.json")
            .map_err(unfinished)?;
        write_atomic(&self.partial.join("manifest.json"), json.as_bytes()).map_err(unfinished)?;
        move_out(&self.out, &self.partial, &manifest.tables, &self.steps).map_err(unfinished)?;
        Ok(manifest)
    }

    /// The error of a run stopped (by a signal) before chunk `c` of `of`, with `designs` complete.
    pub(super) fn stopped(&self, c: u64, of: u64, designs: u64) -> RunError {
        let study = self.study;
        RunError::Stopped {
            chunks: c,
            of,
            designs: designs.min(study.designs()),
            of_designs: study.designs(),
            partial: self.partial.display().to_string(),
        }
    }

    /// Appends a computed chunk's blocks and row groups to the tables' files, counting its designs
    /// by status and its eigenvalue rows.
    pub(super) fn write_chunk(
        &self,
        chunk: ChunkOut,
        designs: &mut Sinks,
        eigen: &mut Sinks,
        counts: &mut StatusCounts,
        eigen_rows: &mut u64,
    ) -> Result<(), RunError> {
        for mut b in chunk.blocks {
            designs.write(&mut b.designs)?;
            eigen.write(&mut b.eigen)?;
            self.recycle(std::mem::take(&mut b.designs.csv));
            self.recycle(std::mem::take(&mut b.eigen.csv));
            counts.add_all(&b.counts);
            *eigen_rows += b.eigen_rows;
        }
        designs.write_parquet(chunk.design_groups)?;
        eigen.write_parquet(chunk.eigen_groups)
    }

    /// Computes the chunks of `range` on the current rayon pool and gives each to `write`, in
    /// order (chunk k written while chunk k + 1 is computed); `Some(c)` when `stop` asked to stop
    /// before chunk `c` (the chunks before it are written).
    pub(super) fn pipeline(
        &self,
        range: std::ops::Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
        stop: &(dyn Fn() -> bool + Sync),
        encoders: &mut (Option<ParquetEncoder>, Option<ParquetEncoder>),
        write: &mut (dyn FnMut(u64, ChunkOut) -> Result<(), RunError> + Send),
    ) -> Result<Option<u64>, RunError> {
        if rayon::current_num_threads() <= 1 {
            for c in range {
                if stop() {
                    return Ok(Some(c));
                }
                let chunk = self.compute_chunk(c, progress, encoders)?;
                write(c, chunk)?;
            }
            return Ok(None);
        }
        // Write chunk k while computing chunk k + 1.
        let mut pending: Option<(u64, ChunkOut)> = None;
        for c in range {
            if stop() {
                if let Some((pc, b)) = pending.take() {
                    write(pc, b)?;
                }
                return Ok(Some(c));
            }
            let prev = pending.take();
            let (written, chunk) = rayon::join(
                || prev.map_or(Ok(()), |(pc, b)| write(pc, b)),
                || self.compute_chunk(c, progress, encoders),
            );
            written?;
            pending = Some((c, chunk?));
        }
        if let Some((pc, b)) = pending {
            write(pc, b)?;
        }
        Ok(None)
    }

    /// The manifest of this run (or shard), as far as the run knows it: everything but the
    /// searches.
    pub(super) fn manifest(
        &self,
        clock: &Session,
        counts: StatusCounts,
        eigen_rows: u64,
        tables: Vec<String>,
        table_files: Vec<TableFile>,
    ) -> Manifest {
        let study = self.study;
        let wall = clock.wall();
        let now = clock.time(self.sessions.count);
        let computed = study.designs() - self.resumed_designs;
        Manifest {
            tool: "whipple".to_string(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            name: study.name.clone(),
            description: study.description.clone(),
            study: FileInfo::new(study.path.display().to_string(), &study.text),
            bike: FileInfo::new(study.bike_path.display().to_string(), &study.bike_text),
            rider: study
                .rider
                .as_ref()
                .map(|r| FileInfo::new(r.path.display().to_string(), &r.text)),
            designs: counts.total(),
            status: counts,
            eigenvalue_rows: eigen_rows,
            chunk: study.chunk,
            chunks: study.chunks(),
            resumed_chunks: self.resumed_chunks,
            threads: rayon::current_num_threads(),
            started: rfc3339(clock.started),
            finished: rfc3339(SystemTime::now()),
            wall_seconds: wall,
            designs_per_second: if wall > 0.0 {
                computed as f64 / wall
            } else {
                0.0
            },
            tables,
            design_columns: self.designs.columns.iter().map(ColumnInfo::from).collect(),
            eigenvalue_columns: if self.files.eigen {
                self.eigen.columns.iter().map(ColumnInfo::from).collect()
            } else {
                Vec::new()
            },
            table_files,
            searches: Vec::new(),
            layout: study.layout.name().to_string(),
            part_chunks: (study.layout == Layout::Dataset || self.parts.is_some())
                .then_some(study.part_chunks),
            shard: None,
            pilot: study.pilot_of().map(|of| PilotInfo {
                designs: study.designs(),
                of,
            }),
            command: self.invocation.command.clone(),
            git_commit: crate::output::manifest::GIT_COMMIT.map(String::from),
            host: self.invocation.host.clone(),
            sessions: self.sessions.count + 1,
            total_wall_seconds: self.sessions.wall_seconds + now.wall_seconds,
            cpu_seconds: self.sessions.cpu_seconds + now.cpu_seconds,
            shards: Vec::new(),
        }
    }

    /// The study's searches, from the finished designs table in `partial/` (Arrow when there is
    /// one, else CSV), written there.
    fn search(
        &self,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<(Vec<TableFile>, Vec<SearchSummary>), RunError> {
        run_searches(self.study, &self.partial, stop)
    }

    /// Closes a table's files (their footers), in `partial/`; their lengths and SHA-256.
    pub(super) fn finish(&self, sinks: Sinks) -> Result<Vec<TableFile>, RunError> {
        self.steps.next("writing the footers of a table")?;
        if let Some(w) = sinks.arrow {
            w.finish()?;
        }
        if let (Some(w), Some(encoder)) = (sinks.parquet, sinks.encoder) {
            w.finish(encoder)?;
        }
        if let Some(mut w) = sinks.csv {
            w.flush()?;
        }
        sinks
            .digests
            .into_iter()
            .map(|(name, d)| d.finish(name))
            .collect()
    }

    /// Computes chunk `c`: its blocks in parallel, then its Parquet row groups, the columns in
    /// parallel.
    fn compute_chunk(
        &self,
        c: u64,
        progress: &(dyn Fn(u64) + Sync),
        encoders: &mut (Option<ParquetEncoder>, Option<ParquetEncoder>),
    ) -> Result<ChunkOut, RunError> {
        let study = self.study;
        let range = study.chunk_range(c);
        let block = study.chunk.div_ceil(BLOCKS_PER_CHUNK).max(1);
        let starts: Vec<u64> = (range.start..range.end).step_by(block as usize).collect();
        let mut blocks: Vec<BlockOut> = starts
            .par_iter()
            .map(|&first| {
                let n = block.min(range.end - first);
                let out = self.compute_block(first, n);
                progress(n);
                out
            })
            .collect::<Result<_, _>>()?;
        let encode = |encoder: &mut Option<ParquetEncoder>,
                      batches: Vec<&arrow_array::RecordBatch>|
         -> Result<Vec<RowGroup>, RunError> {
            match encoder {
                Some(e) => e.encode(&batches).map_err(|err| RunError::Parquet { err }),
                None => Ok(Vec::new()),
            }
        };
        let (design_groups, eigen_groups) = {
            let (d, e) = encoders;
            let designs = blocks
                .iter()
                .filter_map(|b| b.designs.batch.as_ref())
                .collect();
            let eigen = blocks
                .iter()
                .filter_map(|b| b.eigen.batch.as_ref())
                .collect();
            rayon::join(|| encode(d, designs), || encode(e, eigen))
        };
        // The batches are encoded: only their IPC bytes and CSV text go on to the writer.
        for b in &mut blocks {
            b.designs.batch = None;
            b.eigen.batch = None;
        }
        Ok(ChunkOut {
            blocks,
            design_groups: design_groups?,
            eigen_groups: eigen_groups?,
        })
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
        rows.extra.clear();
        rows.eigen.clear();
        rows.indices.clear();
        let out = self.compute_rows(first, n, &mut rows);
        ROWS.with(|r| r.replace(rows));
        out
    }

    fn compute_rows(&self, first: u64, n: u64, rows: &mut Rows) -> Result<BlockOut, RunError> {
        let study = self.study;
        let mut bike = study.base.clone();
        let pilot = study.pilot_of().is_some();
        let mut cursor = study.cursor(study.index_of(first));
        study.apply(&cursor, &mut bike);
        rows.values.reserve(n as usize * rows.params);
        rows.records.reserve(n as usize);
        let mut out = BlockOut::default();
        for i in 0..n {
            if i > 0 && pilot {
                // A pilot's designs are spread out: each decoded from its index.
                bike.clone_from(&study.base);
                cursor = study.cursor(study.index_of(first + i));
                study.apply(&cursor, &mut bike);
            } else if i > 0 {
                study.step(&mut cursor, &mut bike);
            }
            if pilot {
                rows.indices.push(cursor.index);
            }
            let at = rows.values.len();
            study.values_into(&cursor, &mut rows.values);
            let values = &rows.values[at..];
            let r = evaluate_design(
                study,
                &study.analysis,
                &bike,
                values,
                cursor.index,
                &mut rows.eigen,
                Some(&mut rows.extra),
            );
            out.counts.add_record(&r);
            rows.records.push(r);
        }
        out.eigen_rows = rows.eigen.len() as u64;
        let f = self.files;
        let bad = |err| RunError::Encode { first, err };
        if f.arrow || f.parquet {
            let batch = self.designs.batch(rows).map_err(bad)?;
            if f.arrow {
                out.designs.encoded = Some(ipc::encode(&batch).map_err(bad)?);
            }
            if f.parquet {
                out.designs.batch = Some(batch);
            }
            if f.eigen {
                let batch = self.eigen.batch(rows).map_err(bad)?;
                if f.arrow {
                    out.eigen.encoded = Some(ipc::encode(&batch).map_err(bad)?);
                }
                if f.parquet {
                    out.eigen.batch = Some(batch);
                }
            }
        }
        if f.csv {
            out.designs.csv = self.buffer();
            self.designs.csv(rows, &mut out.designs.csv);
            if f.eigen {
                out.eigen.csv = self.buffer();
                self.eigen.csv(rows, &mut out.eigen.csv);
            }
        }
        Ok(out)
    }

    /// An empty CSV buffer, one written out before if there is one.
    fn buffer(&self) -> Vec<u8> {
        self.buffers
            .lock()
            .ok()
            .and_then(|mut b| b.pop())
            .unwrap_or_default()
    }

    /// Keeps a written-out CSV buffer for the next blocks: at most as many as one chunk holds, so
    /// that no more than three chunks' worth are ever allocated.
    fn recycle(&self, mut buffer: Vec<u8>) {
        if buffer.capacity() == 0 {
            return;
        }
        buffer.clear();
        if let Ok(mut b) = self.buffers.lock()
            && b.len() < 2 * BLOCKS_PER_CHUNK as usize
        {
            b.push(buffer);
        }
    }
}

/// The tables of a finished `files`-layout run of `study` and, from the `digests` of the files it
/// wrote, each one's length and SHA-256 in the order of the tables (not the Arrow copies that only
/// `partial/` holds, for Parquet), then the searches' best designs (so that a rerun and --verify
/// check them too).
pub(super) fn checked_tables(
    study: &crate::study::Study,
    digests: &[TableFile],
) -> (Vec<String>, Vec<TableFile>) {
    let tables = table_files(study);
    let mut checks: Vec<TableFile> = tables
        .iter()
        .filter_map(|t| digests.iter().find(|d| &d.path == t).cloned())
        .collect();
    let best = format!("{}/", super::folder::BEST);
    checks.extend(
        digests
            .iter()
            .filter(|d| d.path.starts_with(&best))
            .cloned(),
    );
    (tables, checks)
}

/// The searches of `study` from its finished designs table in `partial` (Arrow when there is one,
/// else CSV), written there: the files written and the manifest's summaries.
pub(super) fn run_searches(
    study: &crate::study::Study,
    partial: &Path,
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<(Vec<TableFile>, Vec<SearchSummary>), RunError> {
    let arrow = partial.join("designs.arrow");
    let table = if arrow.exists() {
        arrow
    } else {
        partial.join("designs.csv")
    };
    let mut outcomes = Vec::with_capacity(study.searches.len());
    for (k, spec) in study.searches.iter().enumerate() {
        // The best analysed designs: an excluded or invalid design has derived values in the
        // table but is never a start, nor is one without the margin `min_stability` (looked for
        // among eight times as many of the best).
        let candidates = super::search::best_designs(&table, spec, spec.starts.saturating_mul(8))?;
        let candidates: Vec<u64> = candidates.into_iter().map(|(i, _)| i).collect();
        let starts = super::search::feasible_starts(study, spec, &candidates, spec.starts as usize);
        let outcome = super::search::search_until(study, k, &starts, stop);
        if stop() {
            return Err(stopped_finishing(partial, "searching"));
        }
        outcomes.push(outcome);
    }
    super::search_out::write(study, &outcomes, partial)
}

/// The error of a run stopped by a signal while `phase`, after every chunk was complete.
pub(super) fn stopped_finishing(partial: &Path, phase: &'static str) -> RunError {
    RunError::StoppedFinishing {
        phase,
        partial: partial.display().to_string(),
    }
}

/// The last steps of a run whose tables and manifest are complete in `partial/`: each table that is
/// still there moves to the results folder, then the manifest, then `partial/` is removed. Each step
/// can be interrupted and the whole done again.
pub(super) fn move_out(
    out: &Path,
    partial: &Path,
    tables: &[String],
    steps: &Steps,
) -> Result<(), RunError> {
    let best = partial.join(super::folder::BEST);
    if best.exists() {
        let to = out.join(super::folder::BEST);
        steps.next("moving the best designs out of partial/")?;
        fs::rename(&best, &to).map_err(|e| io_err(&to, e))?;
    }
    for t in tables.iter().map(String::as_str).chain(["manifest.json"]) {
        let from = partial.join(t);
        if t == "manifest.json" || from.exists() {
            let to = out.join(t);
            steps.next("moving a file out of partial/")?;
            fs::rename(&from, &to).map_err(|e| io_err(&to, e))?;
        }
    }
    steps.next("removing partial/")?;
    remove_partial(partial)
}
