//! Every file a command writes is written whole or not at all: first to a temporary name beside it,
//! then renamed over the final name once complete. A kill, a full disk or an error while writing
//! leaves the old file as it was (`convert pad.toml --to jbike6 --out pad.toml` cannot destroy its
//! input) and no truncated file under the final name.
//!
//! What is not a plain file (`--out /dev/stdout`, a FIFO, a device) cannot be renamed over: it is
//! written directly. A link to a plain file is followed: the file it points to is replaced, the link
//! kept.

use std::io;
use std::path::{Path, PathBuf};

/// Where to write a file, and the rename that finishes it. Dropped without [`Staged::commit`] (an
/// error, a panic), it removes its temporary file.
#[derive(Debug)]
pub struct Staged {
    /// The file to end up with.
    target: PathBuf,
    /// The temporary file beside it, or `None` when the target is written directly.
    temp: Option<PathBuf>,
}

impl Staged {
    /// Stages a write of `path`: [`Staged::path`] is a temporary name in the same folder (keeping the
    /// extension, which some writers read the format from), or `path` itself when it exists and is
    /// not a plain file.
    pub fn new(path: &Path) -> Staged {
        let direct = std::fs::metadata(path).is_ok_and(|m| !m.is_file());
        if direct {
            return Staged {
                target: path.to_path_buf(),
                temp: None,
            };
        }
        // A link to a plain file: replace the file, keep the link.
        let target = if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
            std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
        } else {
            path.to_path_buf()
        };
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let ext = target
            .extension()
            .map(|e| format!(".{}", e.to_string_lossy()))
            .unwrap_or_default();
        let temp =
            target.with_file_name(format!(".{name}.whipple-{}-tmp{ext}", std::process::id()));
        Staged {
            target,
            temp: Some(temp),
        }
    }

    /// The path to write to.
    pub fn path(&self) -> &Path {
        self.temp.as_deref().unwrap_or(&self.target)
    }

    /// Whether the target is written directly (not a plain file: a pipe, a device).
    pub fn is_direct(&self) -> bool {
        self.temp.is_none()
    }

    /// Renames the complete temporary file over the target.
    ///
    /// # Errors
    ///
    /// The rename's error (the temporary file is then removed).
    pub fn commit(mut self) -> io::Result<()> {
        match self.temp.take() {
            None => Ok(()),
            Some(t) => std::fs::rename(&t, &self.target).inspect_err(|_| {
                let _ = std::fs::remove_file(&t);
            }),
        }
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if let Some(t) = &self.temp {
            let _ = std::fs::remove_file(t);
        }
    }
}

/// Writes `bytes` to `path` whole or not at all ([`Staged`]).
///
/// # Errors
///
/// Writing or renaming failed; the file at `path` is then as it was.
pub fn write_whole(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let s = Staged::new(path);
    std::fs::write(s.path(), bytes)?;
    s.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_write_that_is_not_committed_leaves_the_old_file() {
        let dir = std::env::temp_dir().join(format!("whipple-staged-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("bike.toml");
        std::fs::write(&f, "old").unwrap();
        {
            let s = Staged::new(&f);
            assert!(s.path().to_string_lossy().ends_with("-tmp.toml"));
            std::fs::write(s.path(), "half").unwrap();
            // dropped: an error before the commit
        }
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "old");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        write_whole(&f, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "new");
        // A link to a plain file: the file is replaced, the link kept.
        let link = dir.join("link.toml");
        std::os::unix::fs::symlink(&f, &link).unwrap();
        write_whole(&link, b"through the link").unwrap();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "through the link");
        // Not a plain file: written directly.
        assert!(Staged::new(Path::new("/dev/null")).is_direct());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
