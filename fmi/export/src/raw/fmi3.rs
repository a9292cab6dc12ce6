//! The FMI 3.0 Co-Simulation entry points: every function of `fmi3FunctionTypes.h`, over the
//! same instance, state machine (named as FMI 3.0 names it, [`Func3`]), logging and panic
//! containment as FMI 2.0's.
//!
//! What differs from FMI 2.0, and how the layer maps it:
//! * **Instantiation.** `fmi3InstantiateCoSimulation` takes the `instantiationToken` (this
//!   project's FMI 2.0 GUID, the same interface hash), a plain `resourcePath`, and the FMI 3.0
//!   `logMessage` callback (not variadic, the message no format: `#` is doubled, FMI 3.0's escape
//!   character). `eventModeUsed = true` is refused (`hasEventMode="false"`), as are required
//!   intermediate variables (none has `intermediateUpdate="true"`); `earlyReturnAllowed` is
//!   accepted and never used. Model Exchange and Scheduled Execution instantiation return NULL
//!   with the reason logged.
//! * **Time.** `fmi3EnterInitializationMode` carries the experiment (tolerance, start, stop),
//!   which FMI 2.0's `fmi2SetupExperiment` did; the independent variable `time` is readable at
//!   [`::fmi3::TIME_VALUE_REFERENCE`] and never settable.
//! * **Values.** Float64, Int32, Boolean and String are the table's Real, Integer, Boolean and
//!   String; `nValues` counts elements: an array's value reference (`VariableInfo::fmi3_array`) addresses all its elements, in order, and a mismatch is refused. The other
//!   types (Float32, Int8 … UInt64, Binary) have no variables: an empty call is OK, any value
//!   reference unknown. Booleans are one byte: any non-zero byte reads as true.
//! * **`fmi3DoStep`** writes `eventHandlingNeeded = false`, `earlyReturn = false`,
//!   `terminateSimulation` (the model asked to stop) and `lastSuccessfulTime` (the FMU's time
//!   after the call) whenever its output pointers are valid, also when the step fails.
//! * **Errors.** An `fmi3Error` moves the instance to FMI 3.0's Terminated (the layer's *error*,
//!   reported as "Terminated (after fmi3Error)"), where values may be read, FMU states got and
//!   set, and the instance reset or freed.
//! * Functions of features the FMU does not have (Event Mode, clocks, configuration, Model
//!   Exchange and Scheduled Execution calls on a Co-Simulation instance, adjoint derivatives,
//!   per-element dependencies) return `fmi3Error` with the reason.

use std::ffi::{c_char, CStr};

use ::fmi3::abi::*;

use crate::abi::{fmi2Component, fmi2Status};
use crate::instance::Instance;
use crate::logger::{Logger, Sink, LOG_STATUS_ERROR};
use crate::model::{log_categories, BaseType, Fmi2Model, Status};
use crate::panic::{contain, install_hook, CallGuard};
use crate::state::{Api, Func3};

use super::fmu_state::*;
use super::lifecycle::{free_instance_as, instantiate_with, set_debug_logging_as, Resources};
use super::*;

/// `fmi3GetVersion`: `"3.0"`.
pub fn get_version() -> *const c_char {
    fmi3Version.as_ptr()
}

// ----- creation and destruction ------------------------------------------------------------------

/// `fmi3InstantiateCoSimulation`. Returns NULL, with the reason logged where `logMessage` is
/// set, for everything `fmi2Instantiate` refuses, and for `eventModeUsed = true` or a non-empty
/// `requiredIntermediateVariables`.
///
/// # Safety
/// The strings must be NULL or NUL-terminated; `log_message`, if set, stays callable for the
/// instance's life; `required` holds `n_required` value references.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Fmi2Model>(
    instance_name: fmi3String,
    instantiation_token: fmi3String,
    resource_path: fmi3String,
    visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    early_return_allowed: fmi3Boolean,
    required: *const fmi3ValueReference,
    n_required: usize,
    instance_environment: fmi3InstanceEnvironment,
    log_message: Option<fmi3LogMessageCallback>,
    intermediate_update: Option<fmi3IntermediateUpdateCallback>,
) -> fmi3Instance {
    install_hook();
    let _call = CallGuard::enter();
    let _ = (early_return_allowed, required, intermediate_update);
    let refusal = if event_mode_used != 0 {
        Some(
            "eventModeUsed = true, but this FMU has no Event Mode (hasEventMode=\"false\")"
                .to_string(),
        )
    } else if n_required > 0 {
        Some(format!(
            "{n_required} requiredIntermediateVariables, but no variable of this FMU has intermediateUpdate=\"true\""
        ))
    } else {
        None
    };
    // SAFETY: forwarded contract.
    unsafe {
        instantiate_with::<M>(
            Api::Fmi3,
            crate::state::Kind::CoSimulation,
            log_message.map(Sink::Fmi3),
            instance_environment,
            instance_name,
            instantiation_token,
            Resources::Path(resource_path),
            visible != 0,
            logging_on != 0,
            refusal,
        )
    }
}

