//! What a results folder may hold where whipple reads and writes: plain files and folders, never a
//! link, a FIFO or a device. A results folder is often shared (shards of a cluster job write into
//! one), so what is found at whipple's own names is checked before it is opened, and opened without
//! following a link (`O_NOFOLLOW`) or waiting for a writer (`O_NONBLOCK`): a link planted at
//! `partial/designs.csv` must not make a resumed run write into the file it points to, a FIFO at
//! `manifest.json` must not hang a run, and `/dev/zero` linked as a table must not be hashed for
//! ever.

use std::fs::{self, File};
use std::io;
use std::os::unix::fs::FileTypeExt;
use std::path::{Component, Path};

use super::log::State;
use super::{PARTIAL, RunError, io_err, owned_files, short};
use crate::output::manifest::{self, Manifest, ManifestError, TableFile};

/// The folders of a results folder that whipple writes into (and removes what it wrote from).
/// The folder of finished shards' manifests, in the results folder.
pub const SHARDS: &str = "shards";

/// The folder of the best designs of a study's searches, in the results folder.
pub const BEST: &str = "best";

const FOLDERS: [&str; 6] = [PARTIAL, SHARDS, "designs", "eigenvalues", BEST, "plots"];

/// How deep below those folders the check looks (`partial/shard-0-of-3/best/maximize-x/1.toml`).
const DEPTH: usize = 4;

/// What is at `path`, when it is not a plain file or folder: "a symbolic link (to …)", "a FIFO",
/// "a device", "a socket". `None` for a plain file or folder, or nothing there.
fn not_plain(path: &Path) -> Option<String> {
    let t = fs::symlink_metadata(path).ok()?.file_type();
    if t.is_symlink() {
        let to = fs::read_link(path)
            .map(|p| format!(" (to {})", p.display()))
            .unwrap_or_default();
        Some(format!("a symbolic link{to}"))
    } else if t.is_fifo() {
        Some("a FIFO".to_string())
    } else if t.is_block_device() || t.is_char_device() {
        Some("a device".to_string())
    } else if t.is_socket() {
        Some("a socket".to_string())
    } else {
        None
    }
}

/// Checks what `out` holds at whipple's names: its table and manifest files, and everything under
/// the folders it writes (`partial/`, `shards/`, `designs/`, `eigenvalues/`, `best/`, `plots/`).
/// With `fresh`, what is not plain there is unlinked (a link itself, never what it points to: the
/// run then writes plain files of its own); without, the run is refused before anything is read.
///
/// # Errors
///
/// [`RunError::NotPlain`] naming the first such entry; I/O errors unlinking it.
pub(super) fn check(out: &Path, fresh: bool) -> Result<(), RunError> {
    let mut found = Vec::new();
    for name in owned_files() {
        let p = out.join(&name);
        if let Some(what) = not_plain(&p) {
            found.push((p, what));
        }
    }
    for dir in FOLDERS {
        walk(&out.join(dir), DEPTH, &mut found);
    }
    if found.is_empty() {
        return Ok(());
    }
    if fresh {
        for (p, _) in &found {
            match fs::remove_file(p) {
                Ok(()) => {}
                Err(e) if e.kind() == io::ErrorKind::NotFound => {}
                Err(e) => return Err(super::io_err(p, e)),
            }
        }
        return Ok(());
    }
    let (path, what) = found.swap_remove(0);
    Err(RunError::NotPlain {
        path: path.display().to_string(),
        what,
    })
}

