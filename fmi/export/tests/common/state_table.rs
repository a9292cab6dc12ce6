//! The FMI 2.0 Co-Simulation allowed-call table, driven through the C API.

use std::ptr;

use super::*;

/// The states the suite can reach (stepInProgress and stepCanceled need asynchronous steps).
pub const STATES: [&str; 7] = [
    "instantiated",
    "initializationMode",
    "stepComplete",
    "stepFailed",
    "terminated",
    "error",
    "fatal",
];

/// Transcribed from FMI 2.0 §4.2.4 (independently of the crate's own table): for each function,
/// the reachable states in which it may be called.
pub fn expected_allowed(func: &str) -> &'static [&'static str] {
    const I: &str = "instantiated";
    const N: &str = "initializationMode";
    const C: &str = "stepComplete";
    const F: &str = "stepFailed";
    const T: &str = "terminated";
    const E: &str = "error";
    match func {
        "fmi2SetDebugLogging" => &[I, N, C, F, T, E],
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => &[I],
        "fmi2ExitInitializationMode" => &[N],
        "fmi2Terminate" => &[C, F],
        "fmi2Reset" => &[I, N, C, F, T, E],
        "fmi2GetReal" | "fmi2GetInteger" | "fmi2GetBoolean" | "fmi2GetString" => &[N, C, F, T, E],
        "fmi2SetReal" | "fmi2SetInteger" | "fmi2SetBoolean" | "fmi2SetString" => &[I, N, C],
        "fmi2GetFMUstate"
        | "fmi2SetFMUstate"
        | "fmi2FreeFMUstate"
        | "fmi2SerializedFMUstateSize"
        | "fmi2SerializeFMUstate"
        | "fmi2DeSerializeFMUstate" => &[I, N, C, F, T, E],
        "fmi2GetDirectionalDerivative" => &[N, C, F, T, E],
        "fmi2SetRealInputDerivatives" => &[I, N, C],
        "fmi2GetRealOutputDerivatives" => &[C, F, T, E],
        "fmi2DoStep" => &[C],
        "fmi2CancelStep" => &[],
        "fmi2GetStatus"
        | "fmi2GetRealStatus"
        | "fmi2GetIntegerStatus"
        | "fmi2GetBooleanStatus"
        | "fmi2GetStringStatus" => &[C, F, T],
        other => panic!("unknown function {other}"),
    }
}

/// An instance driven into `state`, with an empty log.
pub fn make(api: &Api, state: &str) -> Fmu {
    let f = Fmu::new(api);
    match state {
        "instantiated" => {}
        "initializationMode" => {
            assert_eq!(f.setup(0.0, None), fmi2OK);
            assert_eq!(f.enter(), fmi2OK);
        }
        "stepComplete" => f.init(),
        "stepFailed" => {
            f.init();
            assert_eq!(f.set_integer(VR_FAULT, FAULT_DISCARD), fmi2OK);
            assert_eq!(f.step(0.0, 0.1), fmi2Discard);
        }
        "terminated" => {
            f.init();
            assert_eq!(f.terminate(), fmi2OK);
        }
        "error" => {
            f.init();
            assert_eq!(f.step(0.0, -1.0), fmi2Error);
        }
        "fatal" => {
            f.init();
            assert_eq!(f.set_integer(VR_FAULT, FAULT_PANIC_STEP), fmi2OK);
            assert_eq!(f.step(0.0, 0.1), fmi2Fatal);
        }
        other => panic!("cannot reach {other}"),
    }
    f.log.clear();
    f
}

type Call = fn(&Fmu) -> fmi2Status;

