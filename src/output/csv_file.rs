//! CSV: the text of rows ([`CsvRows`], what the workers write) and a table file written in appended
//! pieces, that can be cut back and resumed ([`CsvFileWriter`], what the writer thread appends to).

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::PathBuf;

use super::TableError;

/// A CSV table file being written: the header, then rows appended as bytes.
#[derive(Debug)]
pub struct CsvFileWriter {
    path: PathBuf,
    file: BufWriter<File>,
    len: u64,
}

impl CsvFileWriter {
    /// Creates (or truncates) the file at `path` and writes `header`.
    ///
    /// # Errors
    ///
    /// I/O errors, with the path.
    pub fn create(path: PathBuf, header: &[u8]) -> Result<Self, TableError> {
        let mut file = BufWriter::new(File::create(&path).map_err(|e| TableError::io(&path, e))?);
        file.write_all(header)
            .map_err(|e| TableError::io(&path, e))?;
        Ok(CsvFileWriter {
            path,
            file,
            len: header.len() as u64,
        })
    }

    /// Reopens the file at `path`, keeping its first `len` bytes and appending after them.
    ///
    /// # Errors
    ///
    /// I/O errors, with the path.
    pub fn resume(path: PathBuf, len: u64) -> Result<Self, TableError> {
        let mut f = OpenOptions::new()
            .write(true)
            .open(&path)
            .map_err(|e| TableError::io(&path, e))?;
        f.set_len(len).map_err(|e| TableError::io(&path, e))?;
        f.seek(SeekFrom::Start(len))
            .map_err(|e| TableError::io(&path, e))?;
        Ok(CsvFileWriter {
            path,
            file: BufWriter::new(f),
            len,
        })
    }

    /// Appends `bytes` (whole rows).
    ///
    /// # Errors
    ///
    /// I/O errors, with the path.
    pub fn write(&mut self, bytes: &[u8]) -> Result<(), TableError> {
        self.file
            .write_all(bytes)
            .map_err(|e| TableError::io(&self.path, e))?;
        self.len += bytes.len() as u64;
        Ok(())
    }

    /// Flushes what was written; returns the file's length.
    ///
    /// # Errors
    ///
    /// I/O errors, with the path.
    pub fn flush(&mut self) -> Result<u64, TableError> {
        self.file
            .flush()
            .map_err(|e| TableError::io(&self.path, e))?;
        Ok(self.len)
    }
}

/// CSV rows appended to a byte buffer: the bytes the `csv` crate's default writer writes (a field is
/// quoted only when it holds `,`, `"`, `\r` or `\n`, its quotes doubled; `\n` ends a row), with floats
/// in their shortest round-trip form as `ryu` writes it ([`Float`]).
///
/// Every field is followed by a comma, and [`CsvRows::end_row`] turns the last one into the row's
/// newline: no per-field state to keep. A float is formatted once and its text copied again where the
/// same value comes back soon: in the same column of the next rows ([`CsvRows::float_in`], for the
/// parameters of a grid, which stay over many rows), or as one of the last two other floats written
/// ([`CsvRows::float`]: a stable interval's ends are often the weave and capsize speeds).
pub struct CsvRows<'a> {
    out: &'a mut Vec<u8>,
    float: Float,
    int: itoa::Buffer,
    /// The last two floats written by [`CsvRows::float`], the older one first.
    recent: [Written; 2],
    /// The last float written in each column of [`CsvRows::float_in`].
    columns: Vec<Written>,
}

/// A float already in the buffer: its bits and where its text is.
#[derive(Debug, Clone, Copy, Default)]
struct Written {
    bits: u64,
    at: usize,
    len: usize,
}

impl<'a> CsvRows<'a> {
    /// Rows appended to `out`, with `columns` columns for [`CsvRows::float_in`].
    pub fn new(out: &'a mut Vec<u8>, columns: usize) -> Self {
        CsvRows {
            out,
            float: Float::new(),
            int: itoa::Buffer::new(),
            recent: [Written::default(); 2],
            columns: vec![Written::default(); columns],
        }
    }

    /// Appends the text of `x`, copied from `seen` if that is the same value; returns where it is.
    #[inline]
    fn write(&mut self, x: f64, seen: Written) -> Written {
        let bits = x.to_bits();
        let at = self.out.len();
        if seen.len > 0 && seen.bits == bits {
            self.out.extend_from_within(seen.at..seen.at + seen.len);
        } else {
            self.float.write(x, self.out);
        }
        self.out.push(b',');
        Written {
            bits,
            at,
            len: self.out.len() - at - 1,
        }
    }

    /// A float field, in shortest round-trip form.
    #[inline]
    pub fn float(&mut self, x: f64) {
        let bits = x.to_bits();
        let [older, newer] = self.recent;
        if newer.len > 0 && newer.bits == bits {
            self.write(x, newer);
        } else {
            let w = self.write(x, older);
            self.recent = [newer, w];
        }
    }

    /// A float field of column `column` (below the `columns` of [`CsvRows::new`]), whose value often
    /// stays from row to row.
    #[inline]
    pub fn float_in(&mut self, column: usize, x: f64) {
        let seen = self.columns.get(column).copied().unwrap_or_default();
        let w = self.write(x, seen);
        if let Some(c) = self.columns.get_mut(column) {
            *c = w;
        }
    }

