//! Loading an FMU the way an importer does, and one instance's raw FMI 2.0 calls with a logger
//! that records every message.
//!
//! [`Target`] opens an FMU with the `importer` crate (safe unzip, `modelDescription.xml`,
//! `dlopen` of `binaries/linux64/<modelIdentifier>.so`, the 34 functions resolved by name) and
//! keeps the raw function table ([`importer::ffi::RawApi`]) and the variables of the model
//! description. [`Inst`] owns one `fmi2Component` with its own callbacks: the logger is the C
//! shim of `fmu-test-support` (it formats with `vsnprintf` as a C importer does and hands the
//! text *and* the raw format string to a per-instance capture).
//!
//! Every call method returns the raw `fmi2Status` (a C `int`, so an out-of-range value from a
//! faulty FMU is seen as it is). [`Inst::expect`] checks a status against what the standard
//! allows and that a non-OK status was explained through the logger.
//!
//! The only pointers handed to the FMU are NULL, pointers to live memory of at least the length
//! passed, and — for the component and FMU-state arguments of the misuse cases — pointers to
//! readable memory that is not what the FMU returned. Whether the FMU survives those is what the
//! suite tests, in a child process.

use std::cell::RefCell;
use std::ffi::{c_char, c_void, CStr, CString};
use std::path::Path;
use std::ptr;

use fmu_test_support::{LogCapture, LogRecord};
use importer::ffi::{
    CallbackFunctions, Component, FmuStatePtr, RawApi, FMI2_CO_SIMULATION, FMI2_FALSE, FMI2_TRUE,
};
use model_description::{Causality, CoSimulation, Initial, Variability, VariableType};

/// `fmi2OK`.
pub const OK: i32 = 0;
/// `fmi2Warning`.
pub const WARNING: i32 = 1;
/// `fmi2Discard`.
pub const DISCARD: i32 = 2;
/// `fmi2Error`.
pub const ERROR: i32 = 3;
/// `fmi2Fatal`.
pub const FATAL: i32 = 4;

/// A successful call: `fmi2OK`, or `fmi2Warning` with a logged explanation.
pub const SUCCESS: &[i32] = &[OK, WARNING];

/// `fmi2StatusKind` values.
pub const DO_STEP_STATUS: i32 = 0;
pub const PENDING_STATUS: i32 = 1;
pub const LAST_SUCCESSFUL_TIME: i32 = 2;
pub const TERMINATED: i32 = 3;

/// The C name of a status value.
pub fn status_name(s: i32) -> String {
    match s {
        0 => "fmi2OK".into(),
        1 => "fmi2Warning".into(),
        2 => "fmi2Discard".into(),
        3 => "fmi2Error".into(),
        4 => "fmi2Fatal".into(),
        5 => "fmi2Pending".into(),
        other => format!("{other} (not an fmi2Status)"),
    }
}

/// "fmi2OK or fmi2Warning".
pub fn names(allowed: &[i32]) -> String {
    allowed
        .iter()
        .map(|s| status_name(*s))
        .collect::<Vec<_>>()
        .join(" or ")
}

/// The four base types of `fmi2Get/Set*`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Base {
    Real,
    Integer,
    Boolean,
    String,
}

impl Base {
    pub const ALL: [Base; 4] = [Base::Real, Base::Integer, Base::Boolean, Base::String];

    pub fn name(self) -> &'static str {
        match self {
            Base::Real => "Real",
            Base::Integer => "Integer",
            Base::Boolean => "Boolean",
            Base::String => "String",
        }
    }
}

/// A start value from the model description.
#[derive(Clone, Debug, PartialEq)]
pub enum Start {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

/// The FMI states the suite can drive an instance into.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
}

impl State {
    /// Every state reachable with a well-behaved FMU that never discards a step (*stepFailed*
    /// needs a step the model discards, *stepInProgress*/*stepCanceled* an asynchronous step,
    /// *fatal* a fatal failure).
    pub const REACHABLE: [State; 5] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::Terminated,
        State::Error,
    ];

    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "instantiated",
            State::InitializationMode => "initializationMode",
            State::StepComplete => "stepComplete",
            State::Terminated => "terminated",
            State::Error => "error",
        }
    }
}