/// `fmi3InstantiateModelExchange`: an instance for Model Exchange if the model offers it
/// ([`Fmi2Model::MODEL_EXCHANGE`]), with the checks of `fmi3InstantiateCoSimulation`; else NULL
/// with the reason logged.
///
/// # Safety
/// As for [`instantiate_co_simulation`].
pub unsafe fn instantiate_model_exchange<M: Fmi2Model>(
    instance_name: fmi3String,
    instantiation_token: fmi3String,
    resource_path: fmi3String,
    visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    instance_environment: fmi3InstanceEnvironment,
    log_message: Option<fmi3LogMessageCallback>,
) -> fmi3Instance {
    if !M::MODEL_EXCHANGE {
        // SAFETY: forwarded contract.
        return unsafe {
            instantiate_other::<M>(
                "ModelExchange",
                instance_name,
                instance_environment,
                log_message,
            )
        };
    }
    install_hook();
    let _call = CallGuard::enter();
    // SAFETY: forwarded contract.
    unsafe {
        instantiate_with::<M>(
            Api::Fmi3,
            crate::state::Kind::ModelExchange,
            log_message.map(Sink::Fmi3),
            instance_environment,
            instance_name,
            instantiation_token,
            Resources::Path(resource_path),
            visible != 0,
            logging_on != 0,
            None,
        )
    }
}

/// `fmi3InstantiateModelExchange` of a Co-Simulation-only model and
/// `fmi3InstantiateScheduledExecution`: NULL, with the reason logged.
///
/// # Safety
/// `instance_name` NULL or NUL-terminated; `log_message`, if set, callable.
pub unsafe fn instantiate_other<M: Fmi2Model>(
    kind: &str,
    instance_name: fmi3String,
    instance_environment: fmi3InstanceEnvironment,
    log_message: Option<fmi3LogMessageCallback>,
) -> fmi3Instance {
    install_hook();
    let _call = CallGuard::enter();
    let name = if instance_name.is_null() {
        c"?".to_owned()
    } else {
        // SAFETY: non-null and NUL-terminated by the caller's contract.
        unsafe { CStr::from_ptr(instance_name) }.to_owned()
    };
    let categories = log_categories::<M>();
    let logger = Logger::new(
        log_message.map(Sink::Fmi3),
        instance_environment,
        name,
        &categories,
        false,
    );
    let _ = contain(|| {
        logger.emit(
            Status::Error,
            LOG_STATUS_ERROR,
            &format!(
                "fmi3Instantiate{kind}: {} does not offer {kind} (modelDescription.xml has no <{kind}>)",
                M::MODEL_IDENTIFIER
            ),
        )
    });
    std::ptr::null_mut()
}

/// `fmi3FreeInstance`.
///
/// # Safety
/// `c` NULL or an instance of this FMU not used afterwards.
pub unsafe fn free_instance<M: Fmi2Model>(c: fmi3Instance) {
    // SAFETY: forwarded contract.
    unsafe { free_instance_as::<M>(c, Func3::FreeInstance) }
}

/// `fmi3SetDebugLogging`.
///
/// # Safety
/// `c` an instance of this FMU; `categories` NULL or `n` NULL or NUL-terminated strings.
pub unsafe fn set_debug_logging<M: Fmi2Model>(
    c: fmi3Instance,
    logging_on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { set_debug_logging_as::<M>(c, Func3::SetDebugLogging, logging_on != 0, n, categories) }
}

// ----- lifecycle ---------------------------------------------------------------------------------

/// `fmi3EnterInitializationMode`: the experiment (as `fmi2SetupExperiment` checks it), then
/// Initialization Mode.
///
/// # Safety
/// `c` an instance of this FMU.
pub unsafe fn enter_initialization_mode<M: Fmi2Model>(
    c: fmi3Instance,
    tolerance_defined: fmi3Boolean,
    tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        inst.setup_experiment(
            (tolerance_defined != 0).then_some(tolerance),
            start_time,
            (stop_time_defined != 0).then_some(stop_time),
        )?;
        inst.enter_initialization_mode()
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func3::EnterInitializationMode, body) }
}

/// `fmi3ExitInitializationMode`: to Step Mode (`eventModeUsed` is false).
///
/// # Safety
/// `c` an instance of this FMU.
pub unsafe fn exit_initialization_mode<M: Fmi2Model>(c: fmi3Instance) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M, _, _>(c, Func3::ExitInitializationMode, |inst| {
            inst.exit_initialization_mode()
        })
    }
}

/// `fmi3Terminate`.
///
/// # Safety
/// `c` an instance of this FMU.
pub unsafe fn terminate<M: Fmi2Model>(c: fmi3Instance) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func3::Terminate, |inst| inst.terminate()) }
}

