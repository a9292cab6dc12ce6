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

use std::cell::UnsafeCell;
use std::ffi::{c_char, CStr, CString};
use std::mem::size_of;
use std::panic::{self as std_panic, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use crate::abi::*;
use crate::instance::{CtorArgs, Instance, Snapshot};
use crate::logger::{Logger, LOG_STATUS_DISCARD, LOG_STATUS_ERROR, LOG_STATUS_FATAL};
use crate::model::{log_categories, Fmi2Model, Status};
use crate::panic::{contain, describe_and_drop, drop_quietly, install_hook, CallGuard};
use crate::state::{Func, State};
use fmi2::StatusKind;

const INSTANCE_MAGIC: u64 = u64::from_le_bytes(*b"CFMU2INS");
const SNAPSHOT_MAGIC: u64 = u64::from_le_bytes(*b"CFMU2SNP");

/// FNV-1a, 64 bit, over several parts (each followed by a separator byte).
pub(crate) const fn fnv1a64(parts: &[&[u8]]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut p = 0;
    while p < parts.len() {
        let part = parts[p];
        let mut i = 0;
        while i < part.len() {
            h ^= part[i] as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
            i += 1;
        }
        h ^= 0xff;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
        p += 1;
    }
    h
}

/// Identifies the memory layout `Slot<M>` / `SnapshotSlot<M>` (model identifier, GUID, size and
/// alignment of the model type), computed at compile time: a pointer of another model (another
/// FMU built with this crate, loaded in the same process) is refused.
struct TypeTag<M>(std::marker::PhantomData<M>);

impl<M: Fmi2Model> TypeTag<M> {
    const VALUE: u64 = fnv1a64(&[
        M::MODEL_IDENTIFIER.as_bytes(),
        M::GUID.as_bytes(),
        &(size_of::<M>() as u64).to_le_bytes(),
        &(std::mem::align_of::<M>() as u64).to_le_bytes(),
    ]);
}

fn type_tag<M: Fmi2Model>() -> u64 {
    TypeTag::<M>::VALUE
}

/// The heap block behind an `fmi2Component`.
#[repr(C)]
struct Slot<M: Fmi2Model> {
    magic: AtomicU64,
    tag: u64,
    busy: AtomicBool,
    inner: UnsafeCell<Instance<M>>,
}

struct BusyGuard<'a>(&'a AtomicBool);

impl Drop for BusyGuard<'_> {
    fn drop(&mut self) {
        self.0.store(false, Ordering::Release);
    }
}

impl<M: Fmi2Model> Slot<M> {
    /// The slot behind a component pointer, if it carries our magic and this model's tag.
    ///
    /// # Safety
    /// `c` must be NULL or point to at least 16 readable bytes (true for any pointer this FMU
    /// returned and has not freed; for other pointers this is the best that can be done).
    unsafe fn from_component<'a>(c: fmi2Component) -> Option<&'a Slot<M>> {
        if c.is_null() || !c.cast_const().cast::<Slot<M>>().is_aligned() {
            return None;
        }
        let p = c as *const Slot<M>;
        // SAFETY: `p` is non-null and aligned; by the caller's contract the two header words are
        // readable. `magic` is read through a raw pointer to an AtomicU64 (same layout as u64)
        // before any reference to the whole slot is formed.
        let magic = unsafe { (*std::ptr::addr_of!((*p).magic)).load(Ordering::Acquire) };
        if magic != INSTANCE_MAGIC {
            return None;
        }
        // SAFETY: as above; `tag` is immutable after construction.
        let tag = unsafe { std::ptr::addr_of!((*p).tag).read() };
        if tag != type_tag::<M>() {
            return None;
        }
        // SAFETY: magic and tag match: this is a live `Slot<M>` made by `instantiate` (the magic is
        // cleared before it is freed). Only shared access is created here; mutation goes through
        // the atomics and, under the busy flag, through the UnsafeCell.
        Some(unsafe { &*p })
    }

    fn lock(&self) -> Option<BusyGuard<'_>> {
        self.busy
            .compare_exchange(false, true, Ordering::Acquire, Ordering::Relaxed)
            .ok()
            .map(|_| BusyGuard(&self.busy))
    }
}

/// The heap block behind an `fmi2FMUstate`.
#[repr(C)]
struct SnapshotSlot<M: Fmi2Model> {
    magic: AtomicU64,
    tag: u64,
    snap: Snapshot<M>,
}

