//! FMU instances and the safe wrapper around every `fmi2*` and `fmi3*` call.
//!
//! One [`Instance`] type serves both FMI versions: each method calls the function of the
//! version its FMU speaks ([`crate::Fmu::fmi_version`]), so the master does not care. This
//! module creates and frees instances and holds the call wrappers ([`Instance::call`] for FMI
//! 2.0, [`Instance::call3`] for FMI 3.0: refuse after a fatal status, convert the status,
//! attach the log) and the lifecycle calls; the other calls are grouped by what they do:
//! `values` (Get/Set), `stepping` (DoStep, the FMI 2.0 status inquiries, derivatives) and
//! `fmu_state` (FMU states).
//!
//! Where FMI 3.0 differs:
//! - `fmi3InstantiateCoSimulation(name, instantiationToken, resourcePath, visible, loggingOn,
//!   eventModeUsed = false, earlyReturnAllowed = false, no required intermediate variables,
//!   instanceEnvironment, logMessage, intermediateUpdate = NULL)`;
//! - FMI 3.0 has no `fmi2SetupExperiment`: [`Instance::setup_experiment`] keeps tolerance,
//!   start and stop time, and [`Instance::enter_initialization_mode`] passes them to
//!   `fmi3EnterInitializationMode` (default: no tolerance, start 0, no stop time);
//! - Real, Integer, Boolean and String are FMI 3.0's Float64, Int32, Boolean (one byte) and
//!   String, with `nValues` the number of elements (the view's array elements gathered into
//!   whole arrays, `crate::view`);
//! - `fmi3DoStep`'s out-arguments are kept ([`Instance::last_step_outcome`]); an early return
//!   (which the importer does not allow) is an error;
//! - the FMI 2.0-only functions (`fmi2GetStatus` and the other status inquiries,
//!   `fmi2CancelStep`, `fmi2SetRealInputDerivatives`) are refused without a call.

use std::cell::Cell;
use std::ffi::CString;
use std::ptr::NonNull;
use std::sync::atomic::Ordering;
use std::sync::Arc;

use crate::error::{FmiError, ImportError};
use crate::ffi::{
    self, CallbackFunctions, Component, FmiString, RawApi, RawStatus, FMI2_CO_SIMULATION,
};
use crate::ffi3::{self, RawApi3};
use crate::fmu::{Api, Fmu};
use crate::logging::{self, LogCallback, LogEnv, LogRecord};
use fmi2::abi::fmi2_boolean as fmi_bool;
use fmi2::Status;

mod fmu_state;
mod stepping;
mod values;

pub use fmu_state::FmuState;
pub use stepping::StepOutcome;

/// The experiment [`Instance::setup_experiment`] keeps for `fmi3EnterInitializationMode`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Experiment {
    tolerance: Option<f64>,
    start_time: f64,
    stop_time: Option<f64>,
}

impl Experiment {
    const DEFAULT: Experiment = Experiment {
        tolerance: None,
        start_time: 0.0,
        stop_time: None,
    };
}

/// How many earlier log records an [`FmiError`] carries when the FMU logged nothing during the
/// failing call.
const FALLBACK_RECORDS: usize = 5;

/// Options of [`Fmu::instantiate_with`].
#[derive(Clone)]
pub struct InstanceOptions {
    /// `visible` argument of `fmi2Instantiate` / `fmi3InstantiateCoSimulation`.
    pub visible: bool,
    /// `loggingOn` argument of the instantiation. Records are collected either way; this only
    /// tells the FMU whether to send its debug messages.
    pub logging_on: bool,
    /// How many records [`Instance::log_records`] keeps (the oldest are dropped beyond it).
    pub max_log_records: usize,
    /// Called with every record as it arrives.
    pub log_callback: Option<LogCallback>,
    /// Also emit every record through the `log` crate (target `"fmu"`; OK → info,
    /// Warning/Discard → warn, Error/Fatal → error).
    pub forward_to_log_crate: bool,
}

