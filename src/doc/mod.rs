//! A spanned TOML document: typed access to the tables of a TOML file with errors that say where.
//!
//! [`Document::parse`] parses text with [`toml::de::DeTable::parse`], which keeps the byte span of every
//! key and value. [`Table`] then turns entries into typed values (finite numbers, angles with an optional
//! `_deg` key, strings, sub-tables, arrays of numbers) and reports every problem as a [`DocError`] that
//! carries the file path, the 1-based line, the dotted key path, the offending value as written and the
//! rule it breaks. Unknown keys are errors that suggest the closest valid key.
//!
//! The layer knows nothing about bicycles: bike files ([`crate::bike`]) and study files use it alike.
//! No input makes it panic.

use std::fmt;
use std::ops::Range;
use std::path::Path;

use toml::de::{DeTable, DeValue};

mod files;
mod report;
pub use files::{MAX_FILE_BYTES, read_bounded, read_text, visible_controls};
pub use report::{IoCause, error_chain, join_causes};

/// Where something is in a file: its path and, when known, its 1-based line.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Location {
    /// The file path, as given by the caller (used only for messages).
    pub path: String,
    /// The 1-based line number, when known.
    pub line: Option<usize>,
}

impl Location {
    /// A location in `path` at `line`.
    pub fn new(path: impl Into<String>, line: Option<usize>) -> Self {
        Location {
            path: path.into(),
            line,
        }
    }
}

impl fmt::Display for Location {
    /// `path:line`, or `path` when the line is unknown.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{}", self.path, line),
            None => write!(f, "{}", self.path),
        }
    }
}

/// A problem in a TOML document: its location, and what is wrong.
///
/// The `Display` form reads like `bikes/x.toml:7: key `mB` = "heavy": must be a finite number, found a string`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DocError {
    /// The file could not be read.
    #[error("{location}: cannot {action}")]
    Io {
        /// The file.
        location: Location,
        /// What failed: `read the file`, `read the rider file`, `write the file`.
        action: &'static str,
        /// What the operating system said.
        #[source]
        source: IoCause,
    },
    /// The file holds no keys at all (empty, or only comments).
    #[error("{location}: the file is empty{hint}")]
    Empty {
        /// The file.
        location: Location,
        /// What the file should start with (may be empty), e.g. `: expected `format = "benchmark"``.
        hint: String,
    },
    /// The text is not valid TOML.
    #[error("{location}: TOML syntax error: {message}")]
    Syntax {
        /// Where the parser stopped.
        location: Location,
        /// The parser's message.
        message: String,
    },
    /// A key that the table does not allow.
    #[error("{location}: unknown key `{key}`{}", suggestion_text(.suggestion))]
    UnknownKey {
        /// Where the key is.
        location: Location,
        /// The dotted key path, e.g. `rider.mas`.
        key: String,
        /// The closest allowed key (last component only), when one is close enough.
        suggestion: Option<String>,
    },
    /// A required key is absent.
    #[error("{location}: missing key `{key}`{hint}")]
    MissingKey {
        /// The table that lacks it (its header line when it has one).
        location: Location,
        /// The dotted key path, e.g. `rider.Izz`.
        key: String,
        /// Extra advice (may be empty), e.g. ` (or give `x` and `y`)`.
        hint: String,
    },
    /// A value that breaks a rule: wrong type, not finite, both forms of one key, out of range…
    #[error("{location}: key `{key}` = {value}: {rule}")]
    Invalid {
        /// Where the value is.
        location: Location,
        /// The dotted key path.
        key: String,
        /// The value as written in the file (shortened when long).
        value: String,
        /// The rule it breaks, e.g. `must be a finite number`.
        rule: String,
    },
}

fn suggestion_text(s: &Option<String>) -> String {
    match s {
        Some(s) => format!("; did you mean `{s}`?"),
        None => String::new(),
    }
}

impl DocError {
    /// A file at `path` that could not be read or written: the `action` that failed (`read the
    /// file`, `read the rider file`, `write the file`) and why.
    pub fn io(path: &std::path::Path, action: &'static str, source: std::io::Error) -> DocError {
        DocError::Io {
            location: Location::new(path.display().to_string(), None),
            action,
            source: source.into(),
        }
    }

    /// The location the error refers to.
    pub fn location(&self) -> &Location {
        match self {
            DocError::Io { location, .. }
            | DocError::Empty { location, .. }
            | DocError::Syntax { location, .. }
            | DocError::UnknownKey { location, .. }
            | DocError::MissingKey { location, .. }
            | DocError::Invalid { location, .. } => location,
        }
    }
}

