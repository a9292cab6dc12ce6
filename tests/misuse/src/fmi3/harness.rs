//! Loading an FMI 3.0 FMU as an importer does, and one instance's raw FMI 3.0 calls with a
//! `logMessage` that records every message.
//!
//! [`Target3`] opens the archive with the `importer` crate (safe unzip, the FMI 3.0
//! `modelDescription.xml`, `dlopen` of `binaries/<tuple>/<modelIdentifier>.so`, the `fmi3*`
//! functions resolved by name: [`importer::ffi3::RawApi3`]) and keeps the variables of the FMI
//! 3.0 description as read ([`Var3`]). [`Inst3`] owns one `fmi3Instance` whose
//! `instanceEnvironment` is an address of its own, and whose `logMessage` is [`log_message`]: a
//! plain C function (FMI 3.0's is not variadic) that files every call in a process-wide list by
//! environment, never dereferencing it — so an FMU passing back a wrong environment is caught,
//! not followed.
//!
//! Every call method returns the raw `fmi3Status` (a C `int`, so an out-of-range value is seen
//! as it is). [`Inst3::expect`] checks a status against what the standard allows and that a
//! non-OK status was explained through `logMessage`, and every message against FMI 3.0's rules
//! ([`check_records`]).

use std::cell::RefCell;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::Path;
use std::ptr;
use std::sync::Mutex;

use importer::ffi3::{FmuStatePtr, Instance, RawApi3, FMI3_FALSE, FMI3_TRUE};
use model_description::fmi3::{self as md3, Causality, Initial, Variability, VariableType};

/// `fmi3OK` … `fmi3Fatal` as the raw C `int`s.
pub const OK: i32 = 0;
pub const WARNING: i32 = 1;
pub const DISCARD: i32 = 2;
pub const ERROR: i32 = 3;
pub const FATAL: i32 = 4;
/// A successful call: `fmi3OK`, or `fmi3Warning` with a logged explanation.
pub const SUCCESS: &[i32] = &[OK, WARNING];

/// The C name of a status value.
pub fn status_name(s: i32) -> String {
    match s {
        0 => "fmi3OK".into(),
        1 => "fmi3Warning".into(),
        2 => "fmi3Discard".into(),
        3 => "fmi3Error".into(),
        4 => "fmi3Fatal".into(),
        other => format!("{other} (not an fmi3Status)"),
    }
}

/// "fmi3OK or fmi3Warning".
pub fn names(allowed: &[i32]) -> String {
    allowed
        .iter()
        .map(|s| status_name(*s))
        .collect::<Vec<_>>()
        .join(" or ")
}

/// The variable types the FMUs' tables use (FMI 2.0's Real, Integer, Boolean, String).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Base3 {
    Float64,
    Int32,
    Boolean,
    String,
}

impl Base3 {
    pub const ALL: [Base3; 4] = [Base3::Float64, Base3::Int32, Base3::Boolean, Base3::String];

    pub fn name(self) -> &'static str {
        match self {
            Base3::Float64 => "Float64",
            Base3::Int32 => "Int32",
            Base3::Boolean => "Boolean",
            Base3::String => "String",
        }
    }
}

/// A start value from the model description.
#[derive(Clone, Debug, PartialEq)]
pub enum Start3 {
    Float64(f64),
    Int32(i32),
    Boolean(bool),
    String(String),
}

/// The FMI 3.0 states the suite drives a Co-Simulation instance into (without Event Mode).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum State3 {
    Instantiated,
    InitializationMode,
    StepMode,
    Terminated,
    /// Terminated, entered by an `fmi3Error` in Step Mode (FMI 3.0 §2.3.1: "If any function
    /// called in super state FMU State Setable returns fmi3Error, the FMU enters state
    /// Terminated").
    TerminatedAfterError,
}

impl State3 {
    /// Every state reachable with a well-behaved FMU that never discards a step (Step
    /// Discarded needs a discarded step; Event, Configuration, Clock Activation and
    /// Intermediate Update Mode features the FMUs do not have).
    pub const REACHABLE: [State3; 5] = [
        State3::Instantiated,
        State3::InitializationMode,
        State3::StepMode,
        State3::Terminated,
        State3::TerminatedAfterError,
    ];

    pub fn name(self) -> &'static str {
        match self {
            State3::Instantiated => "Instantiated",
            State3::InitializationMode => "InitializationMode",
            State3::StepMode => "StepMode",
            State3::Terminated => "Terminated",
            State3::TerminatedAfterError => "Terminated-after-error",
        }
    }
}

