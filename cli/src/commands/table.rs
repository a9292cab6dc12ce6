//! `cascade-fmu table`: the dispatch table `g_i(I)` the controllers evaluate, as JSON.

use super::{load_config, Failure};
use cascade_fmu::say;
use design::DispatchTable;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long)]
    config: PathBuf,
    /// Write to this file instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<(), Failure> {
    let cfg = load_config(&a.config)?;
    let t: DispatchTable = cfg.table()?;
    let text = t.to_json();
    match &a.out {
        Some(p) => std::fs::write(p, text + "\n")
            .map_err(|e| Failure(format!("cannot write {}: {e}", p.display())))?,
        None => say!("{text}"),
    }
    Ok(())
}
