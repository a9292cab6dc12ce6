//! Writes the seed corpus of the `fmu_state_fmi3` target: real serialised states of both FMUs as
//! their exported `fmi3SerializeFMUState` writes them, from instances made and stepped through
//! the FMI 3.0 functions (just instantiated, stepped in phasor and in EMT fidelity, terminated),
//! with the selector byte of the instance they are read into; whole records and, for the model
//! parser, their payloads alone.
//!
//! `cargo run --manifest-path fuzz/Cargo.toml --example seeds_fmi3 -- fuzz/corpus/fmu_state_fmi3`

#[path = "../fuzz_targets/fmi3_common.rs"]
mod fmi3_common;

use std::path::PathBuf;

use cascade_fuzz::DT;
use fmi3_common::{fmu, Inst};
use fmi_export::snapshot::decode;

fn main() {
    let dir = PathBuf::from(std::env::args().nth(1).expect("usage: seeds_fmi3 DIR"));
    std::fs::create_dir_all(&dir).expect("create DIR");
    let mut n = 0;
    for which in 0..2usize {
        let f = fmu(which);
        let label = if which == 0 { "dg" } else { "net" };
        let instances = [
            Inst::new(&f),
            Inst::stepped(&f, 1, 64, DT, false),
            Inst::stepped(&f, 2, 64, DT, false),
            Inst::stepped(&f, 1, 8, DT, true),
        ];
        for (k, inst) in instances.iter().enumerate() {
            let s = inst.get_state();
            let record = inst.serialize(s);
            inst.free_state(s);
            let sel = which as u8 | (k as u8) << 1;
            let mut v = vec![sel];
            v.extend(&record);
            std::fs::write(dir.join(format!("seed-{label}-{k}-record")), v).expect("write a seed");
            let (_, payload) = decode(&record, &f.state_guid).expect("a valid record");
            let mut v = vec![sel | 8];
            v.extend(payload);
            std::fs::write(dir.join(format!("seed-{label}-{k}-payload")), v).expect("write a seed");
            n += 2;
        }
    }
    println!("{n} seeds in {}", dir.display());
}
