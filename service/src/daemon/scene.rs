//! One scene as the daemon keeps it: the engine's scene, plus what the protocol adds (the
//! scene id, the plans made, which outcomes of the latest plan are applied) and the
//! conversions to and from the wire. No I/O: the scene actor calls these in mailbox order,
//! the store keeps [`Scene::record`], and a restart restores it.

use std::sync::Arc;
use std::time::{Duration, Instant};

use rummage_engine::scene::{
    Integrated, Mapped, ObjectMove, Observation, ObservationLimits, PlanJob, PlanSettings, SceneError,
    SequenceRule,
};
use rummage_schemas::PROTOCOL_VERSION;
use rummage_schemas::bus::{ExecutedPut, ObservationPut, PlanRequest, SceneSummary};
use rummage_schemas::plan::{PlanReport, PlanTimings, PlanarPose};
use rummage_schemas::store::SceneRecord;

use super::error::{BadCloudError, CloudSizeError, ExecutedError, ParameterError, RequestError};
use crate::math::{Isometry3, Point2, Vector3};
use crate::perception::PerceptionError;
use crate::planner::SearchLimits;
use crate::planner::shelf::{ShelfParams, ShelfPlan, TargetSpec};
use crate::wire::{
    camera_intrinsics, failed_move, failed_move_from_record, failed_move_record, intrinsics, isometry,
    millis, object_box, object_info, observation, plan_report, pose3, voxel_counts, world_from_snapshot,
    world_snapshot,
};

/// One scene.
#[derive(Debug, Clone)]
pub struct Scene {
    id: String,
    engine: rummage_engine::scene::Scene,
    iteration: u64,
    last_plan: Option<PlanReport>,
    executed_iteration: Option<u64>,
    /// The action indices of `executed_iteration`'s plan already applied, sorted.
    executed_actions: Vec<u32>,
    /// When the latest observation was integrated (or the scene restored): an older
    /// sequence number is taken as its source starting over only after a quiet gap.
    last_integrated: Option<Instant>,
}

fn perception_error(e: PerceptionError) -> RequestError {
    match e {
        PerceptionError::TooManyPoints { .. } => RequestError::CloudTooLarge(CloudSizeError::Points(e)),
        PerceptionError::NoSupportPlane { .. } => RequestError::Perception(SceneError::Perception(e)),
        _ => RequestError::BadCloud(BadCloudError::Perception(e)),
    }
}

impl Scene {
    /// A scene with nothing seen yet.
    pub fn new(id: &str) -> Self {
        Self {
            id: id.to_string(),
            engine: rummage_engine::scene::Scene::default(),
            iteration: 0,
            last_plan: None,
            executed_iteration: None,
            executed_actions: Vec::new(),
            last_integrated: None,
        }
    }

    /// The scene id.
    pub fn id(&self) -> &str {
        &self.id
    }

    /// The latest observation integrated.
    pub fn last_sequence(&self) -> Option<u64> {
        self.engine.last_sequence()
    }

    /// The support (model) frame in the observations' world frame, once mapped.
    pub fn world_from_support(&self) -> Option<Isometry3> {
        self.engine.mapped().map(|m| m.model_from_world.inverse())
    }

    /// What it has seen, once it has.
    pub fn mapped(&self) -> Option<&rummage_engine::scene::Mapped> {
        self.engine.mapped()
    }

    /// Plans made.
    pub fn iteration(&self) -> u64 {
        self.iteration
    }

    /// Whether it has seen anything.
    pub fn is_mapped(&self) -> bool {
        self.engine.mapped().is_some()
    }

    /// The daemon's error for what the engine refused.
    fn refused(&self, e: SceneError) -> RequestError {
        match e {
            SceneError::OldSequence { .. } | SceneError::World(_) | SceneError::NoSuchObject(_) => {
                ParameterError::Scene(e).into()
            }
            SceneError::Perception(p) => perception_error(p),
            SceneError::Frame(_) => RequestError::Perception(e),
            SceneError::NotObserved => RequestError::UnknownScene(self.id.clone()),
        }
    }

    /// Integrates one observation (the first one fixes the model frame and bounds).
    ///
    /// Its sequence number must be after the latest, except when the scene has been quiet
    /// for `start_over_after`: then an older number is its source starting over (a robot
    /// restarted with a new sequence, or its clock, a ROS 2 header stamp, stepped back),
    /// and ordering goes on from it, logged as a warning. Within the gap an old number is
    /// refused, so a repeated or late put changes nothing.
    pub fn observe(
        &mut self,
        put: &ObservationPut,
        limits: &ObservationLimits,
        start_over_after: Duration,
    ) -> Result<Integrated, RequestError> {
        // An old sequence number is refused before anything else of the observation.
        let rule = match self.engine.check_sequence(put.sequence) {
            Ok(()) => SequenceRule::After,
            Err(_)
                if self
                    .last_integrated
                    .is_some_and(|t| t.elapsed() >= start_over_after) =>
            {
                tracing::warn!(
                    scene = self.id.as_str(),
                    sequence = put.sequence,
                    latest = self.engine.last_sequence(),
                    "an older sequence number after {} ms without observations: its source started over",
                    start_over_after.as_millis()
                );
                SequenceRule::StartOver
            }
            Err(e) => return Err(self.refused(e)),
        };
        let obs = Observation {
            sequence_rule: rule,
            ..observation(put).map_err(ParameterError::from)?
        };
        let done = self.engine.observe(&obs, limits).map_err(|e| self.refused(e))?;
        self.last_integrated = Some(Instant::now());
        Ok(done)
    }