/// `fmi3Reset`.
///
/// # Safety
/// `c` an instance of this FMU.
pub unsafe fn reset<M: Fmi2Model>(c: fmi3Instance) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func3::Reset, |inst| inst.reset()) }
}

/// A function of a feature this FMU does not have: refused by the state table in every state
/// (with [`crate::state::Call::never_because`] as the message).
///
/// # Safety
/// `c` an instance of this FMU.
pub unsafe fn unsupported<M: Fmi2Model>(c: fmi3Instance, func: Func3) -> fmi3Status {
    debug_assert!(func.allowed_states().is_empty());
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M, _, _>(c, func, |_inst| {
            Err(format!("{func} is not supported by this FMU"))
        })
    }
}

// ----- values ------------------------------------------------------------------------------------

fn scalar_count(n_vr: usize, n_values: usize) -> Result<(), String> {
    if n_values == n_vr {
        Ok(())
    } else {
        Err(format!(
            "nValues = {n_values}, but the {n_vr} value references are scalars and need {n_vr} values"
        ))
    }
}

macro_rules! getter3 {
    ($(#[$doc:meta])* $fn:ident, $func:ident, $ty:ty, $bt:ident, $method:ident) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// `c` an instance of this FMU; `vr` an array of `nvr` value references and `values` one
        /// of `n_values` elements (either NULL when its length is 0).
        pub unsafe fn $fn<M: Fmi2Model>(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            values: *mut $ty,
            n_values: usize,
        ) -> fmi3Status {
            let body = |inst: &mut Instance<M>| -> Result<Status, String> {
                // SAFETY: forwarded contract: `vr` has `nvr` elements.
                let vrs = unsafe { input(vr, nvr, "valueReferences[]") }?;
                let elements = inst.expand_fmi3(BaseType::$bt, vrs, n_values, "nValues")?;
                disjoint(span(values, n_values), "values[]", &[(span(vr, nvr), "valueReferences[]")])?;
                // SAFETY: forwarded contract: `values` has room for `n_values` elements (the
                // elements `vrs` address, checked); it does not overlap `vr` (checked above).
                let out = unsafe { output(values, n_values, "values[]") }?;
                inst.$method(&elements, out)
            };
            // SAFETY: forwarded contract.
            unsafe { with_instance::<M, _, _>(c, Func3::$func, body) }
        }
    };
}

getter3!(
    /// `fmi3GetFloat64` with every check and its message ([`get_float64`] tries the common
    /// case first), including `time` at [`::fmi3::TIME_VALUE_REFERENCE`].
    #[cold]
    #[inline(never)]
    get_float64_checked, GetFloat64, fmi3Float64, Real, get_float64
);

/// `fmi3GetFloat64`: the common case (a live instance of this model, not busy, in a state
/// that admits the call, not tracing calls, plain arrays, a value-reference list whose
/// elements are known Float64 variables and number `n_values`, [`Instance::fmi3_list`])
/// inline; anything else, before anything was touched, through [`get_float64_checked`], which
/// repeats the checks and says what failed.
///
/// # Safety
/// `c` an instance of this FMU; `vr` an array of `nvr` value references and `values` one of
/// `n_values` elements (either NULL when its length is 0).
pub unsafe fn get_float64<M: Fmi2Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    if plain_arrays2(vr, nvr, values, n_values, true) {
        // SAFETY: forwarded contract.
        if let Some((busy, inst)) = unsafe { enter_fast::<M>(c, Func3::GetFloat64) } {
            // SAFETY: non-NULL, aligned, of a possible length (`plain_arrays2`) and, by the
            // caller's contract, `nvr` readable elements.
            let vrs = unsafe { std::slice::from_raw_parts(vr, nvr) };
            if let Some(k) = inst.fmi3_list(BaseType::Real, vrs, n_values) {
                // SAFETY: as `vrs`, `n_values` writable elements by the caller's contract,
                // and disjoint from `vr` (`plain_arrays2`).
                let out = unsafe { std::slice::from_raw_parts_mut(values, n_values) };
                let elements = std::mem::take(&mut inst.fmi3_lists[k].elements);
                return run_contained(Func3::GetFloat64, busy, inst, |inst| {
                    let r = inst.get_real_known(&elements, out);
                    inst.fmi3_lists[k].elements = elements;
                    r
                });
            }
        }
    }
    // SAFETY: forwarded contract.
    unsafe { get_float64_checked::<M>(c, vr, nvr, values, n_values) }
}
getter3!(
    /// `fmi3GetInt32`.
    get_int32, GetInt32, fmi3Int32, Integer, get_integer
);
getter3!(
    /// `fmi3GetBoolean` (writes 1 / 0).
    get_boolean, GetBoolean, fmi3Boolean, Boolean, get_boolean
);
getter3!(
    /// `fmi3GetString`. The strings stay valid until the next `fmi3GetString` on this instance or
    /// `fmi3FreeInstance`.
    get_string, GetString, fmi3String, String, get_string
);

