//! Test harness: the 34 FMI functions as a table of C function pointers ([`Api`]), filled either
//! from the `export_fmi2!` expansion linked into the test binary or from the example cdylib
//! loaded with `dlopen`, and an [`Fmu`] wrapper that owns one instance with a capturing logger.
//! Every test in the suite takes an `&Api`, so both binaries run the same suite.

#![allow(dead_code, clippy::missing_safety_doc)]

pub mod dahlquist;

pub mod faults;
pub mod fmu_state;
pub mod instantiate;
pub mod lifecycle;
pub mod logging;
pub mod misuse;
pub mod state_table;

use std::ffi::{c_char, c_int, CStr, CString};
use std::ptr;

pub use fmi_export::abi::*;
pub use fmu_test_support::{LogCapture, LogRecord};

pub use dahlquist::*;

/// The FMI 2.0 functions of one FMU binary.
#[derive(Clone, Copy)]
pub struct Api {
    pub get_types_platform: unsafe extern "C" fn() -> *const c_char,
    pub get_version: unsafe extern "C" fn() -> *const c_char,
    pub set_debug_logging:
        unsafe extern "C" fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status,
    pub instantiate: unsafe extern "C" fn(
        fmi2String,
        fmi2Type,
        fmi2String,
        fmi2String,
        *const fmi2CallbackFunctions,
        fmi2Boolean,
        fmi2Boolean,
    ) -> fmi2Component,
    pub free_instance: unsafe extern "C" fn(fmi2Component),
    pub setup_experiment:
        unsafe extern "C" fn(fmi2Component, fmi2Boolean, f64, f64, fmi2Boolean, f64) -> fmi2Status,
    pub enter_initialization_mode: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub exit_initialization_mode: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub terminate: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub reset: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub get_real: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut f64) -> fmi2Status,
    pub get_integer: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut i32) -> fmi2Status,
    pub get_boolean: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut i32) -> fmi2Status,
    pub get_string:
        unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut fmi2String) -> fmi2Status,
    pub set_real: unsafe extern "C" fn(fmi2Component, *const u32, usize, *const f64) -> fmi2Status,
    pub set_integer:
        unsafe extern "C" fn(fmi2Component, *const u32, usize, *const i32) -> fmi2Status,
    pub set_boolean:
        unsafe extern "C" fn(fmi2Component, *const u32, usize, *const i32) -> fmi2Status,
    pub set_string:
        unsafe extern "C" fn(fmi2Component, *const u32, usize, *const fmi2String) -> fmi2Status,
    pub get_fmu_state: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
    pub set_fmu_state: unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status,
    pub free_fmu_state: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
    pub serialized_fmu_state_size:
        unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status,
    pub serialize_fmu_state:
        unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status,
    pub deserialize_fmu_state: unsafe extern "C" fn(
        fmi2Component,
        *const fmi2Byte,
        usize,
        *mut fmi2FMUstate,
    ) -> fmi2Status,
    pub get_directional_derivative: unsafe extern "C" fn(
        fmi2Component,
        *const u32,
        usize,
        *const u32,
        usize,
        *const f64,
        *mut f64,
    ) -> fmi2Status,
    pub set_real_input_derivatives: unsafe extern "C" fn(
        fmi2Component,
        *const u32,
        usize,
        *const i32,
        *const f64,
    ) -> fmi2Status,
    pub get_real_output_derivatives:
        unsafe extern "C" fn(fmi2Component, *const u32, usize, *const i32, *mut f64) -> fmi2Status,
    pub do_step: unsafe extern "C" fn(fmi2Component, f64, f64, fmi2Boolean) -> fmi2Status,
    pub cancel_step: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub get_status: unsafe extern "C" fn(fmi2Component, c_int, *mut fmi2Status) -> fmi2Status,
    pub get_real_status: unsafe extern "C" fn(fmi2Component, c_int, *mut f64) -> fmi2Status,
    pub get_integer_status: unsafe extern "C" fn(fmi2Component, c_int, *mut i32) -> fmi2Status,
    pub get_boolean_status: unsafe extern "C" fn(fmi2Component, c_int, *mut i32) -> fmi2Status,
    pub get_string_status:
        unsafe extern "C" fn(fmi2Component, c_int, *mut fmi2String) -> fmi2Status,
}

