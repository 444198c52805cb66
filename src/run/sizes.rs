//! What `whipple check` says a study will write: the expected size of its designs table.

use crate::analysis::ResultColumn;
use crate::output::Format;
use crate::study::Study;

/// The expected size of the designs table in each format (bytes), for `check`: Arrow closely (up to
/// the reasons of invalid rows), CSV roughly, Parquet as an upper bound (the Arrow size; it depends on
/// how well the values compress).
pub fn expected_sizes(study: &Study) -> Vec<(Format, u64)> {
    let n = study.designs();
    let p = study.param_count() as u64;
    let r = ResultColumn::of(&study.analysis).len() as u64;
    // Arrow: u64 index, p floats, status (offset + 2 or 7 bytes), reason (offset), r - 1 floats and a
    // u32, the validity bitmaps of r + 1 nullable columns, per-batch padding.
    let arrow_row = 8 + 8 * p + 4 + 2 + 4 + (r - 1) * 8 + 4 + (r + 1).div_ceil(8);
    // CSV: the digits of the index, ~18 characters per float, the status, commas.
    let csv_row = n.max(1).ilog10() as u64 + 2 + 19 * p + 3 + 1 + r * 14 + 1;
    Format::ALL
        .into_iter()
        .map(|f| {
            (
                f,
                n * match f {
                    Format::Arrow | Format::Parquet => arrow_row,
                    Format::Csv => csv_row,
                },
            )
        })
        .collect()
}