/// One variable of the FMI 3.0 description: a scalar, or a 1-D array (CascadedNetwork's
/// per-DG variables) of `len` elements.
#[derive(Clone, Debug)]
pub struct Var3 {
    pub name: String,
    pub vr: u32,
    /// The number of elements (1 for a scalar).
    pub len: usize,
    pub base: Base3,
    pub causality: Causality,
    pub variability: Variability,
    /// `initial`, or its FMI 3.0 default; `None` for the independent variable.
    pub initial: Option<Initial>,
    pub start: Option<Start3>,
    /// `min`/`max` of an Int32.
    pub int_range: (Option<i32>, Option<i32>),
}

impl Var3 {
    /// Whether FMI 3.0 allows `fmi3Set*` on this variable in `state` (the rules FMI 2.0
    /// states in its Co-Simulation table, which FMI 3.0 keeps per state):
    /// * Instantiated: variability ≠ constant with `initial` exact or approx (FMI 3.0's inputs
    ///   are `initial = exact`);
    /// * Initialization Mode: variability ≠ constant with `initial` exact;
    /// * Step Mode: an input, or a tunable parameter;
    /// * never: constants, the independent variable, and in Terminated.
    pub fn settable_in(&self, state: State3) -> bool {
        if self.variability == Variability::Constant || self.causality == Causality::Independent {
            return false;
        }
        let input = self.causality == Causality::Input;
        match state {
            State3::Instantiated => {
                input || matches!(self.initial, Some(Initial::Exact | Initial::Approx))
            }
            State3::InitializationMode => input || self.initial == Some(Initial::Exact),
            State3::StepMode => {
                input
                    || (self.causality == Causality::Parameter
                        && self.variability == Variability::Tunable)
            }
            State3::Terminated | State3::TerminatedAfterError => false,
        }
    }

    /// A plausible value to set: the start value, else 1 / 1 / true / "".
    pub fn sample(&self) -> Start3 {
        match (&self.start, self.base) {
            (Some(s), _) => s.clone(),
            (None, Base3::Float64) => Start3::Float64(1.0),
            (None, Base3::Int32) => Start3::Int32(self.int_range.0.unwrap_or(1)),
            (None, Base3::Boolean) => Start3::Boolean(true),
            (None, Base3::String) => Start3::String(String::new()),
        }
    }
}

/// An FMI 3.0 FMU opened as an importer opens it.
pub struct Target3 {
    fmu: importer::Fmu,
    pub api: RawApi3,
    /// The model identifier.
    pub name: String,
    /// `instantiationToken`.
    pub token: String,
    /// The `resourcePath`: the extracted `resources/` folder with a trailing separator.
    pub resource_path: String,
    pub vars: Vec<Var3>,
    /// The communication step of the suite's runs: the default experiment's step size, else
    /// 1e-4 s.
    pub step: f64,
    pub cs: md3::CoSimulation,
    /// Names of `<LogCategories>`.
    pub log_categories: Vec<String>,
    /// The loaded binary.
    pub binary: std::path::PathBuf,
}

