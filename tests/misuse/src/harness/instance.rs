//! One FMU instance: [`Inst`] owns an `fmi2Component` created by `fmi2Instantiate` with its own
//! callbacks — the logger is the C shim of `fmu-test-support`, which formats with `vsnprintf` as
//! a C importer does and hands the text *and* the raw format string to a per-instance capture —
//! and frees it on drop. [`Inst::expect`] checks a returned status against what the standard
//! allows and that a non-OK status was explained through the logger.

use std::cell::RefCell;
use std::ffi::{c_char, CStr, CString};
use std::ptr;

use fmu_test_support::{LogCapture, LogRecord};
use importer::ffi::{CallbackFunctions, Component, FMI2_CO_SIMULATION, FMI2_FALSE, FMI2_TRUE};

use super::logger::{check_records, explained, tainted};
use super::status::{names, status_name, SUCCESS};
use super::target::Target;

/// How `fmi2CallbackFunctions` is passed to `fmi2Instantiate`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Callbacks {
    /// Logger, `calloc`/`free`, no `stepFinished`.
    Full,
    /// `functions` itself is NULL.
    NullStruct,
    /// `logger` is NULL (the rest as `Full`).
    NullLogger,
    /// `allocateMemory` and `freeMemory` are NULL.
    NoMemory,
}

/// The arguments of `fmi2Instantiate`, each of which a case may replace.
pub struct InstantiateArgs {
    pub name: Option<CString>,
    pub fmu_type: i32,
    pub guid: Option<CString>,
    pub resources: Option<CString>,
    pub callbacks: Callbacks,
    pub visible: i32,
    pub logging_on: i32,
}

impl InstantiateArgs {
    /// What a correct importer passes.
    pub fn valid(t: &Target, name: &str) -> InstantiateArgs {
        InstantiateArgs {
            name: Some(CString::new(name).expect("instance name without NUL")),
            fmu_type: FMI2_CO_SIMULATION,
            guid: Some(t.guid_c()),
            resources: Some(t.resources_c()),
            callbacks: Callbacks::Full,
            visible: FMI2_FALSE,
            logging_on: FMI2_FALSE,
        }
    }

    pub fn logging(mut self, on: bool) -> Self {
        self.logging_on = if on { FMI2_TRUE } else { FMI2_FALSE };
        self
    }
}

/// The result of `fmi2Instantiate`: the instance, or NULL with what was logged and the result of
/// [`check_records`] on it.
pub enum Instantiated<'t> {
    Ok(Inst<'t>),
    Null {
        records: Vec<LogRecord>,
        hygiene: Result<(), String>,
    },
}

/// One FMU instance with its own logger capture; `fmi2FreeInstance` on drop.
pub struct Inst<'t> {
    pub t: &'t Target,
    pub c: Component,
    /// The `instanceName` passed (what every log record must carry).
    pub name: Vec<u8>,
    pub logging_on: bool,
    /// Whether the logger was given (a NULL logger cannot explain anything).
    pub has_logger: bool,
    /// Texts the suite passed that contain `%` (see [`check_records`]).
    tainted: RefCell<Vec<String>>,
    log: Box<LogCapture>,
    _callbacks: Box<CallbackFunctions>,
}

