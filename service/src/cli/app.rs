//! Dispatch of a parsed `rummage` command line.

use std::io::Write;

use super::args::{Cli, Command};
use super::error::CliError;
use super::{demo, grid_study, map, online, perceive, plan_offline, sim_study};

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
        Command::Observe(args) => online::observe(&cli.bus, args, out),
        Command::Plan(args) => online::plan(&cli.bus, args, out),
        Command::World(args) => online::world(&cli.bus, args, out),
        Command::Report(args) => online::report(&cli.bus, args, out),
        Command::Watch(args) => online::watch(&cli.bus, args, out),
        Command::Status(args) => online::status(&cli.bus, args, out),
        Command::Reset(args) => online::reset(&cli.bus, args, out),
        Command::Demo(args) => demo::run(&cli.bus, args, out),
        Command::SimStudy(args) => sim_study::run(args, out),
    }
}
