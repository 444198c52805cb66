//! `whipple check`'s estimate of a run's wall time on this machine: designs spread evenly over the
//! study (design `j` of `n` is index ⌊j·D/n⌋) computed as a run computes them (the current rayon
//! pool, each design's row, then the blocks' Arrow batches, Parquet row groups (encoded, not written)
//! and CSV text as the study's formats ask),
//! timed; 1024 designs first, twice as many until the timing takes at least
//! [`ESTIMATE_MIN_SECONDS`] or every design has been computed.
//!
//! Memory stays bounded whatever the study asks: an eigenvalue table of more than
//! [`EIGEN_SPEEDS_TIMED`] speeds is timed at that many of its speeds (spread over them) and once
//! without, and its cost per speed scaled to all of them (a 10⁵-speed table would otherwise hold
//! 10⁸ rows per round); Parquet is encoded block by block and dropped, never all batches at once.

use std::time::Instant;

use rayon::prelude::*;

use super::{RunError, design_table, evaluate_design};
use arrow_array::RecordBatch;

use crate::analysis::AnalysisSpec;
use crate::output::{EigenTable, Format, ParquetCompression, Rows, ipc, parquet_encoder};
use crate::study::{Study, spread};

/// The designs timed first.
pub const ESTIMATE_FIRST_DESIGNS: u64 = 1024;
/// The timing is long enough once it takes this long (seconds).
pub const ESTIMATE_MIN_SECONDS: f64 = 0.2;
/// Designs per block of the estimate, as a rayon task.
const BLOCK: u64 = 256;
/// The most eigenvalue-table speeds computed per design by the estimate (see the module).
pub const EIGEN_SPEEDS_TIMED: usize = 64;

/// What [`estimate`] measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The designs timed (the last, long enough, round).
    pub designs_timed: u64,
    /// Their computation's wall time (seconds).
    pub seconds: f64,
    /// Designs per second on this pool.
    pub designs_per_second: f64,
    /// The study's designs at that rate (seconds).
    pub wall_seconds: f64,
    /// The worker threads of the pool.
    pub threads: usize,
    /// The expected size (bytes) of the designs table's CSV file(s), where the study writes CSV:
    /// the timed designs' CSV rows, whose text the estimate makes anyway, per design, times the
    /// study's designs, and a header per file.
    pub csv_designs_bytes: Option<u64>,
    /// The same for the eigenvalue table's CSV (its rows at the timed speeds scaled to all).
    pub csv_eigen_bytes: Option<u64>,
}

/// Times `study`'s designs on the current rayon pool (see the module): the rate, and the whole
/// study's wall time at that rate.
///
/// # Errors
///
/// [`RunError::Encode`] when a block's rows do not make a batch (a bug).
pub fn estimate(study: &Study) -> Result<Estimate, RunError> {
    let total = study.designs();
    let speeds = study.analysis.eigen_speeds.len();
    // A long eigenvalue table: timed at a few of its speeds, and without.
    let (timed, without) = if speeds > EIGEN_SPEEDS_TIMED {
        let mut few = study.analysis.clone();
        few.eigen_speeds = (0..EIGEN_SPEEDS_TIMED as u64)
            .map(|j| {
                study.analysis.eigen_speeds
                    [spread(j, EIGEN_SPEEDS_TIMED as u64, speeds as u64) as usize]
            })
            .collect();
        let mut none = study.analysis.clone();
        none.eigen_speeds.clear();
        (few, Some(none))
    } else {
        (study.analysis.clone(), None)
    };
    let mut n = ESTIMATE_FIRST_DESIGNS.min(total);
    loop {
        let start = Instant::now();
        let csv = time_designs(study, &timed, n)?;
        let mut seconds = start.elapsed().as_secs_f64();
        if seconds >= ESTIMATE_MIN_SECONDS || n >= total {
            if let Some(none) = &without {
                let start = Instant::now();
                time_designs(study, none, n)?;
                let base = start.elapsed().as_secs_f64();
                let per_speed = (seconds - base).max(0.0) / EIGEN_SPEEDS_TIMED as f64;
                seconds = base + per_speed * speeds as f64;
            }
            let rate = n as f64 / seconds.max(1e-9);
            let (csv_designs_bytes, csv_eigen_bytes) = csv_sizes(study, &timed, n, csv);
            return Ok(Estimate {
                designs_timed: n,
                seconds,
                designs_per_second: rate,
                wall_seconds: total as f64 / rate,
                threads: rayon::current_num_threads(),
                csv_designs_bytes,
                csv_eigen_bytes,
            });
        }
        n = n.saturating_mul(2).min(total);
    }
}

/// The CSV files' sizes of [`Estimate`] from the `bytes` (designs, eigenvalues) of the CSV rows of
/// `n` designs timed with `timed`.
fn csv_sizes(
    study: &Study,
    timed: &AnalysisSpec,
    n: u64,
    bytes: (u64, u64),
) -> (Option<u64>, Option<u64>) {
    if !study.formats.contains(&Format::Csv) || n == 0 {
        return (None, None);
    }
    let files = match study.layout {
        crate::output::Layout::Dataset => super::part_count(study),
        crate::output::Layout::Files => 1,
    };
    let scale = |b: u64, header: usize| {
        let rows = b as f64 / n as f64 * study.designs() as f64;
        let headers = (header as u64).saturating_mul(files);
        (rows.round().min(u64::MAX as f64) as u64).saturating_add(headers)
    };
    let designs = scale(bytes.0, design_table(study).csv_header().len());
    let speeds = study.analysis.eigen_speeds.len();
    let eigen = (speeds > 0).then(|| {
        let per_speed = bytes.1 as f64 / timed.eigen_speeds.len().max(1) as f64;
        scale(
            (per_speed * speeds as f64).round() as u64,
            EigenTable::new(&study.text).csv_header().len(),
        )
    });
    (Some(designs), eigen)
}

