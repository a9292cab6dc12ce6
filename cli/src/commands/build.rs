//! `cascade-fmu build`: both FMUs, `system.json` and `microgrid.ssp` for a configuration.

use super::{load_config, Failure};
use cascade_fmu::say;
use cascade_package::fmu;

pub use super::ConfigAndOut as Args;

pub fn run(a: Args) -> Result<(), Failure> {
    let cfg = load_config(&a.config)?;
    for p in fmu::build_all(&cfg, &a.out)? {
        say!("{}", p.display());
    }
    Ok(())
}
