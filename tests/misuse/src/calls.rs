//! The 30 FMI 2.0 functions that take an instance (all but `fmi2GetTypesPlatform`,
//! `fmi2GetVersion`, `fmi2Instantiate` and `fmi2FreeInstance`), the states in which the standard
//! allows each, and one call of each with given arguments on any component pointer.

use std::ffi::{c_char, CString};
use std::ptr;

use importer::ffi::{Component, FmuStatePtr, RawApi, FMI2_FALSE, FMI2_TRUE};

use crate::harness::{State, DO_STEP_STATUS, LAST_SUCCESSFUL_TIME, PENDING_STATUS, TERMINATED};

/// Declares [`F`] from one list of the functions; [`F::ALL`] and [`F::name`] (the C name,
/// `fmi2` + the variant) derive from it.
macro_rules! functions {
    ($($f:ident,)*) => {
        /// An FMI 2.0 function taking an `fmi2Component`.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum F {
            $($f,)*
        }

        impl F {
            pub const ALL: [F; [$(stringify!($f),)*].len()] = [$(F::$f,)*];

            pub fn name(self) -> &'static str {
                match self {
                    $(F::$f => concat!("fmi2", stringify!($f)),)*
                }
            }
        }
    };
}

functions! {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

use F::*;

impl F {
    /// Whether FMI 2.0 allows the call in `state`: the Co-Simulation state table of §4.2.4
    /// (columns instantiated, initializationMode, stepComplete, terminated, error; the states
    /// stepInProgress, stepFailed, stepCanceled and fatal are not reached by the suite).
    pub fn allowed_in(self, state: State) -> bool {
        use State::*;
        let s = state;
        match self {
            // Every state with an instance except fatal (and startAndEnd).
            SetDebugLogging
            | Reset
            | GetFMUstate
            | SetFMUstate
            | FreeFMUstate
            | SerializedFMUstateSize
            | SerializeFMUstate
            | DeSerializeFMUstate => true,
            SetupExperiment | EnterInitializationMode => s == Instantiated,
            ExitInitializationMode => s == InitializationMode,
            Terminate => s == StepComplete,
            GetReal | GetInteger | GetBoolean | GetString | GetDirectionalDerivative => {
                s != Instantiated
            }
            SetReal | SetInteger | SetBoolean | SetString | SetRealInputDerivatives => {
                matches!(s, Instantiated | InitializationMode | StepComplete)
            }
            GetRealOutputDerivatives => matches!(s, StepComplete | Terminated | Error),
            DoStep => s == StepComplete,
            CancelStep => false, // stepInProgress only
            GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
                matches!(s, StepComplete | Terminated)
            }
        }
    }
}

/// The arguments one [`invoke`] passes. Every array is valid for the count passed.
pub struct Args {
    /// Per base type (Real, Integer, Boolean, String): a variable to read, or `None` for nvr = 0.
    pub get: [Option<u32>; 4],
    /// A Real to set with its value (`None`: nvr = 0); likewise Integer, Boolean, String.
    pub set_real: Option<(u32, f64)>,
    pub set_integer: Option<(u32, i32)>,
    pub set_boolean: Option<(u32, i32)>,
    pub set_string: Option<(u32, CString)>,
    /// The state for Set/Free/SerializedSize/Serialize (NULL allowed).
    pub state: FmuStatePtr,
    /// Bytes for DeSerialize.
    pub bytes: Vec<u8>,
    /// `currentCommunicationPoint` and `communicationStepSize` for DoStep.
    pub t: f64,
    pub h: f64,
    /// States created by GetFMUstate/DeSerializeFMUstate calls (to be freed by the caller).
    pub created: Vec<FmuStatePtr>,
}

impl Default for Args {
    fn default() -> Self {
        Args {
            get: [None; 4],
            set_real: None,
            set_integer: None,
            set_boolean: None,
            set_string: None,
            state: ptr::null_mut(),
            bytes: vec![0u8; 64],
            t: 0.0,
            h: 1e-3,
            created: Vec::new(),
        }
    }
}

fn vr_arg(v: &Option<u32>) -> (*const u32, usize) {
    match v {
        Some(vr) => (vr as *const u32, 1),
        None => (ptr::null(), 0),
    }
}

