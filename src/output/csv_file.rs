//! CSV: the text of rows ([`CsvRows`], what the workers write) and a table file written in appended
//! pieces, that can be cut back and resumed ([`CsvFileWriter`], what the writer thread appends to).

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::os::unix::fs::OpenOptionsExt;
use std::path::PathBuf;

use super::TableError;
use crate::analysis::col;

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
            .custom_flags(libc::O_NOFOLLOW)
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
/// A row is put together in a fixed array and appended to the buffer whole, so a field is a few
/// fixed-size copies into the array (a short field's 32 bytes, then the position moved on by its
/// length), with no length or capacity of the buffer to update. Every field is followed by a comma,
/// and [`CsvRows::end_row`] turns the last one into the row's newline. A float is formatted once and
/// its text kept where the same value comes back soon: in a column of the next rows
/// ([`CsvRows::float_in`], for the parameters of a grid, which come back over many rows; a table per
/// thread, kept from block to block), or among the recent other floats ([`CsvRows::float`]: a stable
/// interval's ends are often the weave and capsize speeds). Consecutive integers
/// ([`CsvRows::index`], the design index) are counted up in decimal instead of formatted.
pub struct CsvRows<'a> {
    out: &'a mut Vec<u8>,
    /// The row being put together: `row[..at]`.
    row: [u8; ROW],
    at: usize,
    /// The recent floats of [`CsvRows::float`], by a hash of their bits.
    recent: [Text; RECENT],
    /// The floats of [`CsvRows::float_in`], by a hash of their bits (this thread's table).
    columns: Vec<Text>,
    /// The last [`CsvRows::index`] field, in decimal.
    index: Counter,
}

/// The bytes of the row array; a longer row goes to the buffer in pieces.
const ROW: usize = 1024;

/// The slots of [`CsvRows::float`]'s recent floats.
const RECENT: usize = 16;

/// The slots of the table of [`CsvRows::float_in`]: 4096 texts (192 KiB) keep the values of a few
/// grid axes of hundreds of values each.
const COLUMN_SLOTS: usize = 4096;

thread_local! {
    /// The table of [`CsvRows::float_in`], kept by each thread from block to block: a slot holds the
    /// text of its bits or nothing, whatever rows wrote it.
    static COLUMN_TEXTS: std::cell::Cell<Vec<Text>> = const { std::cell::Cell::new(Vec::new()) };
}

/// The text of a float (at most 24 bytes), padded to 32 bytes, with the float's bits.
#[derive(Debug, Clone, Copy)]
struct Text {
    bits: u64,
    /// The length of the text; 0 for an empty slot.
    len: usize,
    bytes: [u8; 32],
}

impl Text {
    const EMPTY: Text = Text {
        bits: 0,
        len: 0,
        bytes: [0; 32],
    };

    /// Whether this is the text of `bits`.
    #[inline]
    fn is(&self, bits: u64) -> bool {
        self.len > 0 && self.bits == bits
    }
}

/// A slot of a table of `slots` (a power of two) for `bits`: the high bits of a multiplicative hash.
#[inline]
fn slot(bits: u64, slots: usize) -> usize {
    (bits.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> (64 - slots.trailing_zeros())) as usize
}

/// Copies `s` (at most 32 bytes) to the start of `d` (32 bytes) by fixed-size copies.
#[inline]
fn copy_short(d: &mut [u8], s: &[u8]) {
    let d = &mut d[..32];
    let n = s.len();
    if n >= 16 {
        let n = n.min(32);
        d[..16].copy_from_slice(&s[..16]);
        d[n - 16..n].copy_from_slice(&s[n - 16..n]);
    } else if n >= 8 {
        d[..8].copy_from_slice(&s[..8]);
        d[n - 8..n].copy_from_slice(&s[n - 8..]);
    } else if n >= 4 {
        d[..4].copy_from_slice(&s[..4]);
        d[n - 4..n].copy_from_slice(&s[n - 4..]);
    } else if n > 0 {
        d[0] = s[0];
        d[n / 2] = s[n / 2];
        d[n - 1] = s[n - 1];
    }
}

/// Appends the kept text `t` at `at` of `row` (which has room for it), moving `at` past it.
#[inline(always)]
fn put_text(row: &mut [u8; ROW], at: &mut usize, t: &Text) {
    let a = *at;
    row[a..a + 32].copy_from_slice(&t.bytes);
    row[a + t.len] = b',';
    *at = a + t.len + 1;
}

/// A decimal counter: the digits of a number, right-aligned in 24 bytes.
#[derive(Debug, Clone, Copy)]
struct Counter {
    /// The number, if one was written.
    value: Option<u64>,
    digits: [u8; 24],
    /// Where the digits start.
    start: usize,
}

impl Counter {
    /// The counter at `x`.
    fn set(&mut self, x: u64) {
        let mut int = itoa::Buffer::new();
        let s = int.format(x).as_bytes();
        self.start = 24 - s.len();
        self.digits[self.start..].copy_from_slice(s);
        self.value = Some(x);
    }

