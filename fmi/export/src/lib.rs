//! # fmi-export: FMI 2.0 Co-Simulation export layer
//!
//! A model implements the small, safe [`Fmi2Model`] trait; one macro in the model's `cdylib`
//! crate,
//!
//! ```ignore
//! fmi_export::export_fmi2!(MyModel);
//! ```
//!
//! expands into all 34 `#[no_mangle] pub extern "C"` functions of the FMI 2.0 common and
//! Co-Simulation interface. The model never sees a raw pointer.
//!
//! ## Layering
//!
//! 1. **Export macro** ([`export_fmi2!`]): thin `extern "C"` functions with the exact C signatures
//!    of `fmi2FunctionTypes.h` ([`abi`]), each forwarding to one generic function of [`raw`].
//! 2. **Null-checked wrappers** ([`raw`]): check the component pointer (NULL, alignment, magic
//!    tag, model type tag), serialise calls per instance (a busy flag), run everything inside
//!    `catch_unwind`, check the call against the state table, turn pointer arguments into slices
//!    after NULL/alignment/overlap checks, and escalate the returned status into the state.
//! 3. **`Instance<M>`** (private): the explicit [`State`], the FMU's time and experiment settings,
//!    the variable index, the [`Logger`], the string buffer for `fmi2GetString`, and the model.
//!    It validates value references and set-permissions and implements the FMI semantics over
//!    safe slices.
//! 4. **The model** ([`Fmi2Model`]): physics and control; `get`/`set` by value reference,
//!    `do_step`, state (de)serialisation. It exposes its variable table ([`VariableInfo`]:
//!    value reference, base type, causality, variability, initial) and the layer derives every
//!    permission from it.
//!
//! `unsafe` code exists only in [`raw`] (pointer handling), [`logger`] (the call of the importer's
//! C-variadic logger) and the exported functions; every block carries a `// SAFETY:` comment.
//!
//! ## State machine
//!
//! The allowed-call table of FMI 2.0 §4.2.4 (Co-Simulation) is [`Func::allowed_in`]. Function →
//! states in which it may be called:
//!
//! | function | states |
//! |---|---|
//! | GetTypesPlatform, GetVersion | always (no instance) |
//! | Instantiate | startAndEnd (no instance) |
//! | SetDebugLogging | instantiated, initializationMode, stepComplete, stepInProgress, stepFailed, stepCanceled, terminated, error |
//! | FreeInstance | instantiated, initializationMode, stepComplete, stepFailed, stepCanceled, terminated, error, **fatal** ¹ |
//! | SetupExperiment, EnterInitializationMode | instantiated |
//! | ExitInitializationMode | initializationMode |
//! | Terminate | stepComplete, stepFailed |
//! | Reset | instantiated, initializationMode, stepComplete, stepFailed, stepCanceled, terminated, error |
//! | GetReal/Integer/Boolean/String | initializationMode, stepComplete, stepFailed, stepCanceled, terminated, error ² |
//! | SetReal/Integer/Boolean/String | instantiated, initializationMode, stepComplete ³ |
//! | Get/Set/FreeFMUstate, SerializedFMUstateSize, Serialize/DeSerializeFMUstate | instantiated, initializationMode, stepComplete, stepFailed, stepCanceled, terminated, error |
//! | GetDirectionalDerivative | initializationMode, stepComplete, stepFailed, stepCanceled, terminated, error |
//! | SetRealInputDerivatives | instantiated, initializationMode, stepComplete |
//! | GetRealOutputDerivatives | stepComplete, stepFailed, stepCanceled, terminated, error |
//! | DoStep | stepComplete |
//! | CancelStep | stepInProgress |
//! | GetStatus, GetReal/Integer/Boolean/StringStatus | stepComplete, stepInProgress, stepFailed, terminated |
//!
//! ¹ The standard allows no call in *fatal*; freeing is accepted anyway so that a master that
//! cleans up does not leak. ² Every variable may be read in these states (the standard's
//! footnotes restrict *useful* values in initializationMode to outputs and states, and in
//! stepFailed/stepCanceled/error say the values are for debugging only; reading others does no
//! harm, so it is not refused). ³ Per variable, [`state::may_set`]: *instantiated* — variability ≠
//! constant and initial ∈ {exact, approx}, or an input; *initializationMode* — variability ≠
//! constant and initial = exact, or an input; *stepComplete* — an input or a tunable parameter.
//! Constants, calculated outputs and the independent variable are never settable.
//!
//! *stepInProgress* and *stepCanceled* are never entered: steps are synchronous
//! (`canRunAsynchronuously="false"`), so `fmi2CancelStep` always fails with an illegal-call error.
//!
//! Transitions: Instantiate → *instantiated*; EnterInitializationMode → *initializationMode*;
//! ExitInitializationMode → *stepComplete*; DoStep: OK/Warning stay in *stepComplete*, Discard →
//! *stepFailed*; Terminate → *terminated*; Reset → *instantiated*; SetFMUstate → the state stored in
//! the FMU state. **Escalation:** every call that returns `fmi2Error` — an illegal call, a bad
//! argument, a model error — moves the instance to *error* (from where only Get*, FMU-state
//! functions, SetDebugLogging, Reset and FreeInstance are allowed, and SetFMUstate can restore a
//! state saved earlier); `fmi2Fatal` and any caught panic move it to *fatal* (only FreeInstance).
//!
//! An illegal call is logged as `"fmi2DoStep: not allowed in state instantiated (allowed in:
//! stepComplete)"`.
//!
//! ## Arguments
//!
//! * NULL component, a misaligned pointer, or a pointer without this layer's magic and this
//!   model's type tag → `fmi2Error` (nothing can be logged). A freed pointer is detected while its
//!   memory still holds the cleared tag; in general a dangling pointer is the caller's UB.
//! * A call that overlaps another call on the same instance (from another thread, or re-entering
//!   from the logger callback) → `fmi2Error`, nothing touched.
//! * Arrays: `nvr == 0` accepts NULL. NULL with `nvr > 0`, misalignment, or an output array
//!   overlapping an input array → `fmi2Error` with a message.
//! * **All-or-nothing:** for `fmi2Set*`, every value reference is checked (exists with this base
//!   type, may be set in this state) and, for strings, every pointer and UTF-8 validity, before the
//!   first value reaches the model: a call the layer rejects changes nothing. If the model itself
//!   rejects the k-th value (e.g. NaN for a parameter), the values before it have been applied;
//!   the call returns `fmi2Error` and the instance is in *error*, where only a restore or reset
//!   continues, both of which replace every value.
//! * `fmi2Boolean` inputs: any non-zero value is true; outputs are `fmi2True` (1) / `fmi2False`.
//! * `fmi2GetString` results stay valid until the next `fmi2GetString` on the instance or
//!   `fmi2FreeInstance` (longer than the standard requires).
//!
//! ## Instantiation
//!
//! `fmi2Instantiate` returns NULL, logging why where it can, for: NULL `functions` (no logger to
//! use), a NULL, empty or all-white-space `instanceName`, `fmuType` ≠ `fmi2CoSimulation`, NULL
//! or non-matching GUID (compared with [`Fmi2Model::expected_guid`]), a model that rejects its
//! arguments (e.g. its resource directory), an invalid variable table, and a panic. A NULL `logger` is tolerated
//! (the standard requires one; that instance simply logs nothing). `allocateMemory`, `freeMemory`
//! and `stepFinished` are never used. `fmuResourceLocation` is decoded by
//! [`uri::resource_dir_from_uri`] (`file:///p`, `file://localhost/p`, `file:/p`, plain `/p`;
//! percent-escapes decoded); an undecodable location is logged as a warning and the model gets
//! `None`.
//!
//! ## Stepping
//!
//! The layer tracks the FMU time: `startTime` from `fmi2SetupExperiment` (0 if it was not called:
//! `fmi2EnterInitializationMode` then returns `fmi2Warning`), then `t + h` after every completed
//! step. `fmi2DoStep` rejects (`fmi2Error`) a step size that is ≤ 0, NaN or infinite, a
//! non-finite communication point, a `currentCommunicationPoint` that differs from the FMU time by
//! more than `1e-9 · max(|t_FMU|, h)` ([`TIME_RELATIVE_TOLERANCE`]; the message names
//! both times), and a step ending after a defined `stopTime` by more than the same tolerance.
//! The model's [`StepOutcome`] maps to OK / Warning / Discard (→ *stepFailed*, with
//! `fmi2LastSuccessfulTime` = the time reached, `fmi2Terminated` = whether the model asked to
//! stop) / Error / Fatal. `noSetFMUStatePriorToCurrentPoint` is ignored (states are independent
//! copies).
//!
//! Status inquiries: `fmi2GetRealStatus(fmi2LastSuccessfulTime)` and
//! `fmi2GetBooleanStatus(fmi2Terminated)` answer `fmi2OK`; `fmi2GetStatus(fmi2DoStepStatus)`,
//! `fmi2GetStringStatus(fmi2PendingStatus)`, `fmi2GetIntegerStatus` and every kind a function
//! does not provide answer `fmi2Discard` ("a status which cannot be retrieved", FMI 2.0 §4.2.3;
//! no step is ever pending), and an integer that is not an `fmi2StatusKind` is `fmi2Error`.
//!
//! Directional derivatives, input derivatives and output derivatives are `fmi2Error` with a
//! message unless the model declares them ([`Fmi2Model::PROVIDES_DIRECTIONAL_DERIVATIVE`],
//! [`Fmi2Model::CAN_INTERPOLATE_INPUTS`], [`Fmi2Model::MAX_OUTPUT_DERIVATIVE_ORDER`]); the
//! flags for `modelDescription.xml` come from [`capabilities`].
//!
//! ## Logging
//!
//! Categories: the built-in [`BUILTIN_LOG_CATEGORIES`] (`logEvents`, `logCalls`,
//! `logStatusWarning`, `logStatusDiscard`, `logStatusError`, `logStatusFatal`, `logAll`) plus the
//! model's [`Fmi2Model::LOG_CATEGORIES`]; [`log_categories`] lists them for `<LogCategories>`.
//!
//! * `loggingOn` of `fmi2Instantiate` enables every category, or none.
//! * `fmi2SetDebugLogging(on, 0, _)`: every category on / off. `(on, n, cats)`: exactly these on
//!   (FMI: "only debug messages according to the categories argument shall be output").
//!   `(off, n, cats)`: these off, the others unchanged. `logAll` stands for all. An unknown name,
//!   a NULL array with `n > 0` or a NULL entry → `fmi2Error`, nothing changed.
//! * Messages with status `fmi2Warning`, `fmi2Error` and `fmi2Fatal` are **always** delivered,
//!   whatever the settings: they explain a non-OK status the FMU returns, and the standard says for
//!   those statuses that the logger "was called" with the explanation. Everything else (`fmi2OK`,
//!   and `fmi2Discard`, whose message the standard wants shown only "if the FMU was called in debug
//!   mode") is delivered only while its category is enabled. With logging off, the logger is
//!   therefore called only to explain a Warning, Error or Fatal.
//! * The message goes out as the printf format with every `%` doubled and no variadic
//!   arguments; NUL bytes become U+FFFD; `instanceName` and `category` are plain arguments;
//!   `componentEnvironment` is passed back unchanged. Nothing is written to stdout or stderr
//!   (a chaining panic hook keeps the default hook from printing panics raised inside FMI calls,
//!   see [`panic`](crate#panics)).
//!
//! ## Panics
//!
//! Every entry point runs in `catch_unwind`, including the error reporting itself, the model's
//! destructor in `fmi2FreeInstance`, and the drop of a panic payload. A panic is logged with
//! category `logStatusFatal` (message, file and line), the call returns `fmi2Fatal` (NULL from
//! `fmi2Instantiate`) and the instance is *fatal*. This needs `panic = "unwind"`, the default: the
//! crate refuses to compile with `panic = "abort"`.
//!
//! ## Reset
//!
//! `fmi2Reset` re-creates the model with [`Fmi2Model::instantiate`] and the arguments of
//! `fmi2Instantiate` (name, resource directory, GUID, visible, loggingOn), resets the layer to
//! *instantiated* at time 0 without experiment settings, and **restores the debug-logging setting
//! of `fmi2Instantiate`'s `loggingOn`** — "the same state as if fmi2Instantiate had been called" —
//! so categories chosen later with `fmi2SetDebugLogging` must be chosen again.
//!
//! ## FMU state
//!
//! `fmi2GetFMUstate` boxes a snapshot: the model (`Clone`), the FMI state, the FMU time, start/stop
//! time, tolerance and the terminate flag, behind a key word (a magic made this model's by its type tag). `fmi2SetFMUstate` restores
//! all of it (an instance in *error* can so return to a saved state). A state of another instance
//! of the same FMU (same GUID) is accepted; a pointer without the tag is refused. The debug-logging
//! setting is not part of the state. The state belongs to the caller until `fmi2FreeFMUstate`.
//!
//! The serialised form is described in [`snapshot`]: magic `CFMU2ST\0`, format version 1, total
//! length, the instance's GUID, the layer's state, the model's payload, CRC-32. A truncated,
//! corrupt, foreign (other GUID), other-version or random buffer is rejected with a message
//! before the model sees it; `fmi2SerializeFMUstate` needs a buffer of at least
//! `fmi2SerializedFMUstateSize` bytes.
//!
//! ## Global state
//!
//! None that instances share: any number of instances, in any threads (`M: Send`). The only
//! process-wide items are immutable tables, the panic hook (installed once) and two thread-locals
//! used by it.

