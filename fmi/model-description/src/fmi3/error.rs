//! The error type of the FMI 3.0 model description.

use std::fmt;

use super::validate::Problem;

/// Everything that can go wrong when reading, writing or building an FMI 3.0 description.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// The text is not well-formed XML (1-based line and column of the fault).
    Xml {
        line: usize,
        column: usize,
        message: String,
    },
    /// Well-formed XML that does not have the structure of an FMI 3.0 model description (or
    /// has an element this model does not read, such as `<Enumeration>`).
    Schema {
        line: Option<usize>,
        message: String,
    },
    /// The `fmiVersion` is not `3.0`.
    UnsupportedVersion(String),
    /// [`super::validate()`] found problems; the description was not written.
    Invalid(Vec<Problem>),
    /// Building the FMI 2.0 description of the table failed (the table is inconsistent, or
    /// breaks an FMI 2.0 rule).
    Fmi2(crate::Error),
    /// The FMI 2.0 description has a part with no FMI 3.0 form here (a type definition, an
    /// enumeration, the reserved value reference or name of `time`).
    Convert(String),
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
                "not a valid FMI 3.0 model description (line {line}): {message}"
            ),
            Error::Schema {
                line: None,
                message,
            } => write!(f, "not a valid FMI 3.0 model description: {message}"),
            Error::UnsupportedVersion(v) => write!(
                f,
                "fmiVersion=\"{v}\" is not supported: this reader reads FMI 3.0 only"
            ),
            Error::Invalid(problems) => {
                write!(
                    f,
                    "the model description violates FMI 3.0 ({} problem{}):",
                    problems.len(),
                    if problems.len() == 1 { "" } else { "s" }
                )?;
                for p in problems {
                    write!(f, "\n  - {p}")?;
                }
                Ok(())
            }
            Error::Fmi2(e) => write!(f, "the FMI 2.0 description: {e}"),
            Error::Convert(m) => write!(f, "no FMI 3.0 form: {m}"),
            Error::Write(m) => write!(f, "cannot write the model description: {m}"),
        }
    }
}

impl std::error::Error for Error {}

/// `Result` with [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
