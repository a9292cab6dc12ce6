//! Scenarios, the one simulation driver, the native closed-loop simulation and what is
//! recorded of a run.
//!
//! - [`driver`]: the [`Stepper`] trait (advance one communication step, show a [`Snapshot`]),
//!   [`Observer`]s and [`drive`], which steps and shows each observer the steps it wants.
//! - [`native`]: the [`Plant`] and the native [`Loop`] — the controller core (or any [`Law`])
//!   and the network physics, in the order of a Gauss–Seidel co-simulation master with the
//!   controllers first; the co-simulation of the packaged FMUs (another stepper, in
//!   `cascade-fmu`, `cli/`) gives the same numbers.
//! - [`trace`] and [`summary`]: `results.csv` ([`TraceRecorder`], with the dense windows
//!   around EMT load steps) and `summary.json` ([`Summaries`]), observers of any stepper.
//! - [`scenario`]: the scenario files.
//!
//! [`record`] runs any stepper over a scenario with the trace, the summaries and progress;
//! [`run`] does so with the native loop.

#![forbid(unsafe_code)]

pub mod driver;
pub mod law;
pub mod native;
pub mod scenario;
pub mod summary;
pub mod trace;

/// The recorded time series of a run (crate `trace`, shared with the FMU importer's master).
pub use ::trace::Trace;
pub use driver::{drive, Observer, Progress, Snapshot, Stepper};
pub use law::Law;
pub use native::{Fidelity, Loop, Plant, SchemeKind};
pub use scenario::Scenario;
pub use summary::{summarise, IntervalSummary, Summaries};
pub use trace::{tagc, trace_names, trace_row, TraceRecorder};

/// The result of a run.
#[derive(Clone, Debug)]
pub struct RunResult {
    pub trace: Trace,
    pub summary: Vec<IntervalSummary>,
}

/// Runs `stepper` (initialised for `scenario` on `plant` in `fidelity`) to the scenario's end
/// and records its trace and interval summaries; `progress` is called with the fraction done.
pub fn record<S: Stepper + ?Sized>(
    stepper: &mut S,
    plant: &Plant,
    scenario: &Scenario,
    fidelity: Fidelity,
    progress: &mut dyn FnMut(f64),
) -> Result<RunResult, String> {
    let steps = scenario.steps();
    let mut trace = TraceRecorder::new(plant, scenario, fidelity);
    let mut summaries = Summaries::new(plant, scenario);
    let mut progress = Progress::new(steps, progress);
    drive(
        stepper,
        steps,
        &mut [&mut trace, &mut summaries, &mut progress],
    )?;
    Ok(RunResult {
        trace: trace.into_trace(),
        summary: summaries.into_summaries(),
    })
}

/// Runs a scenario natively; `progress` is called with the fraction done.
pub fn run(
    plant: &Plant,
    scenario: &Scenario,
    scheme: SchemeKind,
    fidelity: Fidelity,
    progress: &mut dyn FnMut(f64),
) -> Result<RunResult, String> {
    let flat = plant.table.flat::<f64>();
    let mut lp = Loop::new(plant, scenario, &flat, scheme, fidelity)?;
    record(&mut lp, plant, scenario, fidelity, progress)
}
