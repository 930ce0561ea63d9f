//! What the daemon keeps of a scene in its state directory (bincode), so that after a
//! crash and a restart it resumes where it was.

use serde::{Deserialize, Serialize};

use crate::bus::{CameraIntrinsics, Pose3};
use crate::perception::ObjectInfo;
use crate::plan::{
    Arm, BoxPose, MoveKind, PlanReport, PlanStatus, PlanTimings, PlanarPose, PlannedAction, SampleCounts,
};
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
    /// The latest iteration an executed report applied outcomes of.
    pub executed_iteration: Option<u64>,
    /// Moves that failed in this scene, oldest first: not planned again.
    pub failed_moves: Vec<FailedMoveRecord>,
    /// The action indices of `executed_iteration`'s plan whose outcomes are applied, sorted
    /// (an outcome for one of them again is ignored).
    pub executed_actions: Vec<u32>,
}

/// A move that failed: a pick-and-place the robot reported failed, or a push that stopped
/// short.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailedMoveRecord {
    /// Pick-and-place or push.
    pub kind: MoveKind,
    /// The object's footprint size (along its yaw, across), metres.
    pub size: [f32; 2],
    /// Where the object stood when the move stopped.
    pub from: PlanarPose,
    /// Where the move was to take it.
    pub to: PlanarPose,
}

/// [`SceneRecord`] as written before a move's arm and a failed move's kind were enums
/// (read back, never written).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneRecordV3 {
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
    /// [`SceneRecord::last_plan`], its arms as names.
    pub last_plan: Option<PlanReportV2>,
    /// [`SceneRecord::executed_iteration`].
    pub executed_iteration: Option<u64>,
    /// [`SceneRecord::failed_moves`], their kinds as names.
    pub failed_moves: Vec<FailedMoveRecordV1>,
    /// [`SceneRecord::executed_actions`].
    pub executed_actions: Vec<u32>,
}

impl SceneRecordV3 {
    /// The record in the current layout; `None` if a failed move's kind is none of the
    /// current ones (a plan with an unknown arm is dropped, as the oldest layouts' are).
    pub fn into_current(self) -> Option<SceneRecord> {
        let failed_moves = self
            .failed_moves
            .into_iter()
            .map(|f| {
                Some(FailedMoveRecord {
                    kind: MoveKind::from_name(&f.kind)?,
                    size: f.size,
                    from: f.from,
                    to: f.to,
                })
            })
            .collect::<Option<Vec<_>>>()?;
        Some(SceneRecord {
            version: self.version,
            scene: self.scene,
            model_from_world: self.model_from_world,
            model_from_camera: self.model_from_camera,
            intrinsics: self.intrinsics,
            extent: self.extent,
            objects: self.objects,
            world: self.world,
            iteration: self.iteration,
            observations: self.observations,
            last_sequence: self.last_sequence,
            last_plan: self.last_plan.and_then(PlanReportV2::into_current),
            executed_iteration: self.executed_iteration,
            failed_moves,
            executed_actions: self.executed_actions,
        })
    }
}

/// [`FailedMoveRecord`] as [`SceneRecordV3`] and older kept it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailedMoveRecordV1 {
    /// [`MoveKind::as_str`] of the kind.
    pub kind: String,
    /// [`FailedMoveRecord::size`].
    pub size: [f32; 2],
    /// [`FailedMoveRecord::from`].
    pub from: PlanarPose,
    /// [`FailedMoveRecord::to`].
    pub to: PlanarPose,
}

/// [`PlanReport`] as [`SceneRecordV3`] kept it: status and kinds enums, arms names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanReportV2 {
    /// [`PlanReport::status`].
    pub status: PlanStatus,
    /// [`PlanReport::target_object`].
    pub target_object: Option<u32>,
    /// [`PlanReport::actions`].
    pub actions: Vec<PlannedActionV2>,
    /// [`PlanReport::info_gain`].
    pub info_gain: f64,
    /// [`PlanReport::horizon_used`].
    pub horizon_used: usize,
    /// [`PlanReport::samples`].
    pub samples: SampleCounts,
    /// [`PlanReport::moves_considered`].
    pub moves_considered: usize,
    /// [`PlanReport::timings_ms`].
    pub timings_ms: PlanTimings,
}

/// [`PlannedAction`] as [`PlanReportV2`] kept it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannedActionV2 {
    /// [`PlannedAction::object`].
    pub object: u32,
    /// [`PlannedAction::kind`].
    pub kind: MoveKind,
    /// [`PlannedAction::shape`].
    pub shape: BoxPose,
    /// [`PlannedAction::from`].
    pub from: PlanarPose,
    /// [`PlannedAction::to`].
    pub to: PlanarPose,
    /// [`Arm::as_str`] of the arm.
    pub arm: String,
    /// [`PlannedAction::waypoints`].
    pub waypoints: Vec<[f32; 3]>,
    /// [`PlannedAction::gain`].
    pub gain: f64,
}

