//! One design of a finished run as a bike: the study rebuilt from the texts that `manifest.json`
//! recorded (not from the files as they are now), then [`Study::design`] (`whipple design`).
//!
//! The bike is the study's base bike (with its rider combined into B, `rider =`), the `[set]` values
//! and the axis values of the design, named `<study> design <index>`; written at full precision, it
//! gives `whipple analyze` the design's row to the last digit. [`Which`] names the design: an index of
//! the designs table, or a row of a search table (`search:ROW`, a row of `search.arrow`).

use std::path::{Path, PathBuf};

use crate::bike::Bike;
use crate::output::manifest::Manifest;
use crate::study::{Limits, Recorded, Study, StudyError};

use super::PARTIAL;

/// Which design of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Which {
    /// A design index (the `design` column of the designs table).
    Design(u64),
    /// A row of the run's search table (`search.arrow`).
    Search(u64),
}

impl std::fmt::Display for Which {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Which::Design(i) => write!(f, "{i}"),
            Which::Search(r) => write!(f, "search:{r}"),
        }
    }
}

/// A design of a finished run, as a bike.
#[derive(Debug, Clone)]
pub struct DesignBike {
    /// The bike, named `<study> design <index>`.
    pub bike: Bike,
    /// The design index.
    pub index: u64,
    /// The study, rebuilt from the run's recorded texts.
    pub study: Study,
    /// What the reader should know: a file read from disk because the manifest did not record it, a
    /// run made by another version of whipple.
    pub notes: Vec<String>,
}

/// Why a design cannot be taken from a results folder.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The results folder is not there.
    #[error("{dir}: no such results folder")]
    NoFolder {
        /// The folder.
        dir: String,
    },
    /// The folder holds no finished run.
    #[error("{dir}: not the results of a finished run: {why}")]
    NotFinished {
        /// The folder.
        dir: String,
        /// What it holds instead.
        why: String,
    },
    /// `manifest.json` cannot be read or is not whipple's.
    #[error("{path}: {why}")]
    Manifest {
        /// The manifest file.
        path: String,
        /// What is wrong.
        why: String,
    },
    /// The recorded study no longer loads (e.g. a key a later whipple refuses).
    #[error("{dir}: the study recorded in manifest.json does not load: {source}")]
    Study {
        /// The folder.
        dir: String,
        /// The study's error.
        source: Box<StudyError>,
    },
    /// The recorded study gives another design count than the run recorded.
    #[error(
        "{dir}: the study recorded in manifest.json has {study} designs, but the run recorded {run}: \
         the designs of this whipple are not those of the run"
    )]
    Count {
        /// The folder.
        dir: String,
        /// The study's design count.
        study: u64,
        /// The manifest's.
        run: u64,
    },
    /// The index is not a design of the run.
    #[error("{dir}: design {index} is out of range: the run has {count} designs (0 to {last})", last = count.saturating_sub(1))]
    OutOfRange {
        /// The folder.
        dir: String,
        /// The index asked for.
        index: u64,
        /// The design count.
        count: u64,
    },
    /// `search:ROW` of a run without a search table.
    #[error("{dir}: this run has no search table (search.arrow), so `{which}` names no design")]
    NoSearchTable {
        /// The folder.
        dir: String,
        /// What was asked for.
        which: Which,
    },
}

/// The bike of design `which` of the finished run in `results` (see the module documentation).
///
/// # Errors
///
/// [`ExportError`]: no folder, no finished run in it (no `manifest.json`, or an unfinished run in
/// `partial/`), an unreadable manifest, a recorded study that no longer loads or gives another design
/// count, an index out of range, `search:ROW` without a search table.
pub fn design_bike(results: &Path, which: Which) -> Result<DesignBike, ExportError> {
    let dir = results.display().to_string();
    let (manifest, notes) = read_manifest(results)?;
    let study = rebuild(results, &manifest)?;
    let mut notes = notes;
    if study.rider.is_some() && manifest.rider.is_none() {
        notes.push(format!(
            "{}: manifest.json records no rider file (written by an earlier whipple): the rider is \
             read from {} as it is now",
            dir,
            study
                .rider
                .as_ref()
                .map_or(String::new(), |r| r.path.display().to_string())
        ));
    }
    let index = match which {
        Which::Design(i) => i,
        Which::Search(row) => {
            let path = results.join("search.arrow");
            if !path.exists() {
                return Err(ExportError::NoSearchTable { dir, which });
            }
            let values = search_row(&path, &study, row)?;
            let mut bike = super::search::design_at(&study, &values);
            bike.name = format!("{} search row {row}", study.name);
            bike.about = Some(about(
                &study,
                &format!("Row {row} of search.arrow"),
                &values,
            ));
            return Ok(DesignBike {
                bike,
                index: row,
                study,
                notes,
            });
        }
    };
    let count = study.designs();
    if index >= count {
        return Err(ExportError::OutOfRange { dir, index, count });
    }
    let mut bike = study.design(index);
    bike.name = format!("{} design {index}", study.name);
    bike.about = Some(about(
        &study,
        &format!("Design {index}"),
        &study.values(index),
    ));
    Ok(DesignBike {
        bike,
        index,
        study,
        notes,
    })
}

