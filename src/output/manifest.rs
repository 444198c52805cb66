//! `manifest.json`: what a run was (tool version, the study and bike files' text and SHA-256, design
//! counts by status, threads, times, throughput) and which tables it wrote.
//!
//! The manifest is the only output that holds times; it is written last, so its presence means the
//! tables next to it are complete.

use std::time::{SystemTime, UNIX_EPOCH};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::Column;
use crate::analysis::{Record, Status};
use crate::stability::Certified;

/// The git commit whipple was built from (`git rev-parse HEAD`, `-dirty` appended when the work tree
/// had changes), when it was built inside a git checkout with git available (`build.rs`).
pub const GIT_COMMIT: Option<&str> = option_env!("WHIPPLE_GIT_COMMIT");

/// A file the run depends on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FileInfo {
    /// Its path, as given or resolved.
    pub path: String,
    /// The SHA-256 of its text, lowercase hexadecimal.
    pub sha256: String,
    /// Its text.
    pub text: String,
}

impl FileInfo {
    /// The information of a file with this path and text.
    pub fn new(path: impl Into<String>, text: &str) -> Self {
        FileInfo {
            path: path.into(),
            sha256: sha256_hex(text.as_bytes()),
            text: text.to_string(),
        }
    }
}

/// Design counts by status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct StatusCounts {
    /// Designs analysed.
    pub ok: u64,
    /// Designs that break a validity rule.
    pub invalid: u64,
    /// Designs whose analysis failed.
    pub failed: u64,
    /// Designs left unanalysed by a constraint of the study (absent when none).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub excluded: u64,
    /// Of the analysed designs, those where a sign needed exact arithmetic (the double-precision
    /// rounding bound did not decide it; absent when none).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub certified_exact: u64,
    /// Of the analysed designs, those with a stability condition exactly zero in the range:
    /// neutral there, not stable (absent when none).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub neutral: u64,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

impl StatusCounts {
    /// Count one more design of status `s`.
    pub fn add(&mut self, s: Status, n: u64) {
        match s {
            Status::Ok => self.ok += n,
            Status::Invalid => self.invalid += n,
            Status::Failed => self.failed += n,
            Status::Excluded => self.excluded += n,
        }
    }

    /// Count one more row: its status, and how an analysed design was certified.
    pub fn add_record(&mut self, r: &Record) {
        self.add(r.status, 1);
        match r.certified {
            Certified::Double => {}
            Certified::Exact => self.certified_exact += 1,
            Certified::Neutral => self.neutral += 1,
        }
    }

    /// Add the counts of `other`.
    pub fn add_all(&mut self, other: &StatusCounts) {
        self.ok += other.ok;
        self.invalid += other.invalid;
        self.failed += other.failed;
        self.excluded += other.excluded;
        self.certified_exact += other.certified_exact;
        self.neutral += other.neutral;
    }

    /// The total.
    pub fn total(&self) -> u64 {
        self.ok + self.invalid + self.failed + self.excluded
    }
}

/// A column as described in the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ColumnInfo {
    /// Name.
    pub name: String,
    /// Arrow type, e.g. `Float64`.
    #[serde(rename = "type")]
    pub data_type: String,
    /// Unit (empty for none).
    pub unit: String,
    /// Meaning.
    pub description: String,
}

impl From<&Column> for ColumnInfo {
    fn from(c: &Column) -> Self {
        ColumnInfo {
            name: c.name.clone(),
            data_type: c.data_type.to_string(),
            unit: c.unit.clone(),
            description: c.description.clone(),
        }
    }
}