/// Every instance function with harmless, valid arguments.
pub fn calls() -> Vec<(&'static str, Call)> {
    vec![
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        ("fmi2SetDebugLogging", |f| unsafe {
            (f.api.set_debug_logging)(f.c, fmi2False, 0, ptr::null())
        }),
        ("fmi2SetupExperiment", |f| f.setup(0.0, None)),
        ("fmi2EnterInitializationMode", |f| f.enter()),
        ("fmi2ExitInitializationMode", |f| f.exit()),
        ("fmi2Terminate", |f| f.terminate()),
        ("fmi2Reset", |f| f.reset()),
        ("fmi2GetReal", |f| f.get_reals(&[VR_X]).0),
        ("fmi2GetInteger", |f| f.integer(VR_STEPS).0),
        ("fmi2GetBoolean", |f| f.boolean(VR_POSITIVE).0),
        ("fmi2GetString", |f| f.string(VR_LABEL).0),
        ("fmi2SetReal", |f| f.set_real(VR_U, 0.5)),
        ("fmi2SetInteger", |f| f.set_integer(VR_FAULT, 0)),
        ("fmi2SetBoolean", |f| f.set_boolean(VR_ENABLED, fmi2True)),
        ("fmi2SetString", |f| f.set_string(VR_LABEL, "x")),
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        ("fmi2GetFMUstate", |f| unsafe {
            let mut s: fmi2FMUstate = ptr::null_mut();
            let st = (f.api.get_fmu_state)(f.c, &mut s);
            if st == fmi2OK {
                assert_eq!((f.api.free_fmu_state)(f.c, &mut s), fmi2OK);
            }
            st
        }),
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        ("fmi2SetFMUstate", |f| unsafe {
            (f.api.set_fmu_state)(f.c, ptr::null_mut())
        }),
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        ("fmi2FreeFMUstate", |f| unsafe {
            let mut s: fmi2FMUstate = ptr::null_mut();
            (f.api.free_fmu_state)(f.c, &mut s)
        }),
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        ("fmi2SerializedFMUstateSize", |f| unsafe {
            let mut n = 0usize;
            (f.api.serialized_fmu_state_size)(f.c, ptr::null_mut(), &mut n)
        }),
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        ("fmi2SerializeFMUstate", |f| unsafe {
            (f.api.serialize_fmu_state)(f.c, ptr::null_mut(), ptr::null_mut(), 0)
        }),
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        ("fmi2DeSerializeFMUstate", |f| unsafe {
            let mut s: fmi2FMUstate = ptr::null_mut();
            (f.api.deserialize_fmu_state)(f.c, ptr::null(), 0, &mut s)
        }),
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        ("fmi2GetDirectionalDerivative", |f| unsafe {
            (f.api.get_directional_derivative)(
                f.c,
                ptr::null(),
                0,
                ptr::null(),
                0,
                ptr::null(),
                ptr::null_mut(),
            )
        }),
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        ("fmi2SetRealInputDerivatives", |f| unsafe {
            (f.api.set_real_input_derivatives)(f.c, ptr::null(), 0, ptr::null(), ptr::null())
        }),
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        ("fmi2GetRealOutputDerivatives", |f| unsafe {
            (f.api.get_real_output_derivatives)(f.c, ptr::null(), 0, ptr::null(), ptr::null_mut())
        }),
        ("fmi2DoStep", |f| f.step(0.0, 0.1)),
        ("fmi2CancelStep", |f| f.cancel()),
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        ("fmi2GetStatus", |f| unsafe {
            let mut v = -1;
            (f.api.get_status)(f.c, fmi2DoStepStatus, &mut v)
        }),
        ("fmi2GetRealStatus", |f| {
            f.real_status(fmi2LastSuccessfulTime).0
        }),
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        ("fmi2GetIntegerStatus", |f| unsafe {
            let mut v = -1;
            (f.api.get_integer_status)(f.c, fmi2DoStepStatus, &mut v)
        }),
        ("fmi2GetBooleanStatus", |f| {
            f.boolean_status(fmi2Terminated).0
        }),
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        ("fmi2GetStringStatus", |f| unsafe {
            let mut v: fmi2String = ptr::null();
            (f.api.get_string_status)(f.c, fmi2PendingStatus, &mut v)
        }),
    ]
}

pub fn allowed_call_table(api: &Api) {
    let calls = calls();
    assert_eq!(
        calls.len() + 2,
        32,
        "every instance function except Instantiate/FreeInstance"
    );
    let mut checked = 0;
    for state in STATES {
        for (name, call) in &calls {
            let f = make(api, state);
            let status = call(&f);
            let allowed = expected_allowed(name).contains(&state);
            let flagged = illegal(&f.log, name);
            if allowed {
                assert!(
                    !flagged,
                    "{name} must be allowed in {state}: {:?}",
                    f.log.messages()
                );
            } else {
                assert_eq!(status, fmi2Error, "{name} in {state}");
                assert!(flagged, "{name} in {state}: {:?}", f.log.messages());
                let msg = f
                    .log
                    .messages()
                    .into_iter()
                    .find(|m| m.starts_with(name))
                    .unwrap();
                assert!(msg.contains(&format!("state {state}")), "{msg}");
                // Escalation: an illegal call leaves the instance in error (fatal stays fatal).
                let expected_after = if state == "fatal" { "fatal" } else { "error" };
                assert_eq!(f.probe_state(), expected_after, "after {name} in {state}");
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 7 * 30);
}

pub fn illegal_call_moves_to_error_and_reset_recovers(api: &Api) {
    let f = Fmu::new(api);
    assert_eq!(f.step(0.0, 0.1), fmi2Error);
    assert!(illegal(&f.log, "fmi2DoStep"));
    f.log.clear();
    assert_eq!(f.setup(0.0, None), fmi2Error);
    assert!(f
        .log
        .contains("fmi2SetupExperiment: not allowed in state error"));
    // Reads are allowed in error (for debugging).
    assert_eq!(f.get_reals(&[VR_K]), (fmi2OK, vec![1.0]));
    assert_eq!(f.reset(), fmi2OK);
    f.init();
    assert_eq!(f.run(0.0, 0.1, 3).len(), 3);
}

pub fn fatal_allows_only_free(api: &Api) {
    let f = make(api, "fatal");
    for (name, call) in calls() {
        assert_eq!(call(&f), fmi2Error, "{name} in fatal");
        assert!(illegal(&f.log, name), "{name}: {:?}", f.log.messages());
    }
    // Dropping `f` calls fmi2FreeInstance, which is accepted in fatal.
}
