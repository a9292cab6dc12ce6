//! What a model provides: the [`Fmi2Model`] trait and its variable table.

use std::borrow::Cow;
use std::path::Path;

use crate::logger::Logger;

pub use fmi2::{default_initial, BaseType, Capabilities, Causality, Initial, Status, Variability};

/// One row of a model's variable table: what the layer needs to check every `fmi2Get*`/`fmi2Set*`.
///
/// The layer decides from `(causality, variability, initial)` and the instance's state whether a
/// value may be set, following the footnotes of the FMI 2.0 Co-Simulation state table, so every
/// model gets those rules right without writing them. `modelDescription.xml` is generated
/// elsewhere from the same facts; this struct is deliberately small so that a richer table type
/// can convert into it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VariableInfo {
    /// The variable's name (used in messages).
    pub name: Cow<'static, str>,
    /// The value reference (unique per base type; equal references of one type are aliases).
    pub vr: u32,
    /// The base type.
    pub base_type: BaseType,
    /// The causality.
    pub causality: Causality,
    /// The variability.
    pub variability: Variability,
    /// `initial`; `None` means the FMI 2.0 default for this causality and variability.
    pub initial: Option<Initial>,
    /// FMI 3.0: this row is an element of the 1-D array variable at this value reference (the
    /// first element's own), its elements the rows naming it, in table order. FMI 3.0 then
    /// addresses the elements only through the array's value reference; FMI 2.0 ignores it.
    pub fmi3_array: Option<u32>,
}

impl VariableInfo {
    /// A row with the default `initial`.
    pub const fn new(
        name: &'static str,
        vr: u32,
        base_type: BaseType,
        causality: Causality,
        variability: Variability,
    ) -> Self {
        VariableInfo {
            name: Cow::Borrowed(name),
            vr,
            base_type,
            causality,
            variability,
            initial: None,
            fmi3_array: None,
        }
    }

    /// A row with a name computed at run time (for tables that depend on the configuration).
    pub fn owned(
        name: String,
        vr: u32,
        base_type: BaseType,
        causality: Causality,
        variability: Variability,
    ) -> Self {
        VariableInfo {
            name: Cow::Owned(name),
            vr,
            base_type,
            causality,
            variability,
            initial: None,
            fmi3_array: None,
        }
    }

    /// A row with an explicit `initial` (usable in `const` tables).
    pub const fn new_with_initial(
        name: &'static str,
        vr: u32,
        base_type: BaseType,
        causality: Causality,
        variability: Variability,
        initial: Initial,
    ) -> Self {
        VariableInfo {
            name: Cow::Borrowed(name),
            vr,
            base_type,
            causality,
            variability,
            initial: Some(initial),
            fmi3_array: None,
        }
    }

    /// The same row with an explicit `initial`.
    pub fn with_initial(mut self, initial: Initial) -> Self {
        self.initial = Some(initial);
        self
    }

    /// `initial` as given, or the FMI 2.0 default for the causality and variability
    /// (`None` where `initial` is not defined: inputs and the independent variable).
    pub fn effective_initial(&self) -> Option<Initial> {
        fmi2::effective_initial(self.causality, self.variability, self.initial)
    }
}

/// Checks one row against FMI 2.0's rules: the causality/variability combination, the allowed
/// values of `initial`, and that only Real variables are continuous.
pub fn check_variable(v: &VariableInfo) -> Result<(), String> {
    use fmi2::InitialRule;
    let Some(rule) = fmi2::initial_rule(v.causality, v.variability) else {
        return Err(format!(
            "variable \"{}\" (vr {}): causality=\"{}\" with variability=\"{}\" is not allowed by FMI 2.0",
            v.name, v.vr, v.causality, v.variability
        ));
    };
    if v.variability == Variability::Continuous && v.base_type != BaseType::Real {
        return Err(format!(
            "variable \"{}\" (vr {}): only Real variables can be continuous",
            v.name, v.vr
        ));
    }
    if v.causality == Causality::Independent && v.base_type != BaseType::Real {
        return Err(format!(
            "variable \"{}\" (vr {}): the independent variable must be Real",
            v.name, v.vr
        ));
    }
    if let Some(initial) = v.initial {
        let allowed = match rule {
            InitialRule::NotAllowed => &[][..],
            InitialRule::Allowed { values, .. } => values,
        };
        if !allowed.contains(&initial) {
            return Err(format!(
                "variable \"{}\" (vr {}): initial=\"{initial}\" is not allowed for causality=\"{}\", variability=\"{}\"",
                v.name, v.vr, v.causality, v.variability
            ));
        }
    }
    Ok(())
}

