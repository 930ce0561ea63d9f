//! Rummage's engine: clouds into a world model of free, occupied and unknown voxels, and
//! the moves that reveal the most of what it hides.
//!
//! `perception` turns a camera cloud into a support frame and object boxes, `world` keeps
//! the voxels, `planner` searches the moves; `scene` is the one front door that observes,
//! applies moves and plans. The engine does no I/O and knows nothing of Zenoh, tokio or serde:
//! the service converts its wire types at the boundary.

pub mod math;
mod parallel;
pub mod perception;
pub mod planner;
pub mod scene;
pub mod seed;
#[cfg(any(test, feature = "testing"))]
pub mod testing;
pub mod world;

pub use parallel::with_threads_awake;
