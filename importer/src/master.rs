//! A fixed-step co-simulation master for FMI 2.0 Co-Simulation instances.
//!
//! A [`System`] holds named instances (of one or several FMUs), connections
//! `"src.output" → "dst.input"` (Real → Real, Integer/Enumeration → Integer/Enumeration,
//! Boolean → Boolean), start values, input functions of time, and a [`Recorder`].
//!
//! # Semantics, exactly
//!
//! Instances are numbered `0..n` in the order of [`System::add`]. Times: `t_0` is the start
//! time given to [`System::initialize`], and each [`System::step`]`(h)` goes from the current
//! time `t` to `t + h`, the new time being the floating-point sum `t + h` (so `n` steps of `h`
//! reach `t_0 + h + h + …`, accumulated, not `t_0 + n·h`).
//!
//! **Initialisation** ([`System::initialize`]`(t_0, t_end)`):
//! 1. for each instance in order: its [`System::set_start`] values (in the order given, with
//!    `fmi2Set*`), then `fmi2SetupExperiment(tolerance, t_0, t_end)`;
//! 2. for each instance in order: `fmi2EnterInitializationMode`;
//! 3. every input function is evaluated at `t_0` and its input set;
//! 4. connections are propagated once: Gauss–Seidel — for each instance `k` in order, each input
//!    of `k` is set from its source's output as read at that moment (sources `< k` have
//!    already received their inputs, sources `≥ k` not yet); Jacobi — every source output is
//!    read first, then every input set;
//! 5. for each instance in order: `fmi2ExitInitializationMode`;
//! 6. the recorder takes its first row at `t_0`.
//!
//! **Gauss–Seidel step** `t → t + h`: for `k = 0, 1, …, n-1` in order:
//! 1. each input function of instance `k` is evaluated at `t` (zero-order hold over the step);
//! 2. the outputs that feed `k`'s connected inputs are read with `fmi2Get*` (one call per
//!    source instance and type): a source `j < k` has already done its `fmi2DoStep` of this
//!    macro step, so `k` sees its output **at `t + h`**; a source `j > k` has not, so `k` sees
//!    its output **at `t`**;
//! 3. all of `k`'s inputs are set, one `fmi2Set*` call per type: the input functions' values
//!    (String ones each on its own), then the connected inputs in the order they were
//!    connected;
//! 4. `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true)` on `k`.
//!
//! If `k` feeds one of its own inputs, steps 2–3 run as "set the input functions, then for each
//! source in turn read it and set its connections", so that `k`'s own outputs (direct
//! feedthrough) are read after the inputs set before them; `k` sees its own output at `t`.
//!
//! So instance `k`'s `doStep(t → t+h)` sees the outputs of instances `< k` at `t + h` and of
//! instances `≥ k` at `t`. A native simulation reproduces this bit for bit by updating the
//! subsystems in the same order, each one reading the newest values of the others.
//!
//! **Jacobi step** `t → t + h`:
//! 1. every connected source output of every instance is read (all at `t`: nobody has stepped);
//! 2. for `k = 0, 1, …, n-1`: the input functions of `k` are evaluated at `t`, all of `k`'s
//!    inputs are set (input functions, then connections from the values of 1.; one `fmi2Set*`
//!    call per type, as above), and `fmi2DoStep(t, h, true)` is called.
//!
//! So every instance sees every other instance's outputs at `t`.
//!
//! Values are transferred unchanged (an `f64` bit for bit, an `i32`, a `bool` as
//! `fmi2True`/`fmi2False`). Several connections between the same pair of instances are read
//! with one `fmi2Get*` call per type, in the order they were connected. The Real outputs of a
//! source that feed any instance are read together, with one `fmi2GetReal`, and reused for
//! its other destinations as long as the source has not been set or stepped since (within
//! one step or the initial propagation): a source feeding several instances is read once,
//! with the same values as reading it for each. The inputs of one
//! instance are set with one `fmi2Set*` call per type. (Setting an input does not change
//! another instance's outputs, so reading all sources before setting gives the same values
//! as reading and setting source by source.)
//!
//! **Recording**: after initialisation (time `t_0`) and then after every `m`-th step
//! ([`System::set_record_every`], default 1), every recorded variable is read with `fmi2Get*`
//! once all instances have completed that step. An input is recorded as its FMU reports it:
//! under Gauss–Seidel an input fed by an instance later in the order then still holds the value
//! it was given during the step (the source's output at `t`).
//!
//! An `fmi2Discard`, `fmi2Error` or `fmi2Fatal` from any call aborts the step (later instances
//! are not stepped) and leaves the system failed: further steps are refused.

use std::fmt;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::ops::Range;
use std::path::Path;

use model_description::{Causality, TypeKind, Variability};

use crate::error::{FmiError, ImportError};
use crate::instance::Instance;

/// The order in which instances are stepped and see each other's outputs (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Algorithm {
    /// Sequential: each instance sees the newest outputs of the instances before it.
    #[default]
    GaussSeidel,
    /// Parallel: each instance sees every output as it was at the start of the step.
    Jacobi,
}

