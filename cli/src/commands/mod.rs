//! The subcommands of `cascade-fmu`, one module each: its clap arguments (`Args`, whose
//! field docs are the `--help` texts) and `run`, which does the command. What they share:
//! the failure type, reading a configuration, the scheme and fidelity flags.

use clap::Subcommand;
use design::Config;
use std::path::{Path, PathBuf};

pub mod bench;
pub mod build;
pub mod demo;
pub mod dispatch;
pub mod docs;
pub mod replay;
pub mod simulate;
pub mod stability;
pub mod sweep;
pub mod table;

// The variants' doc comments are the commands' help texts; the Args structs carry none (clap
// would let theirs override these).
#[derive(Subcommand)]
pub enum Command {
    /// Optimal economic dispatch of the configured DGs at one load.
    Dispatch(dispatch::Args),
    /// Package the FMUs for a configuration: DIR/DgController.fmu, DIR/CascadedNetwork.fmu,
    /// DIR/system.json, DIR/microgrid.ssp, with binaries for each platform of --platforms.
    Build(build::Args),
    /// Run one DG's control law over a measurement sequence (CSV `t_s,I_a,P_w,Q_var`): the
    /// same computation as DgController.fmu in phasor fidelity.
    Replay(replay::Args),
    /// The paper's Cases 1 and 2 with the built-in paper configuration, into DIR.
    Demo(demo::Args),
    /// Simulate a scenario: DIR/results.csv, DIR/summary.json and figures.
    Simulate(simulate::Args),
    /// The variable pages of both FMUs (the same as their documentation/index.html).
    Docs(docs::Args),
    /// Small-signal stability: eigenvalues along a sweep of the load resistance (Ω) or of
    /// w_c (rad/s, at a 12 Ω load), as JSON and root-locus plots.
    Stability(stability::Args),
    /// Measured costs and their references: controller step (f32, f64), network step per
    /// fidelity and n, fmi2DoStep + fmi2GetReal of each FMU and of a C reference FMU through
    /// our importer, Case 1 real-time factors (co-simulation and native), the Python/SciPy
    /// closed loop (--python), eigenvalues for 3, 100, 1000 DGs; JSON with the targets.
    Bench(bench::Args),
    /// A grid of scenarios (loads x h x w_c x cost sets), each one constant load simulated
    /// natively, in parallel: OUT/sweep.csv (one row per scenario), OUT/sweep_summary.svg,
    /// OUT/plan.json and OUT/tables/ (the same scenarios as FMU parameter values).
    Sweep(sweep::Args),
    /// The dispatch table g_i(I) the controllers use, as JSON.
    Table(table::Args),
}

impl Command {
    /// Runs the command.
    pub fn run(self) -> Result<(), Failure> {
        match self {
            Command::Dispatch(a) => dispatch::run(a),
            Command::Build(a) => build::run(a),
            Command::Replay(a) => replay::run(a),
            Command::Demo(a) => demo::run(a),
            Command::Simulate(a) => simulate::run(a),
            Command::Docs(a) => docs::run(a),
            Command::Stability(a) => stability::run(a),
            Command::Bench(a) => bench::run(a),
            Command::Sweep(a) => sweep::run(a),
            Command::Table(a) => table::run(a),
        }
    }
}

/// A failure: one line for stderr.
pub struct Failure(pub String);

impl<E: std::fmt::Display> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure(e.to_string())
    }
}

// `--config FILE --out DIR`: the arguments of `docs` (no doc comment: it would become its
// help text).
#[derive(clap::Args)]
pub struct ConfigAndOut {
    #[arg(long)]
    pub config: PathBuf,
    #[arg(long)]
    pub out: PathBuf,
}

/// The configuration in `path`; a failure names the file.
pub fn load_config(path: &Path) -> Result<Config, Failure> {
    Config::from_file(path).map_err(|e| Failure(format!("config {}: {e}", path.display())))
}

/// `--scheme`.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum SchemeArg {
    Optimal,
    Proportional,
}

/// `--fidelity`.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum FidelityArg {
    Phasor,
    Emt,
}

impl SchemeArg {
    pub fn kind(self) -> sim::SchemeKind {
        match self {
            SchemeArg::Optimal => sim::SchemeKind::Optimal,
            SchemeArg::Proportional => sim::SchemeKind::Proportional,
        }
    }
}

impl FidelityArg {
    pub fn kind(self) -> sim::Fidelity {
        match self {
            FidelityArg::Phasor => sim::Fidelity::Phasor,
            FidelityArg::Emt => sim::Fidelity::Emt,
        }
    }
}