/// Computes `n` designs spread over the study with `analysis`, with their tables' bytes, and drops
/// them; the bytes of their CSV rows (designs, eigenvalues), where the study writes CSV.
fn time_designs(study: &Study, analysis: &AnalysisSpec, n: u64) -> Result<(u64, u64), RunError> {
    let total = study.designs();
    let designs = design_table(study);
    let eigen = EigenTable::new(&study.text);
    let arrow = study.formats.contains(&Format::Arrow) || study.formats.contains(&Format::Parquet);
    let csv = study.formats.contains(&Format::Csv);
    let parquet = study.formats.contains(&Format::Parquet);
    let with_eigen = !analysis.eigen_speeds.is_empty();
    (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .map(|b| -> Result<(u64, u64), RunError> {
            let (lo, hi) = (b * BLOCK, ((b + 1) * BLOCK).min(n));
            let first = spread(lo, n, total);
            let mut rows = Rows::with_capacity(first, study.param_count(), (hi - lo) as usize);
            let mut bike = study.base.clone();
            for j in lo..hi {
                let cursor = study.cursor(spread(j, n, total));
                study.apply(&cursor, &mut bike);
                let at = rows.values.len();
                study.values_into(&cursor, &mut rows.values);
                let r = evaluate_design(
                    study,
                    analysis,
                    &bike,
                    &rows.values[at..],
                    cursor.index,
                    &mut rows.eigen,
                    Some(&mut rows.extra),
                );
                rows.records.push(r);
            }
            let bad = |err| RunError::Encode { first, err };
            let mut kept: Vec<RecordBatch> = Vec::new();
            if arrow {
                let batch = designs.batch(&rows).map_err(bad)?;
                std::hint::black_box(ipc::encode(&batch).map_err(bad)?);
                let eigen_batch = if with_eigen {
                    let batch = eigen.batch(&rows).map_err(bad)?;
                    std::hint::black_box(ipc::encode(&batch).map_err(bad)?);
                    Some(batch)
                } else {
                    None
                };
                if parquet {
                    kept.push(batch);
                    kept.extend(eigen_batch);
                }
            }
            let mut csv_bytes = (0, 0);
            if csv {
                let mut text = Vec::new();
                designs.csv(&rows, &mut text);
                csv_bytes.0 = text.len() as u64;
                if with_eigen {
                    eigen.csv(&rows, &mut text);
                }
                csv_bytes.1 = text.len() as u64 - csv_bytes.0;
                std::hint::black_box(text);
            }
            // Parquet: this block's row groups, encoded and dropped (a run encodes a chunk's).
            for batch in &kept {
                let at = |err| RunError::Parquet { err };
                let mut encoder =
                    parquet_encoder(&batch.schema(), ParquetCompression::Snappy).map_err(at)?;
                std::hint::black_box(encoder.encode(&[batch]).map_err(at)?);
                std::hint::black_box(encoder.finish().map_err(at)?);
            }
            Ok(csv_bytes)
        })
        .try_reduce(|| (0, 0), |a, b| Ok((a.0 + b.0, a.1 + b.1)))
}

/// What [`estimate_searches`] measured of one search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchEstimate {
    /// The most evaluations it can spend: its starts (looked for among 8× as many of the best)
    /// and `starts × budget` (each start may pass its budget by one simplex, n + 1 points).
    pub evaluations: u64,
    /// One evaluation's time on this machine (seconds).
    pub seconds_each: f64,
    /// The most wall time it can take (seconds): the starts run in parallel, each on its own.
    pub wall_seconds: f64,
}

/// Times an evaluation of each of the study's searches (a design with margins and the margin
/// certificate, at up to 64 designs spread over the study) and bounds its wall time by its budget.
/// A search may converge long before its budget; the bound is what `check` warns of.
pub fn estimate_searches(study: &Study) -> Vec<SearchEstimate> {
    let total = study.designs();
    let axes = super::search::variables(study).len() as u64;
    let threads = rayon::current_num_threads().max(1) as u64;
    study
        .searches
        .iter()
        .map(|spec| {
            let n = 64.min(total).max(1);
            let start = Instant::now();
            for j in 0..n {
                let values = study.values(spread(j, n, total));
                std::hint::black_box(super::search::objective(study, spec, &values));
            }
            let each = start.elapsed().as_secs_f64() / n as f64;
            let per_start = spec.budget.saturating_add(axes + 1);
            // Starts are designs of the table: no more than it has.
            let starts = spec.starts.min(total);
            let candidates = spec.starts.saturating_mul(8).min(total);
            let evaluations = starts.saturating_mul(per_start).saturating_add(candidates);
            let rounds = starts.div_ceil(threads);
            let wall =
                each * (rounds as f64 * per_start as f64 + candidates as f64 / threads as f64);
            SearchEstimate {
                evaluations,
                seconds_each: each,
                wall_seconds: wall,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_indices_start_at_zero_and_stay_below_the_total() {
        assert_eq!(spread(0, 4, 10), 0);
        assert_eq!(spread(3, 4, 10), 7);
        assert_eq!(spread(5, 10, 10), 5);
        let big = 1_000_000_000_000_000_000;
        assert!(spread(1023, 1024, big) < big);
    }
}
