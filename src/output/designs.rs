//! The designs table: `design`, the varied parameters, `status`, `reason`, the result columns
//! of [`RESULT_COLUMNS`] that the analysis fills, then the extra `f64` columns a study asks for
//! (derived quantities, sensitivities), as Arrow batches and CSV text.

use std::sync::Arc;

use arrow_array::builder::{Float64Builder, StringBuilder, UInt32Builder, UInt64Builder};
use arrow_array::{ArrayRef, Float64Array, RecordBatch};
use arrow_schema::{ArrowError, DataType, SchemaRef};

#[cfg(doc)]
use crate::analysis::RESULT_COLUMNS;
use crate::analysis::{AnalysisSpec, ResultColumn, ValueType, col};

use super::{Column, CsvRows, Rows, csv_header, schema};

/// A varied parameter's column: its name (as in the study file) and unit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamColumn {
    /// The column name.
    pub name: String,
    /// Its unit (empty for none).
    pub unit: String,
}

/// The designs table of a study: its columns, Arrow schema, and the conversion of rows to Arrow
/// batches and CSV text.
#[derive(Debug, Clone)]
pub struct DesignTable {
    /// The columns, in order.
    pub columns: Vec<Column>,
    /// The Arrow schema (with the version and study text as metadata).
    pub schema: SchemaRef,
    results: Vec<&'static ResultColumn>,
    params: usize,
    extra: usize,
}

impl DesignTable {
    /// The designs table with these varied parameters, the result columns `analysis` fills and extra `f64` columns (each
    /// nullable), the study text in the schema metadata; `excluded`: the study has constraints (the
    /// `status` column's description names `excluded` only then).
    pub fn new(
        params: &[ParamColumn],
        analysis: &AnalysisSpec,
        extra: &[Column],
        excluded: bool,
        study_text: &str,
    ) -> DesignTable {
        let mut columns = vec![Column::new(
            col::design,
            DataType::UInt64,
            false,
            "",
            "design index, row-major over the axes (last axis fastest)",
        )];
        for p in params {
            columns.push(Column::new(
                &p.name,
                DataType::Float64,
                false,
                &p.unit,
                &format!("varied parameter `{}` of the base bike", p.name),
            ));
        }
        columns.push(Column::new(
            FIRST_RESULT,
            DataType::Utf8,
            false,
            "",
            if excluded {
                "ok, invalid (a validity rule is broken: not analysed), failed (the analysis failed) \
                 or excluded (a constraint of the study does not hold: not analysed)"
            } else {
                "ok, invalid (a validity rule is broken: not analysed) or failed (the analysis failed)"
            },
        ));
        columns.push(Column::new(
            col::reason,
            DataType::Utf8,
            true,
            "",
            if excluded {
                "why the design is invalid, failed or excluded; null when ok"
            } else {
                "why the design is invalid or failed; null when ok"
            },
        ));
        let results = ResultColumn::of(analysis);
        for c in &results {
            let t = match c.value_type {
                ValueType::U32 => DataType::UInt32,
                ValueType::F64 => DataType::Float64,
            };
            columns.push(Column::new(
                c.name,
                t,
                true,
                c.unit_in(analysis),
                c.description,
            ));
        }
        columns.extend(extra.iter().cloned());
        DesignTable {
            schema: schema(&columns, study_text),
            columns,
            results,
            params: params.len(),
            extra: extra.len(),
        }
    }

