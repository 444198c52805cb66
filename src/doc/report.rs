//! An error as one line of text with its causes, and the operating system's error kept where an
//! error must be cloned and compared.
//!
//! whipple's errors follow the Rust API guidelines: a message says what failed, and its cause is its
//! [`Error::source`], not repeated in the message. [`error_chain`] joins a message and its causes
//! with `: ` (`bikes/x.toml: cannot read the file: No such file or directory (os error 2)`), as
//! `anyhow`'s `{:#}` does, but leaves out a cause that the text before already ends with: some
//! crates' errors (Arrow's `Io error: …`, plotters') repeat their source in their own message.

use std::error::Error;
use std::fmt;
use std::io;
use std::sync::Arc;

/// `err` and its causes, joined by `: ` (see the module documentation).
pub fn error_chain(err: &(dyn Error + 'static)) -> String {
    let mut messages = Vec::new();
    let mut next = Some(err);
    while let Some(e) = next {
        messages.push(e.to_string());
        next = e.source();
    }
    join_causes(messages)
}

/// Messages from the outermost to the innermost cause, joined by `: `: a cause the text so far
/// already ends with is left out, and a message that repeats the one before it whole as its start
/// (`drawing x.png` then `drawing x.png: …`) replaces it.
pub fn join_causes(messages: impl IntoIterator<Item = String>) -> String {
    let mut parts: Vec<String> = Vec::new();
    for m in messages {
        if m.is_empty() {
            continue;
        }
        if let Some(last) = parts.last_mut() {
            if last.ends_with(&m) {
                continue;
            }
            if m.starts_with(last.as_str()) {
                *last = m;
                continue;
            }
        }
        parts.push(m);
    }
    parts.join(": ")
}

/// An operating system error that can be cloned and compared (by kind and message), for the errors
/// of files that are themselves `Clone` and `PartialEq`. Its source is the [`io::Error`] itself, so a
/// caller walking the causes finds it (a closed pipe, a full disk).
#[derive(Debug, Clone)]
pub struct IoCause(Arc<io::Error>);

impl IoCause {
    /// The operating system's error.
    pub fn io(&self) -> &io::Error {
        &self.0
    }
}

impl From<io::Error> for IoCause {
    fn from(e: io::Error) -> IoCause {
        IoCause(Arc::new(e))
    }
}

impl PartialEq for IoCause {
    fn eq(&self, other: &IoCause) -> bool {
        self.0.kind() == other.0.kind() && self.0.to_string() == other.0.to_string()
    }
}

impl fmt::Display for IoCause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl Error for IoCause {
    fn source(&self) -> Option<&(dyn Error + 'static)> {
        Some(&*self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, thiserror::Error)]
    #[error("reading x.toml")]
    struct Outer(#[source] IoCause);

    #[test]
    fn the_chain_names_each_cause_once() {
        let e = Outer(io::Error::from(io::ErrorKind::NotFound).into());
        assert_eq!(error_chain(&e), "reading x.toml: entity not found");
        // The io::Error itself is in the chain, for callers looking for a kind.
        let mut kinds = Vec::new();
        let mut next: Option<&(dyn Error + 'static)> = Some(&e);
        while let Some(c) = next {
            if let Some(io) = c.downcast_ref::<io::Error>() {
                kinds.push(io.kind());
            }
            next = c.source();
        }
        assert_eq!(kinds, [io::ErrorKind::NotFound]);
    }

    #[test]
    fn repeated_causes_are_left_out() {
        let m = |v: &[&str]| join_causes(v.iter().map(|s| s.to_string()));
        assert_eq!(
            m(&["/dev/stdout", "Io error: Broken pipe", "Broken pipe"]),
            "/dev/stdout: Io error: Broken pipe"
        );
        assert_eq!(
            m(&[
                "drawing x.png",
                "drawing x.png: no such folder",
                "no such folder"
            ]),
            "drawing x.png: no such folder"
        );
        assert_eq!(m(&["a", "b", "c"]), "a: b: c");
        assert_eq!(m(&[]), "");
    }
}
