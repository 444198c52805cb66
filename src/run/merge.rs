//! `whipple merge OUT DIR...`: the shards of a study (`whipple run --shard K/N`) put together.
//!
//! Every shard manifest (`shards/shard-K-of-N.json`) found in the folders given is read; they must
//! be of one study, bike and rider text (SHA-256), version, chunk and part size, and cover every
//! part of the study exactly once (what is missing or given twice is named). Each part's files must
//! be there with their recorded lengths. Then, in the dataset layout, the parts that are not in
//! `OUT` already are copied there (a hard link where the disk allows) and `manifest.json` is
//! written; in the `files` layout the single tables are written in `OUT/partial/` from the parts —
//! the Arrow messages and CSV rows byte for byte, Parquet re-encoded from the rows (its row groups
//! are a function of the row sequence) — so they are byte-identical to a one-machine run's, the
//! study's searches run on them, and they move into place as a run's do (the manifest last); the
//! parts and shard manifests inside `OUT` are removed after.

use std::collections::BTreeMap;
use std::fs::{self, File};
use std::path::{Path, PathBuf};

use super::execute::{checked_tables, move_out, run_searches};
use super::folder::SHARDS;
use super::join::{bring, join_table, ordered};
use super::log::Session;
use super::merge_error::MergeError;
use super::parts::{same_run, shard_manifests};
use super::shard::{part_count, part_designs, parts_state};
use super::{
    Invocation, PARTIAL, RunError, Steps, design_table, io_err, remove_file, write_atomic,
};
use crate::output::manifest::{
    Manifest, ShardSummary, StatusCounts, TableFile, rfc3339, sha256_reader,
};
use crate::output::{EigenTable, Format, Layout, part_file, part_width};
use crate::study::Study;
use rayon::prelude::*;

/// What [`merge`] did.
#[derive(Debug)]
pub enum Merged {
    /// `OUT` held the merged results of this run already.
    UpToDate(Box<Manifest>),
    /// The shards were merged: the manifest written.
    Merged(Box<Manifest>),
}

/// A shard manifest and where it was read.
struct Found {
    dir: PathBuf,
    path: PathBuf,
    m: Manifest,
}

/// Merges the shards in `dirs` (`out` itself when empty) into `out`; see the module documentation.
///
/// # Errors
///
/// [`MergeError`]: no shards, shards of different runs, parts missing or duplicated, a part file
/// missing or of another length, a results folder holding other results, I/O.
pub fn merge(out: &Path, dirs: &[PathBuf], invocation: &Invocation) -> Result<Merged, MergeError> {
    merge_until(out, dirs, invocation, &|| false)
}