#![warn(missing_docs)]
#![warn(unsafe_op_in_unsafe_fn)]
#![warn(clippy::undocumented_unsafe_blocks)]

#[cfg(panic = "abort")]
compile_error!(
    "fmi-export needs panic = \"unwind\": with panic = \"abort\" a model panic would kill the importer's process"
);

pub mod abi;
/// The C ABI of FMI 3.0 ([`fmi3::abi`]), re-exported for [`export_fmi3!`].
pub mod abi3 {
    pub use fmi3::abi::*;
}
mod export3;
mod instance;
pub mod logger;
pub mod model;
mod panic;
pub mod raw;
pub mod snapshot;
pub mod state;
pub mod state_io;
pub mod uri;

pub use instance::{time_tolerance, TIME_RELATIVE_TOLERANCE};
pub use logger::{Logger, BUILTIN_LOG_CATEGORIES};
pub use model::{
    capabilities, log_categories, validate_variables, BaseType, Capabilities, Causality,
    EventUpdate, Fmi2Model, Initial, InstantiateArgs, LogCategory, Status, StepOutcome,
    Variability, VariableInfo,
};
pub use state::{Api, Func, Func3, Kind, State};

/// Exports a model as an FMI 2.0 FMU: expands into the 44 `extern "C"` functions of the common,
/// Model Exchange and Co-Simulation interfaces (`fmi2GetTypesPlatform` … `fmi2GetStringStatus`),
/// each forwarding to [`raw`]. The Model Exchange ones refuse unless the instance was created for
/// Model Exchange, which only a model with [`Fmi2Model::MODEL_EXCHANGE`] allows.
///
/// * `export_fmi2!(MyModel);` — with `#[no_mangle]`, for the model's `cdylib` (one per binary).
/// * `export_fmi2!(MyModel, mangled);` — the same functions without `#[no_mangle]`, e.g. inside a
///   `mod` of a test, so that several models can be exercised in one binary through the exact
///   C signatures.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        $crate::__export_fmi2_functions!([#[no_mangle]] $model);
    };
    ($model:ty, mangled) => {
        $crate::__export_fmi2_functions!([] $model);
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __export_fmi2_functions {
    ([$($attr:tt)*] $model:ty) => {
        /// `fmi2GetTypesPlatform`.
        $($attr)*
        #[allow(non_snake_case)]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const ::std::ffi::c_char {
            $crate::raw::get_types_platform()
        }

        /// `fmi2GetVersion`.
        $($attr)*
        #[allow(non_snake_case)]
        pub extern "C" fn fmi2GetVersion() -> *const ::std::ffi::c_char {
            $crate::raw::get_version()
        }

        /// `fmi2SetDebugLogging`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetDebugLogging(
            c: $crate::abi::fmi2Component,
            loggingOn: $crate::abi::fmi2Boolean,
            nCategories: usize,
            categories: *const $crate::abi::fmi2String,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::set_debug_logging::<$model>(c, loggingOn, nCategories, categories) }
        }

        /// `fmi2Instantiate`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2Instantiate(
            instanceName: $crate::abi::fmi2String,
            fmuType: $crate::abi::fmi2Type,
            fmuGUID: $crate::abi::fmi2String,
            fmuResourceLocation: $crate::abi::fmi2String,
            functions: *const $crate::abi::fmi2CallbackFunctions,
            visible: $crate::abi::fmi2Boolean,
            loggingOn: $crate::abi::fmi2Boolean,
        ) -> $crate::abi::fmi2Component {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe {
                $crate::raw::instantiate::<$model>(
                    instanceName,
                    fmuType,
                    fmuGUID,
                    fmuResourceLocation,
                    functions,
                    visible,
                    loggingOn,
                )
            }
        }

        /// `fmi2FreeInstance`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2FreeInstance(c: $crate::abi::fmi2Component) {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::free_instance::<$model>(c) }
        }

        /// `fmi2SetupExperiment`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetupExperiment(
            c: $crate::abi::fmi2Component,
            toleranceDefined: $crate::abi::fmi2Boolean,
            tolerance: $crate::abi::fmi2Real,
            startTime: $crate::abi::fmi2Real,
            stopTimeDefined: $crate::abi::fmi2Boolean,
            stopTime: $crate::abi::fmi2Real,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe {
                $crate::raw::setup_experiment::<$model>(
                    c,
                    toleranceDefined,
                    tolerance,
                    startTime,
                    stopTimeDefined,
                    stopTime,
                )
            }
        }

        /// `fmi2EnterInitializationMode`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2EnterInitializationMode(
            c: $crate::abi::fmi2Component,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::enter_initialization_mode::<$model>(c) }
        }

        /// `fmi2ExitInitializationMode`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2ExitInitializationMode(
            c: $crate::abi::fmi2Component,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::exit_initialization_mode::<$model>(c) }
        }

        /// `fmi2Terminate`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2Terminate(
            c: $crate::abi::fmi2Component,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::terminate::<$model>(c) }
        }

        /// `fmi2Reset`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2Reset(c: $crate::abi::fmi2Component) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::reset::<$model>(c) }
        }

        $crate::__export_fmi2_functions!(@getset [$($attr)*] $model,
            fmi2GetReal, get_real, *mut $crate::abi::fmi2Real;
            fmi2GetInteger, get_integer, *mut $crate::abi::fmi2Integer;
            fmi2GetBoolean, get_boolean, *mut $crate::abi::fmi2Boolean;
            fmi2GetString, get_string, *mut $crate::abi::fmi2String;
            fmi2SetReal, set_real, *const $crate::abi::fmi2Real;
            fmi2SetInteger, set_integer, *const $crate::abi::fmi2Integer;
            fmi2SetBoolean, set_boolean, *const $crate::abi::fmi2Boolean;
            fmi2SetString, set_string, *const $crate::abi::fmi2String;
        );

        /// `fmi2GetFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetFMUstate(
            c: $crate::abi::fmi2Component,
            FMUstate: *mut $crate::abi::fmi2FMUstate,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::get_fmu_state::<$model>(c, FMUstate) }
        }

        /// `fmi2SetFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetFMUstate(
            c: $crate::abi::fmi2Component,
            FMUstate: $crate::abi::fmi2FMUstate,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::set_fmu_state::<$model>(c, FMUstate) }
        }

        /// `fmi2FreeFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2FreeFMUstate(
            c: $crate::abi::fmi2Component,
            FMUstate: *mut $crate::abi::fmi2FMUstate,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::free_fmu_state::<$model>(c, FMUstate) }
        }

        /// `fmi2SerializedFMUstateSize`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
            c: $crate::abi::fmi2Component,
            FMUstate: $crate::abi::fmi2FMUstate,
            size: *mut usize,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::serialized_fmu_state_size::<$model>(c, FMUstate, size) }
        }

        /// `fmi2SerializeFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SerializeFMUstate(
            c: $crate::abi::fmi2Component,
            FMUstate: $crate::abi::fmi2FMUstate,
            serializedState: *mut $crate::abi::fmi2Byte,
            size: usize,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::serialize_fmu_state::<$model>(c, FMUstate, serializedState, size) }
        }

        /// `fmi2DeSerializeFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
            c: $crate::abi::fmi2Component,
            serializedState: *const $crate::abi::fmi2Byte,
            size: usize,
            FMUstate: *mut $crate::abi::fmi2FMUstate,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::deserialize_fmu_state::<$model>(c, serializedState, size, FMUstate) }
        }

        /// `fmi2GetDirectionalDerivative`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
            c: $crate::abi::fmi2Component,
            vUnknown_ref: *const $crate::abi::fmi2ValueReference,
            nUnknown: usize,
            vKnown_ref: *const $crate::abi::fmi2ValueReference,
            nKnown: usize,
            dvKnown: *const $crate::abi::fmi2Real,
            dvUnknown: *mut $crate::abi::fmi2Real,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe {
                $crate::raw::get_directional_derivative::<$model>(
                    c,
                    vUnknown_ref,
                    nUnknown,
                    vKnown_ref,
                    nKnown,
                    dvKnown,
                    dvUnknown,
                )
            }
        }

        /// `fmi2SetRealInputDerivatives`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
            c: $crate::abi::fmi2Component,
            vr: *const $crate::abi::fmi2ValueReference,
            nvr: usize,
            order: *const $crate::abi::fmi2Integer,
            value: *const $crate::abi::fmi2Real,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::set_real_input_derivatives::<$model>(c, vr, nvr, order, value) }
        }

        /// `fmi2GetRealOutputDerivatives`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
            c: $crate::abi::fmi2Component,
            vr: *const $crate::abi::fmi2ValueReference,
            nvr: usize,
            order: *const $crate::abi::fmi2Integer,
            value: *mut $crate::abi::fmi2Real,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::get_real_output_derivatives::<$model>(c, vr, nvr, order, value) }
        }

        /// `fmi2EnterEventMode` (Model Exchange).
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2EnterEventMode(
            c: $crate::abi::fmi2Component,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::enter_event_mode::<$model>(c) }
        }

        /// `fmi2NewDiscreteStates` (Model Exchange).
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2NewDiscreteStates(
            c: $crate::abi::fmi2Component,
            fmi2eventInfo: *mut $crate::abi::fmi2EventInfo,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::new_discrete_states::<$model>(c, fmi2eventInfo) }
        }

        /// `fmi2EnterContinuousTimeMode` (Model Exchange).
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(
            c: $crate::abi::fmi2Component,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::enter_continuous_time_mode::<$model>(c) }
        }

        /// `fmi2CompletedIntegratorStep` (Model Exchange).
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
            c: $crate::abi::fmi2Component,
            noSetFMUStatePriorToCurrentPoint: $crate::abi::fmi2Boolean,
            enterEventMode: *mut $crate::abi::fmi2Boolean,
            terminateSimulation: *mut $crate::abi::fmi2Boolean,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::completed_integrator_step::<$model>(c, noSetFMUStatePriorToCurrentPoint, enterEventMode, terminateSimulation) }
        }

        /// `fmi2SetTime` (Model Exchange).
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetTime(
            c: $crate::abi::fmi2Component,
            time: $crate::abi::fmi2Real,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::set_time::<$model>(c, time) }
        }

        /// `fmi2SetContinuousStates` (Model Exchange).
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetContinuousStates(
            c: $crate::abi::fmi2Component,
            x: *const $crate::abi::fmi2Real,
            nx: usize,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::set_continuous_states::<$model>(c, x, nx) }
        }

        /// `fmi2GetDerivatives` (Model Exchange).
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetDerivatives(
            c: $crate::abi::fmi2Component,
            derivatives: *mut $crate::abi::fmi2Real,
            nx: usize,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::get_derivatives::<$model>(c, derivatives, nx) }
        }

        /// `fmi2GetEventIndicators` (Model Exchange).
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetEventIndicators(
            c: $crate::abi::fmi2Component,
            eventIndicators: *mut $crate::abi::fmi2Real,
            ni: usize,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::get_event_indicators::<$model>(c, eventIndicators, ni) }
        }

        /// `fmi2GetContinuousStates` (Model Exchange).
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetContinuousStates(
            c: $crate::abi::fmi2Component,
            x: *mut $crate::abi::fmi2Real,
            nx: usize,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::get_continuous_states::<$model>(c, x, nx) }
        }

        /// `fmi2GetNominalsOfContinuousStates` (Model Exchange).
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
            c: $crate::abi::fmi2Component,
            x_nominal: *mut $crate::abi::fmi2Real,
            nx: usize,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::get_nominals_of_continuous_states::<$model>(c, x_nominal, nx) }
        }

        /// `fmi2DoStep`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2DoStep(
            c: $crate::abi::fmi2Component,
            currentCommunicationPoint: $crate::abi::fmi2Real,
            communicationStepSize: $crate::abi::fmi2Real,
            noSetFMUStatePriorToCurrentPoint: $crate::abi::fmi2Boolean,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe {
                $crate::raw::do_step::<$model>(
                    c,
                    currentCommunicationPoint,
                    communicationStepSize,
                    noSetFMUStatePriorToCurrentPoint,
                )
            }
        }

        /// `fmi2CancelStep`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2CancelStep(
            c: $crate::abi::fmi2Component,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::cancel_step::<$model>(c) }
        }

        $crate::__export_fmi2_functions!(@status [$($attr)*] $model,
            fmi2GetStatus, get_status, *mut $crate::abi::fmi2Status;
            fmi2GetRealStatus, get_real_status, *mut $crate::abi::fmi2Real;
            fmi2GetIntegerStatus, get_integer_status, *mut $crate::abi::fmi2Integer;
            fmi2GetBooleanStatus, get_boolean_status, *mut $crate::abi::fmi2Boolean;
            fmi2GetStringStatus, get_string_status, *mut $crate::abi::fmi2String;
        );
    };

    (@getset [$($attr:tt)*] $model:ty,) => {};
    (@getset [$($attr:tt)*] $model:ty, $name:ident, $raw:ident, $vty:ty; $($rest:tt)*) => {
        #[doc = concat!("`", stringify!($name), "`.")]
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn $name(
            c: $crate::abi::fmi2Component,
            vr: *const $crate::abi::fmi2ValueReference,
            nvr: usize,
            value: $vty,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::$raw::<$model>(c, vr, nvr, value) }
        }
        $crate::__export_fmi2_functions!(@getset [$($attr)*] $model, $($rest)*);
    };

    (@status [$($attr:tt)*] $model:ty,) => {};
    (@status [$($attr:tt)*] $model:ty, $name:ident, $raw:ident, $vty:ty; $($rest:tt)*) => {
        #[doc = concat!("`", stringify!($name), "`.")]
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        $($attr)*
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn $name(
            c: $crate::abi::fmi2Component,
            s: $crate::abi::fmi2StatusKind,
            value: $vty,
        ) -> $crate::abi::fmi2Status {
            // SAFETY: the importer upholds the FMI 2.0 contract; the callee checks what it can.
            unsafe { $crate::raw::$raw::<$model>(c, s, value) }
        }
        $crate::__export_fmi2_functions!(@status [$($attr)*] $model, $($rest)*);
    };
}
