//! # fmi3: the C ABI of FMI 3.0, declared once
//!
//! The export layer (`fmi-export`, whose `export_fmi3!` writes every `fmi3*` function) and the
//! importer (`importer`, which calls them) must agree on the types of `fmi3PlatformTypes.h` and
//! `fmi3FunctionTypes.h`; they are written down here, with the header's names so that a reader
//! can compare them line by line. The variable attributes and the instance states are shared
//! with FMI 2.0 and live in the `fmi2` crate; what differs in FMI 3.0 is the ABI.
//!
//! The crate has no unsafe code: the types are declarations only.

#![forbid(unsafe_code)]

pub mod abi;

/// The value reference of the independent variable `time` in this project's FMI 3.0
/// descriptions: 2³¹ − 1 = 2147483647, reserved. (FMI 3.0 requires an independent variable;
/// FMI 2.0 descriptions need none, so the variable tables have no row for it.) A table's value
/// references are small numbers from 0 (both FMUs' are below 100·(n + 1)), so this one cannot be
/// one of them without being written on purpose, and the description builder refuses a table
/// that uses it. It is the largest value a signed 32-bit integer holds, so importers that keep
/// value references in an `int` see it unchanged, and it is not `0xFFFFFFFF`, which some
/// importers use as "no value reference".
pub const TIME_VALUE_REFERENCE: u32 = 0x7FFF_FFFF;

/// The value reference of the `UInt64` constant `n` that sizes this project's FMI 3.0 arrays
/// (the copies of a variable table's row template): 2³¹ − 2, next to `time`'s and reserved as
/// it is.
pub const SIZE_VALUE_REFERENCE: u32 = TIME_VALUE_REFERENCE - 1;
