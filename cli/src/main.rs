//! `cascade-fmu`: the command line of the project (`docs/design.md` §8). Each subcommand is a
//! module of [`commands`]: its arguments and what it runs.
//!
//! Exit status 0 on success; otherwise non-zero with a one-line cause on stderr.

#![forbid(unsafe_code)]

use clap::Parser;
use std::process::ExitCode;

mod commands;

use commands::{Command, Failure};

#[derive(Parser)]
#[command(
    name = "cascade-fmu",
    version,
    about = "Optimal decentralised economic sharing for cascaded DG inverters: design, FMUs, simulation"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) if !e.use_stderr() => {
            // --help and --version
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            let text = e.to_string();
            let first = text.lines().next().unwrap_or("bad arguments");
            eprintln!("{first} (see cascade-fmu --help)");
            return ExitCode::from(2);
        }
    };
    match cli.command.run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure(msg)) => {
            eprintln!("error: {}", msg.replace('\n', " "));
            ExitCode::FAILURE
        }
    }
}