impl<M: Fmi2Model> SnapshotSlot<M> {
    fn boxed(snap: Snapshot<M>) -> *mut SnapshotSlot<M> {
        Box::into_raw(Box::new(SnapshotSlot {
            magic: AtomicU64::new(SNAPSHOT_MAGIC),
            tag: type_tag::<M>(),
            snap,
        }))
    }

    /// The snapshot behind a state pointer, if it carries our magic and this model's tag.
    ///
    /// # Safety
    /// `s` must be NULL or point to at least 16 readable bytes; if it is a live snapshot, the
    /// caller must not use it concurrently from another call (FMI 2.0 leaves FMU states to the
    /// importer, one user at a time).
    unsafe fn from_state(s: fmi2FMUstate) -> Option<*mut SnapshotSlot<M>> {
        if s.is_null() || !s.cast_const().cast::<SnapshotSlot<M>>().is_aligned() {
            return None;
        }
        let p = s as *mut SnapshotSlot<M>;
        // SAFETY: non-null, aligned, readable header by the caller's contract.
        let magic = unsafe { (*std::ptr::addr_of!((*p).magic)).load(Ordering::Acquire) };
        // SAFETY: as above.
        let tag = unsafe { std::ptr::addr_of!((*p).tag).read() };
        (magic == SNAPSHOT_MAGIC && tag == type_tag::<M>()).then_some(p)
    }
}

// ----- argument checks ---------------------------------------------------------------------------

fn fits<T>(n: usize) -> bool {
    n.checked_mul(size_of::<T>().max(1))
        .is_some_and(|bytes| bytes <= isize::MAX as usize)
}

/// A checked view of an input array of `n` elements.
///
/// # Safety
/// If `p` is non-null and `n > 0`, it must point to `n` readable, initialised `T`s that are not
/// written during the call.
unsafe fn input<'a, T>(p: *const T, n: usize, name: &str) -> Result<&'a [T], String> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(format!("{name} is NULL but its length is {n}"));
    }
    if !p.is_aligned() {
        return Err(format!("{name} is not aligned"));
    }
    if !fits::<T>(n) {
        return Err(format!("{name}: length {n} is impossibly large"));
    }
    // SAFETY: non-null, aligned, size within isize::MAX, and valid for `n` elements by the
    // caller's contract.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A checked view of an output array of `n` elements.
///
/// # Safety
/// If `p` is non-null and `n > 0`, it must point to `n` writable `T`s not otherwise accessed
/// during the call (overlap with the call's input arrays is checked by [`disjoint`]).
unsafe fn output<'a, T>(p: *mut T, n: usize, name: &str) -> Result<&'a mut [T], String> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(format!("{name} is NULL but its length is {n}"));
    }
    if !p.is_aligned() {
        return Err(format!("{name} is not aligned"));
    }
    if !fits::<T>(n) {
        return Err(format!("{name}: length {n} is impossibly large"));
    }
    // SAFETY: non-null, aligned, size within isize::MAX, and valid for writes of `n` elements by
    // the caller's contract. `T` is a plain C type for which any bit pattern the importer left in
    // the buffer is valid, so exposing it as `&mut [T]` is sound.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// Byte range of an array argument, for overlap checks.
fn span<T>(p: *const T, n: usize) -> (usize, usize) {
    let start = p as usize;
    (
        start,
        start.saturating_add(n.saturating_mul(size_of::<T>())),
    )
}

/// Refuses an output array that overlaps any input array (it would alias a `&[T]`).
fn disjoint(
    out: (usize, usize),
    out_name: &str,
    inputs: &[((usize, usize), &str)],
) -> Result<(), String> {
    for ((s, e), name) in inputs {
        if out.0 < *e && *s < out.1 {
            return Err(format!("{out_name} overlaps {name}"));
        }
    }
    Ok(())
}

// ----- the common wrapper ------------------------------------------------------------------------

fn escalate(state: &mut State, status: Status) {
    *state = state.escalate(status);
}

