//! `whipple check`'s estimate of a run's wall time on this machine: designs spread evenly over the
//! study (design `j` of `n` is index ⌊j·D/n⌋) computed as a run computes them (the current rayon
//! pool, each design's row, then the blocks' Arrow batches, Parquet row groups (encoded, not written)
//! and CSV text as the study's formats ask),
//! timed; 1024 designs first, twice as many until the timing takes at least
//! [`ESTIMATE_MIN_SECONDS`] or every design has been computed.

use std::time::Instant;

use rayon::prelude::*;

use super::{RunError, design_table, evaluate_design};
use arrow_array::RecordBatch;

use crate::output::{EigenTable, Format, ParquetCompression, Rows, ipc, parquet_encoder};
use crate::study::{Study, spread};

/// The designs timed first.
pub const ESTIMATE_FIRST_DESIGNS: u64 = 1024;
/// The timing is long enough once it takes this long (seconds).
pub const ESTIMATE_MIN_SECONDS: f64 = 0.2;
/// Designs per block of the estimate, as a rayon task.
const BLOCK: u64 = 256;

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
}

/// Times `study`'s designs on the current rayon pool (see the module): the rate, and the whole
/// study's wall time at that rate.
///
/// # Errors
///
/// [`RunError::Encode`] when a block's rows do not make a batch (a bug).
pub fn estimate(study: &Study) -> Result<Estimate, RunError> {
    let total = study.designs();
    let mut n = ESTIMATE_FIRST_DESIGNS.min(total);
    loop {
        let start = Instant::now();
        time_designs(study, n)?;
        let seconds = start.elapsed().as_secs_f64();
        if seconds >= ESTIMATE_MIN_SECONDS || n >= total {
            let rate = n as f64 / seconds.max(1e-9);
            return Ok(Estimate {
                designs_timed: n,
                seconds,
                designs_per_second: rate,
                wall_seconds: total as f64 / rate,
                threads: rayon::current_num_threads(),
            });
        }
        n = n.saturating_mul(2).min(total);
    }
}

/// Computes `n` designs spread over the study, with their tables' bytes, and drops them.
fn time_designs(study: &Study, n: u64) -> Result<(), RunError> {
    let total = study.designs();
    let designs = design_table(study);
    let eigen = EigenTable::new(&study.text);
    let arrow = study.formats.contains(&Format::Arrow) || study.formats.contains(&Format::Parquet);
    let csv = study.formats.contains(&Format::Csv);
    let parquet = study.formats.contains(&Format::Parquet);
    let with_eigen = !study.analysis.eigen_speeds.is_empty();
    // Each block's batches (designs, eigenvalues) where Parquet is written, encoded together after.
    type Batches = Vec<(RecordBatch, Option<RecordBatch>)>;
    let blocks: Vec<Batches> = (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .map(|b| -> Result<Batches, RunError> {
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
                    &study.analysis,
                    &bike,
                    &rows.values[at..],
                    cursor.index,
                    &mut rows.eigen,
                    Some(&mut rows.extra),
                );
                rows.records.push(r);
            }
            let bad = |err| RunError::Encode { first, err };
            let mut kept = Vec::new();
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
                    kept.push((batch, eigen_batch));
                }
            }
            if csv {
                let mut text = Vec::new();
                designs.csv(&rows, &mut text);
                if with_eigen {
                    eigen.csv(&rows, &mut text);
                }
                std::hint::black_box(text);
            }
            Ok(kept)
        })
        .collect::<Result<_, _>>()?;
    // Parquet: the row groups of all of them, the columns in parallel, as a run encodes a chunk's.
    let batches: Batches = blocks.into_iter().flatten().collect();
    let designs_batches: Vec<&RecordBatch> = batches.iter().map(|b| &b.0).collect();
    let eigen_batches: Vec<&RecordBatch> = batches.iter().filter_map(|b| b.1.as_ref()).collect();
    for group in [designs_batches, eigen_batches] {
        if let Some(first) = group.first() {
            let at = |err| RunError::Parquet { err };
            let mut encoder =
                parquet_encoder(&first.schema(), ParquetCompression::Snappy).map_err(at)?;
            std::hint::black_box(encoder.encode(&group).map_err(at)?);
            std::hint::black_box(encoder.finish().map_err(at)?);
        }
    }
    Ok(())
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