impl<'t> Inst<'t> {
    /// A correct instantiation (logging off unless asked), or the reason it failed.
    pub fn new(t: &'t Target, name: &str) -> Result<Inst<'t>, String> {
        Inst::with(t, InstantiateArgs::valid(t, name))
    }

    /// A correct instantiation with `loggingOn = fmi2True`.
    pub fn logging(t: &'t Target, name: &str) -> Result<Inst<'t>, String> {
        Inst::with(t, InstantiateArgs::valid(t, name).logging(true))
    }

    pub fn with(t: &'t Target, args: InstantiateArgs) -> Result<Inst<'t>, String> {
        match Inst::instantiate(t, args) {
            Instantiated::Ok(i) => {
                let _ = i.log.take();
                Ok(i)
            }
            Instantiated::Null { records, .. } => Err(format!(
                "fmi2Instantiate returned NULL: {}",
                records
                    .iter()
                    .map(|r| r.message.clone().unwrap_or_default())
                    .collect::<Vec<_>>()
                    .join(" | ")
            )),
        }
    }

    /// `fmi2Instantiate` with exactly these arguments.
    pub fn instantiate(t: &'t Target, args: InstantiateArgs) -> Instantiated<'t> {
        let log = LogCapture::new();
        let logger: importer::ffi::CallbackLogger = fmu_test_support::logger();
        let full = CallbackFunctions {
            logger: Some(logger),
            allocate_memory: Some(importer::ffi::allocate_memory()),
            free_memory: Some(importer::ffi::free_memory()),
            step_finished: None,
            component_environment: log.env(),
        };
        let callbacks = Box::new(match args.callbacks {
            Callbacks::Full | Callbacks::NullStruct => full,
            Callbacks::NullLogger => CallbackFunctions {
                logger: None,
                ..full
            },
            Callbacks::NoMemory => CallbackFunctions {
                allocate_memory: None,
                free_memory: None,
                ..full
            },
        });
        let functions: *const CallbackFunctions = if args.callbacks == Callbacks::NullStruct {
            ptr::null()
        } else {
            &*callbacks
        };
        let opt = |s: &Option<CString>| s.as_ref().map_or(ptr::null(), |s| s.as_ptr());
        // SAFETY: every string is NULL or a NUL-terminated CString alive during the call;
        // `functions` is NULL or a boxed struct that lives as long as the instance (it moves into
        // the `Inst`, and the box's address does not change); the logger's environment is the
        // boxed capture, which the `Inst` also keeps until after fmi2FreeInstance.
        let c = unsafe {
            (t.api.fmi2Instantiate)(
                opt(&args.name),
                args.fmu_type,
                opt(&args.guid),
                opt(&args.resources),
                functions,
                args.visible,
                args.logging_on,
            )
        };
        if c.is_null() {
            let records = log.take();
            let hygiene = check_records(
                &records,
                args.name.as_ref().map(|n| n.as_bytes()),
                log.env(),
                &tainted([
                    args.name.as_ref().map(|n| n.as_bytes()),
                    args.guid.as_ref().map(|n| n.as_bytes()),
                    args.resources.as_ref().map(|n| n.as_bytes()),
                ]),
            );
            return Instantiated::Null { records, hygiene };
        }
        Instantiated::Ok(Inst {
            t,
            c,
            name: args
                .name
                .as_ref()
                .map(|n| n.as_bytes().to_vec())
                .unwrap_or_default(),
            logging_on: args.logging_on != 0,
            tainted: RefCell::new(tainted([
                args.name.as_ref().map(|n| n.as_bytes()),
                args.guid.as_ref().map(|n| n.as_bytes()),
                args.resources.as_ref().map(|n| n.as_bytes()),
            ])),
            has_logger: matches!(args.callbacks, Callbacks::Full | Callbacks::NoMemory),
            log,
            _callbacks: callbacks,
        })
    }

    /// Remembers the strings of a C string array that contain `%`.
    pub(super) fn taint_strings(&self, strings: Option<&[*const c_char]>, n: usize) {
        let Some(strings) = strings else { return };
        for p in strings.iter().take(n).filter(|p| !p.is_null()) {
            // SAFETY: the callers' contract: each non-NULL entry is a NUL-terminated string.
            let bytes = unsafe { CStr::from_ptr(*p) }.to_bytes();
            self.tainted.borrow_mut().extend(tainted([Some(bytes)]));
        }
    }

    /// The records logged since the last call of `take_log`/`expect`.
    pub fn take_log(&self) -> Vec<LogRecord> {
        self.log.take()
    }

    /// Checks the records logged since the last check ([`check_records`]) and that `got` is one
    /// of `allowed`, with a logged explanation for a non-OK status.
    pub fn expect(&self, what: &str, got: i32, allowed: &[i32]) -> Result<i32, String> {
        let records = self.log.take();
        check_records(
            &records,
            Some(&self.name),
            self.log.env(),
            &self.tainted.borrow(),
        )?;
        if !allowed.contains(&got) {
            let said = records
                .iter()
                .filter_map(|r| r.message.clone())
                .collect::<Vec<_>>()
                .join(" | ");
            return Err(format!(
                "{what}: expected {}, got {}{}",
                names(allowed),
                status_name(got),
                if said.is_empty() {
                    String::new()
                } else {
                    format!(" (log: {said})")
                }
            ));
        }
        if self.has_logger {
            explained(what, got, &records, self.logging_on)?;
        }
        Ok(got)
    }

    /// [`Inst::expect`] with [`SUCCESS`].
    pub fn ok(&self, what: &str, got: i32) -> Result<i32, String> {
        self.expect(what, got, SUCCESS)
    }
}

impl Drop for Inst<'_> {
    fn drop(&mut self) {
        // SAFETY: `c` is this instance's component, freed exactly once here; the callbacks and
        // the log capture are fields dropped only after this body.
        unsafe { (self.t.api.fmi2FreeInstance)(self.c) }
    }
}