/// One `<ScalarVariable>`.
#[derive(Clone, Debug)]
pub struct Var {
    pub name: String,
    pub vr: u32,
    pub base: Base,
    pub causality: Causality,
    pub variability: Variability,
    /// `initial`, or its default (FMI 2.0 §2.2.7); `None` for inputs and the independent variable.
    pub initial: Option<Initial>,
    pub start: Option<Start>,
    /// `min`/`max` of an Integer or Enumeration.
    pub int_range: (Option<i32>, Option<i32>),
}

impl Var {
    /// Whether FMI 2.0 allows `fmi2Set*` on this variable in `state` (the footnotes of the
    /// Co-Simulation state table, §4.2.4):
    /// * *instantiated*: variability ≠ constant with `initial` exact or approx (start values),
    ///   and inputs (whose start value an importer sets before initialisation);
    /// * *initializationMode*: variability ≠ constant with `initial` = exact, or an input;
    /// * *stepComplete*: an input, or a parameter with variability = tunable;
    /// * never for constants and the independent variable, and in no other state.
    pub fn settable_in(&self, state: State) -> bool {
        if self.variability == Variability::Constant || self.causality == Causality::Independent {
            return false;
        }
        let input = self.causality == Causality::Input;
        match state {
            State::Instantiated => {
                input || matches!(self.initial, Some(Initial::Exact | Initial::Approx))
            }
            State::InitializationMode => input || self.initial == Some(Initial::Exact),
            State::StepComplete => {
                input
                    || (self.causality == Causality::Parameter
                        && self.variability == Variability::Tunable)
            }
            State::Terminated | State::Error => false,
        }
    }

    /// A plausible value to set: the start value, else 1 / 1 / true / "".
    pub fn sample(&self) -> Start {
        match (&self.start, self.base) {
            (Some(s), _) => s.clone(),
            (None, Base::Real) => Start::Real(1.0),
            (None, Base::Integer) => Start::Integer(self.int_range.0.unwrap_or(1)),
            (None, Base::Boolean) => Start::Boolean(true),
            (None, Base::String) => Start::String(String::new()),
        }
    }
}

/// An FMU opened as an importer opens it.
pub struct Target {
    fmu: importer::Fmu,
    pub api: RawApi,
    /// The model identifier.
    pub name: String,
    pub guid: String,
    /// `file://` URI of the extracted `resources/` folder.
    pub resources_uri: String,
    pub vars: Vec<Var>,
    /// The communication step of the suite's runs: the default experiment's step size, else 1e-4 s.
    pub step: f64,
    pub cs: CoSimulation,
    /// Names of `<LogCategories>`.
    pub log_categories: Vec<String>,
}

impl Target {
    /// Opens a `.fmu` archive (extracted into a temporary folder that lives as long as the
    /// `Target`) or an extracted FMU folder.
    pub fn open(path: &Path) -> Result<Target, String> {
        let fmu = importer::Fmu::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let md = fmu.model_description();
        let cs = md
            .co_simulation
            .clone()
            .ok_or_else(|| format!("{}: not a Co-Simulation FMU", path.display()))?;
        let mut vars = Vec::new();
        for v in md.variables() {
            let (base, start, int_range) = match &v.ty {
                VariableType::Real(r) => (Base::Real, r.start.map(Start::Real), (None, None)),
                VariableType::Integer(i) => {
                    (Base::Integer, i.start.map(Start::Integer), (i.min, i.max))
                }
                VariableType::Enumeration(e) => {
                    (Base::Integer, e.start.map(Start::Integer), (e.min, e.max))
                }
                VariableType::Boolean(b) => {
                    (Base::Boolean, b.start.map(Start::Boolean), (None, None))
                }
                VariableType::String(s) => (
                    Base::String,
                    s.start.clone().map(Start::String),
                    (None, None),
                ),
            };
            vars.push(Var {
                name: v.name.clone(),
                vr: v.value_reference,
                base,
                causality: v.effective_causality(),
                variability: v.effective_variability(),
                initial: v.effective_initial(),
                start,
                int_range,
            });
        }
        let step = md
            .default_experiment
            .as_ref()
            .and_then(|d| d.step_size)
            .filter(|h| h.is_finite() && *h > 0.0)
            .unwrap_or(1e-4);
        Ok(Target {
            api: *fmu.raw(),
            name: fmu.model_identifier().to_string(),
            guid: fmu.guid().to_string(),
            resources_uri: fmu.resources_uri().to_string(),
            log_categories: md
                .log_categories
                .categories
                .iter()
                .map(|c| c.name.clone())
                .collect(),
            vars,
            step,
            cs,
            fmu,
        })
    }

