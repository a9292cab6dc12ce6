//! `cascade-fmu sweep`: a grid of scenarios run natively in parallel, into `sweep.csv`,
//! `sweep_summary.svg`, `plan.json` and `tables/` (or, with `--plan-only`, the plan alone).

use super::{load_config, Failure, FidelityArg, SchemeArg};
use cascade_fmu::{say, simulate, sweep};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long)]
    config: PathBuf,
    /// Loads, comma-separated: P or P:Q (W, var; the series R-L load drawing it at the
    /// rated voltage), or Rohm (a resistance), e.g. 683:185,1350:366 or 18ohm,12ohm.
    #[arg(long)]
    load: String,
    /// Frequency gains h (Hz/p.u.), comma-separated (default: the configuration's).
    #[arg(long)]
    h: Option<String>,
    /// Filter cut-offs w_c (rad/s), comma-separated; `100pi` is 100π (default: the
    /// configuration's).
    #[arg(long = "w-c")]
    w_c: Option<String>,
    /// Cost sets, comma-separated: TOML files `cost = [{ a = .. }, ..]` (one per DG), or
    /// `config` for the configuration's own (default: config).
    #[arg(long)]
    costs: Option<String>,
    /// Length of every run, s.
    #[arg(long, default_value_t = 10.0)]
    t_end: f64,
    /// Step, s (default 1/12800 s, as a scenario's).
    #[arg(long, default_value_t = controller::SAMPLE_PERIOD_S)]
    dt: f64,
    #[arg(long, value_enum, default_value = "optimal")]
    scheme: SchemeArg,
    #[arg(long, value_enum, default_value = "phasor")]
    fidelity: FidelityArg,
    /// Threads (default: all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Write only plan.json and tables/ (the scenarios for another master), run nothing.
    #[arg(long)]
    plan_only: bool,
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: Args) -> Result<(), Failure> {
    let cfg = load_config(&a.config)?;
    let grid = sweep::Grid {
        loads: sweep::parse_loads(&a.load)?,
        h: a.h
            .as_deref()
            .map_or(Ok(vec![]), |s| sweep::parse_numbers(s, "--h"))?,
        w_c: a
            .w_c
            .as_deref()
            .map_or(Ok(vec![]), |s| sweep::parse_numbers(s, "--w-c"))?,
        costs: a
            .costs
            .as_deref()
            .map_or(Ok(vec![]), sweep::parse_cost_sets)?,
    };
    let opts = sweep::RunOptions {
        t_end_s: a.t_end,
        dt_s: a.dt,
        scheme: a.scheme.kind(),
        fidelity: a.fidelity.kind(),
    };
    if !(opts.t_end_s.is_finite() && opts.t_end_s > 0.0) {
        return Err(Failure(format!("--t-end {} must be > 0", opts.t_end_s)));
    }
    if !(opts.dt_s.is_finite() && opts.dt_s > 0.0 && opts.dt_s <= opts.t_end_s) {
        return Err(Failure(format!("--dt {} must be in (0, t_end]", opts.dt_s)));
    }
    let points = sweep::expand(&cfg, &grid, &opts)?;
    let rows = if a.plan_only {
        None
    } else {
        let jobs = a
            .jobs
            .or_else(|| std::thread::available_parallelism().ok().map(|n| n.get()))
            .unwrap_or(1);
        let pb = simulate::progress_bar(&format!("sweep, {jobs} threads"));
        pb.set_length(points.len() as u64);
        let r = sweep::run_all(&points, &opts, jobs, &|done| pb.set_position(done as u64));
        pb.finish_and_clear();
        Some(r?)
    };
    for p in sweep::write(&a.out, &points, &opts, rows.as_deref())? {
        say!("{}", p.display());
    }
    Ok(())
}
