//! The C ABI of FMI 2.0, from `fmi2TypesPlatform.h` and `fmi2FunctionTypes.h`: the one
//! declaration in [`fmi2::abi`], re-exported here for the export macro (`$crate::abi::…`) and
//! for code that links this crate.

pub use fmi2::abi::*;
