//! FMU instances and the safe wrapper around every `fmi2*` call.
//!
//! This module creates and frees instances and holds the one call wrapper ([`Instance::call`]:
//! refuse after `fmi2Fatal`, convert the status, attach the log) and the lifecycle calls; the
//! other calls are grouped by what they do: `values` (`fmi2Get*`/`fmi2Set*`), `stepping`
//! (`fmi2DoStep`, the status inquiries, derivatives) and `fmu_state` (FMU states).

use std::cell::Cell;
use std::ffi::CString;
use std::ptr::NonNull;
use std::sync::atomic::Ordering;
use std::sync::Arc;

use crate::error::{FmiError, ImportError};
use crate::ffi::{
    self, CallbackFunctions, Component, FmiString, RawApi, RawStatus, FMI2_CO_SIMULATION,
};
use crate::fmu::Fmu;
use crate::logging::{self, LogCallback, LogEnv, LogRecord};
use fmi2::abi::fmi2_boolean as fmi_bool;
use fmi2::Status;

mod fmu_state;
mod stepping;
mod values;

pub use fmu_state::FmuState;

/// How many earlier log records an [`FmiError`] carries when the FMU logged nothing during the
/// failing call.
const FALLBACK_RECORDS: usize = 5;

/// Options of [`Fmu::instantiate_with`].
#[derive(Clone)]
pub struct InstanceOptions {
    /// `visible` argument of `fmi2Instantiate`.
    pub visible: bool,
    /// `loggingOn` argument of `fmi2Instantiate`. Records are collected either way; this only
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
    /// Instantiates the FMU for Co-Simulation (`fmi2Instantiate` with the description's GUID
    /// and the `file://` URI of `resources/`).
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
        let c_uri = CString::new(self.resources_uri()).map_err(|_| ImportError::InvalidString {
            what: "resource location",
            value: self.resources_uri().into(),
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
        let callbacks = Box::new(CallbackFunctions {
            logger: Some(ffi::logger_shim()),
            allocate_memory: Some(ffi::allocate_memory()),
            free_memory: Some(ffi::free_memory()),
            step_finished: None,
            component_environment: env.as_env_ptr(),
        });
        // SAFETY: all strings are NUL-terminated and outlive the call; `callbacks` is boxed
        // (stable address) and kept alive by the Instance until after fmi2FreeInstance, as FMI
        // 2.0 requires; its environment is registered, so the logger may be called at once.
        let component = unsafe {
            (self.inner.api.fmi2Instantiate)(
                c_name.as_ptr(),
                FMI2_CO_SIMULATION,
                c_guid.as_ptr(),
                c_uri.as_ptr(),
                &*callbacks,
                fmi_bool(options.visible),
                fmi_bool(options.logging_on),
            )
        };
        match NonNull::new(component) {
            Some(component) => Ok(Instance {
                fmu: self.clone(),
                component,
                env,
                _callbacks: callbacks,
                fatal: Cell::new(false),
            }),
            None => {
                logging::deregister(&env);
                live.fetch_sub(1, Ordering::AcqRel);
                Err(ImportError::InstantiateFailed {
                    instance_name: instance_name.into(),
                    log: env.records(),
                })
            }
        }
    }
}

/// One FMU instance (`fmi2Component`), freed with `fmi2FreeInstance` on drop.
///
/// Every method wraps one `fmi2*` call: `Ok(status)` for `fmi2OK`, `fmi2Warning` and
/// `fmi2Pending`, `Err(FmiError)` for `fmi2Discard`, `fmi2Error`, `fmi2Fatal` or a status
/// value outside the enum. After `fmi2Fatal` no further call is made (the standard forbids
/// it): methods return an error without calling, and drop does not call `fmi2FreeInstance`
/// (the instance is leaked).
///
/// `Instance` is `Send` but not `Sync`: it may be moved to another thread, and the methods take
/// `&self`, but one instance is never used from two threads at once (FMI 2.0 does not allow
/// concurrent calls on one instance). Different instances may run in different threads, unless
/// the FMU itself is not thread-safe across instances.
pub struct Instance {
    fmu: Fmu,
    component: NonNull<std::ffi::c_void>,
    env: Arc<LogEnv>,
    /// Must stay valid until fmi2FreeInstance returns (dropped after Drop::drop).
    _callbacks: Box<CallbackFunctions>,
    fatal: Cell<bool>,
}

// SAFETY: the component pointer is owned by this Instance only; FMI 2.0 allows an instance to be
// called from any thread as long as calls are not concurrent, which `!Sync` guarantees (every
// call goes through `&self` of a value only one thread can reach). The log environment is
// thread-safe (Arc + Mutex), the callbacks struct is immutable.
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
            // SAFETY: the component came from fmi2Instantiate of this library, is freed exactly
            // once, and no FmuState can outlive `self` (they borrow it).
            unsafe { (self.fmu.inner.api.fmi2FreeInstance)(self.component.as_ptr()) };
        }
        logging::deregister(&self.env);
        self.fmu.inner.live_instances.fetch_sub(1, Ordering::AcqRel);
    }
}

