//! The error of writing or reading a table file: the path, and what went wrong as its source.

use std::path::PathBuf;

use arrow_schema::ArrowError;

/// Reading or writing a table file failed. Every message starts with the file's path.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// An I/O error.
    #[error("{}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        err: std::io::Error,
    },
    /// Arrow could not encode or decode a batch.
    #[error("{}", path.display())]
    Arrow {
        /// The file.
        path: PathBuf,
        /// Arrow's error.
        #[source]
        err: ArrowError,
    },
    /// The Parquet writer failed.
    #[error("{}", path.display())]
    Parquet {
        /// The file.
        path: PathBuf,
        /// The Parquet writer's error.
        #[source]
        err: ::parquet::errors::ParquetError,
    },
    /// The file is not what it should be (a table being resumed that does not match its schema).
    #[error("{}: {reason}", path.display())]
    Damaged {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
}

impl TableError {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, err: std::io::Error) -> TableError {
        TableError::Io {
            path: path.into(),
            err,
        }
    }

    /// An Arrow error on `path`.
    pub fn arrow(path: impl Into<PathBuf>, err: ArrowError) -> TableError {
        TableError::Arrow {
            path: path.into(),
            err,
        }
    }

    /// A damaged file at `path`.
    pub fn damaged(path: impl Into<PathBuf>, reason: impl Into<String>) -> TableError {
        TableError::Damaged {
            path: path.into(),
            reason: reason.into(),
        }
    }
}