/// A value of a variable.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl Value {
    fn kind(&self) -> Kind {
        match self {
            Value::Real(_) => Kind::Real,
            Value::Integer(_) => Kind::Integer,
            Value::Boolean(_) => Kind::Boolean,
            Value::String(_) => Kind::String,
        }
    }

    /// The value as a number (Boolean as 0/1); `None` for a String.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Real(x) => Some(*x),
            Value::Integer(i) => Some(f64::from(*i)),
            Value::Boolean(b) => Some(if *b { 1.0 } else { 0.0 }),
            Value::String(_) => None,
        }
    }
}

impl From<f64> for Value {
    fn from(x: f64) -> Self {
        Value::Real(x)
    }
}
impl From<i32> for Value {
    fn from(x: i32) -> Self {
        Value::Integer(x)
    }
}
impl From<bool> for Value {
    fn from(x: bool) -> Self {
        Value::Boolean(x)
    }
}
impl From<&str> for Value {
    fn from(x: &str) -> Self {
        Value::String(x.into())
    }
}
impl From<String> for Value {
    fn from(x: String) -> Self {
        Value::String(x)
    }
}

/// The access type of a variable (Enumeration is accessed as Integer).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Real,
    Integer,
    Boolean,
    String,
}

impl Kind {
    fn of(t: TypeKind) -> Kind {
        match t {
            TypeKind::Real => Kind::Real,
            TypeKind::Integer | TypeKind::Enumeration => Kind::Integer,
            TypeKind::Boolean => Kind::Boolean,
            TypeKind::String => Kind::String,
        }
    }
    fn name(self) -> &'static str {
        match self {
            Kind::Real => "Real",
            Kind::Integer => "Integer",
            Kind::Boolean => "Boolean",
            Kind::String => "String",
        }
    }
}

/// Why the master refused or failed.
#[derive(Debug)]
#[non_exhaustive]
pub enum MasterError {
    /// Two instances with the same name.
    DuplicateInstance(String),
    /// An instance name that is empty or contains a `.`.
    InvalidInstanceName(String),
    /// A variable path without `.` or naming no added instance.
    UnknownInstance { path: String },
    /// The instance exists, its FMU has no such variable.
    UnknownVariable { path: String, source: ImportError },
    /// The variable cannot be used this way (wrong causality, type, variability).
    BadVariable { path: String, reason: String },
    /// The input is already fed by a connection or an input function.
    AlreadyDriven { input: String, by: String },
    /// The call is not allowed now (e.g. `connect` after `initialize`, `step` before it).
    Phase(String),
    /// An FMU call failed.
    Fmi {
        /// What the master was doing.
        during: String,
        error: FmiError,
    },
    /// Writing results failed.
    Io(io::Error),
}

impl fmt::Display for MasterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MasterError::DuplicateInstance(n) => write!(f, "an instance named \"{n}\" exists"),
            MasterError::InvalidInstanceName(n) => write!(
                f,
                "invalid instance name \"{n}\": must be non-empty and contain no '.'"
            ),
            MasterError::UnknownInstance { path } => write!(
                f,
                "\"{path}\" does not name a variable of an added instance (expected \
                 \"instance.variable\")"
            ),
            MasterError::UnknownVariable { path, source } => write!(f, "\"{path}\": {source}"),
            MasterError::BadVariable { path, reason } => write!(f, "\"{path}\": {reason}"),
            MasterError::AlreadyDriven { input, by } => {
                write!(f, "input \"{input}\" is already driven by {by}")
            }
            MasterError::Phase(m) => f.write_str(m),
            MasterError::Fmi { during, error } => write!(f, "{during}: {error}"),
            MasterError::Io(e) => write!(f, "writing results: {e}"),
        }
    }
}

impl std::error::Error for MasterError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            MasterError::UnknownVariable { source, .. } => Some(source),
            MasterError::Fmi { error, .. } => Some(error),
            MasterError::Io(e) => Some(e),
            _ => None,
        }
    }
}

impl From<io::Error> for MasterError {
    fn from(e: io::Error) -> Self {
        MasterError::Io(e)
    }
}

type Result<T> = std::result::Result<T, MasterError>;

#[derive(Debug, Clone, Copy)]
struct Port {
    node: usize,
    vr: u32,
    kind: Kind,
}

struct Resolved {
    port: Port,
    causality: Causality,
    variability: Variability,
}

struct Node {
    name: String,
    instance: Instance,
}

struct Connection {
    from: Port,
    to: Port,
}

type InputFnBox = Box<dyn FnMut(f64) -> Value + Send>;

struct InputFn {
    to: Port,
    path: String,
    f: InputFnBox,
}

struct Start {
    port: Port,
    path: String,
    value: Value,
}

enum Buf {
    Real(Vec<f64>),
    Integer(Vec<i32>),
    Boolean(Vec<bool>),
}

impl Buf {
    fn new(kind: Kind, n: usize) -> Buf {
        match kind {
            Kind::Real => Buf::Real(vec![0.0; n]),
            Kind::Integer => Buf::Integer(vec![0; n]),
            Kind::Boolean | Kind::String => Buf::Boolean(vec![false; n]),
        }
    }
}

/// The connections from one source instance into one destination instance, of one type.
struct Transfer {
    src: usize,
    dst: usize,
    src_vrs: Vec<u32>,
    dst_vrs: Vec<u32>,
    buf: Buf,
    /// Real transfers: where each of `src_vrs` sits in the source's [`ReadCache`].
    at: Vec<usize>,
}