fn illegal_call_message(func: Func, state: State) -> String {
    let allowed: Vec<&str> = func.allowed_states().iter().map(|s| s.name()).collect();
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
unsafe fn with_instance<M, F>(c: fmi2Component, func: Func, body: F) -> fmi2Status
where
    M: Fmi2Model,
    F: FnOnce(&mut Instance<M>) -> Result<Status, String>,
{
    let _call = CallGuard::enter();
    // SAFETY: forwarded contract of this function.
    let Some(slot) = (unsafe { Slot::<M>::from_component(c) }) else {
        return fmi2Error;
    };
    let Some(_busy) = slot.lock() else {
        return fmi2Error;
    };
    let inner = slot.inner.get();
    let result = std_panic::catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: we hold the busy flag, so this is the only reference to the instance.
        let inst = unsafe { &mut *inner };
        if !func.allowed_in(inst.state()) {
            return Err(illegal_call_message(func, inst.state()));
        }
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
        Ok(Err(message)) => {
            escalate(&mut inst.layer.state, Status::Error);
            let logger = &inst.logger;
            let _ = contain(|| {
                logger.emit(
                    Status::Error,
                    LOG_STATUS_ERROR,
                    &format!("{func}: {message}"),
                )
            });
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

// ----- functions without an instance -------------------------------------------------------------

/// `fmi2GetTypesPlatform`: `"default"`.
pub fn get_types_platform() -> *const c_char {
    fmi2TypesPlatform.as_ptr()
}

/// `fmi2GetVersion`: `"2.0"`.
pub fn get_version() -> *const c_char {
    fmi2Version.as_ptr()
}

// ----- creation and destruction ------------------------------------------------------------------

/// `fmi2Instantiate`.
///
/// Returns NULL (with a logged reason where a logger is available) for: a NULL `functions`
/// pointer (nothing to log to), a NULL, empty or all-white-space `instanceName`, `fmuType` other
/// than `fmi2CoSimulation`, a NULL or wrong GUID, a model that rejects its arguments (e.g. the
/// resource directory) or has an invalid variable table, and a panic. A NULL `logger` inside `functions` is
/// accepted: that instance logs nothing.
///
/// # Safety
/// `functions` must be NULL or point to a readable `fmi2CallbackFunctions` whose `logger`, if
/// set, stays callable for the instance's life; the strings must be NULL or NUL-terminated.
pub unsafe fn instantiate<M: Fmi2Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    install_hook();
    let _call = CallGuard::enter();
    if functions.is_null() || !functions.is_aligned() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-null, aligned, readable by the caller's contract. Copying the struct is sound
    // for any bit pattern of the function-pointer fields other than an invalid non-null pointer,
    // which the contract excludes.
    let callbacks = unsafe { functions.read() };
    let name_c: Option<CString> = if instance_name.is_null() {
        None
    } else {
        // SAFETY: non-null and NUL-terminated by the caller's contract.
        Some(unsafe { CStr::from_ptr(instance_name) }.to_owned())
    };
    let categories = log_categories::<M>();
    let logger = Logger::new(
        callbacks.logger,
        callbacks.component_environment,
        name_c.clone().unwrap_or_else(|| c"?".to_owned()),
        &categories,
        logging_on != 0,
    );
    let guid_c: Option<&CStr> = if fmu_guid.is_null() {
        None
    } else {
        // SAFETY: non-null and NUL-terminated by the caller's contract.
        Some(unsafe { CStr::from_ptr(fmu_guid) })
    };
    let location_c: Option<&CStr> = if fmu_resource_location.is_null() {
        None
    } else {
        // SAFETY: non-null and NUL-terminated by the caller's contract.
        Some(unsafe { CStr::from_ptr(fmu_resource_location) })
    };

    let attempt = contain(|| -> Result<*mut Slot<M>, String> {
        let name_c = name_c.ok_or("instanceName is NULL")?;
        if name_c.as_bytes().is_empty() {
            return Err("instanceName is empty".into());
        }
        // FMI 2.0 §2.1.5: "must be non-empty (in other words must have at least one character
        // that is no white space)".
        if name_c.as_bytes().iter().all(u8::is_ascii_whitespace) {
            return Err("instanceName has no character other than white space".into());
        }
        if fmu_type != fmi2CoSimulation {
            return Err(format!(
                "fmuType = {fmu_type} ({}): this FMU implements only Co-Simulation (fmi2CoSimulation = 1)",
                if fmu_type == fmi2ModelExchange {
                    "fmi2ModelExchange"
                } else {
                    "not an fmi2Type"
                }
            ));
        }
        let guid = guid_c
            .ok_or("fmuGUID is NULL")?
            .to_str()
            .map_err(|_| "fmuGUID is not valid UTF-8".to_string())?
            .to_string();
        let resource_location = location_c.map(|c| c.to_string_lossy().into_owned());
        let resource_dir = match location_c {
            None => None,
            Some(c) => match crate::uri::resource_dir_from_uri(c.to_bytes()) {
                Ok(dir) => dir,
                Err(e) => {
                    logger.warning(format_args!(
                        "fmi2Instantiate: {e}; continuing without a resource directory"
                    ));
                    None
                }
            },
        };
        let expected = M::expected_guid(resource_dir.as_deref())
            .map_err(|e| format!("cannot determine this FMU's GUID: {e}"))?;
        if guid != expected {
            return Err(format!(
                "fmuGUID \"{guid}\" does not match this FMU's GUID \"{expected}\" (the binary and modelDescription.xml do not belong together)"
            ));
        }
        let ctor = CtorArgs {
            name: name_c.to_string_lossy().into_owned(),
            resource_location,
            resource_dir,
            guid,
            visible: visible != 0,
            logging_on: logging_on != 0,
        };
        let model = M::instantiate(&ctor.as_args(), &logger)
            .map_err(|e| format!("the model refused to instantiate: {e}"))?;
        let instance = Instance::new(ctor, model, logger.duplicate())?;
        instance.logger.event(format_args!(
            "instantiated {} (GUID {})",
            M::MODEL_IDENTIFIER,
            instance.guid()
        ));
        Ok(Box::into_raw(Box::new(Slot {
            magic: AtomicU64::new(INSTANCE_MAGIC),
            tag: type_tag::<M>(),
            busy: AtomicBool::new(false),
            inner: UnsafeCell::new(instance),
        })))
    });
    match attempt {
        Ok(Ok(slot)) => slot.cast(),
        Ok(Err(message)) => {
            let _ = contain(|| {
                logger.emit(
                    Status::Error,
                    LOG_STATUS_ERROR,
                    &format!("fmi2Instantiate: {message}"),
                )
            });
            std::ptr::null_mut()
        }
        Err(text) => {
            let _ = contain(|| {
                logger.emit(
                    Status::Fatal,
                    LOG_STATUS_FATAL,
                    &format!("fmi2Instantiate: panic in the FMU: {text}"),
                )
            });
            std::ptr::null_mut()
        }
    }
}

/// `fmi2FreeInstance`. Ignores NULL and foreign pointers and an instance that is inside another
/// call. Accepted in every state, *fatal* included. A panic in the model's destructor is
/// contained and logged.
///
/// # Safety
/// `c` must be NULL or a component of this FMU that is not used afterwards.
pub unsafe fn free_instance<M: Fmi2Model>(c: fmi2Component) {
    let _call = CallGuard::enter();
    // SAFETY: forwarded contract.
    let Some(slot) = (unsafe { Slot::<M>::from_component(c) }) else {
        return;
    };
    let Some(busy) = slot.lock() else {
        return;
    };
    let inner = slot.inner.get();
    let allowed = contain(|| {
        // SAFETY: we hold the busy flag.
        let inst = unsafe { &mut *inner };
        if Func::FreeInstance.allowed_in(inst.state()) {
            inst.trace(Func::FreeInstance);
            true
        } else {
            let message = illegal_call_message(Func::FreeInstance, inst.state());
            inst.logger.emit(
                Status::Error,
                LOG_STATUS_ERROR,
                &format!("fmi2FreeInstance: {message}"),
            );
            false
        }
    });
    if allowed != Ok(true) {
        return;
    }
    // Invalidate the tag first, so the pointer is recognised as dead from now on.
    slot.magic.store(0, Ordering::Release);
    std::mem::forget(busy);
    // SAFETY: `c` came from `Box::into_raw` in `instantiate` (magic and tag matched), nobody else
    // holds a reference (we held the busy flag and cleared the magic), and the importer does not
    // use `c` after fmi2FreeInstance.
    let boxed = unsafe { Box::from_raw(c.cast::<Slot<M>>()) };
    let Slot { inner, .. } = *boxed;
    let (model, logger) = inner.into_inner().into_parts();
    if let Err(text) = contain(move || drop(model)) {
        let _ = contain(|| {
            logger.emit(
                Status::Fatal,
                LOG_STATUS_FATAL,
                &format!("fmi2FreeInstance: panic while dropping the model: {text}"),
            )
        });
    }
    drop_quietly(logger);
}

// ----- logging and lifecycle ---------------------------------------------------------------------

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// `c` a component of this FMU; `categories` NULL or an array of `n_categories` NULL or
/// NUL-terminated strings.
pub unsafe fn set_debug_logging<M: Fmi2Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n_categories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `categories` holds `n_categories` pointers.
        let cats = unsafe { input(categories, n_categories, "categories") }?;
        let mut names: Vec<&[u8]> = Vec::with_capacity(cats.len());
        for (i, p) in cats.iter().enumerate() {
            if p.is_null() {
                return Err(format!("categories[{i}] is NULL"));
            }
            // SAFETY: non-null and NUL-terminated by the caller's contract.
            names.push(unsafe { CStr::from_ptr(*p) }.to_bytes());
        }
        inst.set_debug_logging(logging_on != 0, &names)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _>(c, Func::SetDebugLogging, body) }
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// `c` a component of this FMU.
pub unsafe fn setup_experiment<M: Fmi2Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        inst.setup_experiment(
            (tolerance_defined != 0).then_some(tolerance),
            start_time,
            (stop_time_defined != 0).then_some(stop_time),
        )
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _>(c, Func::SetupExperiment, body) }
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// `c` a component of this FMU.
pub unsafe fn enter_initialization_mode<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    let body =
        |inst: &mut Instance<M>| -> Result<Status, String> { inst.enter_initialization_mode() };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _>(c, Func::EnterInitializationMode, body) }
}

