//! The null-checked, panic-contained entry points: one generic `unsafe fn` per FMI 2.0 function.
//!
//! [`export_fmi2!`](crate::export_fmi2) expands into `extern "C"` functions that call these. Each
//! one:
//! 1. marks the thread as inside an FMI call (for the panic hook) and, for instance functions,
//!    checks the component pointer: NULL, misaligned, or without this layer's magic tag and this
//!    model's type tag → `fmi2Error` without touching anything (nothing to log to);
//! 2. takes the instance's busy flag: a call that overlaps another call on the same instance
//!    (another thread, or a logger callback calling back into the FMU) gets `fmi2Error`;
//! 3. inside `catch_unwind`: checks the call against the state table (illegal → `fmi2Error`,
//!    message names function and state), checks every pointer argument (NULL with a count > 0,
//!    misaligned, input and output arrays overlapping → `fmi2Error`), then runs the operation;
//! 4. escalates: `fmi2Error` → state *error*, `fmi2Fatal` or a caught panic → state *fatal*.
//!
//! The functions are `unsafe` because the importer must pass what FMI 2.0 says: valid arrays of
//! the given lengths, NUL-terminated strings, and component/state pointers this FMU returned and
//! did not free. What can be checked without dereferencing garbage is checked.
//!
//! The entry points are grouped by what they do: `lifecycle` (creation, destruction, logging
//! settings, initialisation, reset), `values` (get/set), `fmu_state` (FMU states and their
//! serialisation), `stepping` (derivatives, stepping, status inquiries); `slot` holds the heap
//! blocks behind the C pointers and `args` the pointer-argument checks. This module holds the
//! common wrapper every instance function goes through.

use std::panic::{self as std_panic, AssertUnwindSafe};

use crate::abi::*;
use crate::instance::Instance;
use crate::logger::{Logger, LOG_STATUS_ERROR, LOG_STATUS_FATAL};
use crate::model::{Fmi2Model, Status};
use crate::panic::{contain, describe_and_drop};
use crate::state::{Call, Kind, State, FAST_READY_GATE};

mod args;
pub mod fmi3;
mod fmu_state;
mod lifecycle;
mod me;
mod slot;
mod stepping;
mod values;

pub use fmu_state::*;
pub use lifecycle::*;
pub use me::*;
pub use stepping::*;
pub use values::*;

pub(crate) use args::PlainSeen;
use args::*;
use slot::*;

// ----- the common wrapper ------------------------------------------------------------------------

#[inline]
fn escalate(state: &mut State, status: Status) {
    if status != Status::Ok {
        *state = state.escalate(status);
    }
}

/// A call [`Call::admits`] refused: through the other interface (logged, the instance left as
/// it is, like a foreign pointer), or not allowed for the instance's kind or state (logged, the
/// instance goes to Error).
#[cold]
#[inline(never)]
fn refuse<M: Fmi2Model>(func: impl Call, inst: &mut Instance<M>) -> fmi2Status {
    // Inside `contain`: the message is formatted here, outside the call's catch_unwind; and
    // before the escalation, so that it names the state the call was made in.
    let message = contain(|| refusal_message(func, inst));
    if inst.api() == func.api() {
        escalate(&mut inst.layer.state, Status::Error);
    }
    if let Ok(message) = message {
        log_error(&inst.logger, func, &message);
    }
    fmi2Error
}

/// Why [`Call::admits`] refused `func` on `inst` (see [`refuse`]).
fn refusal_message<M: Fmi2Model>(func: impl Call, inst: &Instance<M>) -> String {
    match other_interface(func, inst) {
        Some(m) => format!("{m}; the instance is unchanged"),
        None => illegal_call_message(func, inst.state(), inst.kind()),
    }
}

/// Logs `"<function>: <message>"` with status Error through the instance's logger; a panic in
/// the formatting or the callback is contained.
fn log_error(logger: &Logger, func: impl Call, message: &str) {
    let _ = contain(|| {
        logger.emit(
            Status::Error,
            LOG_STATUS_ERROR,
            &format!("{func}: {message}"),
        )
    });
}

/// Why `func` refuses `inst` whatever its state: it was made through the other interface. Both
/// interfaces' instances pass the same pointer check (one binary, one slot type), so the
/// interface is compared once for every function, not in each.
#[inline]
fn other_interface<M: Fmi2Model>(func: impl Call, inst: &Instance<M>) -> Option<String> {
    let (made, called) = (inst.api(), func.api());
    (made != called).then(|| {
        format!(
            "this instance was made by {}: an {} function takes only an {} instance",
            made.instantiate_function(inst.kind()),
            called.name(),
            called.name()
        )
    })
}

