//! The daemon: scenes owned by tasks, fed by the bus, kept by the store.

mod actor;
mod args;
mod arrivals;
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
pub(crate) use actor::now_ms;
pub use args::{DaemonArgs, config_toml};
pub(crate) use arrivals::{PutKind, PutsAhead};
pub(crate) use cores::Cores;
#[cfg(test)]
pub(crate) use error::ExecutedError;
pub use error::{CloudSizeError, Oversize, ParameterError, RequestError};
pub use rummage_engine::scene::{Integrated, ObservationLimits, PlanJob};
pub use scene::Scene;
pub(crate) use scenes::ScenesConfig;
pub(crate) use scenes::{Pending, Scenes};
pub(crate) use stats::Stats;