    /// The job that plans `request` on the current state.
    pub fn plan_job(&self, request: &PlanRequest) -> Result<PlanJob, RequestError> {
        let size = Vector3::from(request.target.size);
        let settings = PlanSettings {
            params: ShelfParams {
                target_size: size,
                target_samples: request.target_samples as usize,
                placement_samples: request.placement_samples as usize,
                seed: request.seed,
                ..ShelfParams::default()
            },
            target: TargetSpec {
                colour: request.target.colour,
                ..TargetSpec::of_size(size)
            },
            density: crate::wire::density_prior(request),
            strategy: crate::wire::strategy(request),
            limits: SearchLimits::default(),
        };
        self.engine.plan_job(settings).map_err(|e| self.refused(e))
    }

    /// Records a finished plan as the next iteration; returns the report and its iteration.
    /// `observed` is the observation the plan request carried, if it carried one (its
    /// perception and mapping times go into the report).
    pub fn commit_plan(
        &mut self,
        plan: &ShelfPlan,
        total_ms: f64,
        observed: Option<&Integrated>,
    ) -> (u64, PlanReport) {
        let timings = PlanTimings {
            perceive: observed.map_or(0.0, |o| millis(o.perceive_time)),
            map: observed.map_or(0.0, |o| millis(o.map_time)),
            sample: millis(plan.sample_time),
            plan: millis(plan.plan_time),
            total: total_ms,
        };
        let report = plan_report(plan, timings);
        self.iteration += 1;
        self.last_plan = Some(report.clone());
        (self.iteration, report)
    }

    /// The reply of a committed plan.
    pub fn plan_reply(&self, iteration: u64, plan: PlanReport) -> rummage_schemas::bus::PlanReply {
        rummage_schemas::bus::PlanReply {
            version: PROTOCOL_VERSION,
            scene: self.id.clone(),
            iteration,
            observation_sequence: self.engine.last_sequence().unwrap_or(0),
            world_from_support: pose3(&self.world_from_support().unwrap_or_else(Isometry3::identity)),
            plan,
        }
    }

    /// Applies what the robot (or a person) did; returns the moves applied.
    ///
    /// Outcomes accumulate per action of the latest plan, idempotent by index: each index is
    /// applied once, so a repeated report changes nothing and the outcomes of one plan may
    /// come in several reports. A repeat of a report for an earlier plan is ignored; new
    /// outcomes for an earlier plan are refused. Manual moves are absolute poses and are
    /// applied whenever they come (a repeat puts the object where it already is).
    pub fn executed(&mut self, put: &ExecutedPut) -> Result<u32, RequestError> {
        if !self.is_mapped() {
            return Err(RequestError::UnknownScene(self.id.clone()));
        }
        let moves_reported = put.outcomes.len() + put.manual.len();
        if moves_reported > MAX_REPORT_MOVES {
            return Err(ParameterError::from(ExecutedError::TooManyMoves(moves_reported)).into());
        }
        let mut moves: Vec<(u32, PlanarPose)> = Vec::new();
        let mut failed = Vec::new();
        let mut applied = if self.executed_iteration == Some(put.iteration) {
            self.executed_actions.clone()
        } else {
            Vec::new()
        };
        let repeat_of_earlier = put.iteration < self.iteration
            && self.executed_iteration == Some(put.iteration)
            && put
                .outcomes
                .iter()
                .all(|o| applied.binary_search(&o.index).is_ok());
        let takes_outcomes = !put.outcomes.is_empty() && !repeat_of_earlier;
        if takes_outcomes {
            let plan = self
                .last_plan
                .as_ref()
                .filter(|_| put.iteration == self.iteration)
                .ok_or(ParameterError::Executed(ExecutedError::NotTheLatestPlan {
                    reported: put.iteration,
                    latest: self.iteration,
                }))?;
            for outcome in &put.outcomes {
                let action = plan
                    .actions
                    .get(outcome.index as usize)
                    .ok_or(ParameterError::Executed(ExecutedError::NoSuchAction {
                        index: outcome.index,
                        actions: plan.actions.len(),
                    }))?;
                let Err(at) = applied.binary_search(&outcome.index) else {
                    continue;
                };
                applied.insert(at, outcome.index);
                match (&outcome.reached, outcome.succeeded) {
                    (Some(reached), _) => moves.push((action.object, reached.clone())),
                    (None, true) => moves.push((action.object, action.to.clone())),
                    (None, false) => {}
                }
                if !outcome.succeeded {
                    failed.extend(failed_move(action, outcome.reached.as_ref()));
                }
            }
        }
        moves.extend(put.manual.iter().map(|m| (m.object, m.to.clone())));
        // Every pose from outside is checked before anything is applied (nothing above has
        // changed the scene yet).
        if let Some(extent) = self.engine.mapped().map(|m| m.extent) {
            let reached = put.outcomes.iter().filter_map(|o| o.reached.as_ref());
            for pose in moves.iter().map(|(_, to)| to).chain(reached) {
                check_reported_pose(pose, extent)?;
            }
        }
        let moves: Vec<ObjectMove> = moves
            .iter()
            .map(|(object, to)| ObjectMove {
                object: *object,
                to: Point2::new(to.position[0], to.position[1]),
                yaw: to.yaw,
            })
            .collect();
        let applied_moves = self
            .engine
            .apply_moves(&moves, failed)
            .map_err(|e| self.refused(e))?;
        if takes_outcomes {
            self.executed_iteration = Some(put.iteration);
            self.executed_actions = applied;
        }
        Ok(applied_moves)
    }