impl Target3 {
    /// An opened FMU, which must speak FMI 3.0.
    pub fn from_fmu(fmu: importer::Fmu, path: &Path) -> Result<Target3, String> {
        let api = *fmu
            .raw3()
            .ok_or_else(|| format!("{}: not an FMI 3.0 FMU", path.display()))?;
        let md = fmu
            .model_description_fmi3()
            .ok_or_else(|| format!("{}: no FMI 3.0 description", path.display()))?
            .clone();
        let cs = md
            .co_simulation
            .clone()
            .ok_or_else(|| format!("{}: not a Co-Simulation FMU", path.display()))?;
        // The UInt64 constants that size arrays (`n`): read for the sizes, not exercised.
        let size_vrs: Vec<u32> = md
            .variables()
            .iter()
            .flat_map(|v| v.dimensions.iter().filter_map(|d| d.value_reference))
            .collect();
        let size_of = |d: &md3::Dimension| -> Option<usize> {
            match (d.start, d.value_reference) {
                (Some(n), _) => usize::try_from(n).ok(),
                (None, Some(vr)) => match &md.variable(vr)?.ty {
                    VariableType::UInt64(x) => usize::try_from(*x.start.first()?).ok(),
                    _ => None,
                },
                _ => None,
            }
        };
        let mut vars = Vec::new();
        for v in md.variables() {
            if size_vrs.contains(&v.value_reference) && matches!(v.ty, VariableType::UInt64(_)) {
                continue;
            }
            let len = match v.dimensions.as_slice() {
                [] => 1,
                [d] => size_of(d).ok_or_else(|| {
                    format!(
                        "{}: the size of array {} is unknown",
                        path.display(),
                        v.name
                    )
                })?,
                _ => {
                    return Err(format!(
                        "{}: variable {} has {} dimensions; the suite exercises 1-D arrays",
                        path.display(),
                        v.name,
                        v.dimensions.len()
                    ))
                }
            };
            let (base, start, int_range) = match &v.ty {
                VariableType::Float64(x) => (
                    Base3::Float64,
                    x.start.first().map(|s| Start3::Float64(*s)),
                    (None, None),
                ),
                VariableType::Int32(x) => (
                    Base3::Int32,
                    x.start.first().map(|s| Start3::Int32(*s)),
                    (x.min, x.max),
                ),
                VariableType::Boolean(x) => (
                    Base3::Boolean,
                    x.start.first().map(|s| Start3::Boolean(*s)),
                    (None, None),
                ),
                VariableType::String(x) => (
                    Base3::String,
                    x.start.first().map(|s| Start3::String(s.clone())),
                    (None, None),
                ),
                other => {
                    return Err(format!(
                        "{}: variable {} is a <{}>, which the suite does not exercise",
                        path.display(),
                        v.name,
                        other.type_kind()
                    ))
                }
            };
            vars.push(Var3 {
                name: v.name.clone(),
                vr: v.value_reference,
                len,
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
        Ok(Target3 {
            api,
            name: fmu.model_identifier().to_string(),
            token: fmu.guid().to_string(),
            resource_path: fmu.resource_path().to_string(),
            log_categories: md
                .log_categories
                .categories
                .iter()
                .map(|c| c.name.clone())
                .collect(),
            vars,
            step,
            cs,
            binary: fmu.binary_path().to_path_buf(),
            fmu,
        })
    }

    /// The folder the FMU was extracted into.
    pub fn directory(&self) -> &Path {
        self.fmu.directory()
    }

    pub fn vars_where(&self, f: impl Fn(&Var3) -> bool) -> Vec<&Var3> {
        self.vars.iter().filter(|v| f(v)).collect()
    }

    /// Value references of `base` with this causality.
    pub fn vrs(&self, base: Base3, causality: Causality) -> Vec<u32> {
        self.vars
            .iter()
            .filter(|v| v.base == base && v.causality == causality)
            .map(|v| v.vr)
            .collect()
    }

    /// The independent variable (`time`).
    pub fn time_vr(&self) -> Option<u32> {
        self.vars
            .iter()
            .find(|v| v.causality == Causality::Independent)
            .map(|v| v.vr)
    }

    /// A value reference that no variable uses.
    pub fn unused_vr(&self) -> u32 {
        let max = self
            .vars
            .iter()
            .filter(|v| v.causality != Causality::Independent)
            .map(|v| v.vr)
            .max()
            .unwrap_or(0);
        max + 1
    }

    pub fn token_c(&self) -> CString {
        CString::new(self.token.as_str()).expect("token without NUL")
    }

    pub fn resources_c(&self) -> CString {
        CString::new(self.resource_path.as_str()).expect("path without NUL")
    }
}

// ----- logMessage ---------------------------------------------------------------------------

/// One call of `logMessage`, as the importer saw it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Record3 {
    /// The `instanceEnvironment` the FMU passed back.
    pub env: usize,
    pub status: i32,
    /// `None` for NULL.
    pub category: Option<String>,
    /// As passed (FMI 3.0: no format, `##` for `#`); `None` for NULL.
    pub message: Option<String>,
}

impl Record3 {
    /// The message with FMI 3.0's `##` read as `#`.
    pub fn text(&self) -> String {
        self.message.as_deref().unwrap_or("").replace("##", "#")
    }
}

/// Every `logMessage` call of the process, by environment.
static LOG: Mutex<Vec<Record3>> = Mutex::new(Vec::new());
/// The environments of the live instances (and of instantiations under way).
static LIVE: Mutex<Vec<usize>> = Mutex::new(Vec::new());

fn lock<T>(m: &'static Mutex<T>) -> std::sync::MutexGuard<'static, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

fn opt_string(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: the logMessage contract: NULL or a NUL-terminated string valid during the
        // call (the suite records what it gets; a bad pointer is the FMU's crash, in a child).
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
}

/// The suite's `fmi3LogMessageCallback`. It never dereferences `env`.
pub extern "C" fn log_message(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        let r = Record3 {
            env: env as usize,
            status,
            category: opt_string(category),
            message: opt_string(message),
        };
        lock(&LOG).push(r);
    });
}

/// The records with environment `env` so far, removed; and those of environments that belong
/// to no live instance (also removed: each is reported once).
fn take_records(env: usize) -> (Vec<Record3>, Vec<Record3>) {
    let live = lock(&LIVE).clone();
    let mut log = lock(&LOG);
    let (mut mine, mut stray, mut keep) = (Vec::new(), Vec::new(), Vec::new());
    for r in log.drain(..) {
        if r.env == env {
            mine.push(r);
        } else if live.contains(&r.env) {
            keep.push(r);
        } else {
            stray.push(r);
        }
    }
    *log = keep;
    (mine, stray)
}

/// Whether `raw` is a well-formed FMI 3.0 message: every `#` is part of `##` (a literal `#`)
/// or of a value reference `#<digits>#`.
pub fn escapes_ok(raw: &str) -> Result<(), String> {
    let b = raw.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i] != b'#' {
            i += 1;
            continue;
        }
        if b.get(i + 1) == Some(&b'#') {
            i += 2;
            continue;
        }
        let digits = b[i + 1..].iter().take_while(|c| c.is_ascii_digit()).count();
        if digits > 0 && b.get(i + 1 + digits) == Some(&b'#') {
            i += digits + 2;
            continue;
        }
        return Err(format!(
            "a lone '#' at byte {i} of {raw:?}: FMI 3.0 writes a literal '#' as \"##\" (a single '#' delimits a value reference)"
        ));
    }
    Ok(())
}

