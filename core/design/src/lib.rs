//! Offline design of the cascaded-inverter economic sharing scheme (std):
//! convex cost functions ([`cost`]), economic dispatch with box limits ([`dispatch`]), the
//! dispatch tables the controller core evaluates ([`table`]) and the microgrid configuration
//! file ([`config`]).

#![forbid(unsafe_code)]

pub mod config;
pub mod cost;
pub mod dispatch;
pub mod table;

pub use config::{Config, ConfigError, DgModel};
pub use cost::Cost;
pub use dispatch::{Dispatch, DispatchError, Problem, Unit};
pub use table::DispatchTable;