/// The candidate closest to `word` by edit distance (case-insensitive optimal string alignment), when it is
/// close enough to be a plausible misspelling: at most 2 edits, or at most a third of the longer length.
/// Ties go to the candidate whose pattern of repeated letters is most like the word's (so `IBxy` suggests
/// `IBxz`, not `IBxx`), then to the first one.
pub fn closest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let lower = word.to_lowercase();
    let mut best: Option<(usize, usize, &'a str)> = None;
    for c in candidates {
        let d = strsim::osa_distance(&lower, &c.to_lowercase());
        let shape = same_shape(word, c);
        if best.is_none_or(|(bd, bs, _)| d < bd || (d == bd && shape > bs)) {
            best = Some((d, shape, c));
        }
    }
    let (d, _, c) = best?;
    let len = word.chars().count().max(c.chars().count());
    (d <= 2 || 3 * d <= len).then_some(c).filter(|_| d < len)
}

/// The number of pairs of positions where `a` and `b` agree on whether the two letters are equal.
fn same_shape(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let n = a.len().min(b.len()).min(32);
    let mut count = 0;
    for i in 0..n {
        for j in i + 1..n {
            count += usize::from((a[i] == a[j]) == (b[i] == b[j]));
        }
    }
    count
}

/// Render a key for a dotted path: bare when TOML allows it, quoted otherwise.
fn key_text(key: &str) -> String {
    let bare = !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare {
        key.to_string()
    } else {
        format!("{key:?}")
    }
}

/// The dotted path of `key` inside the table at `prefix` (empty prefix: the top level).
pub fn dotted(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key_text(key)
    } else {
        format!("{prefix}.{}", key_text(key))
    }
}

/// A parsed TOML document with its path and line index.
#[derive(Debug, Clone)]
pub struct Document<'i> {
    path: String,
    text: &'i str,
    root: DeTable<'i>,
    line_starts: Vec<usize>,
}

impl<'i> Document<'i> {
    /// Parse `text`; `path` is used only in messages. A syntax error is a [`DocError::Syntax`] with the
    /// line where the parser stopped. An empty document is not an error here (see [`Document::is_empty`]).
    pub fn parse(path: impl AsRef<Path>, text: &'i str) -> Result<Self, DocError> {
        let path = path.as_ref().display().to_string();
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        let mut doc = Document {
            path,
            text,
            root: DeTable::new(),
            line_starts,
        };
        match DeTable::parse(text) {
            Ok(root) => {
                doc.root = root.into_inner();
                Ok(doc)
            }
            Err(e) => Err(DocError::Syntax {
                location: doc.location(e.span().map(|s| doc.line(s.start))),
                message: e.message().to_string(),
            }),
        }
    }

    /// The file path given to [`Document::parse`].
    pub fn path(&self) -> &str {
        &self.path
    }

    /// The source text.
    pub fn text(&self) -> &'i str {
        self.text
    }

    /// Whether the document holds no keys (empty text, or only comments and blank lines).
    pub fn is_empty(&self) -> bool {
        self.root.is_empty()
    }

    /// The 1-based line of a byte offset into the text.
    pub fn line(&self, offset: usize) -> usize {
        self.line_starts.partition_point(|&s| s <= offset).max(1)
    }

    /// A [`Location`] in this file.
    pub fn location(&self, line: Option<usize>) -> Location {
        Location::new(self.path.clone(), line)
    }

    /// The error for an empty document, with a hint on what it should contain (e.g.
    /// `a bike file needs `format = "benchmark"` or `format = "jbike6"``).
    pub fn empty_error(&self, hint: &str) -> DocError {
        DocError::Empty {
            location: self.location(None),
            hint: if hint.is_empty() {
                String::new()
            } else {
                format!(": {hint}")
            },
        }
    }

    /// The top-level table.
    pub fn root(&self) -> Table<'_, 'i> {
        Table {
            doc: self,
            table: &self.root,
            prefix: String::new(),
            header: None,
        }
    }

    /// The text of a span, shortened to about 60 characters, for messages.
    fn snippet(&self, span: Range<usize>) -> String {
        let s = self.text.get(span).unwrap_or("").trim();
        let s = s.lines().next().unwrap_or("");
        if s.chars().count() > 60 {
            let mut t: String = s.chars().take(57).collect();
            t.push_str("...");
            t
        } else {
            s.to_string()
        }
    }
}

