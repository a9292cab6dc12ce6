//! `fmi2DoStep` and `fmi2SetupExperiment` arguments.
//!
//! FMI 2.0 §4.2.2: `communicationStepSize` "must be > 0.0"; `currentCommunicationPoint` is the
//! time the master is at, which — unless it restored an FMU state — is where the previous step
//! ended. A step size that is not positive and finite, or a communication point that is not the
//! FMU's time, is a wrong argument: `fmi2Error` with a message. §2.1.6 on `stopTime`: "if the
//! environment tries to compute past stopTime the FMU has to return fmi2Status = fmi2Error".
//! Huge and tiny (but valid) steps are the tolerant rule's: computed with finite outputs, or
//! refused with a message.

use model_description::Causality;

use super::{case, drive, ensure, input_values, outputs_finite, stepped, Case, Tolerant};
use crate::harness::{Base, Inst, State, Target, DISCARD, ERROR, LAST_SUCCESSFUL_TIME, OK};

/// The configurations worth stepping with extreme step sizes: the defaults, and each value of
/// every Integer parameter with a declared range of at most 8 values (e.g. a fidelity switch).
fn configurations(t: &Target) -> Vec<(String, Vec<(u32, i32)>)> {
    let mut c = vec![("default".to_string(), Vec::new())];
    for v in t.vars_where(|v| {
        v.base == Base::Integer
            && v.causality == Causality::Parameter
            && v.settable_in(State::Instantiated)
    }) {
        if let (Some(lo), Some(hi)) = v.int_range {
            if (1..=8).contains(&(i64::from(hi) - i64::from(lo) + 1)) {
                for x in lo..=hi {
                    c.push((format!("{}={x}", v.name), vec![(v.vr, x)]));
                }
            }
        }
    }
    c
}

