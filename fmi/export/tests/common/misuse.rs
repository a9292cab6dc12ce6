//! Misuse: NULL and foreign pointers, bad value references, permissions, bad step arguments.

use std::ffi::c_void;
use std::ptr;

use super::state_table::calls;
use super::*;

pub fn null_component(api: &Api) {
    let fake = Fmu {
        api: *api,
        c: ptr::null_mut(),
        log: LogCapture::new(),
        callbacks: callbacks_for(&LogCapture::new()),
    };
    for (name, call) in calls() {
        assert_eq!(call(&fake), fmi2Error, "{name}(NULL)");
    }
    // SAFETY: NULL is explicitly tolerated.
    unsafe { (api.free_instance)(ptr::null_mut()) };
}

pub fn foreign_component_pointers(api: &Api) {
    // Aligned memory that is not an instance: zeroes, ones, and the same misaligned.
    let mut zeros = vec![0u64; 64];
    let mut ones = vec![u64::MAX; 64];
    let mut pointers: Vec<*mut c_void> = vec![zeros.as_mut_ptr().cast(), ones.as_mut_ptr().cast()];
    pointers.push(zeros.as_mut_ptr().cast::<u8>().wrapping_add(1).cast());
    // An instance of this FMU exists meanwhile and must not be disturbed.
    let real = Fmu::ready(api);
    for p in pointers {
        let fake = Fmu {
            api: *api,
            c: p,
            log: LogCapture::new(),
            callbacks: callbacks_for(&LogCapture::new()),
        };
        for (name, call) in calls() {
            assert_eq!(call(&fake), fmi2Error, "{name}(foreign)");
        }
        // SAFETY: the pointer is readable memory; the FMU must refuse it.
        unsafe { (api.free_instance)(p) };
        std::mem::forget(fake);
    }
    assert!(zeros.iter().all(|w| *w == 0) && ones.iter().all(|w| *w == u64::MAX));
    assert_eq!(real.run(0.0, 0.1, 2).len(), 2);
}

pub fn null_arrays(api: &Api) {
    let vr = [VR_X];
    let mut out = [0.0f64];
    type Case = (
        &'static str,
        fn(&Fmu, *const u32, *mut f64) -> fmi2Status,
        &'static str,
    );
    let cases: Vec<Case> = vec![
        (
            "GetReal vr NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, o| unsafe { (f.api.get_real)(f.c, ptr::null(), 1, o) },
            "vr[] is NULL",
        ),
        (
            "GetReal value NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, v, _o| unsafe { (f.api.get_real)(f.c, v, 1, ptr::null_mut()) },
            "value[] is NULL",
        ),
        (
            "GetInteger value NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe { (f.api.get_integer)(f.c, &VR_STEPS, 1, ptr::null_mut()) },
            "value[] is NULL",
        ),
        (
            "GetBoolean vr NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe {
                let mut b = 0;
                (f.api.get_boolean)(f.c, ptr::null(), 1, &mut b)
            },
            "vr[] is NULL",
        ),
        (
            "GetString value NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe { (f.api.get_string)(f.c, &VR_LABEL, 1, ptr::null_mut()) },
            "value[] is NULL",
        ),
        (
            "SetReal value NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe { (f.api.set_real)(f.c, &VR_U, 1, ptr::null()) },
            "value[] is NULL",
        ),
        (
            "SetInteger vr NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe { (f.api.set_integer)(f.c, ptr::null(), 1, &0) },
            "vr[] is NULL",
        ),
        (
            "SetBoolean value NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe { (f.api.set_boolean)(f.c, &VR_ENABLED, 1, ptr::null()) },
            "value[] is NULL",
        ),
        (
            "SetString value NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe { (f.api.set_string)(f.c, &VR_LABEL, 1, ptr::null()) },
            "value[] is NULL",
        ),
        (
            "SetDebugLogging categories NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe { (f.api.set_debug_logging)(f.c, fmi2True, 2, ptr::null()) },
            "categories is NULL",
        ),
        (
            "GetFMUstate NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe { (f.api.get_fmu_state)(f.c, ptr::null_mut()) },
            "FMUstate is NULL",
        ),
        (
            "SetFMUstate NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe { (f.api.set_fmu_state)(f.c, ptr::null_mut()) },
            "FMUstate is NULL",
        ),
        (
            "FreeFMUstate NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe { (f.api.free_fmu_state)(f.c, ptr::null_mut()) },
            "FMUstate is NULL",
        ),
        (
            "SerializedFMUstateSize size NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe {
                let s = f.get_state();
                (f.api.serialized_fmu_state_size)(f.c, s, ptr::null_mut())
            },
            "size is NULL",
        ),
        (
            "SerializeFMUstate buffer NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe {
                let s = f.get_state();
                (f.api.serialize_fmu_state)(f.c, s, ptr::null_mut(), 1000)
            },
            "serializedState is NULL",
        ),
        (
            "DeSerializeFMUstate buffer NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe {
                let mut s: fmi2FMUstate = ptr::null_mut();
                (f.api.deserialize_fmu_state)(f.c, ptr::null(), 10, &mut s)
            },
            "serializedState is NULL",
        ),
        (
            "GetRealStatus value NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe {
                (f.api.get_real_status)(f.c, fmi2LastSuccessfulTime, ptr::null_mut())
            },
            "value is NULL",
        ),
        (
            "GetBooleanStatus value NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe { (f.api.get_boolean_status)(f.c, fmi2Terminated, ptr::null_mut()) },
            "value is NULL",
        ),
        (
            "GetStatus value NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe { (f.api.get_status)(f.c, fmi2DoStepStatus, ptr::null_mut()) },
            "value is NULL",
        ),
        (
            "GetStringStatus value NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe {
                (f.api.get_string_status)(f.c, fmi2PendingStatus, ptr::null_mut())
            },
            "value is NULL",
        ),
        (
            "GetIntegerStatus value NULL",
            // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
            |f, _v, _o| unsafe {
                (f.api.get_integer_status)(f.c, fmi2DoStepStatus, ptr::null_mut())
            },
            "value is NULL",
        ),
    ];
    for (what, call, msg) in cases {
        let f = Fmu::ready(api);
        assert_eq!(call(&f, vr.as_ptr(), out.as_mut_ptr()), fmi2Error, "{what}");
        assert!(f.log.contains(msg), "{what}: {:?}", f.log.messages());
        assert_eq!(f.probe_state(), "error", "{what}");
    }
}