    /// The folder the FMU was extracted into.
    pub fn directory(&self) -> &Path {
        self.fmu.directory()
    }

    pub fn vars_where(&self, f: impl Fn(&Var) -> bool) -> Vec<&Var> {
        self.vars.iter().filter(|v| f(v)).collect()
    }

    /// Value references of `base` with this causality.
    pub fn vrs(&self, base: Base, causality: Causality) -> Vec<u32> {
        self.vars
            .iter()
            .filter(|v| v.base == base && v.causality == causality)
            .map(|v| v.vr)
            .collect()
    }

    /// Whether `vr` names a variable of `base`.
    pub fn has(&self, base: Base, vr: u32) -> bool {
        self.vars.iter().any(|v| v.base == base && v.vr == vr)
    }

    /// A value reference that no variable of any type uses.
    pub fn unused_vr(&self) -> u32 {
        let max = self.vars.iter().map(|v| v.vr).max().unwrap_or(0);
        max.checked_add(1).unwrap_or(max / 2 + 1)
    }

    pub fn guid_c(&self) -> CString {
        CString::new(self.guid.as_str()).expect("GUID without NUL")
    }

    pub fn resources_c(&self) -> CString {
        CString::new(self.resources_uri.as_str()).expect("URI without NUL")
    }
}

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

