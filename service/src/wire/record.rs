//! A scene's durable record and its plan replies, from and to the engine's scene: the
//! conversions the daemon's scene needs to be stored, restored and answered with.

use std::sync::Arc;

use rummage_engine::scene::{Mapped, Scene as EngineScene};
use rummage_schemas::PROTOCOL_VERSION;
use rummage_schemas::bus::PlanReply;
use rummage_schemas::plan::PlanReport;
use rummage_schemas::store::SceneRecord;

use super::perception::object_info;
use super::plan::{failed_move_from_record, failed_move_record};
use super::scene::{camera_intrinsics, intrinsics, isometry, object_box, pose3};
use super::world::{world_from_snapshot, world_snapshot};
use crate::math::{Isometry3, Point2};

/// What the protocol adds to the engine's scene and a record keeps: the plans made and
/// which outcomes of the latest one are applied.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Progress {
    /// Plans made.
    pub iteration: u64,
    /// The latest plan.
    pub last_plan: Option<PlanReport>,
    /// The latest iteration an executed report applied outcomes of.
    pub executed_iteration: Option<u64>,
    /// The action indices of `executed_iteration`'s plan already applied, sorted.
    pub executed_actions: Vec<u32>,
}

/// The durable form of scene `id` (`None` until it has seen something).
pub fn scene_record(id: &str, engine: &EngineScene, progress: &Progress) -> Option<SceneRecord> {
    let m = engine.mapped()?;
    Some(SceneRecord {
        version: PROTOCOL_VERSION,
        scene: id.to_string(),
        model_from_world: pose3(&m.model_from_world),
        model_from_camera: pose3(&m.model_from_camera),
        intrinsics: camera_intrinsics(&m.intrinsics),
        extent: [m.extent.0.x, m.extent.0.y, m.extent.1.x, m.extent.1.y],
        objects: m.objects.iter().map(object_info).collect(),
        world: world_snapshot(&m.world),
        iteration: progress.iteration,
        observations: engine.observations(),
        last_sequence: engine.last_sequence(),
        last_plan: progress.last_plan.clone(),
        executed_iteration: progress.executed_iteration,
        failed_moves: m.failed.iter().map(failed_move_record).collect(),
        executed_actions: progress.executed_actions.clone(),
    })
}

/// The engine's scene and the progress a record holds, or what of it is invalid.
pub fn scene_from_record(record: &SceneRecord) -> Result<(EngineScene, Progress), String> {
    let bad = |what: &str| format!("scene {:?}: stored {what} is invalid", record.scene);
    let world = world_from_snapshot(&record.world).map_err(|e| format!("{}: {e}", bad("world")))?;
    let [x0, y0, x1, y1] = record.extent;
    let mapped = Mapped {
        model_from_world: isometry(&record.model_from_world).ok_or_else(|| bad("frame"))?,
        model_from_camera: isometry(&record.model_from_camera).ok_or_else(|| bad("camera pose"))?,
        intrinsics: intrinsics(&record.intrinsics).ok_or_else(|| bad("intrinsics"))?,
        extent: (Point2::new(x0, y0), Point2::new(x1, y1)),
        objects: record.objects.iter().map(object_box).collect(),
        world: Arc::new(world),
        failed: record
            .failed_moves
            .iter()
            .map(|f| failed_move_from_record(f).ok_or_else(|| bad("failed move")))
            .collect::<Result<_, _>>()?,
    };
    let engine = EngineScene::from_parts(Some(mapped), record.observations, record.last_sequence);
    let progress = Progress {
        iteration: record.iteration,
        last_plan: record.last_plan.clone(),
        executed_iteration: record.executed_iteration,
        executed_actions: record.executed_actions.clone(),
    };
    Ok((engine, progress))
}

/// The reply of scene `id`'s plan `iteration`: the plan, the observation it was made on and
/// the support frame its poses are in.
pub fn plan_reply(id: &str, engine: &EngineScene, iteration: u64, plan: PlanReport) -> PlanReply {
    let world_from_support = engine
        .mapped()
        .map_or_else(Isometry3::identity, Mapped::world_from_support);
    PlanReply {
        version: PROTOCOL_VERSION,
        scene: id.to_string(),
        iteration,
        observation_sequence: engine.last_sequence().unwrap_or(0),
        world_from_support: pose3(&world_from_support),
        plan,
    }
}
