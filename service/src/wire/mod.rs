//! The boundary between engine types and wire types: conversions only.

mod cloud;
mod observation;
mod perception;
mod plan;
mod plan_request;
mod scene;
#[cfg(test)]
mod tests;
mod world;

pub use cloud::raw_cloud;
pub use observation::{ObservationError, observation};
pub use perception::{millis, object_info, perception_report, timings};
pub use plan::{
    engine_kind, failed_move, failed_move_from_record, failed_move_record, plan_report, plan_status,
    planned_action, wire_kind,
};
pub use plan_request::{
    MAX_DEADLINE_MS, MAX_HIDDEN_DENSITY_PER_M, MAX_HORIZON, MAX_PLACEMENT_SAMPLES, MAX_TARGET_SAMPLES,
    PlanRequestError, check_plan, density_prior, engine_density, engine_strategy, strategy,
};
pub use scene::{camera_intrinsics, intrinsics, isometry, object_box, pose3};
pub use world::{voxel_counts, world_from_snapshot, world_snapshot};
