//! Offline design of the cascaded-inverter economic sharing scheme (std):
//! convex cost functions ([`cost`]), economic dispatch with box limits ([`dispatch`]), the
//! dispatch tables the controller core evaluates ([`table`]), the microgrid configuration
//! file ([`config`]) and the gains of each DG's inner loops ([`inner`]).

#![forbid(unsafe_code)]

pub mod config;
pub mod cost;
pub mod dispatch;
pub mod inner;
pub mod table;

pub use config::{Config, ConfigError, DgModel};
pub use cost::Cost;
pub use dispatch::{Dispatch, DispatchError, Problem, Unit};
pub use table::DispatchTable;
