//! The FMI 2.0 Co-Simulation state machine (standard §4.2.4) as data.

use std::fmt;

use crate::model::{Causality, Initial, Variability, VariableInfo};

/// The state of an FMU instance. (*startAndEnd* has no instance and so no value here.)
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum State {
    /// After `fmi2Instantiate` / `fmi2Reset`.
    Instantiated = 0,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode = 1,
    /// *slaveInitialized/stepComplete*: ready for `fmi2DoStep`.
    StepComplete = 2,
    /// An asynchronous step is running (never entered: `canRunAsynchronuously="false"`).
    StepInProgress = 3,
    /// `fmi2DoStep` returned `fmi2Discard`.
    StepFailed = 4,
    /// An asynchronous step was cancelled (never entered).
    StepCanceled = 5,
    /// After `fmi2Terminate`.
    Terminated = 6,
    /// A function returned `fmi2Error`.
    Error = 7,
    /// A function returned `fmi2Fatal`.
    Fatal = 8,
}

impl State {
    /// Every state, in declaration order.
    pub const ALL: [State; 9] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepInProgress,
        State::StepFailed,
        State::StepCanceled,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];

    pub(crate) const fn bit(self) -> u16 {
        1 << (self as u16)
    }

    /// The name as in the standard's state diagram.
    pub const fn name(self) -> &'static str {
        match self {
            State::Instantiated => "instantiated",
            State::InitializationMode => "initializationMode",
            State::StepComplete => "stepComplete",
            State::StepInProgress => "stepInProgress",
            State::StepFailed => "stepFailed",
            State::StepCanceled => "stepCanceled",
            State::Terminated => "terminated",
            State::Error => "error",
            State::Fatal => "fatal",
        }
    }

    /// The code used in serialised FMU states.
    pub(crate) const fn code(self) -> u8 {
        self as u8
    }

    /// The state for a serialised code; only states in which `fmi2GetFMUstate` is allowed.
    pub(crate) fn from_code(code: u8) -> Option<State> {
        let s = *State::ALL.get(usize::from(code))?;
        Func::GetFMUstate.allowed_in(s).then_some(s)
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

macro_rules! funcs {
    ($( $variant:ident => $name:literal, [$($state:ident)|*] ;)*) => {
        /// Every FMI 2.0 function of the common and Co-Simulation interface.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Func {
            $(
                #[doc = concat!("`", $name, "`")]
                $variant,
            )*
        }

        impl Func {
            /// All 34 functions.
            pub const ALL: &'static [Func] = &[$(Func::$variant,)*];

            /// The C name, e.g. `"fmi2DoStep"`.
            pub const fn name(self) -> &'static str {
                match self { $(Func::$variant => $name,)* }
            }

            const fn mask(self) -> u16 {
                match self { $(Func::$variant => 0 $(| State::$state.bit())*,)* }
            }
        }
    };
}