/// Checks a whole table: every row, at most one independent variable, and aliases (rows of the
/// same base type and value reference) agree on variability.
pub fn validate_variables(vars: &[VariableInfo]) -> Result<(), String> {
    let mut independent = 0usize;
    for v in vars {
        check_variable(v)?;
        if v.causality == Causality::Independent {
            independent += 1;
        }
    }
    if independent > 1 {
        return Err(format!(
            "{independent} independent variables; FMI 2.0 allows at most one"
        ));
    }
    let mut sorted: Vec<&VariableInfo> = vars.iter().collect();
    sorted.sort_by_key(|v| (v.base_type, v.vr));
    for pair in sorted.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        if a.base_type == b.base_type && a.vr == b.vr && a.variability != b.variability {
            return Err(format!(
                "aliases \"{}\" and \"{}\" ({} vr {}) have different variability",
                a.name, b.name, a.base_type, a.vr
            ));
        }
    }
    Ok(())
}

/// A log category the model declares (becomes `<LogCategories>` in `modelDescription.xml`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogCategory {
    /// The name used with `fmi2SetDebugLogging` and passed to the logger.
    pub name: &'static str,
    /// A description for the model description.
    pub description: &'static str,
}

/// What `fmi2Instantiate` (and `fmi2Reset`, which re-creates the model) passes to the model.
#[derive(Clone, Copy, Debug)]
pub struct InstantiateArgs<'a> {
    /// `instanceName` (lossily decoded if it was not UTF-8).
    pub instance_name: &'a str,
    /// The directory decoded from `fmuResourceLocation`, if one was given and could be decoded.
    pub resource_dir: Option<&'a Path>,
    /// `fmuResourceLocation` as given (lossily decoded), if not NULL.
    pub resource_location: Option<&'a str>,
    /// The GUID the importer passed (already checked against [`Fmi2Model::expected_guid`]).
    pub guid: &'a str,
    /// `visible`.
    pub visible: bool,
    /// `loggingOn`.
    pub logging_on: bool,
    /// Co-Simulation or Model Exchange (only for a model with
    /// [`MODEL_EXCHANGE`](Fmi2Model::MODEL_EXCHANGE)).
    pub kind: crate::state::Kind,
}

/// The result of [`Fmi2Model::do_step`].
#[derive(Clone, Debug, PartialEq)]
pub enum StepOutcome {
    /// The whole step `[t, t+h]` was computed: `fmi2OK`, state stays *stepComplete*.
    Completed,
    /// The whole step was computed but something is not quite right: the message is logged with
    /// status `fmi2Warning`, the call returns `fmi2Warning`, state stays *stepComplete*.
    Warning(String),
    /// Only `[t, reached]` was computed (e.g. a solver did not converge): the call returns
    /// `fmi2Discard`, the FMU goes to *stepFailed* and `fmi2GetRealStatus(fmi2LastSuccessfulTime)`
    /// reports `reached`. The importer may retry from a saved FMU state or terminate.
    Discard {
        /// The end of the part that was computed, in `[t, t+h]`.
        reached: f64,
        /// Why (logged with status `fmi2Discard` when debug logging is on).
        message: String,
    },
    /// The model wants to end the simulation at `reached`: like `Discard`, and
    /// `fmi2GetBooleanStatus(fmi2Terminated)` reports `fmi2True`.
    Terminate {
        /// The time the model stopped at, in `[t, t+h]`.
        reached: f64,
        /// Why (logged with status `fmi2Discard` when debug logging is on).
        message: String,
    },
    /// The step failed: `fmi2Error`, the FMU goes to *error*.
    Error(String),
    /// The model's data are corrupt: `fmi2Fatal`, the FMU goes to *fatal*.
    Fatal(String),
}

