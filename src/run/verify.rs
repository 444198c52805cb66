//! The tables of complete results against their manifest: each table's length (every rerun, cheap)
//! and SHA-256 (`whipple run --verify`, which reads them all). Nothing here removes a file.

use std::path::Path;

use rayon::prelude::*;

use super::{RunError, io_err};
use crate::output::manifest::sha256_reader;
use crate::study::Study;

/// What [`verify`] found of one table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TableCheck {
    /// The table file, relative to the results folder.
    pub path: String,
    /// Its length in bytes.
    pub bytes: u64,
    /// `None` when its length and SHA-256 are those of the manifest; else what differs.
    pub damage: Option<String>,
}

/// Reads every table of the complete results of `study` in `out` and compares its length and
/// SHA-256 with the manifest's. Reads only.
///
/// # Errors
///
/// [`RunError::NothingToVerify`] when `out` holds no complete results or a manifest without
/// checksums; [`RunError::Conflict`] when they are another study's; I/O errors (a missing table is
/// a damaged one, not an error).
pub fn verify(study: &Study, out: &Path) -> Result<Vec<TableCheck>, RunError> {
    let dir = out.display().to_string();
    super::folder::check(out, false)?;
    let state = super::log::state_of(study);
    let Some(m) = super::folder::complete_results(out, &state)? else {
        return Err(RunError::NothingToVerify {
            dir,
            why: "it holds no complete results (no manifest.json)".to_string(),
        });
    };
    if m.table_files.is_empty() && !m.tables.is_empty() {
        return Err(RunError::NothingToVerify {
            dir,
            why: "its manifest.json records no checksums (written by an earlier whipple)"
                .to_string(),
        });
    }
    m.table_files
        .par_iter()
        .map(|t| {
            if !super::folder::inside(&t.path) {
                return Ok(TableCheck {
                    path: t.path.clone(),
                    bytes: 0,
                    damage: Some("the manifest names it outside the results folder".to_string()),
                });
            }
            let path = out.join(&t.path);
            let f = match super::folder::open_plain(&path) {
                Ok(f) => f,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                    return Ok(TableCheck {
                        path: t.path.clone(),
                        bytes: 0,
                        damage: Some("the file is missing".to_string()),
                    });
                }
                Err(e) => return Err(io_err(&path, e)),
            };
            let (sha256, bytes) = sha256_reader(f).map_err(|e| io_err(&path, e))?;
            let damage = if bytes != t.bytes {
                Some(format!("{bytes} bytes, not the {} bytes", t.bytes))
            } else if sha256 != t.sha256 {
                Some(format!(
                    "its SHA-256 is {}, not {}",
                    super::short(&sha256),
                    super::short(&t.sha256)
                ))
            } else {
                None
            };
            Ok(TableCheck {
                path: t.path.clone(),
                bytes,
                damage,
            })
        })
        .collect()
}