/// `fmi2ExitInitializationMode`.
///
/// # Safety
/// `c` a component of this FMU.
pub unsafe fn exit_initialization_mode<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    let body =
        |inst: &mut Instance<M>| -> Result<Status, String> { inst.exit_initialization_mode() };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _>(c, Func::ExitInitializationMode, body) }
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` a component of this FMU.
pub unsafe fn terminate<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _>(c, Func::Terminate, |inst| inst.terminate()) }
}

/// `fmi2Reset`.
///
/// # Safety
/// `c` a component of this FMU.
pub unsafe fn reset<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _>(c, Func::Reset, |inst| inst.reset()) }
}

// ----- values ------------------------------------------------------------------------------------

macro_rules! getter {
    ($(#[$doc:meta])* $fn:ident, $func:ident, $ty:ty, $method:ident) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// `c` a component of this FMU; `vr` and `value` arrays of `nvr` elements (or NULL when
        /// `nvr == 0`).
        pub unsafe fn $fn<M: Fmi2Model>(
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
            unsafe { with_instance::<M, _>(c, Func::$func, body) }
        }
    };
}

getter!(
    /// `fmi2GetReal`.
    get_real, GetReal, fmi2Real, get_real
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
        $(#[$doc])*
        ///
        /// All value references are checked (known, settable in the current state) before any
        /// value is passed to the model.
        ///
        /// # Safety
        /// `c` a component of this FMU; `vr` and `value` arrays of `nvr` elements (or NULL when
        /// `nvr == 0`).
        pub unsafe fn $fn<M: Fmi2Model>(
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
            unsafe { with_instance::<M, _>(c, Func::$func, body) }
        }
    };
}

setter!(
    /// `fmi2SetReal`.
    set_real, SetReal, fmi2Real, set_real
);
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
        let mut values: Vec<&str> = Vec::with_capacity(nvr);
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
        inst.set_string(vrs, &values)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _>(c, Func::SetString, body) }
}

// ----- FMU state ---------------------------------------------------------------------------------

fn foreign_state(name: &str) -> String {
    format!("{name} is not an FMU state of this FMU (wrong or freed pointer)")
}

/// `fmi2GetFMUstate`. `*FMUstate == NULL` allocates a new state; otherwise `*FMUstate` must be
/// a state of this FMU, which is overwritten in place.
///
/// # Safety
/// `c` a component of this FMU; `fmu_state` NULL or pointing to an `fmi2FMUstate` that is NULL or
/// a live state of this FMU.
pub unsafe fn get_fmu_state<M: Fmi2Model>(
    c: fmi2Component,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `fmu_state` points to one `fmi2FMUstate`.
        let target = unsafe { output(fmu_state, 1, "FMUstate") }?;
        let snap = inst.snapshot();
        if target[0].is_null() {
            target[0] = SnapshotSlot::boxed(snap).cast();
        } else {
            // SAFETY: forwarded contract: a non-null `*FMUstate` is a live state of this FMU.
            let slot = unsafe { SnapshotSlot::<M>::from_state(target[0]) }
                .ok_or_else(|| foreign_state("*FMUstate"))?;
            // SAFETY: magic and tag match; the importer does not use the state elsewhere
            // during this call.
            unsafe { (*slot).snap = snap };
        }
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _>(c, Func::GetFMUstate, body) }
}

/// `fmi2SetFMUstate`: restores the model and the layer's state (FMI state, time, experiment
/// settings). A state from another instance of this FMU with the same GUID is accepted.
///
/// # Safety
/// `c` a component of this FMU; `fmu_state` NULL or a live state of this FMU.
pub unsafe fn set_fmu_state<M: Fmi2Model>(c: fmi2Component, fmu_state: fmi2FMUstate) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        if fmu_state.is_null() {
            return Err("FMUstate is NULL".into());
        }
        // SAFETY: forwarded contract.
        let slot = unsafe { SnapshotSlot::<M>::from_state(fmu_state) }
            .ok_or_else(|| foreign_state("FMUstate"))?;
        // SAFETY: magic and tag match; only read here.
        let snap = unsafe { &(*slot).snap };
        inst.restore(snap)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _>(c, Func::SetFMUstate, body) }
}

/// `fmi2FreeFMUstate`: frees `*FMUstate` and sets it to NULL; `*FMUstate == NULL` is a no-op.
///
/// # Safety
/// `c` a component of this FMU; `fmu_state` NULL or pointing to an `fmi2FMUstate` that is NULL or
/// a live state of this FMU.
pub unsafe fn free_fmu_state<M: Fmi2Model>(
    c: fmi2Component,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    let body = |_inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `fmu_state` points to one `fmi2FMUstate`.
        let target = unsafe { output(fmu_state, 1, "FMUstate") }?;
        if target[0].is_null() {
            return Ok(Status::Ok);
        }
        // SAFETY: forwarded contract.
        let slot = unsafe { SnapshotSlot::<M>::from_state(target[0]) }
            .ok_or_else(|| foreign_state("*FMUstate"))?;
        // SAFETY: magic and tag match, so `slot` came from `SnapshotSlot::boxed`; clearing the
        // magic first makes a second free of the same pointer (while the memory is still
        // mapped) detectable; the importer does not use the state afterwards.
        let boxed = unsafe {
            (*std::ptr::addr_of!((*slot).magic)).store(0, Ordering::Release);
            Box::from_raw(slot)
        };
        target[0] = std::ptr::null_mut();
        drop(boxed);
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _>(c, Func::FreeFMUstate, body) }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `c` a component of this FMU; `fmu_state` NULL or a live state of this FMU; `size` NULL or
/// writable.
pub unsafe fn serialized_fmu_state_size<M: Fmi2Model>(
    c: fmi2Component,
    fmu_state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    let body = |_inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `size` points to one `size_t`.
        let size = unsafe { output(size, 1, "size") }?;
        if fmu_state.is_null() {
            return Err("FMUstate is NULL".into());
        }
        // SAFETY: forwarded contract.
        let slot = unsafe { SnapshotSlot::<M>::from_state(fmu_state) }
            .ok_or_else(|| foreign_state("FMUstate"))?;
        // SAFETY: magic and tag match; only read here.
        let bytes = Instance::serialize(unsafe { &(*slot).snap });
        size[0] = bytes.len();
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _>(c, Func::SerializedFMUstateSize, body) }
}

/// `fmi2SerializeFMUstate`: writes the record (see [`crate::snapshot`]) into the first bytes of
/// `serialized_state`; `size` must be at least `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `c` a component of this FMU; `fmu_state` NULL or a live state of this FMU;
/// `serialized_state` NULL or `size` writable bytes.
pub unsafe fn serialize_fmu_state<M: Fmi2Model>(
    c: fmi2Component,
    fmu_state: fmi2FMUstate,
    serialized_state: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    let body = |_inst: &mut Instance<M>| -> Result<Status, String> {
        if fmu_state.is_null() {
            return Err("FMUstate is NULL".into());
        }
        // SAFETY: forwarded contract.
        let slot = unsafe { SnapshotSlot::<M>::from_state(fmu_state) }
            .ok_or_else(|| foreign_state("FMUstate"))?;
        // SAFETY: magic and tag match; only read here.
        let bytes = Instance::serialize(unsafe { &(*slot).snap });
        if size < bytes.len() {
            return Err(format!(
                "the buffer has {size} bytes, the serialized state needs {} (see fmi2SerializedFMUstateSize)",
                bytes.len()
            ));
        }
        // SAFETY: forwarded contract: `serialized_state` has `size` writable bytes.
        let out = unsafe { output(serialized_state.cast::<u8>(), size, "serializedState") }?;
        out[..bytes.len()].copy_from_slice(&bytes);
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _>(c, Func::SerializeFMUstate, body) }
}

