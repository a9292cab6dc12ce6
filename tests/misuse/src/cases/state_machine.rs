//! The Co-Simulation state machine: every function with valid arguments in every state the suite
//! reaches, and some call sequences.
//!
//! FMI 2.0 §4.2.4 lists the states in which each function may be called; a call in another state
//! is an illegal call sequence, answered with `fmi2Error` and a message. Where the call is
//! allowed, its own rules decide: the optional functions whose capability flag is false
//! (directional derivatives, input/output derivatives, FMU state) are errors too, `fmi2CancelStep`
//! only exists in *stepInProgress*, and the status inquiries return `fmi2Discard` for a status
//! "which cannot be retrieved" (§4.2.3).

use std::ffi::CString;
use std::ptr;

use model_description::Causality;

use super::{case, drive, ensure, refused, Case, Ctx};
use crate::calls::{invoke, Args, F};
use crate::harness::{Base, Inst, State, Target, DISCARD, ERROR, OK, SUCCESS, WARNING};

/// What the standard requires of `f` with valid arguments in `s`.
pub fn expected(t: &Target, f: F, s: State) -> &'static [i32] {
    if !f.allowed_in(s) {
        return &[ERROR];
    }
    let cs = &t.cs;
    let states = cs.can_get_and_set_fmu_state;
    let serial = states && cs.can_serialize_fmu_state;
    let gate = |ok: bool| -> &'static [i32] {
        if ok {
            SUCCESS
        } else {
            &[ERROR]
        }
    };
    match f {
        F::GetDirectionalDerivative => gate(cs.provides_directional_derivative),
        F::SetRealInputDerivatives => gate(cs.can_interpolate_inputs),
        F::GetRealOutputDerivatives => gate(cs.max_output_derivative_order > 0),
        F::GetFMUstate | F::SetFMUstate | F::FreeFMUstate => gate(states),
        F::SerializedFMUstateSize | F::SerializeFMUstate | F::DeSerializeFMUstate => gate(serial),
        F::DoStep => &[OK, WARNING, DISCARD],
        F::CancelStep => &[ERROR],
        // The matching kinds: the value, or Discard if it cannot be retrieved.
        F::GetStatus | F::GetRealStatus | F::GetBooleanStatus | F::GetStringStatus => {
            &[OK, DISCARD]
        }
        // No Integer status exists in FMI 2.0.
        F::GetIntegerStatus => &[DISCARD, ERROR],
        _ => SUCCESS,
    }
}

fn spec(t: &Target, f: F, s: State) -> String {
    if f.allowed_in(s) && expected(t, f, s) == [ERROR] {
        format!(
            "allowed in {} (§4.2.4), but the capability it needs is not declared (or no asynchronous step exists): fmi2Error with a message",
            s.name()
        )
    } else if f.allowed_in(s) {
        format!(
            "allowed in {} (§4.2.4): {} (a non-OK status with a message)",
            s.name(),
            crate::harness::names(expected(t, f, s))
        )
    } else {
        format!(
            "not allowed in {} (§4.2.4): fmi2Error with a message",
            s.name()
        )
    }
}

/// Valid arguments for `f` on `t`: a readable variable per type (an output if there is one),
/// a variable settable in every state that allows fmi2Set (an input or tunable parameter; else
/// nvr = 0), and for the FMU-state functions a state (and its serialised bytes) taken in
/// *instantiated*.
fn args_for(t: &Target) -> Args {
    let mut a = Args {
        h: t.step,
        ..Args::default()
    };
    for (i, b) in Base::ALL.iter().enumerate() {
        let outs = t.vars_where(|v| v.base == *b && v.causality == Causality::Output);
        a.get[i] = outs
            .first()
            .or(t.vars_where(|v| v.base == *b).first())
            .map(|v| v.vr);
    }
    let always = |b: Base| {
        t.vars
            .iter()
            .find(|v| {
                v.base == b
                    && [
                        State::Instantiated,
                        State::InitializationMode,
                        State::StepComplete,
                    ]
                    .iter()
                    .all(|s| v.settable_in(*s))
            })
            .map(|v| (v.vr, v.sample()))
    };
    use crate::harness::Start;
    if let Some((vr, Start::Real(x))) = always(Base::Real) {
        a.set_real = Some((vr, x));
    }
    if let Some((vr, Start::Integer(x))) = always(Base::Integer) {
        a.set_integer = Some((vr, x));
    }
    if let Some((vr, Start::Boolean(x))) = always(Base::Boolean) {
        a.set_boolean = Some((vr, i32::from(x)));
    }
    if let Some((vr, Start::String(x))) = always(Base::String) {
        a.set_string = Some((vr, CString::new(x).unwrap_or_default()));
    }
    a
}

