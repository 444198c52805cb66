//! Before a run: the results folder's lock, what it already holds (complete results, an interrupted
//! run of this or another study), and where to start.

use std::fs::{self, File};
use std::path::Path;
use std::sync::Mutex;

use super::folder::{complete_results, read_plain};
use super::log::{Entry, Sessions, State, files_of, state_of};
use super::{
    Options, PARTIAL, Plan, Prepared, RunError, Steps, design_table, io_err, owned_files,
    remove_outputs, remove_partial, short, write_atomic,
};
use crate::output::manifest::Manifest;
use crate::output::{EigenTable, Layout};
use crate::study::Study;

/// Checks the results folder `out` for `study`, takes its lock, and finds where to start.
///
/// # Errors
///
/// I/O errors; [`RunError::Conflict`] when the folder holds results of another study, bike or tool
/// version (or tables without a manifest) and `opts.fresh` is not set; [`RunError::Busy`] when
/// another run holds the lock.
pub fn prepare<'s>(study: &'s Study, out: &Path, opts: Options) -> Result<Prepared<'s>, RunError> {
    if opts.shard.is_some() || study.layout == Layout::Dataset {
        return super::parts::prepare_parts(study, out, opts);
    }
    super::folder::not_inside_another(out)?;
    fs::create_dir_all(out).map_err(|e| io_err(out, e))?;
    let dir = out.display().to_string();
    let lock = File::open(out).map_err(|e| io_err(out, e))?;
    match lock.try_lock() {
        Ok(()) => {}
        Err(fs::TryLockError::WouldBlock) => return Err(RunError::Busy { dir }),
        Err(fs::TryLockError::Error(e)) => return Err(io_err(out, e)),
    }
    super::folder::check(out, opts.fresh)?;
    let state = state_of(study);
    let steps = Steps::new(opts.fault);
    if opts.fresh {
        remove_outputs(out)?;
    }
    let partial = out.join(PARTIAL);

    // Completed results?
    if let Some(m) = complete_results(out, &state)? {
        if m.tables.iter().all(|t| out.join(t).exists()) {
            // Every table as long as the manifest says (cheap; `--verify` reads them all).
            super::folder::check_lengths(out, &m)?;
            // A run killed after its manifest was moved, before `partial/` was removed.
            if partial.exists() {
                remove_partial(&partial)?;
            }
            return Ok(Prepared::UpToDate(Box::new(m)));
        }
        // A table of this very study was removed: compute everything again.
        remove_outputs(out)?;
    }

    // Shards waiting to be merged are not this run's to replace.
    let shards = super::parts::shard_manifests(out)?;
    if !shards.is_empty() && !opts.fresh {
        return Err(RunError::Conflict {
            dir,
            what: format!(
                "it holds {} shards ({}, …) not yet merged: put them together with `whipple merge \
                 {}`",
                shards.len(),
                shards[0].0.display(),
                out.display()
            ),
        });
    }
    let state_path = partial.join("state.json");
    let mut entries = Vec::new();
    let mut sessions = Sessions::default();
    if state_path.exists() {
        let text = read_plain(&state_path).map_err(|e| io_err(&state_path, e))?;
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
        // Interrupted while finishing, after the manifest was written: only the moves are left.
        if let Some(m) = finished(out, &partial) {
            super::execute::move_out(out, &partial, &m.tables, &steps)?;
            return Ok(Prepared::Completed(Box::new(m)));
        }
        stray_best(out)?;
        let log = partial.join("progress.log");
        if let Ok(text) = read_plain(&log) {
            sessions = Sessions::of_log(&text);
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
            // A run killed before it wrote state.json leaves `partial/` empty or with part of
            // `state.json.tmp`, and no work: start again. Anything else is not a run's.
            let strays = fs::read_dir(&partial)
                .map_err(|e| io_err(&partial, e))?
                .filter_map(Result::ok)
                .any(|e| e.file_name() != "state.json.tmp");
            if strays && !opts.fresh {
                return Err(RunError::Conflict {
                    dir,
                    what: "it holds a partial/ folder without state.json".to_string(),
                });
            }
            super::remove_file(&partial.join("state.json.tmp"))?;
        }
        stray_best(out)?;
        steps.next("creating partial/")?;
        fs::create_dir_all(&partial).map_err(|e| io_err(&partial, e))?;
        let json = serde_json::to_string_pretty(&state).unwrap_or_default();
        steps.next("writing partial/state.json")?;
        write_atomic(&state_path, json.as_bytes())?;
    }

    let files = files_of(study, Layout::Files);
    let mut plan = Plan {
        study,
        out: out.to_path_buf(),
        partial,
        entries: Vec::new(),
        resumed_chunks: 0,
        resumed_designs: 0,
        restarted: None,
        designs: design_table(study),
        eigen: EigenTable::new(&study.text),
        files,
        sinks: Mutex::new(None),
        buffers: Mutex::new(Vec::new()),
        steps,
        sessions,
        invocation: Default::default(),
        parts: None,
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
            plan.restarted = Some(crate::doc::error_chain(&e));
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

/// The manifest that a run wrote in `partial/` once its tables were finished, if it is there and each
/// of its tables is either still in `partial/` or already moved.
fn finished(out: &Path, partial: &Path) -> Option<Manifest> {
    let m = crate::output::manifest::read(&partial.join("manifest.json")).ok()?;
    m.tables
        .iter()
        .all(|t| partial.join(t).exists() || out.join(t).exists())
        .then_some(m)
}

/// A `best/` folder in a results folder whose run is still to come is not whipple's (its own is
/// moved there only at the end of a run): refused before anything is computed, since the run could
/// not move its best designs there, and left as it is.
fn stray_best(out: &Path) -> Result<(), RunError> {
    let best = out.join(super::folder::BEST);
    let Ok(entries) = fs::read_dir(&best) else {
        return Ok(());
    };
    let mut names: Vec<String> = entries
        .flatten()
        .map(|e| {
            let slash = if e.path().is_dir() { "/" } else { "" };
            format!("{}{slash}", e.file_name().to_string_lossy())
        })
        .collect();
    if names.is_empty() && fs::remove_dir(&best).is_ok() {
        return Ok(());
    }
    names.sort();
    let shown = names.iter().take(5).cloned().collect::<Vec<_>>().join(", ");
    let more = if names.len() > 5 { ", …" } else { "" };
    Err(RunError::StrayBest {
        dir: out.display().to_string(),
        files: format!("{shown}{more}"),
    })
}
