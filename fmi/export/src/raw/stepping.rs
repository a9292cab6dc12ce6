//! Derivatives, `fmi2DoStep`, `fmi2CancelStep` and the `fmi2Get*Status` inquiries.

use crate::abi::*;
use crate::instance::Instance;
use crate::logger::LOG_STATUS_DISCARD;
use crate::model::{Fmi2Model, Status};
use crate::state::Func;
use fmi2::StatusKind;

use super::*;

/// `fmi2GetDirectionalDerivative`: `fmi2Error` unless the model provides directional derivatives.
///
/// # Safety
/// `c` a component of this FMU; arrays of the given lengths (or NULL when the length is 0).
pub unsafe fn get_directional_derivative<M: Fmi2Model>(
    c: fmi2Component,
    v_unknown_ref: *const fmi2ValueReference,
    n_unknown: usize,
    v_known_ref: *const fmi2ValueReference,
    n_known: usize,
    dv_known: *const fmi2Real,
    dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        if !inst.provides_directional_derivative() {
            return inst.directional_derivative(&[], &[], &[], &mut []);
        }
        // SAFETY: forwarded contract (all four arrays).
        let unknowns = unsafe { input(v_unknown_ref, n_unknown, "vUnknown_ref[]") }?;
        // SAFETY: as above.
        let knowns = unsafe { input(v_known_ref, n_known, "vKnown_ref[]") }?;
        // SAFETY: as above.
        let seed = unsafe { input(dv_known, n_known, "dvKnown[]") }?;
        disjoint(
            span(dv_unknown, n_unknown),
            "dvUnknown[]",
            &[
                (span(v_unknown_ref, n_unknown), "vUnknown_ref[]"),
                (span(v_known_ref, n_known), "vKnown_ref[]"),
                (span(dv_known, n_known), "dvKnown[]"),
            ],
        )?;
        // SAFETY: as above; disjoint from every input (checked).
        let out = unsafe { output(dv_unknown, n_unknown, "dvUnknown[]") }?;
        inst.directional_derivative(unknowns, knowns, seed, out)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func::GetDirectionalDerivative, body) }
}

/// `fmi2SetRealInputDerivatives`: `fmi2Error` unless the model can interpolate inputs.
///
/// # Safety
/// `c` a component of this FMU; arrays of `nvr` elements (or NULL when `nvr == 0`).
pub unsafe fn set_real_input_derivatives<M: Fmi2Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        if !M::CAN_INTERPOLATE_INPUTS {
            return inst.set_real_input_derivatives(&[], &[], &[]);
        }
        // SAFETY: forwarded contract (all three arrays).
        let vrs = unsafe { input(vr, nvr, "vr[]") }?;
        // SAFETY: as above.
        let orders = unsafe { input(order, nvr, "order[]") }?;
        // SAFETY: as above.
        let values = unsafe { input(value, nvr, "value[]") }?;
        inst.set_real_input_derivatives(vrs, orders, values)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func::SetRealInputDerivatives, body) }
}

/// `fmi2GetRealOutputDerivatives`: `fmi2Error` unless `maxOutputDerivativeOrder > 0`.
///
/// # Safety
/// `c` a component of this FMU; arrays of `nvr` elements (or NULL when `nvr == 0`).
pub unsafe fn get_real_output_derivatives<M: Fmi2Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        if M::MAX_OUTPUT_DERIVATIVE_ORDER == 0 {
            return inst.get_real_output_derivatives(&[], &[], &mut []);
        }
        // SAFETY: forwarded contract (all three arrays).
        let vrs = unsafe { input(vr, nvr, "vr[]") }?;
        // SAFETY: as above.
        let orders = unsafe { input(order, nvr, "order[]") }?;
        disjoint(
            span(value, nvr),
            "value[]",
            &[(span(vr, nvr), "vr[]"), (span(order, nvr), "order[]")],
        )?;
        // SAFETY: as above; disjoint from the inputs (checked).
        let out = unsafe { output(value, nvr, "value[]") }?;
        inst.get_real_output_derivatives(vrs, orders, out)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func::GetRealOutputDerivatives, body) }
}

// ----- stepping ----------------------------------------------------------------------------------

/// `fmi2DoStep` (see [`crate::instance::time_tolerance`] for the communication-point check).
///
/// # Safety
/// `c` a component of this FMU.
pub unsafe fn do_step<M: Fmi2Model>(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    no_set_fmu_state_prior_to_current_point: fmi2Boolean,
) -> fmi2Status {
    let (t, h) = (current_communication_point, communication_step_size);
    // SAFETY: forwarded contract.
    match unsafe { do_step_fast::<M>(c, t, h) } {
        Some(status) => status,
        // SAFETY: forwarded contract.
        None => unsafe { do_step_checked::<M>(c, t, h, no_set_fmu_state_prior_to_current_point) },
    }
}

/// `fmi2DoStep` with every check and its message ([`with_instance`]); `extern "C"` as
/// `values::get_real_checked`, for the fast path's jump to it.
///
/// # Safety
/// `c` a component of this FMU.
#[cold]
#[inline(never)]
unsafe extern "C" fn do_step_checked<M: Fmi2Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    no_set_fmu_state_prior_to_current_point: fmi2Boolean,
) -> fmi2Status {
    let _ = no_set_fmu_state_prior_to_current_point;
    let body = |inst: &mut Instance<M>| -> Result<Status, String> { inst.do_step(t, h) };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func::DoStep, body) }
}