/// The manifest of the finished run in `results`, and a note when another version wrote it.
fn read_manifest(results: &Path) -> Result<(Manifest, Vec<String>), ExportError> {
    let dir = results.display().to_string();
    if !results.is_dir() {
        return Err(if results.exists() {
            ExportError::NotFinished {
                dir,
                why: "it is not a folder".to_string(),
            }
        } else {
            ExportError::NoFolder { dir }
        });
    }
    let path = results.join("manifest.json");
    if !path.is_file() {
        let partial = results.join(PARTIAL);
        let why = if partial.join("manifest.json").is_file() {
            "its run was stopped while moving its finished tables out of partial/; run the same \
             `whipple run` again to finish it"
        } else if partial.is_dir() {
            "it holds an unfinished run in partial/ and no manifest.json; run the same `whipple run` \
             again to finish it"
        } else {
            "it holds no manifest.json"
        };
        return Err(ExportError::NotFinished {
            dir,
            why: why.to_string(),
        });
    }
    let bad = |why: String| ExportError::Manifest {
        path: path.display().to_string(),
        why,
    };
    let manifest = crate::output::manifest::read(&path).map_err(|e| match e {
        crate::output::manifest::ManifestError::Read { err, .. } => {
            bad(format!("cannot read it: {err}"))
        }
        crate::output::manifest::ManifestError::Parse { err, .. } => {
            bad(format!("not a whipple manifest ({err})"))
        }
    })?;
    let mut notes = Vec::new();
    if manifest.version != env!("CARGO_PKG_VERSION") {
        notes.push(format!(
            "{dir}: the run was made by whipple {}, this is {}: the design is rebuilt from the \
             recorded study with this version",
            manifest.version,
            env!("CARGO_PKG_VERSION")
        ));
    }
    Ok((manifest, notes))
}

/// The study of a run, from the study, bike and rider texts its manifest recorded.
fn rebuild(results: &Path, m: &Manifest) -> Result<Study, ExportError> {
    let dir = results.display().to_string();
    let study = recorded_study(m).map_err(|e| ExportError::Study {
        dir: dir.clone(),
        source: Box::new(e),
    })?;
    // A pilot's design count is its own; its designs are the study's, by their index.
    let designs = m.pilot.map_or(m.designs, |p| p.of);
    if study.designs() != designs {
        return Err(ExportError::Count {
            dir,
            study: study.designs(),
            run: designs,
        });
    }
    Ok(study)
}

/// The study a manifest recorded, rebuilt from its study, bike and rider texts.
///
/// # Errors
///
/// The study's errors (a key a later whipple refuses).
pub(super) fn recorded_study(m: &Manifest) -> Result<Study, crate::study::StudyError> {
    let study_path = PathBuf::from(&m.study.path);
    let bike_path = PathBuf::from(&m.bike.path);
    let rider_path = m.rider.as_ref().map(|r| PathBuf::from(&r.path));
    let recorded = Recorded {
        bike: Some((bike_path.as_path(), m.bike.text.as_str())),
        rider: rider_path
            .as_deref()
            .zip(m.rider.as_ref().map(|r| r.text.as_str())),
    };
    let limits = Limits {
        max_designs: u64::MAX,
    };
    Study::from_recorded(&m.study.text, &study_path, recorded, limits)
}

/// The free text of a design's bike: where it comes from (`what`, e.g. `Design 12`), its `[set]` and
/// varied values.
pub(super) fn about(study: &Study, what: &str, values: &[f64]) -> String {
    let values: Vec<String> = study
        .params()
        .zip(values)
        .map(|(p, v)| format!("{} = {v:?}", p.name))
        .collect();
    let mut s = format!("{what} of the study `{}`", study.name);
    if !values.is_empty() {
        s += &format!(": {}", values.join(", "));
    }
    if !study.set.is_empty() {
        let set: Vec<String> = study
            .set
            .iter()
            .map(|(n, v)| format!("{n} = {v:?}"))
            .collect();
        s += &format!("; [set] {}", set.join(", "));
    }
    s += &format!("; base bike `{}`", study.base.name);
    s
}

/// The varied parameters' values at row `row` of a search table.
fn search_row(path: &Path, study: &Study, row: u64) -> Result<Vec<f64>, ExportError> {
    let bad = |why: String| ExportError::Manifest {
        path: path.display().to_string(),
        why,
    };
    use arrow_array::cast::AsArray;
    use arrow_array::types::Float64Type;
    let batches =
        crate::output::ipc::read_file(path).map_err(|e| bad(crate::doc::error_chain(&e)))?;
    let rows: u64 = batches.iter().map(|b| b.num_rows() as u64).sum();
    let mut at = row;
    let Some(batch) = batches.iter().find(|b| {
        let n = b.num_rows() as u64;
        if at < n {
            true
        } else {
            at -= n;
            false
        }
    }) else {
        return Err(bad(format!(
            "row {row} is out of range: the search table has {rows} rows (0 to {})",
            rows.saturating_sub(1)
        )));
    };
    study
        .params()
        .map(|p| {
            let col = batch
                .column_by_name(&p.name)
                .and_then(|c| c.as_primitive_opt::<Float64Type>())
                .ok_or_else(|| bad(format!("no column `{}` of f64", p.name)))?;
            Ok(col.value(at as usize))
        })
        .collect()
}