macro_rules! setter3 {
    ($(#[$doc:meta])* $fn:ident, $func:ident, $ty:ty, $bt:ident, $method:ident) => {
        $(#[$doc])*
        ///
        /// All value references are checked (known, settable in the current state) before any
        /// value is passed to the model.
        ///
        /// # Safety
        /// `c` an instance of this FMU; `vr` an array of `nvr` value references and `values` one
        /// of `n_values` elements (either NULL when its length is 0).
        pub unsafe fn $fn<M: Fmi2Model>(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            values: *const $ty,
            n_values: usize,
        ) -> fmi3Status {
            let body = |inst: &mut Instance<M>| -> Result<Status, String> {
                // SAFETY: forwarded contract: `vr` has `nvr` elements.
                let vrs = unsafe { input(vr, nvr, "valueReferences[]") }?;
                let elements = inst.expand_fmi3(BaseType::$bt, vrs, n_values, "nValues")?;
                // SAFETY: forwarded contract: `values` has `n_values` elements (the elements
                // `vrs` address, checked).
                let vals = unsafe { input(values, n_values, "values[]") }?;
                inst.$method(&elements, vals)
            };
            // SAFETY: forwarded contract.
            unsafe { with_instance::<M, _, _>(c, Func3::$func, body) }
        }
    };
}

setter3!(
    /// `fmi3SetFloat64` with every check and its message ([`set_float64`] tries the common
    /// case first).
    #[cold]
    #[inline(never)]
    set_float64_checked, SetFloat64, fmi3Float64, Real, set_real
);

/// `fmi3SetFloat64`: the common case (as for [`get_float64`], every element settable in the
/// present state) inline; anything else through [`set_float64_checked`].
///
/// # Safety
/// `c` an instance of this FMU; `vr` an array of `nvr` value references and `values` one of
/// `n_values` elements (either NULL when its length is 0).
pub unsafe fn set_float64<M: Fmi2Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    if plain_arrays2(vr, nvr, values, n_values, false) {
        // SAFETY: forwarded contract.
        if let Some((busy, inst)) = unsafe { enter_fast::<M>(c, Func3::SetFloat64) } {
            // SAFETY: non-NULL, aligned, of a possible length (`plain_arrays2`) and, by the
            // caller's contract, `nvr` and `n_values` readable elements.
            let (vrs, vals) = unsafe {
                (
                    std::slice::from_raw_parts(vr, nvr),
                    std::slice::from_raw_parts(values, n_values),
                )
            };
            if let Some(k) = inst.fmi3_list(BaseType::Real, vrs, n_values) {
                if inst.all_settable(BaseType::Real, &inst.fmi3_lists[k].elements) {
                    let elements = std::mem::take(&mut inst.fmi3_lists[k].elements);
                    return run_contained(Func3::SetFloat64, busy, inst, |inst| {
                        let r = inst.set_real_settable(&elements, vals);
                        inst.fmi3_lists[k].elements = elements;
                        r
                    });
                }
            }
        }
    }
    // SAFETY: forwarded contract.
    unsafe { set_float64_checked::<M>(c, vr, nvr, values, n_values) }
}
setter3!(
    /// `fmi3SetInt32`.
    set_int32, SetInt32, fmi3Int32, Integer, set_integer
);
setter3!(
    /// `fmi3SetBoolean` (any non-zero byte is true).
    set_boolean, SetBoolean, fmi3Boolean, Boolean, set_boolean
);

/// `fmi3SetString`. Each string must be non-NULL and valid UTF-8; all are checked before any
/// value is passed to the model.
///
/// # Safety
/// `c` an instance of this FMU; `vr` and `values` arrays of `nvr` elements (or NULL when
/// `nvr == 0`), each string NULL or NUL-terminated.
pub unsafe fn set_string<M: Fmi2Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3String,
    n_values: usize,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `vr` has `nvr` elements.
        let vrs = unsafe { input(vr, nvr, "valueReferences[]") }?;
        let elements = inst.expand_fmi3(BaseType::String, vrs, n_values, "nValues")?;
        // SAFETY: forwarded contract: `values` has `n_values` elements (checked above).
        let ptrs = unsafe { input(values, n_values, "values[]") }?;
        // SAFETY: forwarded contract: each string NULL or NUL-terminated.
        let strings = unsafe { super::values::c_strings(&elements, ptrs) }?;
        inst.set_string(&elements, &strings)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func3::SetString, body) }
}