/// Builds an [`Api`] from the functions of `export_fmi2!` at the given module path.
#[macro_export]
macro_rules! api_from {
    ($($p:ident)::+) => {
        $crate::common::Api {
            get_types_platform: $($p::)+fmi2GetTypesPlatform,
            get_version: $($p::)+fmi2GetVersion,
            set_debug_logging: $($p::)+fmi2SetDebugLogging,
            instantiate: $($p::)+fmi2Instantiate,
            free_instance: $($p::)+fmi2FreeInstance,
            setup_experiment: $($p::)+fmi2SetupExperiment,
            enter_initialization_mode: $($p::)+fmi2EnterInitializationMode,
            exit_initialization_mode: $($p::)+fmi2ExitInitializationMode,
            terminate: $($p::)+fmi2Terminate,
            reset: $($p::)+fmi2Reset,
            get_real: $($p::)+fmi2GetReal,
            get_integer: $($p::)+fmi2GetInteger,
            get_boolean: $($p::)+fmi2GetBoolean,
            get_string: $($p::)+fmi2GetString,
            set_real: $($p::)+fmi2SetReal,
            set_integer: $($p::)+fmi2SetInteger,
            set_boolean: $($p::)+fmi2SetBoolean,
            set_string: $($p::)+fmi2SetString,
            get_fmu_state: $($p::)+fmi2GetFMUstate,
            set_fmu_state: $($p::)+fmi2SetFMUstate,
            free_fmu_state: $($p::)+fmi2FreeFMUstate,
            serialized_fmu_state_size: $($p::)+fmi2SerializedFMUstateSize,
            serialize_fmu_state: $($p::)+fmi2SerializeFMUstate,
            deserialize_fmu_state: $($p::)+fmi2DeSerializeFMUstate,
            get_directional_derivative: $($p::)+fmi2GetDirectionalDerivative,
            set_real_input_derivatives: $($p::)+fmi2SetRealInputDerivatives,
            get_real_output_derivatives: $($p::)+fmi2GetRealOutputDerivatives,
            do_step: $($p::)+fmi2DoStep,
            cancel_step: $($p::)+fmi2CancelStep,
            get_status: $($p::)+fmi2GetStatus,
            get_real_status: $($p::)+fmi2GetRealStatus,
            get_integer_status: $($p::)+fmi2GetIntegerStatus,
            get_boolean_status: $($p::)+fmi2GetBooleanStatus,
            get_string_status: $($p::)+fmi2GetStringStatus,
        }
    };
}

