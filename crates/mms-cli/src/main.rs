//! `mms-cli`: Monte-Carlo sweeps, single runs with trajectories and the paper's figures,
//! scenario validation. Parsing is in [`cli`], each subcommand in its module; the
//! simulation itself is the library's (mms-scenario, mms-experiment, mms-core).

mod cli;
mod exit_codes;
mod grid_cmd;
mod heatmap;
mod load;
mod output;
mod plot;
mod simulate;
mod sweep_cmd;
mod table;
mod validate;

use anyhow::Result;
use clap::Parser;
use cli::{Cli, Command};
use exit_codes::ExitCode;

fn run(cli: &Cli) -> Result<ExitCode> {
    if !matches!(cli.command, Command::Validate(_)) {
        // The kernels' instruction set: a bad MMS_ISA is bad input before anything runs.
        mms_core::Isa::from_env().map_err(|e| exit_codes::BadInput(e.to_string()))?;
    }
    match &cli.command {
        Command::Sweep(args) => sweep_cmd::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Validate(args) => validate::run(args),
    }
}

fn main() -> std::process::ExitCode {
    // Bad flags: clap prints one message and exits with 2; --help and --version exit 0.
    let cli = Cli::parse();
    match run(&cli) {
        Ok(code) => code.into(),
        Err(error) => {
            eprintln!("mms-cli: error: {error:#}");
            ExitCode::of(&error).into()
        }
    }
}
