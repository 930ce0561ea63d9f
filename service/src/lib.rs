//! Rummage's service: `rummaged` (daemon, bus, store), the `rummage` command line, the
//! simulator and the studies, around the engine (`rummage-engine`).
//!
//! `wire` converts between the wire types of `rummage-schemas` and the engine's; `daemon`
//! holds the scenes and answers requests; `bus` is the only code that touches Zenoh and
//! hands requests to the daemon; `rummaged` is the composition root above both that runs
//! the service ([`rummaged::run`]); `cli` holds the `rummage` command line, whose binary
//! only parses arguments and calls [`cli::run`].

pub(crate) mod bus;
pub mod cli;
pub(crate) mod controller;
pub mod daemon;
mod logging;
pub(crate) mod picture;
pub mod rummaged;
pub mod sim;
pub mod store;
pub mod study;
pub(crate) mod viz;
pub mod wire;

pub use logging::log_colour;
pub use rummage_engine::{math, perception, planner, world};