pub fn cases(t: &Target, v: &mut Vec<Case>) {
    let bad_h: [(&str, f64); 7] = [
        ("0", 0.0),
        ("-0", -0.0),
        ("-1e-3", -1e-3),
        ("NaN", f64::NAN),
        ("+Inf", f64::INFINITY),
        ("-Inf", f64::NEG_INFINITY),
        ("-5e-324", -5e-324),
    ];
    for (label, h) in bad_h {
        v.push(case(
            format!("step/h={label}"),
            "communicationStepSize must be > 0.0 (§4.2.2): fmi2Error with a message",
            move |cx| {
                let i = Inst::new(cx.t, "step")?;
                let t = drive(&i, State::StepComplete)?;
                i.expect(
                    &format!("fmi2DoStep(h = {label})"),
                    i.do_step(t, h),
                    &[ERROR],
                )?;
                Ok(())
            },
        ));
    }
    for (cfg, params) in configurations(t) {
        for (label, h) in [
            ("1e300", 1e300),
            ("1e6", 1e6),
            ("1e-300", 1e-300),
            ("5e-324", 5e-324),
        ] {
            let params = params.clone();
            v.push(case(
                format!("step/h={label}/{cfg}"),
                "a valid but extreme step: computed with finite outputs, or refused with a message",
                move |cx| {
                    let i = Inst::new(cx.t, "step")?;
                    let mut flow = Tolerant::new(&i);
                    flow.call("fmi2SetupExperiment", |i| i.setup(None, 0.0, None))?;
                    for (vr, x) in &params {
                        flow.call("fmi2SetInteger(configuration)", |i| {
                            i.set_integer(&[*vr], &[*x])
                        })?;
                    }
                    let (vrs, xs) = input_values(cx.t, 0, 0);
                    flow.call("fmi2SetReal(inputs)", |i| i.set_real(&vrs, &xs))?;
                    flow.call("fmi2EnterInitializationMode", |i| i.enter())?;
                    flow.call("fmi2ExitInitializationMode", |i| i.exit())?;
                    flow.steps(0.0, h, 3)?;
                    Ok(())
                },
            ));
        }
    }
    let h = t.step;
    type Point = fn(f64, f64) -> f64;
    let off: [(&str, Point); 8] = [
        ("ahead-by-1s", |t, _| t + 1.0),
        ("behind-by-one-step", |t, h| t - h),
        ("ahead-by-half-a-step", |t, h| t + h / 2.0),
        ("restart-at-0", |_, _| 0.0),
        ("NaN", |_, _| f64::NAN),
        ("+Inf", |_, _| f64::INFINITY),
        ("-Inf", |_, _| f64::NEG_INFINITY),
        ("-1e300", |_, _| -1e300),
    ];
    for (label, point) in off {
        v.push(case(
            format!("step/communication-point-{label}"),
            "currentCommunicationPoint is not the FMU's time: fmi2Error with a message",
            move |cx| {
                let i = Inst::new(cx.t, "step")?;
                let t = stepped(&i, 3)?;
                let p = point(t, h);
                i.expect(
                    &format!("fmi2DoStep(t = {p:?}, FMU at {t:?})"),
                    i.do_step(p, h),
                    &[ERROR],
                )?;
                Ok(())
            },
        ));
    }
    v.push(case(
        "step/variable-step-sizes",
        "canHandleVariableCommunicationStepSize: steps of h, 2h, h/2, 3h, h/3 succeed with finite outputs",
        move |cx| {
            let i = Inst::new(cx.t, "step")?;
            let mut t = drive(&i, State::StepComplete)?;
            for f in [1.0, 2.0, 0.5, 3.0, 1.0 / 3.0, 1.0] {
                let hs = h * f;
                let s = i.do_step(t, hs);
                if cx.t.cs.can_handle_variable_communication_step_size {
                    i.ok(&format!("fmi2DoStep(h = {hs})"), s)?;
                    outputs_finite(&i, "fmi2DoStep")?;
                } else {
                    i.expect("fmi2DoStep(other h)", s, &[OK, crate::harness::WARNING, DISCARD, ERROR])?;
                }
                t += hs;
            }
            Ok(())
        },
    ));
    v.push(case(
        "step/past-stopTime",
        "§2.1.6: computing past stopTime is fmi2Error (with a message); up to it succeeds",
        move |cx| {
            let i = Inst::new(cx.t, "step")?;
            let stop = 5.0 * h;
            i.ok(
                "fmi2SetupExperiment(stop = 5h)",
                i.setup(None, 0.0, Some(stop)),
            )?;
            i.ok("fmi2EnterInitializationMode", i.enter())?;
            i.ok("fmi2ExitInitializationMode", i.exit())?;
            let mut t = 0.0;
            for _ in 0..5 {
                i.ok(&format!("fmi2DoStep(t = {t})"), i.do_step(t, h))?;
                t += h;
            }
            i.expect("fmi2DoStep past stopTime", i.do_step(t, h), &[ERROR])?;
            Ok(())
        },
    ));
    v.push(case(
        "step/stopTime-before-startTime",
        "no step can succeed: refused at fmi2SetupExperiment/initialisation, or the first step is fmi2Error (past stopTime), each with a message",
        move |cx| {
            let i = Inst::new(cx.t, "step")?;
            let mut flow = Tolerant::new(&i);
            flow.call("fmi2SetupExperiment(start 1, stop 0)", |i| i.setup(None, 1.0, Some(0.0)))?;
            flow.call("fmi2EnterInitializationMode", |i| i.enter())?;
            flow.call("fmi2ExitInitializationMode", |i| i.exit())?;
            if flow.finish() == super::Flow::Accepted {
                i.expect("fmi2DoStep from 1 with stop 0", i.do_step(1.0, h), &[ERROR])?;
            }
            Ok(())
        },
    ));
    let setups: [(&str, Option<f64>, f64); 7] = [
        ("startTime=NaN", None, f64::NAN),
        ("startTime=+Inf", None, f64::INFINITY),
        ("startTime=-1e300", None, -1e300),
        ("tolerance=NaN", Some(f64::NAN), 0.0),
        ("tolerance=-1", Some(-1.0), 0.0),
        ("tolerance=0", Some(0.0), 0.0),
        ("startTime=-5", None, -5.0),
    ];
    for (label, tol, start) in setups {
        v.push(case(
            format!("setup/{label}"),
            "refused with a message, or accepted with finite outputs over 3 steps from startTime",
            move |cx| {
                let i = Inst::new(cx.t, "setup")?;
                let mut flow = Tolerant::new(&i);
                flow.call(&format!("fmi2SetupExperiment({label})"), |i| {
                    i.setup(tol, start, None)
                })?;
                flow.call("fmi2EnterInitializationMode", |i| i.enter())?;
                flow.call("fmi2ExitInitializationMode", |i| i.exit())?;
                flow.steps(start, h, 3)?;
                Ok(())
            },
        ));
    }
    v.push(case(
        "step/noSetFMUStatePriorToCurrentPoint=42",
        "any fmi2Boolean value: success",
        move |cx| {
            let i = Inst::new(cx.t, "step")?;
            let t = drive(&i, State::StepComplete)?;
            i.ok(
                "fmi2DoStep(noSetFMUStatePriorToCurrentPoint = 42)",
                i.do_step_flag(t, h, 42),
            )?;
            Ok(())
        },
    ));
    v.push(case(
        "step/fmi2LastSuccessfulTime",
        "fmi2GetRealStatus(fmi2LastSuccessfulTime) after steps: the time reached (or fmi2Discard with a message)",
        move |cx| {
            let i = Inst::logging(cx.t, "step")?;
            let t = stepped(&i, 4)?;
            let (s, last) = i.last_successful_time();
            if i.expect("fmi2GetRealStatus(fmi2LastSuccessfulTime)", s, &[OK, DISCARD])? == OK {
                ensure!(last == t, "fmi2LastSuccessfulTime = {last:?}, the FMU is at {t:?}");
            }
            Ok(())
        },
    ));
    for f in crate::harness::StatusFunc::ALL {
        for (label, kind) in [("kind-99", 99), ("kind--1", -1)] {
            v.push(case(
                format!("status/{}/{label}", f.name()),
                "not an fmi2StatusKind: fmi2Error or fmi2Discard, with a message",
                move |cx| {
                    let i = Inst::logging(cx.t, "status")?;
                    drive(&i, State::StepComplete)?;
                    i.expect(
                        &format!("{}({kind})", f.name()),
                        i.status_inquiry(f, kind, false),
                        &[ERROR, DISCARD],
                    )?;
                    Ok(())
                },
            ));
        }
        v.push(case(
            format!("status/{}/value-NULL", f.name()),
            "NULL value pointer: fmi2Error with a message",
            move |cx| {
                let i = Inst::logging(cx.t, "status")?;
                drive(&i, State::StepComplete)?;
                let kind = match f {
                    crate::harness::StatusFunc::Real => LAST_SUCCESSFUL_TIME,
                    crate::harness::StatusFunc::Boolean => crate::harness::TERMINATED,
                    crate::harness::StatusFunc::String => crate::harness::PENDING_STATUS,
                    _ => crate::harness::DO_STEP_STATUS,
                };
                i.expect(
                    &format!("{}(value = NULL)", f.name()),
                    i.status_inquiry(f, kind, true),
                    &[ERROR],
                )?;
                Ok(())
            },
        ));
    }
    v.push(case(
        "derivatives/NULL-arrays",
        "fmi2GetDirectionalDerivative, fmi2SetRealInputDerivatives, fmi2GetRealOutputDerivatives with counts 1 and NULL arrays: fmi2Error with a message (each on a fresh instance)",
        |cx| {
            for k in 0..3 {
                let i = Inst::new(cx.t, "derivatives")?;
                drive(&i, State::StepComplete)?;
                let s = i.derivative_null_arrays(k);
                let name = ["fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives"][k];
                i.expect(&format!("{name}(NULL arrays)"), s, &[ERROR])?;
            }
            Ok(())
        },
    ));
    v.push(case(
        "derivatives/declared-capabilities",
        "fmi2GetDirectionalDerivative, fmi2SetRealInputDerivatives, fmi2GetRealOutputDerivatives with real arguments: fmi2Error with a message unless the capability is declared",
        |cx| {
            let t = cx.t;
            let i = Inst::new(t, "derivatives")?;
            drive(&i, State::StepComplete)?;
            let input = t.vrs(Base::Real, Causality::Input).first().copied().unwrap_or(0);
            let output = t.vrs(Base::Real, Causality::Output).first().copied().unwrap_or(0);
            if !t.cs.provides_directional_derivative {
                i.expect("fmi2GetDirectionalDerivative", i.directional_derivative(output, input), &[ERROR])?;
            }
            if !t.cs.can_interpolate_inputs {
                i.ok("fmi2Reset", i.reset())?;
                drive(&i, State::StepComplete)?;
                i.expect("fmi2SetRealInputDerivatives", i.set_input_derivatives(input, 1), &[ERROR])?;
            }
            if t.cs.max_output_derivative_order == 0 {
                i.ok("fmi2Reset", i.reset())?;
                drive(&i, State::StepComplete)?;
                i.expect("fmi2GetRealOutputDerivatives", i.get_output_derivatives(output, 1), &[ERROR])?;
            }
            Ok(())
        },
    ));
}