pub fn zero_length_arrays_may_be_null(api: &Api) {
    let f = Fmu::ready(api);
    // SAFETY: zero lengths with NULL arrays are allowed by the standard.
    unsafe {
        assert_eq!((api.get_real)(f.c, ptr::null(), 0, ptr::null_mut()), fmi2OK);
        assert_eq!(
            (api.get_integer)(f.c, ptr::null(), 0, ptr::null_mut()),
            fmi2OK
        );
        assert_eq!(
            (api.get_boolean)(f.c, ptr::null(), 0, ptr::null_mut()),
            fmi2OK
        );
        assert_eq!(
            (api.get_string)(f.c, ptr::null(), 0, ptr::null_mut()),
            fmi2OK
        );
        assert_eq!((api.set_real)(f.c, ptr::null(), 0, ptr::null()), fmi2OK);
        assert_eq!((api.set_integer)(f.c, ptr::null(), 0, ptr::null()), fmi2OK);
        assert_eq!((api.set_boolean)(f.c, ptr::null(), 0, ptr::null()), fmi2OK);
        assert_eq!((api.set_string)(f.c, ptr::null(), 0, ptr::null()), fmi2OK);
        assert_eq!(
            (api.set_debug_logging)(f.c, fmi2False, 0, ptr::null()),
            fmi2OK
        );
    }
    assert!(f.log.records().is_empty());
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
}

pub fn set_string_null_and_invalid_utf8(api: &Api) {
    // A NULL entry: refused, and nothing applied (not even the valid first entry).
    let f = Fmu::new(api);
    let good = cstring("new label");
    let vrs = [VR_LABEL, VR_LABEL];
    let values = [good.as_ptr(), ptr::null()];
    // SAFETY: valid arrays of two; the second string is NULL on purpose.
    assert_eq!(
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        unsafe { (api.set_string)(f.c, vrs.as_ptr(), 2, values.as_ptr()) },
        fmi2Error
    );
    assert!(
        f.log.contains("value[1] (for vr 0) is NULL"),
        "{:?}",
        f.log.messages()
    );
    assert_eq!(f.string(VR_LABEL), (fmi2OK, Some("dahlquist".into())));

    let f = Fmu::new(api);
    let bad: [u8; 4] = [0xff, 0xfe, b'a', 0];
    let values = [bad.as_ptr().cast::<std::ffi::c_char>()];
    // SAFETY: a NUL-terminated (invalid UTF-8) string.
    assert_eq!(
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        unsafe { (api.set_string)(f.c, &VR_LABEL, 1, values.as_ptr()) },
        fmi2Error
    );
    assert!(f.log.contains("not valid UTF-8"), "{:?}", f.log.messages());
}