/// The texts among `texts` that contain a `#` (what the FMU must escape when it quotes them).
pub fn tainted<'a>(texts: impl IntoIterator<Item = Option<&'a [u8]>>) -> Vec<String> {
    texts
        .into_iter()
        .flatten()
        .filter(|t| t.contains(&b'#'))
        .map(|t| String::from_utf8_lossy(t).into_owned())
        .collect()
}

/// What every `logMessage` call must look like: the instance's environment passed back, a
/// category, a message, a status that is an `fmi3Status`, FMI 3.0's escapes (a literal `#` as
/// `##`), and no importer text (`tainted`) quoted without escaping.
pub fn check_records(records: &[Record3], env: usize, tainted: &[String]) -> Result<(), String> {
    for r in records {
        let msg = r.message.as_deref().unwrap_or("<NULL>");
        if r.env != env {
            return Err(format!(
                "logMessage called with instanceEnvironment {:#x}, not the instance's {env:#x} ({msg})",
                r.env
            ));
        }
        if r.category.is_none() {
            return Err(format!("logMessage called with a NULL category ({msg})"));
        }
        if !(0..=4).contains(&r.status) {
            return Err(format!(
                "logMessage called with status {}, not an fmi3Status ({msg})",
                r.status
            ));
        }
        let Some(raw) = r.message.as_deref() else {
            return Err("logMessage called with a NULL message".into());
        };
        escapes_ok(raw)?;
        for t in tainted {
            let escaped = t.replace('#', "##");
            if raw.contains(t.as_str()) && !raw.contains(&escaped) {
                return Err(format!(
                    "the importer's text {t:?} quoted without FMI 3.0's escape (a literal '#' is \"##\"): {raw:?}"
                ));
            }
        }
    }
    Ok(())
}

/// A non-OK status must have been explained through `logMessage`: Warning, Error and Fatal
/// always, Discard when `loggingOn` was true (FMI 3.0 §2.2.3: "Function logMessage should be
/// called by the FMU with further information before returning this status, respecting the
/// current logging settings").
pub fn explained(
    what: &str,
    got: i32,
    records: &[Record3],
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
                        .map(|r| format!("[{}] {}", status_name(r.status), r.text()))
                        .collect::<Vec<_>>()
                        .join(" | ")
                )
            }
        ));
    }
    Ok(())
}

// ----- instances ----------------------------------------------------------------------------

/// The arguments of `fmi3InstantiateCoSimulation`, each of which a case may replace.
pub struct Args3 {
    pub name: Option<CString>,
    pub token: Option<CString>,
    pub resources: Option<CString>,
    pub visible: u8,
    pub logging_on: u8,
    pub event_mode_used: u8,
    pub early_return_allowed: u8,
    pub required: Vec<u32>,
    /// `logMessage` given (else NULL).
    pub logger: bool,
}

impl Args3 {
    /// What a correct importer passes.
    pub fn valid(t: &Target3, name: &str) -> Args3 {
        Args3 {
            name: Some(CString::new(name).expect("instance name without NUL")),
            token: Some(t.token_c()),
            resources: Some(t.resources_c()),
            visible: FMI3_FALSE,
            logging_on: FMI3_FALSE,
            event_mode_used: FMI3_FALSE,
            early_return_allowed: FMI3_FALSE,
            required: Vec::new(),
            logger: true,
        }
    }

    pub fn logging(mut self, on: bool) -> Self {
        self.logging_on = if on { FMI3_TRUE } else { FMI3_FALSE };
        self
    }
}