impl Instance {
    /// The instance name given to `fmi2Instantiate`.
    pub fn name(&self) -> &str {
        &self.env.instance_name
    }

    /// The FMU this is an instance of.
    pub fn fmu(&self) -> &Fmu {
        &self.fmu
    }

    /// The raw `fmi2Component`, for [`Fmu::raw`] calls in misuse tests. Freeing it or using it
    /// after the instance is dropped is undefined behaviour.
    pub fn component(&self) -> Component {
        self.component.as_ptr()
    }

    /// Whether a call returned `fmi2Fatal`.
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

    fn api(&self) -> &RawApi {
        &self.fmu.inner.api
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

    /// Makes one call: refuses after a fatal error, converts the status, attaches the log.
    fn call(
        &self,
        function: &'static str,
        f: impl FnOnce(&RawApi, Component) -> RawStatus,
    ) -> Result<Status, FmiError> {
        if self.fatal.get() {
            return Err(self.refuse(function, "the instance returned fmi2Fatal earlier"));
        }
        let mark = self.env.total();
        let raw = f(self.api(), self.component());
        match Status::from_raw(raw) {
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
                Some(format!("invalid fmi2Status value {raw}")),
                mark,
            )),
        }
    }

    fn check_len(&self, function: &'static str, vrs: usize, values: usize) -> Result<(), FmiError> {
        if vrs == values {
            Ok(())
        } else {
            Err(self.refuse(
                function,
                format!("{vrs} value references but {values} values"),
            ))
        }
    }

    /// `fmi2SetDebugLogging(loggingOn, categories)` (no categories: all of them).
    pub fn set_debug_logging(
        &self,
        logging_on: bool,
        categories: &[&str],
    ) -> Result<Status, FmiError> {
        let owned = categories
            .iter()
            .map(|c| CString::new(*c))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| self.refuse("fmi2SetDebugLogging", "a category contains a NUL byte"))?;
        let ptrs: Vec<FmiString> = owned.iter().map(|c| c.as_ptr()).collect();
        self.call("fmi2SetDebugLogging", |api, c| {
            // SAFETY: `ptrs` holds `len` valid C strings that outlive the call.
            unsafe { (api.fmi2SetDebugLogging)(c, fmi_bool(logging_on), ptrs.len(), ptrs.as_ptr()) }
        })
    }

    /// `fmi2SetupExperiment(toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime)`.
    pub fn setup_experiment(
        &self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<Status, FmiError> {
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

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&self) -> Result<Status, FmiError> {
        self.call("fmi2EnterInitializationMode", |api, c| {
            // SAFETY: `c` is this live instance.
            unsafe { (api.fmi2EnterInitializationMode)(c) }
        })
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&self) -> Result<Status, FmiError> {
        self.call("fmi2ExitInitializationMode", |api, c| {
            // SAFETY: `c` is this live instance.
            unsafe { (api.fmi2ExitInitializationMode)(c) }
        })
    }

    /// `fmi2Terminate`.
    pub fn terminate(&self) -> Result<Status, FmiError> {
        self.call("fmi2Terminate", |api, c| {
            // SAFETY: `c` is this live instance.
            unsafe { (api.fmi2Terminate)(c) }
        })
    }

    /// `fmi2Reset`.
    pub fn reset(&self) -> Result<Status, FmiError> {
        self.call("fmi2Reset", |api, c| {
            // SAFETY: `c` is this live instance.
            unsafe { (api.fmi2Reset)(c) }
        })
    }
}
