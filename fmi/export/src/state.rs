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