/// [`merge`], ending at the next safe point once `stop` returns true (a signal): before each
/// table is joined, and in the searches. The shards are untouched; a rerun merges again.
///
/// # Errors
///
/// As [`merge`]; [`MergeError::Stopped`].
pub fn merge_until(
    out: &Path,
    dirs: &[PathBuf],
    invocation: &Invocation,
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<Merged, MergeError> {
    let clock = Session::start();
    if out.exists() && !out.is_dir() {
        return Err(MergeError::Folder {
            dir: out.display().to_string(),
            what: "it is a file; the output of `merge` must be a folder".to_string(),
        });
    }
    if let Some(d) = dirs.iter().find(|d| !d.is_dir()) {
        return Err(MergeError::NoShards {
            dir: d.display().to_string(),
            unfinished: " (it is not a folder)".to_string(),
        });
    }
    super::folder::not_inside_another(out)?;
    fs::create_dir_all(out).map_err(|e| io_err(out, e))?;
    super::folder::check(out, false)?;
    for d in dirs {
        super::folder::check(d, false)?;
    }
    let lock = File::open(out).map_err(|e| io_err(out, e))?;
    match lock.try_lock() {
        Ok(()) => {}
        Err(fs::TryLockError::WouldBlock) => {
            return Err(RunError::Busy {
                dir: format!("{} (a shard is still running there)", out.display()),
            }
            .into());
        }
        Err(fs::TryLockError::Error(e)) => return Err(io_err(out, e).into()),
    }
    let dirs: Vec<PathBuf> = if dirs.is_empty() {
        vec![out.to_path_buf()]
    } else {
        dirs.to_vec()
    };
    // Merged already (the shards inside OUT may be gone: a `files`-layout merge removes them)?
    let done = out.join("manifest.json");
    if done.exists() {
        let m = crate::output::manifest::read(&done).map_err(|e| match e {
            crate::output::manifest::ManifestError::Read { path, err } => io_err(&path, err).into(),
            crate::output::manifest::ManifestError::Parse { .. } => MergeError::Folder {
                dir: out.display().to_string(),
                what: "its manifest.json is not a whipple manifest".to_string(),
            },
        })?;
        let found = read_shards(&dirs).ok();
        if let Some(f) = found
            .as_ref()
            .and_then(|f| f.iter().find(|f| !same_texts(&f.m, &m)))
        {
            return Err(MergeError::Folder {
                dir: out.display().to_string(),
                what: format!(
                    "it holds the complete results of study `{}` (study sha256 {}), not of the \
                     shards' (study sha256 {}, {})",
                    m.name,
                    super::short(&m.study.sha256),
                    super::short(&f.m.study.sha256),
                    f.path.display()
                ),
            });
        }
        super::folder::check_lengths(out, &m)?;
        if m.layout == Layout::Files.name() {
            remove_merged(out, found.as_deref().unwrap_or_default())?;
        }
        return Ok(Merged::UpToDate(Box::new(m)));
    }
    let found = read_shards(&dirs)?;
    let first = &found[0];
    let study = super::export::recorded_study(&first.m).map_err(|e| MergeError::Study {
        manifest: first.path.display().to_string(),
        why: Box::new(e),
    })?;
    let state = parts_state(&study);
    for f in &found {
        let mut differs = Vec::new();
        let pairs = [
            ("study sha256", &first.m.study.sha256, &f.m.study.sha256),
            ("bike sha256", &first.m.bike.sha256, &f.m.bike.sha256),
            ("whipple", &first.m.version, &f.m.version),
        ];
        for (what, a, b) in pairs {
            if a != b {
                differs.push(format!(
                    "{what} {} and {}",
                    super::short(a),
                    super::short(b)
                ));
            }
        }
        if !same_run(&f.m, &state) && differs.is_empty() {
            differs.push("the rider files differ".to_string());
        }
        if f.m.part_chunks != first.m.part_chunks || f.m.part_chunks != Some(study.part_chunks) {
            differs.push(format!(
                "parts of {} and {} chunks",
                first.m.part_chunks.unwrap_or(0),
                f.m.part_chunks.unwrap_or(0)
            ));
        }
        if !differs.is_empty() {
            return Err(MergeError::Mismatch {
                first: first.path.display().to_string(),
                this: f.path.display().to_string(),
                what: differs.join(", "),
            });
        }
    }
    let owners = owners(&study, &found)?;
    let width = part_width(study.chunks());
    // Every part's files, where its shard left them.
    let mut parts: Vec<(usize, Vec<TableFile>)> = Vec::new();
    for (p, &k) in owners.iter().enumerate() {
        let first = p as u64 * study.part_chunks;
        let names: Vec<String> = Format::ALL
            .iter()
            .flat_map(|&f| ["designs", "eigenvalues"].map(|t| part_file(t, first, width, f)))
            .collect();
        let files: Vec<TableFile> = found[k]
            .m
            .table_files
            .iter()
            .filter(|t| names.contains(&t.path))
            .cloned()
            .collect();
        for t in &files {
            let path = found[k].dir.join(&t.path);
            let len = fs::metadata(&path).map(|m| m.len()).ok();
            if len != Some(t.bytes) {
                return Err(MergeError::Part {
                    part: path.display().to_string(),
                    what: match len {
                        Some(n) => format!("{n} bytes, not the {} bytes", t.bytes),
                        None => format!("missing, not the file of {} bytes", t.bytes),
                    },
                    manifest: found[k].path.display().to_string(),
                    shard: shard_flag(&found[k].m),
                });
            }
        }
        parts.push((k, files));
    }
    // Every part's bytes are those its shard wrote (one read of each, in parallel).
    let all: Vec<(usize, &TableFile)> = parts
        .iter()
        .flat_map(|(k, files)| files.iter().map(|t| (*k, t)))
        .collect();
    all.par_iter().try_for_each(|&(k, t)| {
        let path = found[k].dir.join(&t.path);
        let f = super::folder::open_plain(&path).map_err(|e| io_err(&path, e))?;
        let (sha, _) = sha256_reader(f).map_err(|e| io_err(&path, e))?;
        if sha == t.sha256 {
            return Ok(());
        }
        Err(MergeError::Part {
            part: path.display().to_string(),
            what: format!(
                "its SHA-256 is {}, not the {}",
                super::short(&sha),
                super::short(&t.sha256)
            ),
            manifest: found[k].path.display().to_string(),
            shard: shard_flag(&found[k].m),
        })
    })?;
    let mut m = merged_manifest(&study, &found, invocation, &clock);
    let same = |d: &Path| same_folder(d, out);
    if study.layout == Layout::Dataset {
        let mut files = Vec::new();
        for (k, part) in &parts {
            for t in part {
                if !same(&found[*k].dir) {
                    bring(&found[*k].dir.join(&t.path), &out.join(&t.path))?;
                }
            }
            files.extend(part.iter().cloned());
        }
        let files = ordered(files);
        m.tables = files.iter().map(|t| t.path.clone()).collect();
        m.table_files = files;
        m.part_chunks = Some(study.part_chunks);
        let json = serde_json::to_string_pretty(&m).unwrap_or_default() + "\n";
        write_atomic(&out.join("manifest.json"), json.as_bytes())?;
        // The shards' shared `partial/`, once they have all removed their own folders from it.
        let _ = fs::remove_dir(out.join(PARTIAL));
        return Ok(Merged::Merged(Box::new(m)));
    }

    // The `files` layout: the single tables, in `partial/`, then moved as a run's are.
    let partial = out.join(PARTIAL);
    if partial.join("state.json").exists() {
        return Err(MergeError::Folder {
            dir: out.display().to_string(),
            what: "it holds an unfinished `whipple run` in partial/ (state.json)".to_string(),
        });
    }
    fs::create_dir_all(&partial).map_err(|e| io_err(&partial, e))?;
    let sources: Vec<(PathBuf, &[TableFile])> = parts
        .iter()
        .map(|(k, files)| (found[*k].dir.clone(), files.as_slice()))
        .collect();
    let designs = design_table(&study);
    let eigen = EigenTable::new(&study.text);
    let stopped = |phase: &'static str| MergeError::Stopped {
        phase,
        out: out.display().to_string(),
    };
    if stop() {
        return Err(stopped("joining the designs table"));
    }
    let mut digests = join_table(
        &study,
        &partial,
        "designs",
        &designs.schema,
        &designs.csv_header(),
        &sources,
    )?;
    if !study.analysis.eigen_speeds.is_empty() {
        if stop() {
            return Err(stopped("joining the eigenvalue table"));
        }
        digests.extend(join_table(
            &study,
            &partial,
            "eigenvalues",
            &eigen.schema,
            &eigen.csv_header(),
            &sources,
        )?);
    }
    if !study.searches.is_empty() {
        let (files, summaries) = run_searches(&study, &partial, stop).map_err(|e| match e {
            RunError::StoppedFinishing { .. } => stopped("searching"),
            e => e.into(),
        })?;
        digests.extend(files);
        m.searches = summaries;
    }
    let (tables, checks) = checked_tables(&study, &digests);
    m.tables = tables;
    m.table_files = checks;
    m.layout = Layout::Files.name().to_string();
    m.part_chunks = None;
    let json = serde_json::to_string_pretty(&m).unwrap_or_default() + "\n";
    write_atomic(&partial.join("manifest.json"), json.as_bytes())?;
    move_out(out, &partial, &m.tables, &Steps::default())?;
    remove_merged(out, &found)?;
    Ok(Merged::Merged(Box::new(m)))
}