/// A value with its key, for typed conversion and errors.
#[derive(Debug, Clone)]
pub struct Item<'a, 'i> {
    doc: &'a Document<'i>,
    prefix: String,
    key: &'a str,
    key_span: Range<usize>,
    value: &'a DeValue<'i>,
    value_span: Range<usize>,
}

impl<'a, 'i> Item<'a, 'i> {
    /// The key (last component).
    pub fn key(&self) -> &'a str {
        self.key
    }

    /// The dotted key path.
    pub fn path(&self) -> String {
        dotted(&self.prefix, self.key)
    }

    /// The raw TOML value.
    pub fn value(&self) -> &'a DeValue<'i> {
        self.value
    }

    /// The 1-based line of the key.
    pub fn line(&self) -> usize {
        self.doc.line(self.key_span.start)
    }

    /// The value as written in the file (shortened when long).
    pub fn text(&self) -> String {
        match self.value {
            DeValue::Table(_) => "(a table)".to_string(),
            _ => self.doc.snippet(self.value_span.clone()),
        }
    }

    /// An [`DocError::Invalid`] for this value with the given rule.
    pub fn error(&self, rule: impl Into<String>) -> DocError {
        let line = match self.value {
            DeValue::Table(_) | DeValue::Array(_) => self.line(),
            _ => self.doc.line(self.value_span.start),
        };
        DocError::Invalid {
            location: self.doc.location(Some(line)),
            key: self.path(),
            value: self.text(),
            rule: rule.into(),
        }
    }

    fn wrong_type(&self, expected: &str) -> DocError {
        self.error(format!(
            "must be {expected}, found {}",
            article(self.value.type_str())
        ))
    }

    /// The value as a finite number; integers are accepted. NaN and ±infinity are errors.
    pub fn as_f64(&self) -> Result<f64, DocError> {
        number(self.value)
            .ok_or_else(|| self.wrong_type("a finite number"))
            .and_then(|x| {
                if x.is_finite() {
                    Ok(x)
                } else {
                    Err(self.error("must be a finite number"))
                }
            })
    }

    /// The value as an integer (no fractional part, within i64).
    pub fn as_i64(&self) -> Result<i64, DocError> {
        match self.value {
            DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix())
                .map_err(|_| self.error("integer out of range")),
            _ => Err(self.wrong_type("an integer")),
        }
    }

    /// The value as a string.
    pub fn as_str(&self) -> Result<&'a str, DocError> {
        match self.value {
            DeValue::String(s) => Ok(s.as_ref()),
            _ => Err(self.wrong_type("a string")),
        }
    }

    /// The value as a boolean.
    pub fn as_bool(&self) -> Result<bool, DocError> {
        match self.value {
            DeValue::Boolean(b) => Ok(*b),
            _ => Err(self.wrong_type("a boolean")),
        }
    }

    /// The value as an array of finite numbers.
    pub fn as_f64_array(&self) -> Result<Vec<f64>, DocError> {
        let DeValue::Array(a) = self.value else {
            return Err(self.wrong_type("an array of numbers"));
        };
        a.iter()
            .enumerate()
            .map(|(i, v)| match number(v.get_ref()) {
                Some(x) if x.is_finite() => Ok(x),
                Some(_) => Err(self.error(format!("element {i} must be a finite number"))),
                None => Err(self.error(format!(
                    "element {i} must be a finite number, found {}",
                    article(v.get_ref().type_str())
                ))),
            })
            .collect()
    }

    /// The value as an array of strings.
    pub fn as_str_array(&self) -> Result<Vec<&'a str>, DocError> {
        let DeValue::Array(a) = self.value else {
            return Err(self.wrong_type("an array of strings"));
        };
        a.iter()
            .enumerate()
            .map(|(i, v)| match v.get_ref() {
                DeValue::String(s) => Ok(s.as_ref()),
                other => Err(self.error(format!(
                    "element {i} must be a string, found {}",
                    article(other.type_str())
                ))),
            })
            .collect()
    }

    /// The value as a sub-table.
    pub fn as_table(&self) -> Result<Table<'a, 'i>, DocError> {
        match self.value {
            DeValue::Table(t) => Ok(Table {
                doc: self.doc,
                table: t,
                prefix: self.path(),
                header: Some(self.key_span.start),
            }),
            _ => Err(self.wrong_type("a table")),
        }
    }

    /// The value as an array of tables (`[[key]]` headers, or an array of inline tables). The tables'
    /// dotted paths are `key[0]`, `key[1]`, … (0-based) and their lines those of their headers.
    pub fn as_table_array(&self) -> Result<Vec<Table<'a, 'i>>, DocError> {
        let DeValue::Array(a) = self.value else {
            return Err(self.wrong_type("an array of tables"));
        };
        a.iter()
            .enumerate()
            .map(|(i, v)| match v.get_ref() {
                DeValue::Table(t) => Ok(Table {
                    doc: self.doc,
                    table: t,
                    prefix: format!("{}[{i}]", self.path()),
                    header: Some(v.span().start),
                }),
                other => Err(self.error(format!(
                    "element {i} must be a table, found {}",
                    article(other.type_str())
                ))),
            })
            .collect()
    }

    /// The value as an array of arrays of finite numbers (e.g. `[[0.1, 0.2], [0.3, 0.4]]`).
    pub fn as_f64_rows(&self) -> Result<Vec<Vec<f64>>, DocError> {
        let DeValue::Array(a) = self.value else {
            return Err(self.wrong_type("an array of arrays of numbers"));
        };
        a.iter()
            .enumerate()
            .map(|(i, row)| {
                let DeValue::Array(r) = row.get_ref() else {
                    return Err(self.error(format!(
                        "element {i} must be an array of numbers, found {}",
                        article(row.get_ref().type_str())
                    )));
                };
                r.iter()
                    .enumerate()
                    .map(|(j, v)| match number(v.get_ref()) {
                        Some(x) if x.is_finite() => Ok(x),
                        Some(_) => {
                            Err(self.error(format!("element {i}, {j} must be a finite number")))
                        }
                        None => Err(self.error(format!(
                            "element {i}, {j} must be a finite number, found {}",
                            article(v.get_ref().type_str())
                        ))),
                    })
                    .collect()
            })
            .collect()
    }
}

