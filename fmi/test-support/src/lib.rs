//! Test support for `fmi-export`: an FMI 2.0 logger callback and a capture of what it receives.
//!
//! The FMI 2.0 logger (`fmi2CallbackLogger`) is a C-variadic, printf-like function. Stable Rust
//! can call such a function but cannot define one, so `csrc/logger_shim.c` (compiled by
//! `build.rs` with the `cc` crate) provides `fmu_test_logger`: it formats the message with
//! `vsnprintf`, exactly as a C importer does, and forwards the finished text together with the
//! raw format string to a plain Rust function.
//!
//! Use: create a [`LogCapture`], pass [`logger()`] as `fmi2CallbackFunctions.logger` and
//! [`LogCapture::env`] as `componentEnvironment`, then inspect [`LogCapture::records`].

use std::ffi::{c_char, c_int, c_void, CStr};
use std::sync::{Mutex, MutexGuard};

/// The C type of the FMI 2.0 logger callback (`fmi2CallbackLogger`, declared in `fmi2`).
pub type VariadicLogger = fmi2::abi::fmi2CallbackLogger;

type SinkFn = extern "C" fn(
    env: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
    raw_format: *const c_char,
);

extern "C" {
    fn fmu_test_logger(
        env: *mut c_void,
        instance_name: *const c_char,
        status: c_int,
        category: *const c_char,
        format: *const c_char,
        ...
    );
}

/// The C shim's logger, as an FMI 2.0 `fmi2CallbackLogger`.
pub fn logger() -> VariadicLogger {
    fmu_test_logger
}

/// One call of the logger, as the importer saw it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogRecord {
    /// The `componentEnvironment` pointer the FMU passed back.
    pub env: usize,
    /// `instanceName` as passed by the FMU (`None` for NULL).
    pub instance_name: Option<String>,
    /// The `fmi2Status` passed by the FMU.
    pub status: i32,
    /// The category (`None` for NULL).
    pub category: Option<String>,
    /// The message after `vsnprintf` formatting (`None` for a NULL format).
    pub message: Option<String>,
    /// The raw format string the FMU passed (`None` for NULL).
    pub raw_format: Option<String>,
}

/// A `componentEnvironment` that records every logger call. Boxed, so its address is stable.
///
/// `#[repr(C)]`: the C shim reads the first member (the sink function pointer).
#[repr(C)]
pub struct LogCapture {
    sink: SinkFn,
    records: Mutex<Vec<LogRecord>>,
}

impl std::fmt::Debug for LogCapture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.lock().iter()).finish()
    }
}

impl LogCapture {
    /// A new, empty capture.
    pub fn new() -> Box<Self> {
        Box::new(LogCapture {
            sink: record_sink,
            records: Mutex::new(Vec::new()),
        })
    }

    /// The pointer to pass as `componentEnvironment`.
    pub fn env(&self) -> *mut c_void {
        self as *const LogCapture as *mut c_void
    }

    fn lock(&self) -> MutexGuard<'_, Vec<LogRecord>> {
        self.records.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// A copy of every record so far.
    pub fn records(&self) -> Vec<LogRecord> {
        self.lock().clone()
    }

    /// Every record so far, emptying the capture.
    pub fn take(&self) -> Vec<LogRecord> {
        std::mem::take(&mut *self.lock())
    }

    /// Forget every record so far.
    pub fn clear(&self) {
        self.lock().clear();
    }

    /// Whether any formatted message contains `needle`.
    pub fn contains(&self, needle: &str) -> bool {
        self.lock()
            .iter()
            .any(|r| r.message.as_deref().is_some_and(|m| m.contains(needle)))
    }

    /// The formatted messages, in order.
    pub fn messages(&self) -> Vec<String> {
        self.lock()
            .iter()
            .map(|r| r.message.clone().unwrap_or_default())
            .collect()
    }
}

fn opt_string(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: the C shim passes either NULL or a NUL-terminated string that lives for the
        // duration of this call (the FMU's argument or the shim's own buffer).
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
}

extern "C" fn record_sink(
    env: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
    raw_format: *const c_char,
) {
    // A panic must not leave this extern "C" function: contain it (there is nothing to report to).
    let _ = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: `env` is the pointer returned by `LogCapture::env` of a capture that the test
        // keeps alive (boxed) for as long as the FMU instance that logs to it.
        let capture = unsafe { &*(env as *const LogCapture) };
        let record = LogRecord {
            env: env as usize,
            instance_name: opt_string(instance_name),
            status,
            category: opt_string(category),
            message: opt_string(message),
            raw_format: opt_string(raw_format),
        };
        capture.lock().push(record);
    });
}