/// `fmi3GetUInt64`: the arrays' size `n` at [`::fmi3::SIZE_VALUE_REFERENCE`] (a scalar
/// constant), when the FMU has arrays; any other value reference is unknown.
///
/// # Safety
/// `c` an instance of this FMU; `vr` an array of `nvr` value references and `values` one of
/// `n_values` elements (either NULL when its length is 0).
pub unsafe fn get_uint64<M: Fmi2Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3UInt64,
    n_values: usize,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        scalar_count(nvr, n_values)?;
        // SAFETY: forwarded contract: `vr` has `nvr` elements.
        let vrs = unsafe { input(vr, nvr, "valueReferences[]") }?;
        disjoint(
            span(values, nvr),
            "values[]",
            &[(span(vr, nvr), "valueReferences[]")],
        )?;
        // SAFETY: forwarded contract: `values` has room for `nvr` (= `n_values`) elements; it
        // does not overlap `vr` (checked above).
        let out = unsafe { output(values, nvr, "values[]") }?;
        inst.get_uint64(vrs, out)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func3::GetUInt64, body) }
}

/// A get or set of a type that has no variables in this FMU (Float32, Int8 … UInt64, Binary):
/// `fmi3OK` for no value references, otherwise an unknown value reference. The value arrays are
/// never touched.
///
/// # Safety
/// `c` an instance of this FMU; `vr` an array of `nvr` value references (or NULL when 0).
pub unsafe fn no_variables_of_type<M: Fmi2Model>(
    c: fmi3Instance,
    func: Func3,
    type_name: &'static str,
    vr: *const fmi3ValueReference,
    nvr: usize,
) -> fmi3Status {
    let body = |_inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `vr` has `nvr` elements.
        let vrs = unsafe { input(vr, nvr, "valueReferences[]") }?;
        match vrs.first() {
            None => Ok(Status::Ok),
            Some(vr) => Err(format!(
                "unknown {type_name} value reference {vr} (this FMU has no {type_name} variable)"
            )),
        }
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, func, body) }
}

/// `fmi3GetNumberOfVariableDependencies` / `fmi3GetVariableDependencies`: not provided
/// (`providesPerElementDependencies="false"`; the dependencies are in `modelDescription.xml`).
///
/// # Safety
/// `c` an instance of this FMU.
pub unsafe fn variable_dependencies<M: Fmi2Model>(c: fmi3Instance, func: Func3) -> fmi3Status {
    let body = |_inst: &mut Instance<M>| -> Result<Status, String> {
        Err("per-element dependencies are not provided (providesPerElementDependencies=\"false\"); modelDescription.xml lists every dependency".into())
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, func, body) }
}

// ----- FMU state ---------------------------------------------------------------------------------

/// `fmi3GetFMUState`.
///
/// # Safety
/// As for [`super::get_fmu_state`].
pub unsafe fn get_fmu_state<M: Fmi2Model>(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { get_fmu_state_as::<M>(c, Func3::GetFMUState, s) }
}

/// `fmi3SetFMUState`.
///
/// # Safety
/// As for [`super::set_fmu_state`].
pub unsafe fn set_fmu_state<M: Fmi2Model>(c: fmi3Instance, s: fmi3FMUState) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { set_fmu_state_as::<M>(c, Func3::SetFMUState, s) }
}

/// `fmi3FreeFMUState`.
///
/// # Safety
/// As for [`super::free_fmu_state`].
pub unsafe fn free_fmu_state<M: Fmi2Model>(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { free_fmu_state_as::<M>(c, Func3::FreeFMUState, s) }
}

/// `fmi3SerializedFMUStateSize`.
///
/// # Safety
/// As for [`super::serialized_fmu_state_size`].
pub unsafe fn serialized_fmu_state_size<M: Fmi2Model>(
    c: fmi3Instance,
    s: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { serialized_fmu_state_size_as::<M>(c, Func3::SerializedFMUStateSize, s, size) }
}

/// `fmi3SerializeFMUState`.
///
/// # Safety
/// As for [`super::serialize_fmu_state`].
pub unsafe fn serialize_fmu_state<M: Fmi2Model>(
    c: fmi3Instance,
    s: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { serialize_fmu_state_as::<M>(c, Func3::SerializeFMUState, s, bytes.cast(), size) }
}

/// `fmi3DeserializeFMUState`.
///
/// # Safety
/// As for [`super::deserialize_fmu_state`].
pub unsafe fn deserialize_fmu_state<M: Fmi2Model>(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    s: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { deserialize_fmu_state_as::<M>(c, Func3::DeserializeFMUState, bytes.cast(), size, s) }
}

// ----- derivatives and stepping ------------------------------------------------------------------

