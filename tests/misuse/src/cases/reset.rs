//! `fmi2Reset` against a fresh instance, bit for bit.
//!
//! FMI 2.0 §2.1.6: "The FMU goes into the same state as if fmi2Instantiate would have been
//! called. All variables have their default values." So after a reset from any state, with
//! other parameters and inputs used before, every variable read in initialization mode and every
//! output of a following run, and the serialised state at its end, equal a fresh instance's.

use super::{
    begin, case, ensure, final_state, input_values, same_trace, steps, Case, Scenario, Trace,
};
use crate::harness::{Inst, State, Target, ERROR};

/// Every variable's value (as text) in initialization mode, then the run of `sc`.
fn probe_run(inst: &Inst, sc: &Scenario) -> Result<(Vec<String>, Trace), String> {
    inst.ok("fmi2SetupExperiment", inst.setup(None, 0.0, None))?;
    let (vrs, xs) = input_values(inst.t, sc.seed, 0);
    inst.ok("fmi2SetReal(inputs)", inst.set_real(&vrs, &xs))?;
    inst.ok("fmi2EnterInitializationMode", inst.enter())?;
    let mut values = Vec::new();
    for v in &inst.t.vars {
        let (s, x) = inst.get_value(v);
        inst.ok(
            &format!("fmi2Get{}({}) in initializationMode", v.base.name(), v.name),
            s,
        )?;
        values.push(format!("{} = {x}", v.name));
    }
    inst.ok("fmi2ExitInitializationMode", inst.exit())?;
    let mut bits = Vec::new();
    steps(inst, sc, 0.0, 0, &mut bits)?;
    Ok((
        values,
        Trace {
            bits,
            state: final_state(inst)?,
        },
    ))
}

/// Other parameters, other inputs, some steps: then into `state`.
fn dirty(inst: &Inst, t: &Target, state: State) -> Result<(), String> {
    let sc = Scenario::varied(t, 1, 12);
    let other = Scenario {
        params: sc.params.clone(),
        seed: 9,
        ..sc
    };
    match state {
        State::Instantiated => {
            inst.ok("fmi2SetupExperiment(start 2)", inst.setup(None, 2.0, None))?;
            super::set_params(inst, &other)?;
            let (vrs, xs) = input_values(t, 9, 0);
            inst.ok("fmi2SetReal(inputs)", inst.set_real(&vrs, &xs))?;
        }
        State::InitializationMode => {
            inst.ok(
                "fmi2SetupExperiment(start 2)",
                inst.setup(None, 2.0, Some(9.0)),
            )?;
            super::set_params(inst, &other)?;
            inst.ok("fmi2EnterInitializationMode", inst.enter())?;
        }
        State::StepComplete | State::Terminated | State::Error => {
            begin(inst, &other)?;
            let mut bits = Vec::new();
            let time = steps(inst, &other, 0.0, 0, &mut bits)?;
            match state {
                State::Terminated => {
                    inst.ok("fmi2Terminate", inst.terminate())?;
                }
                State::Error => {
                    inst.expect("fmi2DoStep(h = -1)", inst.do_step(time, -1.0), &[ERROR])?;
                }
                _ => {}
            }
        }
    }
    Ok(())
}

pub fn cases(_t: &Target, v: &mut Vec<Case>) {
    for state in State::REACHABLE {
        v.push(case(
            format!("reset/from-{}", state.name()),
            format!(
                "after use with other parameters and inputs and fmi2Reset in {}: every variable in initialization mode, every output of a run and the final state equal a fresh instance's, bit for bit",
                state.name()
            ),
            move |cx| {
                let t = cx.t;
                let sc = Scenario::new(t, 4, 30);
                let (fresh_values, fresh) = probe_run(&Inst::new(t, "reset")?, &sc)?;
                let i = Inst::new(t, "reset")?;
                dirty(&i, t, state)?;
                i.ok(&format!("fmi2Reset in {}", state.name()), i.reset())?;
                let (values, again) = probe_run(&i, &sc)?;
                for (a, b) in fresh_values.iter().zip(&values) {
                    ensure!(a == b, "after fmi2Reset {b}, a fresh instance has {a}");
                }
                same_trace("run after fmi2Reset", &fresh, &again)
            },
        ));
    }
    v.push(case(
        "reset/twice-and-rerun",
        "fmi2Reset twice in a row, then three complete runs separated by resets: each equal to a fresh instance's, bit for bit",
        |cx| {
            let t = cx.t;
            let sc = Scenario::new(t, 6, 20);
            let (_, fresh) = probe_run(&Inst::new(t, "reset")?, &sc)?;
            let i = Inst::new(t, "reset")?;
            i.ok("fmi2Reset", i.reset())?;
            i.ok("fmi2Reset again", i.reset())?;
            for round in 0..3 {
                let (_, again) = probe_run(&i, &sc)?;
                same_trace(&format!("run {round} after fmi2Reset"), &fresh, &again)?;
                i.ok("fmi2Terminate", i.terminate())?;
                i.ok("fmi2Reset", i.reset())?;
            }
            Ok(())
        },
    ));
}
