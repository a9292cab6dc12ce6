//! The FMI 2.0 Co-Simulation state machine (standard §4.2.4) as data: which function may be
//! called in which state ([`Func::allowed_in`]), over the states of [`fmi2::State`].

use std::fmt;

use crate::model::VariableInfo;

pub use fmi2::State;

/// The code of a state in serialised FMU states (its discriminant).
pub(crate) const fn state_code(s: State) -> u8 {
    s as u8
}

/// The state for a serialised code; only states in which `fmi2GetFMUstate` is allowed.
pub(crate) fn state_from_code(code: u8) -> Option<State> {
    let s = *State::ALL.get(usize::from(code))?;
    Func::GetFMUstate.allowed_in(s).then_some(s)
}

macro_rules! funcs {
    ($(#[$meta:meta])* $enum:ident, $count:literal;
     $( $variant:ident => $name:literal, [$($state:ident)|*] ;)*) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum $enum {
            $(
                #[doc = concat!("`", $name, "`")]
                $variant,
            )*
        }

        impl $enum {
            #[doc = concat!("All ", $count, " functions.")]
            pub const ALL: &'static [$enum] = &[$($enum::$variant,)*];

            /// The C name, e.g. `"fmi2DoStep"`.
            pub const fn name(self) -> &'static str {
                match self { $($enum::$variant => $name,)* }
            }

            const fn mask(self) -> u16 {
                match self { $($enum::$variant => 0 $(| State::$state.bit())*,)* }
            }

            /// Whether the standard allows calling this function on an instance in `state`.
            pub const fn allowed_in(self, state: State) -> bool {
                self.mask() & state.bit() != 0
            }

            /// The states in which the function is allowed.
            pub fn allowed_states(self) -> Vec<State> {
                State::ALL
                    .iter()
                    .copied()
                    .filter(|s| self.allowed_in(*s))
                    .collect()
            }
        }

        impl fmt::Display for $enum {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

// The allowed-call table, Co-Simulation and Model Exchange in one (their states differ but for
// instantiated, initializationMode, terminated, error and fatal; an instance only ever reaches
// the states of its kind, and a refusal lists only those: `Call::states_of`). Rows: the
// functions; the states listed are those in which the function may be called (FMI 2.0 §4.2.4,
// table "Co-Simulation", and §3.2.3, table "Model Exchange"; GetTypesPlatform, GetVersion and
// Instantiate need no instance). Deviations, documented in the crate docs:
// * fmi2FreeInstance is also accepted in *fatal* (the standard forbids every call there, but
//   freeing the memory is harmless and avoids a leak).
// * *stepInProgress* and *stepCanceled* are never entered (no asynchronous steps).
// * Values, derivatives and states may be read in *error* (for debugging, as the standard's
//   footnotes say of values there).
funcs! {
    /// Every FMI 2.0 function of the common, Co-Simulation and Model Exchange interfaces.
    Func, 44;
    GetTypesPlatform => "fmi2GetTypesPlatform", [Instantiated | InitializationMode | StepComplete | StepInProgress | StepFailed | StepCanceled | Terminated | Error | Fatal | EventMode | ContinuousTimeMode];
    GetVersion => "fmi2GetVersion", [Instantiated | InitializationMode | StepComplete | StepInProgress | StepFailed | StepCanceled | Terminated | Error | Fatal | EventMode | ContinuousTimeMode];
    SetDebugLogging => "fmi2SetDebugLogging", [Instantiated | InitializationMode | StepComplete | StepInProgress | StepFailed | StepCanceled | Terminated | Error | EventMode | ContinuousTimeMode];
    Instantiate => "fmi2Instantiate", [];
    FreeInstance => "fmi2FreeInstance", [Instantiated | InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error | Fatal | EventMode | ContinuousTimeMode];
    SetupExperiment => "fmi2SetupExperiment", [Instantiated];
    EnterInitializationMode => "fmi2EnterInitializationMode", [Instantiated];
    ExitInitializationMode => "fmi2ExitInitializationMode", [InitializationMode];
    Terminate => "fmi2Terminate", [StepComplete | StepFailed | EventMode | ContinuousTimeMode];
    Reset => "fmi2Reset", [Instantiated | InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error | EventMode | ContinuousTimeMode];
    GetReal => "fmi2GetReal", [InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error | EventMode | ContinuousTimeMode];
    GetInteger => "fmi2GetInteger", [InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error | EventMode | ContinuousTimeMode];
    GetBoolean => "fmi2GetBoolean", [InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error | EventMode | ContinuousTimeMode];
    GetString => "fmi2GetString", [InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error | EventMode | ContinuousTimeMode];
    SetReal => "fmi2SetReal", [Instantiated | InitializationMode | StepComplete | EventMode | ContinuousTimeMode];
    SetInteger => "fmi2SetInteger", [Instantiated | InitializationMode | StepComplete | EventMode];
    SetBoolean => "fmi2SetBoolean", [Instantiated | InitializationMode | StepComplete | EventMode];
    SetString => "fmi2SetString", [Instantiated | InitializationMode | StepComplete | EventMode];
    GetFMUstate => "fmi2GetFMUstate", [Instantiated | InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error | EventMode | ContinuousTimeMode];
    SetFMUstate => "fmi2SetFMUstate", [Instantiated | InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error | EventMode | ContinuousTimeMode];
    FreeFMUstate => "fmi2FreeFMUstate", [Instantiated | InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error | EventMode | ContinuousTimeMode];
    SerializedFMUstateSize => "fmi2SerializedFMUstateSize", [Instantiated | InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error | EventMode | ContinuousTimeMode];
    SerializeFMUstate => "fmi2SerializeFMUstate", [Instantiated | InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error | EventMode | ContinuousTimeMode];
    DeSerializeFMUstate => "fmi2DeSerializeFMUstate", [Instantiated | InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error | EventMode | ContinuousTimeMode];
    GetDirectionalDerivative => "fmi2GetDirectionalDerivative", [InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error | EventMode | ContinuousTimeMode];
    EnterEventMode => "fmi2EnterEventMode", [EventMode | ContinuousTimeMode];
    NewDiscreteStates => "fmi2NewDiscreteStates", [EventMode];
    EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode", [EventMode];
    CompletedIntegratorStep => "fmi2CompletedIntegratorStep", [ContinuousTimeMode];
    SetTime => "fmi2SetTime", [EventMode | ContinuousTimeMode];
    SetContinuousStates => "fmi2SetContinuousStates", [ContinuousTimeMode];
    GetDerivatives => "fmi2GetDerivatives", [InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error];
    GetEventIndicators => "fmi2GetEventIndicators", [InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error];
    GetContinuousStates => "fmi2GetContinuousStates", [InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error];
    GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates", [Instantiated | InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error];
    SetRealInputDerivatives => "fmi2SetRealInputDerivatives", [Instantiated | InitializationMode | StepComplete];
    GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives", [StepComplete | StepFailed | StepCanceled | Terminated | Error];
    DoStep => "fmi2DoStep", [StepComplete];
    CancelStep => "fmi2CancelStep", [StepInProgress];
    GetStatus => "fmi2GetStatus", [StepComplete | StepInProgress | StepFailed | Terminated];
    GetRealStatus => "fmi2GetRealStatus", [StepComplete | StepInProgress | StepFailed | Terminated];
    GetIntegerStatus => "fmi2GetIntegerStatus", [StepComplete | StepInProgress | StepFailed | Terminated];
    GetBooleanStatus => "fmi2GetBooleanStatus", [StepComplete | StepInProgress | StepFailed | Terminated];
    GetStringStatus => "fmi2GetStringStatus", [StepComplete | StepInProgress | StepFailed | Terminated];
}

/// Which states FMI 3.0 calls the layer's states (the instance keeps one state machine for both
/// interfaces; FMI 3.0 names differ): *stepComplete* is Step Mode, *stepFailed* (after a
/// discarded step) is Step Discarded, and *error* is FMI 3.0's Terminated entered by an
/// `fmi3Error` ("If any function called in super state FMU State Settable returns fmi3Error, the
/// FMU enters state Terminated", FMI 3.0 §2.3.1), from which the same calls as from Terminated
/// are allowed.
pub const fn fmi3_state_name(state: State) -> &'static str {
    match state {
        State::Instantiated => "Instantiated",
        State::InitializationMode => "InitializationMode",
        State::StepComplete => "StepMode",
        State::StepInProgress => "StepInProgress",
        State::StepFailed => "StepDiscarded",
        State::StepCanceled => "StepCanceled",
        State::Terminated => "Terminated",
        State::Error => "Terminated (after fmi3Error)",
        State::Fatal => "fatal",
        State::EventMode => "EventMode",
        State::ContinuousTimeMode => "ContinuousTimeMode",
    }
}

/// The interface type of an instance: Co-Simulation or Model Exchange (chosen at
/// instantiation). The two state machines share one state enum; an instance only reaches the
/// states of its kind, and each function belongs to one kind or to both.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    /// Co-Simulation.
    CoSimulation,
    /// Model Exchange.
    ModelExchange,
}