impl Default for InstanceOptions {
    fn default() -> Self {
        InstanceOptions {
            visible: false,
            logging_on: false,
            max_log_records: 100_000,
            log_callback: None,
            forward_to_log_crate: true,
        }
    }
}

impl std::fmt::Debug for InstanceOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("InstanceOptions")
            .field("visible", &self.visible)
            .field("logging_on", &self.logging_on)
            .field("max_log_records", &self.max_log_records)
            .field("log_callback", &self.log_callback.is_some())
            .field("forward_to_log_crate", &self.forward_to_log_crate)
            .finish()
    }
}

impl Fmu {
    /// Instantiates the FMU for Co-Simulation: `fmi2Instantiate` with the description's GUID
    /// and the `file://` URI of `resources/`, or `fmi3InstantiateCoSimulation` with the
    /// `instantiationToken` and the plain path of `resources/` (trailing separator).
    pub fn instantiate(
        &self,
        instance_name: &str,
        visible: bool,
        logging_on: bool,
    ) -> Result<Instance, ImportError> {
        self.instantiate_with(
            instance_name,
            &InstanceOptions {
                visible,
                logging_on,
                ..InstanceOptions::default()
            },
        )
    }

    /// [`Fmu::instantiate`] with all options.
    pub fn instantiate_with(
        &self,
        instance_name: &str,
        options: &InstanceOptions,
    ) -> Result<Instance, ImportError> {
        let c_name = CString::new(instance_name).map_err(|_| ImportError::InvalidString {
            what: "instance name",
            value: instance_name.into(),
        })?;
        let c_guid = CString::new(self.guid()).map_err(|_| ImportError::InvalidString {
            what: "guid",
            value: self.guid().into(),
        })?;
        let location = match self.inner.api {
            Api::V2(_) => self.resources_uri(),
            Api::V3(_) => self.resource_path(),
        };
        let c_location = CString::new(location).map_err(|_| ImportError::InvalidString {
            what: "resource location",
            value: location.into(),
        })?;

        let once = self
            .model_description()
            .co_simulation
            .as_ref()
            .is_some_and(|c| c.can_be_instantiated_only_once_per_process);
        let live = &self.inner.live_instances;
        if once {
            if live
                .compare_exchange(0, 1, Ordering::AcqRel, Ordering::Acquire)
                .is_err()
            {
                return Err(ImportError::OnlyOneInstance {
                    model_identifier: self.model_identifier().into(),
                });
            }
        } else {
            live.fetch_add(1, Ordering::AcqRel);
        }

        let env = LogEnv::new(
            instance_name.into(),
            options.max_log_records,
            options.log_callback.clone(),
            options.forward_to_log_crate,
        );
        logging::register(&env);
        let (function, component, callbacks) = match &self.inner.api {
            Api::V2(api) => {
                let callbacks = Box::new(CallbackFunctions {
                    logger: Some(ffi::logger_shim()),
                    allocate_memory: Some(ffi::allocate_memory()),
                    free_memory: Some(ffi::free_memory()),
                    step_finished: None,
                    component_environment: env.as_env_ptr(),
                });
                // SAFETY: all strings are NUL-terminated and outlive the call; `callbacks` is
                // boxed (stable address) and kept alive by the Instance until after
                // fmi2FreeInstance, as FMI 2.0 requires; its environment is registered, so the
                // logger may be called at once.
                let component = unsafe {
                    (api.fmi2Instantiate)(
                        c_name.as_ptr(),
                        FMI2_CO_SIMULATION,
                        c_guid.as_ptr(),
                        c_location.as_ptr(),
                        &*callbacks,
                        fmi_bool(options.visible),
                        fmi_bool(options.logging_on),
                    )
                };
                ("fmi2Instantiate", component, Some(callbacks))
            }
            Api::V3(api) => {
                // SAFETY: all strings are NUL-terminated and outlive the call; no required
                // intermediate variables (NULL, 0); the environment is the registered
                // collector, which the Instance keeps registered until after
                // fmi3FreeInstance, so logMessage may be called at once; no intermediate
                // update callback (NULL).
                let component = unsafe {
                    (api.fmi3InstantiateCoSimulation)(
                        c_name.as_ptr(),
                        c_guid.as_ptr(),
                        c_location.as_ptr(),
                        fmi3::abi::fmi3_boolean(options.visible),
                        fmi3::abi::fmi3_boolean(options.logging_on),
                        ffi3::FMI3_FALSE,
                        ffi3::FMI3_FALSE,
                        std::ptr::null(),
                        0,
                        env.as_env_ptr(),
                        Some(ffi3::log_message()),
                        None,
                    )
                };
                ("fmi3InstantiateCoSimulation", component, None)
            }
        };
        match NonNull::new(component) {
            Some(component) => Ok(Instance {
                fmu: self.clone(),
                component,
                env,
                _callbacks: callbacks,
                fatal: Cell::new(false),
                experiment: Cell::new(Experiment::DEFAULT),
                last_step: Cell::new(None),
                plans: values::Plans::default(),
            }),
            None => {
                logging::deregister(&env);
                live.fetch_sub(1, Ordering::AcqRel);
                Err(ImportError::InstantiateFailed {
                    function,
                    instance_name: instance_name.into(),
                    log: env.records(),
                })
            }
        }
    }
}

