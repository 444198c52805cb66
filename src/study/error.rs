//! The errors of a study file: [`StudyError`], and the collection of every independent error of one
//! file into one [`StudyError::Several`], in file order, at most [`MAX_ERRORS`] of them.

use crate::bike::BikeError;
use crate::doc::{DocError, Location};

/// The most errors of one study file that are kept (and printed); the others are only counted.
pub const MAX_ERRORS: usize = 20;

/// An error in a study file or its bike file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    /// A problem in the study file: unreadable, bad TOML, unknown or missing key, bad value, unknown
    /// parameter, empty range, duplicate axis…
    #[error(transparent)]
    Doc(#[from] DocError),
    /// The bike file named by the study could not be loaded.
    #[error("{location}: bike `{bike}`")]
    Bike {
        /// The `bike` key of the study file.
        location: Location,
        /// The bike file's path as resolved.
        bike: String,
        /// What is wrong with it.
        #[source]
        source: Box<BikeError>,
    },
    /// The rider file named by the study could not be loaded.
    #[error("{location}: rider `{rider}`")]
    Rider {
        /// The `rider` key of the study file.
        location: Location,
        /// The rider file's path as resolved.
        rider: String,
        /// What is wrong with it.
        #[source]
        source: Box<BikeError>,
    },
    /// More designs than the limit.
    #[error(
        "{location}: the study has {designs} designs, above the limit of {limit}; raise it with --max-designs"
    )]
    TooManyDesigns {
        /// The study file (and the first axis).
        location: Location,
        /// The count, as the product of the axis lengths (may exceed u64).
        designs: String,
        /// The limit.
        limit: u64,
    },
    /// Several independent errors of one study file. Its text is one line per error, then
    /// [`StudyError::count_line`].
    #[error("{}", several_text(.errors, .path, *.total))]
    Several {
        /// The study file.
        path: String,
        /// The errors, in file order (by line; those of no line first), none of them `Several`: at
        /// most [`MAX_ERRORS`].
        errors: Vec<StudyError>,
        /// How many errors were found, kept or not (at least two).
        total: usize,
    },
}

impl StudyError {
    /// The individual errors: those of a [`StudyError::Several`], else this one alone.
    pub fn errors(&self) -> &[StudyError] {
        match self {
            StudyError::Several { errors, .. } => errors,
            other => std::slice::from_ref(other),
        }
    }

    /// How many errors were found (more than [`StudyError::errors`] holds beyond [`MAX_ERRORS`]).
    pub fn count(&self) -> usize {
        match self {
            StudyError::Several { total, .. } => *total,
            _ => 1,
        }
    }

    /// For several errors, the line that counts them, e.g. `studies/x.toml: 3 errors`, or
    /// `studies/x.toml: 25 errors (the first 20 are shown)`; `None` for a single error.
    pub fn count_line(&self) -> Option<String> {
        match self {
            StudyError::Several {
                path,
                errors,
                total,
            } => Some(count_text(path, errors.len(), *total)),
            _ => None,
        }
    }

    /// The line the error is on (0 when it has none), for ordering.
    fn line(&self) -> usize {
        let location = match self {
            StudyError::Doc(e) => e.location(),
            StudyError::Bike { location, .. }
            | StudyError::Rider { location, .. }
            | StudyError::TooManyDesigns { location, .. } => location,
            StudyError::Several { .. } => return 0,
        };
        location.line.unwrap_or(0)
    }
}

fn count_text(path: &str, shown: usize, total: usize) -> String {
    if shown < total {
        format!("{path}: {total} errors (the first {shown} are shown)")
    } else {
        format!("{path}: {total} errors")
    }
}

fn several_text(errors: &[StudyError], path: &str, total: usize) -> String {
    // Each error with its causes: the list is one error's text, not a chain.
    let mut lines: Vec<String> = errors.iter().map(|e| crate::doc::error_chain(e)).collect();
    lines.push(count_text(path, errors.len(), total));
    lines.join("\n")
}

/// The errors found while loading one study file.
#[derive(Debug, Default)]
pub(super) struct Errors {
    list: Vec<StudyError>,
}

impl Errors {
    /// Keeps `e`.
    pub(super) fn push(&mut self, e: impl Into<StudyError>) {
        self.list.push(e.into());
    }

    /// Keeps the errors of a section.
    pub(super) fn extend(&mut self, errors: impl IntoIterator<Item = DocError>) {
        self.list.extend(errors.into_iter().map(StudyError::Doc));
    }

    /// The value of `r`, or `None` with its error kept.
    pub(super) fn ok<T, E: Into<StudyError>>(&mut self, r: Result<T, E>) -> Option<T> {
        r.map_err(|e| self.push(e)).ok()
    }

    /// Whether no error was found.
    pub(super) fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// The error of the file `path`: the one error found, or [`StudyError::Several`] in file order,
    /// without a missing key that an unknown key already accounts for (`nam = …` is an unknown key,
    /// with `name` suggested: `name` is not missing again), capped at [`MAX_ERRORS`].
    pub(super) fn into_error(self, path: &str) -> StudyError {
        let misspelt: Vec<String> = self
            .list
            .iter()
            .filter_map(|e| match e {
                StudyError::Doc(DocError::UnknownKey {
                    key,
                    suggestion: Some(s),
                    ..
                }) => Some(match key.rsplit_once('.') {
                    Some((table, _)) => format!("{table}.{s}"),
                    None => s.clone(),
                }),
                _ => None,
            })
            .collect();
        let mut list: Vec<StudyError> = self
            .list
            .into_iter()
            .filter(|e| {
                !matches!(e, StudyError::Doc(DocError::MissingKey { key, .. }) if misspelt.contains(key))
            })
            .collect();
        list.sort_by_key(StudyError::line);
        let total = list.len();
        if total == 1
            && let Some(e) = list.pop()
        {
            return e;
        }
        list.truncate(MAX_ERRORS);
        StudyError::Several {
            path: path.to_string(),
            errors: list,
            total,
        }
    }
}

/// The first of `errors` in file order, for the readers that report one error ([`super::Outline`],
/// [`super::plot::parse_plots`]); `None` when there is none.
pub(super) fn first(mut errors: Vec<DocError>) -> Option<DocError> {
    errors.sort_by_key(|e| e.location().line.unwrap_or(0));
    errors.into_iter().next()
}