fn article(type_str: &str) -> String {
    match type_str.chars().next() {
        Some('a' | 'e' | 'i' | 'o' | 'u') => format!("an {type_str}"),
        _ => format!("a {type_str}"),
    }
}

/// A TOML number as f64 (integers converted; may be NaN or infinite); `None` for other types.
fn number(v: &DeValue<'_>) -> Option<f64> {
    match v {
        DeValue::Float(f) => Some(f.as_str().parse::<f64>().unwrap_or(f64::NAN)),
        DeValue::Integer(i) => Some(
            i128::from_str_radix(i.as_str(), i.radix())
                .map(|n| n as f64)
                .unwrap_or(f64::NAN),
        ),
        _ => None,
    }
}

/// A table of a [`Document`], with its dotted path, for typed access.
#[derive(Debug, Clone)]
pub struct Table<'a, 'i> {
    doc: &'a Document<'i>,
    table: &'a DeTable<'i>,
    prefix: String,
    header: Option<usize>,
}

impl<'a, 'i> Table<'a, 'i> {
    /// The document this table belongs to.
    pub fn doc(&self) -> &'a Document<'i> {
        self.doc
    }

    /// The dotted path of this table (empty for the top level).
    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    /// The dotted path of `key` in this table.
    pub fn path_of(&self, key: &str) -> String {
        dotted(&self.prefix, key)
    }

    /// The 1-based line of the table's header (or of its first dotted key); `None` for the top level.
    pub fn line(&self) -> Option<usize> {
        self.header.map(|o| self.doc.line(o))
    }

    /// Whether the table has no keys.
    pub fn is_empty(&self) -> bool {
        self.table.is_empty()
    }

    /// Whether the table has `key`.
    pub fn contains(&self, key: &str) -> bool {
        self.table.contains_key(key)
    }

    /// The keys with their 1-based lines, in file order.
    pub fn keys(&self) -> Vec<(&'a str, usize)> {
        let mut keys: Vec<_> = self
            .table
            .iter()
            .map(|(k, _)| (k.get_ref().as_ref(), k.span().start))
            .collect();
        keys.sort_by_key(|&(_, s)| s);
        keys.into_iter()
            .map(|(k, s)| (k, self.doc.line(s)))
            .collect()
    }

    /// The 1-based line of `key`, when present.
    pub fn line_of(&self, key: &str) -> Option<usize> {
        self.table
            .get_key_value(key)
            .map(|(k, _)| self.doc.line(k.span().start))
    }

    /// The entry for `key`, when present.
    pub fn get(&self, key: &str) -> Option<Item<'a, 'i>> {
        self.table.get_key_value(key).map(|(k, v)| Item {
            doc: self.doc,
            prefix: self.prefix.clone(),
            key: k.get_ref().as_ref(),
            key_span: k.span(),
            value: v.get_ref(),
            value_span: v.span(),
        })
    }