/// The Real outputs of one instance that feed any connection, read with one `fmi2GetReal`
/// and reused by every transfer from it until the instance changes: the master invalidates it
/// at every `fmi2Set*` and `fmi2DoStep` on the instance, and at the start of each step and of
/// the initial propagation (so nothing done between steps can make it stale).
#[derive(Default)]
struct ReadCache {
    vrs: Vec<u32>,
    values: Vec<f64>,
    fresh: std::cell::Cell<bool>,
}

/// Everything set on one instance before its `fmi2DoStep`, one buffer per type: the values of
/// its Real/Integer/Boolean input functions first, then its connected inputs in transfer order.
#[derive(Default)]
struct InputBatch {
    real_vrs: Vec<u32>,
    real: Vec<f64>,
    int_vrs: Vec<u32>,
    int: Vec<i32>,
    bool_vrs: Vec<u32>,
    boolean: Vec<bool>,
    /// Per input function of the instance (index in `System::inputs`): its slot in the buffer
    /// of its type (String inputs have none: they are set one by one).
    fn_slots: Vec<(usize, Option<usize>)>,
    /// Per transfer into the instance: its first slot in the buffer of its type.
    transfer_slots: Vec<(usize, usize)>,
    /// A connection from the instance into itself: then each connection is read and set in
    /// turn (its feedthrough must see the inputs set before), as without batching.
    self_fed: bool,
}

/// Recorded variables of one instance and one type.
struct RecGroup {
    node: usize,
    kind: Kind,
    vrs: Vec<u32>,
    cols: Vec<usize>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Setup,
    Running,
    Failed,
    Terminated,
}

/// A co-simulation of connected FMU instances (see the [module docs](self) for the exact
/// semantics).
pub struct System {
    nodes: Vec<Node>,
    connections: Vec<Connection>,
    inputs: Vec<InputFn>,
    starts: Vec<Start>,
    recorded: Vec<(String, Port)>,
    algorithm: Algorithm,
    tolerance: Option<f64>,
    record_every: u64,
    phase: Phase,
    time: f64,
    steps: u64,
    transfers: Vec<Transfer>,
    transfers_into: Vec<Range<usize>>,
    read_cache: Vec<ReadCache>,
    inputs_of: Vec<Vec<usize>>,
    batches: Vec<InputBatch>,
    rec_groups: Vec<RecGroup>,
    recorder: Recorder,
}

impl Default for System {
    fn default() -> Self {
        System::new()
    }
}

impl fmt::Debug for System {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("System")
            .field("instances", &self.instance_names())
            .field("connections", &self.connections.len())
            .field("algorithm", &self.algorithm)
            .field("time", &self.time)
            .finish_non_exhaustive()
    }
}

impl System {
    /// An empty system (Gauss–Seidel, no tolerance, recording every step).
    pub fn new() -> System {
        System {
            nodes: Vec::new(),
            connections: Vec::new(),
            inputs: Vec::new(),
            starts: Vec::new(),
            recorded: Vec::new(),
            algorithm: Algorithm::GaussSeidel,
            tolerance: None,
            record_every: 1,
            phase: Phase::Setup,
            time: 0.0,
            steps: 0,
            transfers: Vec::new(),
            transfers_into: Vec::new(),
            read_cache: Vec::new(),
            inputs_of: Vec::new(),
            batches: Vec::new(),
            rec_groups: Vec::new(),
            recorder: Recorder::default(),
        }
    }

    /// Builder form of [`System::set_algorithm`].
    pub fn with_algorithm(mut self, algorithm: Algorithm) -> System {
        self.algorithm = algorithm;
        self
    }

    /// Chooses Gauss–Seidel or Jacobi (may be changed between steps).
    pub fn set_algorithm(&mut self, algorithm: Algorithm) {
        self.algorithm = algorithm;
    }

    /// The algorithm in use.
    pub fn algorithm(&self) -> Algorithm {
        self.algorithm
    }

    /// The tolerance passed to `fmi2SetupExperiment` (default: none, `toleranceDefined` false).
    pub fn set_tolerance(&mut self, tolerance: Option<f64>) {
        self.tolerance = tolerance;
    }

    /// Records a row every `m`-th step (and always at `t_0`); `m = 0` is taken as 1.
    pub fn set_record_every(&mut self, m: u64) {
        self.record_every = m.max(1);
    }

    fn require_setup(&self, what: &str) -> Result<()> {
        if self.phase == Phase::Setup {
            Ok(())
        } else {
            Err(MasterError::Phase(format!(
                "{what} is only possible before initialize()"
            )))
        }
    }

    /// Adds an instance under `name` (non-empty, without `.`). It is stepped after every
    /// instance added before it.
    pub fn add(&mut self, name: &str, instance: Instance) -> Result<()> {
        self.require_setup("add()")?;
        if name.is_empty() || name.contains('.') {
            return Err(MasterError::InvalidInstanceName(name.into()));
        }
        if self.nodes.iter().any(|n| n.name == name) {
            return Err(MasterError::DuplicateInstance(name.into()));
        }
        self.nodes.push(Node {
            name: name.into(),
            instance,
        });
        Ok(())
    }

