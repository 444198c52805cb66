//! The single tables of a merged `files`-layout run, put together from its parts (for
//! `whipple merge`), and the parts of a dataset brought into the results folder.

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};

use super::sinks::Running;
use super::{RunError, io_err};
use crate::output::ipc::IpcFileWriter;
use crate::output::manifest::TableFile;
use crate::output::{
    CsvFileWriter, Format, ParquetEncoder, ParquetFile, TableError, parquet_file, read_parquet,
};
use crate::study::Study;

/// `files` in a manifest's order: the designs parts, then the eigenvalue parts, each in part order
/// and formats in the order of [`Format::ALL`].
pub(super) fn ordered(mut files: Vec<TableFile>) -> Vec<TableFile> {
    let key = |t: &TableFile| {
        let eigen = t.path.starts_with("eigenvalues/");
        let (stem, ext) = t.path.rsplit_once('.').unwrap_or((&t.path, ""));
        let f = Format::ALL.iter().position(|f| f.extension() == ext);
        (eigen, stem.to_string(), f)
    };
    files.sort_by_key(key);
    files
}

/// Copies (or hard-links) the part file `from` to `to`, through a temporary file and a rename.
pub(super) fn bring(from: &Path, to: &Path) -> Result<(), RunError> {
    if let Some(dir) = to.parent() {
        fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    }
    let mut t = to.as_os_str().to_owned();
    t.push(".merge.tmp");
    let t = PathBuf::from(t);
    let _ = fs::remove_file(&t);
    if fs::hard_link(from, &t).is_err() {
        fs::copy(from, &t).map_err(|e| io_err(&t, e))?;
    }
    fs::rename(&t, to).map_err(|e| io_err(to, e))
}

/// The single files of `table` in `partial`, from the parts in `sources` (each part's folder and
/// files), in the study's formats: Arrow messages and CSV rows copied, Parquet re-encoded from the
/// rows (of the Arrow parts when there are, else of the Parquet parts). Their lengths and SHA-256.
pub(super) fn join_table(
    study: &Study,
    partial: &Path,
    table: &str,
    schema: &arrow_schema::SchemaRef,
    header: &[u8],
    sources: &[(PathBuf, &[TableFile])],
) -> Result<Vec<TableFile>, RunError> {
    let part = |dir: &Path, files: &[TableFile], f: Format| -> Option<PathBuf> {
        let ext = format!(".{}", f.extension());
        files
            .iter()
            .find(|t| t.path.starts_with(&format!("{table}/")) && t.path.ends_with(&ext))
            .map(|t| dir.join(&t.path))
    };
    let mut written = Vec::new();
    let asked = |f| study.formats.contains(&f);
    // Searches read the Arrow table in partial/ (a Parquet-only study's copy, as a run's).
    let arrow = asked(Format::Arrow) || (asked(Format::Parquet) && !study.searches.is_empty());
    if arrow {
        let path = partial.join(format!("{table}.arrow"));
        let mut w = IpcFileWriter::create(&path, schema)?;
        for (dir, files) in sources {
            match part(dir, files, Format::Arrow) {
                Some(p) => w.append_file(&p)?,
                None => {
                    let p = part(dir, files, Format::Parquet).ok_or_else(|| no_part(dir, table))?;
                    for b in read_parquet(&p)? {
                        w.write(&b?)?;
                    }
                }
            }
        }
        w.finish()?;
        written.push(path);
    }
    if asked(Format::Csv) {
        let path = partial.join(format!("{table}.csv"));
        let mut w = CsvFileWriter::create(path.clone(), header)?;
        for (dir, files) in sources {
            let p = part(dir, files, Format::Csv).ok_or_else(|| no_part(dir, table))?;
            // The rows after the part's header, a block at a time.
            let mut r =
                std::io::BufReader::new(super::folder::open_plain(&p).map_err(|e| io_err(&p, e))?);
            let mut head = vec![0u8; header.len()];
            if r.read_exact(&mut head).is_err() || head != header {
                return Err(RunError::Table(TableError::damaged(
                    &p,
                    "not the header of this table",
                )));
            }
            let mut block = vec![0u8; 1 << 20];
            loop {
                let n = r.read(&mut block).map_err(|e| io_err(&p, e))?;
                if n == 0 {
                    break;
                }
                w.write(&block[..n])?;
            }
        }
        w.flush()?;
        written.push(path);
    }
    if asked(Format::Parquet) {
        let path = partial.join(format!("{table}.parquet"));
        let (mut w, mut encoder): (ParquetFile, ParquetEncoder) = parquet_file(&path, schema)?;
        let at = |err| {
            RunError::Table(TableError::Parquet {
                path: path.clone(),
                err,
            })
        };
        // The run's blocks: Parquet's pages follow the batches it is given, so the rows of a part
        // read back from Parquet (batches of a row group) are cut again where the run's blocks end.
        let mut blocks = Reblock::new(study);
        for (dir, files) in sources {
            let batches: Box<dyn Iterator<Item = Result<arrow_array::RecordBatch, TableError>>> =
                match part(dir, files, Format::Arrow) {
                    Some(p) => {
                        let len = fs::metadata(&p).map_err(|e| io_err(&p, e))?.len();
                        Box::new(crate::output::ipc::read_prefix(&p, schema, len)?)
                    }
                    None => {
                        let p =
                            part(dir, files, Format::Parquet).ok_or_else(|| no_part(dir, table))?;
                        Box::new(read_parquet(&p)?)
                    }
                };
            for b in batches {
                for block in blocks.push(b?).map_err(|e| TableError::arrow(&path, e))? {
                    let groups = encoder.encode(&[&block]).map_err(at)?;
                    w.append(groups)?;
                }
            }
        }
        if let Some(block) = blocks.finish().map_err(|e| TableError::arrow(&path, e))? {
            let groups = encoder.encode(&[&block]).map_err(at)?;
            w.append(groups)?;
        }
        w.finish(encoder)?;
        written.push(path);
    }
    written
        .into_iter()
        .map(|p| {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            Running::open(p, 0)?.finish(name)
        })
        .collect()
}