/// Removes the shard manifests inside `out` among `found` and the part files they list: in the
/// `files` layout they are in `out`'s single tables once its manifest is written.
///
/// Only what a shard writes is removed: a path of the form `designs/part-N.ext` or
/// `eigenvalues/part-N.ext`, a plain file (not a link). A manifest is text anyone who can write to
/// `shards/` can change; the other names it lists (`../x`, an absolute path, a link) are left alone.
fn remove_merged(out: &Path, found: &[Found]) -> Result<(), RunError> {
    for f in found.iter().filter(|f| same_folder(&f.dir, out)) {
        for t in f.m.table_files.iter().filter(|t| is_part_path(&t.path)) {
            let p = out.join(&t.path);
            if fs::symlink_metadata(&p).is_ok_and(|m| m.file_type().is_file()) {
                remove_file(&p)?;
            }
        }
        remove_file(&f.path)?;
    }
    for d in ["designs", "eigenvalues", SHARDS, PARTIAL] {
        let _ = fs::remove_dir(out.join(d));
    }
    Ok(())
}

/// Whether `path` is the name of a part file as a shard writes it: `designs/` or `eigenvalues/`,
/// then `part-` and digits and a table format's extension, nothing else.
fn is_part_path(path: &str) -> bool {
    let Some((table, name)) = path.split_once('/') else {
        return false;
    };
    let Some(rest) = name.strip_prefix("part-") else {
        return false;
    };
    let Some((digits, ext)) = rest.split_once('.') else {
        return false;
    };
    matches!(table, "designs" | "eigenvalues")
        && !digits.is_empty()
        && digits.bytes().all(|b| b.is_ascii_digit())
        && Format::ALL.iter().any(|f| f.extension() == ext)
}

