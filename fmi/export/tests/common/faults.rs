//! Model failures: panics, Discard, Terminate, Warning, Error, Fatal.

use super::*;

fn fatal_record(log: &LogCapture) -> LogRecord {
    log.records()
        .into_iter()
        .find(|r| r.status == fmi2Fatal)
        .unwrap_or_else(|| panic!("no fatal record in {:?}", log.records()))
}

pub fn panic_in_do_step_is_fatal(api: &Api) {
    let f = Fmu::ready(api);
    assert_eq!(f.set_integer(VR_FAULT, FAULT_PANIC_STEP), fmi2OK);
    assert_eq!(f.step(0.0, 0.1), fmi2Fatal);
    let r = fatal_record(&f.log);
    assert_eq!(r.category.as_deref(), Some("logStatusFatal"));
    let m = r.message.unwrap();
    assert!(
        m.starts_with("fmi2DoStep: panic in the FMU: injected panic in do_step at t = 0"),
        "{m}"
    );
    assert!(m.contains("dahlquist.rs:"), "location in {m}");
    // Everything else is refused from now on (but does not crash).
    assert_eq!(f.real_status(fmi2LastSuccessfulTime).0, fmi2Error);
    assert_eq!(f.get_reals(&[VR_X]).0, fmi2Error);
    assert_eq!(f.reset(), fmi2Error);
    assert_eq!(f.probe_state(), "fatal");
    // Other instances are unaffected.
    let g = Fmu::ready(api);
    assert_eq!(g.run(0.0, 0.1, 3).len(), 3);
}

pub fn panic_in_get_real_is_fatal(api: &Api) {
    let f = Fmu::ready(api);
    assert_eq!(f.set_integer(VR_FAULT, FAULT_PANIC_GET), fmi2OK);
    assert_eq!(f.get_reals(&[VR_X]).0, fmi2Fatal);
    assert!(fatal_record(&f.log)
        .message
        .unwrap()
        .contains("injected panic in get_real(0)"));
}

pub fn panic_in_drop_on_free_is_contained(api: &Api) {
    let mut f = Fmu::ready(api);
    assert_eq!(f.set_integer(VR_FAULT, FAULT_PANIC_DROP), fmi2OK);
    let c = std::mem::replace(&mut f.c, std::ptr::null_mut());
    // SAFETY: our instance, freed once.
    unsafe { (api.free_instance)(c) };
    let m = fatal_record(&f.log).message.unwrap();
    assert!(
        m.contains("fmi2FreeInstance: panic while dropping the model: injected panic in Drop"),
        "{m}"
    );
}

pub fn discard_goes_to_step_failed(api: &Api) {
    let f = Fmu::ready(api);
    assert_eq!(f.set_integer(VR_FAULT, FAULT_DISCARD), fmi2OK);
    assert_eq!(f.step(0.0, 0.2), fmi2Discard);
    // Discard messages are debug messages: not delivered with logging off.
    assert!(f.log.records().is_empty(), "{:?}", f.log.records());
    assert_eq!(f.real_status(fmi2LastSuccessfulTime), (fmi2OK, 0.1));
    assert_eq!(f.boolean_status(fmi2Terminated), (fmi2OK, fmi2False));
    // Values can be read in stepFailed; the step count shows the half step.
    assert_eq!(f.integer(VR_STEPS), (fmi2OK, 1));
    assert_eq!(f.terminate(), fmi2OK);

    // With logging on, the discard is explained.
    let g = Fmu::named(api, "g", true);
    g.init();
    assert_eq!(g.set_integer(VR_FAULT, FAULT_DISCARD), fmi2OK);
    g.log.clear();
    assert_eq!(g.step(0.0, 0.2), fmi2Discard);
    assert!(g.log.records().iter().any(|r| r.status == fmi2Discard
        && r.message
            .as_deref()
            .unwrap()
            .contains("computed only up to t = 0.1")));
    // No further step from stepFailed.
    assert_eq!(g.step(0.1, 0.1), fmi2Error);
    assert!(illegal(&g.log, "fmi2DoStep"));
}

pub fn terminate_request(api: &Api) {
    let f = Fmu::ready(api);
    assert_eq!(f.set_integer(VR_FAULT, FAULT_TERMINATE), fmi2OK);
    assert_eq!(f.step(0.0, 1.0), fmi2Discard);
    assert_eq!(f.boolean_status(fmi2Terminated), (fmi2OK, fmi2True));
    assert_eq!(f.real_status(fmi2LastSuccessfulTime), (fmi2OK, 0.5));
    assert_eq!(f.terminate(), fmi2OK);
}

pub fn warning_error_fatal_outcomes(api: &Api) {
    let f = Fmu::ready(api);
    assert_eq!(f.set_integer(VR_FAULT, FAULT_WARNING), fmi2OK);
    assert_eq!(f.step(0.0, 0.1), fmi2Warning);
    // Warnings are delivered even with logging off.
    let recs = f.log.records();
    assert_eq!(recs.len(), 1, "{recs:?}");
    assert_eq!(recs[0].status, fmi2Warning);
    assert_eq!(recs[0].category.as_deref(), Some("logStatusWarning"));
    // A warning step still completes.
    assert_eq!(f.step(0.1, 0.1), fmi2Warning);

    let f = Fmu::ready(api);
    assert_eq!(f.set_integer(VR_FAULT, FAULT_ERROR), fmi2OK);
    assert_eq!(f.step(0.0, 0.1), fmi2Error);
    assert!(f.log.contains("fmi2DoStep: injected step error"));
    assert_eq!(f.probe_state(), "error");

    let f = Fmu::ready(api);
    assert_eq!(f.set_integer(VR_FAULT, FAULT_FATAL), fmi2OK);
    assert_eq!(f.step(0.0, 0.1), fmi2Fatal);
    assert!(fatal_record(&f.log)
        .message
        .unwrap()
        .contains("injected fatal error"));
    assert_eq!(f.probe_state(), "fatal");
}