/// Every test of the suite, as `#[test]` functions calling `common::<module>::<test>(&$api)`.
#[macro_export]
macro_rules! suite_tests {
    ($api:expr) => {
        $crate::suite_tests!(@list $api;
            lifecycle::normal_run,
            lifecycle::setup_experiment_missing_gives_warning,
            lifecycle::exit_initialization_failure_is_error,
            lifecycle::two_instances_are_independent,
            lifecycle::instances_in_threads,
            state_table::allowed_call_table,
            state_table::illegal_call_moves_to_error_and_reset_recovers,
            state_table::fatal_allows_only_free,
            misuse::null_component,
            misuse::foreign_component_pointers,
            misuse::null_arrays,
            misuse::zero_length_arrays_may_be_null,
            misuse::set_string_null_and_invalid_utf8,
            misuse::bad_value_references,
            misuse::set_permissions_follow_the_standard,
            misuse::set_is_all_or_nothing,
            misuse::model_rejects_bad_values,
            misuse::step_arguments,
            misuse::communication_point_mismatch,
            misuse::stop_time_enforced,
            misuse::setup_experiment_arguments,
            misuse::status_queries,
            misuse::unsupported_derivatives,
            misuse::overlapping_arrays,
            misuse::get_string_lifetime,
            misuse::boolean_nonzero_is_true,
            logging::logging_off_only_errors,
            logging::logging_on_everything_and_percent_safe,
            logging::categories,
            logging::odd_model_messages,
            logging::null_logger_tolerated,
            logging::reset_restores_instantiation_logging,
            fmu_state::get_set_reproduces_bitwise,
            fmu_state::state_from_another_instance,
            fmu_state::get_state_reuses_pointer,
            fmu_state::serialize_roundtrip_bitwise,
            fmu_state::serialize_buffer_too_small,
            fmu_state::corrupt_truncated_random_buffers_rejected,
            fmu_state::foreign_guid_and_version_rejected,
            fmu_state::foreign_state_pointers_rejected,
            fmu_state::restore_recovers_from_error,
            fmu_state::reset_equals_fresh_instance,
            faults::panic_in_do_step_is_fatal,
            faults::panic_in_get_real_is_fatal,
            faults::panic_in_drop_on_free_is_contained,
            faults::discard_goes_to_step_failed,
            faults::terminate_request,
            faults::warning_error_fatal_outcomes,
            instantiate::failure_modes,
            instantiate::resource_location_decoding,
        );
    };
    (@list $api:expr; $($module:ident :: $test:ident),* $(,)?) => {
        $(
            #[test]
            fn $test() {
                common::$module::$test(&$api)
            }
        )*
    };
}

/// One FMU instance with a capturing logger; freed on drop.
pub struct Fmu {
    pub api: Api,
    pub c: fmi2Component,
    pub log: Box<LogCapture>,
    pub callbacks: Box<fmi2CallbackFunctions>,
}

pub fn callbacks_for(log: &LogCapture) -> Box<fmi2CallbackFunctions> {
    Box::new(fmi2CallbackFunctions {
        logger: Some(fmu_test_support::logger()),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: log.env(),
    })
}

pub fn cstring(s: &str) -> CString {
    CString::new(s).unwrap()
}

impl Fmu {
    /// Instantiates with full control; `Err` carries the log when NULL came back.
    pub fn try_with(
        api: &Api,
        name: Option<&str>,
        fmu_type: fmi2Type,
        guid: Option<&str>,
        resource: Option<&str>,
        logging_on: bool,
    ) -> Result<Fmu, Box<LogCapture>> {
        let log = LogCapture::new();
        let callbacks = callbacks_for(&log);
        let name = name.map(cstring);
        let guid = guid.map(cstring);
        let resource = resource.map(cstring);
        let opt = |s: &Option<CString>| s.as_ref().map_or(ptr::null(), |s| s.as_ptr());
        // SAFETY: valid strings or NULL, a valid callback struct that outlives the instance.
        let c = unsafe {
            (api.instantiate)(
                opt(&name),
                fmu_type,
                opt(&guid),
                opt(&resource),
                &*callbacks,
                fmi2False,
                i32::from(logging_on),
            )
        };
        if c.is_null() {
            Err(log)
        } else {
            Ok(Fmu {
                api: *api,
                c,
                log,
                callbacks,
            })
        }
    }

    /// A fresh instance named "dq", logging off.
    pub fn new(api: &Api) -> Fmu {
        Self::named(api, "dq", false)
    }

    pub fn named(api: &Api, name: &str, logging_on: bool) -> Fmu {
        match Self::try_with(
            api,
            Some(name),
            fmi2CoSimulation,
            Some(GUID),
            None,
            logging_on,
        ) {
            Ok(f) => f,
            Err(log) => panic!("instantiate failed: {:?}", log.messages()),
        }
    }

    /// Instantiated, set up at t = 0 without stop time, initialised: *stepComplete*.
    pub fn ready(api: &Api) -> Fmu {
        let f = Self::new(api);
        f.init();
        f
    }

    pub fn init(&self) {
        assert_eq!(self.setup(0.0, None), fmi2OK);
        assert_eq!(self.enter(), fmi2OK);
        assert_eq!(self.exit(), fmi2OK);
    }