/// `fmi2DeSerializeFMUstate`: checks the record (magic, version, GUID, lengths, checksum, then the
/// model's own parse) and creates a state; `*FMUstate` as for [`get_fmu_state`].
///
/// # Safety
/// `c` a component of this FMU; `serialized_state` NULL or `size` readable bytes; `fmu_state` NULL
/// or pointing to an `fmi2FMUstate` that is NULL or a live state of this FMU.
pub unsafe fn deserialize_fmu_state<M: Fmi2Model>(
    c: fmi2Component,
    serialized_state: *const fmi2Byte,
    size: usize,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `fmu_state` points to one `fmi2FMUstate`.
        let target = unsafe { output(fmu_state, 1, "FMUstate") }?;
        // SAFETY: forwarded contract: `serialized_state` has `size` readable bytes.
        let bytes = unsafe { input(serialized_state.cast::<u8>(), size, "serializedState") }?;
        disjoint(
            span(target.as_ptr(), 1),
            "FMUstate",
            &[(span(bytes.as_ptr(), bytes.len()), "serializedState")],
        )?;
        let snap = inst.deserialize(bytes)?;
        if target[0].is_null() {
            target[0] = SnapshotSlot::boxed(snap).cast();
        } else {
            // SAFETY: forwarded contract: a non-null `*FMUstate` is a live state of this FMU.
            let slot = unsafe { SnapshotSlot::<M>::from_state(target[0]) }
                .ok_or_else(|| foreign_state("*FMUstate"))?;
            // SAFETY: magic and tag match; not used elsewhere during this call.
            unsafe { (*slot).snap = snap };
        }
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _>(c, Func::DeSerializeFMUstate, body) }
}

