//! The crate's error type: one enum, every variant with a message a user can act on.

use std::fmt;

/// Why an analysis could not be done.
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// The configuration (or a derived one) is invalid: the key and what is wrong.
    Config(String),
    /// The network could not be solved (bad load, zero impedance, …).
    Network(String),
    /// No synchronous equilibrium at this load: why.
    NoEquilibrium(String),
    /// A numerical step failed (eigenvalues did not converge, singular system, …).
    Numerical(String),
    /// A request is malformed (sweep range, step count, …).
    Request(String),
    /// Writing an output file failed.
    Io(String),
    /// The native simulation failed.
    Simulation(String),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Config(s) => write!(f, "configuration: {s}"),
            Error::Network(s) => write!(f, "network: {s}"),
            Error::NoEquilibrium(s) => write!(f, "no synchronous equilibrium: {s}"),
            Error::Numerical(s) => write!(f, "numerics: {s}"),
            Error::Request(s) => write!(f, "request: {s}"),
            Error::Io(s) => write!(f, "i/o: {s}"),
            Error::Simulation(s) => write!(f, "simulation: {s}"),
        }
    }
}

impl std::error::Error for Error {}

impl From<design::ConfigError> for Error {
    fn from(e: design::ConfigError) -> Self {
        Error::Config(e.to_string())
    }
}

impl From<network::CircuitError> for Error {
    fn from(e: network::CircuitError) -> Self {
        Error::Network(e.to_string())
    }
}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Error::Io(e.to_string())
    }
}