impl Kind {
    /// Whether an instance of this kind can be in `state`.
    pub const fn reaches(self, state: State) -> bool {
        match self {
            Kind::CoSimulation => state.in_co_simulation(),
            Kind::ModelExchange => state.in_model_exchange(),
        }
    }

    /// "Co-Simulation" or "Model Exchange".
    pub const fn name(self) -> &'static str {
        match self {
            Kind::CoSimulation => "Co-Simulation",
            Kind::ModelExchange => "Model Exchange",
        }
    }
}

/// The interface an instance was created through: `fmi2Instantiate` or
/// `fmi3Instantiate…`, and the interface a function table ([`Func`], [`Func3`]) belongs to. A
/// function of one interface refuses an instance of the other: the two share a binary and a
/// pointer check, not a calling convention.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Api {
    /// FMI 2.0.
    Fmi2,
    /// FMI 3.0.
    Fmi3,
}

impl Api {
    /// `"FMI 2.0"` or `"FMI 3.0"`.
    pub const fn name(self) -> &'static str {
        match self {
            Api::Fmi2 => "FMI 2.0",
            Api::Fmi3 => "FMI 3.0",
        }
    }

    /// The function that makes an instance of `kind` through this interface.
    pub const fn instantiate_function(self, kind: Kind) -> &'static str {
        match (self, kind) {
            (Api::Fmi2, _) => "fmi2Instantiate",
            (Api::Fmi3, Kind::CoSimulation) => "fmi3InstantiateCoSimulation",
            (Api::Fmi3, Kind::ModelExchange) => "fmi3InstantiateModelExchange",
        }
    }
}

