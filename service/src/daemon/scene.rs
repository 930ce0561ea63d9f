//! One scene as the daemon keeps it: the engine's scene, plus what the protocol adds (the
//! scene id, the plans made, which outcomes of the latest plan are applied), behind the
//! requests' rules (sequence numbers, executed reports by index). No I/O: the scene actor
//! calls these in mailbox order, the store keeps [`Scene::record`] (built in
//! `wire/record.rs`, like the plan reply), and a restart restores it.

use std::time::{Duration, Instant};

use rummage_engine::scene::{
    Integrated, ObjectMove, Observation, ObservationLimits, PlanJob, PlanSettings, SceneError, SequenceRule,
};
use rummage_schemas::bus::{ExecutedPut, ObservationPut, PlanRequest, SceneSummary};
use rummage_schemas::plan::{PlanReport, PlanTimings, PlanarPose};
use rummage_schemas::store::SceneRecord;

use super::error::{BadCloudError, CloudSizeError, ExecutedError, ParameterError, RequestError};
use crate::math::{Isometry3, Point2, Vector3};
use crate::perception::PerceptionError;
use crate::planner::SearchLimits;
use crate::planner::shelf::{ShelfParams, ShelfPlan, TargetSpec};
use crate::wire::{
    Progress, failed_move, millis, object_info, observation, plan_reply, plan_report, scene_from_record,
    scene_record, voxel_counts, world_snapshot,
};

/// One scene.
#[derive(Debug, Clone)]
pub struct Scene {
    id: String,
    engine: rummage_engine::scene::Scene,
    progress: Progress,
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
            progress: Progress::default(),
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
        self.engine
            .mapped()
            .map(rummage_engine::scene::Mapped::world_from_support)
    }

    /// What it has seen, once it has.
    pub fn mapped(&self) -> Option<&rummage_engine::scene::Mapped> {
        self.engine.mapped()
    }

    /// Plans made.
    pub fn iteration(&self) -> u64 {
        self.progress.iteration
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
            density: crate::wire::engine_density(request.hidden_density_per_m),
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
        self.progress.iteration += 1;
        self.progress.last_plan = Some(report.clone());
        (self.progress.iteration, report)
    }

    /// The reply of a committed plan.
    pub fn plan_reply(&self, iteration: u64, plan: PlanReport) -> rummage_schemas::bus::PlanReply {
        plan_reply(&self.id, &self.engine, iteration, plan)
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
        let mut applied = if self.progress.executed_iteration == Some(put.iteration) {
            self.progress.executed_actions.clone()
        } else {
            Vec::new()
        };
        let repeat_of_earlier = put.iteration < self.progress.iteration
            && self.progress.executed_iteration == Some(put.iteration)
            && put
                .outcomes
                .iter()
                .all(|o| applied.binary_search(&o.index).is_ok());
        let takes_outcomes = !put.outcomes.is_empty() && !repeat_of_earlier;
        if takes_outcomes {
            let plan = self
                .progress
                .last_plan
                .as_ref()
                .filter(|_| put.iteration == self.progress.iteration)
                .ok_or(ParameterError::Executed(ExecutedError::NotTheLatestPlan {
                    reported: put.iteration,
                    latest: self.progress.iteration,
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
            self.progress.executed_iteration = Some(put.iteration);
            self.progress.executed_actions = applied;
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
            iteration: self.progress.iteration,
            last_sequence: self.engine.last_sequence(),
            observations: self.engine.observations(),
            voxels,
            hidden_fraction: hidden,
            objects,
            last_plan: self.progress.last_plan.clone(),
        }
    }

    /// The world model's snapshot, if any.
    pub fn snapshot(&self) -> Option<rummage_schemas::world::WorldSnapshot> {
        self.engine.mapped().map(|m| world_snapshot(&m.world))
    }

    /// Its durable form (`None` until it has seen something).
    pub fn record(&self) -> Option<SceneRecord> {
        scene_record(&self.id, &self.engine, &self.progress)
    }

    /// The scene a record holds.
    pub fn from_record(record: &SceneRecord) -> Result<Self, String> {
        let (engine, progress) = scene_from_record(record)?;
        Ok(Self {
            id: record.scene.clone(),
            engine,
            progress,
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
