//! `fmi2Get{Real,Integer,Boolean,String}` and `fmi2Set*`.

use std::ffi::{c_char, CStr};

use crate::abi::*;
use crate::instance::Instance;
use crate::model::{BaseType, Fmi2Model, Status};
use crate::state::Func;

use super::*;

macro_rules! getter {
    ($(#[$doc:meta])* $fn:ident, $func:ident, $ty:ty, $method:ident) => {
        getter!($(#[$doc])* $fn, $func, $ty, $method, "Rust");
    };
    ($(#[$doc:meta])* $fn:ident, $func:ident, $ty:ty, $method:ident, $abi:literal) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// `c` a component of this FMU; `vr` and `value` arrays of `nvr` elements (or NULL when
        /// `nvr == 0`).
        pub unsafe extern $abi fn $fn<M: Fmi2Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $ty,
        ) -> fmi2Status {
            let body = |inst: &mut Instance<M>| -> Result<Status, String> {
                // SAFETY: forwarded contract: `vr` has `nvr` elements.
                let vrs = unsafe { input(vr, nvr, "vr[]") }?;
                disjoint(span(value, nvr), "value[]", &[(span(vr, nvr), "vr[]")])?;
                // SAFETY: forwarded contract: `value` has room for `nvr` elements; it does not
                // overlap `vr` (checked above).
                let out = unsafe { output(value, nvr, "value[]") }?;
                inst.$method(vrs, out)
            };
            // SAFETY: forwarded contract.
            unsafe { with_instance::<M, _, _>(c, Func::$func, body) }
        }
    };
}

getter!(
    /// `fmi2GetReal` with every check and its message ([`get_real`] tries the common case
    /// first). `extern "C"`, so that it cannot unwind (its panics are contained inside): the
    /// fast path then calls it as its last act, by a jump, without a frame of its own.
    #[cold]
    #[inline(never)]
    get_real_checked, GetReal, fmi2Real, get_real, "C"
);
getter!(
    /// `fmi2GetInteger`.
    get_integer, GetInteger, fmi2Integer, get_integer
);
getter!(
    /// `fmi2GetBoolean` (writes `fmi2True`/`fmi2False`).
    get_boolean, GetBoolean, fmi2Boolean, get_boolean
);
getter!(
    /// `fmi2GetString`. The returned strings stay valid until the next `fmi2GetString` on this
    /// instance or `fmi2FreeInstance`.
    get_string, GetString, fmi2String, get_string
);

macro_rules! setter {
    ($(#[$doc:meta])* $fn:ident, $func:ident, $ty:ty, $method:ident) => {
        setter!($(#[$doc])* $fn, $func, $ty, $method, "Rust");
    };
    ($(#[$doc:meta])* $fn:ident, $func:ident, $ty:ty, $method:ident, $abi:literal) => {
        $(#[$doc])*
        ///
        /// All value references are checked (known, settable in the current state) before any
        /// value is passed to the model.
        ///
        /// # Safety
        /// `c` a component of this FMU; `vr` and `value` arrays of `nvr` elements (or NULL when
        /// `nvr == 0`).
        pub unsafe extern $abi fn $fn<M: Fmi2Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $ty,
        ) -> fmi2Status {
            let body = |inst: &mut Instance<M>| -> Result<Status, String> {
                // SAFETY: forwarded contract: `vr` has `nvr` elements.
                let vrs = unsafe { input(vr, nvr, "vr[]") }?;
                // SAFETY: forwarded contract: `value` has `nvr` elements.
                let values = unsafe { input(value, nvr, "value[]") }?;
                inst.$method(vrs, values)
            };
            // SAFETY: forwarded contract.
            unsafe { with_instance::<M, _, _>(c, Func::$func, body) }
        }
    };
}

setter!(
    /// `fmi2SetReal` with every check and its message ([`set_real`] tries the common case
    /// first; `extern "C"` as [`get_real_checked`]).
    #[cold]
    #[inline(never)]
    set_real_checked, SetReal, fmi2Real, set_real, "C"
);

/// `fmi2GetReal`: the common case (a live instance of this model, not busy, in a state that
/// admits the call, not tracing calls, plain arrays, every value reference known) inline;
/// anything else, before anything was touched, through [`get_real_checked`], which repeats
/// the checks and says what failed. The arrays are tested after the flag is taken, so that
/// the instance's memory of the last plain ones (`PlainSeen`) answers for the same buffers.
///
/// # Safety
/// `c` a component of this FMU; `vr` and `value` arrays of `nvr` elements (or NULL when
/// `nvr == 0`).
pub unsafe fn get_real<M: Fmi2Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    if let Some((busy, inst)) = unsafe { enter_fast::<M>(c, Func::GetReal) } {
        if inst.plain_get.admits(vr, value, nvr, true) {
            // SAFETY: non-NULL, aligned, of a possible length (`plain_arrays`) and, by the
            // caller's contract, `nvr` readable elements.
            let vrs = unsafe { std::slice::from_raw_parts(vr, nvr) };
            // SAFETY: as `vrs`, writable by the caller's contract, and disjoint from `vr`
            // (`plain_arrays`).
            let out = unsafe { std::slice::from_raw_parts_mut(value, nvr) };
            if M::REFUSES_UNKNOWN_REALS {
                // The model's dispatch is the check; a refusal starts over, checked.
                if let Some(status) = try_contained(Func::GetReal, busy, inst, |inst| {
                    inst.get_real_plain(vrs, out)
                }) {
                    return status;
                }
            } else if inst.all_known(BaseType::Real, vrs) {
                return run_contained(Func::GetReal, busy, inst, |inst| {
                    inst.get_real_known(vrs, out)
                });
            }
        }
    }
    // SAFETY: forwarded contract.
    unsafe { get_real_checked::<M>(c, vr, nvr, value) }
}

/// `fmi2SetReal`: the common case (as for [`get_real`], every value reference settable in
/// the present state) inline; anything else through [`set_real_checked`].
///
/// # Safety
/// `c` a component of this FMU; `vr` and `value` arrays of `nvr` elements (or NULL when
/// `nvr == 0`).
pub unsafe fn set_real<M: Fmi2Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    if let Some((busy, inst)) = unsafe { enter_fast::<M>(c, Func::SetReal) } {
        if inst.plain_set.admits(vr, value, nvr, false) {
            // SAFETY: non-NULL, aligned, of a possible length (`plain_arrays`) and, by the
            // caller's contract, `nvr` readable elements each.
            let (vrs, values) = unsafe {
                (
                    std::slice::from_raw_parts(vr, nvr),
                    std::slice::from_raw_parts(value, nvr),
                )
            };
            if inst.all_settable(BaseType::Real, vrs) {
                return run_contained(Func::SetReal, busy, inst, |inst| {
                    inst.set_real_settable(vrs, values)
                });
            }
        }
    }
    // SAFETY: forwarded contract.
    unsafe { set_real_checked::<M>(c, vr, nvr, value) }
}
setter!(
    /// `fmi2SetInteger`.
    set_integer, SetInteger, fmi2Integer, set_integer
);
setter!(
    /// `fmi2SetBoolean` (any non-zero value is true).
    set_boolean, SetBoolean, fmi2Boolean, set_boolean
);

/// `fmi2SetString`. Each string must be non-NULL and valid UTF-8; all are checked before any
/// value is passed to the model.
///
/// # Safety
/// `c` a component of this FMU; `vr` and `value` arrays of `nvr` elements (or NULL when
/// `nvr == 0`), each string NULL or NUL-terminated.
pub unsafe fn set_string<M: Fmi2Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `vr` has `nvr` elements.
        let vrs = unsafe { input(vr, nvr, "vr[]") }?;
        // SAFETY: forwarded contract: `value` has `nvr` elements.
        let ptrs = unsafe { input(value, nvr, "value[]") }?;
        // SAFETY: forwarded contract: each pointer is NULL or NUL-terminated.
        let values = unsafe { c_strings(vrs, ptrs) }?;
        inst.set_string(vrs, &values)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func::SetString, body) }
}

/// The strings of an `fmi2SetString` / `fmi3SetString` call: each must be non-NULL and valid
/// UTF-8.
///
/// # Safety
/// Each pointer in `ptrs` NULL or NUL-terminated, and not freed during the call.
pub(super) unsafe fn c_strings<'a>(
    vrs: &[u32],
    ptrs: &[*const c_char],
) -> Result<Vec<&'a str>, String> {
    let mut values: Vec<&str> = Vec::with_capacity(ptrs.len());
    for (i, p) in ptrs.iter().enumerate() {
        if p.is_null() {
            return Err(format!("value[{i}] (for vr {}) is NULL", vrs[i]));
        }
        // SAFETY: non-null and NUL-terminated by the caller's contract.
        let s = unsafe { CStr::from_ptr(*p) };
        values.push(
            s.to_str()
                .map_err(|_| format!("value[{i}] (for vr {}) is not valid UTF-8", vrs[i]))?,
        );
    }
    Ok(values)
}
