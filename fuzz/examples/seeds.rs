//! Writes the seed corpus of the `fmu_state` target: real serialised states of both FMUs (as
//! `fmi2SerializeFMUstate` writes them) in each instance state, whole and as bare payloads.
//!
//! `cargo run --manifest-path fuzz/Cargo.toml --example seeds -- fuzz/corpus/fmu_state`

use cascade_fuzz::{layer_at, models};
use fmi_export::model::Fmi2Model;
use fmi_export::snapshot::serialize;
use fmi_export::State;
use std::path::PathBuf;

fn main() {
    let dir = PathBuf::from(std::env::args().nth(1).expect("usage: seeds DIR"));
    std::fs::create_dir_all(&dir).expect("create DIR");
    let m = models();
    let mut n = 0;
    let mut put = |name: String, sel: u8, bytes: Vec<u8>| {
        let mut v = vec![sel];
        v.extend(bytes);
        std::fs::write(dir.join(name), v).expect("write a seed");
        n += 1;
    };
    let fresh = fmi_export::snapshot::LayerState::fresh();
    for (k, dg) in m.dg.iter().enumerate() {
        let layer = if k == 0 { fresh } else { layer_at(0.005) };
        let rec = serialize(&m.dg_guid, &layer, dg);
        let mut payload = Vec::new();
        dg.serialize_state(&mut payload);
        put(format!("seed-dg-{k}-record"), (k as u8) << 2, rec);
        put(format!("seed-dg-{k}-payload"), 2 | (k as u8) << 2, payload);
    }
    for (k, net) in m.net.iter().enumerate() {
        let mut layer = if k == 0 { fresh } else { layer_at(0.005) };
        if k == 2 {
            layer.state = State::Terminated;
        }
        let rec = serialize(&m.net_guid, &layer, net);
        let mut payload = Vec::new();
        net.serialize_state(&mut payload);
        put(format!("seed-net-{k}-record"), 1 | (k as u8) << 2, rec);
        put(format!("seed-net-{k}-payload"), 3 | (k as u8) << 2, payload);
    }
    println!("{n} seeds in {}", dir.display());
}