fn illegal_call_message<C: Call>(func: C, state: State, kind: Kind) -> String {
    if let Some(k) = func.only().filter(|k| *k != kind) {
        if let Some(why) = func.wrong_kind_because(kind) {
            return format!("not supported: {why}");
        }
        return format!(
            "a {} function; this is a {} instance",
            k.name(),
            kind.name()
        );
    }
    let allowed: Vec<&str> = func
        .states()
        .into_iter()
        .filter(|s| kind.reaches(*s))
        .map(C::state_name)
        .collect();
    if allowed.is_empty() {
        if let Some(why) = func.never_because() {
            return format!("not supported: {why}");
        }
    }
    let state = C::state_name(state);
    format!(
        "not allowed in state {state} (allowed in: {})",
        if allowed.is_empty() {
            "no state".to_string()
        } else {
            allowed.join(", ")
        }
    )
}

/// Runs `body` on the instance behind `c` with every check of the module docs.
///
/// # Safety
/// `c` as for [`Slot::from_component`].
#[inline(always)]
unsafe fn with_instance<M, C, F>(c: fmi2Component, func: C, body: F) -> fmi2Status
where
    M: Fmi2Model,
    C: Call,
    F: FnOnce(&mut Instance<M>) -> Result<Status, String>,
{
    // First, while `func` is a plain constant (before its address escapes into messages and
    // across the busy flag's atomic, after which the compiler reloads it): its gate.
    let gate = func.gate();
    // No CallGuard: the busy flag taken below holds this thread's token, which the panic hook
    // looks for (a thread-local's `__tls_get_addr` cost 25 instructions per call).
    // SAFETY: forwarded contract of this function.
    let Some(slot) = (unsafe { Slot::<M>::from_component(c) }) else {
        return fmi2Error;
    };
    let Some(mut busy) = slot.lock() else {
        return fmi2Error;
    };
    let inner = slot.inner.get();
    let status = 'call: {
        {
            // SAFETY: we hold the busy flag, so this is the only reference to the instance.
            let inst = unsafe { &*inner };
            // Interface, kind and state in one test; why not, in the cold path.
            if gate >> inst.gate_bit() & 1 == 0 {
                // SAFETY: still the only reference (the shared one above has ended).
                break 'call refuse(func, unsafe { &mut *inner });
            }
        }
        let result = std_panic::catch_unwind(AssertUnwindSafe(|| {
            // SAFETY: we hold the busy flag, so this is the only reference to the instance.
            let inst = unsafe { &mut *inner };
            inst.trace(func);
            body(inst)
        }));
        // SAFETY: still under the busy flag; the closure and its borrow have ended.
        let inst = unsafe { &mut *inner };
        match result {
            Ok(Ok(status)) => {
                escalate(&mut inst.layer.state, status);
                status.as_raw()
            }
            other => finish(func, inst, other),
        }
    };
    // The call may have changed the state or the trace: the idle word follows.
    // SAFETY: still under the busy flag; every borrow above has ended.
    busy.set_idle(idle_word(unsafe { &*inner }));
    status
}

/// The fast paths' entry: the instance behind `c` if it is a live instance of this model, its
/// busy flag could be taken, `func`'s gate admits it and calls are not traced (`logCalls`
/// sends every call down the checked path, which traces it). `None` otherwise, with nothing
/// touched (a busy flag taken is given back when the guard drops).
///
/// The common case is one compare-and-swap: an idle word of [`IDLE_READY`] says that the
/// state is one every fast path admits and that calls are not traced (the word is set again
/// by every call that may change either). An instance idle in another state takes the gate and
/// the trace test (`fmi2GetReal` in *initializationMode*, Model Exchange); `fmi2DoStep`, whose
/// gate is the ready state's, does not.
///
/// # Safety
/// `c` as for [`Slot::from_component`].
#[inline(always)]
unsafe fn enter_fast<'a, M: Fmi2Model>(
    c: fmi2Component,
    func: impl Call,
) -> Option<(BusyGuard<'a>, &'a mut Instance<M>)> {
    let gate = func.gate();
    // SAFETY: forwarded contract.
    let slot = unsafe { Slot::<M>::from_component(c) }?;
    let inner = slot.inner.get();
    // Only for calls that admit the ready state (compile-time constants).
    let ready = if gate & FAST_READY_GATE == FAST_READY_GATE {
        slot.take(IDLE_READY)
    } else {
        Err(IDLE)
    };
    let busy = match ready {
        Ok(busy) => busy,
        Err(found) if found == IDLE && gate != FAST_READY_GATE => {
            let busy = slot.take(IDLE).ok()?;
            // SAFETY: we hold the busy flag, so this is the only reference to the instance.
            let inst = unsafe { &*inner };
            if gate >> inst.gate_bit() & 1 == 0 || inst.logger.calls_enabled() {
                return None;
            }
            busy
        }
        Err(_) => return None,
    };
    // SAFETY: we hold the busy flag, so this is the only reference to the instance (it lives
    // as long as the slot, which outlives the call).
    Some((busy, unsafe { &mut *inner }))
}