/// One FMU instance (`fmi2Component` or `fmi3Instance`), freed with `fmi2FreeInstance` /
/// `fmi3FreeInstance` on drop.
///
/// Every method wraps one call of its FMU's version (see the module docs for how the FMI 2.0
/// names map to FMI 3.0): `Ok(status)` for OK, Warning and (FMI 2.0) Pending, `Err(FmiError)`
/// for Discard, Error, Fatal or a status value outside the enum. After Fatal no further call is
/// made (the standard forbids it): methods return an error without calling, and drop does not
/// free the instance (it is leaked).
///
/// `Instance` is `Send` but not `Sync`: it may be moved to another thread, and the methods take
/// `&self`, but one instance is never used from two threads at once (FMI 2.0 does not allow
/// concurrent calls on one instance, nor does FMI 3.0). Different instances may run in
/// different threads, unless the FMU itself is not thread-safe across instances.
pub struct Instance {
    fmu: Fmu,
    component: NonNull<std::ffi::c_void>,
    env: Arc<LogEnv>,
    /// FMI 2.0: must stay valid until fmi2FreeInstance returns (dropped after Drop::drop).
    _callbacks: Option<Box<CallbackFunctions>>,
    fatal: Cell<bool>,
    /// FMI 3.0: what `setup_experiment` kept for `fmi3EnterInitializationMode`.
    experiment: Cell<Experiment>,
    /// FMI 3.0: the out-arguments of the last `fmi3DoStep`.
    last_step: Cell<Option<StepOutcome>>,
    /// FMI 3.0 with arrays: the gather plans of the value-reference lists asked recently.
    plans: values::Plans,
}

// SAFETY: the component pointer is owned by this Instance only; FMI 2.0 and FMI 3.0 allow an
// instance to be called from any thread as long as calls are not concurrent, which `!Sync`
// guarantees (every call goes through `&self` of a value only one thread can reach). The log
// environment is thread-safe (Arc + Mutex), the callbacks struct is immutable.
unsafe impl Send for Instance {}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name())
            .field("model_identifier", &self.fmu.model_identifier())
            .finish_non_exhaustive()
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if !self.fatal.get() {
            match &self.fmu.inner.api {
                // SAFETY: the component came from fmi2Instantiate of this library, is freed
                // exactly once, and no FmuState can outlive `self` (they borrow it).
                Api::V2(api) => unsafe { (api.fmi2FreeInstance)(self.component.as_ptr()) },
                // SAFETY: as above, for fmi3InstantiateCoSimulation and fmi3FreeInstance.
                Api::V3(api) => unsafe { (api.fmi3FreeInstance)(self.component.as_ptr()) },
            }
        }
        logging::deregister(&self.env);
        self.fmu.inner.live_instances.fetch_sub(1, Ordering::AcqRel);
    }
}