/// `fmi3GetDirectionalDerivative`: `sensitivity = J · seed` over the given unknowns and knowns
/// (`nSeed = nKnowns`, `nSensitivity = nUnknowns`: every variable is a scalar); `fmi3Error`
/// unless the model provides directional derivatives.
///
/// # Safety
/// `c` an instance of this FMU; arrays of the given lengths (or NULL when the length is 0).
#[allow(clippy::too_many_arguments)]
pub unsafe fn get_directional_derivative<M: Fmi2Model>(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        if !inst.provides_directional_derivative() {
            return inst.directional_derivative(&[], &[], &[], &mut []);
        }
        // SAFETY: forwarded contract (all four arrays).
        let u = unsafe { input(unknowns, n_unknowns, "unknowns[]") }?;
        // SAFETY: as above.
        let k = unsafe { input(knowns, n_knowns, "knowns[]") }?;
        // FMI 3.0: the seed and the sensitivity have one entry per element.
        let u = inst.expand_fmi3(BaseType::Real, u, n_sensitivity, "nSensitivity")?;
        let k = inst.expand_fmi3(BaseType::Real, k, n_seed, "nSeed")?;
        // SAFETY: as above.
        let s = unsafe { input(seed, n_seed, "seed[]") }?;
        disjoint(
            span(sensitivity, n_sensitivity),
            "sensitivity[]",
            &[
                (span(unknowns, n_unknowns), "unknowns[]"),
                (span(knowns, n_knowns), "knowns[]"),
                (span(seed, n_seed), "seed[]"),
            ],
        )?;
        // SAFETY: as above; disjoint from every input (checked).
        let out = unsafe { output(sensitivity, n_sensitivity, "sensitivity[]") }?;
        inst.directional_derivative(&u, &k, s, out)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func3::GetDirectionalDerivative, body) }
}

/// `fmi3GetAdjointDerivative`: not provided (`providesAdjointDerivatives="false"`).
///
/// # Safety
/// `c` an instance of this FMU.
pub unsafe fn get_adjoint_derivative<M: Fmi2Model>(c: fmi3Instance) -> fmi3Status {
    let body = |_inst: &mut Instance<M>| -> Result<Status, String> {
        Err("adjoint derivatives are not provided (providesAdjointDerivatives=\"false\")".into())
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func3::GetAdjointDerivative, body) }
}

/// `fmi3GetOutputDerivatives`: `fmi3Error` unless `maxOutputDerivativeOrder > 0`.
///
/// # Safety
/// `c` an instance of this FMU; arrays of the given lengths (or NULL when the length is 0).
pub unsafe fn get_output_derivatives<M: Fmi2Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        if M::MAX_OUTPUT_DERIVATIVE_ORDER == 0 {
            return inst.get_real_output_derivatives(&[], &[], &mut []);
        }
        scalar_count(nvr, n_values)?;
        // SAFETY: forwarded contract (all three arrays).
        let vrs = unsafe { input(vr, nvr, "valueReferences[]") }?;
        // SAFETY: as above.
        let ords = unsafe { input(orders, nvr, "orders[]") }?;
        disjoint(
            span(values, nvr),
            "values[]",
            &[
                (span(vr, nvr), "valueReferences[]"),
                (span(orders, nvr), "orders[]"),
            ],
        )?;
        // SAFETY: as above; disjoint from the inputs (checked).
        let out = unsafe { output(values, nvr, "values[]") }?;
        inst.get_real_output_derivatives(vrs, ords, out)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func3::GetOutputDerivatives, body) }
}

/// `fmi3DoStep` (the communication-point and stop-time checks of `fmi2DoStep`). A model's
/// partial step (`Discard`/`Terminate`) returns `fmi3Discard` with `lastSuccessfulTime` where it
/// stopped, and the instance is in Step Discarded (only reads, FMU states, `fmi3Terminate`,
/// `fmi3Reset`).
///
/// # Safety
/// `c` an instance of this FMU; the four output pointers NULL or writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Fmi2Model>(
    c: fmi3Instance,
    current_communication_point: fmi3Float64,
    communication_step_size: fmi3Float64,
    no_set_fmu_state_prior_to_current_point: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    let (t, h) = (current_communication_point, communication_step_size);
    let (event, term, early, last) = (
        event_handling_needed,
        terminate_simulation,
        early_return,
        last_successful_time,
    );
    if plain_step_outputs(event, term, early, last) {
        // SAFETY: forwarded contract; the four outputs are plain (checked just above).
        if let Some(status) = unsafe { do_step_fast::<M>(c, t, h, [event, term, early], last) } {
            return status;
        }
    }
    // SAFETY: forwarded contract.
    unsafe {
        do_step_checked::<M>(
            c,
            t,
            h,
            no_set_fmu_state_prior_to_current_point,
            event,
            term,
            early,
            last,
        )
    }
}

