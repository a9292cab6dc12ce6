//! `cascade-fmu demo`: the paper's Cases 1 and 2 and both root loci, with the built-in paper
//! configuration.

use super::Failure;
use cascade_fmu::simulate;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: Args) -> Result<(), Failure> {
    Ok(simulate::demo(&a.out)?)
}