    /// A [`DocError::MissingKey`] for `key` in this table, located at the table's header.
    pub fn missing(&self, key: &str, hint: &str) -> DocError {
        DocError::MissingKey {
            location: self.doc.location(self.line()),
            key: self.path_of(key),
            hint: hint.to_string(),
        }
    }

    /// Error on the first key (in file order) that is not in `allowed`, suggesting the closest allowed one.
    pub fn check_keys(&self, allowed: &[&str]) -> Result<(), DocError> {
        self.check_keys_with(allowed, &[])
    }

    /// Like [`Table::check_keys`], with known wrong names: a key `wrong` of a pair `(wrong, right)` in
    /// `aliases` suggests `right` (e.g. `("gravity", "g")`), whatever the edit distance.
    pub fn check_keys_with(
        &self,
        allowed: &[&str],
        aliases: &[(&str, &str)],
    ) -> Result<(), DocError> {
        match self.unknown_keys(allowed, aliases).into_iter().next() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Every key not in `allowed`, in file order, as [`Table::check_keys_with`] reports the first.
    pub fn unknown_keys(&self, allowed: &[&str], aliases: &[(&str, &str)]) -> Vec<DocError> {
        let mut out = Vec::new();
        for (k, line) in self.keys() {
            if !allowed.contains(&k) {
                let alias = aliases
                    .iter()
                    .find(|(wrong, _)| *wrong == k)
                    .map(|(_, r)| *r);
                out.push(DocError::UnknownKey {
                    location: self.doc.location(Some(line)),
                    key: self.path_of(k),
                    suggestion: alias
                        .or_else(|| closest(k, allowed.iter().copied()))
                        .map(str::to_string),
                });
            }
        }
        out
    }

    /// The required entry `key`.
    pub fn require(&self, key: &str) -> Result<Item<'a, 'i>, DocError> {
        self.get(key).ok_or_else(|| self.missing(key, ""))
    }

    /// An optional finite number (integers accepted).
    pub fn opt_f64(&self, key: &str) -> Result<Option<f64>, DocError> {
        self.get(key).map(|i| i.as_f64()).transpose()
    }

    /// A required finite number (integers accepted).
    pub fn f64(&self, key: &str) -> Result<f64, DocError> {
        self.require(key)?.as_f64()
    }

    /// An optional angle in radians, given either as `key` (radians) or as `key_deg` (degrees, converted
    /// with [`f64::to_radians`]). Both forms at once are an error. Returns the value and its line.
    pub fn opt_angle(&self, key: &str) -> Result<Option<(f64, usize)>, DocError> {
        let deg_key = format!("{key}_deg");
        match (self.get(key), self.get(&deg_key)) {
            (Some(_), Some(d)) => Err(d.error(format!(
                "give `{}` (radians) or `{}` (degrees), not both",
                key_text(key),
                key_text(&deg_key)
            ))),
            (Some(r), None) => Ok(Some((r.as_f64()?, r.line()))),
            (None, Some(d)) => Ok(Some((d.as_f64()?.to_radians(), d.line()))),
            (None, None) => Ok(None),
        }
    }

    /// A required angle in radians (see [`Table::opt_angle`]).
    pub fn angle(&self, key: &str) -> Result<(f64, usize), DocError> {
        self.opt_angle(key)?.ok_or_else(|| {
            self.missing(
                key,
                &format!(
                    " (radians; or `{}` in degrees)",
                    key_text(&format!("{key}_deg"))
                ),
            )
        })
    }

    /// An optional string.
    pub fn opt_str(&self, key: &str) -> Result<Option<&'a str>, DocError> {
        self.get(key).map(|i| i.as_str()).transpose()
    }