/// Whether two manifests are of the same study, bike and rider texts and version.
fn same_texts(a: &Manifest, b: &Manifest) -> bool {
    a.version == b.version
        && a.study.sha256 == b.study.sha256
        && a.bike.sha256 == b.bike.sha256
        && a.rider.as_ref().map(|r| &r.sha256) == b.rider.as_ref().map(|r| &r.sha256)
}

/// `--shard K/N` of a shard's manifest.
fn shard_flag(m: &Manifest) -> String {
    m.shard
        .as_ref()
        .map(|s| format!("--shard {}/{}", s.index, s.count))
        .unwrap_or_default()
}

/// Whether `a` and `b` are one folder.
fn same_folder(a: &Path, b: &Path) -> bool {
    match (fs::canonicalize(a), fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}

/// The shard manifests of every folder (a folder given twice read once), in folder order.
fn read_shards(dirs: &[PathBuf]) -> Result<Vec<Found>, MergeError> {
    let mut seen: Vec<PathBuf> = Vec::new();
    let mut found = Vec::new();
    for d in dirs {
        let canon = fs::canonicalize(d).map_err(|e| io_err(d, e))?;
        if seen.contains(&canon) {
            continue;
        }
        seen.push(canon);
        let shards = shard_manifests(d)?;
        if shards.is_empty() {
            let mut unfinished: Vec<String> = fs::read_dir(d.join(PARTIAL))
                .into_iter()
                .flatten()
                .flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.starts_with("shard-"))
                .collect();
            unfinished.sort();
            let unfinished = if unfinished.is_empty() {
                String::new()
            } else {
                format!(
                    "; unfinished there: partial/{} (run the same `whipple run --shard` again to \
                     finish it)",
                    unfinished.join(", partial/")
                )
            };
            return Err(MergeError::NoShards {
                dir: d.display().to_string(),
                unfinished,
            });
        }
        for (path, m) in shards {
            if m.shard.is_some() {
                found.push(Found {
                    dir: d.clone(),
                    path,
                    m,
                });
            }
        }
    }
    if found.is_empty() {
        return Err(MergeError::NoShards {
            dir: dirs
                .iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
            unfinished: String::new(),
        });
    }
    Ok(found)
}

