//! The daemon: scenes owned by tasks, fed by the bus, kept by the store.

mod actor;
mod args;
mod budget;
mod cores;
mod error;
#[cfg(test)]
mod load_tests;
mod scene;
mod scenes;
mod stats;
#[cfg(test)]
pub(crate) mod tests;

pub(crate) use actor::SceneContext;
pub use actor::now_ms;
pub use args::{DaemonArgs, config_toml};
pub(crate) use cores::Cores;
pub use error::{BadCloudError, CloudSizeError, ExecutedError, Oversize, ParameterError, RequestError};
pub use rummage_engine::scene::{Integrated, ObservationLimits, PlanJob};
pub use scene::{MAX_REPORT_MOVES, Scene};
pub(crate) use scenes::ScenesConfig;
pub use scenes::{Pending, Scenes};
pub(crate) use stats::Stats;