    /// A required string.
    pub fn str(&self, key: &str) -> Result<&'a str, DocError> {
        self.require(key)?.as_str()
    }

    /// An optional sub-table.
    pub fn opt_table(&self, key: &str) -> Result<Option<Table<'a, 'i>>, DocError> {
        self.get(key).map(|i| i.as_table()).transpose()
    }

    /// A required sub-table.
    pub fn table(&self, key: &str) -> Result<Table<'a, 'i>, DocError> {
        self.require(key)?.as_table()
    }

    /// Every entry that is not a table, in file order, sub-tables flattened: each with its name, the
    /// keys from this table down joined by `.` as written (`rider.mass`, not quoted), and the entry.
    /// Arrays, arrays of tables included, are entries, not flattened.
    pub fn flatten(&self) -> Vec<(String, Item<'a, 'i>)> {
        let mut out = Vec::new();
        self.flatten_into("", &mut out);
        out
    }

    fn flatten_into(&self, prefix: &str, out: &mut Vec<(String, Item<'a, 'i>)>) {
        for (key, _) in self.keys() {
            let Some(item) = self.get(key) else { continue };
            let name = if prefix.is_empty() {
                key.to_string()
            } else {
                format!("{prefix}.{key}")
            };
            if matches!(item.value(), DeValue::Table(_))
                && let Ok(sub) = item.as_table()
            {
                sub.flatten_into(&name, out);
            } else {
                out.push((name, item));
            }
        }
    }
}

/// A line for messages: trimmed, shortened to about 80 characters, control characters but tabs made
/// visible (`\x1b`).
pub(crate) fn shown(line: &str) -> String {
    let t = line.trim();
    if t.chars().count() > 80 {
        let mut s: String = t.chars().take(77).collect();
        s.push_str("...");
        visible_controls(&s, true).into_owned()
    } else {
        visible_controls(t, true).into_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_prefers_the_same_letter_pattern_on_ties() {
        let names = ["IBxx", "IByy", "IBzz", "IBxz"];
        assert_eq!(closest("IBxy", names), Some("IBxz"));
        assert_eq!(closest("ibxx", names), Some("IBxx"));
        assert_eq!(closest("gravity", ["g", "w"]), None);
        assert_eq!(closest("mas", ["mass", "x"]), Some("mass"));
        assert_eq!(closest("anything", std::iter::empty()), None);
    }

    #[test]
    fn lines_are_one_based() {
        let doc = Document::parse("f.toml", "a = 1\n\nb = 2\n").unwrap();
        assert_eq!(doc.line(0), 1);
        assert_eq!(doc.line(5), 1);
        assert_eq!(doc.line(6), 2);
        assert_eq!(doc.line(7), 3);
        assert_eq!(doc.line(1000), 4);
        assert_eq!(doc.root().line_of("b"), Some(3));
        assert_eq!(doc.root().keys(), vec![("a", 1), ("b", 3)]);
    }

    #[test]
    fn typed_access_and_errors() {
        let text = "x = 1\ny = 2.5\ns = \"t\"\narr = [1, 2.0]\nbad = [1, \"a\"]\n[t]\nk = true\n";
        let doc = Document::parse("f.toml", text).unwrap();
        let root = doc.root();
        assert_eq!(root.f64("x"), Ok(1.0));
        assert_eq!(root.opt_f64("y"), Ok(Some(2.5)));
        assert_eq!(root.opt_f64("none"), Ok(None));
        assert_eq!(root.str("s"), Ok("t"));
        assert_eq!(root.get("arr").unwrap().as_f64_array(), Ok(vec![1.0, 2.0]));
        let e = root
            .get("bad")
            .unwrap()
            .as_f64_array()
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("f.toml:5: key `bad`") && e.contains("element 1"),
            "{e}"
        );
        let t = root.table("t").unwrap();
        assert_eq!(t.line(), Some(6));
        assert_eq!(t.get("k").unwrap().as_bool(), Ok(true));
        assert_eq!(t.path_of("k"), "t.k");
        let e = t.f64("k").unwrap_err().to_string();
        assert_eq!(
            e,
            "f.toml:7: key `t.k` = true: must be a finite number, found a boolean"
        );
        let e = t.f64("missing").unwrap_err().to_string();
        assert_eq!(e, "f.toml:6: missing key `t.missing`");
        assert_eq!(dotted("a", "b c"), "a.\"b c\"");
    }

    #[test]
    fn flatten_joins_keys_of_sub_tables() {
        let text = "a = 1\n[t]\nb = [1, 2]\nu.\"x y\" = 3\n[t.v]\nc = 4\n";
        let doc = Document::parse("f.toml", text).unwrap();
        let names: Vec<(String, usize)> = doc
            .root()
            .flatten()
            .into_iter()
            .map(|(n, item)| (n, item.line()))
            .collect();
        let want = [("a", 1), ("t.b", 3), ("t.u.x y", 4), ("t.v.c", 6)];
        assert_eq!(names, want.map(|(n, l)| (n.to_string(), l)));
        let e = doc.root().table("t").unwrap().flatten();
        assert_eq!(e[1].1.path(), "t.u.\"x y\"");
    }
}