    /// Failed moves remembered (not planned again).
    pub fn failed_moves(&self) -> usize {
        self.engine.mapped().map_or(0, |m| m.failed.len())
    }

    /// The summary a world query returns.
    pub fn summary(&self) -> SceneSummary {
        let (voxels, hidden, objects) = match self.engine.mapped() {
            Some(m) => {
                let c = m.world.counts();
                let all = (c.free() + c.occupied() + c.unknown()).max(1);
                (
                    voxel_counts(&c),
                    c.unknown() as f64 / all as f64,
                    m.objects.iter().map(object_info).collect(),
                )
            }
            None => (voxel_counts(&Default::default()), 1.0, Vec::new()),
        };
        SceneSummary {
            scene: self.id.clone(),
            iteration: self.iteration,
            last_sequence: self.engine.last_sequence(),
            observations: self.engine.observations(),
            voxels,
            hidden_fraction: hidden,
            objects,
            last_plan: self.last_plan.clone(),
        }
    }

    /// The world model's snapshot, if any.
    pub fn snapshot(&self) -> Option<rummage_schemas::world::WorldSnapshot> {
        self.engine.mapped().map(|m| world_snapshot(&m.world))
    }

    /// Its durable form (`None` until it has seen something).
    pub fn record(&self) -> Option<SceneRecord> {
        let m = self.engine.mapped()?;
        Some(SceneRecord {
            version: PROTOCOL_VERSION,
            scene: self.id.clone(),
            model_from_world: pose3(&m.model_from_world),
            model_from_camera: pose3(&m.model_from_camera),
            intrinsics: camera_intrinsics(&m.intrinsics),
            extent: [m.extent.0.x, m.extent.0.y, m.extent.1.x, m.extent.1.y],
            objects: m.objects.iter().map(object_info).collect(),
            world: world_snapshot(&m.world),
            iteration: self.iteration,
            observations: self.engine.observations(),
            last_sequence: self.engine.last_sequence(),
            last_plan: self.last_plan.clone(),
            executed_iteration: self.executed_iteration,
            failed_moves: m.failed.iter().map(failed_move_record).collect(),
            executed_actions: self.executed_actions.clone(),
        })
    }

    /// The scene a record holds.
    pub fn from_record(record: &SceneRecord) -> Result<Self, String> {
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
        Ok(Self {
            id: record.scene.clone(),
            engine: rummage_engine::scene::Scene::from_parts(
                Some(mapped),
                record.observations,
                record.last_sequence,
            ),
            iteration: record.iteration,
            last_plan: record.last_plan.clone(),
            executed_iteration: record.executed_iteration,
            executed_actions: record.executed_actions.clone(),
            last_integrated: Some(Instant::now()),
        })
    }
}

/// The most outcomes and manual moves one executed report may hold (a plan has a few
/// actions; a person moves a few objects).
pub const MAX_REPORT_MOVES: usize = 1024;

/// How far outside the support's extent a reported pose may lie, metres.
pub const REPORTED_POSE_MARGIN: f32 = 0.25;

/// A pose an executed report gives (where an object went, or was left): finite, and on the
/// support's extent grown by [`REPORTED_POSE_MARGIN`].
fn check_reported_pose(
    pose: &rummage_schemas::plan::PlanarPose,
    extent: (Point2, Point2),
) -> Result<(), RequestError> {
    let [x, y, z] = pose.position;
    let finite = [x, y, z, pose.yaw].iter().all(|v| v.is_finite());
    let m = REPORTED_POSE_MARGIN;
    let (lo, hi) = extent;
    if !finite || x < lo.x - m || x > hi.x + m || y < lo.y - m || y > hi.y + m || z.abs() > m {
        return Err(ParameterError::from(ExecutedError::ReportedPose {
            position: pose.position,
            yaw: pose.yaw,
            margin: m,
            support: [lo.x, hi.x, lo.y, hi.y],
        })
        .into());
    }
    Ok(())
}