/// The texts among `texts` that contain a `%`.
fn tainted<'a>(texts: impl IntoIterator<Item = Option<&'a [u8]>>) -> Vec<String> {
    texts
        .into_iter()
        .flatten()
        .filter(|t| t.contains(&b'%'))
        .map(|t| String::from_utf8_lossy(t).into_owned())
        .collect()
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
    fn taint_strings(&self, strings: Option<&[*const c_char]>, n: usize) {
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

    // ----- lifecycle ---------------------------------------------------------------------------

    pub fn setup(&self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> i32 {
        // SAFETY: `c` is this instance's live component; no pointer arguments.
        unsafe {
            (self.t.api.fmi2SetupExperiment)(
                self.c,
                i32::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                i32::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn enter(&self) -> i32 {
        // SAFETY: live component, no pointers.
        unsafe { (self.t.api.fmi2EnterInitializationMode)(self.c) }
    }

    pub fn exit(&self) -> i32 {
        // SAFETY: live component, no pointers.
        unsafe { (self.t.api.fmi2ExitInitializationMode)(self.c) }
    }

    pub fn terminate(&self) -> i32 {
        // SAFETY: live component, no pointers.
        unsafe { (self.t.api.fmi2Terminate)(self.c) }
    }

    pub fn reset(&self) -> i32 {
        // SAFETY: live component, no pointers.
        unsafe { (self.t.api.fmi2Reset)(self.c) }
    }

    pub fn do_step(&self, t: f64, h: f64) -> i32 {
        // SAFETY: live component, no pointers.
        unsafe { (self.t.api.fmi2DoStep)(self.c, t, h, FMI2_TRUE) }
    }

    pub fn do_step_flag(&self, t: f64, h: f64, no_prior: i32) -> i32 {
        // SAFETY: live component, no pointers.
        unsafe { (self.t.api.fmi2DoStep)(self.c, t, h, no_prior) }
    }

    /// `fmi2SetDebugLogging` with these category names.
    pub fn set_debug_logging(&self, on: bool, categories: &[&CStr]) -> i32 {
        let ptrs: Vec<*const c_char> = categories.iter().map(|c| c.as_ptr()).collect();
        self.set_debug_logging_raw(on, ptrs.len(), Some(&ptrs))
    }

    /// `fmi2SetDebugLogging` with an explicit count and a NULL (`None`) or given array, whose
    /// entries may be NULL.
    pub fn set_debug_logging_raw(
        &self,
        on: bool,
        n: usize,
        categories: Option<&[*const c_char]>,
    ) -> i32 {
        self.taint_strings(categories, n);
        let p = array(categories, n);
        // SAFETY: `p` is NULL or an array of at least `n` entries, each NULL or a NUL-terminated
        // string alive during the call.
        unsafe { (self.t.api.fmi2SetDebugLogging)(self.c, i32::from(on), n, p) }
    }

    // ----- FMU state ---------------------------------------------------------------------------

    /// `fmi2GetFMUstate(c, &state)`.
    pub fn get_state(&self, state: &mut FmuStatePtr) -> i32 {
        // SAFETY: `state` is a valid pointer to an fmi2FMUstate holding NULL or a state of this
        // FMU (or, in misuse cases, a pointer to readable foreign memory).
        unsafe { (self.t.api.fmi2GetFMUstate)(self.c, state) }
    }

    /// `fmi2GetFMUstate(c, NULL)`.
    pub fn get_state_null(&self) -> i32 {
        // SAFETY: NULL is passed on purpose; the FMU must refuse it.
        unsafe { (self.t.api.fmi2GetFMUstate)(self.c, ptr::null_mut()) }
    }

    pub fn set_state(&self, state: FmuStatePtr) -> i32 {
        // SAFETY: `state` is NULL, a state of this FMU, or a pointer to readable foreign memory.
        unsafe { (self.t.api.fmi2SetFMUstate)(self.c, state) }
    }

    pub fn free_state(&self, state: &mut FmuStatePtr) -> i32 {
        // SAFETY: as for `get_state`.
        unsafe { (self.t.api.fmi2FreeFMUstate)(self.c, state) }
    }

    /// `fmi2FreeFMUstate(c, NULL)`.
    pub fn free_state_null(&self) -> i32 {
        // SAFETY: NULL on purpose.
        unsafe { (self.t.api.fmi2FreeFMUstate)(self.c, ptr::null_mut()) }
    }

    /// `fmi2SerializedFMUstateSize`; `size` `None` passes NULL.
    pub fn state_size(&self, state: FmuStatePtr, size: Option<&mut usize>) -> i32 {
        let p = size.map_or(ptr::null_mut(), |s| s as *mut usize);
        // SAFETY: `p` is NULL or a valid size_t; `state` as for `set_state`.
        unsafe { (self.t.api.fmi2SerializedFMUstateSize)(self.c, state, p) }
    }

    /// `fmi2SerializeFMUstate` into `buf` with the given `size`; `buf` `None` passes NULL.
    pub fn serialize_into(&self, state: FmuStatePtr, buf: Option<&mut [u8]>, size: usize) -> i32 {
        let p = match buf {
            Some(b) => {
                assert!(b.len() >= size, "buffer shorter than the size passed");
                b.as_mut_ptr().cast::<c_char>()
            }
            None => ptr::null_mut(),
        };
        // SAFETY: `p` is NULL or `size` writable bytes.
        unsafe { (self.t.api.fmi2SerializeFMUstate)(self.c, state, p, size) }
    }

    /// Size, then serialise: the bytes, or the failing call's status.
    pub fn serialize(&self, state: FmuStatePtr) -> Result<Vec<u8>, String> {
        let mut n = 0usize;
        self.ok(
            "fmi2SerializedFMUstateSize",
            self.state_size(state, Some(&mut n)),
        )?;
        let mut buf = vec![0u8; n];
        self.ok(
            "fmi2SerializeFMUstate",
            self.serialize_into(state, Some(&mut buf), n),
        )?;
        Ok(buf)
    }

    /// `fmi2DeSerializeFMUstate(c, bytes, size, state)`; `bytes` `None` passes NULL.
    pub fn deserialize(&self, bytes: Option<&[u8]>, size: usize, state: &mut FmuStatePtr) -> i32 {
        let p = match bytes {
            Some(b) => {
                assert!(b.len() >= size, "buffer shorter than the size passed");
                b.as_ptr().cast::<c_char>()
            }
            None => ptr::null(),
        };
        // SAFETY: `p` is NULL or `size` readable bytes; `state` as for `get_state`.
        unsafe { (self.t.api.fmi2DeSerializeFMUstate)(self.c, p, size, state) }
    }

    /// `fmi2DeSerializeFMUstate(..., NULL)`.
    pub fn deserialize_null_target(&self, bytes: &[u8]) -> i32 {
        // SAFETY: `bytes` is readable for its length; the NULL target is passed on purpose.
        unsafe {
            (self.t.api.fmi2DeSerializeFMUstate)(
                self.c,
                bytes.as_ptr().cast(),
                bytes.len(),
                ptr::null_mut(),
            )
        }
    }

    // ----- status ------------------------------------------------------------------------------

    /// The five status inquiries by name, with a valid or (`null`) NULL value pointer.
    pub fn status_inquiry(&self, func: StatusFunc, kind: i32, null: bool) -> i32 {
        let mut buf = [0u64; 2];
        let p: *mut c_void = if null {
            ptr::null_mut()
        } else {
            buf.as_mut_ptr().cast()
        };
        let api = &self.t.api;
        // SAFETY: `p` is NULL or points to 16 writable, aligned bytes, enough for any of the
        // value types (fmi2Status, fmi2Real, fmi2Integer, fmi2Boolean, fmi2String).
        unsafe {
            match func {
                StatusFunc::Status => (api.fmi2GetStatus)(self.c, kind, p.cast()),
                StatusFunc::Real => (api.fmi2GetRealStatus)(self.c, kind, p.cast()),
                StatusFunc::Integer => (api.fmi2GetIntegerStatus)(self.c, kind, p.cast()),
                StatusFunc::Boolean => (api.fmi2GetBooleanStatus)(self.c, kind, p.cast()),
                StatusFunc::String => (api.fmi2GetStringStatus)(self.c, kind, p.cast()),
            }
        }
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`.
    pub fn last_successful_time(&self) -> (i32, f64) {
        let mut t = f64::NAN;
        // SAFETY: `t` is a valid fmi2Real.
        let s = unsafe { (self.t.api.fmi2GetRealStatus)(self.c, LAST_SUCCESSFUL_TIME, &mut t) };
        (s, t)
    }

    // ----- derivatives -------------------------------------------------------------------------

    /// Derivative function `which` (0: fmi2GetDirectionalDerivative, 1:
    /// fmi2SetRealInputDerivatives, 2: fmi2GetRealOutputDerivatives) with counts of 1 and every
    /// array NULL.
    pub fn derivative_null_arrays(&self, which: usize) -> i32 {
        let api = &self.t.api;
        let (n, c) = (ptr::null(), self.c);
        // SAFETY: NULL arrays with counts > 0 are passed on purpose; the FMU must refuse them.
        unsafe {
            match which {
                0 => {
                    (api.fmi2GetDirectionalDerivative)(c, n, 1, n, 1, ptr::null(), ptr::null_mut())
                }
                1 => (api.fmi2SetRealInputDerivatives)(c, n, 1, ptr::null(), ptr::null()),
                _ => (api.fmi2GetRealOutputDerivatives)(c, n, 1, ptr::null(), ptr::null_mut()),
            }
        }
    }

    /// `fmi2GetDirectionalDerivative` for one unknown and one known.
    pub fn directional_derivative(&self, unknown: u32, known: u32) -> i32 {
        let seed = [1.0f64];
        let mut out = [0.0f64];
        // SAFETY: every array has the one element its count says.
        unsafe {
            (self.t.api.fmi2GetDirectionalDerivative)(
                self.c,
                &unknown,
                1,
                &known,
                1,
                seed.as_ptr(),
                out.as_mut_ptr(),
            )
        }
    }

    /// `fmi2SetRealInputDerivatives` for one variable (`n = 0`: NULL arrays).
    pub fn set_input_derivatives(&self, vr: u32, n: usize) -> i32 {
        let order = [1i32];
        let value = [0.0f64];
        let (pv, po, pd) = if n == 0 {
            (ptr::null(), ptr::null(), ptr::null())
        } else {
            (&vr as *const u32, order.as_ptr(), value.as_ptr())
        };
        // SAFETY: the arrays are NULL with n = 0 or hold the one element n = 1 says.
        unsafe { (self.t.api.fmi2SetRealInputDerivatives)(self.c, pv, n.min(1), po, pd) }
    }

    /// `fmi2GetRealOutputDerivatives` for one variable (`n = 0`: NULL arrays).
    pub fn get_output_derivatives(&self, vr: u32, n: usize) -> i32 {
        let order = [1i32];
        let mut value = [0.0f64];
        let (pv, po, pd) = if n == 0 {
            (ptr::null(), ptr::null(), ptr::null_mut())
        } else {
            (&vr as *const u32, order.as_ptr(), value.as_mut_ptr())
        };
        // SAFETY: as above.
        unsafe { (self.t.api.fmi2GetRealOutputDerivatives)(self.c, pv, n.min(1), po, pd) }
    }
}

impl Drop for Inst<'_> {
    fn drop(&mut self) {
        // SAFETY: `c` is this instance's component, freed exactly once here; the callbacks and
        // the log capture are fields dropped only after this body.
        unsafe { (self.t.api.fmi2FreeInstance)(self.c) }
    }
}

/// The status inquiry functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusFunc {
    Status,
    Real,
    Integer,
    Boolean,
    String,
}

impl StatusFunc {
    pub const ALL: [StatusFunc; 5] = [
        StatusFunc::Status,
        StatusFunc::Real,
        StatusFunc::Integer,
        StatusFunc::Boolean,
        StatusFunc::String,
    ];

    pub fn name(self) -> &'static str {
        match self {
            StatusFunc::Status => "fmi2GetStatus",
            StatusFunc::Real => "fmi2GetRealStatus",
            StatusFunc::Integer => "fmi2GetIntegerStatus",
            StatusFunc::Boolean => "fmi2GetBooleanStatus",
            StatusFunc::String => "fmi2GetStringStatus",
        }
    }
}

/// `p` as a C array argument: NULL for `None`; a given slice must hold at least `n` elements.
fn array<T>(p: Option<&[T]>, n: usize) -> *const T {
    match p {
        Some(s) => {
            assert!(s.len() >= n, "array shorter than the count passed");
            s.as_ptr()
        }
        None => ptr::null(),
    }
}

fn array_mut<T>(p: Option<&mut [T]>, n: usize) -> *mut T {
    match p {
        Some(s) => {
            assert!(s.len() >= n, "array shorter than the count passed");
            s.as_mut_ptr()
        }
        None => ptr::null_mut(),
    }
}

macro_rules! get_set {
    ($get:ident, $get_raw:ident, $set:ident, $set_raw:ident, $ty:ty, $cget:ident, $cset:ident) => {
        impl Inst<'_> {
            /// Reads `vrs`; the values are meaningful only with a successful status.
            pub fn $get(&self, vrs: &[u32]) -> (i32, Vec<$ty>) {
                let mut out: Vec<$ty> = vec![Default::default(); vrs.len()];
                let s = self.$get_raw(Some(vrs), vrs.len(), Some(&mut out));
                (s, out)
            }

            /// The getter with an explicit count and NULL (`None`) or given arrays.
            pub fn $get_raw(&self, vrs: Option<&[u32]>, n: usize, out: Option<&mut [$ty]>) -> i32 {
                let pv = array(vrs, n);
                let po = array_mut(out, n);
                // SAFETY: each array is NULL or holds at least `n` elements (checked by
                // `array`); passing NULL with n > 0 is what some cases test.
                unsafe { (self.t.api.$cget)(self.c, pv, n, po) }
            }

            pub fn $set(&self, vrs: &[u32], values: &[$ty]) -> i32 {
                assert_eq!(vrs.len(), values.len());
                self.$set_raw(Some(vrs), vrs.len(), Some(values))
            }

            /// The setter with an explicit count and NULL (`None`) or given arrays.
            pub fn $set_raw(&self, vrs: Option<&[u32]>, n: usize, values: Option<&[$ty]>) -> i32 {
                let pv = array(vrs, n);
                let pd = array(values, n);
                // SAFETY: as for the getter.
                unsafe { (self.t.api.$cset)(self.c, pv, n, pd) }
            }
        }
    };
}

get_set!(
    get_real,
    get_real_raw,
    set_real,
    set_real_raw,
    f64,
    fmi2GetReal,
    fmi2SetReal
);
get_set!(
    get_integer,
    get_integer_raw,
    set_integer,
    set_integer_raw,
    i32,
    fmi2GetInteger,
    fmi2SetInteger
);
get_set!(
    get_boolean,
    get_boolean_raw,
    set_boolean,
    set_boolean_raw,
    i32,
    fmi2GetBoolean,
    fmi2SetBoolean
);

impl Inst<'_> {
    /// `fmi2GetString`; the strings are copied at once (they are valid only until the next call).
    pub fn get_string(&self, vrs: &[u32]) -> (i32, Vec<Option<Vec<u8>>>) {
        let mut out: Vec<*const c_char> = vec![ptr::null(); vrs.len()];
        let s = self.get_string_raw(Some(vrs), vrs.len(), Some(&mut out));
        let values = out
            .iter()
            .map(|p| {
                (!p.is_null()).then(|| {
                    // SAFETY: after a successful fmi2GetString each entry is a NUL-terminated
                    // string owned by the FMU and valid until its next call on this instance.
                    unsafe { CStr::from_ptr(*p) }.to_bytes().to_vec()
                })
            })
            .collect();
        (s, values)
    }

    pub fn get_string_raw(
        &self,
        vrs: Option<&[u32]>,
        n: usize,
        out: Option<&mut [*const c_char]>,
    ) -> i32 {
        let pv = array(vrs, n);
        let po = array_mut(out, n);
        // SAFETY: each array is NULL or holds at least `n` elements.
        unsafe { (self.t.api.fmi2GetString)(self.c, pv, n, po) }
    }

    pub fn set_string(&self, vrs: &[u32], values: &[&CStr]) -> i32 {
        assert_eq!(vrs.len(), values.len());
        let ptrs: Vec<*const c_char> = values.iter().map(|v| v.as_ptr()).collect();
        self.set_string_raw(Some(vrs), vrs.len(), Some(&ptrs))
    }

    /// `fmi2SetString` with an explicit count and NULL or given arrays (entries may be NULL).
    pub fn set_string_raw(
        &self,
        vrs: Option<&[u32]>,
        n: usize,
        values: Option<&[*const c_char]>,
    ) -> i32 {
        self.taint_strings(values, n);
        let pv = array(vrs, n);
        let pd = array(values, n);
        // SAFETY: each array is NULL or holds at least `n` elements; each string pointer is NULL
        // or a NUL-terminated string alive during the call.
        unsafe { (self.t.api.fmi2SetString)(self.c, pv, n, pd) }
    }

    /// Sets one variable to `value` with the setter of its type.
    pub fn set_value(&self, v: &Var, value: &Start) -> i32 {
        match value {
            Start::Real(x) => self.set_real(&[v.vr], &[*x]),
            Start::Integer(x) => self.set_integer(&[v.vr], &[*x]),
            Start::Boolean(x) => self.set_boolean(&[v.vr], &[i32::from(*x)]),
            Start::String(s) => {
                let c = CString::new(s.as_str()).unwrap_or_default();
                self.set_string(&[v.vr], &[&c])
            }
        }
    }

    /// Reads one variable with the getter of its type (status, and the value as a string).
    pub fn get_value(&self, v: &Var) -> (i32, String) {
        match v.base {
            Base::Real => {
                let (s, x) = self.get_real(&[v.vr]);
                (s, format!("{:?}", x[0]))
            }
            Base::Integer => {
                let (s, x) = self.get_integer(&[v.vr]);
                (s, x[0].to_string())
            }
            Base::Boolean => {
                let (s, x) = self.get_boolean(&[v.vr]);
                (s, x[0].to_string())
            }
            Base::String => {
                let (s, x) = self.get_string(&[v.vr]);
                (
                    s,
                    x[0].as_ref()
                        .map_or("NULL".into(), |b| String::from_utf8_lossy(b).into_owned()),
                )
            }
        }
    }
}

/// What every logger call must look like: the instance's `componentEnvironment` passed back,
/// `instanceName` exactly as given to `fmi2Instantiate` (even with format characters in it), a
/// category, a message, and a status that is an `fmi2Status`.
///
/// And no importer text used as a format: `message` is a printf format (FMI 2.0 §2.1.5), so text
/// the importer supplied — the instance name, a string value, a category name — must reach it
/// escaped or as an argument. `tainted` lists such texts containing `%`; if one appears in the
/// raw format but not in the formatted message, printf interpreted it.
pub fn check_records(
    records: &[LogRecord],
    name: Option<&[u8]>,
    env: *mut c_void,
    tainted: &[String],
) -> Result<(), String> {
    for r in records {
        let msg = r.message.as_deref().unwrap_or("<NULL>");
        if r.env != env as usize {
            return Err(format!(
                "logger called with componentEnvironment {:#x}, not the instance's {:#x} ({msg})",
                r.env, env as usize
            ));
        }
        if let Some(name) = name {
            let want = String::from_utf8_lossy(name);
            if r.instance_name.as_deref() != Some(&*want) {
                return Err(format!(
                    "logger called with instanceName {:?}, expected {want:?} ({msg})",
                    r.instance_name
                ));
            }
        }
        if r.category.is_none() {
            return Err(format!("logger called with a NULL category ({msg})"));
        }
        if !(0..=5).contains(&r.status) {
            return Err(format!(
                "logger called with status {}, not an fmi2Status ({msg})",
                r.status
            ));
        }
        let (Some(raw), Some(formatted)) = (r.raw_format.as_deref(), r.message.as_deref()) else {
            return Err("logger called with a NULL message".into());
        };
        for t in tainted {
            if raw.contains(t.as_str()) && !formatted.contains(t.as_str()) {
                return Err(format!(
                    "the importer's text {t:?} was used as (part of) the printf format: {raw:?} printed as {formatted:?}"
                ));
            }
        }
    }
    Ok(())
}

/// A non-OK status must have been explained through the logger: `fmi2Warning`, `fmi2Error` and
/// `fmi2Fatal` always ("function logger was called", FMI 2.0 §2.1.3), `fmi2Discard` when the
/// instance was created with `loggingOn = fmi2True` ("if the FMU was called in debug mode").
pub fn explained(
    what: &str,
    got: i32,
    records: &[LogRecord],
    logging_on: bool,
) -> Result<(), String> {
    let needs = match got {
        WARNING | ERROR | FATAL => true,
        DISCARD => logging_on,
        _ => false,
    };
    if needs && !records.iter().any(|r| r.status == got) {
        return Err(format!(
            "{what} returned {} without a logged message with that status{}",
            status_name(got),
            if records.is_empty() {
                String::new()
            } else {
                format!(
                    " (logged: {})",
                    records
                        .iter()
                        .map(|r| format!(
                            "[{}] {}",
                            status_name(r.status),
                            r.message.as_deref().unwrap_or("")
                        ))
                        .collect::<Vec<_>>()
                        .join(" | ")
                )
            }
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(raw: &str, formatted: &str) -> LogRecord {
        LogRecord {
            env: 0,
            instance_name: Some("n".into()),
            status: 0,
            category: Some("c".into()),
            message: Some(formatted.into()),
            raw_format: Some(raw.into()),
        }
    }

    #[test]
    fn importer_text_as_format_is_detected() {
        let t = vec!["%d%x".to_string(), "100%".to_string()];
        let ok =
            |raw: &str, f: &str| check_records(&[record(raw, f)], Some(b"n"), ptr::null_mut(), &t);
        // Escaped, or passed as an argument: fine.
        assert!(ok("value %%d%%x refused", "value %d%x refused").is_ok());
        assert!(ok("value %s refused", "value %d%x refused").is_ok());
        assert!(ok("at 100%% load", "at 100% load").is_ok());
        assert!(ok("step %d done", "step 3 done").is_ok());
        // Used as the format: printf consumed it.
        assert!(ok("value %d%x refused", "value 0 7f refused").is_err());
    }

    #[test]
    fn settable_per_the_footnotes() {
        let var = |c, v, i| Var {
            name: "x".into(),
            vr: 0,
            base: Base::Real,
            causality: c,
            variability: v,
            initial: i,
            start: None,
            int_range: (None, None),
        };
        use Causality as C;
        use State as S;
        use Variability as V;
        let fixed = var(C::Parameter, V::Fixed, Some(Initial::Exact));
        let tunable = var(C::Parameter, V::Tunable, Some(Initial::Exact));
        let input = var(C::Input, V::Continuous, None);
        let output = var(C::Output, V::Continuous, Some(Initial::Calculated));
        let calculated = var(C::CalculatedParameter, V::Fixed, Some(Initial::Calculated));
        let approx = var(C::Local, V::Continuous, Some(Initial::Approx));
        let constant = var(C::Output, V::Constant, Some(Initial::Exact));
        let ok = |v: &Var, s| v.settable_in(s);
        assert!(ok(&fixed, S::Instantiated) && ok(&fixed, S::InitializationMode));
        assert!(!ok(&fixed, S::StepComplete) && ok(&tunable, S::StepComplete));
        for s in [S::Instantiated, S::InitializationMode, S::StepComplete] {
            assert!(ok(&input, s));
            assert!(!ok(&output, s) && !ok(&calculated, s) && !ok(&constant, s));
        }
        assert!(ok(&approx, S::Instantiated) && !ok(&approx, S::InitializationMode));
        assert!(!ok(&input, S::Terminated) && !ok(&tunable, S::Error));
    }

    #[test]
    fn explanation_rules() {
        let rec = |status| LogRecord {
            env: 0,
            instance_name: None,
            status,
            category: None,
            message: Some("m".into()),
            raw_format: Some("m".into()),
        };
        assert!(explained("f", OK, &[], false).is_ok());
        assert!(explained("f", ERROR, &[], false).is_err());
        assert!(explained("f", ERROR, &[rec(WARNING)], false).is_err());
        assert!(explained("f", ERROR, &[rec(ERROR)], false).is_ok());
        assert!(explained("f", DISCARD, &[], false).is_ok());
        assert!(explained("f", DISCARD, &[], true).is_err());
    }
}
