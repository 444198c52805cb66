//! The files of a run's tables while it runs: each table's Arrow, CSV and Parquet writers, opened
//! anew or cut back to the last complete chunk, and the computed chunks appended to them.

use arrow_array::RecordBatch;
use arrow_ipc::writer::EncodedData;

use super::log::Entry;
use super::verify::Running;
use super::{Plan, RunError};
use crate::output::TableError;
use crate::output::ipc::{self, IpcFileWriter};
use crate::output::manifest::StatusCounts;
use crate::output::{CsvFileWriter, ParquetEncoder, ParquetFile, RowGroup, parquet_file};

/// The files of one table being written.
#[derive(Debug, Default)]
pub(super) struct Sinks {
    pub(super) arrow: Option<IpcFileWriter>,
    pub(super) csv: Option<CsvFileWriter>,
    pub(super) parquet: Option<ParquetFile>,
    /// The encoder of the Parquet file's row groups, taken by the workers while the run goes on.
    pub(super) encoder: Option<ParquetEncoder>,
    /// The SHA-256 of each file (its name, `designs.arrow`, …), kept up after each chunk.
    pub(super) digests: Vec<(String, Running)>,
}

impl Sinks {
    /// Appends a block's Arrow batch and CSV rows.
    pub(super) fn write(&mut self, out: &mut BlockTable) -> Result<(), RunError> {
        if let (Some(w), Some(e)) = (self.arrow.as_mut(), out.encoded.take()) {
            w.write_encoded(e)?;
        }
        if let Some(w) = self.csv.as_mut() {
            w.write(&out.csv)?;
        }
        Ok(())
    }

    /// Appends the Parquet row groups a chunk completed.
    pub(super) fn write_parquet(&mut self, groups: Vec<RowGroup>) -> Result<(), RunError> {
        if let Some(w) = self.parquet.as_mut() {
            w.append(groups)?;
        }
        Ok(())
    }

    /// The SHA-256 so far of the file of this table with extension `ext` (after [`Sinks::flush`]:
    /// of its bytes up to the lengths it returned).
    pub(super) fn digest_of(&self, ext: &str) -> Option<super::log::Sha> {
        self.digests
            .iter()
            .find(|(name, _)| name.ends_with(&format!(".{ext}")))
            .map(|(_, d)| super::log::Sha(d.digest_so_far()))
    }

    /// Flushes the resumable files; returns the Arrow and CSV lengths.
    pub(super) fn flush(&mut self) -> Result<(u64, u64), RunError> {
        let a = match self.arrow.as_mut() {
            Some(w) => w.flush()?,
            None => 0,
        };
        let c = match self.csv.as_mut() {
            Some(w) => w.flush()?,
            None => 0,
        };
        // The bytes flushed are final: every file is only appended to.
        for (_, d) in &mut self.digests {
            d.catch_up(None)?;
        }
        Ok((a, c))
    }
}

/// One table's part of a computed block: its Arrow batch encoded, the batch itself (for Parquet),
/// its CSV rows.
#[derive(Default)]
pub(super) struct BlockTable {
    pub(super) encoded: Option<EncodedData>,
    pub(super) batch: Option<RecordBatch>,
    pub(super) csv: Vec<u8>,
}

/// A computed block, ready to be appended.
#[derive(Default)]
pub(super) struct BlockOut {
    pub(super) designs: BlockTable,
    pub(super) eigen: BlockTable,
    pub(super) counts: StatusCounts,
    pub(super) eigen_rows: u64,
}

/// A computed chunk, ready to be appended: its blocks and the Parquet row groups it completed.
#[derive(Default)]
pub(super) struct ChunkOut {
    pub(super) blocks: Vec<BlockOut>,
    pub(super) design_groups: Vec<RowGroup>,
    pub(super) eigen_groups: Vec<RowGroup>,
}

impl Plan<'_> {
    /// Opens the table files: anew, or cut back to the last complete chunk.
    pub(super) fn open(&self, entry: Option<&Entry>) -> Result<(Sinks, Sinks), RunError> {
        let f = self.files;
        let mut tables = Vec::new();
        for (table, schema, header, eigen) in [
            (
                "designs",
                &self.designs.schema,
                self.designs.csv_header(),
                false,
            ),
            (
                "eigenvalues",
                &self.eigen.schema,
                self.eigen.csv_header(),
                true,
            ),
        ] {
            let mut s = Sinks::default();
            if eigen && !f.eigen {
                tables.push(s);
                continue;
            }
            let (alen, clen) = match entry {
                Some(e) if eigen => (e.eigen_arrow, e.eigen_csv),
                Some(e) => (e.design_arrow, e.design_csv),
                None => (0, 0),
            };
            let apath = self.path(table, "arrow");
            if f.arrow {
                s.arrow = Some(match entry {
                    Some(_) => IpcFileWriter::resume(&apath, schema, alen)?,
                    None => IpcFileWriter::create(&apath, schema)?,
                });
                s.digests.push((
                    format!("{table}.arrow"),
                    Running::open(apath.clone(), alen)?,
                ));
                let recorded = entry.and_then(|e| match eigen {
                    true => e.eigen_arrow_sha,
                    false => e.design_arrow_sha,
                });
                same_bytes(&s, "arrow", recorded, &apath, entry)?;
            }
            if f.csv {
                let cpath = self.path(table, "csv");
                s.csv = Some(match entry {
                    Some(_) => CsvFileWriter::resume(cpath.clone(), clen)?,
                    None => CsvFileWriter::create(cpath.clone(), &header)?,
                });
                s.digests
                    .push((format!("{table}.csv"), Running::open(cpath.clone(), clen)?));
                let recorded = entry.and_then(|e| match eigen {
                    true => e.eigen_csv_sha,
                    false => e.design_csv_sha,
                });
                same_bytes(&s, "csv", recorded, &cpath, entry)?;
            }
            if f.parquet {
                let ppath = self.path(table, "parquet");
                let (mut w, mut encoder) = parquet_file(&ppath, schema)?;
                if entry.is_some() {
                    // Parquet cannot be cut: rebuild it from the Arrow file, batch by batch (the
                    // same bytes as when a chunk's batches are encoded together).
                    for b in ipc::read_prefix(&apath, schema, alen)? {
                        let groups = encoder.encode(&[&b?]).map_err(|err| TableError::Parquet {
                            path: ppath.clone(),
                            err,
                        })?;
                        w.append(groups)?;
                    }
                }
                s.parquet = Some(w);
                s.encoder = Some(encoder);
                s.digests
                    .push((format!("{table}.parquet"), Running::open(ppath, 0)?));
            }
            tables.push(s);
        }
        let eigen = tables.pop().unwrap_or_default();
        let designs = tables.pop().unwrap_or_default();
        Ok((designs, eigen))
    }
}

/// [`RunError::Changed`] when the bytes of `path` that a resumed run keeps (those up to the chunk
/// of `entry`) are not those the log recorded for it.
fn same_bytes(
    s: &Sinks,
    ext: &str,
    recorded: Option<super::log::Sha>,
    path: &std::path::Path,
    entry: Option<&Entry>,
) -> Result<(), RunError> {
    match (recorded, s.digest_of(ext), entry) {
        (Some(want), Some(got), Some(e)) if want != got => Err(RunError::Changed {
            path: path.display().to_string(),
            chunk: e.chunk,
        }),
        _ => Ok(()),
    }
}
