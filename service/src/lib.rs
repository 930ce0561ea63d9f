//! Rummage's engine and service.
//!
//! The engine layers (`perception`, `world` and `planner`) do no I/O and know nothing of
//! Zenoh or tokio; `study` runs seeded experiments on the engine; `cli` holds the
//! `rummage` command line, whose binary only parses arguments and calls [`cli::run`].

pub mod bus;
pub mod cli;
pub mod daemon;
mod logging;
pub mod math;
pub mod perception;
pub mod picture;
pub mod planner;
pub mod sim;
pub mod store;
pub mod study;
#[cfg(test)]
pub(crate) mod testing;
pub mod wire;
pub mod world;

pub use logging::log_colour;