    fn resolve(&self, path: &str) -> Result<Resolved> {
        let unknown = || MasterError::UnknownInstance { path: path.into() };
        let (inst, var) = path.split_once('.').ok_or_else(unknown)?;
        let node = self
            .nodes
            .iter()
            .position(|n| n.name == inst)
            .ok_or_else(unknown)?;
        let r = self.nodes[node].instance.fmu().vr(var).map_err(|source| {
            MasterError::UnknownVariable {
                path: path.into(),
                source,
            }
        })?;
        Ok(Resolved {
            port: Port {
                node,
                vr: r.value_reference,
                kind: Kind::of(r.kind),
            },
            causality: r.causality,
            variability: r.variability,
        })
    }

    fn driven_by(&self, to: Port) -> Option<String> {
        let same = |p: &Port| p.node == to.node && p.vr == to.vr && p.kind == to.kind;
        if let Some(c) = self.connections.iter().find(|c| same(&c.to)) {
            return Some(format!(
                "a connection from instance \"{}\"",
                self.nodes[c.from.node].name
            ));
        }
        self.inputs
            .iter()
            .find(|i| same(&i.to))
            .map(|_| "an input function".to_string())
    }

    fn resolve_input(&self, path: &str) -> Result<Resolved> {
        let r = self.resolve(path)?;
        if r.causality != Causality::Input {
            return Err(MasterError::BadVariable {
                path: path.into(),
                reason: format!("has causality {:?}, not Input", r.causality),
            });
        }
        if let Some(by) = self.driven_by(r.port) {
            return Err(MasterError::AlreadyDriven {
                input: path.into(),
                by,
            });
        }
        Ok(r)
    }

    /// Connects the output `from` to the input `to` (both `"instance.variable"`; the variable
    /// name may itself contain dots). Types must agree (Enumeration counts as Integer); String
    /// connections are not supported. An input takes at most one connection or input function.
    pub fn connect(&mut self, from: &str, to: &str) -> Result<()> {
        self.require_setup("connect()")?;
        let src = self.resolve(from)?;
        if src.causality != Causality::Output {
            return Err(MasterError::BadVariable {
                path: from.into(),
                reason: format!(
                    "has causality {:?}; only outputs can be connected from",
                    src.causality
                ),
            });
        }
        let dst = self.resolve_input(to)?;
        if src.port.kind == Kind::String {
            return Err(MasterError::BadVariable {
                path: from.into(),
                reason: "String connections are not supported".into(),
            });
        }
        if src.port.kind != dst.port.kind {
            return Err(MasterError::BadVariable {
                path: to.into(),
                reason: format!(
                    "is {} but \"{from}\" is {}",
                    dst.port.kind.name(),
                    src.port.kind.name()
                ),
            });
        }
        self.connections.push(Connection {
            from: src.port,
            to: dst.port,
        });
        Ok(())
    }

    /// Sets `path` to `value` before initialisation (after instantiation, before
    /// `fmi2SetupExperiment`); for parameters and start values of inputs.
    pub fn set_start(&mut self, path: &str, value: impl Into<Value>) -> Result<()> {
        self.require_setup("set_start()")?;
        let value = value.into();
        let r = self.resolve(path)?;
        if r.variability == Variability::Constant || r.causality == Causality::Independent {
            return Err(MasterError::BadVariable {
                path: path.into(),
                reason: format!(
                    "cannot be set (causality {:?}, variability {:?})",
                    r.causality, r.variability
                ),
            });
        }
        if value.kind() != r.port.kind {
            return Err(MasterError::BadVariable {
                path: path.into(),
                reason: format!(
                    "is {}, the start value given is {}",
                    r.port.kind.name(),
                    value.kind().name()
                ),
            });
        }
        self.starts.push(Start {
            port: r.port,
            path: path.into(),
            value,
        });
        Ok(())
    }

    /// Feeds the Real input `path` with `f(t)`, evaluated at `t_0` during initialisation and at
    /// the start `t` of every step (held constant over the step).
    pub fn set_input_fn(
        &mut self,
        path: &str,
        mut f: impl FnMut(f64) -> f64 + Send + 'static,
    ) -> Result<()> {
        let r = self.resolve(path)?;
        if r.port.kind != Kind::Real {
            return Err(MasterError::BadVariable {
                path: path.into(),
                reason: format!(
                    "is {}; use set_input_value_fn for non-Real inputs",
                    r.port.kind.name()
                ),
            });
        }
        self.set_input_value_fn(path, move |t| Value::Real(f(t)))
    }

    /// Like [`System::set_input_fn`] for an input of any type; the function must return a
    /// value of the input's type (checked at every evaluation).
    pub fn set_input_value_fn(
        &mut self,
        path: &str,
        f: impl FnMut(f64) -> Value + Send + 'static,
    ) -> Result<()> {
        self.require_setup("set_input_fn()")?;
        let r = self.resolve_input(path)?;
        self.inputs.push(InputFn {
            to: r.port,
            path: path.into(),
            f: Box::new(f),
        });
        Ok(())
    }

    /// Adds `path` (Real, Integer, Enumeration or Boolean) as a recorder column, named `path`.
    pub fn record(&mut self, path: &str) -> Result<()> {
        self.require_setup("record()")?;
        let r = self.resolve(path)?;
        if r.port.kind == Kind::String {
            return Err(MasterError::BadVariable {
                path: path.into(),
                reason: "String variables cannot be recorded".into(),
            });
        }
        self.recorded.push((path.into(), r.port));
        Ok(())
    }