/// Calls `f` on component `c` with `a`'s arguments and returns the raw status.
///
/// # Safety
/// `c` must be NULL, a live component of the FMU whose functions `api` holds, or a pointer to at
/// least 64 readable bytes (a foreign pointer the FMU is expected to refuse); `a.state` likewise
/// NULL, a live state of this FMU or readable foreign memory.
pub unsafe fn invoke(api: &RawApi, c: Component, f: F, a: &mut Args) -> i32 {
    let mut real = [0.0f64; 1];
    let mut int = [0i32; 1];
    let mut string: [*const c_char; 1] = [ptr::null()];
    let mut size = 0usize;
    let mut status_out = [0u64; 2];
    let mut new_state: FmuStatePtr = ptr::null_mut();
    let mut serial = vec![0u8; 1 << 16];
    // SAFETY: every array argument points to live local memory of at least the count passed
    // (one element, or NULL with a count of 0); strings are NUL-terminated CStrings of `a`; the
    // serialisation buffer is 64 KiB and its size is passed; `c` and `a.state` are as the
    // caller guarantees.
    unsafe {
        match f {
            SetDebugLogging => (api.fmi2SetDebugLogging)(c, FMI2_TRUE, 0, ptr::null()),
            SetupExperiment => (api.fmi2SetupExperiment)(c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0),
            EnterInitializationMode => (api.fmi2EnterInitializationMode)(c),
            ExitInitializationMode => (api.fmi2ExitInitializationMode)(c),
            Terminate => (api.fmi2Terminate)(c),
            Reset => (api.fmi2Reset)(c),
            GetReal => {
                let (p, n) = vr_arg(&a.get[0]);
                (api.fmi2GetReal)(c, p, n, real.as_mut_ptr())
            }
            GetInteger => {
                let (p, n) = vr_arg(&a.get[1]);
                (api.fmi2GetInteger)(c, p, n, int.as_mut_ptr())
            }
            GetBoolean => {
                let (p, n) = vr_arg(&a.get[2]);
                (api.fmi2GetBoolean)(c, p, n, int.as_mut_ptr())
            }
            GetString => {
                let (p, n) = vr_arg(&a.get[3]);
                (api.fmi2GetString)(c, p, n, string.as_mut_ptr())
            }
            SetReal => match &a.set_real {
                Some((vr, x)) => (api.fmi2SetReal)(c, vr, 1, x),
                None => (api.fmi2SetReal)(c, ptr::null(), 0, ptr::null()),
            },
            SetInteger => match &a.set_integer {
                Some((vr, x)) => (api.fmi2SetInteger)(c, vr, 1, x),
                None => (api.fmi2SetInteger)(c, ptr::null(), 0, ptr::null()),
            },
            SetBoolean => match &a.set_boolean {
                Some((vr, x)) => (api.fmi2SetBoolean)(c, vr, 1, x),
                None => (api.fmi2SetBoolean)(c, ptr::null(), 0, ptr::null()),
            },
            SetString => match &a.set_string {
                Some((vr, s)) => {
                    let p = [s.as_ptr()];
                    (api.fmi2SetString)(c, vr, 1, p.as_ptr())
                }
                None => (api.fmi2SetString)(c, ptr::null(), 0, ptr::null()),
            },
            GetFMUstate => {
                let s = (api.fmi2GetFMUstate)(c, &mut new_state);
                if !new_state.is_null() {
                    a.created.push(new_state);
                }
                s
            }
            SetFMUstate => (api.fmi2SetFMUstate)(c, a.state),
            FreeFMUstate => (api.fmi2FreeFMUstate)(c, &mut a.state),
            SerializedFMUstateSize => (api.fmi2SerializedFMUstateSize)(c, a.state, &mut size),
            SerializeFMUstate => {
                (api.fmi2SerializeFMUstate)(c, a.state, serial.as_mut_ptr().cast(), serial.len())
            }
            DeSerializeFMUstate => {
                let s = (api.fmi2DeSerializeFMUstate)(
                    c,
                    a.bytes.as_ptr().cast(),
                    a.bytes.len(),
                    &mut new_state,
                );
                if !new_state.is_null() {
                    a.created.push(new_state);
                }
                s
            }
            GetDirectionalDerivative => (api.fmi2GetDirectionalDerivative)(
                c,
                ptr::null(),
                0,
                ptr::null(),
                0,
                ptr::null(),
                ptr::null_mut(),
            ),
            SetRealInputDerivatives => {
                (api.fmi2SetRealInputDerivatives)(c, ptr::null(), 0, ptr::null(), ptr::null())
            }
            GetRealOutputDerivatives => {
                (api.fmi2GetRealOutputDerivatives)(c, ptr::null(), 0, ptr::null(), ptr::null_mut())
            }
            DoStep => (api.fmi2DoStep)(c, a.t, a.h, FMI2_TRUE),
            CancelStep => (api.fmi2CancelStep)(c),
            GetStatus => (api.fmi2GetStatus)(c, DO_STEP_STATUS, status_out.as_mut_ptr().cast()),
            GetRealStatus => {
                (api.fmi2GetRealStatus)(c, LAST_SUCCESSFUL_TIME, status_out.as_mut_ptr().cast())
            }
            GetIntegerStatus => {
                (api.fmi2GetIntegerStatus)(c, DO_STEP_STATUS, status_out.as_mut_ptr().cast())
            }
            GetBooleanStatus => {
                (api.fmi2GetBooleanStatus)(c, TERMINATED, status_out.as_mut_ptr().cast())
            }
            GetStringStatus => {
                (api.fmi2GetStringStatus)(c, PENDING_STATUS, status_out.as_mut_ptr().cast())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn allowed_call_table_rows() {
        use State::*;
        let states = |f: F| -> Vec<State> {
            State::REACHABLE
                .into_iter()
                .filter(|s| f.allowed_in(*s))
                .collect()
        };
        // Rows of the FMI 2.0 Co-Simulation table (§4.2.4), columns instantiated,
        // initializationMode, stepComplete, terminated, error.
        assert_eq!(states(DoStep), [StepComplete]);
        assert_eq!(states(Terminate), [StepComplete]);
        assert_eq!(states(ExitInitializationMode), [InitializationMode]);
        assert_eq!(states(SetupExperiment), [Instantiated]);
        assert_eq!(
            states(GetReal),
            [InitializationMode, StepComplete, Terminated, Error]
        );
        assert_eq!(
            states(SetString),
            [Instantiated, InitializationMode, StepComplete]
        );
        assert_eq!(
            states(GetRealOutputDerivatives),
            [StepComplete, Terminated, Error]
        );
        assert_eq!(states(GetBooleanStatus), [StepComplete, Terminated]);
        assert_eq!(states(Reset), State::REACHABLE);
        assert_eq!(states(DeSerializeFMUstate), State::REACHABLE);
        assert!(states(CancelStep).is_empty());
        assert_eq!(F::ALL.len(), 30);
    }
}
