//! The engine's front door: one scene's clouds into its world model, the moves a robot
//! made, and the plan of what to move next. The daemon, the simulator, the studies and
//! `plan-offline` all observe and plan through it.

mod error;
mod job;
mod observe;
mod state;
#[cfg(test)]
mod tests;

pub use error::SceneError;
pub use job::{PlanJob, PlanSettings};
pub use observe::{Integrated, Observation, ObservationLimits, SequenceRule};
pub use state::{MAX_FAILED_MOVES, Mapped, ObjectMove, Scene};