impl PlanReportV2 {
    /// The plan in the current layout; `None` if an arm is none of the current ones.
    pub fn into_current(self) -> Option<PlanReport> {
        let actions = self
            .actions
            .into_iter()
            .map(|a| {
                Some(PlannedAction {
                    object: a.object,
                    kind: a.kind,
                    shape: a.shape,
                    from: a.from,
                    to: a.to,
                    arm: Arm::from_name(&a.arm)?,
                    waypoints: a.waypoints,
                    gain: a.gain,
                })
            })
            .collect::<Option<Vec<_>>>()?;
        Some(PlanReport {
            status: self.status,
            target_object: self.target_object,
            actions,
            info_gain: self.info_gain,
            horizon_used: self.horizon_used,
            samples: self.samples,
            moves_considered: self.moves_considered,
            timings_ms: self.timings_ms,
        })
    }
}

/// [`SceneRecord`] as written before outcomes were kept per action (read back, never
/// written): a report for `executed_iteration` had applied all of its outcomes at once.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneRecordV2 {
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
    /// [`SceneRecord::last_plan`], with its status and kinds as names.
    pub last_plan: Option<PlanReportV1>,
    /// [`SceneRecord::executed_iteration`].
    pub executed_iteration: Option<u64>,
    /// [`SceneRecord::failed_moves`].
    pub failed_moves: Vec<FailedMoveRecordV1>,
}

impl From<SceneRecordV2> for SceneRecordV3 {
    fn from(r: SceneRecordV2) -> Self {
        // The old rule applied a report's outcomes all at once: every action of the plan
        // reported on counts as applied.
        let executed_actions = match (&r.last_plan, r.executed_iteration) {
            (Some(plan), Some(done)) if done == r.iteration => (0..plan.actions.len() as u32).collect(),
            _ => Vec::new(),
        };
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
            last_plan: r.last_plan.and_then(PlanReportV1::into_v2),
            executed_iteration: r.executed_iteration,
            failed_moves: r.failed_moves,
            executed_actions,
        }
    }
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
    /// [`SceneRecord::last_plan`], with its status and kinds as names.
    pub last_plan: Option<PlanReportV1>,
    /// [`SceneRecord::executed_iteration`].
    pub executed_iteration: Option<u64>,
}

impl From<SceneRecordV1> for SceneRecordV2 {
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

/// [`PlanReport`] as records kept it before its status and kinds were enums (read back,
/// never written).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanReportV1 {
    /// [`PlanStatus::as_str`] of the status.
    pub status: String,
    /// [`PlanReport::target_object`].
    pub target_object: Option<u32>,
    /// [`PlanReport::actions`].
    pub actions: Vec<PlannedActionV1>,
    /// [`PlanReport::info_gain`].
    pub info_gain: f64,
    /// [`PlanReport::horizon_used`].
    pub horizon_used: usize,
    /// [`PlanReport::samples`].
    pub samples: SampleCounts,
    /// [`PlanReport::moves_considered`].
    pub moves_considered: usize,
    /// [`PlanReport::timings_ms`].
    pub timings_ms: PlanTimings,
}

/// [`PlannedAction`] as [`PlanReportV1`] kept it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannedActionV1 {
    /// [`PlannedAction::object`].
    pub object: u32,
    /// [`MoveKind::as_str`] of the kind.
    pub kind: String,
    /// [`PlannedAction::shape`].
    pub shape: BoxPose,
    /// [`PlannedAction::from`].
    pub from: PlanarPose,
    /// [`PlannedAction::to`].
    pub to: PlanarPose,
    /// [`PlannedAction::arm`].
    pub arm: String,
    /// [`PlannedAction::waypoints`].
    pub waypoints: Vec<[f32; 3]>,
    /// [`PlannedAction::gain`].
    pub gain: f64,
}

impl PlanReportV1 {
    /// The plan in [`PlanReportV2`]'s layout; `None` if a name is none of the current ones.
    pub fn into_v2(self) -> Option<PlanReportV2> {
        let actions = self
            .actions
            .into_iter()
            .map(|a| {
                Some(PlannedActionV2 {
                    object: a.object,
                    kind: MoveKind::from_name(&a.kind)?,
                    shape: a.shape,
                    from: a.from,
                    to: a.to,
                    arm: a.arm,
                    waypoints: a.waypoints,
                    gain: a.gain,
                })
            })
            .collect::<Option<Vec<_>>>()?;
        Some(PlanReportV2 {
            status: PlanStatus::from_name(&self.status)?,
            target_object: self.target_object,
            actions,
            info_gain: self.info_gain,
            horizon_used: self.horizon_used,
            samples: self.samples,
            moves_considered: self.moves_considered,
            timings_ms: self.timings_ms,
        })
    }
}
