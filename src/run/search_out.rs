//! What a search writes: `search.arrow` and `search.csv` (every search's trace, one row per start
//! design, improvement and end) and `best/<rank>.toml` (`best/<direction>-<name>/<rank>.toml` when a
//! study has several searches), the distinct optima as bike files in the base bike's description.

use std::fs;
use std::path::Path;
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array};
use arrow_schema::DataType;

use super::folder::BEST;
use super::search::Outcome;
use super::{RunError, io_err, write_atomic};
use crate::analysis::ResultColumn;
use crate::output::manifest::{BestDesign, SearchSummary, TableFile, sha256_reader};
use crate::output::{Column, Float, csv_header, schema};
use crate::study::Study;

/// The columns of the search table.
pub fn columns(study: &Study) -> Vec<Column> {
    let unit = |name: &str| ResultColumn::named(name).map_or("", |c| c.unit);
    let units: Vec<&str> = study.searches.iter().map(|s| unit(&s.objective)).collect();
    let objective_unit = if units.windows(2).all(|w| w[0] == w[1]) {
        units.first().copied().unwrap_or("")
    } else {
        "(the objective's: see the manifest's searches)"
    };
    let mut c = vec![
        Column::new(
            "search",
            DataType::UInt32,
            false,
            "",
            "the search (0: the study's first [search] table)",
        ),
        Column::new(
            "start",
            DataType::UInt32,
            false,
            "",
            "the start (0: from the best design of the table)",
        ),
        Column::new(
            "start_design",
            DataType::UInt64,
            false,
            "",
            "the design the start began from",
        ),
        Column::new(
            "step",
            DataType::UInt32,
            false,
            "",
            "the Nelder–Mead iteration (0: the start design)",
        ),
        Column::new(
            "evaluations",
            DataType::UInt64,
            false,
            "",
            "designs evaluated by this start so far",
        ),
    ];
    for p in study.params() {
        c.push(Column::new(
            &p.name,
            DataType::Float64,
            false,
            p.unit,
            "a varied parameter",
        ));
    }
    c.push(Column::new(
        "objective",
        DataType::Float64,
        true,
        objective_unit,
        "the objective of the design at this row (empty when the design has none)",
    ));
    c.push(Column::new(
        "status",
        DataType::Utf8,
        false,
        "",
        "start, improved, converged (the simplex's spread below the tolerance) or budget",
    ));
    c
}