    /// Records every non-String output of every instance, in instance then ModelVariables
    /// order.
    pub fn record_all_outputs(&mut self) -> Result<()> {
        let mut paths = Vec::new();
        for n in &self.nodes {
            for v in n.instance.fmu().model_description().variables() {
                if v.effective_causality() == Causality::Output && v.type_kind() != TypeKind::String
                {
                    paths.push(format!("{}.{}", n.name, v.name));
                }
            }
        }
        for p in paths {
            self.record(&p)?;
        }
        Ok(())
    }

    fn fmi(&self, node: usize, what: &str, error: FmiError) -> MasterError {
        MasterError::Fmi {
            during: format!(
                "{what} of instance \"{}\" at t = {}",
                self.nodes[node].name, self.time
            ),
            error,
        }
    }

    /// Builds the transfer plan, the input-function index and the recorder groups.
    fn plan(&mut self) {
        let n = self.nodes.len();
        self.transfers.clear();
        self.transfers_into.clear();
        for dst in 0..n {
            let start = self.transfers.len();
            for c in self.connections.iter().filter(|c| c.to.node == dst) {
                let existing = self.transfers[start..].iter_mut().find(|t| {
                    t.src == c.from.node
                        && matches!(
                            (&t.buf, c.from.kind),
                            (Buf::Real(_), Kind::Real)
                                | (Buf::Integer(_), Kind::Integer)
                                | (Buf::Boolean(_), Kind::Boolean)
                        )
                });
                match existing {
                    Some(t) => {
                        t.src_vrs.push(c.from.vr);
                        t.dst_vrs.push(c.to.vr);
                    }
                    None => self.transfers.push(Transfer {
                        src: c.from.node,
                        dst,
                        src_vrs: vec![c.from.vr],
                        dst_vrs: vec![c.to.vr],
                        buf: Buf::new(c.from.kind, 0),
                        at: Vec::new(),
                    }),
                }
            }
            for t in &mut self.transfers[start..] {
                let kind = match t.buf {
                    Buf::Real(_) => Kind::Real,
                    Buf::Integer(_) => Kind::Integer,
                    Buf::Boolean(_) => Kind::Boolean,
                };
                t.buf = Buf::new(kind, t.src_vrs.len());
            }
            self.transfers_into.push(start..self.transfers.len());
        }
        self.read_cache = (0..n).map(|_| ReadCache::default()).collect();
        for t in &mut self.transfers {
            if let Buf::Real(_) = t.buf {
                let cache = &mut self.read_cache[t.src];
                t.at = t
                    .src_vrs
                    .iter()
                    .map(|vr| match cache.vrs.iter().position(|v| v == vr) {
                        Some(p) => p,
                        None => {
                            cache.vrs.push(*vr);
                            cache.vrs.len() - 1
                        }
                    })
                    .collect();
            }
        }
        for c in &mut self.read_cache {
            c.values = vec![0.0; c.vrs.len()];
        }
        self.inputs_of = vec![Vec::new(); n];
        for (i, f) in self.inputs.iter().enumerate() {
            self.inputs_of[f.to.node].push(i);
        }
        self.batches.clear();
        for k in 0..n {
            let mut b = InputBatch::default();
            for &i in &self.inputs_of[k] {
                let to = self.inputs[i].to;
                let slot = match to.kind {
                    Kind::Real => Some(push_slot(&mut b.real_vrs, &[to.vr])),
                    Kind::Integer => Some(push_slot(&mut b.int_vrs, &[to.vr])),
                    Kind::Boolean => Some(push_slot(&mut b.bool_vrs, &[to.vr])),
                    Kind::String => None,
                };
                b.fn_slots.push((i, slot));
            }
            for i in self.transfers_into[k].clone() {
                let t = &self.transfers[i];
                b.self_fed |= t.src == k;
                let slot = match t.buf {
                    Buf::Real(_) => push_slot(&mut b.real_vrs, &t.dst_vrs),
                    Buf::Integer(_) => push_slot(&mut b.int_vrs, &t.dst_vrs),
                    Buf::Boolean(_) => push_slot(&mut b.bool_vrs, &t.dst_vrs),
                };
                b.transfer_slots.push((i, slot));
            }
            b.real = vec![0.0; b.real_vrs.len()];
            b.int = vec![0; b.int_vrs.len()];
            b.boolean = vec![false; b.bool_vrs.len()];
            self.batches.push(b);
        }
        self.rec_groups.clear();
        for (col, (_, p)) in self.recorded.iter().enumerate() {
            match self
                .rec_groups
                .iter_mut()
                .find(|g| g.node == p.node && g.kind == p.kind)
            {
                Some(g) => {
                    g.vrs.push(p.vr);
                    g.cols.push(col);
                }
                None => self.rec_groups.push(RecGroup {
                    node: p.node,
                    kind: p.kind,
                    vrs: vec![p.vr],
                    cols: vec![col],
                }),
            }
        }
        self.recorder = Recorder {
            names: self.recorded.iter().map(|(n, _)| n.clone()).collect(),
            times: Vec::new(),
            rows: Vec::new(),
        };
    }

    /// The outputs of `node` may change (an input set, a step): its cached reads are stale.
    fn touched(&self, node: usize) {
        if let Some(c) = self.read_cache.get(node) {
            c.fresh.set(false);
        }
    }