    /// An unsigned integer field.
    #[inline]
    pub fn uint(&mut self, x: u64) {
        self.out.extend_from_slice(self.int.format(x).as_bytes());
        self.out.push(b',');
    }

    /// A text field, quoted if it must be.
    #[inline]
    pub fn text(&mut self, s: &str) {
        let b = s.as_bytes();
        if b.iter().any(|&c| matches!(c, b',' | b'"' | b'\r' | b'\n')) {
            self.out.push(b'"');
            for &c in b {
                if c == b'"' {
                    self.out.push(b'"');
                }
                self.out.push(c);
            }
            self.out.push(b'"');
        } else {
            self.out.extend_from_slice(b);
        }
        self.out.push(b',');
    }

    /// An empty field (an absent value).
    #[inline]
    pub fn empty(&mut self) {
        self.out.push(b',');
    }

    /// Ends the row (which must have at least two fields, or one that is not empty).
    #[inline]
    pub fn end_row(&mut self) {
        if let Some(last) = self.out.last_mut() {
            *last = b'\n';
        }
    }
}

/// The shortest round-trip decimal form of a float, as `ryu` writes it (`0.1`, `2.0`, `1e-7`,
/// `1.5e300`, `NaN`, `inf`, `-inf`), computed with `zmij`, which writes the same digits faster but a
/// positive exponent as `e+300`.
pub struct Float(zmij::Buffer);

impl Float {
    /// A formatter.
    pub fn new() -> Self {
        Float(zmij::Buffer::new())
    }

    /// Appends the form of `x` to `out`.
    #[inline]
    pub fn write(&mut self, x: f64, out: &mut Vec<u8>) {
        let s = self.0.format(x).as_bytes();
        // Only numbers from 1e16 up are written with a positive exponent.
        if x.abs() < 1e16 {
            out.extend_from_slice(s);
        } else if let Some(p) = s.iter().position(|&c| c == b'+') {
            out.extend_from_slice(&s[..p]);
            out.extend_from_slice(&s[p + 1..]);
        } else {
            out.extend_from_slice(s);
        }
    }
}

impl Default for Float {
    fn default() -> Self {
        Float::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ryu(x: f64) -> String {
        ryu::Buffer::new().format(x).to_string()
    }

    fn ours(x: f64) -> String {
        let mut v = Vec::new();
        Float::new().write(x, &mut v);
        String::from_utf8(v).unwrap()
    }

    #[test]
    fn floats_are_written_as_ryu_writes_them() {
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            2.0,
            1e-5,
            9.999e-6,
            1e-7,
            1.5e-7,
            1e15,
            9.999999999999998e15,
            1e16,
            1.5e16,
            1e21,
            1e22,
            1e23,
            1.7976931348623157e308,
            5e-324,
            2.2250738585072014e-308,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.3,
            1.0 / 3.0,
            123456789.0,
        ];
        for x in special {
            assert_eq!(ours(x), ryu(x), "{x:e}");
            assert_eq!(ours(-x), ryu(-x), "{:e}", -x);
        }
        // Random bit patterns (every exponent), and random values of the tables' magnitudes.
        let mut s = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        for _ in 0..200_000 {
            let x = f64::from_bits(next());
            assert_eq!(ours(x), ryu(x), "{:#x}", x.to_bits());
            let y = (next() >> 11) as f64 / (1u64 << 53) as f64 * 20.0 - 10.0;
            assert_eq!(ours(y), ryu(y), "{:#x}", y.to_bits());
        }
    }

    /// The bytes of the `csv` crate's writer, for the same fields.
    fn with_csv_crate(rows: &[Vec<&str>]) -> Vec<u8> {
        let mut w = ::csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(Vec::new());
        for r in rows {
            w.write_record(r).unwrap();
        }
        w.into_inner().unwrap()
    }

    #[test]
    fn rows_are_the_bytes_of_the_csv_crate() {
        let texts = [
            "ok",
            "",
            "a, b",
            "say \"hi\"",
            "line\nbreak",
            "cr\r",
            "\"",
            "parameter `mH` = -1: masses must be >= 0; x",
            "a text of more than thirty-two bytes, with no comma",
            "invalid",
        ];
        let mut rows = Vec::new();
        let mut out = Vec::new();
        let mut w = CsvRows::new(&mut out, 1);
        for (i, t) in texts.iter().enumerate() {
            w.uint(i as u64);
            w.text(t);
            w.empty();
            w.float(0.25 * i as f64);
            w.text(t);
            w.float_in(0, 1e20 * (i / 3) as f64);
            w.float(0.5 * (i % 2) as f64);
            w.float(f64::NAN);
            w.float(0.5 * (i % 2) as f64);
            w.float(0.25 * i as f64);
            w.uint(u64::MAX >> (6 * i));
            w.end_row();
            rows.push(vec![
                i.to_string(),
                t.to_string(),
                String::new(),
                ryu(0.25 * i as f64),
                t.to_string(),
                ryu(1e20 * (i / 3) as f64),
                ryu(0.5 * (i % 2) as f64),
                "NaN".to_string(),
                ryu(0.5 * (i % 2) as f64),
                ryu(0.25 * i as f64),
                (u64::MAX >> (6 * i)).to_string(),
            ]);
        }
        let rows: Vec<Vec<&str>> = rows
            .iter()
            .map(|r| r.iter().map(String::as_str).collect())
            .collect();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            String::from_utf8(with_csv_crate(&rows)).unwrap()
        );
    }
}