/// Writes the search tables and the best designs into `dir` (`partial/`): the lengths and SHA-256 of
/// the tables and of the best designs' files, and the manifest's summaries.
pub(super) fn write(
    study: &Study,
    outcomes: &[Outcome],
    dir: &Path,
) -> Result<(Vec<TableFile>, Vec<SearchSummary>), RunError> {
    let cols = columns(study);
    let rows = outcomes.iter().flat_map(|o| &o.rows);
    let n = study.param_count();
    let mut arrays: Vec<ArrayRef> = vec![
        Arc::new(UInt32Array::from_iter_values(
            rows.clone().map(|r| r.search),
        )),
        Arc::new(UInt32Array::from_iter_values(rows.clone().map(|r| r.start))),
        Arc::new(UInt64Array::from_iter_values(
            rows.clone().map(|r| r.start_design),
        )),
        Arc::new(UInt32Array::from_iter_values(rows.clone().map(|r| r.step))),
        Arc::new(UInt64Array::from_iter_values(
            rows.clone().map(|r| r.evaluations),
        )),
    ];
    for j in 0..n {
        arrays.push(Arc::new(Float64Array::from_iter_values(
            rows.clone().map(|r| r.values[j]),
        )));
    }
    arrays.push(Arc::new(Float64Array::from_iter(
        rows.clone()
            .map(|r| (!r.objective.is_nan()).then_some(r.objective)),
    )));
    arrays.push(Arc::new(StringArray::from_iter_values(
        rows.clone().map(|r| r.status),
    )));
    let schema = schema(&cols, &study.text);
    let arrow_path = dir.join("search.arrow");
    let batch = RecordBatch::try_new(schema.clone(), arrays)
        .map_err(|e| RunError::from(crate::output::TableError::arrow(&arrow_path, e)))?;
    crate::output::ipc::write_file(&arrow_path, &schema, &[batch])?;
    let mut csv = csv_header(&cols);
    let mut float = Float::new();
    for r in rows.clone() {
        let ints = [
            u64::from(r.search),
            u64::from(r.start),
            r.start_design,
            u64::from(r.step),
            r.evaluations,
        ];
        for x in ints {
            csv.extend_from_slice(itoa::Buffer::new().format(x).as_bytes());
            csv.push(b',');
        }
        for &x in &r.values {
            float.write(x, &mut csv);
            csv.push(b',');
        }
        if !r.objective.is_nan() {
            float.write(r.objective, &mut csv);
        }
        csv.push(b',');
        csv.extend_from_slice(r.status.as_bytes());
        csv.push(b'\n');
    }
    let csv_path = dir.join("search.csv");
    write_atomic(&csv_path, &csv)?;
    let mut files = Vec::new();
    for (name, path) in [("search.arrow", &arrow_path), ("search.csv", &csv_path)] {
        let f = super::folder::open_plain(path).map_err(|e| io_err(path, e))?;
        let (sha256, bytes) = sha256_reader(f).map_err(|e| io_err(path, e))?;
        files.push(TableFile {
            path: name.to_string(),
            bytes,
            sha256,
        });
    }
    let summaries = write_best(study, outcomes, dir)?;
    for b in summaries.iter().flat_map(|s| &s.best) {
        let path = dir.join(&b.file);
        let f = super::folder::open_plain(&path).map_err(|e| io_err(&path, e))?;
        let (sha256, bytes) = sha256_reader(f).map_err(|e| io_err(&path, e))?;
        files.push(TableFile {
            path: b.file.clone(),
            bytes,
            sha256,
        });
    }
    Ok((files, summaries))
}

/// The bike files of the distinct optima, and the summaries that name them.
fn write_best(
    study: &Study,
    outcomes: &[Outcome],
    dir: &Path,
) -> Result<Vec<SearchSummary>, RunError> {
    let best = dir.join(BEST);
    if best.exists() {
        fs::remove_dir_all(&best).map_err(|e| io_err(&best, e))?;
    }
    let several = study.searches.len() > 1;
    let mut summaries = Vec::new();
    let mut offset = 0u64;
    for (spec, o) in study.searches.iter().zip(outcomes) {
        let folder = if several {
            format!("{BEST}/{}", spec.slug())
        } else {
            BEST.to_string()
        };
        fs::create_dir_all(dir.join(&folder)).map_err(|e| io_err(&dir.join(&folder), e))?;
        let mut list = Vec::new();
        for opt in &o.optima {
            let mut bike = super::search::design_at(study, &opt.values);
            bike.name = format!("{} best {} ({})", study.name, opt.rank, spec.describe());
            let what = format!(
                "Optimum {} of `{}` (row {} of search.arrow)",
                opt.rank,
                spec.describe(),
                offset + opt.row
            );
            bike.about = Some(super::export::about(study, &what, &opt.values));
            let file = format!("{folder}/{}.toml", opt.rank);
            let path = dir.join(&file);
            write_atomic(&path, bike.to_toml_string().as_bytes())?;
            list.push(BestDesign {
                rank: opt.rank,
                objective: opt.objective,
                search_row: offset + opt.row,
                file,
                values: opt.values.clone(),
            });
        }
        summaries.push(SearchSummary {
            objective: spec.describe(),
            starts: o.rows.iter().filter(|r| r.status == "start").count() as u64,
            rows: o.rows.len() as u64,
            min_stability: Some(spec.min_stability),
            best: list,
        });
        offset += o.rows.len() as u64;
    }
    Ok(summaries)
}