/// The first bit of an (interface, kind) in a [`Call::gate`] (an instance keeps its own:
/// `Instance::gate_base`, so that a call adds only its state).
#[inline(always)]
pub(crate) const fn gate_base(api: Api, kind: Kind) -> u32 {
    let api = match api {
        Api::Fmi2 => 0,
        Api::Fmi3 => 32,
    };
    let kind = match kind {
        Kind::CoSimulation => 0,
        Kind::ModelExchange => 16,
    };
    api + kind
}

/// One row of an allowed-call table, FMI 2.0 ([`Func`]) or FMI 3.0 ([`Func3`]): what the common
/// entry wrapper needs to check a call and to word its refusal.
pub trait Call: Copy + fmt::Display {
    /// The interface the function belongs to.
    fn api(self) -> Api;
    /// Whether the standard allows calling this function on an instance in `state`.
    fn allowed(self, state: State) -> bool;
    /// The states in which the function is allowed.
    fn states(self) -> Vec<State>;
    /// The interface's name of a state.
    fn state_name(state: State) -> &'static str;
    /// The one interface type the function belongs to (`None`: both).
    fn only(self) -> Option<Kind>;
    /// Why a function that no instance of this FMU may call in any state is never allowed
    /// (besides belonging to the other interface type).
    fn never_because(self) -> Option<&'static str> {
        None
    }
    /// Why the function, which belongs to the other interface type, is refused on an instance of
    /// `kind`, if more is to be said than that.
    fn wrong_kind_because(self, kind: Kind) -> Option<&'static str> {
        let _ = kind;
        None
    }
    /// Where an instance of `api` and `kind` in `state` sits in a [`gate`](Call::gate): bit
    /// `32·api + 16·kind + state` (State has fewer than 16 values).
    #[inline(always)]
    fn gate_bit(api: Api, kind: Kind, state: State) -> u32 {
        gate_base(api, kind) + state as u32
    }
    /// Every (interface, kind, state) the function admits, as bits at
    /// [`gate_bit`](Call::gate_bit): the interface, kind and state checks of a call in one
    /// shift and test of a compile-time table (callgrind: the three checks took 21
    /// instructions per call).
    fn gate(self) -> u64;
    /// Whether an instance made through `api` as `kind`, now in `state`, may be called.
    #[inline(always)]
    fn admits(self, api: Api, kind: Kind, state: State) -> bool {
        self.gate() >> Self::gate_bit(api, kind, state) & 1 != 0
    }
    /// [`allowed`](Call::allowed) for an instance of `kind`.
    #[inline]
    fn allowed_for(self, state: State, kind: Kind) -> bool {
        self.allowed(state) && self.only().is_none_or(|k| k == kind)
    }
}