/// What one event iteration found (`fmi2NewDiscreteStates` / `fmi3UpdateDiscreteStates`,
/// Model Exchange). The default: nothing changed, no next time event.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventUpdate {
    /// Another iteration is needed.
    pub discrete_states_need_update: bool,
    /// The model asks to end the simulation.
    pub terminate_simulation: bool,
    /// The nominal values of the continuous states changed.
    pub nominals_changed: bool,
    /// The values of the continuous states changed (the integrator must re-read them).
    pub values_changed: bool,
    /// The time of the next time event, if any.
    pub next_event_time: Option<f64>,
}

/// [`Fmi2Model::get_reals`]'s default: [`Fmi2Model::get_real`] for each of `vrs` in turn, to
/// the first failure (for an override's paths that need no more).
pub fn reals_one_by_one<M: Fmi2Model>(
    model: &mut M,
    vrs: &[u32],
    out: &mut [f64],
    log: &Logger,
) -> Result<(), (usize, String)> {
    for (k, (vr, slot)) in vrs.iter().zip(out.iter_mut()).enumerate() {
        *slot = model.get_real(*vr, log).map_err(|e| (k, e))?;
    }
    Ok(())
}

/// A model exported as an FMI 2.0 Co-Simulation FMU.
///
/// The layer calls these methods only in states where the standard allows the corresponding
/// FMI function, only with value references that are in [`variables`](Fmi2Model::variables) with
/// the right base type, and `set_*` only where the variable may be set in the current state.
/// Every method gets the instance's [`Logger`]; the model cannot keep it (it belongs to the
/// instance, not to the model's state, which is cloned into FMU states).
///
/// Errors are `String` messages: the layer logs them with the function name and value reference
/// and returns `fmi2Error`, which moves the instance to the *error* state.
///
/// A panic in any method is caught: it is logged with category `logStatusFatal`, the call returns
/// `fmi2Fatal` and the instance is in the *fatal* state from then on.
pub trait Fmi2Model: Clone + Send + Sized + 'static {
    /// `modelIdentifier`: the binary's name without extension.
    const MODEL_IDENTIFIER: &'static str;
    /// The GUID of `modelDescription.xml` (see [`expected_guid`](Fmi2Model::expected_guid)).
    const GUID: &'static str;
    /// Log categories besides the layer's built-in ones ([`crate::BUILTIN_LOG_CATEGORIES`]).
    const LOG_CATEGORIES: &'static [LogCategory] = &[];
    /// `providesDirectionalDerivative`: whether [`directional_derivative`] is implemented.
    ///
    /// [`directional_derivative`]: Fmi2Model::directional_derivative
    const PROVIDES_DIRECTIONAL_DERIVATIVE: bool = false;
    /// `canInterpolateInputs`: whether [`set_real_input_derivative`] is implemented.
    ///
    /// [`set_real_input_derivative`]: Fmi2Model::set_real_input_derivative
    const CAN_INTERPOLATE_INPUTS: bool = false;
    /// `maxOutputDerivativeOrder`: highest order [`get_real_output_derivative`] supports.
    ///
    /// [`get_real_output_derivative`]: Fmi2Model::get_real_output_derivative
    const MAX_OUTPUT_DERIVATIVE_ORDER: u32 = 0;

    /// Whether the layer hands each `fmi2GetReal` / `fmi2SetReal` (and FMI 3.0's Float64 pair)
    /// whole to [`get_reals`](Self::get_reals) / [`set_reals`](Self::set_reals), which a model
    /// overrides to do once per call what its `get_real` / `set_real` do per value. `false`
    /// (the default): the layer calls `get_real` / `set_real` value by value in a loop of its
    /// own, which costs a cheap getter less than the batch's bookkeeping.
    const BATCHED_REALS: bool = false;

    /// Whether [`get_real`](Self::get_real) (and [`get_reals`](Self::get_reals)) refuses
    /// every value reference that is not a Real of [`variables`](Self::variables) with `Err`,
    /// before anything else (no panic, no log, no change), and, as a getter should, does
    /// nothing for the others but give the value. `true` folds the layer's check of the value
    /// references into the model's own dispatch on the common `fmi2GetReal` (a model whose
    /// dispatch is generated from its variable table makes that check anyway): the layer then
    /// calls the model with value references it has not checked, and any refusal sends the
    /// call, from the start, down the checked path, which checks them first and words the
    /// refusal as for any model. One outcome differs from the default's: should the getter
    /// panic for a value reference listed before an unknown one, the call is Fatal where the
    /// default's check would have refused it first (Error). `false` (the default): the layer
    /// checks every value reference before the model sees it, as the trait's contract says.
    const REFUSES_UNKNOWN_REALS: bool = false;

    /// The files in `resources/` that [`expected_guid`](Fmi2Model::expected_guid) computes the
    /// GUID from (named when a GUID does not match). Default: none.
    const GUID_RESOURCES: &'static [&'static str] = &[];

    /// The GUID `fmi2Instantiate` must receive. Default: [`GUID`](Fmi2Model::GUID). A binary whose
    /// model description depends on files in `resources/` can read its GUID from there.
    fn expected_guid(resource_dir: Option<&Path>) -> Result<Cow<'static, str>, String> {
        let _ = resource_dir;
        Ok(Cow::Borrowed(Self::GUID))
    }

    /// The GUID (FMI 3.0: `instantiationToken`) an instance of `kind` must receive: a model
    /// whose Model Exchange description differs from its Co-Simulation one (another interface,
    /// so another GUID) answers for each. Default: [`expected_guid`](Fmi2Model::expected_guid).
    fn expected_guid_for(
        kind: crate::state::Kind,
        resource_dir: Option<&Path>,
    ) -> Result<Cow<'static, str>, String> {
        let _ = kind;
        Self::expected_guid(resource_dir)
    }

    /// The `instantiationToken` an FMI 3.0 instance of `kind` must receive. Default: the GUID
    /// ([`expected_guid_for`](Fmi2Model::expected_guid_for)); a model whose FMI 3.0
    /// description has more than its FMI 2.0 one (arrays) hashes that in. The FMU states keep
    /// the FMI 2.0 GUID in either interface (one state format).
    fn expected_token_for(
        kind: crate::state::Kind,
        resource_dir: Option<&Path>,
    ) -> Result<Cow<'static, str>, String> {
        Self::expected_guid_for(kind, resource_dir)
    }

    /// Creates the model (from `fmi2Instantiate`, and again from `fmi2Reset`). An `Err` makes
    /// `fmi2Instantiate` return NULL (resp. `fmi2Reset` return `fmi2Error`) with the message logged.
    fn instantiate(args: &InstantiateArgs<'_>, log: &Logger) -> Result<Self, String>;

    /// The variable table. Read once after construction, reset and FMU-state restore; it must not
    /// change otherwise.
    fn variables(&self) -> &[VariableInfo];

    /// `fmi2SetupExperiment` (already validated: finite start, stop ≥ start, tolerance > 0).
    fn setup_experiment(
        &mut self,
        start_time: f64,
        stop_time: Option<f64>,
        tolerance: Option<f64>,
        log: &Logger,
    ) -> Result<(), String> {
        let _ = (start_time, stop_time, tolerance, log);
        Ok(())
    }

    /// `fmi2EnterInitializationMode`.
    fn enter_initialization_mode(&mut self, log: &Logger) -> Result<(), String> {
        let _ = log;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: compute the initial outputs; may reject the parameters.
    fn exit_initialization_mode(&mut self, log: &Logger) -> Result<(), String> {
        let _ = log;
        Ok(())
    }

    /// Value of a Real variable.
    fn get_real(&mut self, vr: u32, log: &Logger) -> Result<f64, String>;

    /// Sets a Real variable (permission already checked; reject bad values, e.g. NaN).
    fn set_real(&mut self, vr: u32, value: f64, log: &Logger) -> Result<(), String>;

    /// The values of the Real variables `vrs` into `out` (as long as `vrs`), for one
    /// `fmi2GetReal` when [`BATCHED_REALS`](Self::BATCHED_REALS): the layer has checked that
    /// each exists. The default asks [`get_real`](Self::get_real) for each in turn; a model
    /// whose getter does work per call that one call needs only once (a check of its mode,
    /// say) does it once here. `Err((k, why))`: `vrs[k]` failed (the values before it may have
    /// been written).
    fn get_reals(
        &mut self,
        vrs: &[u32],
        out: &mut [f64],
        log: &Logger,
    ) -> Result<(), (usize, String)> {
        reals_one_by_one(self, vrs, out, log)
    }

    /// Sets the Real variables `vrs` to `values`, in order, for one `fmi2SetReal` when
    /// [`BATCHED_REALS`](Self::BATCHED_REALS) (permission already checked for every one). The
    /// default calls [`set_real`](Self::set_real) for each and stops at the first refusal; an
    /// override must do the same: the values before a refused one are set, it and those after
    /// it are not. `Err((k, why))`: `vrs[k]` was refused.
    fn set_reals(
        &mut self,
        vrs: &[u32],
        values: &[f64],
        log: &Logger,
    ) -> Result<(), (usize, String)> {
        for (k, (vr, v)) in vrs.iter().zip(values).enumerate() {
            self.set_real(*vr, *v, log).map_err(|e| (k, e))?;
        }
        Ok(())
    }

    /// Value of an Integer variable.
    fn get_integer(&mut self, vr: u32, log: &Logger) -> Result<i32, String> {
        let _ = log;
        Err(format!("the model has no Integer variable {vr}"))
    }

    /// Sets an Integer variable.
    fn set_integer(&mut self, vr: u32, value: i32, log: &Logger) -> Result<(), String> {
        let _ = (value, log);
        Err(format!("the model has no Integer variable {vr}"))
    }

    /// Value of a Boolean variable.
    fn get_boolean(&mut self, vr: u32, log: &Logger) -> Result<bool, String> {
        let _ = log;
        Err(format!("the model has no Boolean variable {vr}"))
    }

    /// Sets a Boolean variable (any non-zero `fmi2Boolean` arrives as `true`).
    fn set_boolean(&mut self, vr: u32, value: bool, log: &Logger) -> Result<(), String> {
        let _ = (value, log);
        Err(format!("the model has no Boolean variable {vr}"))
    }

    /// Value of a String variable (must not contain NUL).
    fn get_string(&mut self, vr: u32, log: &Logger) -> Result<Cow<'_, str>, String> {
        let _ = log;
        Err(format!("the model has no String variable {vr}"))
    }

    /// Sets a String variable (the layer has checked the C string is valid UTF-8).
    fn set_string(&mut self, vr: u32, value: &str, log: &Logger) -> Result<(), String> {
        let _ = (value, log);
        Err(format!("the model has no String variable {vr}"))
    }

    /// Computes the communication step `[t, t + h]` (`h > 0`, finite; `t` is the FMU's time).
    fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> StepOutcome;

    /// `fmi2Terminate`.
    fn terminate(&mut self, log: &Logger) -> Result<(), String> {
        let _ = log;
        Ok(())
    }

    /// Appends the model's complete state (everything that `Clone` copies and that influences
    /// future results) to `out`. Must not contain pointers; use a fixed byte order (the helpers
    /// in [`crate::state_io`] write little-endian).
    fn serialize_state(&self, out: &mut Vec<u8>);

    /// Restores a state written by [`serialize_state`](Fmi2Model::serialize_state). `bytes` has
    /// passed the layer's checks (magic, version, GUID, length, checksum), yet the model must still
    /// reject anything it cannot parse — with `Err`, never a panic. `self` is a clone of the
    /// instance's current model; on `Err` it is discarded.
    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), String>;

    /// `fmi2GetDirectionalDerivative`: `out[i] = Σ_j ∂unknown_i/∂known_j · seed[j]`.
    /// Only called if [`PROVIDES_DIRECTIONAL_DERIVATIVE`](Fmi2Model::PROVIDES_DIRECTIONAL_DERIVATIVE).
    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
        log: &Logger,
    ) -> Result<(), String> {
        let _ = (unknowns, knowns, seed, out, log);
        Err("directional derivatives are not provided".into())
    }

    /// `fmi2SetRealInputDerivatives` for one input (`order` ≥ 1).
    /// Only called if [`CAN_INTERPOLATE_INPUTS`](Fmi2Model::CAN_INTERPOLATE_INPUTS).
    fn set_real_input_derivative(
        &mut self,
        vr: u32,
        order: i32,
        value: f64,
        log: &Logger,
    ) -> Result<(), String> {
        let _ = (vr, order, value, log);
        Err("input derivatives are not supported".into())
    }

    /// `providesDirectionalDerivative` of the `<ModelExchange>` interface: whether
    /// [`directional_derivative`](Fmi2Model::directional_derivative) answers on a Model
    /// Exchange instance (over states, derivatives, inputs and outputs).
    const ME_PROVIDES_DIRECTIONAL_DERIVATIVE: bool = false;

    /// Whether the model can also be instantiated for Model Exchange (`fmi2Instantiate` with
    /// `fmi2ModelExchange`, `fmi3InstantiateModelExchange`): then the methods below are its
    /// continuous-time equations `dx/dt = f(x, u, p, t)`, and its `get_real` of outputs and
    /// derivatives answers for the state, time and inputs last set. Default: Co-Simulation only.
    const MODEL_EXCHANGE: bool = false;

    /// Model Exchange: the number of continuous states (fixed for an instance: the model
    /// description declares them). Default 0.
    fn continuous_states(&self) -> usize {
        0
    }

    /// Model Exchange: the number of event indicators. Default 0.
    fn event_indicators(&self) -> usize {
        0
    }

    /// Model Exchange: `fmi2SetTime` (finite, checked by the layer).
    fn set_time(&mut self, t: f64, log: &Logger) -> Result<(), String> {
        let _ = (t, log);
        Ok(())
    }

    /// Model Exchange: `fmi2SetContinuousStates` (`x.len() == continuous_states()`, every
    /// value finite: checked by the layer).
    fn set_continuous_states(&mut self, x: &[f64], log: &Logger) -> Result<(), String> {
        let _ = (x, log);
        Err("this model has no continuous states".into())
    }

    /// Model Exchange: `fmi2GetContinuousStates` (`x.len() == continuous_states()`).
    fn get_continuous_states(&mut self, x: &mut [f64], log: &Logger) -> Result<(), String> {
        let _ = (x, log);
        Err("this model has no continuous states".into())
    }

    /// Model Exchange: `fmi2GetDerivatives`, `dx/dt` at the current state, inputs and time
    /// (`dx.len() == continuous_states()`).
    fn get_derivatives(&mut self, dx: &mut [f64], log: &Logger) -> Result<(), String> {
        let _ = (dx, log);
        Err("this model has no continuous states".into())
    }

    /// Model Exchange: `fmi2GetNominalsOfContinuousStates`. Default: 1 for each state.
    fn get_nominals(&mut self, nominals: &mut [f64], log: &Logger) -> Result<(), String> {
        let _ = log;
        nominals.iter_mut().for_each(|n| *n = 1.0);
        Ok(())
    }

    /// Model Exchange: `fmi2GetEventIndicators` (`z.len() == event_indicators()`).
    fn get_event_indicators(&mut self, z: &mut [f64], log: &Logger) -> Result<(), String> {
        let _ = log;
        if z.is_empty() {
            Ok(())
        } else {
            Err("this model has no event indicators".into())
        }
    }

    /// Model Exchange: `fmi2CompletedIntegratorStep`; `Ok(true)` asks for Event Mode. Default:
    /// nothing to do.
    fn completed_integrator_step(&mut self, log: &Logger) -> Result<bool, String> {
        let _ = log;
        Ok(false)
    }

    /// Model Exchange: one event iteration (`fmi2NewDiscreteStates`). Default: nothing changes.
    fn new_discrete_states(&mut self, log: &Logger) -> Result<EventUpdate, String> {
        let _ = log;
        Ok(EventUpdate::default())
    }

    /// `fmi2GetRealOutputDerivatives` for one output (`1 ≤ order ≤ MAX_OUTPUT_DERIVATIVE_ORDER`).
    fn get_real_output_derivative(
        &mut self,
        vr: u32,
        order: i32,
        log: &Logger,
    ) -> Result<f64, String> {
        let _ = (vr, order, log);
        Err("output derivatives are not supported".into())
    }
}

