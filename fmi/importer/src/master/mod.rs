//! A fixed-step co-simulation master for FMI 2.0 Co-Simulation instances.
//!
//! A [`System`] holds named instances (of one or several FMUs), connections
//! `"src.output" → "dst.input"` (Real → Real, Integer/Enumeration → Integer/Enumeration,
//! Boolean → Boolean), start values, input functions of time, and a recorder that records
//! chosen variables into a [`Trace`](trace::Trace) ([`System::trace`], [`System::write_csv`]).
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
//!
//! **FMI 3.0.** Instances of FMI 2.0 and FMI 3.0 FMUs mix freely: every call above is the
//! instance's own version's ([`crate::Instance`]; `fmi2SetupExperiment` +
//! `fmi2EnterInitializationMode` is one `fmi3EnterInitializationMode(tolerance, t_0, t_end)`,
//! `fmi2Get/SetReal` is `fmi3Get/SetFloat64`, …), so the same system gives the same calls in the
//! same order. An FMI 3.0 instance whose `fmi3DoStep` sets `terminateSimulation` ends the
//! simulation after the macro step, which completes for every instance and is recorded: further
//! steps are refused ([`System::stop_requested`] names the instance), [`System::terminate`]
//! still terminates every instance.

mod cache;
mod error;
mod flat;
mod plan;
mod record;
mod step;
mod value;
mod wiring;

use std::fmt;
use std::ops::Range;

pub use error::MasterError;
pub use value::Value;

use cache::ReadCache;
use error::Result;
use plan::{InputBatch, Transfer};
use record::Recorder;
use value::Kind;
use wiring::{Connection, InputFn, Node, Port, Start};

use crate::error::FmiError;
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

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Setup,
    Running,
    /// An FMI 3.0 instance set `terminateSimulation` in the last step (the instance index).
    Stopped(usize),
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
    phase: Phase,
    time: f64,
    steps: u64,
    transfers: Vec<Transfer>,
    transfers_into: Vec<Range<usize>>,
    read_cache: Vec<ReadCache>,
    inputs_of: Vec<Vec<usize>>,
    batches: Vec<InputBatch>,
    /// The Gauss–Seidel step flattened, when every batch is plain (`InputBatch::plain`); made
    /// with the batches by `plan()`.
    flat: Option<flat::FlatStep>,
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
            phase: Phase::Setup,
            time: 0.0,
            steps: 0,
            transfers: Vec::new(),
            transfers_into: Vec::new(),
            read_cache: Vec::new(),
            inputs_of: Vec::new(),
            batches: Vec::new(),
            flat: None,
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
        self.recorder.set_every(m);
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

    /// The current communication time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The instance that asked to end the simulation (FMI 3.0 `terminateSimulation`), if one
    /// did.
    pub fn stop_requested(&self) -> Option<&str> {
        match self.phase {
            Phase::Stopped(k) => Some(&self.nodes[k].name),
            _ => None,
        }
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

    /// Takes the instances back (name, instance), in stepping order.
    pub fn into_instances(self) -> Vec<(String, Instance)> {
        self.nodes
            .into_iter()
            .map(|n| (n.name, n.instance))
            .collect()
    }
}