/// The contents of `manifest.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Always `whipple`.
    pub tool: String,
    /// The tool's version.
    pub version: String,
    /// The study's name.
    pub name: String,
    /// The study's free text.
    pub description: Option<String>,
    /// The study file.
    pub study: FileInfo,
    /// The bike file.
    pub bike: FileInfo,
    /// The rider file added to the bike (`rider =` in the study), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rider: Option<FileInfo>,
    /// The number of designs (rows of the designs table).
    pub designs: u64,
    /// Rows by status.
    pub status: StatusCounts,
    /// Rows of the eigenvalue table (0 when not requested).
    pub eigenvalue_rows: u64,
    /// Designs per chunk.
    pub chunk: u64,
    /// Number of chunks.
    pub chunks: u64,
    /// Chunks taken over from an interrupted run.
    pub resumed_chunks: u64,
    /// Worker threads of this run.
    pub threads: usize,
    /// When this run started (UTC, RFC 3339).
    pub started: String,
    /// When it finished.
    pub finished: String,
    /// Wall time of this run (s).
    pub wall_seconds: f64,
    /// Designs computed by this run per second of wall time (resumed chunks not counted).
    pub designs_per_second: f64,
    /// The table files written, relative to the results folder.
    pub tables: Vec<String>,
    /// The columns of the designs table.
    pub design_columns: Vec<ColumnInfo>,
    /// The columns of the eigenvalue table (empty when not requested).
    pub eigenvalue_columns: Vec<ColumnInfo>,
    /// Each table file's length and SHA-256, in the order of `tables` (empty in the manifests of
    /// earlier versions).
    #[serde(default)]
    pub table_files: Vec<TableFile>,
    /// The `[search]`es of the study and what they found (none without one).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub searches: Vec<SearchSummary>,
    /// `files` (one file per table and format) or `dataset` (folders of parts).
    #[serde(default = "files_layout")]
    pub layout: String,
    /// The dataset layout's chunks per part (absent in the `files` layout).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part_chunks: Option<u64>,
    /// In a shard's manifest (`shards/shard-K-of-N.json`): which shard it is and its parts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<ShardInfo>,
    /// A pilot's (`whipple run --limit N`): its designs and those of the whole study.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pilot: Option<PilotInfo>,
    /// The command line of the run (of its last session), or of `whipple merge`.
    #[serde(default)]
    pub command: Vec<String>,
    /// The git commit whipple was built from (`-dirty` with uncommitted changes), when it was.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub git_commit: Option<String>,
    /// The machine of the last session.
    #[serde(default)]
    pub host: Host,
    /// The sessions of the run: 1, plus one per resume (summed over the shards when merged).
    #[serde(default)]
    pub sessions: u64,
    /// Wall time summed over every session (and every shard), in s.
    #[serde(default)]
    pub total_wall_seconds: f64,
    /// CPU time (user and system) summed over every session (and every shard), in s.
    #[serde(default)]
    pub cpu_seconds: f64,
    /// In a merged manifest: each shard's manifest, less its columns and texts.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub shards: Vec<ShardSummary>,
}

fn files_layout() -> String {
    "files".to_string()
}

/// Which shard a shard's manifest is.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardInfo {
    /// K of `--shard K/N`, from 0.
    pub index: u64,
    /// N.
    pub count: u64,
    /// The parts it computed (part p covers chunks p·part_chunks …).
    pub parts: Vec<u64>,
}

/// What a pilot is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PilotInfo {
    /// Designs computed (`--limit`).
    pub designs: u64,
    /// Designs of the whole study; the pilot's design j is the study's ⌊j·of/designs⌋.
    pub of: u64,
}

/// The machine a run ran on.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Host {
    /// Its name (empty when unknown).
    #[serde(default)]
    pub name: String,
    /// Its logical cores.
    #[serde(default)]
    pub cores: usize,
}

/// A shard as a merged manifest records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardSummary {
    /// K.
    pub index: u64,
    /// N.
    pub count: u64,
    /// The folder its manifest was read from, as given to `whipple merge`.
    pub folder: String,
    /// Its designs.
    pub designs: u64,
    /// Its machine.
    pub host: Host,
    /// Its worker threads.
    pub threads: usize,
    /// Its sessions.
    pub sessions: u64,
    /// When its last session started and finished.
    pub started: String,
    /// When it finished.
    pub finished: String,
    /// Its wall time over every session (s).
    pub total_wall_seconds: f64,
    /// Its CPU time over every session (s).
    pub cpu_seconds: f64,
}

/// A search as the manifest records it: its objective and its distinct optima.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchSummary {
    /// `maximize stable_width`.
    pub objective: String,
    /// Starts refined.
    pub starts: u64,
    /// Rows of the search table that belong to it.
    pub rows: u64,
    /// The margin (1/s) every design it counted has: `max_stability ≤ −min_stability`, certified
    /// (absent in manifests from before it was required).
    #[serde(default)]
    pub min_stability: Option<f64>,
    /// The distinct optima, best first.
    pub best: Vec<BestDesign>,
}

/// One distinct optimum of a search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BestDesign {
    /// 1: the best.
    pub rank: u32,
    /// The objective's value.
    pub objective: f64,
    /// Its row in the search table (0-based, over every search).
    pub search_row: u64,
    /// The bike file, relative to the results folder.
    pub file: String,
    /// The varied parameters' values, in column order.
    pub values: Vec<f64>,
}