impl Instance {
    /// The instance name given to the instantiation.
    pub fn name(&self) -> &str {
        &self.env.instance_name
    }

    /// The FMU this is an instance of.
    pub fn fmu(&self) -> &Fmu {
        &self.fmu
    }

    /// The raw `fmi2Component` / `fmi3Instance`, for [`Fmu::raw`] / [`Fmu::raw3`] calls in
    /// misuse tests. Freeing it or using it after the instance is dropped is undefined
    /// behaviour.
    pub fn component(&self) -> Component {
        self.component.as_ptr()
    }

    /// Whether a call returned Fatal.
    pub fn is_fatal(&self) -> bool {
        self.fatal.get()
    }

    /// A copy of every log record received and still held.
    pub fn log_records(&self) -> Vec<LogRecord> {
        self.env.records()
    }

    /// The held log records, emptying the buffer.
    pub fn take_log_records(&self) -> Vec<LogRecord> {
        self.env.take()
    }

    /// How many records were dropped because of [`InstanceOptions::max_log_records`].
    pub fn log_records_dropped(&self) -> u64 {
        self.env.dropped()
    }

    /// The FMI 3.0 table, when this is an FMI 3.0 instance.
    fn api3(&self) -> Option<&RawApi3> {
        match &self.fmu.inner.api {
            Api::V3(api) => Some(api),
            Api::V2(_) => None,
        }
    }

    fn error(
        &self,
        function: &'static str,
        status: Status,
        detail: Option<String>,
        mark: u64,
    ) -> FmiError {
        FmiError {
            function,
            status,
            instance_name: self.name().into(),
            detail,
            log: self.env.since(mark, FALLBACK_RECORDS),
        }
    }

    /// An error for a call that was not made.
    fn refuse(&self, function: &'static str, why: impl Into<String>) -> FmiError {
        FmiError {
            function,
            status: Status::Error,
            instance_name: self.name().into(),
            detail: Some(format!("not called: {}", why.into())),
            log: Vec::new(),
        }
    }

    /// The common case of [`Self::call`] for the hot wrappers (`fmi2SetReal`, `fmi2GetReal`,
    /// `fmi2DoStep`), small enough to be inlined into the master's loop: an FMI 2.0 instance
    /// that has not returned Fatal makes the call, `fmi2OK` without conversion. `None` (nothing
    /// called) for anything else, which the wrapper's general path refuses or dispatches
    /// exactly as before. The error is boxed: a result of two words comes back in registers,
    /// where `Result<Status, FmiError>` is copied through memory at every call site.
    #[inline(always)]
    pub(crate) fn try_call2(
        &self,
        function: &'static str,
        f: impl FnOnce(&RawApi, Component) -> RawStatus,
    ) -> Option<Result<Status, Box<FmiError>>> {
        let Api::V2(api) = &self.fmu.inner.api else {
            return None;
        };
        if self.fatal.get() {
            return None;
        }
        let mark = self.env.total();
        let raw = f(api, self.component());
        if raw == 0 {
            return Some(Ok(Status::Ok));
        }
        Some(self.status_of_boxed(function, raw, mark))
    }

    /// [`Self::status_of`] of a status other than `fmi2OK`, its error boxed (out of line).
    #[cold]
    #[inline(never)]
    fn status_of_boxed(
        &self,
        function: &'static str,
        raw: RawStatus,
        mark: u64,
    ) -> Result<Status, Box<FmiError>> {
        self.status_of(function, raw, Status::from_raw(raw), mark)
            .map_err(Box::new)
    }

