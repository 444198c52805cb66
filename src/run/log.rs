//! The bookkeeping of an unfinished run in `partial/`: `state.json` (what is being run) and
//! `progress.log`, one JSON object per line: each complete chunk (the `files` layout) or part (the
//! dataset layout, a shard) with the table lengths after it, and the time the session that wrote it
//! had spent so far.

use serde::{Deserialize, Serialize};

use std::time::{Instant, SystemTime};

use super::Files;
use crate::output::manifest::{StatusCounts, TableFile, sha256_hex};
use crate::output::{Format, Layout};
use crate::study::Study;

/// What `partial/state.json` records, to refuse resuming a different study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct State {
    pub(super) version: String,
    pub(super) study_sha256: String,
    pub(super) bike_sha256: String,
    /// The rider file's, when the study has one (absent otherwise, as before riders).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) rider_sha256: Option<String>,
    pub(super) designs: u64,
    pub(super) chunk: u64,
    /// The dataset layout's chunks per part (absent in the `files` layout).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) part_chunks: Option<u64>,
    /// A pilot's: the design count of the whole study (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) pilot_of: Option<u64>,
}

/// The time a session (one `whipple run` process) had spent when it wrote a line: its number (from
/// 0, in the order of the sessions of one run) and its wall and CPU seconds so far.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub(super) struct SessionTime {
    pub(super) session: u64,
    pub(super) wall_seconds: f64,
    pub(super) cpu_seconds: f64,
}

/// The sessions of a run before this one, from every line of its log.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Sessions {
    /// How many sessions wrote a line.
    pub(super) count: u64,
    /// Their wall seconds, summed.
    pub(super) wall_seconds: f64,
    /// Their CPU seconds, summed.
    pub(super) cpu_seconds: f64,
}

impl Sessions {
    /// The sessions of the log `text`: the last time of each session, summed (a line cut by a kill
    /// is skipped).
    pub(super) fn of_log(text: &str) -> Sessions {
        let mut last: Vec<SessionTime> = Vec::new();
        for line in text.lines() {
            let Ok(t) = serde_json::from_str::<SessionTime>(line) else {
                continue;
            };
            match last.iter_mut().find(|l| l.session == t.session) {
                Some(l) => *l = t,
                None => last.push(t),
            }
        }
        Sessions {
            count: last.iter().map(|t| t.session + 1).max().unwrap_or(0),
            wall_seconds: last.iter().map(|t| t.wall_seconds).sum(),
            cpu_seconds: last.iter().map(|t| t.cpu_seconds).sum(),
        }
    }
}

/// A SHA-256 digest, written as lowercase hexadecimal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(super) struct Sha(pub(super) [u8; 32]);

impl Serialize for Sha {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&crate::output::manifest::hex(&self.0))
    }
}

impl<'de> Deserialize<'de> for Sha {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Sha, D::Error> {
        let text = String::deserialize(d)?;
        let bad = || serde::de::Error::custom("not a SHA-256 in hexadecimal");
        if text.len() != 64 {
            return Err(bad());
        }
        let mut out = [0u8; 32];
        for (k, byte) in out.iter_mut().enumerate() {
            *byte = u8::from_str_radix(text.get(2 * k..2 * k + 2).ok_or_else(bad)?, 16)
                .map_err(|_| bad())?;
        }
        Ok(Sha(out))
    }
}

/// One line of `partial/progress.log` in the `files` layout: a complete chunk and the file lengths
/// after it, with the SHA-256 of each resumable file's bytes up to there (so that bytes changed in
/// `partial/` before a resume are found, not carried into the final tables).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub(super) struct Entry {
    pub(super) chunk: u64,
    #[serde(rename = "designs_arrow_bytes")]
    pub(super) design_arrow: u64,
    #[serde(rename = "designs_csv_bytes")]
    pub(super) design_csv: u64,
    #[serde(rename = "eigenvalues_arrow_bytes")]
    pub(super) eigen_arrow: u64,
    #[serde(rename = "eigenvalues_csv_bytes")]
    pub(super) eigen_csv: u64,
    #[serde(rename = "status")]
    pub(super) counts: StatusCounts,
    #[serde(rename = "eigenvalue_rows")]
    pub(super) eigen_rows: u64,
    #[serde(flatten)]
    pub(super) time: SessionTime,
    /// The SHA-256 of the designs Arrow, designs CSV, eigenvalues Arrow, eigenvalues CSV files up to
    /// their lengths above (absent for a file not written, and in the logs of earlier versions).
    #[serde(
        rename = "designs_arrow_sha256",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub(super) design_arrow_sha: Option<Sha>,
    #[serde(
        rename = "designs_csv_sha256",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub(super) design_csv_sha: Option<Sha>,
    #[serde(
        rename = "eigenvalues_arrow_sha256",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub(super) eigen_arrow_sha: Option<Sha>,
    #[serde(
        rename = "eigenvalues_csv_sha256",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub(super) eigen_csv_sha: Option<Sha>,
}

impl Entry {
    /// The line of the log: one JSON object and a newline.
    pub(super) fn line(&self) -> String {
        serde_json::to_string(self).unwrap_or_default() + "\n"
    }