/// A table file as the run left it: what a later run checks it against.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TableFile {
    /// The file, relative to the results folder (as in `tables`).
    pub path: String,
    /// Its length in bytes.
    pub bytes: u64,
    /// The SHA-256 of its bytes, lowercase hexadecimal.
    pub sha256: String,
}

/// The SHA-256 of what `r` reads (lowercase hexadecimal) and its length, read in blocks of 1 MiB.
///
/// # Errors
///
/// A failed read.
pub fn sha256_reader(mut r: impl std::io::Read) -> std::io::Result<(String, u64)> {
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 20];
    let mut len = 0u64;
    loop {
        let n = match r.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        h.update(&buf[..n]);
        len += n as u64;
    }
    Ok((hex(&h.finalize()), len))
}

/// The SHA-256 of `bytes`, lowercase hexadecimal.
pub fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

/// A digest's bytes as lowercase hexadecimal.
pub fn hex(digest: &[u8]) -> String {
    let mut s = String::with_capacity(64);
    for b in digest {
        s.push(char::from_digit(u32::from(b >> 4), 16).unwrap_or('0'));
        s.push(char::from_digit(u32::from(b & 15), 16).unwrap_or('0'));
    }
    s
}

/// A time as UTC RFC 3339 with milliseconds, e.g. `2026-11-01T12:34:56.789Z`.
pub fn rfc3339(t: SystemTime) -> String {
    let d = t.duration_since(UNIX_EPOCH).unwrap_or_default();
    let secs = d.as_secs();
    let (days, rem) = (secs / 86_400, secs % 86_400);
    let (y, m, day) = civil_from_days(days as i64);
    format!(
        "{y:04}-{m:02}-{day:02}T{:02}:{:02}:{:02}.{:03}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60,
        d.subsec_millis()
    )
}

/// The proleptic Gregorian date of a day count since 1970-01-01 (H. Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (if m <= 2 { y + 1 } else { y }, m, d)
}

/// Why a run's manifest (`manifest.json`, a shard's `shards/shard-K-of-N.json`) could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    /// The file could not be read: missing, not a plain file ([`super::open_plain`]), too large
    /// ([`super::MAX_RUN_FILE_BYTES`]), not UTF-8.
    #[error("{}: cannot read it: {err}", path.display())]
    Read {
        /// The manifest.
        path: std::path::PathBuf,
        /// The error.
        err: std::io::Error,
    },
    /// The file is not JSON, or not a whipple manifest.
    #[error("{}: not a whipple manifest ({err})", path.display())]
    Parse {
        /// The manifest.
        path: std::path::PathBuf,
        /// The error.
        err: serde_json::Error,
    },
}

/// The JSON of the manifest at `path`, as it is (for the readers that need only a few of its keys,
/// such as `study.text`, from a manifest of any version): read as a plain file (never through a
/// link, never waiting on a FIFO) and at most [`super::MAX_RUN_FILE_BYTES`].
///
/// # Errors
///
/// [`ManifestError`], naming the file.
pub fn read_json(path: &std::path::Path) -> Result<serde_json::Value, ManifestError> {
    serde_json::from_str(&read_text(path)?).map_err(|err| ManifestError::Parse {
        path: path.to_path_buf(),
        err,
    })
}

/// The manifest at `path`, read as [`read_json`] reads it.
///
/// # Errors
///
/// [`ManifestError`], naming the file.
pub fn read(path: &std::path::Path) -> Result<Manifest, ManifestError> {
    serde_json::from_str(&read_text(path)?).map_err(|err| ManifestError::Parse {
        path: path.to_path_buf(),
        err,
    })
}

fn read_text(path: &std::path::Path) -> Result<String, ManifestError> {
    super::open_plain(path)
        .and_then(|f| crate::doc::read_bounded(f, super::MAX_RUN_FILE_BYTES))
        .map_err(|err| ManifestError::Read {
            path: path.to_path_buf(),
            err,
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn dates() {
        assert_eq!(rfc3339(UNIX_EPOCH), "1970-01-01T00:00:00.000Z");
        let t = UNIX_EPOCH + Duration::from_millis(951_782_400_000 + 3_723_004);
        assert_eq!(rfc3339(t), "2000-02-29T01:02:03.004Z");
        assert_eq!(civil_from_days(20_000), (2024, 10, 4));
    }

    #[test]
    fn sha256_of_abc() {
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        let long = vec![7u8; 3 << 20];
        let (sha, len) = sha256_reader(&long[..]).unwrap();
        assert_eq!((sha, len), (sha256_hex(&long), 3 << 20));
    }
}