    /// Makes one FMI 2.0 call: refuses after a fatal error (and on an FMI 3.0 instance, which
    /// has no such function), converts the status, attaches the log.
    fn call(
        &self,
        function: &'static str,
        f: impl FnOnce(&RawApi, Component) -> RawStatus,
    ) -> Result<Status, FmiError> {
        let api = match &self.fmu.inner.api {
            Api::V2(api) => api,
            Api::V3(_) => return Err(self.refuse(
                function,
                "an FMI 2.0 function, and this is an FMI 3.0 instance (FMI 3.0 has no counterpart)",
            )),
        };
        if self.fatal.get() {
            return Err(self.refuse(function, "the instance returned fmi2Fatal earlier"));
        }
        let mark = self.env.total();
        let raw = f(api, self.component());
        // fmi2OK, the common case, without the conversion and the error's construction.
        if raw == 0 {
            return Ok(Status::Ok);
        }
        self.status_of(function, raw, Status::from_raw(raw), mark)
    }

    /// Makes one FMI 3.0 call (on an FMI 3.0 instance: the callers check), as [`Self::call`].
    fn call3(
        &self,
        function: &'static str,
        api: &RawApi3,
        f: impl FnOnce(&RawApi3, Component) -> RawStatus,
    ) -> Result<Status, FmiError> {
        if self.fatal.get() {
            return Err(self.refuse(function, "the instance returned fmi3Fatal earlier"));
        }
        let mark = self.env.total();
        let raw = f(api, self.component());
        if raw == 0 {
            return Ok(Status::Ok);
        }
        // fmi3Status has no Pending: 0 (OK) … 4 (Fatal).
        let status = (0..=4)
            .contains(&raw)
            .then(|| Status::from_raw(raw))
            .flatten();
        self.status_of(function, raw, status, mark)
    }

    #[cold]
    #[inline(never)]
    fn status_of(
        &self,
        function: &'static str,
        raw: RawStatus,
        status: Option<Status>,
        mark: u64,
    ) -> Result<Status, FmiError> {
        match status {
            Some(s) if s.is_success() => Ok(s),
            Some(s) => {
                if s == Status::Fatal {
                    self.fatal.set(true);
                }
                Err(self.error(function, s, None, mark))
            }
            None => Err(self.error(
                function,
                Status::Error,
                Some(format!("invalid status value {raw}")),
                mark,
            )),
        }
    }

    #[inline(always)]
    fn check_len(&self, function: &'static str, vrs: usize, values: usize) -> Result<(), FmiError> {
        if vrs == values {
            Ok(())
        } else {
            Err(self.refuse_len(function, vrs, values))
        }
    }

    #[cold]
    #[inline(never)]
    fn refuse_len(&self, function: &'static str, vrs: usize, values: usize) -> FmiError {
        self.refuse(
            function,
            format!("{vrs} value references but {values} values"),
        )
    }