/// The result of an instantiation: the instance, or NULL with what was logged and the result of
/// [`check_records`] on it.
pub enum Instantiated3<'t> {
    Ok(Inst3<'t>),
    Null {
        records: Vec<Record3>,
        hygiene: Result<(), String>,
    },
}

/// A unique address per instance, its `instanceEnvironment`.
fn new_env() -> Box<u64> {
    Box::new(0x5EED_F3F3)
}

/// One FMI 3.0 instance with its own environment; `fmi3FreeInstance` on drop.
pub struct Inst3<'t> {
    pub t: &'t Target3,
    pub c: Instance,
    pub logging_on: bool,
    /// Whether `logMessage` was given (a NULL one cannot explain anything).
    pub has_logger: bool,
    tainted: RefCell<Vec<String>>,
    env: Box<u64>,
}

/// Which instantiation function.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    CoSimulation,
    ModelExchange,
    ScheduledExecution,
}

impl<'t> Inst3<'t> {
    /// A correct instantiation (logging off), or the reason it failed.
    pub fn new(t: &'t Target3, name: &str) -> Result<Inst3<'t>, String> {
        Inst3::with(t, Args3::valid(t, name))
    }

    /// A correct instantiation with `loggingOn = true`.
    pub fn logging(t: &'t Target3, name: &str) -> Result<Inst3<'t>, String> {
        Inst3::with(t, Args3::valid(t, name).logging(true))
    }

    pub fn with(t: &'t Target3, args: Args3) -> Result<Inst3<'t>, String> {
        match Inst3::instantiate(t, args, Kind::CoSimulation) {
            Instantiated3::Ok(i) => {
                let _ = i.take_log();
                Ok(i)
            }
            Instantiated3::Null { records, .. } => Err(format!(
                "fmi3InstantiateCoSimulation returned NULL: {}",
                records
                    .iter()
                    .map(Record3::text)
                    .collect::<Vec<_>>()
                    .join(" | ")
            )),
        }
    }

    /// An instantiation with exactly these arguments (`kind`: the function; Model Exchange
    /// and Scheduled Execution take the arguments they have).
    pub fn instantiate(t: &'t Target3, args: Args3, kind: Kind) -> Instantiated3<'t> {
        let env = new_env();
        let env_addr = &*env as *const u64 as usize;
        lock(&LIVE).push(env_addr);
        let opt = |s: &Option<CString>| s.as_ref().map_or(ptr::null(), |s| s.as_ptr());
        let logger = args
            .logger
            .then_some(log_message as importer::ffi3::LogMessageCallback);
        let env_ptr = env_addr as *mut c_void;
        let (req, nreq) = if args.required.is_empty() {
            (ptr::null(), 0)
        } else {
            (args.required.as_ptr(), args.required.len())
        };
        // SAFETY: every string is NULL or a NUL-terminated CString alive during the call; the
        // required array holds `nreq` value references; the environment is an address the
        // suite owns (never dereferenced, the Inst3 keeps it until after fmi3FreeInstance);
        // logMessage is NULL or the suite's plain C function.
        let c = unsafe {
            match kind {
                Kind::CoSimulation => (t.api.fmi3InstantiateCoSimulation)(
                    opt(&args.name),
                    opt(&args.token),
                    opt(&args.resources),
                    args.visible,
                    args.logging_on,
                    args.event_mode_used,
                    args.early_return_allowed,
                    req,
                    nreq,
                    env_ptr,
                    logger,
                    None,
                ),
                Kind::ModelExchange => match t.api.fmi3InstantiateModelExchange {
                    Some(f) => f(
                        opt(&args.name),
                        opt(&args.token),
                        opt(&args.resources),
                        args.visible,
                        args.logging_on,
                        env_ptr,
                        logger,
                    ),
                    None => ptr::null_mut(),
                },
                Kind::ScheduledExecution => match t.api.fmi3InstantiateScheduledExecution {
                    Some(f) => f(
                        opt(&args.name),
                        opt(&args.token),
                        opt(&args.resources),
                        args.visible,
                        args.logging_on,
                        env_ptr,
                        logger,
                        None,
                        None,
                        None,
                    ),
                    None => ptr::null_mut(),
                },
            }
        };
        let texts = tainted([
            args.name.as_ref().map(|n| n.as_bytes()),
            args.token.as_ref().map(|n| n.as_bytes()),
            args.resources.as_ref().map(|n| n.as_bytes()),
        ]);
        if c.is_null() {
            let (records, stray) = take_records(env_addr);
            lock(&LIVE).retain(|e| *e != env_addr);
            let hygiene =
                check_records(&records, env_addr, &texts).and_then(|()| match stray.first() {
                    Some(r) => Err(format!(
                        "logMessage called with instanceEnvironment {:#x}, not the one passed ({})",
                        r.env,
                        r.text()
                    )),
                    None => Ok(()),
                });
            return Instantiated3::Null { records, hygiene };
        }
        Instantiated3::Ok(Inst3 {
            t,
            c,
            logging_on: args.logging_on != 0,
            has_logger: args.logger,
            tainted: RefCell::new(texts),
            env,
        })
    }

    fn env_addr(&self) -> usize {
        &*self.env as *const u64 as usize
    }

    /// Remembers a text the suite passed (a string value) that contains `#`.
    pub fn taint(&self, text: &str) {
        self.tainted
            .borrow_mut()
            .extend(tainted([Some(text.as_bytes())]));
    }

    /// The records logged since the last `take_log`/`expect` (and a failure for any logged
    /// with an environment of no live instance).
    pub fn take_log(&self) -> Vec<Record3> {
        take_records(self.env_addr()).0
    }

    /// Checks the records logged since the last check ([`check_records`]) and that `got` is
    /// one of `allowed`, with a logged explanation for a non-OK status.
    pub fn expect(&self, what: &str, got: i32, allowed: &[i32]) -> Result<i32, String> {
        let (records, stray) = take_records(self.env_addr());
        if let Some(r) = stray.first() {
            return Err(format!(
                "{what}: logMessage called with instanceEnvironment {:#x}, which is no instance's ({})",
                r.env,
                r.text()
            ));
        }
        check_records(&records, self.env_addr(), &self.tainted.borrow())
            .map_err(|e| format!("{what}: {e}"))?;
        if !allowed.contains(&got) {
            let said = records
                .iter()
                .map(Record3::text)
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

    /// [`Inst3::expect`] with [`SUCCESS`].
    pub fn ok(&self, what: &str, got: i32) -> Result<i32, String> {
        self.expect(what, got, SUCCESS)
    }

    // ----- lifecycle -------------------------------------------------------------------------

    pub fn enter(&self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> i32 {
        // SAFETY: `c` is this instance's live instance; no pointer arguments.
        unsafe {
            (self.t.api.fmi3EnterInitializationMode)(
                self.c,
                u8::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                u8::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn exit(&self) -> i32 {
        // SAFETY: live instance, no pointers.
        unsafe { (self.t.api.fmi3ExitInitializationMode)(self.c) }
    }

    pub fn terminate(&self) -> i32 {
        // SAFETY: live instance, no pointers.
        unsafe { (self.t.api.fmi3Terminate)(self.c) }
    }

    pub fn reset(&self) -> i32 {
        // SAFETY: live instance, no pointers.
        unsafe { (self.t.api.fmi3Reset)(self.c) }
    }

    /// `fmi3DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true)` and its out-arguments
    /// (pre-filled with 0xAA bytes, so that what the FMU did not write shows).
    pub fn do_step(&self, t: f64, h: f64) -> (i32, StepOut) {
        let mut o = StepOut::unwritten();
        // SAFETY: live instance; four out-pointers to distinct locals.
        let s = unsafe {
            (self.t.api.fmi3DoStep)(
                self.c,
                t,
                h,
                FMI3_TRUE,
                &mut o.event,
                &mut o.terminate,
                &mut o.early,
                &mut o.last,
            )
        };
        (s, o)
    }

    /// [`Inst3::do_step`]'s status only.
    pub fn step(&self, t: f64, h: f64) -> i32 {
        self.do_step(t, h).0
    }

    // ----- values ----------------------------------------------------------------------------
    //
    // `get_*` return every element (an array's all, FMI 3.0's nValues); `set_*` take either
    // every element or one value per value reference, which is then set on each element of
    // an array ([`Inst3::per_element`]).

    /// The number of elements `vrs` address (an unknown value reference counts 1).
    pub fn elements(&self, vrs: &[u32]) -> usize {
        vrs.iter()
            .map(|vr| {
                self.t
                    .vars
                    .iter()
                    .find(|v| v.vr == *vr)
                    .map_or(1, |v| v.len)
            })
            .sum()
    }

    /// `values` per element: as given if there is one per element, else (one per value
    /// reference) each repeated over its variable's elements.
    pub fn per_element<T: Clone>(&self, vrs: &[u32], values: &[T]) -> Vec<T> {
        if values.len() != vrs.len() || self.elements(vrs) == vrs.len() {
            return values.to_vec();
        }
        vrs.iter()
            .zip(values)
            .flat_map(|(vr, x)| std::iter::repeat_n(x.clone(), self.elements(&[*vr])))
            .collect()
    }

    pub fn get_f64(&self, vrs: &[u32]) -> (i32, Vec<f64>) {
        let mut out = vec![0.0; self.elements(vrs)];
        // SAFETY: `vrs` and `out` hold the lengths passed.
        let s = unsafe {
            (self.t.api.fmi3GetFloat64)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        (s, out)
    }

    pub fn set_f64(&self, vrs: &[u32], values: &[f64]) -> i32 {
        let values = &self.per_element(vrs, values)[..];
        // SAFETY: the arrays hold the lengths passed.
        unsafe {
            (self.t.api.fmi3SetFloat64)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    pub fn get_i32(&self, vrs: &[u32]) -> (i32, Vec<i32>) {
        let mut out = vec![0; self.elements(vrs)];
        // SAFETY: `vrs` and `out` hold the lengths passed.
        let s = unsafe {
            (self.t.api.fmi3GetInt32)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
        };
        (s, out)
    }

    pub fn set_i32(&self, vrs: &[u32], values: &[i32]) -> i32 {
        let values = &self.per_element(vrs, values)[..];
        // SAFETY: the arrays hold the lengths passed.
        unsafe {
            (self.t.api.fmi3SetInt32)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    pub fn get_bool(&self, vrs: &[u32]) -> (i32, Vec<u8>) {
        let mut out = vec![0xAAu8; self.elements(vrs)];
        // SAFETY: `vrs` and `out` hold the lengths passed.
        let s = unsafe {
            (self.t.api.fmi3GetBoolean)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        (s, out)
    }

    pub fn set_bool(&self, vrs: &[u32], values: &[u8]) -> i32 {
        let values = &self.per_element(vrs, values)[..];
        // SAFETY: the arrays hold the lengths passed.
        unsafe {
            (self.t.api.fmi3SetBoolean)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    /// The strings copied out at once (`None` for a NULL one).
    pub fn get_string(&self, vrs: &[u32]) -> (i32, Vec<Option<String>>) {
        let mut out: Vec<*const c_char> = vec![ptr::null(); self.elements(vrs)];
        // SAFETY: `vrs` and `out` hold the lengths passed.
        let s = unsafe {
            (self.t.api.fmi3GetString)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
        };
        let strings = out
            .iter()
            .map(|p| (s == OK || s == WARNING).then(|| opt_string(*p)).flatten())
            .collect();
        (s, strings)
    }

    pub fn set_string(&self, vrs: &[u32], values: &[&str]) -> i32 {
        let values = &self.per_element(vrs, values)[..];
        let owned: Vec<CString> = values
            .iter()
            .map(|v| CString::new(*v).expect("no NUL in the suite's strings"))
            .collect();
        for v in values {
            self.taint(v);
        }
        let ptrs: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: the arrays hold the lengths passed; the strings outlive the call.
        unsafe {
            (self.t.api.fmi3SetString)(self.c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr(), ptrs.len())
        }
    }

    /// A variable set to `value` with the function of its type.
    pub fn set_value(&self, v: &Var3, value: &Start3) -> i32 {
        match value {
            Start3::Float64(x) => self.set_f64(&[v.vr], &[*x]),
            Start3::Int32(x) => self.set_i32(&[v.vr], &[*x]),
            Start3::Boolean(x) => self.set_bool(&[v.vr], &[u8::from(*x)]),
            Start3::String(x) => self.set_string(&[v.vr], &[x]),
        }
    }

    // ----- FMU state -------------------------------------------------------------------------

    pub fn get_state(&self, s: &mut FmuStatePtr) -> i32 {
        // SAFETY: `s` is a valid out-pointer (NULL or a state of this instance in it).
        unsafe { (self.t.api.fmi3GetFMUState)(self.c, s) }
    }

    pub fn set_state(&self, s: FmuStatePtr) -> i32 {
        // SAFETY: `s` is NULL or a state of this FMU (or readable foreign memory in the cases
        // that test its refusal).
        unsafe { (self.t.api.fmi3SetFMUState)(self.c, s) }
    }

    pub fn free_state(&self, s: &mut FmuStatePtr) -> i32 {
        // SAFETY: `s` points to NULL or a live state of this instance.
        unsafe { (self.t.api.fmi3FreeFMUState)(self.c, s) }
    }

    /// `fmi3SerializedFMUStateSize` + `fmi3SerializeFMUState`.
    pub fn serialize(&self, s: FmuStatePtr) -> Result<Vec<u8>, String> {
        let mut size = 0usize;
        // SAFETY: `s` is a live state; `size` a valid out-pointer.
        let st = unsafe { (self.t.api.fmi3SerializedFMUStateSize)(self.c, s, &mut size) };
        self.ok("fmi3SerializedFMUStateSize", st)?;
        let mut buf = vec![0u8; size];
        // SAFETY: `buf` holds `size` bytes.
        let st = unsafe { (self.t.api.fmi3SerializeFMUState)(self.c, s, buf.as_mut_ptr(), size) };
        self.ok("fmi3SerializeFMUState", st)?;
        Ok(buf)
    }

    pub fn deserialize(&self, bytes: &[u8], s: &mut FmuStatePtr) -> i32 {
        // SAFETY: `bytes` is readable for its length; `s` a valid out-pointer.
        unsafe { (self.t.api.fmi3DeserializeFMUState)(self.c, bytes.as_ptr(), bytes.len(), s) }
    }
}

impl Drop for Inst3<'_> {
    fn drop(&mut self) {
        // SAFETY: `c` is this instance, freed exactly once here; the environment box lives
        // until after this body.
        unsafe { (self.t.api.fmi3FreeInstance)(self.c) };
        let env = self.env_addr();
        let _ = take_records(env);
        lock(&LIVE).retain(|e| *e != env);
    }
}

/// The four out-arguments of `fmi3DoStep`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOut {
    pub event: u8,
    pub terminate: u8,
    pub early: u8,
    pub last: f64,
}

impl StepOut {
    /// Every byte 0xAA: what the FMU did not write.
    pub fn unwritten() -> StepOut {
        StepOut {
            event: 0xAA,
            terminate: 0xAA,
            early: 0xAA,
            last: f64::from_bits(0xAAAA_AAAA_AAAA_AAAA),
        }
    }

    /// The rules for a Co-Simulation instance without Event Mode and without early return:
    /// each flag written as 0 or 1, `eventHandlingNeeded` and `earlyReturn` false, and
    /// `lastSuccessfulTime` written.
    pub fn check(&self, what: &str) -> Result<(), String> {
        for (name, b) in [
            ("eventHandlingNeeded", self.event),
            ("terminateSimulation", self.terminate),
            ("earlyReturn", self.early),
        ] {
            if b > 1 {
                return Err(format!(
                    "{what}: {name} = {b:#04x}, not written as an fmi3Boolean (0 or 1)"
                ));
            }
        }
        if self.event != 0 {
            return Err(format!(
                "{what}: eventHandlingNeeded = true, but the instance has no Event Mode (eventModeUsed = false)"
            ));
        }
        if self.early != 0 {
            return Err(format!(
                "{what}: earlyReturn = true, but earlyReturnAllowed = false"
            ));
        }
        if self.last.to_bits() == 0xAAAA_AAAA_AAAA_AAAA {
            return Err(format!("{what}: lastSuccessfulTime not written"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes() {
        assert!(escapes_ok("plain").is_ok());
        assert!(escapes_ok("a ## b").is_ok());
        assert!(escapes_ok("#12# is x").is_ok());
        assert!(escapes_ok("####").is_ok());
        assert!(escapes_ok("a # b").is_err());
        assert!(escapes_ok("end #").is_err());
        assert!(escapes_ok("#12 x").is_err());
        assert!(escapes_ok("###").is_err());
    }

    #[test]
    fn unescaped_importer_text_is_found() {
        let rec = |m: &str| Record3 {
            env: 1,
            status: OK,
            category: Some("c".into()),
            message: Some(m.into()),
        };
        let t = vec!["a#1#b".to_string()];
        assert!(check_records(&[rec("name a##1##b")], 1, &t).is_ok());
        assert!(check_records(&[rec("name a#1#b")], 1, &t).is_err());
        assert!(check_records(&[rec("x")], 2, &t).is_err());
    }

    #[test]
    fn settable_per_state() {
        let var = |c, v, i| Var3 {
            name: "x".into(),
            vr: 0,
            len: 1,
            base: Base3::Float64,
            causality: c,
            variability: v,
            initial: i,
            start: None,
            int_range: (None, None),
        };
        use Causality as C;
        use State3 as S;
        use Variability as V;
        let fixed = var(C::Parameter, V::Fixed, Some(Initial::Exact));
        let input = var(C::Input, V::Continuous, Some(Initial::Exact));
        let output = var(C::Output, V::Continuous, Some(Initial::Calculated));
        let time = var(C::Independent, V::Continuous, None);
        assert!(fixed.settable_in(S::Instantiated) && fixed.settable_in(S::InitializationMode));
        assert!(!fixed.settable_in(S::StepMode));
        for s in [S::Instantiated, S::InitializationMode, S::StepMode] {
            assert!(input.settable_in(s) && !output.settable_in(s) && !time.settable_in(s));
        }
        assert!(!input.settable_in(S::Terminated) && !input.settable_in(S::TerminatedAfterError));
    }
}