/// The FMI 2.0 functions of one interface type: the Model Exchange ones and the Co-Simulation
/// ones; the others are common.
const fn fmi2_only(f: Func) -> Option<Kind> {
    use Func as F;
    match f {
        F::EnterEventMode
        | F::NewDiscreteStates
        | F::EnterContinuousTimeMode
        | F::CompletedIntegratorStep
        | F::SetTime
        | F::SetContinuousStates
        | F::GetDerivatives
        | F::GetEventIndicators
        | F::GetContinuousStates
        | F::GetNominalsOfContinuousStates => Some(Kind::ModelExchange),
        F::SetRealInputDerivatives
        | F::GetRealOutputDerivatives
        | F::DoStep
        | F::CancelStep
        | F::GetStatus
        | F::GetRealStatus
        | F::GetIntegerStatus
        | F::GetBooleanStatus
        | F::GetStringStatus => Some(Kind::CoSimulation),
        _ => None,
    }
}

/// A function's [`Call::gate`] from its allowed states, its interface type and its interface.
const fn gate_of(mask: u16, only: Option<Kind>, api: Api) -> u64 {
    let mut g = 0;
    let kinds = [Kind::CoSimulation, Kind::ModelExchange];
    let mut k = 0;
    while k < kinds.len() {
        let admitted = match only {
            None => true,
            Some(o) => o as u8 == kinds[k] as u8,
        };
        if admitted {
            g |= (mask as u64) << gate_base(api, kinds[k]);
        }
        k += 1;
    }
    g
}

