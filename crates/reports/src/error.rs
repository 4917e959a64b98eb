//! Typed errors of the reports: every message is one line naming the database, the option or the file.

use thiserror::Error;

/// What can keep a report, a table or a figure from being made.
#[derive(Debug, Error)]
pub enum ReportError {
    /// A file or figure could not be written.
    #[error(transparent)]
    Render(#[from] render::RenderError),
    /// A database folder could not be read as a build folder.
    #[error(transparent)]
    Database(#[from] database::DatabaseError),
    /// A file could not be read or written; `context` names it.
    #[error("{context}: {error}")]
    Io {
        /// What was being done to which path.
        context: String,
        /// The operating system's error.
        error: std::io::Error,
    },
    /// An option or value outside what is allowed; the message names it.
    #[error("{0}")]
    Refused(String),
    /// Something the report needs is missing or malformed; the message says what.
    #[error("{0}")]
    Data(String),
}

/// Results of the reports.
pub type Result<T, E = ReportError> = std::result::Result<T, E>;

/// Adds the path and the action to an I/O error, as [`ReportError::Io`].
pub(crate) trait IoContext<T> {
    /// The error of `self`, if any, with the context `what()`.
    fn context(self, what: impl FnOnce() -> String) -> Result<T>;
}

impl<T> IoContext<T> for std::io::Result<T> {
    fn context(self, what: impl FnOnce() -> String) -> Result<T> {
        self.map_err(|error| ReportError::Io {
            context: what(),
            error,
        })
    }
}

/// What a command says: its results for standard output and its notes for standard error, each in
/// order (the binary prints them; a library caller may show or drop them).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Said {
    /// Lines for standard output.
    pub stdout: String,
    /// Lines for standard error.
    pub stderr: String,
}

impl Said {
    /// Adds a line of results.
    pub fn out(&mut self, line: impl AsRef<str>) {
        self.stdout.push_str(line.as_ref());
        self.stdout.push('\n');
    }
    /// Adds a line of notes.
    pub fn note(&mut self, line: impl AsRef<str>) {
        self.stderr.push_str(line.as_ref());
        self.stderr.push('\n');
    }
}