pub fn bad_value_references(api: &Api) {
    let f = Fmu::ready(api);
    assert_eq!(f.get_reals(&[VR_X, 99]).0, fmi2Error);
    assert!(
        f.log.contains("unknown Real value reference 99"),
        "{:?}",
        f.log.messages()
    );

    let f = Fmu::ready(api);
    assert_eq!(f.set_real(1234, 1.0), fmi2Error);
    assert!(f.log.contains("unknown Real value reference 1234"));

    // Value references are per base type: Real vr 7 exists, Integer vr 7 does not.
    let f = Fmu::ready(api);
    assert_eq!(f.integer(7).0, fmi2Error);
    assert!(f.log.contains("unknown Integer value reference 7"));

    let f = Fmu::ready(api);
    assert_eq!(f.string(5).0, fmi2Error);
    assert!(f.log.contains("unknown String value reference 5"));
}

pub fn set_permissions_follow_the_standard(api: &Api) {
    // (state, type, vr, settable?) with the toy model's table.
    enum V {
        R(u32),
        I(u32),
        B(u32),
        S(u32),
    }
    let cases: &[(&str, V, bool)] = &[
        ("instantiated", V::R(VR_K), true),
        ("instantiated", V::R(VR_U), true),
        ("instantiated", V::R(VR_GAIN), true),
        ("instantiated", V::R(VR_X), false), // output, initial=calculated
        ("instantiated", V::R(VR_C), false), // constant
        ("instantiated", V::R(VR_DER_X), false), // local, calculated
        ("instantiated", V::I(VR_STEPS), false),
        ("instantiated", V::S(VR_LABEL), true),
        ("instantiated", V::S(VR_RESOURCE_DIR), false),
        ("initializationMode", V::R(VR_X0), true),
        ("initializationMode", V::R(VR_U), true),
        ("initializationMode", V::R(VR_Y), false),
        ("initializationMode", V::B(VR_POSITIVE), false),
        ("stepComplete", V::R(VR_K), false), // fixed parameter
        ("stepComplete", V::R(VR_X0), false),
        ("stepComplete", V::R(VR_GAIN), true), // tunable parameter
        ("stepComplete", V::R(VR_U), true),    // input
        ("stepComplete", V::R(VR_X), false),
        ("stepComplete", V::I(VR_FAULT), true),
        ("stepComplete", V::B(VR_ENABLED), true),
        ("stepComplete", V::S(VR_LABEL), false),
    ];
    for (state, var, ok) in cases {
        let f = super::state_table::make(api, state);
        let (status, vr) = match var {
            V::R(vr) => (f.set_real(*vr, 0.25), *vr),
            V::I(vr) => (f.set_integer(*vr, 0), *vr),
            V::B(vr) => (f.set_boolean(*vr, fmi2True), *vr),
            V::S(vr) => (f.set_string(*vr, "s"), *vr),
        };
        if *ok {
            assert_eq!(status, fmi2OK, "vr {vr} in {state}: {:?}", f.log.messages());
        } else {
            assert_eq!(status, fmi2Error, "vr {vr} in {state}");
            assert!(
                f.log.contains(&format!("cannot be set in state {state}")),
                "vr {vr} in {state}: {:?}",
                f.log.messages()
            );
        }
    }
}

pub fn set_is_all_or_nothing(api: &Api) {
    let f = Fmu::new(api);
    // k is settable, x is not: the layer refuses the whole call before touching k.
    assert_eq!(f.set_reals(&[VR_K, VR_X], &[5.0, 1.0]), fmi2Error);
    assert_eq!(f.probe_state(), "error");
    assert_eq!(f.get_reals(&[VR_K]), (fmi2OK, vec![1.0]));
    // Same for an unknown vr at the end.
    let f = Fmu::new(api);
    assert_eq!(f.set_reals(&[VR_K, VR_X0, 77], &[5.0, 6.0, 7.0]), fmi2Error);
    assert_eq!(f.get_reals(&[VR_K, VR_X0]), (fmi2OK, vec![1.0, 1.0]));
}

pub fn model_rejects_bad_values(api: &Api) {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let f = Fmu::new(api);
        assert_eq!(f.set_real(VR_K, bad), fmi2Error);
        assert!(f.log.contains("k must be finite"), "{:?}", f.log.messages());
        assert!(f.log.contains("fmi2SetReal: Real vr 1 (\"k\")"));
    }
}

