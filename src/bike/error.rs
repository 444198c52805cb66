//! The error type of bike files and bike parameters.

use std::fmt;

use super::warning::num;
use crate::doc::{DocError, Location, shown};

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
    /// A parameter of a JBike6 bike asked for as a sensitivity, which is taken with respect to the
    /// benchmark parameters only.
    #[error(
        "parameter `{name}` of a jbike6 bike: sensitivities are derivatives with respect to the \
         benchmark parameters (w, c, lam, lam_deg, g, rR, mR, …, IFyy); name those, or convert the \
         bike with `whipple convert --to benchmark` first"
    )]
    NotBenchmarkParam {
        /// The name asked for.
        name: String,
    },
    /// A parameter value that is NaN or infinite.
    #[error("parameter `{name}` = {value}: must be a finite number")]
    NotFinite {
        /// The parameter name.
        name: String,
        /// The value.
        value: f64,
    },
    /// A line of a JBini or BicycleParameters file that cannot be used: not an assignment, a value that
    /// is not a number, a number with a unit, a parameter given twice…
    #[error("{location}: cannot read `{line}`: {message}")]
    Line {
        /// The file and the 1-based line.
        location: Location,
        /// The line as written (trimmed, shortened when long).
        line: String,
        /// What is wrong, and how to fix it.
        message: String,
    },
    /// Parameters that a JBini or BicycleParameters file must give and does not.
    #[error("{location}: missing {what}: {}", .missing.join(", "))]
    Missing {
        /// The file.
        location: Location,
        /// What is missing, e.g. `parameters of a JBini file`.
        what: String,
        /// Each missing parameter, with its meaning, e.g. `` `mrack` (rear rack mass, kg) ``.
        missing: Vec<String>,
    },
    /// A file that holds only a rider's body (BicycleParameters' `<Rider><Bike>Benchmark.txt`) where a
    /// bike is expected.
    #[error(
        "{location}: this file holds only a rider (the body B alone: mB, xB, zB, IBxx, IBxz, IByy, IBzz, as \
         BicycleParameters' <Rider><Bike>Benchmark.txt files do), not a bicycle: give it with `--rider {}` \
         beside the bicycle's file (in a study, `rider = \"…\"` beside `bike =`)",
        .location.path
    )]
    RiderOnly {
        /// The file.
        location: Location,
    },
    /// A file given as a rider that does not hold a rider's body alone.
    #[error(
        "{location}: not a rider file: {why} (a rider file, as BicycleParameters' \
         <Rider><Bike>Benchmark.txt, holds the rider's body alone: mB, xB, zB, IBxx, IBxz, IByy, IBzz)"
    )]
    NotARider {
        /// The file, and the line when one line tells.
        location: Location,
        /// Why it is not one.
        why: String,
    },
    /// An uncertainty (standard deviation) that is negative, NaN or infinite.
    #[error("uncertainty of `{name}` = {value}: must be a finite number >= 0")]
    Uncertainty {
        /// The parameter name.
        name: String,
        /// The value given.
        value: f64,
    },
    /// A bike that breaks validity rules (see [`crate::bike::Bike::validate`]); one line per violation.
    #[error("{}", join_lines(.0))]
    Invalid(Vec<Violation>),
}

impl BikeError {
    /// A [`BikeError::Line`]: `message` about line `line` (1-based) of the file `path`, whose text is
    /// `text` (shown trimmed, shortened when long).
    pub(crate) fn line(path: &str, line: usize, text: &str, message: impl fmt::Display) -> Self {
        BikeError::Line {
            location: Location::new(path, Some(line)),
            line: shown(text),
            message: message.to_string(),
        }
    }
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

/// A broken validity rule.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// The parameter, in the description's own names (`mB`, `rider.I11`); several comma-separated names,
    /// or a derived quantity (`det M0`), for rules on a combination.
    pub param: String,
    /// Its value (SI units; radians for angles).
    pub value: f64,
    /// The rule, e.g. `masses must be >= 0`.
    pub rule: String,
    /// The file and line of the parameter, for a bike loaded from a file whose value was not changed since.
    pub location: Option<Location>,
}

impl fmt::Display for Violation {
    /// `bikes/x.toml:7: parameter `mB` = -1: masses must be >= 0` (no location when there is none).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(loc) = &self.location {
            write!(f, "{loc}: ")?;
        }
        write!(
            f,
            "parameter `{}` = {}: {}",
            self.param,
            num(self.value),
            self.rule
        )
    }
}