    fn set_value(&self, port: Port, value: &Value, path: &str) -> Result<()> {
        self.touched(port.node);
        let inst = &self.nodes[port.node].instance;
        let vr = [port.vr];
        let r = match (value, port.kind) {
            (Value::Real(x), Kind::Real) => inst.set_real(&vr, &[*x]),
            (Value::Integer(x), Kind::Integer) => inst.set_integer(&vr, &[*x]),
            (Value::Boolean(x), Kind::Boolean) => inst.set_boolean(&vr, &[*x]),
            (Value::String(x), Kind::String) => inst.set_string(&vr, &[x.as_str()]),
            (v, k) => {
                return Err(MasterError::BadVariable {
                    path: path.into(),
                    reason: format!("is {}, got the value {v:?}", k.name()),
                })
            }
        };
        r.map(|_| ())
            .map_err(|e| self.fmi(port.node, &format!("setting \"{path}\""), e))
    }

    /// Every cached read is stale (at the start of a step or of the initial propagation).
    fn forget_reads(&self) {
        for c in &self.read_cache {
            c.fresh.set(false);
        }
    }

    fn read_transfer(&mut self, i: usize) -> Result<()> {
        let t = &mut self.transfers[i];
        let inst = &self.nodes[t.src].instance;
        let r = match &mut t.buf {
            Buf::Real(b) => {
                let cache = &mut self.read_cache[t.src];
                let r = if cache.fresh.get() {
                    Ok(crate::Status::Ok)
                } else {
                    let r = inst.get_real_into(&cache.vrs, &mut cache.values);
                    cache.fresh.set(r.is_ok());
                    r
                };
                for (slot, &p) in b.iter_mut().zip(&t.at) {
                    *slot = cache.values[p];
                }
                r
            }
            Buf::Integer(b) => inst.get_integer_into(&t.src_vrs, b),
            Buf::Boolean(b) => inst.get_boolean(&t.src_vrs).map(|v| {
                b.copy_from_slice(&v);
                crate::Status::Ok
            }),
        };
        let src = t.src;
        r.map(|_| ())
            .map_err(|e| self.fmi(src, "reading connected outputs", e))
    }

    fn write_transfer(&self, i: usize) -> Result<()> {
        let t = &self.transfers[i];
        self.touched(t.dst);
        let inst = &self.nodes[t.dst].instance;
        let r = match &t.buf {
            Buf::Real(b) => inst.set_real(&t.dst_vrs, b),
            Buf::Integer(b) => inst.set_integer(&t.dst_vrs, b),
            Buf::Boolean(b) => inst.set_boolean(&t.dst_vrs, b),
        };
        r.map(|_| ())
            .map_err(|e| self.fmi(t.dst, "setting connected inputs", e))
    }

    fn apply_inputs(&mut self, node: usize, t: f64) -> Result<()> {
        for k in 0..self.inputs_of[node].len() {
            let i = self.inputs_of[node][k];
            let value = (self.inputs[i].f)(t);
            let input = &self.inputs[i];
            self.set_value(input.to, &value, &input.path)?;
        }
        Ok(())
    }

    /// Sets every input of `node` for the step from `t` (see the module docs): input functions
    /// evaluated at `t`, connected inputs from the transfer buffers (read just before by the
    /// caller), one `fmi2Set*` call per type.
    fn set_batched(&mut self, node: usize, t: f64, read_now: bool) -> Result<()> {
        self.fill_batch(node, t, read_now)?;
        self.write_batch(node, &self.batches[node])
    }

    /// Fills `node`'s batch in place (indexing it, not moving it out and back: it is a dozen
    /// vectors, and this runs for every instance at every step).
    fn fill_batch(&mut self, node: usize, t: f64, read_now: bool) -> Result<()> {
        for j in 0..self.batches[node].fn_slots.len() {
            let (i, slot) = self.batches[node].fn_slots[j];
            let value = (self.inputs[i].f)(t);
            let input = &self.inputs[i];
            let b = &mut self.batches[node];
            match (slot, &value, input.to.kind) {
                (Some(s), Value::Real(x), Kind::Real) => b.real[s] = *x,
                (Some(s), Value::Integer(x), Kind::Integer) => b.int[s] = *x,
                (Some(s), Value::Boolean(x), Kind::Boolean) => b.boolean[s] = *x,
                // String inputs, and values of the wrong type (refused there).
                _ => self.set_value(input.to, &value, &input.path)?,
            }
        }
        for j in 0..self.batches[node].transfer_slots.len() {
            let (i, s) = self.batches[node].transfer_slots[j];
            if read_now {
                self.read_transfer(i)?;
            }
            let b = &mut self.batches[node];
            match &self.transfers[i].buf {
                Buf::Real(v) => b.real[s..s + v.len()].copy_from_slice(v),
                Buf::Integer(v) => b.int[s..s + v.len()].copy_from_slice(v),
                Buf::Boolean(v) => b.boolean[s..s + v.len()].copy_from_slice(v),
            }
        }
        Ok(())
    }

    fn write_batch(&self, node: usize, b: &InputBatch) -> Result<()> {
        self.touched(node);
        let inst = &self.nodes[node].instance;
        let e = |e| self.fmi(node, "setting inputs", e);
        if !b.real_vrs.is_empty() {
            inst.set_real(&b.real_vrs, &b.real).map_err(e)?;
        }
        if !b.int_vrs.is_empty() {
            inst.set_integer(&b.int_vrs, &b.int).map_err(e)?;
        }
        if !b.bool_vrs.is_empty() {
            inst.set_boolean(&b.bool_vrs, &b.boolean).map_err(e)?;
        }
        Ok(())
    }