/// For each part of `study`, the shard manifest (its index in `found`) that holds it: exactly one.
fn owners(study: &Study, found: &[Found]) -> Result<Vec<usize>, MergeError> {
    let parts = part_count(study);
    let mut by_part: Vec<Vec<usize>> = vec![Vec::new(); parts as usize];
    for (k, f) in found.iter().enumerate() {
        for &p in f.m.shard.iter().flat_map(|s| &s.parts) {
            if let Some(o) = by_part.get_mut(p as usize) {
                o.push(k);
            }
        }
    }
    let chunks = |p: u64| {
        let c = super::shard::part_chunks(study, p);
        let d = part_designs(study, p);
        format!(
            "part {p} (chunks {}..{}, designs {}..{})",
            c.start,
            c.end - 1,
            d.start,
            d.end - 1
        )
    };
    // Duplicates, by the pair of manifests that share parts.
    let mut pairs: BTreeMap<Vec<usize>, Vec<u64>> = BTreeMap::new();
    for (p, o) in by_part.iter().enumerate() {
        if o.len() > 1 {
            pairs.entry(o.clone()).or_default().push(p as u64);
        }
    }
    if !pairs.is_empty() {
        let count = pairs.values().map(Vec::len).sum::<usize>() as u64;
        let what: Vec<String> = pairs
            .iter()
            .map(|(o, ps)| {
                let where_: Vec<String> = o
                    .iter()
                    .map(|&k| found[k].path.display().to_string())
                    .collect();
                let list: Vec<String> = ps.iter().map(|p| p.to_string()).collect();
                format!(
                    "{} all hold part{} {}",
                    where_.join(" and "),
                    if ps.len() > 1 { "s" } else { "" },
                    shorten(&list)
                )
            })
            .collect();
        return Err(MergeError::Duplicated {
            count,
            what: what.join("; "),
        });
    }
    let missing: Vec<u64> = (0..parts)
        .filter(|&p| by_part[p as usize].is_empty())
        .collect();
    if !missing.is_empty() {
        // Whole shards missing, by the shard count the others were run with.
        let mut counts: BTreeMap<u64, usize> = BTreeMap::new();
        for f in found {
            if let Some(s) = &f.m.shard {
                *counts.entry(s.count).or_default() += 1;
            }
        }
        let n = counts
            .iter()
            .max_by_key(|(_, c)| **c)
            .map_or(1, |(n, _)| *n);
        let mut shards: Vec<u64> = missing.iter().map(|p| p % n).collect();
        shards.dedup();
        shards.sort_unstable();
        shards.dedup();
        let whole = shards.iter().all(|k| {
            missing.iter().filter(|p| *p % n == *k).count() as u64
                == (*k..parts).step_by(n as usize).count() as u64
        });
        let what = if whole {
            let names: Vec<String> = shards
                .iter()
                .map(|k| format!("shard {k}/{n} (shards/shard-{k}-of-{n}.json)"))
                .collect();
            let runs: Vec<String> = shards
                .iter()
                .map(|k| format!("`whipple run STUDY --shard {k}/{n}`"))
                .collect();
            format!(
                "{} not in the folders given; run {} (or wait for it to finish), then merge again",
                names.join(", "),
                shorten(&runs)
            )
        } else {
            shorten(&missing.iter().map(|&p| chunks(p)).collect::<Vec<_>>())
        };
        let dirs: std::collections::BTreeSet<&PathBuf> = found.iter().map(|f| &f.dir).collect();
        let unfinished: Vec<String> = dirs
            .into_iter()
            .flat_map(|d| {
                fs::read_dir(d.join(PARTIAL))
                    .into_iter()
                    .flatten()
                    .flatten()
                    .filter(|e| e.file_name().to_string_lossy().starts_with("shard-"))
                    .map(|e| e.path().display().to_string())
                    .collect::<Vec<_>>()
            })
            .collect();
        let what = match unfinished.len() {
            0 => what,
            _ => format!(
                "{what}; unfinished: {} (run the same `whipple run --shard` again to finish)",
                shorten(&unfinished)
            ),
        };
        return Err(MergeError::Missing {
            count: missing.len() as u64,
            parts,
            what,
        });
    }
    Ok(by_part.into_iter().map(|o| o[0]).collect())
}

