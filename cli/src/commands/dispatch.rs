//! `cascade-fmu dispatch`: the optimal economic dispatch at one load, as a table or JSON.

use super::{load_config, Failure};
use cascade_fmu::say;
use serde_json::json;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Microgrid configuration (TOML), e.g. examples/paper.toml.
    #[arg(long)]
    config: PathBuf,
    /// Total active load, W.
    #[arg(long, allow_negative_numbers = true)]
    load: f64,
    /// Print JSON: {"lambda", "p", "total_cost", ...}.
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<(), Failure> {
    let cfg = load_config(&a.config)?;
    let problem = cfg.problem()?;
    let d = problem.solve(a.load)?;
    let names: Vec<&str> = cfg.dg.iter().map(|u| u.name.as_str()).collect();
    let at_limit: Vec<Option<&str>> = problem
        .units()
        .iter()
        .zip(&d.p_w)
        .map(|(u, &p)| {
            if p <= u.p_min_w {
                Some("min")
            } else if p >= u.p_max_w {
                Some("max")
            } else {
                None
            }
        })
        .collect();
    if a.json {
        let v = json!({
            "lambda": d.lambda,
            "p": d.p_w,
            "total_cost": d.total_cost,
            "p_load": d.p_load_w,
            "names": names,
            "at_limit": at_limit,
        });
        say!("{v}");
    } else {
        say!(
            "economic dispatch of {} W: λ = {} per W, total cost {}",
            d.p_load_w,
            d.lambda,
            d.total_cost
        );
        for ((name, p), lim) in names.iter().zip(&d.p_w).zip(&at_limit) {
            let note = lim.map_or(String::new(), |l| format!("  (at p_{l})"));
            say!("  {name:>10}  {p:>14.6} W{note}");
        }
    }
    Ok(())
}
