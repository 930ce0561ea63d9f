//! The persistent world model (paper V-A Planning a): free, occupied and unknown voxels of
//! one scene, kept across observations and moves.

mod bricks;
mod columns;
mod depth_tiles;
mod depth_view;
mod error;
mod integrate;
mod mapping;
mod model;
mod octomap;
mod pcd;
mod reference;
mod region;
mod silhouettes;
mod snapshot;
mod state;
mod visibility;

pub use bricks::{BRICK, BRICK_VOXELS};
pub use columns::ColumnStates;
pub use error::WorldError;
pub use integrate::{Changes, SensorModel, integrate, integrate_tiles, traverse};
pub use mapping::{MapError, SceneFrame, frame_of, map_clouds, scene_frame};
pub use model::{MAX_VOXELS, VoxelKey, WorldModel};
pub use octomap::{OctomapCounts, OctomapError, read_octomap_counts, write_octomap};
pub use pcd::write_voxel_pcd;
pub(crate) use reference::same_pose;
pub use reference::{DepthReference, TileMask};
pub use region::UprightBox;
pub use silhouettes::Silhouettes;
pub use snapshot::WorldParts;
pub use state::{StateCounts, VoxelState};
pub use visibility::VisibilityMap;

#[cfg(test)]
mod tests;
