//! The functions without an instance, creation and destruction (`fmi2Instantiate`,
//! `fmi2FreeInstance`), `fmi2SetDebugLogging` and the lifecycle calls (`fmi2SetupExperiment`
//! … `fmi2Reset`).

use std::borrow::Cow;
use std::cell::UnsafeCell;
use std::ffi::{c_char, CStr, CString};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use crate::abi::*;
use crate::instance::{CtorArgs, Instance};
use crate::logger::{Logger, Sink, LOG_STATUS_ERROR, LOG_STATUS_FATAL};
use crate::model::{log_categories, Fmi2Model, Status};
use crate::panic::{
    contain, drop_quietly, install_hook, register_owner, unregister_owner, CallGuard,
};
use crate::state::{Api, Call, Func, Kind};

use super::*;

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
    let (kind, refusal) = if fmu_type == fmi2CoSimulation {
        (Kind::CoSimulation, None)
    } else if fmu_type == fmi2ModelExchange && M::MODEL_EXCHANGE {
        (Kind::ModelExchange, None)
    } else if fmu_type == fmi2ModelExchange {
        (
            Kind::ModelExchange,
            Some(format!(
                "fmuType = fmi2ModelExchange: {} implements only Co-Simulation (fmi2CoSimulation = 1)",
                M::MODEL_IDENTIFIER
            )),
        )
    } else {
        (
            Kind::CoSimulation,
            Some(format!(
                "fmuType = {fmu_type} is not an fmi2Type (fmi2ModelExchange = 0, fmi2CoSimulation = 1)"
            )),
        )
    };
    // SAFETY: forwarded contract (the strings are NULL or NUL-terminated).
    unsafe {
        instantiate_with::<M>(
            Api::Fmi2,
            kind,
            callbacks.logger.map(Sink::Fmi2),
            callbacks.component_environment,
            instance_name,
            fmu_guid,
            Resources::Uri(fmu_resource_location),
            visible != 0,
            logging_on != 0,
            refusal,
        )
    }
}

/// Where `fmi2Instantiate` / `fmi3Instantiate*` say the resources are.
pub(super) enum Resources {
    /// FMI 2.0's `fmuResourceLocation`: a URI (or NULL).
    Uri(fmi2String),
    /// FMI 3.0's `resourcePath`: a file path with a trailing separator (or NULL).
    Path(fmi2String),
}