pub fn step_arguments(api: &Api) {
    for (t, h, needle) in [
        (
            0.0,
            0.0,
            "communicationStepSize must be finite and > 0, got 0",
        ),
        (0.0, -0.1, "got -0.1"),
        (0.0, f64::NAN, "got NaN"),
        (0.0, f64::INFINITY, "got inf"),
        (0.0, f64::NEG_INFINITY, "got -inf"),
        (f64::NAN, 0.1, "currentCommunicationPoint must be finite"),
        (
            f64::INFINITY,
            0.1,
            "currentCommunicationPoint must be finite",
        ),
        (
            f64::NEG_INFINITY,
            0.1,
            "currentCommunicationPoint must be finite",
        ),
    ] {
        let f = Fmu::ready(api);
        assert_eq!(f.step(t, h), fmi2Error, "t={t} h={h}");
        assert!(
            f.log.contains(needle),
            "t={t} h={h}: {:?}",
            f.log.messages()
        );
        assert_eq!(f.probe_state(), "error");
    }
    // The smallest positive step is a step.
    let f = Fmu::ready(api);
    assert_eq!(f.step(0.0, 5e-324), fmi2OK);
    // A step whose end is beyond the largest double.
    let f = Fmu::new(api);
    assert_eq!(f.setup(f64::MAX, None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(f.step(f64::MAX, f64::MAX), fmi2Error);
    assert!(
        f.log.contains("the step would end at inf"),
        "{:?}",
        f.log.messages()
    );
}

pub fn communication_point_mismatch(api: &Api) {
    let f = Fmu::ready(api);
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    // Within the documented tolerance (1e-9 relative): accepted.
    assert_eq!(f.step(0.1 + 1e-12, 0.1), fmi2OK);
    // The same step again, and a jump ahead: refused, with both times in the message.
    let f2 = Fmu::ready(api);
    assert_eq!(f2.step(0.0, 0.1), fmi2OK);
    assert_eq!(f2.step(0.0, 0.1), fmi2Error);
    assert!(
        f2.log
            .contains("currentCommunicationPoint = 0.0 does not match the FMU's time 0.1"),
        "{:?}",
        f2.log.messages()
    );
    let f3 = Fmu::ready(api);
    assert_eq!(f3.step(0.3, 0.1), fmi2Error);
    assert!(
        f3.log.contains("0.3") && f3.log.contains("time 0.0"),
        "{:?}",
        f3.log.messages()
    );
}

pub fn stop_time_enforced(api: &Api) {
    let f = Fmu::new(api);
    assert_eq!(f.setup(0.0, Some(0.5)), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.exit(), fmi2OK);
    let mut t = 0.0;
    for _ in 0..5 {
        assert_eq!(f.step(t, 0.1), fmi2OK, "{:?}", f.log.messages());
        t += 0.1;
    }
    assert_eq!(f.step(t, 0.1), fmi2Error);
    assert!(
        f.log.contains("ends after stopTime = 0.5"),
        "{:?}",
        f.log.messages()
    );
}

pub fn setup_experiment_arguments(api: &Api) {
    let f = Fmu::new(api);
    assert_eq!(f.setup(f64::NAN, None), fmi2Error);
    assert!(f.log.contains("startTime must be finite"));
    let f = Fmu::new(api);
    assert_eq!(f.setup(1.0, Some(0.5)), fmi2Error);
    assert!(f.log.contains("stopTime must be finite and >= startTime"));
    let f = Fmu::new(api);
    // SAFETY: plain values.
    assert_eq!(
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        unsafe { (api.setup_experiment)(f.c, fmi2True, -1.0, 0.0, fmi2False, 0.0) },
        fmi2Error
    );
    assert!(f.log.contains("tolerance must be finite and > 0"));
    // A non-zero start time is the FMU's time after initialisation.
    let f = Fmu::new(api);
    assert_eq!(f.setup(2.5, Some(3.0)), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(f.real_status(fmi2LastSuccessfulTime), (fmi2OK, 2.5));
    assert_eq!(f.step(2.5, 0.5), fmi2OK);
}

pub fn status_queries(api: &Api) {
    let f = Fmu::ready(api);
    let mut st = -1;
    let mut i = -1;
    let mut s: fmi2String = ptr::null();
    // SAFETY: valid out-pointers.
    unsafe {
        assert_eq!(
            (api.get_status)(f.c, fmi2DoStepStatus, &mut st),
            fmi2Discard
        );
        assert_eq!((api.get_status)(f.c, fmi2Terminated, &mut st), fmi2Discard);
        assert_eq!(
            (api.get_string_status)(f.c, fmi2PendingStatus, &mut s),
            fmi2Discard
        );
        assert_eq!(
            (api.get_integer_status)(f.c, fmi2LastSuccessfulTime, &mut i),
            fmi2Discard
        );
    }
    assert_eq!(f.real_status(fmi2DoStepStatus).0, fmi2Discard);
    assert_eq!(f.boolean_status(fmi2PendingStatus).0, fmi2Discard);
    // Discard does not change the state; the FMU still steps.
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    // Discard messages are debug messages: nothing was logged with logging off.
    assert!(f.log.records().is_empty(), "{:?}", f.log.records());
    // Not an fmi2StatusKind at all: an error.
    // SAFETY: valid out-pointer.
    assert_eq!(unsafe { (api.get_status)(f.c, 42, &mut st) }, fmi2Error);
    assert!(f.log.contains("42 is not an fmi2StatusKind"));
}

pub fn unsupported_derivatives(api: &Api) {
    let vr = [VR_X];
    let known = [VR_U];
    let seed = [1.0];
    let mut out = [0.0];
    let order = [1];
    let f = Fmu::ready(api);
    // SAFETY: valid arrays of one element.
    let s = unsafe {
        (api.get_directional_derivative)(
            f.c,
            vr.as_ptr(),
            1,
            known.as_ptr(),
            1,
            seed.as_ptr(),
            out.as_mut_ptr(),
        )
    };
    assert_eq!(s, fmi2Error);
    assert!(f.log.contains("providesDirectionalDerivative=\"false\""));
    let f = Fmu::ready(api);
    // SAFETY: valid arrays of one element.
    let s = unsafe {
        (api.set_real_input_derivatives)(f.c, known.as_ptr(), 1, order.as_ptr(), seed.as_ptr())
    };
    assert_eq!(s, fmi2Error);
    assert!(f.log.contains("canInterpolateInputs=\"false\""));
    let f = Fmu::ready(api);
    // SAFETY: valid arrays of one element.
    let s = unsafe {
        (api.get_real_output_derivatives)(f.c, vr.as_ptr(), 1, order.as_ptr(), out.as_mut_ptr())
    };
    assert_eq!(s, fmi2Error);
    assert!(f.log.contains("maxOutputDerivativeOrder=\"0\""));
}

pub fn overlapping_arrays(api: &Api) {
    let f = Fmu::ready(api);
    // vr and value in the same buffer: refused rather than aliased.
    let mut buf = [VR_STEPS as i32, 0];
    let p = buf.as_mut_ptr();
    // SAFETY: valid memory for both views; the overlap is the point.
    let s = unsafe { (api.get_integer)(f.c, p.cast::<u32>(), 2, p.wrapping_add(1)) };
    assert_eq!(s, fmi2Error);
    assert!(
        f.log.contains("value[] overlaps vr[]"),
        "{:?}",
        f.log.messages()
    );
}

pub fn get_string_lifetime(api: &Api) {
    let f = Fmu::ready(api);
    let vrs = [VR_LABEL, VR_RESOURCE_DIR, VR_LABEL];
    let mut out: [fmi2String; 3] = [ptr::null(); 3];
    // SAFETY: valid arrays of three.
    assert_eq!(
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        unsafe { (api.get_string)(f.c, vrs.as_ptr(), 3, out.as_mut_ptr()) },
        fmi2OK
    );
    // Other calls in between do not invalidate the strings.
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    assert!(f.real(VR_X).is_finite());
    // SAFETY: the FMU guarantees validity until the next fmi2GetString.
    let read = |p: fmi2String| {
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        unsafe { std::ffi::CStr::from_ptr(p) }
            .to_str()
            .unwrap()
            .to_string()
    };
    assert_eq!(read(out[0]), "dahlquist");
    assert_eq!(read(out[1]), "");
    assert_eq!(read(out[2]), "dahlquist");
}

pub fn boolean_nonzero_is_true(api: &Api) {
    let f = Fmu::ready(api);
    assert_eq!(f.set_boolean(VR_ENABLED, 0), fmi2OK);
    assert_eq!(f.boolean(VR_ENABLED), (fmi2OK, fmi2False));
    assert_eq!(f.set_boolean(VR_ENABLED, 7), fmi2OK);
    assert_eq!(f.boolean(VR_ENABLED), (fmi2OK, fmi2True));
    assert_eq!(f.set_boolean(VR_ENABLED, -1), fmi2OK);
    assert_eq!(f.boolean(VR_ENABLED), (fmi2OK, fmi2True));
}
