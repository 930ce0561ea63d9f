//! The boundary between engine types and wire types: conversions only.

mod cloud;
mod observation;
mod perception;
mod plan;
mod plan_request;
mod record;
mod scene;
#[cfg(test)]
mod tests;
mod world;

pub use cloud::raw_cloud;
pub(crate) use observation::{ObservationError, observation};
pub(crate) use perception::{millis, object_info, perception_report};
pub(crate) use plan::{failed_move, plan_report};
pub(crate) use plan_request::{
    MAX_HIDDEN_DENSITY_PER_M, PlanRequestError, check_plan, engine_density, engine_strategy, strategy,
};
pub(crate) use record::{Progress, plan_reply, scene_from_record, scene_record};
pub(crate) use scene::{camera_intrinsics, isometry, pose3};
pub(crate) use world::{voxel_counts, world_snapshot};
