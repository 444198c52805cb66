//! What a user sees of a run while it goes and before it starts: `--version` with the git commit,
//! `--progress-every` lines on a piped standard error, and `whipple check`'s estimates.

use crate::support::{ok, whipple};

/// `whipple --version`: the version, and the commit (12 digits, `-dirty` when the work tree had
/// changes) when built inside a git checkout, as `build.rs` found it.
#[test]
fn version_names_the_git_commit_it_was_built_from() {
    let out = ok(whipple().arg("--version").output().unwrap());
    let line = String::from_utf8(out.stdout).unwrap();
    let line = line.trim_end();
    let version = env!("CARGO_PKG_VERSION");
    match whipple::output::manifest::GIT_COMMIT {
        Some(commit) => {
            let (hash, dirty) = commit.split_at(40);
            assert!(hash.bytes().all(|b| b.is_ascii_hexdigit()), "{commit}");
            assert!(dirty.is_empty() || dirty == "-dirty", "{commit}");
            assert_eq!(
                line,
                format!("whipple {version} (commit {}{dirty})", &hash[..12])
            );
        }
        None => assert_eq!(line, format!("whipple {version}")),
    }
    // A checkout with git: the build saw a commit.
    let git = std::process::Command::new("git")
        .args(["-C", env!("CARGO_MANIFEST_DIR"), "rev-parse", "HEAD"])
        .output();
    if let Ok(git) = git
        && git.status.success()
    {
        let head = String::from_utf8(git.stdout).unwrap();
        assert!(line.contains(&head.trim()[..12]), "{line} vs HEAD {head}");
    }
}