    fn record_row(&mut self) -> Result<()> {
        let mut row = vec![0.0; self.recorded.len()];
        for g in 0..self.rec_groups.len() {
            let grp = &self.rec_groups[g];
            let inst = &self.nodes[grp.node].instance;
            let values: std::result::Result<Vec<f64>, FmiError> = match grp.kind {
                Kind::Real => inst.get_real(&grp.vrs),
                Kind::Integer => inst
                    .get_integer(&grp.vrs)
                    .map(|v| v.into_iter().map(f64::from).collect()),
                Kind::Boolean => inst
                    .get_boolean(&grp.vrs)
                    .map(|v| v.into_iter().map(|b| if b { 1.0 } else { 0.0 }).collect()),
                Kind::String => Ok(vec![f64::NAN; grp.vrs.len()]),
            };
            let values = values.map_err(|e| self.fmi(grp.node, "recording", e))?;
            for (&col, v) in grp.cols.iter().zip(values) {
                row[col] = v;
            }
        }
        self.recorder.times.push(self.time);
        self.recorder.rows.push(row);
        Ok(())
    }

    /// Runs the initialisation sequence of the module docs at `t_0 = start_time` with
    /// `stopTime = stop_time` (`f64::INFINITY`: no stop time, `stopTimeDefined` false), and
    /// records the first row.
    pub fn initialize(&mut self, start_time: f64, stop_time: f64) -> Result<()> {
        self.require_setup("initialize()")?;
        self.plan();
        self.time = start_time;
        self.steps = 0;
        let result = self.initialize_inner(start_time, stop_time);
        self.phase = if result.is_ok() {
            Phase::Running
        } else {
            Phase::Failed
        };
        result
    }

    fn initialize_inner(&mut self, start_time: f64, stop_time: f64) -> Result<()> {
        let stop = stop_time.is_finite().then_some(stop_time);
        for k in 0..self.nodes.len() {
            for s in self.starts.iter().filter(|s| s.port.node == k) {
                self.set_value(s.port, &s.value, &s.path)?;
            }
            self.nodes[k]
                .instance
                .setup_experiment(self.tolerance, start_time, stop)
                .map_err(|e| self.fmi(k, "fmi2SetupExperiment", e))?;
        }
        for k in 0..self.nodes.len() {
            self.nodes[k]
                .instance
                .enter_initialization_mode()
                .map_err(|e| self.fmi(k, "fmi2EnterInitializationMode", e))?;
        }
        for k in 0..self.nodes.len() {
            self.apply_inputs(k, start_time)?;
        }
        self.forget_reads();
        match self.algorithm {
            Algorithm::GaussSeidel => {
                for k in 0..self.nodes.len() {
                    for i in self.transfers_into[k].clone() {
                        self.read_transfer(i)?;
                        self.write_transfer(i)?;
                    }
                }
            }
            Algorithm::Jacobi => {
                for i in 0..self.transfers.len() {
                    self.read_transfer(i)?;
                }
                for i in 0..self.transfers.len() {
                    self.write_transfer(i)?;
                }
            }
        }
        for k in 0..self.nodes.len() {
            self.nodes[k]
                .instance
                .exit_initialization_mode()
                .map_err(|e| self.fmi(k, "fmi2ExitInitializationMode", e))?;
        }
        self.record_row()
    }

    /// One macro step `t → t + h` with the chosen algorithm (see the module docs).
    pub fn step(&mut self, h: f64) -> Result<()> {
        match self.phase {
            Phase::Running => {}
            Phase::Setup => return Err(MasterError::Phase("step() before initialize()".into())),
            Phase::Failed => {
                return Err(MasterError::Phase(
                    "step() after a failed step or initialisation".into(),
                ))
            }
            Phase::Terminated => return Err(MasterError::Phase("step() after terminate()".into())),
        }
        if !(h > 0.0 && h.is_finite()) {
            return Err(MasterError::Phase(format!(
                "step size must be positive and finite, got {h}"
            )));
        }
        let result = self.step_inner(h);
        if result.is_err() {
            self.phase = Phase::Failed;
        }
        result
    }

    fn step_inner(&mut self, h: f64) -> Result<()> {
        let t = self.time;
        let n = self.nodes.len();
        self.forget_reads();
        if self.algorithm == Algorithm::Jacobi {
            for i in 0..self.transfers.len() {
                self.read_transfer(i)?;
            }
        }
        let gauss_seidel = self.algorithm == Algorithm::GaussSeidel;
        for k in 0..n {
            if self.batches[k].self_fed {
                self.apply_inputs(k, t)?;
                for i in self.transfers_into[k].clone() {
                    if gauss_seidel {
                        self.read_transfer(i)?;
                    }
                    self.write_transfer(i)?;
                }
            } else {
                self.set_batched(k, t, gauss_seidel)?;
            }
            self.touched(k);
            self.nodes[k]
                .instance
                .do_step(t, h, true)
                .map_err(|e| self.fmi(k, "fmi2DoStep", e))?;
        }
        self.time = t + h;
        self.steps += 1;
        if self.steps.is_multiple_of(self.record_every) {
            self.record_row()?;
        }
        Ok(())
    }

