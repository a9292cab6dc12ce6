//! Logging: filtering, categories, safe formatting, environment pointer, NULL logger.

use std::ptr;

use super::*;

/// Checks what every record must satisfy: our environment pointer, the instance name verbatim,
/// and a format string without conversions that printf turned into the message.
fn check_records(log: &LogCapture, name: &str) {
    for r in log.records() {
        assert_eq!(r.env, log.env() as usize, "{r:?}");
        assert_eq!(r.instance_name.as_deref(), Some(name), "{r:?}");
        let raw = r.raw_format.clone().expect("format");
        let msg = r.message.clone().expect("message");
        assert_eq!(raw.replace("%%", "%"), msg, "{r:?}");
        assert!(
            !raw.replace("%%", "").contains('%'),
            "bare % in format: {raw:?}"
        );
        assert!(r.category.is_some());
    }
}

pub fn logging_off_only_errors(api: &Api) {
    let f = Fmu::named(api, "quiet", false);
    f.init();
    f.run(0.0, 0.1, 5);
    assert!(f.log.records().is_empty());
    assert_eq!(f.set_real(VR_K, 1.0), fmi2Error);
    let recs = f.log.records();
    assert_eq!(recs.len(), 1, "{recs:?}");
    assert_eq!(recs[0].status, fmi2Error);
    assert_eq!(recs[0].category.as_deref(), Some("logStatusError"));
    check_records(&f.log, "quiet");
}

pub fn logging_on_everything_and_percent_safe(api: &Api) {
    let name = "inst%d%s%n%%";
    let f = Fmu::named(api, name, true);
    assert_eq!(f.set_string(VR_LABEL, "50% %s %x %n"), fmi2OK);
    f.init();
    f.run(0.0, 0.1, 3);
    let recs = f.log.records();
    let cats: Vec<&str> = recs.iter().filter_map(|r| r.category.as_deref()).collect();
    assert!(
        !cats.contains(&"logCalls"),
        "the call trace is on request only: {cats:?}"
    );
    assert!(cats.contains(&"logEvents"), "{cats:?}");
    assert!(cats.contains(&"logDahlquist"), "{cats:?}");
    assert!(
        f.log.contains("50% %s %x %n: step 1 to t = 0.1"),
        "{:?}",
        f.log.messages()
    );
    assert!(f.log.contains("Dahlquist instance inst%d%s%n%% created"));
    check_records(&f.log, name);
    // fmi2SetDebugLogging(true, 0 categories) switches on every category, the trace too.
    assert_eq!(f.debug_logging(true, &[]), fmi2OK);
    f.run(0.3, 0.1, 1);
    let recs = f.log.records();
    assert!(recs
        .iter()
        .any(|r| r.category.as_deref() == Some("logCalls")));
    check_records(&f.log, name);
}

pub fn categories(api: &Api) {
    let f = Fmu::named(api, "cats", false);
    f.init();
    assert_eq!(f.debug_logging(true, &["logDahlquist"]), fmi2OK);
    f.log.clear();
    f.run(0.0, 0.1, 2);
    let cats: Vec<String> = f
        .log
        .records()
        .into_iter()
        .filter_map(|r| r.category)
        .collect();
    assert_eq!(cats, vec!["logDahlquist", "logDahlquist"]);
    // Switch it off again: nothing.
    assert_eq!(f.debug_logging(false, &["logDahlquist"]), fmi2OK);
    f.log.clear();
    f.run(0.2, 0.1, 2);
    assert!(f.log.records().is_empty());
    // All on: calls and the model's trace.
    assert_eq!(f.debug_logging(true, &[]), fmi2OK);
    f.log.clear();
    f.run(0.4, 0.1, 1);
    assert!(f
        .log
        .records()
        .iter()
        .any(|r| r.category.as_deref() == Some("logCalls")));
    // All off.
    assert_eq!(f.debug_logging(false, &[]), fmi2OK);
    f.log.clear();
    f.run(0.5, 0.1, 1);
    assert!(f.log.records().is_empty());
    check_records(&f.log, "cats");

    // An unknown category: error, named in the message.
    let g = Fmu::ready(api);
    assert_eq!(
        g.debug_logging(true, &["logEvents", "noSuchCategory"]),
        fmi2Error
    );
    assert!(
        g.log.contains("\"noSuchCategory\" is not a log category"),
        "{:?}",
        g.log.messages()
    );
    // A NULL entry in the array.
    let h = Fmu::ready(api);
    let good = cstring("logEvents");
    let cats = [good.as_ptr(), ptr::null()];
    // SAFETY: valid array of two pointers, the second NULL on purpose.
    assert_eq!(
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        unsafe { (api.set_debug_logging)(h.c, fmi2True, 2, cats.as_ptr()) },
        fmi2Error
    );
    assert!(h.log.contains("categories[1] is NULL"));
}

pub fn odd_model_messages(api: &Api) {
    let f = Fmu::named(api, "odd", true);
    assert_eq!(f.set_string(VR_LABEL, "%s%s%s%n"), fmi2OK);
    f.init();
    assert_eq!(f.set_integer(VR_FAULT, FAULT_ODD_LOG), fmi2OK);
    f.log.clear();
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    // The NUL in the model's message became U+FFFD; '%' arrived verbatim.
    assert!(
        f.log.contains("odd 100% %s %n\u{FFFD} %s%s%s%n"),
        "{:?}",
        f.log.messages()
    );
    check_records(&f.log, "odd");
}

pub fn null_logger_tolerated(api: &Api) {
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: ptr::null_mut(),
    };
    let name = cstring("nolog");
    let guid = cstring(GUID);
    // SAFETY: valid strings and callbacks.
    let c = unsafe {
        (api.instantiate)(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            ptr::null(),
            &callbacks,
            fmi2False,
            fmi2True,
        )
    };
    assert!(!c.is_null());
    // SAFETY: our instance.
    unsafe {
        assert_eq!(
            (api.setup_experiment)(c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
            fmi2OK
        );
        assert_eq!((api.enter_initialization_mode)(c), fmi2OK);
        assert_eq!((api.exit_initialization_mode)(c), fmi2OK);
        assert_eq!((api.do_step)(c, 0.0, 0.1, fmi2True), fmi2OK);
        // Errors with no logger to report to: still just an error.
        assert_eq!((api.do_step)(c, 5.0, 0.1, fmi2True), fmi2Error);
        assert_eq!((api.reset)(c), fmi2OK);
        (api.free_instance)(c);
    }
    // And an instantiation failure with no logger.
    let bad = cstring("wrong");
    // SAFETY: valid strings and callbacks.
    let c = unsafe {
        (api.instantiate)(
            name.as_ptr(),
            fmi2CoSimulation,
            bad.as_ptr(),
            ptr::null(),
            &callbacks,
            fmi2False,
            fmi2True,
        )
    };
    assert!(c.is_null());
}

pub fn reset_restores_instantiation_logging(api: &Api) {
    let f = Fmu::named(api, "r", false);
    assert_eq!(f.debug_logging(true, &[]), fmi2OK);
    f.init();
    assert!(!f.log.records().is_empty());
    assert_eq!(f.reset(), fmi2OK);
    f.log.clear();
    f.init();
    f.run(0.0, 0.1, 2);
    assert!(f.log.records().is_empty(), "{:?}", f.log.records());

    let g = Fmu::named(api, "r2", true);
    assert_eq!(g.debug_logging(false, &[]), fmi2OK);
    assert_eq!(g.reset(), fmi2OK);
    g.log.clear();
    g.init();
    assert!(!g.log.records().is_empty());
}