    /// A line of the log: a JSON object, or the nine (or ten, with excluded designs) numbers of
    /// the logs of earlier versions.
    pub(super) fn parse(line: &str) -> Option<Entry> {
        if line.starts_with('{') {
            return serde_json::from_str(line).ok();
        }
        let v: Vec<u64> = line
            .split(' ')
            .map(|x| x.parse().ok())
            .collect::<Option<_>>()?;
        let (fields, excluded) = match v[..] {
            [ref nine @ .., excluded] if v.len() == 10 => (nine, excluded),
            _ => (&v[..], 0),
        };
        let [
            chunk,
            design_arrow,
            design_csv,
            eigen_arrow,
            eigen_csv,
            ok,
            invalid,
            failed,
            eigen_rows,
        ] = fields[..]
        else {
            return None;
        };
        Some(Entry {
            chunk,
            design_arrow,
            design_csv,
            eigen_arrow,
            eigen_csv,
            counts: StatusCounts {
                ok,
                invalid,
                failed,
                excluded,
                ..StatusCounts::default()
            },
            eigen_rows,
            time: SessionTime::default(),
            ..Entry::default()
        })
    }
}

/// One line of the progress log of a dataset-layout run or a shard: a part written and renamed
/// into place, with its files.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct PartEntry {
    /// The part's number (its first chunk is `part × part_chunks`).
    pub(super) part: u64,
    /// Its first chunk.
    pub(super) first_chunk: u64,
    /// Its chunks.
    pub(super) chunks: u64,
    /// Its designs.
    pub(super) designs: u64,
    /// Its files, relative to the results folder, with their lengths and SHA-256.
    pub(super) files: Vec<TableFile>,
    pub(super) status: StatusCounts,
    pub(super) eigenvalue_rows: u64,
    #[serde(flatten)]
    pub(super) time: SessionTime,
}

impl PartEntry {
    /// The line of the log.
    pub(super) fn line(&self) -> String {
        serde_json::to_string(self).unwrap_or_default() + "\n"
    }
}

/// The CPU seconds this process has used (user and system), for the manifest.
pub(super) fn cpu_seconds() -> f64 {
    // SAFETY: `getrusage` only writes the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } != 0 {
        return 0.0;
    }
    let s = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    s(u.ru_utime) + s(u.ru_stime)
}

/// The clock of a session (this `whipple run` process): when it started, its wall and CPU time.
pub(super) struct Session {
    pub(super) started: SystemTime,
    clock: Instant,
    cpu: f64,
}

impl Session {
    pub(super) fn start() -> Session {
        Session {
            started: SystemTime::now(),
            clock: Instant::now(),
            cpu: cpu_seconds(),
        }
    }

    /// Wall seconds since the start.
    pub(super) fn wall(&self) -> f64 {
        self.clock.elapsed().as_secs_f64()
    }

    /// This session's time so far, as session number `session` of its run.
    pub(super) fn time(&self, session: u64) -> SessionTime {
        SessionTime {
            session,
            wall_seconds: self.wall(),
            cpu_seconds: (cpu_seconds() - self.cpu).max(0.0),
        }
    }
}

/// The files a study writes in `layout`: in the `files` layout, an Arrow file also when only
/// Parquet is asked (the source to rebuild it from on resume).
pub(super) fn files_of(study: &Study, layout: Layout) -> Files {
    let parquet = study.formats.contains(&Format::Parquet);
    Files {
        arrow: study.formats.contains(&Format::Arrow) || (parquet && layout == Layout::Files),
        csv: study.formats.contains(&Format::Csv),
        parquet,
        eigen: !study.analysis.eigen_speeds.is_empty(),
    }
}

/// What `partial/state.json` records of `study`.
pub(super) fn state_of(study: &Study) -> State {
    State {
        part_chunks: None,
        pilot_of: study.pilot_of(),
        version: env!("CARGO_PKG_VERSION").to_string(),
        study_sha256: sha256_hex(study.text.as_bytes()),
        bike_sha256: sha256_hex(study.bike_text.as_bytes()),
        rider_sha256: study.rider.as_ref().map(|r| sha256_hex(r.text.as_bytes())),
        designs: study.designs(),
        chunk: study.chunk,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_reads_back_and_old_lines_still_parse() {
        let e = Entry {
            chunk: 3,
            design_arrow: 100,
            design_csv: 200,
            eigen_arrow: 0,
            eigen_csv: 0,
            counts: StatusCounts {
                ok: 5,
                invalid: 1,
                failed: 0,
                excluded: 2,
                certified_exact: 1,
                neutral: 0,
            },
            eigen_rows: 0,
            time: SessionTime {
                session: 1,
                wall_seconds: 2.5,
                cpu_seconds: 4.75,
            },
            design_csv_sha: Some(Sha([0xab; 32])),
            ..Entry::default()
        };
        let line = e.line();
        assert!(line.contains(&format!("\"designs_csv_sha256\":\"{}\"", "ab".repeat(32))));
        assert!(!line.contains("designs_arrow_sha256"), "{line}");
        assert!(line.ends_with("}\n"), "{line}");
        assert_eq!(Entry::parse(line.trim_end()), Some(e));
        let old = Entry::parse("3 100 200 0 0 5 1 0 0 2").unwrap();
        assert_eq!(
            (old.chunk, old.design_csv, old.counts.excluded),
            (3, 200, 2)
        );
        assert_eq!(Entry::parse("3 100"), None);
        assert_eq!(Entry::parse("{\"chunk\":"), None);
    }

    #[test]
    fn sessions_sum_the_last_time_of_each() {
        let line = |session, wall_seconds, cpu_seconds| {
            Entry {
                time: SessionTime {
                    session,
                    wall_seconds,
                    cpu_seconds,
                },
                ..Entry::default()
            }
            .line()
        };
        let log = [
            line(0, 1.0, 2.0),
            line(0, 3.0, 5.0),
            line(1, 0.5, 1.0),
            "{\"chunk\":9,".to_string(),
        ]
        .concat();
        let s = Sessions::of_log(&log);
        assert_eq!(s.count, 2);
        assert_eq!(s.wall_seconds, 3.5);
        assert_eq!(s.cpu_seconds, 6.0);
        assert_eq!(Sessions::of_log("").count, 0);
    }
}