/// The instantiation shared by FMI 2.0 and FMI 3.0: the checks of the instance name, the
/// GUID/instantiation token, the resources and the model, and the slot. `refusal` is an
/// interface-specific reason to refuse (e.g. a wrong `fmuType`), checked after the name.
///
/// # Safety
/// The strings must be NULL or NUL-terminated; `callback`, if set, stays callable for the
/// instance's life.
#[allow(clippy::too_many_arguments)]
pub(super) unsafe fn instantiate_with<M: Fmi2Model>(
    api: Api,
    kind: Kind,
    sink: Option<Sink>,
    env: *mut std::ffi::c_void,
    instance_name: fmi2String,
    guid: fmi2String,
    resources: Resources,
    visible: bool,
    logging_on: bool,
    refusal: Option<String>,
) -> fmi2Component {
    let fname = api.instantiate_function(kind);
    let name_c: Option<CString> = if instance_name.is_null() {
        None
    } else {
        // SAFETY: non-null and NUL-terminated by the caller's contract.
        Some(unsafe { CStr::from_ptr(instance_name) }.to_owned())
    };
    let categories = log_categories::<M>();
    let logger = Logger::new(
        sink,
        env,
        name_c.clone().unwrap_or_else(|| c"?".to_owned()),
        &categories,
        logging_on,
    );
    let guid_c: Option<&CStr> = if guid.is_null() {
        None
    } else {
        // SAFETY: non-null and NUL-terminated by the caller's contract.
        Some(unsafe { CStr::from_ptr(guid) })
    };
    let (location_ptr, is_uri) = match resources {
        Resources::Uri(p) => (p, true),
        Resources::Path(p) => (p, false),
    };
    let location_c: Option<&CStr> = if location_ptr.is_null() {
        None
    } else {
        // SAFETY: non-null and NUL-terminated by the caller's contract.
        Some(unsafe { CStr::from_ptr(location_ptr) })
    };
    let token_name = match api {
        Api::Fmi2 => "fmuGUID",
        Api::Fmi3 => "instantiationToken",
    };

    let attempt = contain(|| -> Result<*mut Slot<M>, String> {
        let name_c = name_c.ok_or("instanceName is NULL")?;
        if name_c.as_bytes().is_empty() {
            return Err("instanceName is empty".into());
        }
        // FMI 2.0 §2.1.5, FMI 3.0 §2.3.1: "must be non-empty (in other words must have at least
        // one character that is no white space)".
        if name_c.as_bytes().iter().all(u8::is_ascii_whitespace) {
            return Err("instanceName has no character other than white space".into());
        }
        if let Some(why) = refusal {
            return Err(why);
        }
        let guid = guid_c
            .ok_or_else(|| format!("{token_name} is NULL"))?
            .to_str()
            .map_err(|_| format!("{token_name} is not valid UTF-8"))?
            .to_string();
        let resource_location = location_c.map(|c| c.to_string_lossy().into_owned());
        let decoded = match location_c {
            None => Ok(None),
            Some(c) if is_uri => crate::uri::resource_dir_from_uri(c.to_bytes()),
            Some(c) => crate::uri::resource_dir_from_path(c.to_bytes()),
        };
        let resource_dir = decoded.unwrap_or_else(|e| {
            logger.warning(format_args!(
                "{fname}: {e}; continuing without a resource directory"
            ));
            None
        });
        let state_guid = M::expected_guid_for(kind, resource_dir.as_deref())
            .map_err(|e| format!("cannot determine this FMU's GUID: {e}"))?
            .into_owned();
        let expected = match api {
            Api::Fmi2 => Cow::Borrowed(state_guid.as_str()),
            Api::Fmi3 => M::expected_token_for(kind, resource_dir.as_deref())
                .map_err(|e| format!("cannot determine this FMU's {token_name}: {e}"))?,
        };
        if guid != expected {
            return Err(guid_mismatch(
                token_name,
                &guid,
                &expected,
                M::GUID_RESOURCES,
            ));
        }
        let ctor = CtorArgs {
            api,
            kind,
            name: name_c.to_string_lossy().into_owned(),
            resource_location,
            resource_dir,
            guid,
            state_guid,
            visible,
            logging_on,
        };
        let model = M::instantiate(&ctor.as_args(), &logger)
            .map_err(|e| format!("the model refused to instantiate: {e}"))?;
        let instance = Instance::new(ctor, model, logger.duplicate())?;
        instance.logger.event(format_args!(
            "instantiated {} ({token_name} {})",
            M::MODEL_IDENTIFIER,
            instance.guid()
        ));
        let slot = Box::new(Slot {
            magic: AtomicU64::new(instance_key::<M>()),
            busy: AtomicUsize::new(0),
            inner: UnsafeCell::new(instance),
        });
        register_owner(&slot.busy);
        Ok(Box::into_raw(slot))
    });
    match attempt {
        Ok(Ok(slot)) => slot.cast(),
        Ok(Err(message)) => {
            let _ = contain(|| {
                logger.emit(
                    Status::Error,
                    LOG_STATUS_ERROR,
                    &format!("{fname}: {message}"),
                )
            });
            std::ptr::null_mut()
        }
        Err(text) => {
            let _ = contain(|| {
                logger.emit(
                    Status::Fatal,
                    LOG_STATUS_FATAL,
                    &format!("{fname}: panic in the FMU: {text}"),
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
    // SAFETY: forwarded contract.
    unsafe { free_instance_as::<M>(c, Func::FreeInstance) }
}

/// `fmi2FreeInstance` / `fmi3FreeInstance`.
///
/// # Safety
/// As for [`free_instance`].
pub(super) unsafe fn free_instance_as<M: Fmi2Model>(c: fmi2Component, func: impl Call) {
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
        // The same gate as every other call (interface and state; the free functions belong
        // to both kinds); a refusal neither frees nor changes the instance.
        if func.admits(inst.api(), inst.kind(), inst.state()) {
            inst.trace(func);
            true
        } else {
            log_error(&inst.logger, func, &refusal_message(func, inst));
            false
        }
    });
    if allowed != Ok(true) {
        return;
    }
    // Clear the key first, so the pointer is recognised as dead from now on.
    slot.magic.store(0, Ordering::Release);
    unregister_owner(&slot.busy);
    std::mem::forget(busy);
    // SAFETY: `c` came from `Box::into_raw` in `instantiate` (the key matched), nobody else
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
                &format!("{func}: panic while dropping the model: {text}"),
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
    // SAFETY: forwarded contract.
    unsafe {
        set_debug_logging_as::<M>(
            c,
            Func::SetDebugLogging,
            logging_on != 0,
            n_categories,
            categories,
        )
    }
}

/// `fmi2SetDebugLogging` / `fmi3SetDebugLogging`.
///
/// # Safety
/// As for [`set_debug_logging`].
pub(super) unsafe fn set_debug_logging_as<M: Fmi2Model>(
    c: fmi2Component,
    func: impl Call,
    logging_on: bool,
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
        inst.set_debug_logging(logging_on, &names)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, func, body) }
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
    unsafe { with_instance::<M, _, _>(c, Func::SetupExperiment, body) }
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// `c` a component of this FMU.
pub unsafe fn enter_initialization_mode<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    let body =
        |inst: &mut Instance<M>| -> Result<Status, String> { inst.enter_initialization_mode() };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func::EnterInitializationMode, body) }
}

/// `fmi2ExitInitializationMode`.
///
/// # Safety
/// `c` a component of this FMU.
pub unsafe fn exit_initialization_mode<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    let body =
        |inst: &mut Instance<M>| -> Result<Status, String> { inst.exit_initialization_mode() };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func::ExitInitializationMode, body) }
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` a component of this FMU.
pub unsafe fn terminate<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func::Terminate, |inst| inst.terminate()) }
}

/// `fmi2Reset`.
///
/// # Safety
/// `c` a component of this FMU.
pub unsafe fn reset<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func::Reset, |inst| inst.reset()) }
}

/// Why `fmi2Instantiate` refuses a GUID: with the resource files the binary computes its GUID
/// from (`Fmi2Model::GUID_RESOURCES`), those files and what to do.
#[cold]
fn guid_mismatch(token_name: &str, guid: &str, expected: &str, resources: &[&str]) -> String {
    if resources.is_empty() {
        return format!(
            "{token_name} \"{guid}\" does not match this FMU's {} \"{expected}\" (the binary and modelDescription.xml do not belong together)",
            if token_name == "fmuGUID" { "GUID" } else { token_name }
        );
    }
    let files: Vec<String> = resources.iter().map(|f| format!("resources/{f}")).collect();
    let files = files.join(", ");
    format!(
        "{files} does not belong to modelDescription.xml: its contents give the GUID \"{expected}\", the description ({token_name}) has \"{guid}\". \
         The start values and the interface come from {files}, so it was edited after the FMU was built, or comes from another build; \
         rebuild the FMU (cascade-fmu build) instead of editing it, or set the values as parameters"
    )
}