/// Runs `body` on `inst` with a panic contained, for the fast paths: a plain `Ok(Status::Ok)`
/// is `fmi2OK` at once, the instance's state and so its idle word unchanged; anything else
/// goes to [`finish`], and the idle word follows the state it leaves. (The closure reports
/// only whether the call was plain, which compiles to less than matching the nested result.)
#[inline(always)]
fn run_contained<M: Fmi2Model>(
    func: impl Call,
    busy: BusyGuard<'_>,
    inst: &mut Instance<M>,
    body: impl FnOnce(&mut Instance<M>) -> Result<Status, String>,
) -> fmi2Status {
    let mut other = None;
    let plain = std_panic::catch_unwind(AssertUnwindSafe(|| match body(inst) {
        Ok(Status::Ok) => true,
        r => {
            other = Some(r);
            false
        }
    }));
    let result = match plain {
        Ok(true) => {
            drop(busy);
            return fmi2OK;
        }
        Ok(false) => Ok(other.unwrap_or(Ok(Status::Ok))),
        Err(payload) => Err(payload),
    };
    finish_fast(func, busy, inst, result)
}

/// [`run_contained`] for a fast path whose body reports only whether the model did all of
/// it: `Some(fmi2OK)` if it did; `None` if the model refused, the flag given back with the
/// idle word it had (the body leaves the layer's state as it was), so that the caller starts
/// the call over on the checked path; a panic as in [`run_contained`].
#[inline(always)]
fn try_contained<M: Fmi2Model>(
    func: impl Call,
    busy: BusyGuard<'_>,
    inst: &mut Instance<M>,
    body: impl FnOnce(&mut Instance<M>) -> bool,
) -> Option<fmi2Status> {
    match std_panic::catch_unwind(AssertUnwindSafe(|| body(inst))) {
        Ok(true) => {
            drop(busy);
            Some(fmi2OK)
        }
        Ok(false) => {
            drop(busy);
            None
        }
        Err(payload) => Some(finish_fast(func, busy, inst, Err(payload))),
    }
}

/// [`finish`] for a fast path, which then sets the idle word for the state the call left.
#[cold]
#[inline(never)]
fn finish_fast<M: Fmi2Model>(
    func: impl Call,
    mut busy: BusyGuard<'_>,
    inst: &mut Instance<M>,
    result: std::thread::Result<Result<Status, String>>,
) -> fmi2Status {
    let status = finish(func, inst, result);
    busy.set_idle(idle_word(inst));
    status
}

/// What the body of a call produced, other than a plain status: an error (the instance goes to
/// Error, the message is logged) or a panic (Fatal, logged). Out of line: the fast paths
/// (`stepping`, `values`) and [`with_instance`] share it.
#[cold]
#[inline(never)]
fn finish<M: Fmi2Model>(
    func: impl Call,
    inst: &mut Instance<M>,
    result: std::thread::Result<Result<Status, String>>,
) -> fmi2Status {
    match result {
        Ok(Ok(status)) => {
            escalate(&mut inst.layer.state, status);
            status.as_raw()
        }
        Ok(Err(message)) => {
            escalate(&mut inst.layer.state, Status::Error);
            log_error(&inst.logger, func, &message);
            fmi2Error
        }
        Err(payload) => {
            inst.layer.state = State::Fatal;
            let text = describe_and_drop(payload);
            let logger = &inst.logger;
            let _ = contain(|| {
                logger.emit(
                    Status::Fatal,
                    LOG_STATUS_FATAL,
                    &format!(
                        "{func}: panic in the FMU: {text}; the instance is now unusable (fatal)"
                    ),
                )
            });
            fmi2Fatal
        }
    }
}

// ----- for tests ---------------------------------------------------------------------------------

/// The FMI state of an instance (`None` for a NULL, foreign or busy pointer). Not an FMI function:
/// for tests and debugging of code that links this crate directly.
///
/// # Safety
/// `c` as for the FMI functions.
pub unsafe fn debug_state<M: Fmi2Model>(c: fmi2Component) -> Option<State> {
    // SAFETY: forwarded contract.
    let slot = unsafe { Slot::<M>::from_component(c) }?;
    let _busy = slot.lock()?;
    // SAFETY: we hold the busy flag.
    Some(unsafe { &*slot.inner.get() }.state())
}

/// Whether the instance's busy word says the fast paths may take it without the gate
/// (`IDLE_READY`), and whether its state and call trace say so ([`Instance::fast_ready`]);
/// `None` for a NULL, foreign or busy pointer. For the tests that the word follows the state
/// and the trace (the two must agree after every call). Not an FMI function.
///
/// # Safety
/// `c` as for the FMI functions.
pub unsafe fn debug_fast_ready<M: Fmi2Model>(c: fmi2Component) -> Option<(bool, bool)> {
    // SAFETY: forwarded contract.
    let slot = unsafe { Slot::<M>::from_component(c) }?;
    let word = slot.busy.load(std::sync::atomic::Ordering::Acquire);
    let _busy = slot.lock()?;
    // SAFETY: we hold the busy flag.
    let inst = unsafe { &*slot.inner.get() };
    Some((word == IDLE_READY, inst.fast_ready()))
}
