//! The error type of bike files and bike parameters.

use super::doc::DocError;
use super::validate::Violation;

/// An error loading a bike or addressing its parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BikeError {
    /// A problem in the bike file: unreadable, empty, bad TOML, unknown or missing key, bad value.
    #[error(transparent)]
    Doc(#[from] DocError),
    /// A parameter name that the bike's description does not have.
    #[error("unknown parameter `{name}` for a {format} bike{}", suggestion_text(.suggestion))]
    UnknownParam {
        /// The name asked for.
        name: String,
        /// The bike's description (`"benchmark"` or `"jbike6"`).
        format: &'static str,
        /// The closest valid name, when one is close enough.
        suggestion: Option<String>,
    },
    /// A parameter value that is NaN or infinite.
    #[error("parameter `{name}` = {value}: must be a finite number")]
    NotFinite {
        /// The parameter name.
        name: String,
        /// The value.
        value: f64,
    },
    /// A bike that breaks validity rules (see [`crate::bike::Bike::validate`]); one line per violation.
    #[error("{}", join_lines(.0))]
    Invalid(Vec<Violation>),
}

fn suggestion_text(s: &Option<String>) -> String {
    match s {
        Some(s) => format!("; did you mean `{s}`?"),
        None => String::new(),
    }
}

fn join_lines(v: &[Violation]) -> String {
    v.iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join("\n")
}
