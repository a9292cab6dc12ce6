//! Normal use: the full lifecycle, independence of instances.

use std::ffi::CStr;

use super::*;

pub fn normal_run(api: &Api) {
    // SAFETY: functions without arguments returning static strings.
    unsafe {
        assert_eq!(
            CStr::from_ptr((api.get_types_platform)()).to_str().unwrap(),
            "default"
        );
        assert_eq!(CStr::from_ptr((api.get_version)()).to_str().unwrap(), "2.0");
    }
    let f = Fmu::new(api);
    assert_eq!(f.setup(0.0, Some(10.0)), fmi2OK);
    // Parameters may be set before initialisation ...
    assert_eq!(f.set_real(VR_K, 2.0), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    // ... and in initialisation mode.
    assert_eq!(f.set_real(VR_X0, 3.0), fmi2OK);
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(f.real(VR_X), 3.0);
    assert_eq!(f.real(VR_Y), 3.0);
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(f.step(t, 0.1), fmi2OK);
        t += 0.1;
    }
    let expected = 3.0 * (-2.0f64 * t).exp();
    assert!(
        (f.real(VR_X) - expected).abs() < 1e-12,
        "{} vs {expected}",
        f.real(VR_X)
    );
    // Inputs and tunable parameters after initialisation.
    assert_eq!(f.set_real(VR_U, 1.0), fmi2OK);
    assert_eq!(f.set_real(VR_GAIN, 2.0), fmi2OK);
    assert_eq!(f.real(VR_Y), 2.0 * f.real(VR_X));
    assert_eq!(f.real(VR_C), 42.0);
    assert_eq!(f.integer(VR_STEPS), (fmi2OK, 10));
    assert_eq!(f.boolean(VR_POSITIVE), (fmi2OK, fmi2True));
    assert_eq!(f.string(VR_LABEL), (fmi2OK, Some("dahlquist".to_string())));
    let (s, last) = f.real_status(fmi2LastSuccessfulTime);
    assert_eq!(s, fmi2OK);
    assert!((last - 1.0).abs() < 1e-12);
    assert_eq!(f.boolean_status(fmi2Terminated), (fmi2OK, fmi2False));
    assert_eq!(f.terminate(), fmi2OK);
    // Values can still be read after termination.
    assert_eq!(f.integer(VR_STEPS), (fmi2OK, 10));
    // Logging was off and nothing went wrong: the logger was never called.
    assert!(f.log.records().is_empty(), "{:?}", f.log.records());
}

pub fn setup_experiment_missing_gives_warning(api: &Api) {
    let f = Fmu::new(api);
    assert_eq!(f.enter(), fmi2Warning);
    let recs = f.log.records();
    assert_eq!(recs.len(), 1, "{recs:?}");
    assert_eq!(recs[0].status, fmi2Warning);
    assert!(recs[0]
        .message
        .as_deref()
        .unwrap()
        .contains("fmi2SetupExperiment was not called"));
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(f.step(0.0, 0.5), fmi2OK);
}

pub fn exit_initialization_failure_is_error(api: &Api) {
    let f = Fmu::new(api);
    assert_eq!(f.setup(0.0, None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.set_real(VR_K, -1.0), fmi2OK);
    assert_eq!(f.exit(), fmi2Error);
    assert!(f
        .log
        .contains("fmi2ExitInitializationMode: k = -1 must not be negative"));
    assert_eq!(f.probe_state(), "error");
}

fn solo_run(api: &Api, k: f64, n: usize) -> Vec<u64> {
    let f = Fmu::new(api);
    assert_eq!(f.set_real(VR_K, k), fmi2OK);
    f.init();
    f.run(0.0, 0.01, n)
}

pub fn two_instances_are_independent(api: &Api) {
    let a_alone = solo_run(api, 0.5, 50);
    let b_alone = solo_run(api, 3.0, 50);
    let a = Fmu::named(api, "a", false);
    let b = Fmu::named(api, "b", true);
    assert_eq!(a.set_real(VR_K, 0.5), fmi2OK);
    assert_eq!(b.set_real(VR_K, 3.0), fmi2OK);
    a.init();
    b.init();
    let (mut ra, mut rb) = (Vec::new(), Vec::new());
    let mut t = 0.0;
    for _ in 0..50 {
        assert_eq!(a.step(t, 0.01), fmi2OK);
        assert_eq!(b.step(t, 0.01), fmi2OK);
        t += 0.01;
        ra.push(a.real(VR_X).to_bits());
        rb.push(b.real(VR_X).to_bits());
    }
    assert_eq!(ra, a_alone);
    assert_eq!(rb, b_alone);
    // Logging settings are per instance, and so is the environment pointer.
    assert!(a.log.records().is_empty());
    assert!(!b.log.records().is_empty());
    assert!(b
        .log
        .records()
        .iter()
        .all(|r| r.env == b.log.env() as usize && r.instance_name.as_deref() == Some("b")));
}

pub fn instances_in_threads(api: &Api) {
    let reference: Vec<Vec<u64>> = (0..4)
        .map(|i| solo_run(api, 0.5 + i as f64, 2000))
        .collect();
    let handles: Vec<_> = (0..4)
        .map(|i| {
            let api = *api;
            std::thread::spawn(move || solo_run(&api, 0.5 + i as f64, 2000))
        })
        .collect();
    for (i, h) in handles.into_iter().enumerate() {
        assert_eq!(h.join().unwrap(), reference[i], "thread {i}");
    }
}