// The allowed-call table. Rows: the functions; the states listed are those in which the function
// may be called (FMI 2.0 §4.2.4, table "Co-Simulation"; GetTypesPlatform, GetVersion and
// Instantiate need no instance). Deviations, both documented in the crate docs:
// * fmi2FreeInstance is also accepted in *fatal* (the standard forbids every call there, but
//   freeing the memory is harmless and avoids a leak).
// * *stepInProgress* and *stepCanceled* are never entered (no asynchronous steps).
funcs! {
    GetTypesPlatform => "fmi2GetTypesPlatform", [Instantiated | InitializationMode | StepComplete | StepInProgress | StepFailed | StepCanceled | Terminated | Error | Fatal];
    GetVersion => "fmi2GetVersion", [Instantiated | InitializationMode | StepComplete | StepInProgress | StepFailed | StepCanceled | Terminated | Error | Fatal];
    SetDebugLogging => "fmi2SetDebugLogging", [Instantiated | InitializationMode | StepComplete | StepInProgress | StepFailed | StepCanceled | Terminated | Error];
    Instantiate => "fmi2Instantiate", [];
    FreeInstance => "fmi2FreeInstance", [Instantiated | InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error | Fatal];
    SetupExperiment => "fmi2SetupExperiment", [Instantiated];
    EnterInitializationMode => "fmi2EnterInitializationMode", [Instantiated];
    ExitInitializationMode => "fmi2ExitInitializationMode", [InitializationMode];
    Terminate => "fmi2Terminate", [StepComplete | StepFailed];
    Reset => "fmi2Reset", [Instantiated | InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error];
    GetReal => "fmi2GetReal", [InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error];
    GetInteger => "fmi2GetInteger", [InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error];
    GetBoolean => "fmi2GetBoolean", [InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error];
    GetString => "fmi2GetString", [InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error];
    SetReal => "fmi2SetReal", [Instantiated | InitializationMode | StepComplete];
    SetInteger => "fmi2SetInteger", [Instantiated | InitializationMode | StepComplete];
    SetBoolean => "fmi2SetBoolean", [Instantiated | InitializationMode | StepComplete];
    SetString => "fmi2SetString", [Instantiated | InitializationMode | StepComplete];
    GetFMUstate => "fmi2GetFMUstate", [Instantiated | InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error];
    SetFMUstate => "fmi2SetFMUstate", [Instantiated | InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error];
    FreeFMUstate => "fmi2FreeFMUstate", [Instantiated | InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error];
    SerializedFMUstateSize => "fmi2SerializedFMUstateSize", [Instantiated | InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error];
    SerializeFMUstate => "fmi2SerializeFMUstate", [Instantiated | InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error];
    DeSerializeFMUstate => "fmi2DeSerializeFMUstate", [Instantiated | InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error];
    GetDirectionalDerivative => "fmi2GetDirectionalDerivative", [InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error];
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

impl Func {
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

impl fmt::Display for Func {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Whether `fmi2Set{Real,Integer,Boolean,String}` may set variable `v` in `state`: the footnotes of
/// the FMI 2.0 Co-Simulation state table.
///
/// * *instantiated*: variability ≠ constant and `initial` ∈ {exact, approx}, or an input
///   (inputs have no `initial` but a required start value).
/// * *initializationMode*: variability ≠ constant and `initial` = exact, or an input.
/// * *stepComplete*: an input, or a parameter with variability = tunable.
/// * any other state: never (the function itself is not allowed there).
///
/// `Err` carries the reason for the message.
pub fn may_set(v: &VariableInfo, state: State) -> Result<(), &'static str> {
    let initial = v.effective_initial();
    let is_input = v.causality == Causality::Input;
    if v.variability == Variability::Constant {
        return Err("a constant can never be set");
    }
    if v.causality == Causality::Independent {
        return Err("the independent variable can never be set");
    }
    match state {
        State::Instantiated => {
            if is_input || matches!(initial, Some(Initial::Exact | Initial::Approx)) {
                Ok(())
            } else {
                Err("before initialization only variables with initial=\"exact\" or \"approx\" and inputs can be set")
            }
        }
        State::InitializationMode => {
            if is_input || initial == Some(Initial::Exact) {
                Ok(())
            } else {
                Err("in initialization mode only variables with initial=\"exact\" and inputs can be set")
            }
        }
        State::StepComplete => {
            if is_input
                || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
            {
                Ok(())
            } else {
                Err("after initialization only inputs and tunable parameters can be set")
            }
        }
        _ => Err("no variable can be set in this state"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::BaseType;

    #[test]
    fn thirty_four_functions() {
        assert_eq!(Func::ALL.len(), 34);
        let mut names: Vec<_> = Func::ALL.iter().map(|f| f.name()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 34);
    }

    #[test]
    fn serialised_state_codes_roundtrip() {
        for s in State::ALL {
            let back = State::from_code(s.code());
            if Func::GetFMUstate.allowed_in(s) {
                assert_eq!(back, Some(s));
            } else {
                assert_eq!(back, None);
            }
        }
        assert_eq!(State::from_code(200), None);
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
