//! `cascade-fmu replay`: one DG's law over a measurement sequence, into a CSV file.

use super::{load_config, Failure};
use cascade_fmu::replay;
use cascade_package::fmu;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long)]
    config: PathBuf,
    /// DG position in the string, 1-based.
    #[arg(long)]
    dg: usize,
    #[arg(long)]
    input: PathBuf,
    #[arg(long)]
    out: PathBuf,
    /// Proportional sharing instead of the optimal scheme.
    #[arg(long)]
    proportional: bool,
}

pub fn run(a: Args) -> Result<(), Failure> {
    let cfg = load_config(&a.config)?;
    let text = std::fs::read_to_string(&a.input)
        .map_err(|e| Failure(format!("cannot read {}: {e}", a.input.display())))?;
    let csv = replay::replay(&cfg, a.dg, a.proportional, &text)?;
    fmu::write_atomically(&a.out, csv.as_bytes())?;
    Ok(())
}