/// Rows in design order (the first column the design index) cut into the blocks a run computes:
/// [`super::BLOCKS_PER_CHUNK`] per chunk of the study, each the rows of its designs.
struct Reblock {
    chunk: u64,
    block: u64,
    /// The rows of the block being gathered, and its (chunk, block).
    pending: Vec<arrow_array::RecordBatch>,
    at: Option<(u64, u64)>,
}

impl Reblock {
    fn new(study: &Study) -> Self {
        let chunk = study.chunk.max(1);
        Reblock {
            chunk,
            block: chunk.div_ceil(super::BLOCKS_PER_CHUNK).max(1),
            pending: Vec::new(),
            at: None,
        }
    }

    /// The blocks that `batch` completes (whole, one batch each).
    fn push(
        &mut self,
        batch: arrow_array::RecordBatch,
    ) -> Result<Vec<arrow_array::RecordBatch>, arrow_schema::ArrowError> {
        use arrow_array::Array;
        let design = batch
            .column(0)
            .as_any()
            .downcast_ref::<arrow_array::UInt64Array>()
            .ok_or_else(|| {
                arrow_schema::ArrowError::SchemaError("the first column is not `design`".into())
            })?
            .clone();
        let (chunk, block) = (self.chunk, self.block);
        let of = |d: u64| (d / chunk, d % chunk / block);
        let mut done = Vec::new();
        let mut i = 0;
        while i < design.len() {
            let key = of(design.value(i));
            let mut j = i + 1;
            while j < design.len() && of(design.value(j)) == key {
                j += 1;
            }
            if self.at != Some(key) {
                if let Some(b) = self.take()? {
                    done.push(b);
                }
                self.at = Some(key);
            }
            self.pending.push(batch.slice(i, j - i));
            i = j;
        }
        Ok(done)
    }

    fn take(&mut self) -> Result<Option<arrow_array::RecordBatch>, arrow_schema::ArrowError> {
        let Some(first) = self.pending.first() else {
            return Ok(None);
        };
        let whole = arrow_select::concat::concat_batches(&first.schema(), &self.pending)?;
        self.pending.clear();
        Ok(Some(whole))
    }

    /// The last block.
    fn finish(mut self) -> Result<Option<arrow_array::RecordBatch>, arrow_schema::ArrowError> {
        self.take()
    }
}

fn no_part(dir: &Path, table: &str) -> RunError {
    RunError::Table(TableError::damaged(
        dir.join(table),
        "a part of this table is in none of the formats the study writes",
    ))
}