/// Whether `fmi3DoStep`'s four outputs are what the checked path's tests accept, tested
/// without building a message: each non-NULL, `lastSuccessfulTime` aligned, no two
/// overlapping (three one-byte flags, one eight-byte time).
#[inline(always)]
fn plain_step_outputs(
    event: *mut fmi3Boolean,
    term: *mut fmi3Boolean,
    early: *mut fmi3Boolean,
    last: *mut fmi3Float64,
) -> bool {
    let (e, t, r, l) = (event as usize, term as usize, early as usize, last as usize);
    // A flag's byte outside `[l, l + 8)`.
    let apart_from_last = |x: usize| x != 0 && x.wrapping_sub(l) >= 8;
    non_null_and_aligned(l, std::mem::align_of::<fmi3Float64>())
        && apart_from_last(e)
        && apart_from_last(t)
        && apart_from_last(r)
        && e != t
        && e != r
        && t != r
}

/// The common `fmi3DoStep`: as the common `fmi2DoStep` (`raw::stepping`), then the four
/// outputs written as the checked path writes them. `None` before anything was touched.
///
/// # Safety
/// `c` an instance of this FMU; `flags` (eventHandlingNeeded, terminateSimulation,
/// earlyReturn) and `last` writable and plain ([`plain_step_outputs`]).
#[inline(always)]
unsafe fn do_step_fast<M: Fmi2Model>(
    c: fmi3Instance,
    t: f64,
    h: f64,
    flags: [*mut fmi3Boolean; 3],
    last: *mut fmi3Float64,
) -> Option<fmi3Status> {
    // SAFETY: forwarded contract.
    let (busy, inst) = unsafe { enter_fast::<M>(c, Func3::DoStep) }?;
    let end = inst.step_end(t, h)?;
    Some(run_contained(Func3::DoStep, busy, inst, |inst| {
        let outcome = inst.model.do_step(t, h, &inst.logger);
        let result = inst.step_taken(t, end, outcome);
        let [event, term, early] = flags;
        // SAFETY: each non-NULL, aligned and apart from the others (the caller's test),
        // writable by the caller's contract.
        unsafe {
            *event = fmi3False;
            *early = fmi3False;
            *term = fmi3_boolean(inst.terminate_requested());
            *last = inst.last_successful_time();
        }
        result
    }))
}

/// `fmi3DoStep` with every check and its message ([`do_step`] tries the common case first).
///
/// # Safety
/// `c` an instance of this FMU; each out-pointer NULL or writable.
#[cold]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
unsafe fn do_step_checked<M: Fmi2Model>(
    c: fmi3Instance,
    current_communication_point: fmi3Float64,
    communication_step_size: fmi3Float64,
    no_set_fmu_state_prior_to_current_point: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    let _ = no_set_fmu_state_prior_to_current_point;
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: each points to one value.
        let event = unsafe { output(event_handling_needed, 1, "eventHandlingNeeded") }?;
        // SAFETY: as above.
        let term = unsafe { output(terminate_simulation, 1, "terminateSimulation") }?;
        // SAFETY: as above.
        let early = unsafe { output(early_return, 1, "earlyReturn") }?;
        // SAFETY: as above.
        let last = unsafe { output(last_successful_time, 1, "lastSuccessfulTime") }?;
        let flags = [
            span(event.as_ptr(), 1),
            span(term.as_ptr(), 1),
            span(early.as_ptr(), 1),
            span(last.as_ptr().cast::<u8>(), 8),
        ];
        for (i, a) in flags.iter().enumerate() {
            for b in &flags[i + 1..] {
                if a.0 < b.1 && b.0 < a.1 {
                    return Err("the output arguments overlap".into());
                }
            }
        }
        let result = inst.do_step(current_communication_point, communication_step_size);
        event[0] = fmi3False;
        early[0] = fmi3False;
        term[0] = fmi3_boolean(inst.terminate_requested());
        last[0] = inst.last_successful_time();
        result
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func3::DoStep, body) }
}

/// `fmi2Component` and `fmi3Instance` are both `void*`; the shared wrappers take the former.
const _: () = {
    let _: fn(fmi3Instance) -> fmi2Component = |c| c;
    let _: fn(fmi2Status) -> fmi3Status = |s| s;
};

// ----- Model Exchange ----------------------------------------------------------------------------

/// `fmi3EnterEventMode` (Model Exchange; a Co-Simulation instance has no Event Mode).
///
/// # Safety
/// `c` an instance of this FMU.
pub unsafe fn enter_event_mode<M: Fmi2Model>(c: fmi3Instance) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { super::me::enter_event_mode_as::<M>(c, Func3::EnterEventMode) }
}