/// Refuses a results folder `out` inside one of the folders another results folder's run writes
/// (`X/partial`, `X/shards`, `X/best/…`, …, where `X` holds a manifest, a run's state or shards):
/// `whipple run OTHER --out X/partial --fresh` would replace a live run's files.
///
/// # Errors
///
/// [`RunError::Conflict`] naming the results folder.
pub(super) fn not_inside_another(out: &Path) -> Result<(), RunError> {
    let Ok(abs) = std::path::absolute(out) else {
        return Ok(());
    };
    let parts: Vec<Component> = abs.components().collect();
    for k in 1..parts.len() {
        let Component::Normal(child) = parts[k] else {
            continue;
        };
        if !FOLDERS.iter().any(|f| child == std::ffi::OsStr::new(f)) {
            continue;
        }
        let holder: std::path::PathBuf = parts[..k].iter().collect();
        let results = holder.join("manifest.json").exists()
            || holder.join(PARTIAL).join("state.json").exists()
            || holder.join(SHARDS).is_dir();
        if results {
            return Err(RunError::Conflict {
                dir: out.display().to_string(),
                what: format!(
                    "it is inside the results folder {} (its {}/ folder, which whipple writes \
                     there); a results folder inside another run's would replace that run's \
                     files: choose a folder outside {}",
                    holder.display(),
                    child.to_string_lossy(),
                    holder.display()
                ),
            });
        }
    }
    Ok(())
}

/// The entries under `dir` (and `dir` itself) that are not plain, to `depth` folders down.
fn walk(dir: &Path, depth: usize, found: &mut Vec<(std::path::PathBuf, String)>) {
    if let Some(what) = not_plain(dir) {
        found.push((dir.to_path_buf(), what));
        return;
    }
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        match e.file_type() {
            Ok(t) if t.is_dir() => {
                if depth > 0 {
                    walk(&p, depth - 1, found);
                }
            }
            Ok(t) if t.is_file() => {}
            _ => {
                if let Some(what) = not_plain(&p) {
                    found.push((p, what));
                }
            }
        }
    }
}

/// Opens `path` for reading if it is a plain file: never through a link, never waiting on a FIFO
/// ([`crate::output::open_plain`]).
///
/// # Errors
///
/// As [`crate::output::open_plain`].
pub fn open_plain(path: &Path) -> io::Result<File> {
    crate::output::open_plain(path)
}

/// The text of the plain file at `path` ([`open_plain`]), at most
/// [`MAX_RUN_FILE_BYTES`](crate::output::MAX_RUN_FILE_BYTES).
///
/// # Errors
///
/// As [`open_plain`], and reading errors.
pub fn read_plain(path: &Path) -> io::Result<String> {
    crate::doc::read_bounded(open_plain(path)?, crate::output::MAX_RUN_FILE_BYTES)
}

/// Whether `path` (as a manifest records it) names a place inside the results folder: relative,
/// without `..`, not empty.
pub(super) fn inside(path: &str) -> bool {
    let p = Path::new(path);
    !path.is_empty() && p.components().all(|c| matches!(c, Component::Normal(_)))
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

/// The manifest of the complete results in `out`, if there is one; [`RunError::Conflict`] when they
/// are not of the study, bike and version of `state`.
pub(super) fn complete_results(out: &Path, state: &State) -> Result<Option<Manifest>, RunError> {
    let dir = out.display().to_string();
    let manifest_path = out.join("manifest.json");
    if !manifest_path.exists() {
        return Ok(None);
    }
    let m = manifest::read(&manifest_path).map_err(|e| match e {
        ManifestError::Read { path, err } => io_err(&path, err),
        ManifestError::Parse { .. } => RunError::Conflict {
            dir: dir.clone(),
            what: "its manifest.json is not a whipple manifest".to_string(),
        },
    })?;
    let same = m.version == state.version
        && m.study.sha256 == state.study_sha256
        && m.bike.sha256 == state.bike_sha256
        && m.rider.as_ref().map(|r| &r.sha256) == state.rider_sha256.as_ref();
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
    Ok(Some(m))
}

#[cfg(test)]
mod tests {
    use super::super::partial_files;
    use super::*;

    #[test]
    fn inside_refuses_parents_roots_and_empty_names() {
        assert!(inside("designs.csv"));
        assert!(inside("designs/part-00000000.csv"));
        for bad in ["", "../x", "/etc/passwd", "a/../../b", "./a"] {
            assert!(!inside(bad), "{bad}");
        }
    }

    #[test]
    fn partial_files_are_owned_files_and_more() {
        let o = owned_files();
        assert!(o.iter().all(|f| partial_files().contains(f)));
    }
}