    /// `fmi2SetDebugLogging` / `fmi3SetDebugLogging(loggingOn, categories)` (no categories:
    /// all of them).
    pub fn set_debug_logging(
        &self,
        logging_on: bool,
        categories: &[&str],
    ) -> Result<Status, FmiError> {
        let function = if self.api3().is_some() {
            "fmi3SetDebugLogging"
        } else {
            "fmi2SetDebugLogging"
        };
        let owned = categories
            .iter()
            .map(|c| CString::new(*c))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| self.refuse(function, "a category contains a NUL byte"))?;
        let ptrs: Vec<FmiString> = owned.iter().map(|c| c.as_ptr()).collect();
        if let Some(api) = self.api3() {
            return self.call3("fmi3SetDebugLogging", api, |api, c| {
                // SAFETY: `ptrs` holds `len` valid C strings that outlive the call.
                unsafe {
                    (api.fmi3SetDebugLogging)(
                        c,
                        fmi3::abi::fmi3_boolean(logging_on),
                        ptrs.len(),
                        ptrs.as_ptr(),
                    )
                }
            });
        }
        self.call("fmi2SetDebugLogging", |api, c| {
            // SAFETY: `ptrs` holds `len` valid C strings that outlive the call.
            unsafe { (api.fmi2SetDebugLogging)(c, fmi_bool(logging_on), ptrs.len(), ptrs.as_ptr()) }
        })
    }

    /// `fmi2SetupExperiment(toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime)`.
    ///
    /// FMI 3.0 has no such function: the values are kept (no call is made, `Ok(Status::Ok)`)
    /// and passed by the next [`Instance::enter_initialization_mode`] to
    /// `fmi3EnterInitializationMode`, which carries the experiment.
    pub fn setup_experiment(
        &self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<Status, FmiError> {
        if self.api3().is_some() {
            if self.fatal.get() {
                return Err(self.refuse(
                    "fmi3EnterInitializationMode",
                    "the instance returned fmi3Fatal earlier",
                ));
            }
            self.experiment.set(Experiment {
                tolerance,
                start_time,
                stop_time,
            });
            return Ok(Status::Ok);
        }
        self.call("fmi2SetupExperiment", |api, c| {
            // SAFETY: scalar arguments only; `c` is this live instance.
            unsafe {
                (api.fmi2SetupExperiment)(
                    c,
                    fmi_bool(tolerance.is_some()),
                    tolerance.unwrap_or(0.0),
                    start_time,
                    fmi_bool(stop_time.is_some()),
                    stop_time.unwrap_or(0.0),
                )
            }
        })
    }

    /// `fmi2EnterInitializationMode`, or `fmi3EnterInitializationMode(toleranceDefined,
    /// tolerance, startTime, stopTimeDefined, stopTime)` with what
    /// [`Instance::setup_experiment`] kept (default: no tolerance, start 0, no stop time).
    pub fn enter_initialization_mode(&self) -> Result<Status, FmiError> {
        if let Some(api) = self.api3() {
            let e = self.experiment.get();
            return self.call3("fmi3EnterInitializationMode", api, |api, c| {
                // SAFETY: scalar arguments only; `c` is this live instance.
                unsafe {
                    (api.fmi3EnterInitializationMode)(
                        c,
                        fmi3::abi::fmi3_boolean(e.tolerance.is_some()),
                        e.tolerance.unwrap_or(0.0),
                        e.start_time,
                        fmi3::abi::fmi3_boolean(e.stop_time.is_some()),
                        e.stop_time.unwrap_or(0.0),
                    )
                }
            });
        }
        self.call("fmi2EnterInitializationMode", |api, c| {
            // SAFETY: `c` is this live instance.
            unsafe { (api.fmi2EnterInitializationMode)(c) }
        })
    }

    /// `fmi2ExitInitializationMode` / `fmi3ExitInitializationMode`.
    pub fn exit_initialization_mode(&self) -> Result<Status, FmiError> {
        if let Some(api) = self.api3() {
            return self.call3("fmi3ExitInitializationMode", api, |api, c| {
                // SAFETY: `c` is this live instance.
                unsafe { (api.fmi3ExitInitializationMode)(c) }
            });
        }
        self.call("fmi2ExitInitializationMode", |api, c| {
            // SAFETY: `c` is this live instance.
            unsafe { (api.fmi2ExitInitializationMode)(c) }
        })
    }

    /// `fmi2Terminate` / `fmi3Terminate`.
    pub fn terminate(&self) -> Result<Status, FmiError> {
        if let Some(api) = self.api3() {
            return self.call3("fmi3Terminate", api, |api, c| {
                // SAFETY: `c` is this live instance.
                unsafe { (api.fmi3Terminate)(c) }
            });
        }
        self.call("fmi2Terminate", |api, c| {
            // SAFETY: `c` is this live instance.
            unsafe { (api.fmi2Terminate)(c) }
        })
    }

    /// `fmi2Reset` / `fmi3Reset` (FMI 3.0: the kept experiment is forgotten too).
    pub fn reset(&self) -> Result<Status, FmiError> {
        if let Some(api) = self.api3() {
            self.experiment.set(Experiment::DEFAULT);
            self.last_step.set(None);
            return self.call3("fmi3Reset", api, |api, c| {
                // SAFETY: `c` is this live instance.
                unsafe { (api.fmi3Reset)(c) }
            });
        }
        self.call("fmi2Reset", |api, c| {
            // SAFETY: `c` is this live instance.
            unsafe { (api.fmi2Reset)(c) }
        })
    }
}
