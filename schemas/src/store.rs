//! What the daemon keeps of a scene in its state directory (bincode), so that after a
//! crash and a restart it resumes where it was.

use serde::{Deserialize, Serialize};

use crate::bus::{CameraIntrinsics, Pose3};
use crate::perception::ObjectInfo;
use crate::plan::PlanReport;
use crate::world::WorldSnapshot;

/// One scene's durable state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneRecord {
    /// [`crate::PROTOCOL_VERSION`] when written.
    pub version: u16,
    /// The scene id.
    pub scene: String,
    /// The model (support) frame from the world frame of the observations.
    pub model_from_world: Pose3,
    /// The latest camera pose, model frame.
    pub model_from_camera: Pose3,
    /// The latest camera's intrinsics.
    pub intrinsics: CameraIntrinsics,
    /// The support's extent (min x, min y, max x, max y), model frame.
    pub extent: [f32; 4],
    /// The objects, model frame, with executed moves applied.
    pub objects: Vec<ObjectInfo>,
    /// The world model.
    pub world: WorldSnapshot,
    /// Plans made.
    pub iteration: u64,
    /// Observations integrated.
    pub observations: u64,
    /// The latest observation integrated.
    pub last_sequence: Option<u64>,
    /// The latest plan.
    pub last_plan: Option<PlanReport>,
    /// The latest executed report's iteration applied (a repeated report is ignored).
    pub executed_iteration: Option<u64>,
}
