//! `cascade-fmu stability`: eigenvalues along a root-locus sweep of the load or of `w_c`, as
//! JSON on stdout and/or files with the root-locus figures.

use super::{load_config, Failure};
use cascade_fmu::{plots, say};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long)]
    config: PathBuf,
    #[arg(long, value_parser = ["load", "wc"])]
    sweep: String,
    /// Start of the sweep (default: the paper's, 18 Ω or 80π rad/s).
    #[arg(long, allow_negative_numbers = true)]
    from: Option<f64>,
    /// End of the sweep (default: the paper's, 6 Ω or 120π rad/s).
    #[arg(long, allow_negative_numbers = true)]
    to: Option<f64>,
    /// Number of points, both ends included.
    #[arg(long, default_value_t = 13)]
    steps: usize,
    /// paper: eqs. 21-26 as corrected; full: numerical linearisation of the closed loop.
    #[arg(long, default_value = "paper", value_parser = ["paper", "full"])]
    model: String,
    #[arg(long, default_value = "optimal", value_parser = ["optimal", "proportional"])]
    scheme: String,
    /// Take the DGs' filters as lossless (R_f = R_d = 0), as the paper's eqs. 3-7 do.
    #[arg(long)]
    lossless: bool,
    /// Print the sweep as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Write stability_<sweep>.json and the root-locus SVGs into this folder.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<(), Failure> {
    let cfg = load_config(&a.config)?;
    let res = stability::stability_command(
        &cfg, &a.sweep, a.from, a.to, a.steps, &a.model, &a.scheme, a.lossless,
    )?;
    if let Some(dir) = &a.out {
        for p in plots::stability::write_sweep(&res, dir)? {
            if !a.json {
                say!("{}", p.display());
            }
        }
    }
    if a.json {
        say!("{}", res.to_json());
    }
    let missing = res.points.iter().filter(|p| !p.equilibrium).count();
    if missing > 0 {
        eprintln!(
            "warning: {missing} of {} points have no synchronous equilibrium (see their `error`); the paper's eqs. 3-7 assume lossless filters: try --lossless",
            res.points.len()
        );
    }
    Ok(())
}
