//! Why shards cannot be merged ([`MergeError`], exit status 2): what `whipple merge` names when the
//! shards given are not one run's, miss or repeat parts, are damaged, or it was stopped.

use super::RunError;
use crate::output::TableError;

/// Why shards cannot be merged (exit status 2).
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// A folder holds no finished shard.
    #[error("{dir}: no finished shard there (no shards/shard-K-of-N.json){unfinished}")]
    NoShards {
        /// The folder.
        dir: String,
        /// The unfinished shards found, as a sentence, or empty.
        unfinished: String,
    },
    /// Two shard manifests of different runs.
    #[error(
        "{this} is a shard of another run than {first}: {what}; merge only the shards of one \
         study file, bike file and whipple version"
    )]
    Mismatch {
        /// The first manifest.
        first: String,
        /// The one that differs.
        this: String,
        /// What differs.
        what: String,
    },
    /// Parts of the study are in no shard given.
    #[error("{count} of {parts} parts are missing: {what}")]
    Missing {
        /// Missing parts.
        count: u64,
        /// All parts.
        parts: u64,
        /// Which, and where to look.
        what: String,
    },
    /// Parts of the study are in more than one shard given.
    #[error(
        "{count} parts are given more than once: {what}; leave out the folder or shard manifest \
         of the extra copy"
    )]
    Duplicated {
        /// Duplicated parts.
        count: u64,
        /// Which, and where.
        what: String,
    },
    /// A part is not what its shard's manifest records.
    #[error(
        "{part} is damaged ({what} that {manifest} records); nothing was written: compute that shard \
         again (`whipple run STUDY {shard} --fresh` in its folder), then merge again"
    )]
    Part {
        /// The part file.
        part: String,
        /// What differs.
        what: String,
        /// The shard manifest.
        manifest: String,
        /// `--shard K/N`.
        shard: String,
    },
    /// The recorded study does not load.
    #[error("{manifest}: the study it records does not load")]
    Study {
        /// The manifest.
        manifest: String,
        /// The study's error.
        #[source]
        why: Box<crate::study::StudyError>,
    },
    /// Stopped by a signal before the merged results were complete.
    #[error(
        "stopped while {phase}; the shards are as they were and {out} holds no merged results \
         yet: run the same `whipple merge` again"
    )]
    Stopped {
        /// What the merge was doing.
        phase: &'static str,
        /// The results folder.
        out: String,
    },
    /// The folder to merge into holds something that a merge must not replace.
    #[error(
        "{dir}: {what}; merge into another folder (OUT, the first argument of `whipple merge`), or \
         move that away"
    )]
    Folder {
        /// The results folder.
        dir: String,
        /// What is there.
        what: String,
    },
    /// Reading or writing failed, or the results folder holds something in the way.
    #[error(transparent)]
    Run(#[from] RunError),
}

impl From<TableError> for MergeError {
    fn from(e: TableError) -> Self {
        MergeError::Run(RunError::Table(e))
    }
}
