//! The files of a run's tables while it runs: each table's Arrow, CSV and Parquet writers, opened
//! anew or cut back to the last complete chunk, and the computed chunks appended to them.

use super::log::Entry;
use super::sinks::{Running, Sinks};
use super::{Plan, RunError};
use crate::output::TableError;
use crate::output::ipc::{self, IpcFileWriter};
use crate::output::{CsvFileWriter, parquet_file};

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
