//! `cascade-fmu build`: both FMUs, `system.json` and `microgrid.ssp` for a configuration, with
//! the binaries of the platforms chosen by `--platforms` (`cascade_package::platforms`).

use super::{load_config, Failure};
use cascade_fmu::say;
use cascade_package::{fmu, platforms};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long)]
    config: PathBuf,
    #[arg(long)]
    out: PathBuf,
    /// Comma-separated platforms whose binaries each FMU carries: linux64, win64,
    /// aarch64-linux (or their target triples), or all. Each must have its toolchain (an
    /// error says what to install). Default: every platform whose toolchain is found, with a
    /// note on stderr for each one left out.
    #[arg(long)]
    platforms: Option<String>,
}

pub fn run(a: Args) -> Result<(), Failure> {
    let cfg = load_config(&a.config)?;
    let plans = match &a.platforms {
        Some(list) => platforms::plan_all(&platforms::parse_list(list)?)?,
        None => {
            let (plans, skipped) = platforms::plan_available();
            for s in skipped {
                eprintln!("cascade-fmu build: left out: {s}");
            }
            plans
        }
    };
    for p in &plans {
        if let Some(n) = &p.note {
            eprintln!("cascade-fmu build: note: {n}");
        }
    }
    let written = fmu::build_for(&cfg, &a.out, &plans, &mut |line| {
        eprintln!("cascade-fmu build: {line}")
    })?;
    for p in written {
        say!("{}", p.display());
    }
    Ok(())
}
