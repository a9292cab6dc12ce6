//! `fmi3DeserializeFMUState` of both FMUs, through the function their binaries export
//! (`export_fmi3!`, the C signature, with the layer's pointer, state and panic checks), into
//! instances made by `fmi3InstantiateCoSimulation`.
//!
//! Input: one selector byte, then bytes. Selector bit 0: DgController (0) or CascadedNetwork
//! (1); bits 1–2: the instance the bytes are deserialised in (just instantiated, initialised
//! and stepped in phasor fidelity, in EMT fidelity, terminated); bit 3: the bytes are a whole
//! serialised record (0: the layer's checks — magic, version, length, CRC-32, token — meet them
//! first) or a model payload (1: the target wraps it in a valid record, so that the model's
//! own parser is reached).
//!
//! Properties: no panic and no fmi3Fatal (a panic inside the FMU is caught and returned as
//! fmi3Fatal, which the target turns into a finding); a refused state is fmi3Error with no
//! state returned; an accepted state serialises through fmi3SerializeFMUState to bytes that
//! deserialise again, and serialise to the same bytes (a fixpoint after one read); it can be
//! set in another instance, whose time and outputs can be read, and stepped four times: a
//! step that succeeds gives finite outputs and `lastSuccessfulTime` = the time + the step.
#![no_main]

#[path = "fmi3_common.rs"]
mod fmi3_common;

use std::sync::{Mutex, OnceLock};

use cascade_fuzz::{layer_at, DT};
use fmi3_common::{fmu, Inst};
use fmi_export::abi3::{fmi3Error, fmi3Fatal, fmi3OK, fmi3Warning};
use fmi_export::snapshot::encode;
use libfuzzer_sys::fuzz_target;

/// Per FMU: the four instances states are read into, each with its own state to return to
/// after a refusal (an fmi3Error moves an instance to Terminated), and a scratch instance the
/// accepted states are set in.
struct Rig {
    homes: Vec<(Inst, fmi_export::abi3::fmi3FMUState)>,
    scratch: Inst,
}

// SAFETY: the instances and states are only touched under the rig's mutex (libFuzzer calls the
// target from one thread anyway).
unsafe impl Send for Rig {}

fn rigs() -> &'static [Mutex<Rig>; 2] {
    static R: OnceLock<[Mutex<Rig>; 2]> = OnceLock::new();
    R.get_or_init(|| {
        let rig = |which: usize| {
            let f = fmu(which);
            let homes = vec![
                Inst::new(&f),
                Inst::stepped(&f, 1, 16, DT, false),
                Inst::stepped(&f, 2, 16, DT, false),
                Inst::stepped(&f, 1, 4, DT, true),
            ]
            .into_iter()
            .map(|i| {
                let s = i.get_state();
                (i, s)
            })
            .collect();
            Mutex::new(Rig {
                homes,
                scratch: Inst::new(&f),
            })
        };
        [rig(0), rig(1)]
    })
}

fn no_fatal(what: &str, s: i32) {
    assert!(
        s != fmi3Fatal,
        "{what} returned fmi3Fatal: a panic or a fatal error inside the FMU"
    );
    assert!(
        (fmi3OK..=fmi3Error).contains(&s),
        "{what} returned {s}, not an fmi3Status"
    );
}

fuzz_target!(|data: &[u8]| {
    let Some((&sel, rest)) = data.split_first() else {
        return;
    };
    let which = usize::from(sel & 1);
    let home = usize::from(sel >> 1 & 3);
    let rig = rigs()[which].lock().unwrap_or_else(|e| e.into_inner());
    let (inst, home_state) = &rig.homes[home];
    let record;
    let bytes = if sel & 8 != 0 {
        record = encode(&inst.f.state_guid, &layer_at(0.5), rest);
        &record[..]
    } else {
        rest
    };
    let (s, state) = inst.deserialize(bytes);
    no_fatal("fmi3DeserializeFMUState", s);
    if s == fmi3Error {
        assert!(
            state.is_null(),
            "a refused fmi3DeserializeFMUState returned a state"
        );
        // Back to the instance's own state for the next input.
        assert_eq!(inst.set_state(*home_state), fmi3OK);
        return;
    }
    assert!(
        s == fmi3OK || s == fmi3Warning,
        "fmi3DeserializeFMUState returned {s}"
    );
    assert!(
        !state.is_null(),
        "an accepted fmi3DeserializeFMUState returned no state"
    );
    let s1 = inst.serialize(state);
    let (again, copy) = inst.deserialize(&s1);
    assert_eq!(again, fmi3OK, "the FMU refuses its own serialisation");
    let s2 = inst.serialize(copy);
    assert!(s1 == s2, "serialisation is not a fixpoint");
    inst.free_state(copy);

    let scratch = &rig.scratch;
    let set = scratch.set_state(state);
    no_fatal("fmi3SetFMUState", set);
    inst.free_state(state);
    if set == fmi3Error {
        return;
    }
    let (st, mut t) = scratch.time();
    no_fatal("fmi3GetFloat64(time)", st);
    let (st, _) = scratch.outputs();
    no_fatal("fmi3GetFloat64(outputs)", st);
    if st == fmi3Error || !t.is_finite() {
        return;
    }
    for _ in 0..4 {
        let (st, last) = scratch.step(t, DT);
        no_fatal("fmi3DoStep", st);
        if !(st == fmi3OK || st == fmi3Warning) {
            break;
        }
        assert_eq!(last, t + DT, "lastSuccessfulTime after a successful step");
        t = last;
        let (st, x) = scratch.outputs();
        no_fatal("fmi3GetFloat64(outputs) after a step", st);
        if st == fmi3OK || st == fmi3Warning {
            assert!(
                x.iter().all(|v| v.is_finite()),
                "a step succeeded with a non-finite output: {x:?}"
            );
        }
    }
});