/// The `<CoSimulation>` capability flags that this layer implements for model `M`, for whoever
/// writes `modelDescription.xml` (the `modelIdentifier` is [`Fmi2Model::MODEL_IDENTIFIER`]):
/// no execution tool, variable step sizes, no asynchronous steps, any number of instances per
/// process (no global state), Rust's allocator instead of the importer's, FMU states that can be
/// got, set and serialised; interpolation, output derivatives and directional derivatives as `M`
/// declares them.
pub fn capabilities<M: Fmi2Model>() -> Capabilities {
    Capabilities {
        needs_execution_tool: false,
        can_handle_variable_communication_step_size: true,
        can_interpolate_inputs: M::CAN_INTERPOLATE_INPUTS,
        max_output_derivative_order: M::MAX_OUTPUT_DERIVATIVE_ORDER,
        can_run_asynchronuously: false,
        can_be_instantiated_only_once_per_process: false,
        can_not_use_memory_management_functions: true,
        can_get_and_set_fmu_state: true,
        can_serialize_fmu_state: true,
        provides_directional_derivative: M::PROVIDES_DIRECTIONAL_DERIVATIVE,
    }
}

/// Every log category an instance of `M` accepts: the built-in ones, then the model's own
/// (duplicates of built-in names dropped). This is the list for `<LogCategories>`.
pub fn log_categories<M: Fmi2Model>() -> Vec<LogCategory> {
    let mut all: Vec<LogCategory> = crate::logger::BUILTIN_LOG_CATEGORIES.to_vec();
    for c in M::LOG_CATEGORIES {
        if !all.iter().any(|a| a.name == c.name) {
            all.push(*c);
        }
    }
    all
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn illegal_combinations_are_rejected() {
        use BaseType as B;
        use Causality as C;
        use Variability as V;
        let bad = [
            VariableInfo::new("a", 0, B::Real, C::Parameter, V::Constant),
            VariableInfo::new("b", 1, B::Real, C::Parameter, V::Continuous),
            VariableInfo::new("c", 2, B::Real, C::Input, V::Fixed),
            VariableInfo::new("d", 3, B::Real, C::Output, V::Tunable),
            VariableInfo::new("e", 4, B::Integer, C::Output, V::Continuous),
            VariableInfo::new("f", 5, B::Real, C::Independent, V::Discrete),
            VariableInfo::new("g", 6, B::Real, C::Parameter, V::Fixed)
                .with_initial(Initial::Approx),
            VariableInfo::new("h", 7, B::Real, C::Input, V::Continuous)
                .with_initial(Initial::Exact),
        ];
        for v in &bad {
            assert!(check_variable(v).is_err(), "{v:?} should be rejected");
        }
        let good = [
            VariableInfo::new("a", 0, B::Real, C::Parameter, V::Tunable),
            VariableInfo::new("b", 1, B::Real, C::Output, V::Continuous)
                .with_initial(Initial::Exact),
            VariableInfo::new("c", 2, B::Integer, C::Input, V::Discrete),
            VariableInfo::new("d", 3, B::Real, C::Independent, V::Continuous),
            VariableInfo::new("e", 4, B::Real, C::Local, V::Constant),
        ];
        assert!(validate_variables(&good).is_ok());
        let two_independent = [
            VariableInfo::new("t", 0, B::Real, C::Independent, V::Continuous),
            VariableInfo::new("s", 1, B::Real, C::Independent, V::Continuous),
        ];
        assert!(validate_variables(&two_independent).is_err());
    }
}