    /// Counts one up (from a value below `u64::MAX`).
    #[inline]
    fn increment(&mut self) {
        self.value = self.value.map(|v| v + 1);
        let mut i = 24;
        while i > self.start {
            i -= 1;
            if self.digits[i] == b'9' {
                self.digits[i] = b'0';
            } else {
                self.digits[i] += 1;
                return;
            }
        }
        self.start -= 1;
        self.digits[self.start] = b'1';
    }
}

impl<'a> CsvRows<'a> {
    /// Rows appended to `out`.
    pub fn new(out: &'a mut Vec<u8>) -> Self {
        let mut table = COLUMN_TEXTS.with(std::cell::Cell::take);
        table.resize(COLUMN_SLOTS, Text::EMPTY);
        CsvRows {
            out,
            row: [0; ROW],
            at: 0,
            recent: [Text::EMPTY; RECENT],
            columns: table,
            index: Counter {
                value: None,
                digits: [b'0'; 24],
                start: 24,
            },
        }
    }

    /// Makes room for a field of up to 32 bytes and its comma in the row array (the row so far is
    /// moved to the buffer if there is none).
    #[inline(always)]
    fn room(&mut self) {
        if self.at > ROW - 33 {
            self.spill();
        }
    }

    /// Moves the row so far to the buffer.
    #[cold]
    fn spill(&mut self) {
        self.out.extend_from_slice(&self.row[..self.at]);
        self.at = 0;
    }

    /// Appends a field of `s` (at most 32 bytes); returns where it starts in the row array.
    #[inline(always)]
    fn put_short(&mut self, s: &[u8]) -> usize {
        self.room();
        let at = self.at;
        let len = s.len();
        copy_short(&mut self.row[at..at + 32], s);
        self.row[at + len] = b',';
        self.at = at + len + 1;
        at
    }

    /// Appends the text of `x`; returns where it starts in the row array.
    #[inline(always)]
    fn put_float(&mut self, x: f64) -> usize {
        let mut buffer = zmij::Buffer::new();
        let s = buffer.format(x).as_bytes();
        // Only numbers from 1e16 up are written with a positive exponent (and `+` only there).
        if x.abs() >= 1e16 && s.contains(&b'+') {
            let t = Float::new().text(x);
            self.room();
            let at = self.at;
            put_text(&mut self.row, &mut self.at, &t);
            return at;
        }
        self.put_short(s)
    }

    /// The text of the field that starts at `at`, the last one of the row array.
    #[inline(always)]
    fn kept(&self, x: f64, at: usize) -> Text {
        let mut bytes = [0; 32];
        bytes.copy_from_slice(&self.row[at..at + 32]);
        Text {
            bits: x.to_bits(),
            len: self.at - at - 1,
            bytes,
        }
    }

    /// A float field, in shortest round-trip form.
    #[inline]
    pub fn float(&mut self, x: f64) {
        let bits = x.to_bits();
        let k = slot(bits, RECENT);
        if self.recent[k].is(bits) {
            self.room();
            put_text(&mut self.row, &mut self.at, &self.recent[k]);
        } else {
            let at = self.put_float(x);
            self.recent[k] = self.kept(x, at);
        }
    }

    /// A float field of a column whose values come back over the rows (a grid's parameters).
    #[inline]
    pub fn float_in(&mut self, x: f64) {
        let bits = x.to_bits();
        let k = slot(bits, COLUMN_SLOTS);
        self.room();
        match self.columns.get(k) {
            Some(t) if t.is(bits) => put_text(&mut self.row, &mut self.at, t),
            _ => {
                let at = self.put_float(x);
                let t = self.kept(x, at);
                if let Some(s) = self.columns.get_mut(k) {
                    *s = t;
                }
            }
        }
    }

    /// An unsigned integer field.
    #[inline]
    pub fn uint(&mut self, x: u64) {
        let mut int = itoa::Buffer::new();
        self.put_short(int.format(x).as_bytes());
    }

    /// An unsigned integer field that is often one more than the last one written by `index`.
    #[inline]
    pub fn index(&mut self, x: u64) {
        match self.index.value {
            Some(v) if v < u64::MAX && x == v + 1 => self.index.increment(),
            Some(v) if x == v => {}
            _ => self.index.set(x),
        }
        self.room();
        let c = &self.index;
        let at = self.at;
        let len = 24 - c.start;
        copy_short(&mut self.row[at..at + 32], &c.digits[c.start..]);
        self.row[at + len] = b',';
        self.at = at + len + 1;
    }

    /// A text field, quoted if it must be.
    #[inline]
    pub fn text(&mut self, s: &str) {
        let b = s.as_bytes();
        if b.len() <= 32 && !b.iter().any(|&c| matches!(c, b',' | b'"' | b'\r' | b'\n')) {
            self.put_short(b);
        } else {
            self.long_text(b);
        }
    }

    /// A text field too long for the row array's fixed copies, or to be quoted.
    #[cold]
    fn long_text(&mut self, b: &[u8]) {
        self.spill();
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
        self.room();
        self.row[self.at] = b',';
        self.at += 1;
    }

