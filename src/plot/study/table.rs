//! Reading a designs table (Arrow IPC) and the study text of a finished run.

use super::{ResultTable, Status, TableColumn, distinct};
use crate::output::META_STUDY;
use crate::plot::PlotError;
use arrow_array::cast::AsArray;
use arrow_array::types::{Float32Type, Float64Type, Int32Type, Int64Type, UInt32Type, UInt64Type};
use arrow_array::{Array, RecordBatch};
use arrow_schema::DataType;
use std::collections::BTreeSet;
use std::path::Path;

pub(super) fn table_error(path: &Path, e: impl std::fmt::Display) -> PlotError {
    PlotError::Table {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// The values of a numeric Arrow column as f64, NaN for nulls; `None` for a non-numeric column.
fn numbers(a: &dyn Array) -> Option<Vec<f64>> {
    let n = a.len();
    let get = |f: &dyn Fn(usize) -> f64| -> Vec<f64> {
        (0..n)
            .map(|i| if a.is_null(i) { f64::NAN } else { f(i) })
            .collect()
    };
    Some(match a.data_type() {
        DataType::Float64 => {
            let p = a.as_primitive::<Float64Type>();
            get(&|i| p.value(i))
        }
        DataType::Float32 => {
            let p = a.as_primitive::<Float32Type>();
            get(&|i| f64::from(p.value(i)))
        }
        DataType::UInt64 => {
            let p = a.as_primitive::<UInt64Type>();
            get(&|i| p.value(i) as f64)
        }
        DataType::UInt32 => {
            let p = a.as_primitive::<UInt32Type>();
            get(&|i| f64::from(p.value(i)))
        }
        DataType::Int64 => {
            let p = a.as_primitive::<Int64Type>();
            get(&|i| p.value(i) as f64)
        }
        DataType::Int32 => {
            let p = a.as_primitive::<Int32Type>();
            get(&|i| f64::from(p.value(i)))
        }
        _ => return None,
    })
}

/// Reads the designs table `path`: the columns `wanted` (and `status`), only the rows whose `filter`
/// columns equal the given values exactly.
pub(super) fn read_table(
    path: &Path,
    wanted: &[String],
    filter: &[(String, f64)],
) -> Result<ResultTable, PlotError> {
    let file = std::fs::File::open(path).map_err(|e| table_error(path, e))?;
    let reader = arrow_ipc::reader::FileReader::try_new_buffered(file, None)
        .map_err(|e| table_error(path, e))?;
    let schema = reader.schema();
    let names: Vec<&String> = schema.fields().iter().map(|f| f.name()).collect();
    let params = crate::output::param_columns(&names);
    let mut columns: Vec<TableColumn> = Vec::new();
    let mut index: Vec<usize> = Vec::new();
    for name in wanted {
        let Ok(i) = schema.index_of(name) else {
            return Err(table_error(path, format!("no column `{name}`")));
        };
        let f = schema.field(i);
        columns.push(TableColumn {
            name: name.clone(),
            unit: f.metadata().get("unit").cloned().unwrap_or_default(),
            param: params.as_ref().is_some_and(|p| p.contains(&i)),
            values: Vec::new(),
        });
        index.push(i);
    }
    let filter_at: Vec<(usize, f64)> = filter
        .iter()
        .map(|(n, v)| {
            schema
                .index_of(n)
                .map(|i| (i, *v))
                .map_err(|_| table_error(path, format!("no column `{n}`")))
        })
        .collect::<Result<_, _>>()?;
    let mut status = Vec::new();
    for batch in reader {
        let batch: RecordBatch = batch.map_err(|e| table_error(path, e))?;
        let n = batch.num_rows();
        let mut keep = vec![true; n];
        for &(i, v) in &filter_at {
            let vals = numbers(batch.column(i).as_ref())
                .ok_or_else(|| table_error(path, "a filter column is not numeric"))?;
            for (k, x) in keep.iter_mut().zip(vals) {
                *k &= x == v;
            }
        }
        for (c, &i) in columns.iter_mut().zip(&index) {
            let vals = numbers(batch.column(i).as_ref())
                .ok_or_else(|| table_error(path, format!("column `{}` is not numeric", c.name)))?;
            c.values.extend(
                vals.into_iter()
                    .zip(&keep)
                    .filter(|(_, k)| **k)
                    .map(|(v, _)| v),
            );
        }
        match params.as_ref().map(|p| p.end) {
            Some(s) => {
                let col = batch.column(s);
                let st = col
                    .as_string_opt::<i32>()
                    .ok_or_else(|| table_error(path, "the `status` column is not text"))?;
                for (r, k) in keep.iter().enumerate() {
                    if *k {
                        status.push(
                            (!st.is_null(r))
                                .then(|| Status::from_name(st.value(r)))
                                .flatten()
                                .unwrap_or(Status::Failed),
                        );
                    }
                }
            }
            None => status.extend(keep.iter().filter(|k| **k).map(|_| Status::Ok)),
        }
    }
    Ok(ResultTable {
        columns,
        status,
        ..ResultTable::default()
    })
}

/// The distinct values of the columns `names` of the table `path`, each ascending.
pub(super) fn distinct_values(path: &Path, names: &[String]) -> Result<Vec<Vec<f64>>, PlotError> {
    let file = std::fs::File::open(path).map_err(|e| table_error(path, e))?;
    let reader = arrow_ipc::reader::FileReader::try_new_buffered(file, None)
        .map_err(|e| table_error(path, e))?;
    let schema = reader.schema();
    let index: Vec<usize> = names
        .iter()
        .map(|n| {
            schema
                .index_of(n)
                .map_err(|_| table_error(path, format!("no column `{n}`")))
        })
        .collect::<Result<_, _>>()?;
    let mut sets: Vec<BTreeSet<u64>> = vec![BTreeSet::new(); names.len()];
    for batch in reader {
        let batch = batch.map_err(|e| table_error(path, e))?;
        for (set, &i) in sets.iter_mut().zip(&index) {
            if let Some(v) = numbers(batch.column(i).as_ref()) {
                // Keys ordered as the floats are (for finite values of one sign class, bits order).
                set.extend(v.into_iter().filter(|x| x.is_finite()).map(f64::to_bits));
            }
        }
    }
    Ok(sets
        .into_iter()
        .map(|s| distinct(s.into_iter().map(f64::from_bits).collect()))
        .collect())
}

/// The study text of the run in `results_dir`: the designs table's metadata, else the manifest's.
pub(super) fn study_text_of(results_dir: &Path) -> Result<String, PlotError> {
    let table = results_dir.join("designs.arrow");
    if !table.exists() && results_dir.join("designs").is_dir() {
        return Err(table_error(
            &table,
            format!(
                "{} holds a run in the dataset layout (designs/part-*.parquet), which has no single \
                 designs table to draw from; plot the parts with pyarrow, polars or DuckDB, or run \
                 the study with `[output] layout = \"files\"`",
                results_dir.display()
            ),
        ));
    }
    // A study that writes only Parquet has no designs.arrow: its text is in the manifest too.
    if !table.exists()
        && let Some(text) = crate::output::manifest::read_json(&results_dir.join("manifest.json"))
            .ok()
            .and_then(|m| m.pointer("/study/text")?.as_str().map(str::to_string))
    {
        return Ok(text);
    }
    let file = std::fs::File::open(&table).map_err(|e| {
        table_error(
            &table,
            format!(
                "{e} (is {} the folder of a finished run?)",
                results_dir.display()
            ),
        )
    })?;
    let reader = arrow_ipc::reader::FileReader::try_new_buffered(file, None)
        .map_err(|e| table_error(&table, e))?;
    if let Some(t) = reader.schema().metadata.get(META_STUDY) {
        return Ok(t.clone());
    }
    let manifest = results_dir.join("manifest.json");
    let m = crate::output::manifest::read_json(&manifest)
        .ok()
        .ok_or_else(|| {
            table_error(
                &table,
                "no study text in its metadata, and no readable manifest.json beside it",
            )
        })?;
    m.pointer("/study/text")
        .and_then(|t| t.as_str())
        .map(str::to_string)
        .ok_or_else(|| table_error(&manifest, "no study text (study.text)"))
}
