//! Loading an FMU the way an importer does, and one instance's raw FMI 2.0 calls with a logger
//! that records every message.
//!
//! [`Target`] opens an FMU with the `importer` crate (safe unzip, `modelDescription.xml`,
//! `dlopen` of `binaries/linux64/<modelIdentifier>.so`, the 34 functions resolved by name) and
//! keeps the raw function table ([`importer::ffi::RawApi`]) and the variables of the model
//! description. [`Inst`] owns one `fmi2Component` with its own callbacks: the logger is the C
//! shim of `fmu-test-support` (it formats with `vsnprintf` as a C importer does and hands the
//! text *and* the raw format string to a per-instance capture).
//!
//! Every call method returns the raw `fmi2Status` (a C `int`, so an out-of-range value from a
//! faulty FMU is seen as it is). [`Inst::expect`] checks a status against what the standard
//! allows and that a non-OK status was explained through the logger.
//!
//! The only pointers handed to the FMU are NULL, pointers to live memory of at least the length
//! passed, and — for the component and FMU-state arguments of the misuse cases — pointers to
//! readable memory that is not what the FMU returned. Whether the FMU survives those is what the
//! suite tests, in a child process.
//!
//! | module | what |
//! |---|---|
//! | `target` | [`Target`]: the FMU opened as an importer opens it, its variables ([`Var`]) |
//! | `instance` | [`Inst`]: one instance, its callbacks and logger capture, [`Inst::expect`] |
//! | `functions` | the lifecycle, debug-logging, FMU-state, status and derivative calls |
//! | `values` | `fmi2Get/Set*` with given or NULL arrays |
//! | `logger` | the rules for the logger's records ([`logger::check_records`], [`explained`]) |
//! | `status` | the `fmi2Status` values, status kinds and their names |

mod functions;
mod instance;
pub mod logger;
mod status;
mod target;
mod values;

pub use instance::{Callbacks, Inst, InstantiateArgs, Instantiated};
pub use logger::explained;
pub use status::*;
pub use target::{Base, Start, State, Target, Var};
