//! The eigenvalue table: `design, speed, mode, re, im`, four rows per design and speed.

use std::sync::Arc;

use arrow_array::RecordBatch;
use arrow_array::builder::{Float64Builder, StringBuilder, UInt64Builder};
use arrow_schema::{ArrowError, DataType, SchemaRef};

use super::{Column, CsvRows, Rows, csv_header, schema};

/// The eigenvalue table: `design, speed, mode, re, im`.
#[derive(Debug, Clone)]
pub struct EigenTable {
    /// The columns, in order.
    pub columns: Vec<Column>,
    /// The Arrow schema (with the version and study text as metadata).
    pub schema: SchemaRef,
}

impl EigenTable {
    /// The eigenvalue table of a study with this text.
    pub fn new(study_text: &str) -> EigenTable {
        let columns = vec![
            Column::new("design", DataType::UInt64, false, "", "design index"),
            Column::new("speed", DataType::Float64, false, "m/s", "forward speed"),
            Column::new(
                "mode",
                DataType::Utf8,
                false,
                "",
                "weave, capsize or castor, followed continuously over speed",
            ),
            Column::new(
                "re",
                DataType::Float64,
                false,
                "1/s",
                "real part of the eigenvalue",
            ),
            Column::new(
                "im",
                DataType::Float64,
                false,
                "rad/s",
                "imaginary part of the eigenvalue",
            ),
        ];
        EigenTable {
            schema: schema(&columns, study_text),
            columns,
        }
    }

    /// The Arrow batch of the eigenvalue rows of `rows`.
    ///
    /// # Errors
    ///
    /// If the rows do not match the schema (a bug).
    pub fn batch(&self, rows: &Rows) -> Result<RecordBatch, ArrowError> {
        let n = rows.eigen.len();
        let mut design = UInt64Builder::with_capacity(n);
        let mut speed = Float64Builder::with_capacity(n);
        let mut mode = StringBuilder::with_capacity(n, 7 * n);
        let mut re = Float64Builder::with_capacity(n);
        let mut im = Float64Builder::with_capacity(n);
        for e in &rows.eigen {
            design.append_value(e.design);
            speed.append_value(e.speed);
            mode.append_value(e.mode.as_str());
            re.append_value(e.re);
            im.append_value(e.im);
        }
        RecordBatch::try_new(
            self.schema.clone(),
            vec![
                Arc::new(design.finish()),
                Arc::new(speed.finish()),
                Arc::new(mode.finish()),
                Arc::new(re.finish()),
                Arc::new(im.finish()),
            ],
        )
    }

    /// Appends the CSV rows (no header) of the eigenvalue rows of `rows` to `out`.
    pub fn csv(&self, rows: &Rows, out: &mut Vec<u8>) {
        out.reserve(rows.eigen.len() * 64);
        // A speed stays over the four rows of its eigenvalues.
        let mut w = CsvRows::new(out);
        for e in &rows.eigen {
            w.index(e.design);
            w.float_in(e.speed);
            w.text(e.mode.as_str());
            w.float(e.re);
            w.float(e.im);
            w.end_row();
        }
    }

    /// The CSV header row.
    pub fn csv_header(&self) -> Vec<u8> {
        csv_header(&self.columns)
    }
}