    /// Steps with `h` until `t_end`: `round((t_end − t) / h)` steps (none if negative).
    pub fn run_until(&mut self, t_end: f64, h: f64) -> Result<()> {
        let n = ((t_end - self.time) / h).round();
        let n = if n.is_finite() && n > 0.0 {
            n as u64
        } else {
            0
        };
        for _ in 0..n {
            self.step(h)?;
        }
        Ok(())
    }

    /// [`System::initialize`]`(t_0, t_end)` then [`System::run_until`]`(t_end, h)`.
    pub fn simulate(&mut self, start_time: f64, stop_time: f64, h: f64) -> Result<()> {
        self.initialize(start_time, stop_time)?;
        self.run_until(stop_time, h)
    }

    /// `fmi2Terminate` on every instance in order (after a failure: nothing is called). The
    /// instances are freed when the system is dropped.
    pub fn terminate(&mut self) -> Result<()> {
        let was = self.phase;
        self.phase = Phase::Terminated;
        if was != Phase::Running {
            return Ok(());
        }
        for k in 0..self.nodes.len() {
            self.nodes[k]
                .instance
                .terminate()
                .map_err(|e| self.fmi(k, "fmi2Terminate", e))?;
        }
        Ok(())
    }

    /// The current communication time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Number of steps done since initialisation.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Reads any variable now (`"instance.variable"`).
    pub fn get(&self, path: &str) -> Result<Value> {
        let r = self.resolve(path)?;
        let inst = &self.nodes[r.port.node].instance;
        let vr = [r.port.vr];
        let v = match r.port.kind {
            Kind::Real => inst.get_real(&vr).map(|v| Value::Real(v[0])),
            Kind::Integer => inst.get_integer(&vr).map(|v| Value::Integer(v[0])),
            Kind::Boolean => inst.get_boolean(&vr).map(|v| Value::Boolean(v[0])),
            Kind::String => inst.get_string(&vr).map(|mut v| Value::String(v.remove(0))),
        };
        v.map_err(|e| self.fmi(r.port.node, &format!("reading \"{path}\""), e))
    }

    /// Reads a Real, Integer or Boolean variable now, as `f64`.
    pub fn get_real(&self, path: &str) -> Result<f64> {
        self.get(path)?
            .as_f64()
            .ok_or_else(|| MasterError::BadVariable {
                path: path.into(),
                reason: "is a String".into(),
            })
    }

    /// The instance added under `name`.
    pub fn instance(&self, name: &str) -> Option<&Instance> {
        self.nodes
            .iter()
            .find(|n| n.name == name)
            .map(|n| &n.instance)
    }

    /// The instance names in stepping order.
    pub fn instance_names(&self) -> Vec<&str> {
        self.nodes.iter().map(|n| n.name.as_str()).collect()
    }

    /// The results so far.
    pub fn recorder(&self) -> &Recorder {
        &self.recorder
    }

    /// Writes the results as CSV (see [`Recorder::write_csv`]).
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<()> {
        self.recorder.save_csv(path).map_err(MasterError::Io)
    }

    /// Takes the instances back (name, instance), in stepping order.
    pub fn into_instances(self) -> Vec<(String, Instance)> {
        self.nodes
            .into_iter()
            .map(|n| (n.name, n.instance))
            .collect()
    }
}

/// Recorded results: one row per recorded time, one column per recorded variable.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recorder {
    names: Vec<String>,
    times: Vec<f64>,
    rows: Vec<Vec<f64>>,
}

impl Recorder {
    /// Column names (`instance.variable`), without the time column.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The recorded times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The rows (values in [`Recorder::names`] order; Integer as `f64`, Boolean as 0/1).
    pub fn rows(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The column `name` (`"t"` gives the times).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        if name == "t" {
            return Some(self.times.clone());
        }
        let i = self.names.iter().position(|n| n == name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }

    /// CSV: a header `t,<instance.variable>,...` (names quoted per RFC 4180 when needed), then
    /// one line per row; numbers in the shortest form that reads back bit for bit (`INF`,
    /// `-INF`, `NaN` for the non-finite values).
    pub fn write_csv<W: Write>(&self, mut w: W) -> io::Result<()> {
        w.write_all(b"t")?;
        for n in &self.names {
            w.write_all(b",")?;
            w.write_all(csv_field(n).as_bytes())?;
        }
        w.write_all(b"\n")?;
        for (t, row) in self.times.iter().zip(&self.rows) {
            w.write_all(model_description::format_f64(*t).as_bytes())?;
            for v in row {
                w.write_all(b",")?;
                w.write_all(model_description::format_f64(*v).as_bytes())?;
            }
            w.write_all(b"\n")?;
        }
        w.flush()
    }

    /// [`Recorder::write_csv`] into a string.
    pub fn to_csv(&self) -> String {
        let mut out = Vec::new();
        self.write_csv(&mut out)
            .expect("writing into a Vec cannot fail");
        String::from_utf8(out).expect("CSV is built from UTF-8 strings")
    }

    /// [`Recorder::write_csv`] into a file.
    pub fn save_csv(&self, path: impl AsRef<Path>) -> io::Result<()> {
        self.write_csv(BufWriter::new(File::create(path)?))
    }
}

/// Appends `vrs` to a batch's value references; the slot of the first.
fn push_slot(dst: &mut Vec<u32>, vrs: &[u32]) -> usize {
    let slot = dst.len();
    dst.extend_from_slice(vrs);
    slot
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