fn cell(cx: &Ctx, f: F, s: State) -> Result<(), String> {
    let t = cx.t;
    let inst = Inst::logging(t, "state-machine")?;
    let mut a = args_for(t);
    let needs_state = matches!(
        f,
        F::SetFMUstate
            | F::FreeFMUstate
            | F::SerializedFMUstateSize
            | F::SerializeFMUstate
            | F::DeSerializeFMUstate
    );
    if needs_state && t.cs.can_get_and_set_fmu_state {
        let mut st = ptr::null_mut();
        inst.ok("fmi2GetFMUstate in instantiated", inst.get_state(&mut st))?;
        a.state = st;
        if f == F::DeSerializeFMUstate && t.cs.can_serialize_fmu_state {
            a.bytes = inst.serialize(st)?;
        }
    }
    a.t = drive(&inst, s)?;
    // SAFETY: `inst.c` is a live component of this FMU and `a.state` NULL or a live state of it.
    let got = unsafe { invoke(&t.api, inst.c, f, &mut a) };
    inst.expect(
        &format!("{} in {}", f.name(), s.name()),
        got,
        expected(t, f, s),
    )?;
    // Clean up: whatever state the instance is in now allows fmi2FreeFMUstate.
    for mut st in a.created.drain(..).chain(Some(a.state)) {
        if !st.is_null() {
            inst.ok("fmi2FreeFMUstate (cleanup)", inst.free_state(&mut st))?;
        }
    }
    Ok(())
}

pub fn cases(t: &Target, v: &mut Vec<Case>) {
    for f in F::ALL {
        for s in State::REACHABLE {
            v.push(case(
                format!("state/{}/in-{}", f.name(), s.name()),
                spec(t, f, s),
                move |cx| cell(cx, f, s),
            ));
        }
    }
    for s in State::REACHABLE {
        v.push(case(
            format!("state/fmi2FreeInstance/in-{}", s.name()),
            format!("allowed in {}: frees the instance, no crash", s.name()),
            move |cx| {
                let inst = Inst::logging(cx.t, "free")?;
                drive(&inst, s)?;
                drop(inst);
                Ok(())
            },
        ));
    }
    v.push(refused(
        "sequence/terminate-twice",
        "the second fmi2Terminate is in terminated: fmi2Error with a message",
        State::Terminated,
        "second fmi2Terminate",
        |i| i.terminate(),
    ));
    v.push(refused(
        "sequence/terminate-after-error",
        "fmi2Terminate is not allowed after fmi2Error (§2.1.6): fmi2Error with a message",
        State::Error,
        "fmi2Terminate in error",
        |i| i.terminate(),
    ));
    v.push(case(
        "sequence/final-values-after-terminate",
        "after fmi2Terminate \"the final values of all variables can be inquired\": the outputs as before it, bit for bit",
        |cx| {
            let i = Inst::new(cx.t, "seq")?;
            drive(&i, State::StepComplete)?;
            let outs = cx.t.vrs(Base::Real, Causality::Output);
            let (s, before) = i.get_real(&outs);
            i.ok("fmi2GetReal before fmi2Terminate", s)?;
            i.ok("fmi2Terminate", i.terminate())?;
            let (s, after) = i.get_real(&outs);
            i.ok("fmi2GetReal after fmi2Terminate", s)?;
            let same = before
                .iter()
                .zip(&after)
                .all(|(a, b)| a.to_bits() == b.to_bits());
            ensure!(same, "outputs changed by fmi2Terminate: {before:?} -> {after:?}");
            Ok(())
        },
    ));
    v.push(case(
        "sequence/setup-experiment-twice",
        "fmi2SetupExperiment is allowed in instantiated, also twice; the last settings count",
        |cx| {
            let i = Inst::new(cx.t, "seq")?;
            i.ok("fmi2SetupExperiment(start 5)", i.setup(None, 5.0, None))?;
            i.ok("fmi2SetupExperiment(start 0)", i.setup(None, 0.0, None))?;
            i.ok("fmi2EnterInitializationMode", i.enter())?;
            i.ok("fmi2ExitInitializationMode", i.exit())?;
            i.ok("fmi2DoStep from 0", i.do_step(0.0, cx.t.step))?;
            Ok(())
        },
    ));
    v.push(case(
        "sequence/without-setup-experiment",
        "fmi2EnterInitializationMode without fmi2SetupExperiment: success (fmi2Warning with a message allowed), then steps from 0",
        |cx| {
            let i = Inst::new(cx.t, "seq")?;
            i.ok("fmi2EnterInitializationMode", i.enter())?;
            i.ok("fmi2ExitInitializationMode", i.exit())?;
            i.ok("fmi2DoStep from 0", i.do_step(0.0, cx.t.step))?;
            Ok(())
        },
    ));
}