/// The common `fmi2DoStep`: a live instance of this model, not busy, in a state that admits
/// the call, not tracing calls, and a step [`Instance::step_end`] admits. Anything else is
/// `None` before anything was touched (the busy flag taken and given back), and
/// [`do_step_checked`] repeats the checks and says what failed.
///
/// # Safety
/// `c` a component of this FMU.
#[inline(always)]
unsafe fn do_step_fast<M: Fmi2Model>(c: fmi2Component, t: f64, h: f64) -> Option<fmi2Status> {
    // SAFETY: forwarded contract.
    let (busy, inst) = unsafe { enter_fast::<M>(c, Func::DoStep) }?;
    let end = inst.step_end(t, h)?;
    Some(run_contained(Func::DoStep, busy, inst, |inst| {
        let outcome = inst.model.do_step(t, h, &inst.logger);
        inst.step_taken(t, end, outcome)
    }))
}

/// `fmi2CancelStep`: only allowed in *stepInProgress*, which this FMU never enters.
///
/// # Safety
/// `c` a component of this FMU.
pub unsafe fn cancel_step<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    let body = |_inst: &mut Instance<M>| -> Result<Status, String> {
        Err("no asynchronous step is running (canRunAsynchronuously=\"false\")".into())
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func::CancelStep, body) }
}

// ----- status ------------------------------------------------------------------------------------

fn kind_name(kind: fmi2StatusKind) -> Result<&'static str, String> {
    StatusKind::from_raw(kind)
        .map(StatusKind::name)
        .ok_or_else(|| format!("{kind} is not an fmi2StatusKind"))
}

/// The answer for a status kind this function cannot deliver: `fmi2Discard` (FMI 2.0: "If a
/// status is required which cannot be retrieved by the slave, it returns fmi2Discard").
fn unavailable<M: Fmi2Model>(
    inst: &Instance<M>,
    func: Func,
    kind: fmi2StatusKind,
    why: &str,
) -> Result<Status, String> {
    let name = kind_name(kind)?;
    inst.logger.log(
        Status::Discard,
        LOG_STATUS_DISCARD,
        format_args!("{func}({name}): {why}"),
    );
    Ok(Status::Discard)
}

const NOT_ASYNC: &str = "no asynchronous step is pending (canRunAsynchronuously=\"false\")";

/// `fmi2GetStatus`: `fmi2DoStepStatus` → `fmi2Discard` (no asynchronous step is ever pending);
/// other kinds → `fmi2Discard`; an invalid kind → `fmi2Error`.
///
/// # Safety
/// `c` a component of this FMU; `value` NULL or writable.
pub unsafe fn get_status<M: Fmi2Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `value` points to one fmi2Status.
        let _out = unsafe { output(value, 1, "value") }?;
        if kind == fmi2DoStepStatus {
            unavailable(inst, Func::GetStatus, kind, NOT_ASYNC)
        } else {
            unavailable(
                inst,
                Func::GetStatus,
                kind,
                "this status kind is not provided by fmi2GetStatus",
            )
        }
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func::GetStatus, body) }
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` → the end of the last completed (part of a)
/// step; other kinds → `fmi2Discard`.
///
/// # Safety
/// `c` a component of this FMU; `value` NULL or writable.
pub unsafe fn get_real_status<M: Fmi2Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `value` points to one fmi2Real.
        let out = unsafe { output(value, 1, "value") }?;
        if kind == fmi2LastSuccessfulTime {
            out[0] = inst.last_successful_time();
            Ok(Status::Ok)
        } else {
            unavailable(
                inst,
                Func::GetRealStatus,
                kind,
                "this status kind is not provided by fmi2GetRealStatus",
            )
        }
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func::GetRealStatus, body) }
}

/// `fmi2GetIntegerStatus`: no integer status exists in FMI 2.0 → `fmi2Discard`.
///
/// # Safety
/// `c` a component of this FMU; `value` NULL or writable.
pub unsafe fn get_integer_status<M: Fmi2Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `value` points to one fmi2Integer.
        let _out = unsafe { output(value, 1, "value") }?;
        unavailable(
            inst,
            Func::GetIntegerStatus,
            kind,
            "no status kind is provided by fmi2GetIntegerStatus",
        )
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func::GetIntegerStatus, body) }
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` → whether the model asked to end the simulation
/// (a `Terminate` step outcome); other kinds → `fmi2Discard`.
///
/// # Safety
/// `c` a component of this FMU; `value` NULL or writable.
pub unsafe fn get_boolean_status<M: Fmi2Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `value` points to one fmi2Boolean.
        let out = unsafe { output(value, 1, "value") }?;
        if kind == fmi2Terminated {
            out[0] = if inst.terminate_requested() {
                fmi2True
            } else {
                fmi2False
            };
            Ok(Status::Ok)
        } else {
            unavailable(
                inst,
                Func::GetBooleanStatus,
                kind,
                "this status kind is not provided by fmi2GetBooleanStatus",
            )
        }
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func::GetBooleanStatus, body) }
}

/// `fmi2GetStringStatus`: `fmi2PendingStatus` → `fmi2Discard` (nothing is pending).
///
/// # Safety
/// `c` a component of this FMU; `value` NULL or writable.
pub unsafe fn get_string_status<M: Fmi2Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `value` points to one fmi2String.
        let _out = unsafe { output(value, 1, "value") }?;
        if kind == fmi2PendingStatus {
            unavailable(inst, Func::GetStringStatus, kind, NOT_ASYNC)
        } else {
            unavailable(
                inst,
                Func::GetStringStatus,
                kind,
                "this status kind is not provided by fmi2GetStringStatus",
            )
        }
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func::GetStringStatus, body) }
}