/// The [`Call::gate`] of every function of a table, by discriminant.
macro_rules! gate_table {
    ($(#[$doc:meta])* $name:ident, $enum:ident, $only:ident, $api:expr) => {
        $(#[$doc])*
        const $name: [u64; $enum::ALL.len()] = {
            let mut t = [0; $enum::ALL.len()];
            let mut i = 0;
            while i < t.len() {
                let f = $enum::ALL[i];
                t[f as usize] = gate_of(f.mask(), $only(f), $api);
                i += 1;
            }
            t
        };
    };
}

gate_table!(
    /// [`Call::gate`] of every FMI 2.0 function, by discriminant.
    FMI2_GATES, Func, fmi2_only, Api::Fmi2
);
gate_table!(
    /// [`Call::gate`] of every FMI 3.0 function, by discriminant.
    FMI3_GATES, Func3, fmi3_only, Api::Fmi3
);

/// The gate bits in which an instance's busy word is [`IDLE_READY`](crate::raw): those of
/// `fmi2DoStep` (FMI 2.0 Co-Simulation, *stepComplete*). The fast paths (`fmi2DoStep`,
/// `fmi2GetReal`, `fmi2SetReal`) take such an instance's busy flag without asking the gate, so
/// each of them must admit every one of these bits.
pub(crate) const FAST_READY_GATE: u64 = FMI2_GATES[Func::DoStep as usize];
const _FAST_PATHS_ADMIT_THE_READY_STATE: () = {
    let g = FAST_READY_GATE;
    assert!(g != 0);
    assert!(FMI2_GATES[Func::GetReal as usize] & g == g);
    assert!(FMI2_GATES[Func::SetReal as usize] & g == g);
};

impl Call for Func {
    #[inline]
    fn api(self) -> Api {
        Api::Fmi2
    }
    #[inline(always)]
    fn gate(self) -> u64 {
        FMI2_GATES[self as usize]
    }
    #[inline]
    fn allowed(self, state: State) -> bool {
        self.allowed_in(state)
    }
    fn states(self) -> Vec<State> {
        self.allowed_states()
    }
    fn state_name(state: State) -> &'static str {
        state.name()
    }
    #[inline]
    fn only(self) -> Option<Kind> {
        fmi2_only(self)
    }
}

/// The FMI 3.0 functions of one interface type (see [`Call::only`]).
#[inline(always)]
const fn fmi3_only(f: Func3) -> Option<Kind> {
    use Func3 as F;
    match f {
        F::EnterContinuousTimeMode
        | F::CompletedIntegratorStep
        | F::SetTime
        | F::SetContinuousStates
        | F::GetContinuousStateDerivatives
        | F::GetEventIndicators
        | F::GetContinuousStates
        | F::GetNominalsOfContinuousStates
        | F::GetNumberOfEventIndicators
        | F::GetNumberOfContinuousStates => Some(Kind::ModelExchange),
        // Event Mode of Co-Simulation needs eventModeUsed, which the FMU refuses: in this
        // FMU these functions are Model Exchange's.
        F::EnterEventMode | F::EvaluateDiscreteStates | F::UpdateDiscreteStates => {
            Some(Kind::ModelExchange)
        }
        F::EnterStepMode | F::GetOutputDerivatives | F::DoStep => Some(Kind::CoSimulation),
        _ => None,
    }
}

impl Call for Func3 {
    #[inline]
    fn api(self) -> Api {
        Api::Fmi3
    }
    #[inline(always)]
    fn gate(self) -> u64 {
        FMI3_GATES[self as usize]
    }
    #[inline]
    fn allowed(self, state: State) -> bool {
        self.allowed_in(state)
    }
    fn states(self) -> Vec<State> {
        self.allowed_states()
    }
    fn state_name(state: State) -> &'static str {
        fmi3_state_name(state)
    }
    #[inline]
    fn only(self) -> Option<Kind> {
        fmi3_only(self)
    }
    fn wrong_kind_because(self, kind: Kind) -> Option<&'static str> {
        use Func3 as F;
        match (self, kind) {
            (
                F::EnterEventMode | F::EvaluateDiscreteStates | F::UpdateDiscreteStates,
                Kind::CoSimulation,
            ) => Some(
                "this FMU has no Event Mode in Co-Simulation (hasEventMode=\"false\"; instantiate with eventModeUsed = false)",
            ),
            _ => None,
        }
    }
    fn never_because(self) -> Option<&'static str> {
        use Func3 as F;
        Some(match self {
            F::EnterStepMode => {
                "this FMU has no Event Mode in Co-Simulation (hasEventMode=\"false\"; instantiate with eventModeUsed = false)"
            }
            F::GetClock
            | F::SetClock
            | F::GetIntervalDecimal
            | F::GetIntervalFraction
            | F::GetShiftDecimal
            | F::GetShiftFraction
            | F::SetIntervalDecimal
            | F::SetIntervalFraction
            | F::SetShiftDecimal
            | F::SetShiftFraction => "this FMU has no clocks",
            F::EnterConfigurationMode | F::ExitConfigurationMode => {
                "this FMU has no structural parameters to configure"
            }
            F::ActivateModelPartition => "a Scheduled Execution function; this FMU offers none",
            _ => return None,
        })
    }
}

