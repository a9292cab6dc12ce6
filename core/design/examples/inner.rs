//! `cargo run -p design --example inner`: the inner-loop design (`design::inner`) for the
//! paper's two filters, Table 1 (simulations) and Table 2 (the experiment), at 12.8 kHz with
//! the default targets, and its report (`docs/design.md` §3.5). An argument `tau_r_cycles`
//! (e.g. `-- 1.0`) overrides the resonant term's target.

use design::inner::{design, InnerSpec, LcFilter};

fn main() {
    let mut spec = InnerSpec::default();
    if let Some(tau) = std::env::args().nth(1) {
        match tau.parse::<f64>() {
            Ok(t) => spec.tau_r_cycles = t,
            Err(e) => {
                eprintln!("tau_r_cycles: `{tau}`: {e}");
                std::process::exit(1);
            }
        }
    }
    for (name, filter) in [
        ("Table 1", LcFilter::TABLE_1),
        ("Table 2", LcFilter::TABLE_2),
    ] {
        println!("== {name}");
        match design(&filter, controller::SAMPLE_RATE_HZ, &spec) {
            Ok(d) => println!("{d}"),
            Err(e) => println!("error: {e}"),
        }
    }
}