/// `fmi3UpdateDiscreteStates`.
///
/// # Safety
/// `c` an instance of this FMU; the six pointers NULL or writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn update_discrete_states<M: Fmi2Model>(
    c: fmi3Instance,
    discrete_states_need_update: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_event_time_defined: *mut fmi3Boolean,
    next_event_time: *mut fmi3Float64,
) -> fmi3Status {
    let flags = [
        discrete_states_need_update,
        terminate_simulation,
        nominals_changed,
        values_changed,
        next_event_time_defined,
    ];
    let check = || -> Result<(), String> {
        if flags.iter().any(|p| p.is_null()) || next_event_time.is_null() {
            return Err("an output argument is NULL".into());
        }
        if !next_event_time.is_aligned() {
            return Err("nextEventTime is not aligned".into());
        }
        Ok(())
    };
    let report = |u: crate::model::EventUpdate| {
        let values = [
            u.discrete_states_need_update,
            u.terminate_simulation,
            u.nominals_changed,
            u.values_changed,
            u.next_event_time.is_some(),
        ];
        for (p, v) in flags.iter().zip(values) {
            // SAFETY: checked non-null above; each points to one writable byte.
            unsafe { p.write(fmi3_boolean(v)) };
        }
        // SAFETY: checked non-null and aligned above; writable by the caller's contract.
        unsafe { next_event_time.write(u.next_event_time.unwrap_or(0.0)) };
    };
    // SAFETY: forwarded contract.
    unsafe { super::me::new_discrete_states_as::<M>(c, Func3::UpdateDiscreteStates, check, report) }
}

/// `fmi3EvaluateDiscreteStates`: not provided (`providesEvaluateDiscreteStates="false"`).
///
/// # Safety
/// `c` an instance of this FMU.
pub unsafe fn evaluate_discrete_states<M: Fmi2Model>(c: fmi3Instance) -> fmi3Status {
    let body = |_inst: &mut Instance<M>| -> Result<Status, String> {
        Err("not provided (providesEvaluateDiscreteStates=\"false\"); fmi3UpdateDiscreteStates evaluates them".into())
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, Func3::EvaluateDiscreteStates, body) }
}

/// `fmi3EnterContinuousTimeMode`.
///
/// # Safety
/// `c` an instance of this FMU.
pub unsafe fn enter_continuous_time_mode<M: Fmi2Model>(c: fmi3Instance) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { super::me::enter_continuous_time_mode_as::<M>(c, Func3::EnterContinuousTimeMode) }
}

/// `fmi3CompletedIntegratorStep`.
///
/// # Safety
/// `c` an instance of this FMU; both pointers NULL or writable.
pub unsafe fn completed_integrator_step<M: Fmi2Model>(
    c: fmi3Instance,
    no_set_fmu_state_prior_to_current_point: fmi3Boolean,
    enter_event_mode: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
) -> fmi3Status {
    let _ = no_set_fmu_state_prior_to_current_point;
    // SAFETY: forwarded contract.
    unsafe {
        super::me::completed_integrator_step_as::<M, fmi3Boolean>(
            c,
            Func3::CompletedIntegratorStep,
            enter_event_mode,
            terminate_simulation,
        )
    }
}

/// `fmi3SetTime`.
///
/// # Safety
/// `c` an instance of this FMU.
pub unsafe fn set_time<M: Fmi2Model>(c: fmi3Instance, t: fmi3Float64) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { super::me::set_time_as::<M>(c, Func3::SetTime, t) }
}

/// `fmi3SetContinuousStates`.
///
/// # Safety
/// `c` an instance of this FMU; `x` an array of `nx` values (or NULL when 0).
pub unsafe fn set_continuous_states<M: Fmi2Model>(
    c: fmi3Instance,
    x: *const fmi3Float64,
    nx: usize,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { super::me::set_continuous_states_as::<M>(c, Func3::SetContinuousStates, x, nx) }
}

/// `fmi3GetContinuousStates`, `fmi3GetContinuousStateDerivatives`,
/// `fmi3GetNominalsOfContinuousStates`, `fmi3GetEventIndicators`.
///
/// # Safety
/// `c` an instance of this FMU; `out` room for `n` values (or NULL when 0).
pub unsafe fn get_vector<M: Fmi2Model>(
    c: fmi3Instance,
    func: Func3,
    out: *mut fmi3Float64,
    n: usize,
) -> fmi3Status {
    use super::me::Vector;
    let which = match func {
        Func3::GetContinuousStates => Vector::States,
        Func3::GetContinuousStateDerivatives => Vector::Derivatives,
        Func3::GetNominalsOfContinuousStates => Vector::Nominals,
        _ => Vector::EventIndicators,
    };
    // SAFETY: forwarded contract.
    unsafe { super::me::get_vector_as::<M>(c, func, which, out, n) }
}

/// `fmi3GetNumberOfContinuousStates` / `fmi3GetNumberOfEventIndicators`.
///
/// # Safety
/// `c` an instance of this FMU; `n` NULL or writable.
pub unsafe fn get_number_of<M: Fmi2Model>(
    c: fmi3Instance,
    func: Func3,
    n: *mut usize,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `n` points to one size_t.
        let out = unsafe { output(n, 1, "the count") }?;
        let (states, indicators) = inst.sizes();
        out[0] = if func == Func3::GetNumberOfContinuousStates {
            states
        } else {
            indicators
        };
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, func, body) }
}
