//! Sets `WHIPPLE_GIT_COMMIT` to the commit whipple is built from (`git rev-parse HEAD`, with `-dirty`
//! when the work tree has changes), when built inside a git checkout with git available; nothing
//! otherwise. Never fails the build.
//!
//! It reruns only when the checkout's HEAD, the branch it points to, the index or the sources change
//! (so the `-dirty` mark follows edits), not on every build.

use std::path::{Path, PathBuf};
use std::process::Command;

fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .arg("-C")
        .arg(dir)
        .args(args)
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim_end().to_string())
}

/// Asks cargo to rerun this script when `path` changes, when it exists (a missing path would make
/// it rerun on every build).
fn watch(path: &Path) {
    if path.exists() {
        println!("cargo:rerun-if-changed={}", path.display());
    }
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let root = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    for p in ["src", "Cargo.toml", "Cargo.lock"] {
        watch(&root.join(p));
    }
    // A worktree has its own git dir (HEAD, index) and shares the common one (refs, packed-refs).
    let (Some(git_dir), Some(common)) = (
        git(&root, &["rev-parse", "--absolute-git-dir"]),
        git(&root, &["rev-parse", "--git-common-dir"]),
    ) else {
        return;
    };
    let git_dir = PathBuf::from(git_dir);
    let common = root.join(common);
    watch(&git_dir.join("HEAD"));
    watch(&git_dir.join("index"));
    watch(&common.join("packed-refs"));
    if let Some(head) = git(&root, &["symbolic-ref", "-q", "HEAD"]) {
        watch(&common.join(&head));
        watch(&git_dir.join(&head));
    }
    let Some(commit) = git(&root, &["rev-parse", "HEAD"]) else {
        return;
    };
    if commit.len() != 40 || !commit.bytes().all(|b| b.is_ascii_hexdigit()) {
        return;
    }
    // `--no-optional-locks`: status does not refresh (write) the index, which would rerun this.
    let dirty = git(&root, &["--no-optional-locks", "status", "--porcelain"])
        .is_some_and(|s| !s.is_empty());
    let suffix = if dirty { "-dirty" } else { "" };
    println!("cargo:rustc-env=WHIPPLE_GIT_COMMIT={commit}{suffix}");
}