    /// Ends the row (which must have at least two fields, or one that is not empty).
    #[inline]
    pub fn end_row(&mut self) {
        match self.at.checked_sub(1) {
            Some(last) => {
                self.row[last] = b'\n';
                self.out.extend_from_slice(&self.row[..self.at]);
                self.at = 0;
            }
            None => {
                if let Some(last) = self.out.last_mut() {
                    *last = b'\n';
                }
            }
        }
    }
}

impl Drop for CsvRows<'_> {
    /// Gives the table of [`CsvRows::float_in`] back to the thread, for its next rows (and appends an
    /// unfinished row, which a caller does not leave).
    fn drop(&mut self) {
        self.spill();
        let table = std::mem::take(&mut self.columns);
        COLUMN_TEXTS.with(|t| t.set(table));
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

    /// The text of `x`.
    #[inline]
    fn text(&mut self, x: f64) -> Text {
        let s = self.0.format(x).as_bytes();
        let mut t = Text {
            bits: x.to_bits(),
            len: s.len(),
            bytes: [0; 32],
        };
        copy_short(&mut t.bytes, s);
        // Only numbers from 1e16 up are written with a positive exponent.
        if x.abs() >= 1e16
            && let Some(p) = s.iter().position(|&c| c == b'+')
        {
            t.bytes.copy_within(p + 1..32, p);
            t.len -= 1;
        }
        t
    }

    /// Appends the form of `x` to `out`.
    #[inline]
    pub fn write(&mut self, x: f64, out: &mut Vec<u8>) {
        let t = self.text(x);
        out.extend_from_slice(&t.bytes[..t.len]);
    }
}

impl Default for Float {
    fn default() -> Self {
        Float::new()
    }
}

/// The rows of a CSV designs table whose `status` is `ok` and whose column `name` has a value:
/// `f(row, value)` for each, in row order, read record by record.
///
/// # Errors
///
/// An unreadable file, no `status` column or none of that name, or a field that is not a number,
/// with the path.
pub fn for_each_ok_value(
    path: &std::path::Path,
    name: &str,
    mut f: impl FnMut(u64, f64),
) -> Result<(), TableError> {
    let e = |m: String| TableError::damaged(path, m);
    let mut r = csv::Reader::from_path(path).map_err(|x| e(x.to_string()))?;
    let header = r.headers().map_err(|x| e(x.to_string()))?;
    let find = |n: &str| header.iter().position(|h| h == n);
    let at = find(name).ok_or_else(|| e(format!("no column `{name}`")))?;
    let status =
        find(col::status).ok_or_else(|| e("no `status` column: not a designs table".into()))?;
    let mut rec = csv::StringRecord::new();
    let mut row = 0u64;
    while r.read_record(&mut rec).map_err(|x| e(x.to_string()))? {
        let field = rec.get(at).unwrap_or("");
        if rec.get(status) == Some("ok") && !field.is_empty() {
            let v = field.parse().map_err(|_| {
                e(format!(
                    "row {}: `{field}` in `{name}` is not a number",
                    row + 1
                ))
            })?;
            f(row, v);
        }
        row += 1;
    }
    Ok(())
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
    fn kept_texts_are_the_texts_of_their_values() {
        // More values than slots, coming back in another order: every field is its value's text.
        let values: Vec<f64> = (0..3 * COLUMN_SLOTS)
            .map(|i| (i as f64 * 0.37).sin() * 10f64.powi(i as i32 % 40 - 20))
            .collect();
        let mut out = Vec::new();
        let mut expected = String::new();
        let mut w = CsvRows::new(&mut out);
        for pass in 0..3 {
            for k in 0..values.len() {
                let x = values[(k * (2 * pass + 1)) % values.len()];
                w.float_in(x);
                w.float(-x);
                w.float(x);
                w.end_row();
                expected.push_str(&format!("{},{},{}\n", ryu(x), ryu(-x), ryu(x)));
            }
        }
        drop(w);
        let mut w = CsvRows::new(&mut out);
        for i in (0..20).chain(u64::MAX - 3..=u64::MAX) {
            w.index(i);
            w.index(i);
            w.end_row();
            expected.push_str(&format!("{i},{i}\n"));
        }
        drop(w);
        assert_eq!(String::from_utf8(out).unwrap(), expected);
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
        let mut w = CsvRows::new(&mut out);
        // Indices that count up, stay, jump and carry over digits.
        let indices = [8, 9, 10, 10, 11, 99, 100, 7, 999_999, 1_000_000];
        for (i, t) in texts.iter().enumerate() {
            w.uint(i as u64);
            w.index(indices[i]);
            w.text(t);
            w.empty();
            w.float(0.25 * i as f64);
            w.text(t);
            w.float_in(1e20 * (i / 3) as f64);
            w.float(0.5 * (i % 2) as f64);
            w.float(f64::NAN);
            w.float(0.5 * (i % 2) as f64);
            w.float(0.25 * i as f64);
            w.uint(u64::MAX >> (6 * i));
            w.end_row();
            rows.push(vec![
                i.to_string(),
                indices[i].to_string(),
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
        drop(w);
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
