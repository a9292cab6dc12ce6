//! The FMU state deserialiser (`fmi2DeSerializeFMUstate` without the pointers) of both FMUs.
//!
//! Input: one selector byte, then bytes. Selector bit 0: DgController (0) or CascadedNetwork
//! (1); bit 1: the bytes are a whole serialised record (0: the layer's checks — magic, version,
//! length, CRC-32, GUID — meet them first) or a model payload (1: the target wraps it in a valid
//! record, so the model's own parser is reached); bits 2–3: which instance state the record is
//! read into (just instantiated, initialised and stepped, EMT).
//!
//! Properties: no panic; a state that was accepted serialises to bytes that are read back to
//! the same state (serialisation is a fixpoint after one read); the restored model can be read
//! and stepped without panicking, and a step that succeeds gives finite outputs.
#![no_main]

use cascade_fuzz::{layer_at, log, models, outputs, read_all, DT};
use fmi_export::model::{Fmi2Model, StepOutcome};
use fmi_export::snapshot::{deserialize, encode, serialize};
use libfuzzer_sys::fuzz_target;

fn check<M: Fmi2Model>(base: &M, guid: &str, payload_only: bool, bytes: &[u8]) {
    let record;
    let buf = if payload_only {
        record = encode(guid, &layer_at(0.5), bytes);
        &record[..]
    } else {
        bytes
    };
    let Ok((layer, mut model)) = deserialize(buf, guid, base) else {
        return;
    };
    let s1 = serialize(guid, &layer, &model);
    let (layer2, model2) = deserialize(&s1, guid, base)
        .unwrap_or_else(|e| panic!("the FMU refuses its own serialisation: {e}"));
    assert_eq!(layer, layer2, "layer state changed in a round trip");
    let s2 = serialize(guid, &layer2, &model2);
    assert!(s1 == s2, "serialisation is not a fixpoint");
    let log = log();
    read_all(&mut model);
    for k in 0..4 {
        match model.do_step(layer.time + k as f64 * DT, DT, &log) {
            StepOutcome::Completed | StepOutcome::Warning(_) => {}
            _ => break,
        }
        read_all(&mut model);
        for (name, x) in outputs(&mut model) {
            assert!(x.is_finite(), "a step succeeded with output {name} = {x}");
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&sel, rest)) = data.split_first() else {
        return;
    };
    let m = models();
    let payload_only = sel & 2 != 0;
    let which = usize::from(sel >> 2 & 3);
    if sel & 1 == 0 {
        check(&m.dg[which % m.dg.len()], &m.dg_guid, payload_only, rest);
    } else {
        check(&m.net[which % m.net.len()], &m.net_guid, payload_only, rest);
    }
});
