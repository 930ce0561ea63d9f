//! Dispatch of a parsed `rummage` command line.

use std::io::Write;

use super::args::{Cli, Command};
use super::error::CliError;
use super::{grid_study, map, perceive, plan_offline};

/// Runs one `rummage` command, writing its report to standard output.
pub fn run(cli: &Cli) -> Result<(), CliError> {
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    run_to(cli, &mut out)?;
    out.flush()?;
    Ok(())
}

/// Runs one `rummage` command, writing its report to `out`.
pub fn run_to(cli: &Cli, out: &mut dyn Write) -> Result<(), CliError> {
    match &cli.command {
        Command::GridStudy(args) => grid_study::run(args, out),
        Command::Perceive(args) => perceive::run(args, out),
        Command::Map(args) => map::run(args, out),
        Command::PlanOffline(args) => plan_offline::run(args, out),
    }
}