    pub fn setup(&self, start: f64, stop: Option<f64>) -> fmi2Status {
        // SAFETY: instance of this API.
        unsafe {
            (self.api.setup_experiment)(
                self.c,
                fmi2False,
                0.0,
                start,
                i32::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn enter(&self) -> fmi2Status {
        // SAFETY: instance of this API.
        unsafe { (self.api.enter_initialization_mode)(self.c) }
    }
    pub fn exit(&self) -> fmi2Status {
        // SAFETY: instance of this API.
        unsafe { (self.api.exit_initialization_mode)(self.c) }
    }
    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: instance of this API.
        unsafe { (self.api.terminate)(self.c) }
    }
    pub fn reset(&self) -> fmi2Status {
        // SAFETY: instance of this API.
        unsafe { (self.api.reset)(self.c) }
    }
    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: instance of this API.
        unsafe { (self.api.do_step)(self.c, t, h, fmi2True) }
    }
    pub fn cancel(&self) -> fmi2Status {
        // SAFETY: instance of this API.
        unsafe { (self.api.cancel_step)(self.c) }
    }
    pub fn debug_logging(&self, on: bool, cats: &[&str]) -> fmi2Status {
        let owned: Vec<CString> = cats.iter().map(|c| cstring(c)).collect();
        let ptrs: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: instance of this API; valid array.
        unsafe {
            (self.api.set_debug_logging)(
                self.c,
                i32::from(on),
                ptrs.len(),
                if ptrs.is_empty() {
                    ptr::null()
                } else {
                    ptrs.as_ptr()
                },
            )
        }
    }

    pub fn get_reals(&self, vrs: &[u32]) -> (fmi2Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY: valid arrays.
        let s = unsafe { (self.api.get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
    pub fn real(&self, vr: u32) -> f64 {
        let (s, v) = self.get_reals(&[vr]);
        assert_eq!(s, fmi2OK, "GetReal({vr}): {:?}", self.log.messages());
        v[0]
    }
    pub fn set_reals(&self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        // SAFETY: valid arrays.
        unsafe { (self.api.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    pub fn set_real(&self, vr: u32, v: f64) -> fmi2Status {
        self.set_reals(&[vr], &[v])
    }
    pub fn integer(&self, vr: u32) -> (fmi2Status, i32) {
        let mut out = -1;
        // SAFETY: valid arrays.
        let s = unsafe { (self.api.get_integer)(self.c, &vr, 1, &mut out) };
        (s, out)
    }
    pub fn set_integer(&self, vr: u32, v: i32) -> fmi2Status {
        // SAFETY: valid arrays.
        unsafe { (self.api.set_integer)(self.c, &vr, 1, &v) }
    }
    pub fn boolean(&self, vr: u32) -> (fmi2Status, i32) {
        let mut out = -1;
        // SAFETY: valid arrays.
        let s = unsafe { (self.api.get_boolean)(self.c, &vr, 1, &mut out) };
        (s, out)
    }
    pub fn set_boolean(&self, vr: u32, v: i32) -> fmi2Status {
        // SAFETY: valid arrays.
        unsafe { (self.api.set_boolean)(self.c, &vr, 1, &v) }
    }
    pub fn string(&self, vr: u32) -> (fmi2Status, Option<String>) {
        let mut out: fmi2String = ptr::null();
        // SAFETY: valid arrays.
        let s = unsafe { (self.api.get_string)(self.c, &vr, 1, &mut out) };
        let v = if out.is_null() {
            None
        } else {
            // SAFETY: the FMU returned a NUL-terminated string valid until the next call.
            Some(
                unsafe { CStr::from_ptr(out) }
                    .to_string_lossy()
                    .into_owned(),
            )
        };
        (s, v)
    }
    pub fn set_string(&self, vr: u32, v: &str) -> fmi2Status {
        let c = cstring(v);
        let p = c.as_ptr();
        // SAFETY: valid arrays.
        unsafe { (self.api.set_string)(self.c, &vr, 1, &p) }
    }

    pub fn real_status(&self, kind: c_int) -> (fmi2Status, f64) {
        let mut v = f64::NAN;
        // SAFETY: valid pointer.
        let s = unsafe { (self.api.get_real_status)(self.c, kind, &mut v) };
        (s, v)
    }
    pub fn boolean_status(&self, kind: c_int) -> (fmi2Status, i32) {
        let mut v = -1;
        // SAFETY: valid pointer.
        let s = unsafe { (self.api.get_boolean_status)(self.c, kind, &mut v) };
        (s, v)
    }

    pub fn get_state(&self) -> fmi2FMUstate {
        let mut s: fmi2FMUstate = ptr::null_mut();
        // SAFETY: valid pointer.
        let st = unsafe { (self.api.get_fmu_state)(self.c, &mut s) };
        assert_eq!(st, fmi2OK, "GetFMUstate: {:?}", self.log.messages());
        assert!(!s.is_null());
        s
    }
    pub fn set_state(&self, s: fmi2FMUstate) -> fmi2Status {
        // SAFETY: a state of this FMU.
        unsafe { (self.api.set_fmu_state)(self.c, s) }
    }
    pub fn free_state(&self, mut s: fmi2FMUstate) -> fmi2Status {
        // SAFETY: a state of this FMU.
        let st = unsafe { (self.api.free_fmu_state)(self.c, &mut s) };
        if st == fmi2OK {
            assert!(s.is_null(), "FreeFMUstate must set the pointer to NULL");
        }
        st
    }
    pub fn serialize(&self, s: fmi2FMUstate) -> Vec<u8> {
        let mut size = 0usize;
        // SAFETY: valid pointers.
        let st = unsafe { (self.api.serialized_fmu_state_size)(self.c, s, &mut size) };
        assert_eq!(st, fmi2OK, "{:?}", self.log.messages());
        let mut buf = vec![0u8; size];
        // SAFETY: buffer of `size` bytes.
        let st = unsafe {
            (self.api.serialize_fmu_state)(self.c, s, buf.as_mut_ptr().cast(), buf.len())
        };
        assert_eq!(st, fmi2OK, "{:?}", self.log.messages());
        buf
    }
    pub fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut s: fmi2FMUstate = ptr::null_mut();
        // SAFETY: valid buffer and pointer.
        let st = unsafe {
            (self.api.deserialize_fmu_state)(self.c, bytes.as_ptr().cast(), bytes.len(), &mut s)
        };
        (st, s)
    }

    /// The state name the FMU reports in its illegal-call message for fmi2CancelStep (which is
    /// never allowed here). This probe itself moves the instance to *error*, so use it last.
    pub fn probe_state(&self) -> String {
        self.log.clear();
        assert_eq!(self.cancel(), fmi2Error);
        let msgs = self.log.messages();
        let m = msgs
            .iter()
            .find(|m| m.contains("fmi2CancelStep: not allowed in state "))
            .unwrap_or_else(|| panic!("no illegal-call message in {msgs:?}"));
        let rest = &m["fmi2CancelStep: not allowed in state ".len()..];
        rest.split_whitespace().next().unwrap().to_string()
    }

    /// Runs `n` steps of size `h` from time `t0`, returning the bits of x after each step.
    pub fn run(&self, t0: f64, h: f64, n: usize) -> Vec<u64> {
        let mut t = t0;
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            assert_eq!(self.step(t, h), fmi2OK, "{:?}", self.log.messages());
            t += h;
            out.push(self.real(VR_X).to_bits());
        }
        out
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        if !self.c.is_null() {
            // SAFETY: our instance, freed once.
            unsafe { (self.api.free_instance)(self.c) };
            self.c = ptr::null_mut();
        }
    }
}

/// Whether the log has an illegal-call message for `func`.
pub fn illegal(log: &LogCapture, func: &str) -> bool {
    log.messages()
        .iter()
        .any(|m| m.starts_with(&format!("{func}: not allowed in state")))
}
