//! Why the master refused or failed.

use std::fmt;
use std::io;

use crate::error::{FmiError, ImportError};

/// Why the master refused or failed.
#[derive(Debug)]
#[non_exhaustive]
pub enum MasterError {
    /// Two instances with the same name.
    DuplicateInstance(String),
    /// An instance name that is empty or contains a `.`.
    InvalidInstanceName(String),
    /// A variable path without `.` or naming no added instance.
    UnknownInstance { path: String },
    /// The instance exists, its FMU has no such variable.
    UnknownVariable { path: String, source: ImportError },
    /// The variable cannot be used this way (wrong causality, type, variability).
    BadVariable { path: String, reason: String },
    /// The input is already fed by a connection or an input function.
    AlreadyDriven { input: String, by: String },
    /// The call is not allowed now (e.g. `connect` after `initialize`, `step` before it).
    Phase(String),
    /// An FMU call failed.
    Fmi {
        /// What the master was doing.
        during: String,
        error: FmiError,
    },
    /// Writing results failed.
    Io(io::Error),
}

impl fmt::Display for MasterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MasterError::DuplicateInstance(n) => write!(f, "an instance named \"{n}\" exists"),
            MasterError::InvalidInstanceName(n) => write!(
                f,
                "invalid instance name \"{n}\": must be non-empty and contain no '.'"
            ),
            MasterError::UnknownInstance { path } => write!(
                f,
                "\"{path}\" does not name a variable of an added instance (expected \
                 \"instance.variable\")"
            ),
            MasterError::UnknownVariable { path, source } => write!(f, "\"{path}\": {source}"),
            MasterError::BadVariable { path, reason } => write!(f, "\"{path}\": {reason}"),
            MasterError::AlreadyDriven { input, by } => {
                write!(f, "input \"{input}\" is already driven by {by}")
            }
            MasterError::Phase(m) => f.write_str(m),
            MasterError::Fmi { during, error } => write!(f, "{during}: {error}"),
            MasterError::Io(e) => write!(f, "writing results: {e}"),
        }
    }
}

impl std::error::Error for MasterError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            MasterError::UnknownVariable { source, .. } => Some(source),
            MasterError::Fmi { error, .. } => Some(error),
            MasterError::Io(e) => Some(e),
            _ => None,
        }
    }
}

impl From<io::Error> for MasterError {
    fn from(e: io::Error) -> Self {
        MasterError::Io(e)
    }
}

pub(super) type Result<T> = std::result::Result<T, MasterError>;
