//! What the daemon keeps of a scene in its state directory (bincode), so that after a
//! crash and a restart it resumes where it was.

use serde::{Deserialize, Serialize};

use crate::bus::{CameraIntrinsics, Pose3};
use crate::perception::ObjectInfo;
use crate::plan::{PlanReport, PlanarPose};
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
    /// Moves that failed in this scene, oldest first: not planned again.
    pub failed_moves: Vec<FailedMoveRecord>,
}

/// A move that failed: a pick-and-place the robot reported failed, or a push that stopped
/// short.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailedMoveRecord {
    /// `pick_and_place` or `push`.
    pub kind: String,
    /// The object's footprint size (along its yaw, across), metres.
    pub size: [f32; 2],
    /// Where the object stood when the move stopped.
    pub from: PlanarPose,
    /// Where the move was to take it.
    pub to: PlanarPose,
}

/// [`SceneRecord`] as written before failed moves were kept (read back, never written).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneRecordV1 {
    /// [`SceneRecord::version`].
    pub version: u16,
    /// [`SceneRecord::scene`].
    pub scene: String,
    /// [`SceneRecord::model_from_world`].
    pub model_from_world: Pose3,
    /// [`SceneRecord::model_from_camera`].
    pub model_from_camera: Pose3,
    /// [`SceneRecord::intrinsics`].
    pub intrinsics: CameraIntrinsics,
    /// [`SceneRecord::extent`].
    pub extent: [f32; 4],
    /// [`SceneRecord::objects`].
    pub objects: Vec<ObjectInfo>,
    /// [`SceneRecord::world`].
    pub world: WorldSnapshot,
    /// [`SceneRecord::iteration`].
    pub iteration: u64,
    /// [`SceneRecord::observations`].
    pub observations: u64,
    /// [`SceneRecord::last_sequence`].
    pub last_sequence: Option<u64>,
    /// [`SceneRecord::last_plan`].
    pub last_plan: Option<PlanReport>,
    /// [`SceneRecord::executed_iteration`].
    pub executed_iteration: Option<u64>,
}

impl From<SceneRecordV1> for SceneRecord {
    fn from(r: SceneRecordV1) -> Self {
        Self {
            version: r.version,
            scene: r.scene,
            model_from_world: r.model_from_world,
            model_from_camera: r.model_from_camera,
            intrinsics: r.intrinsics,
            extent: r.extent,
            objects: r.objects,
            world: r.world,
            iteration: r.iteration,
            observations: r.observations,
            last_sequence: r.last_sequence,
            last_plan: r.last_plan,
            executed_iteration: r.executed_iteration,
            failed_moves: Vec::new(),
        }
    }
}
