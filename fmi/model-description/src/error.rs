//! The crate's error type.

use std::fmt;

use crate::validate::Problem;

/// Everything that can go wrong when reading, writing or building a model description.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// The text is not well-formed XML (1-based line and column of the fault).
    Xml {
        line: usize,
        column: usize,
        message: String,
    },
    /// Well-formed XML that does not have the structure of an FMI 2.0 model description
    /// (wrong root element, missing required attribute, a number that does not parse, ...).
    Schema {
        line: Option<usize>,
        message: String,
    },
    /// The `fmiVersion` is not `2.0`.
    UnsupportedVersion(String),
    /// [`crate::validate()`] found problems; the description was not written.
    Invalid(Vec<Problem>),
    /// The variable table given to [`crate::build`] is inconsistent.
    Table(String),
    /// The XML writer failed.
    Write(String),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Xml {
                line,
                column,
                message,
            } => write!(
                f,
                "malformed XML at line {line}, column {column}: {message}"
            ),
            Error::Schema {
                line: Some(line),
                message,
            } => write!(
                f,
                "not a valid FMI 2.0 model description (line {line}): {message}"
            ),
            Error::Schema {
                line: None,
                message,
            } => write!(f, "not a valid FMI 2.0 model description: {message}"),
            Error::UnsupportedVersion(v) => write!(
                f,
                "fmiVersion=\"{v}\" is not supported: this crate reads FMI 2.0 only"
            ),
            Error::Invalid(problems) => {
                write!(
                    f,
                    "the model description violates FMI 2.0 ({} problem{}):",
                    problems.len(),
                    if problems.len() == 1 { "" } else { "s" }
                )?;
                for p in problems {
                    write!(f, "\n  - {p}")?;
                }
                Ok(())
            }
            Error::Table(m) => write!(f, "invalid variable table: {m}"),
            Error::Write(m) => write!(f, "cannot write the model description: {m}"),
        }
    }
}

impl std::error::Error for Error {}

/// `Result` with [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
