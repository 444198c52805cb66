//! The parts of the dataset layout and the shards that compute them: which chunks and designs a
//! part holds, and which parts a shard (`--shard K/N`) computes.

use std::fs::File;

use super::folder::SHARDS;
use super::log::{PartEntry, State, state_of};
use crate::study::Study;

/// One shard of a study: `--shard K/N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// K, from 0.
    pub index: u64,
    /// N ≥ 1.
    pub count: u64,
}

impl Shard {
    /// `shard-K-of-N`: the name of its manifest and bookkeeping folder.
    pub fn name(self) -> String {
        format!("shard-{}-of-{}", self.index, self.count)
    }

    /// Its parts of a study of `parts` parts, in order.
    pub fn parts(self, parts: u64) -> impl Iterator<Item = u64> {
        (self.index..parts).step_by(self.count.max(1) as usize)
    }

    /// Its manifest, relative to the results folder.
    pub fn manifest_file(self) -> String {
        format!("{SHARDS}/{}.json", self.name())
    }
}

/// The parts of a dataset-layout run or a shard, as [`prepare_parts`] found them.
#[derive(Debug)]
pub(super) struct Parts {
    pub(super) shard: Option<Shard>,
    /// The parts left to compute, in order.
    pub(super) todo: Vec<u64>,
    /// The parts finished by an earlier session, in order.
    pub(super) done: Vec<PartEntry>,
    /// The tag of this run's temporary files.
    pub(super) tag: String,
    /// The bookkeeping folder's lock (a shard's: the results folder's is shared).
    pub(super) _lock: Option<File>,
}

/// The number of parts of `study`.
pub fn part_count(study: &Study) -> u64 {
    study.chunks().div_ceil(study.part_chunks.max(1))
}

/// The chunks of part `p`.
pub(super) fn part_chunks(study: &Study, p: u64) -> std::ops::Range<u64> {
    let first = p * study.part_chunks;
    first..(first + study.part_chunks).min(study.chunks())
}

/// The designs of part `p`.
pub(super) fn part_designs(study: &Study, p: u64) -> std::ops::Range<u64> {
    let c = part_chunks(study, p);
    study.chunk_range(c.start).start..study.chunk_range(c.end - 1).end
}

/// What `state.json` records of a run of `study` in parts.
pub(super) fn parts_state(study: &Study) -> State {
    State {
        part_chunks: Some(study.part_chunks),
        ..state_of(study)
    }
}
