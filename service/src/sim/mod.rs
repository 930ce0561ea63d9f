//! The simulated shelf and robot: a true scene, a camera that renders it, and a robot
//! that executes planned moves on it; driven through the daemon like any robot.

mod backend;
mod camera;
mod episode;
mod robot;
mod shelf;
#[cfg(test)]
mod tests;

pub use backend::BusPlanner;
pub(crate) use backend::InProcessPlanner;
pub use camera::Rendered;
#[cfg(test)]
pub(crate) use camera::SAW_SHELF;
pub use camera::SimCamera;
pub(crate) use episode::workspace;
pub use episode::{Episode, EpisodeConfig, EpisodeEnd, IterationLog, PlanBackend};
pub use episode::{hidden_scene, observation};
#[cfg(test)]
pub(crate) use robot::execute;
#[cfg(test)]
pub(crate) use shelf::GAP;
pub use shelf::{SceneSpec, ShelfSize, SimObject, SimShelf, Solid};
