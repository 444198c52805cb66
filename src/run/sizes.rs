//! What a study will write: the expected size of its designs table (`whipple check`), of all its
//! tables, and whether they fit the results folder's disk (`whipple run`).

use std::path::Path;

use super::RunError;
use crate::analysis::ResultColumn;
use crate::output::{Format, Layout};
use crate::study::Study;

/// The expected size of the designs table in each format (bytes), for `check`: Arrow closely (up to
/// the reasons of invalid rows), CSV roughly, Parquet as an upper bound (the Arrow size; it depends on
/// how well the values compress).
pub fn expected_sizes(study: &Study) -> Vec<(Format, u64)> {
    let n = study.designs();
    let p = study.param_count() as u64;
    let r = ResultColumn::of(&study.analysis).len() as u64;
    // The derived and sensitivity columns: floats, nullable.
    let e = super::extra_columns(study).len() as u64;
    // Arrow: u64 index, p floats, status (offset + 2 or 7 bytes), reason (offset), r - 1 floats and a
    // u32, e floats, the validity bitmaps of r + e + 1 nullable columns, per-batch padding.
    let arrow_row = 8 + 8 * p + 4 + 2 + 4 + (r - 1) * 8 + 4 + 8 * e + (r + e + 1).div_ceil(8);
    // CSV: the digits of the index, ~18 characters per float, the status, commas.
    let csv_row = n.max(1).ilog10() as u64 + 2 + 19 * p + 3 + 1 + r * 14 + 19 * e + 1;
    Format::ALL
        .into_iter()
        .map(|f| {
            (
                f,
                n.saturating_mul(match f {
                    Format::Arrow | Format::Parquet => arrow_row,
                    Format::Csv => csv_row,
                }),
            )
        })
        .collect()
}

/// The expected size (bytes) of every file a run of `study` writes at once: each table in each of
/// its formats, and the Arrow copies that `partial/` holds for resuming when Parquet is written
/// without Arrow. Like [`expected_sizes`]: Arrow closely, CSV roughly, Parquet as an upper bound.
pub fn expected_table_sizes(study: &Study) -> Vec<(String, u64)> {
    let mut formats = study.formats.clone();
    let dataset = study.layout == Layout::Dataset;
    if formats.contains(&Format::Parquet) && !formats.contains(&Format::Arrow) && !dataset {
        formats.push(Format::Arrow);
    }
    // The files of a table: `designs.arrow`, or the parts `designs/*.arrow` of the dataset layout.
    let name = |table: &str, f: Format| match dataset {
        true => format!("{table}/*.{}", f.extension()),
        false => format!("{table}.{}", f.extension()),
    };
    // Each Arrow file carries its schema twice (header, footer) with the study text, a Parquet file
    // once as Arrow IPC in base64 beside the text itself: about 7/6 of that. Once per file, and the
    // dataset layout has a file per part.
    let files = if dataset { super::part_count(study) } else { 1 };
    let overhead = |schema: &arrow_schema::SchemaRef, f: Format| -> u64 {
        let arrow = crate::output::ipc::file_overhead(schema);
        let each = match f {
            Format::Arrow => arrow,
            Format::Parquet => arrow.saturating_mul(7) / 6,
            Format::Csv => 0,
        };
        each.saturating_mul(files)
    };
    let design_schema = super::design_table(study).schema;
    let eigen_schema = crate::output::EigenTable::new(&study.text).schema;
    let mut out = Vec::new();
    for (f, b) in expected_sizes(study) {
        if formats.contains(&f) {
            out.push((
                name("designs", f),
                b.saturating_add(overhead(&design_schema, f)),
            ));
        }
    }
    let speeds = study.analysis.eigen_speeds.len() as u64;
    if speeds > 0 {
        let rows = study.designs().saturating_mul(4 * speeds);
        // Arrow: design, speed, re, im (8 bytes each), the mode (offset and about 7 characters).
        // CSV: the design's digits, three floats of ~18 characters, the mode, commas.
        let digits = study.designs().max(1).ilog10() as u64 + 1;
        for f in Format::ALL {
            if formats.contains(&f) {
                let row = match f {
                    Format::Arrow | Format::Parquet => 43,
                    Format::Csv => digits + 3 * 19 + 8 + 1,
                };
                out.push((
                    name("eigenvalues", f),
                    rows.saturating_mul(row)
                        .saturating_add(overhead(&eigen_schema, f)),
                ));
            }
        }
    }
    out
}

/// The bytes of the dataset-layout parts already in `out` (a resumed run's, or other shards').
fn parts_held(out: &Path) -> u64 {
    ["designs", "eigenvalues"]
        .iter()
        .filter_map(|t| std::fs::read_dir(out.join(t)).ok())
        .flat_map(|d| d.flatten())
        .filter(|e| e.file_name().to_string_lossy().starts_with("part-"))
        .filter_map(|e| e.metadata().ok())
        .map(|m| m.len())
        .sum()
}

/// The bytes available to an unprivileged writer on the file system of `path`, or of the nearest
/// folder above it that exists.
///
/// # Errors
///
/// What `statvfs` says.
pub fn free_space(path: &Path) -> std::io::Result<u64> {
    let existing = path
        .ancestors()
        .find(|a| !a.as_os_str().is_empty() && a.exists())
        .unwrap_or(Path::new("."));
    let s = rustix::fs::statvfs(existing)?;
    Ok(s.f_bavail.saturating_mul(s.f_frsize))
}

/// [`RunError::NoSpace`] when the tables a run of `study` in `out` (or of its `shard`) would write (less what its
/// files there already hold, an interrupted run's tables, unless they are to be removed: `fresh`) cannot fit the free space of its disk.
///
/// # Errors
///
/// [`RunError::NoSpace`]; the error of `statvfs`.
pub fn check_space(
    study: &Study,
    out: &Path,
    fresh: bool,
    shard: Option<super::Shard>,
) -> Result<(), RunError> {
    let mut total = expected_table_sizes(study)
        .iter()
        .fold(0u64, |a, (_, b)| a.saturating_add(*b));
    // A shard writes its parts' share.
    if let Some(s) = shard {
        let mine: u64 = s
            .parts(super::part_count(study))
            .map(|p| {
                let d = super::shard::part_designs(study, p);
                d.end - d.start
            })
            .sum();
        total = (total as f64 * mine as f64 / study.designs().max(1) as f64).ceil() as u64;
    }
    let held: u64 = super::owned_files()
        .iter()
        .flat_map(|f| [out.join(f), out.join(super::PARTIAL).join(f)])
        .filter(|_| !fresh)
        .filter_map(|p| std::fs::metadata(p).ok())
        .map(|m| m.len())
        .sum::<u64>()
        + if fresh { 0 } else { parts_held(out) };
    let needed = total.saturating_sub(held);
    let free = free_space(out).map_err(|e| super::io_err(out, e))?;
    if needed > free {
        return Err(RunError::NoSpace {
            dir: out.display().to_string(),
            needed,
            free,
        });
    }
    Ok(())
}