// ----- derivatives -------------------------------------------------------------------------------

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
        if !M::PROVIDES_DIRECTIONAL_DERIVATIVE {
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
    unsafe { with_instance::<M, _>(c, Func::GetDirectionalDerivative, body) }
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
    unsafe { with_instance::<M, _>(c, Func::SetRealInputDerivatives, body) }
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
    unsafe { with_instance::<M, _>(c, Func::GetRealOutputDerivatives, body) }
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
    let _ = no_set_fmu_state_prior_to_current_point;
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        inst.do_step(current_communication_point, communication_step_size)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _>(c, Func::DoStep, body) }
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
    unsafe { with_instance::<M, _>(c, Func::CancelStep, body) }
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
    unsafe { with_instance::<M, _>(c, Func::GetStatus, body) }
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
    unsafe { with_instance::<M, _>(c, Func::GetRealStatus, body) }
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
    unsafe { with_instance::<M, _>(c, Func::GetIntegerStatus, body) }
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
    unsafe { with_instance::<M, _>(c, Func::GetBooleanStatus, body) }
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
    unsafe { with_instance::<M, _>(c, Func::GetStringStatus, body) }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlap_detection() {
        let a = [0u32; 4];
        let p = a.as_ptr();
        assert!(disjoint(span(p, 2), "o", &[(span(p.wrapping_add(2), 2), "i")]).is_ok());
        assert!(disjoint(span(p, 3), "o", &[(span(p.wrapping_add(2), 2), "i")]).is_err());
        assert!(disjoint(span(p, 0), "o", &[(span(p, 2), "i")]).is_ok());
    }

    #[test]
    fn fnv_is_stable() {
        assert_eq!(fnv1a64(&[]), 0xcbf2_9ce4_8422_2325);
        assert_ne!(fnv1a64(&[b"ab"]), fnv1a64(&[b"a", b"b"]));
    }
}
