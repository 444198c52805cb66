//! The bookkeeping of an unfinished run in `partial/`: `state.json` (what is being run) and the lines
//! of `progress.log` (each complete chunk and the table lengths after it).

use serde::{Deserialize, Serialize};

use crate::output::manifest::StatusCounts;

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
}

/// One line of `partial/progress.log`: a complete chunk and the file lengths after it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(super) struct Entry {
    pub(super) chunk: u64,
    pub(super) design_arrow: u64,
    pub(super) design_csv: u64,
    pub(super) eigen_arrow: u64,
    pub(super) eigen_csv: u64,
    pub(super) counts: StatusCounts,
    pub(super) eigen_rows: u64,
}

impl Entry {
    /// The line of the log: nine numbers, and a tenth (the excluded designs) when there are any.
    pub(super) fn line(&self) -> String {
        let excluded = match self.counts.excluded {
            0 => String::new(),
            n => format!(" {n}"),
        };
        format!(
            "{} {} {} {} {} {} {} {} {}{excluded}\n",
            self.chunk,
            self.design_arrow,
            self.design_csv,
            self.eigen_arrow,
            self.eigen_csv,
            self.counts.ok,
            self.counts.invalid,
            self.counts.failed,
            self.eigen_rows
        )
    }

    pub(super) fn parse(line: &str) -> Option<Entry> {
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
            },
            eigen_rows,
        })
    }
}
