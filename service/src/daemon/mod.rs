//! The daemon: scenes owned by tasks, fed by the bus, kept by the store.

mod actor;
mod args;
mod error;
mod params;
mod run;
mod scene;
mod scenes;
mod stats;
#[cfg(test)]
mod tests;

pub use actor::now_ms;
pub use args::{DaemonArgs, config_toml};
pub use error::RequestError;
pub use params::{MAX_HORIZON, check_plan};
pub use rummage_engine::scene::{Integrated, ObservationLimits, PlanJob};
pub use run::{DaemonError, default_state_dir, run};
pub use scene::Scene;
pub use scenes::{Pending, Scenes};
