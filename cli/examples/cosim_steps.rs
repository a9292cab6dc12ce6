//! A driver for profilers: `N` communication steps of the paper's Case 1 co-simulation
//! (3 × DgController.fmu + CascadedNetwork.fmu under `importer::master::System`, the same
//! system `cascade-fmu bench` times), printing the wall-clock time per step.
//!
//! ```sh
//! cargo build --release --example cosim_steps -p cascade-fmu
//! ./target/release/cascade-fmu build --config examples/paper.toml --out target/bench-fmus
//! # instructions per step: the difference of two runs, so opening the FMUs cancels out
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     ./target/release/examples/cosim_steps target/bench-fmus emt 7.8125e-5 5000
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     ./target/release/examples/cosim_steps target/bench-fmus emt 7.8125e-5 0
//! ```
//!
//! Arguments: the folder with the two FMUs, `phasor` or `emt`, the communication step in s,
//! the number of steps, and optionally `native` to run the same steps of `sim::Loop` (the
//! same code without FMI; the folder is then not read), so that the two counts give the
//! master's and the FMI layer's share.

use network::Fidelity;
use sim::{Plant, SchemeKind};
use std::path::Path;
use std::process::ExitCode;

fn run(args: &[String]) -> Result<(), String> {
    let (dir, fid, dt, steps, native) = match args {
        [d, f, t, n] => (d, f, t, n, false),
        [d, f, t, n, e] if e == "native" => (d, f, t, n, true),
        _ => return Err("usage: cosim_steps FMU_DIR phasor|emt STEP_S STEPS [native]".into()),
    };
    let fid = match fid.as_str() {
        "phasor" => Fidelity::Phasor,
        "emt" => Fidelity::Emt,
        other => return Err(format!("fidelity must be phasor or emt, got {other:?}")),
    };
    let dt: f64 = dt
        .parse()
        .ok()
        .filter(|x: &f64| x.is_finite() && *x > 0.0)
        .ok_or_else(|| format!("step must be a positive number of seconds, got {dt:?}"))?;
    let steps: u64 = steps
        .parse()
        .map_err(|_| format!("steps must be a whole number, got {steps:?}"))?;
    let cfg = design::config::parse_toml(cascade_fmu::simulate::PAPER_CONFIG)
        .map_err(|e| e.to_string())?;
    let plant = Plant::new(cfg)?;
    let sc = cascade_fmu::bench::case1(dt, (steps.max(1)) as f64 * dt)?;
    if native {
        let flat = plant.table.flat::<f64>();
        let mut lp = sim::Loop::new(&plant, &sc, &flat, SchemeKind::Optimal, fid)?;
        let t0 = std::time::Instant::now();
        for _ in 0..steps {
            lp.advance()?;
        }
        report(t0, steps, dt, fid, "native");
        return Ok(());
    }
    let mut sys =
        cascade_fmu::cosim::system(Path::new(dir), &plant, &sc, fid, SchemeKind::Optimal)?;
    sys.initialize(0.0, sc.run.t_end_s)
        .map_err(|e| e.to_string())?;
    let t0 = std::time::Instant::now();
    for _ in 0..steps {
        sys.step(dt).map_err(|e| e.to_string())?;
    }
    report(t0, steps, dt, fid, "fmu");
    Ok(())
}

fn report(t0: std::time::Instant, steps: u64, dt: f64, fid: Fidelity, engine: &str) {
    if steps > 0 {
        let us = t0.elapsed().as_secs_f64() * 1e6 / steps as f64;
        println!(
            "{us:.3} us per step ({steps} steps of {dt} s, {}, {engine})",
            fid.name()
        );
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cosim_steps: {e}");
            ExitCode::FAILURE
        }
    }
}
