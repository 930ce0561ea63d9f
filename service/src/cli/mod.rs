//! The `rummage` command line, kept out of the binary so tests drive the same code.

mod app;
mod args;
mod config;
mod demo;
mod demo_pictures;
mod error;
mod grid_study;
mod map;
mod online;
mod online_args;
mod perceive;
mod plan_offline;
mod progress;
mod report;
mod sim_args;
mod sim_study;

pub use app::run;
pub use args::Cli;
pub use error::CliError;