    /// The Arrow batch of `rows`.
    ///
    /// # Errors
    ///
    /// If the rows do not match the schema (a bug).
    pub fn batch(&self, rows: &Rows) -> Result<RecordBatch, ArrowError> {
        let n = rows.len();
        let p = self.params;
        let mut design = UInt64Builder::with_capacity(n);
        let mut params: Vec<Float64Builder> =
            (0..p).map(|_| Float64Builder::with_capacity(n)).collect();
        let mut status = StringBuilder::with_capacity(n, 2 * n);
        let mut reason = StringBuilder::with_capacity(n, 0);
        let mut results: Vec<ResultBuilder> = self
            .results
            .iter()
            .map(|c| match c.value_type {
                ValueType::U32 => ResultBuilder::U32(UInt32Builder::with_capacity(n)),
                ValueType::F64 => ResultBuilder::F64(Float64Builder::with_capacity(n)),
            })
            .collect();
        // One pass over the rows, appending to every column.
        for (i, r) in rows.records.iter().enumerate() {
            design.append_value(rows.index(i));
            for (j, col) in params.iter_mut().enumerate() {
                col.append_value(rows.values[i * p + j]);
            }
            status.append_value(r.status.as_str());
            reason.append_option(r.reason.as_deref());
            for (c, b) in self.results.iter().zip(results.iter_mut()) {
                match b {
                    // A count is stored as a float exactly (see `ResultColumn::get`).
                    ResultBuilder::U32(b) => b.append_option(c.get(r).map(|x| x as u32)),
                    ResultBuilder::F64(b) => b.append_option(c.get(r)),
                }
            }
        }
        let e = self.extra;
        let extra: Vec<ArrayRef> = (0..e)
            .map(|j| {
                let values = (0..n).map(|i| rows.extra[i * e + j]);
                Arc::new(Float64Array::from_iter(
                    values.map(|x| (!x.is_nan()).then_some(x)),
                )) as ArrayRef
            })
            .collect();
        let mut cols: Vec<ArrayRef> = Vec::with_capacity(self.columns.len());
        cols.push(Arc::new(design.finish()));
        for mut c in params {
            cols.push(Arc::new(c.finish()));
        }
        cols.push(Arc::new(status.finish()));
        cols.push(Arc::new(reason.finish()));
        for b in results {
            cols.push(match b {
                ResultBuilder::U32(mut b) => Arc::new(b.finish()),
                ResultBuilder::F64(mut b) => Arc::new(b.finish()),
            });
        }
        cols.extend(extra);
        RecordBatch::try_new(self.schema.clone(), cols)
    }

    /// Appends the CSV rows (no header) of `rows` to `out`.
    pub fn csv(&self, rows: &Rows, out: &mut Vec<u8>) {
        let p = self.params;
        out.reserve(rows.len() * self.columns.len() * 20);
        // A parameter's values come back over the rows (a grid's values over and over).
        let columns: Vec<(usize, ValueType)> = self
            .results
            .iter()
            .map(|c| (c.index(), c.value_type))
            .collect();
        let mut w = CsvRows::new(out);
        for (i, r) in rows.records.iter().enumerate() {
            w.index(rows.index(i));
            for &x in &rows.values[i * p..(i + 1) * p] {
                w.float_in(x);
            }
            w.text(r.status.as_str());
            match r.reason.as_deref() {
                Some(reason) => w.text(reason),
                None => w.empty(),
            }
            let values = r.values();
            for &(k, t) in &columns {
                match (values.get(k).copied().flatten(), t) {
                    (None, _) => w.empty(),
                    (Some(x), ValueType::U32) => w.uint(x as u64),
                    (Some(x), ValueType::F64) => w.float(x),
                }
            }
            for &x in &rows.extra[i * self.extra..(i + 1) * self.extra] {
                if x.is_nan() {
                    w.empty();
                } else {
                    w.float(x);
                }
            }
            w.end_row();
        }
    }

    /// The CSV header row.
    pub fn csv_header(&self) -> Vec<u8> {
        csv_header(&self.columns)
    }
}

/// The builder of one result column.
enum ResultBuilder {
    U32(UInt32Builder),
    F64(Float64Builder),
}

/// The first result column of a designs table: its parameters are the columns between `design`
/// (the first) and this one, its results this one and those after it.
pub const FIRST_RESULT: &str = col::status;

/// Where the parameters of a designs table with the columns `names` (in order) are: the columns
/// between `design` and [`FIRST_RESULT`], as [`DesignTable`] writes them (the results begin at the
/// range's end); `None` without a `status` column (not a designs table).
pub fn param_columns<S: AsRef<str>>(names: &[S]) -> Option<std::ops::Range<usize>> {
    let first_result = names.iter().position(|n| n.as_ref() == FIRST_RESULT)?;
    Some(1.min(first_result)..first_result)
}
