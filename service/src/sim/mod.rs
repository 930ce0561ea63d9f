//! The simulated shelf and robot: a true scene, a camera that renders it, and a robot
//! that executes planned moves on it; driven through the daemon like any robot.

mod backend;
mod camera;
mod episode;
mod robot;
mod shelf;
#[cfg(test)]
mod tests;

pub use backend::{BusPlanner, InProcessPlanner};
pub use camera::{Rendered, SAW_NOTHING, SAW_SHELF, SimCamera};
pub use episode::{
    Episode, EpisodeConfig, EpisodeEnd, IterationLog, PlanBackend, RECOGNISABLE_PIXELS, hidden_scene,
    workspace,
};
pub use robot::{Executed, execute};
pub use shelf::{Blocker, GAP, SceneSpec, ShelfSize, SimObject, SimShelf, Solid, WALL};
