//! The fast paths of `fmi2DoStep`, `fmi2GetReal` and `fmi2SetReal` against the checked path:
//! the same random call sequence on two instances, one as usual and one with `logCalls` on
//! (which sends every call down the checked path, `raw::with_instance`), must give the same
//! statuses, the same values, the same times and messages (the per-call trace aside), and
//! end in the same state. The sequences mix ordinary calls with bad ones: communication points off the
//! FMU's time, NaN and infinite times and steps, unknown and unsettable value references,
//! non-finite values, NULL, misaligned and overlapping arrays, injected faults (errors,
//! panics, discards), Terminate and Reset. After every call, the busy word's idle value must
//! agree with the state and the call trace (`raw::debug_fast_ready`).

#![warn(clippy::undocumented_unsafe_blocks)]

#[macro_use]
mod common;

use std::ptr;

use common::*;
use proptest::prelude::*;

/// The model, whose value references the layer checks before it sees them.
type Model = common::dahlquist::Dahlquist;
fmi_export::export_fmi2!(Model);

include!("common/fast_paths_body.rs");