// The FMI 3.0 allowed-call table for a Co-Simulation instance without Event Mode, clocks or
// structural parameters (FMI 3.0 §2.3, §4.2), over the layer's states (see
// `fmi3_state_name`). Get/Set in Instantiated are allowed (FMI 3.0 lets a start value be read
// there, FMI 2.0 did not); which variable may be set in which state is `may_set`, the same rules
// as FMI 2.0's. Deviations, as for FMI 2.0: fmi3FreeInstance is also accepted in *fatal*;
// values may be read in Step Discarded (for debugging; FMI 3.0 names no such state, the
// Reference FMUs do).
funcs! {
    /// Every function of `fmi3FunctionTypes.h` (common, Model Exchange, Co-Simulation and
    /// Scheduled Execution: an FMU exports them all, those it does not support refuse).
    Func3, 75;
    GetVersion => "fmi3GetVersion", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | Fatal | EventMode | ContinuousTimeMode];
    SetDebugLogging => "fmi3SetDebugLogging", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    InstantiateModelExchange => "fmi3InstantiateModelExchange", [];
    InstantiateCoSimulation => "fmi3InstantiateCoSimulation", [];
    InstantiateScheduledExecution => "fmi3InstantiateScheduledExecution", [];
    FreeInstance => "fmi3FreeInstance", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | Fatal | EventMode | ContinuousTimeMode];
    EnterInitializationMode => "fmi3EnterInitializationMode", [Instantiated];
    ExitInitializationMode => "fmi3ExitInitializationMode", [InitializationMode];
    EnterEventMode => "fmi3EnterEventMode", [ContinuousTimeMode];
    Terminate => "fmi3Terminate", [StepComplete | StepFailed | EventMode | ContinuousTimeMode];
    Reset => "fmi3Reset", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetFloat32 => "fmi3GetFloat32", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetFloat64 => "fmi3GetFloat64", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetInt8 => "fmi3GetInt8", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetUInt8 => "fmi3GetUInt8", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetInt16 => "fmi3GetInt16", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetUInt16 => "fmi3GetUInt16", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetInt32 => "fmi3GetInt32", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetUInt32 => "fmi3GetUInt32", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetInt64 => "fmi3GetInt64", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetUInt64 => "fmi3GetUInt64", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetBoolean => "fmi3GetBoolean", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetString => "fmi3GetString", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetBinary => "fmi3GetBinary", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetClock => "fmi3GetClock", [];
    SetFloat32 => "fmi3SetFloat32", [Instantiated | InitializationMode | StepComplete | EventMode | ContinuousTimeMode];
    SetFloat64 => "fmi3SetFloat64", [Instantiated | InitializationMode | StepComplete | EventMode | ContinuousTimeMode];
    SetInt8 => "fmi3SetInt8", [Instantiated | InitializationMode | StepComplete | EventMode];
    SetUInt8 => "fmi3SetUInt8", [Instantiated | InitializationMode | StepComplete | EventMode];
    SetInt16 => "fmi3SetInt16", [Instantiated | InitializationMode | StepComplete | EventMode];
    SetUInt16 => "fmi3SetUInt16", [Instantiated | InitializationMode | StepComplete | EventMode];
    SetInt32 => "fmi3SetInt32", [Instantiated | InitializationMode | StepComplete | EventMode];
    SetUInt32 => "fmi3SetUInt32", [Instantiated | InitializationMode | StepComplete | EventMode];
    SetInt64 => "fmi3SetInt64", [Instantiated | InitializationMode | StepComplete | EventMode];
    SetUInt64 => "fmi3SetUInt64", [Instantiated | InitializationMode | StepComplete | EventMode];
    SetBoolean => "fmi3SetBoolean", [Instantiated | InitializationMode | StepComplete | EventMode];
    SetString => "fmi3SetString", [Instantiated | InitializationMode | StepComplete | EventMode];
    SetBinary => "fmi3SetBinary", [Instantiated | InitializationMode | StepComplete | EventMode];
    SetClock => "fmi3SetClock", [];
    GetNumberOfVariableDependencies => "fmi3GetNumberOfVariableDependencies", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetVariableDependencies => "fmi3GetVariableDependencies", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetFMUState => "fmi3GetFMUState", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    SetFMUState => "fmi3SetFMUState", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    FreeFMUState => "fmi3FreeFMUState", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    SerializedFMUStateSize => "fmi3SerializedFMUStateSize", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    SerializeFMUState => "fmi3SerializeFMUState", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    DeserializeFMUState => "fmi3DeserializeFMUState", [Instantiated | InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetDirectionalDerivative => "fmi3GetDirectionalDerivative", [InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    GetAdjointDerivative => "fmi3GetAdjointDerivative", [InitializationMode | StepComplete | StepFailed | Terminated | Error | EventMode | ContinuousTimeMode];
    EnterConfigurationMode => "fmi3EnterConfigurationMode", [];
    ExitConfigurationMode => "fmi3ExitConfigurationMode", [];
    GetIntervalDecimal => "fmi3GetIntervalDecimal", [];
    GetIntervalFraction => "fmi3GetIntervalFraction", [];
    GetShiftDecimal => "fmi3GetShiftDecimal", [];
    GetShiftFraction => "fmi3GetShiftFraction", [];
    SetIntervalDecimal => "fmi3SetIntervalDecimal", [];
    SetIntervalFraction => "fmi3SetIntervalFraction", [];
    SetShiftDecimal => "fmi3SetShiftDecimal", [];
    SetShiftFraction => "fmi3SetShiftFraction", [];
    EvaluateDiscreteStates => "fmi3EvaluateDiscreteStates", [EventMode];
    UpdateDiscreteStates => "fmi3UpdateDiscreteStates", [EventMode];
    EnterContinuousTimeMode => "fmi3EnterContinuousTimeMode", [EventMode];
    CompletedIntegratorStep => "fmi3CompletedIntegratorStep", [ContinuousTimeMode];
    SetTime => "fmi3SetTime", [EventMode | ContinuousTimeMode];
    SetContinuousStates => "fmi3SetContinuousStates", [ContinuousTimeMode];
    GetContinuousStateDerivatives => "fmi3GetContinuousStateDerivatives", [InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error];
    GetEventIndicators => "fmi3GetEventIndicators", [InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error];
    GetContinuousStates => "fmi3GetContinuousStates", [InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error];
    GetNominalsOfContinuousStates => "fmi3GetNominalsOfContinuousStates", [Instantiated | InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error];
    GetNumberOfEventIndicators => "fmi3GetNumberOfEventIndicators", [Instantiated | InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error];
    GetNumberOfContinuousStates => "fmi3GetNumberOfContinuousStates", [Instantiated | InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error];
    EnterStepMode => "fmi3EnterStepMode", [];
    GetOutputDerivatives => "fmi3GetOutputDerivatives", [StepComplete | StepFailed | Terminated | Error];
    DoStep => "fmi3DoStep", [StepComplete];
    ActivateModelPartition => "fmi3ActivateModelPartition", [];
}

/// Whether `fmi2Set{Real,Integer,Boolean,String}` may set variable `v` in `state`: the
/// standard's table [`fmi2::may_set`] for the row's attributes. `Err` carries the reason for the
/// message.
pub fn may_set(v: &VariableInfo, state: State) -> Result<(), &'static str> {
    fmi2::may_set(v.causality, v.variability, v.initial, state)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{BaseType, Causality, Initial, Variability};

    /// The compile-time gate of every function says what the three checks it replaces say:
    /// the interface, the kind, and the state table.
    fn gates_agree<C: Call>(funcs: &[C]) {
        for &f in funcs {
            for api in [Api::Fmi2, Api::Fmi3] {
                for kind in [Kind::CoSimulation, Kind::ModelExchange] {
                    for state in State::ALL {
                        assert_eq!(
                            f.admits(api, kind, state),
                            api == f.api() && f.allowed_for(state, kind),
                            "{f} for an {} {} instance in {state}",
                            api.name(),
                            kind.name()
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_gates_are_the_interface_kind_and_state_checks() {
        gates_agree(Func::ALL);
        gates_agree(Func3::ALL);
    }

    #[test]
    fn seventy_five_fmi3_functions_each_allowed_somewhere_or_refused_with_a_reason() {
        assert_eq!(Func3::ALL.len(), 75);
        let mut names: Vec<_> = Func3::ALL.iter().map(|f| f.name()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 75);
        for f in Func3::ALL {
            let never = f.allowed_states().is_empty();
            let instantiate = matches!(
                f,
                Func3::InstantiateModelExchange
                    | Func3::InstantiateCoSimulation
                    | Func3::InstantiateScheduledExecution
            );
            assert_eq!(
                never && !instantiate,
                f.never_because().is_some(),
                "{f}: a function allowed nowhere needs a reason, others none"
            );
            // A function of one kind is allowed only in states its kind reaches.
            if let Some(k) = f.only() {
                for s in f.allowed_states() {
                    assert!(k.reaches(s), "{f} in {s}");
                }
            }
            // Nothing is ever entered that FMI 3.0 lacks.
            assert!(!f.allowed_in(State::StepInProgress) && !f.allowed_in(State::StepCanceled));
        }
    }

    #[test]
    fn forty_four_functions() {
        assert_eq!(Func::ALL.len(), 44);
        let mut names: Vec<_> = Func::ALL.iter().map(|f| f.name()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 44);
    }

    #[test]
    fn serialised_state_codes_roundtrip() {
        for s in State::ALL {
            let back = state_from_code(state_code(s));
            if Func::GetFMUstate.allowed_in(s) {
                assert_eq!(back, Some(s));
            } else {
                assert_eq!(back, None);
            }
        }
        assert_eq!(state_from_code(200), None);
    }

    #[test]
    fn set_permissions() {
        use Causality as C;
        use Variability as V;
        let par_fixed = VariableInfo::new("p", 0, BaseType::Real, C::Parameter, V::Fixed);
        let par_tun = VariableInfo::new("q", 1, BaseType::Real, C::Parameter, V::Tunable);
        let input = VariableInfo::new("u", 2, BaseType::Real, C::Input, V::Continuous);
        let out_calc = VariableInfo::new("y", 3, BaseType::Real, C::Output, V::Continuous);
        let out_exact = out_calc.clone().with_initial(Initial::Exact);
        let local_approx = VariableInfo::new("l", 4, BaseType::Real, C::Local, V::Continuous)
            .with_initial(Initial::Approx);
        let calc_par = VariableInfo::new("c", 5, BaseType::Real, C::CalculatedParameter, V::Fixed);
        let constant = VariableInfo::new("k", 6, BaseType::Real, C::Output, V::Constant);
        let ok = |v: &VariableInfo, s| may_set(v, s).is_ok();
        use State as S;
        assert!(ok(&par_fixed, S::Instantiated) && ok(&par_fixed, S::InitializationMode));
        assert!(!ok(&par_fixed, S::StepComplete));
        assert!(ok(&par_tun, S::StepComplete));
        assert!(ok(&input, S::Instantiated) && ok(&input, S::InitializationMode));
        assert!(ok(&input, S::StepComplete));
        assert!(!ok(&out_calc, S::Instantiated) && !ok(&out_calc, S::InitializationMode));
        assert!(!ok(&out_calc, S::StepComplete));
        assert!(ok(&out_exact, S::Instantiated) && ok(&out_exact, S::InitializationMode));
        assert!(!ok(&out_exact, S::StepComplete));
        assert!(ok(&local_approx, S::Instantiated));
        assert!(!ok(&local_approx, S::InitializationMode));
        assert!(!ok(&calc_par, S::Instantiated));
        for s in State::ALL {
            assert!(!ok(&constant, s));
        }
    }
}