/// The first few of a list, then how many more.
fn shorten(items: &[String]) -> String {
    let shown = items.iter().take(5).cloned().collect::<Vec<_>>().join("; ");
    match items.len() {
        n if n > 5 => format!("{shown}; and {} more", n - 5),
        _ => shown,
    }
}

/// The manifest of the merged run: the study's, the shards' counts and times summed.
fn merged_manifest(
    study: &Study,
    found: &[Found],
    invocation: &Invocation,
    clock: &Session,
) -> Manifest {
    // Every shard of the run, those without a part (more shards than parts) too.
    let used: Vec<&Found> = found.iter().collect();
    let mut m = used[0].m.clone();
    let mut status = StatusCounts::default();
    let (mut eigen_rows, mut resumed, mut sessions) = (0, 0, 0);
    let (mut total_wall, mut cpu, mut wall) = (0.0, 0.0, 0.0_f64);
    let mut started = m.started.clone();
    let mut shards = Vec::new();
    for f in &used {
        status.add_all(&f.m.status);
        eigen_rows += f.m.eigenvalue_rows;
        resumed += f.m.resumed_chunks;
        sessions += f.m.sessions;
        total_wall += f.m.total_wall_seconds;
        cpu += f.m.cpu_seconds;
        wall = wall.max(f.m.total_wall_seconds);
        started = started.min(f.m.started.clone());
        let s = f.m.shard.as_ref();
        shards.push(ShardSummary {
            index: s.map_or(0, |s| s.index),
            count: s.map_or(1, |s| s.count),
            folder: f.dir.display().to_string(),
            designs: f.m.designs,
            host: f.m.host.clone(),
            threads: f.m.threads,
            sessions: f.m.sessions,
            started: f.m.started.clone(),
            finished: f.m.finished.clone(),
            total_wall_seconds: f.m.total_wall_seconds,
            cpu_seconds: f.m.cpu_seconds,
        });
    }
    m.designs = status.total();
    m.status = status;
    m.eigenvalue_rows = eigen_rows;
    m.chunks = study.chunks();
    m.resumed_chunks = resumed;
    m.threads = used.iter().map(|f| f.m.threads).max().unwrap_or(1);
    m.started = started;
    m.finished = rfc3339(std::time::SystemTime::now());
    m.wall_seconds = wall;
    m.designs_per_second = if wall > 0.0 {
        m.designs as f64 / wall
    } else {
        0.0
    };
    m.shard = None;
    m.command = invocation.command.clone();
    m.host = invocation.host.clone();
    m.sessions = sessions;
    m.total_wall_seconds = total_wall + clock.wall();
    m.cpu_seconds = cpu + clock.time(0).cpu_seconds;
    m.shards = shards;
    m.layout = study.layout.name().to_string();
    m
}
