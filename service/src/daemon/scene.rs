//! One scene's state and what each request does to it, with no I/O: the scene actor calls
//! these in mailbox order, the store keeps [`Scene::record`], and a restart restores it.

use std::sync::Arc;

use rummage_schemas::PROTOCOL_VERSION;
use rummage_schemas::bus::{ExecutedPut, ObservationPut, PlanRequest, SceneSummary};
use rummage_schemas::plan::{PlanReport, PlanTimings, PlanarPose};
use rummage_schemas::store::SceneRecord;

use super::error::RequestError;
use super::params::{ObservationLimits, perception_config};
use crate::math::{Isometry3, Point2, Point3};
use crate::perception::{
    Intrinsics, ObjectBox, Perception, PerceptionError, decode, estimate_intrinsics, perceive_decoded,
};
use crate::planner::shelf::{
    FailedMove, ShelfObject, ShelfParams, ShelfPlan, ShelfScene, TargetSpec, plan_shelf,
};
use crate::planner::{SearchLimits, Strategy};
use crate::wire::{
    camera_intrinsics, failed_move, failed_move_from_record, failed_move_record, intrinsics, isometry,
    millis, object_box, object_info, plan_report, pose3, raw_cloud, voxel_counts, world_from_snapshot,
    world_snapshot,
};
use crate::world::{SensorModel, UprightBox, WorldModel, frame_of, integrate};

/// What a scene has seen, once it has an observation.
#[derive(Debug, Clone)]
struct Mapped {
    model_from_world: Isometry3,
    model_from_camera: Isometry3,
    intrinsics: Intrinsics,
    extent: (Point2, Point2),
    objects: Vec<ObjectBox>,
    world: Arc<WorldModel>,
    /// Moves that failed, oldest first, at most [`MAX_FAILED_MOVES`].
    failed: Vec<FailedMove>,
}

/// Failed moves a scene remembers (the oldest are forgotten first).
pub const MAX_FAILED_MOVES: usize = 64;

/// One scene.
#[derive(Debug, Clone)]
pub struct Scene {
    id: String,
    mapped: Option<Mapped>,
    iteration: u64,
    observations: u64,
    last_sequence: Option<u64>,
    last_plan: Option<PlanReport>,
    executed_iteration: Option<u64>,
    /// The action indices of `executed_iteration`'s plan already applied, sorted.
    executed_actions: Vec<u32>,
}

/// What an integrated observation did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Integrated {
    /// Its sequence number.
    pub sequence: u64,
    /// Objects perceived.
    pub objects: u32,
    /// Voxels changed.
    pub changed: u64,
    /// Decoding the cloud and perceiving it.
    pub perceive_time: std::time::Duration,
    /// Framing the cloud and integrating it into the world model.
    pub map_time: std::time::Duration,
}

/// Everything a plan needs, detached from the scene so it runs on another thread.
#[derive(Debug, Clone)]
pub struct PlanJob {
    mapped: Mapped,
    params: ShelfParams,
    target: TargetSpec,
    strategy: Strategy,
    limits: SearchLimits,
}

impl PlanJob {
    /// The same job with another strategy (the studies compare planners).
    pub fn with_strategy(self, strategy: Strategy) -> Self {
        Self { strategy, ..self }
    }

    /// The same job, its search stopped at `deadline` with the best sequence found.
    pub fn with_deadline(mut self, deadline: std::time::Instant) -> Self {
        self.limits.deadline = Some(deadline);
        self
    }

    /// Plans (CPU-bound: run it off the async executor).
    pub fn run(&self) -> ShelfPlan {
        plan_shelf(
            &self.scene(),
            &self.params,
            &self.target,
            self.strategy,
            self.limits,
        )
    }

    /// What the plan looks at: the objects, the support's extent, the world model.
    pub fn scene(&self) -> ShelfScene<'_> {
        let m = &self.mapped;
        ShelfScene {
            objects: m.objects.iter().map(ShelfObject::from_box).collect(),
            extent: m.extent,
            world: &m.world,
            model_from_camera: m.model_from_camera,
            intrinsics: m.intrinsics,
            failed: m.failed.clone(),
        }
    }
}

fn perception_error(e: PerceptionError) -> RequestError {
    match e {
        PerceptionError::TooManyPoints { .. } => RequestError::CloudTooLarge(e.to_string()),
        PerceptionError::NoSupportPlane { .. } => RequestError::Perception(e.to_string()),
        _ => RequestError::BadCloud(e.to_string()),
    }
}

/// `support_from_camera` of a later cloud re-expressed in the model frame: the objects'
/// boxes stay upright (the support normals of two clouds of one shelf agree), their yaw
/// turns by the frames' rotation about z.
fn rebase(objects: &mut [ObjectBox], extent: &mut (Point2, Point2), model_from_support: &Isometry3) {
    let x = model_from_support.rotation * crate::math::Vector3::x();
    let turn = x.y.atan2(x.x);
    for o in objects {
        o.center = model_from_support * o.center;
        o.yaw += turn;
    }
    let corners = [
        (extent.0.x, extent.0.y),
        (extent.1.x, extent.0.y),
        (extent.0.x, extent.1.y),
        (extent.1.x, extent.1.y),
    ]
    .map(|(x, y)| (model_from_support * Point3::new(x, y, 0.0)).xy());
    let (mut min, mut max) = (corners[0], corners[0]);
    for c in &corners[1..] {
        min = min.inf(c);
        max = max.sup(c);
    }
    *extent = (min, max);
}

impl Scene {
    /// A scene with nothing seen yet.
    pub fn new(id: &str) -> Self {
        Self {
            id: id.to_string(),
            mapped: None,
            iteration: 0,
            observations: 0,
            last_sequence: None,
            last_plan: None,
            executed_iteration: None,
            executed_actions: Vec::new(),
        }
    }

    /// The scene id.
    pub fn id(&self) -> &str {
        &self.id
    }

    /// The latest observation integrated.
    pub fn last_sequence(&self) -> Option<u64> {
        self.last_sequence
    }

    /// The support (model) frame in the observations' world frame, once mapped.
    pub fn world_from_support(&self) -> Option<Isometry3> {
        self.mapped.as_ref().map(|m| m.model_from_world.inverse())
    }

    /// Plans made.
    pub fn iteration(&self) -> u64 {
        self.iteration
    }

    /// Whether it has seen anything.
    pub fn is_mapped(&self) -> bool {
        self.mapped.is_some()
    }

    /// Integrates one observation (the first one fixes the model frame and bounds).
    pub fn observe(
        &mut self,
        put: &ObservationPut,
        limits: &ObservationLimits,
    ) -> Result<Integrated, RequestError> {
        if let Some(last) = self.last_sequence.filter(|&last| put.sequence <= last) {
            return Err(RequestError::InvalidParameter(format!(
                "observation sequence {} is not after the latest, {last} (reset the scene to start over)",
                put.sequence
            )));
        }
        let world_from_camera = match &put.world_from_camera {
            Some(p) => Some(isometry(p).ok_or_else(|| {
                RequestError::InvalidParameter(
                    "world_from_camera is not a finite unit-quaternion pose".into(),
                )
            })?),
            None => None,
        };
        let given = match &put.intrinsics {
            Some(k) => Some(intrinsics(k).ok_or_else(|| {
                RequestError::InvalidParameter("intrinsics need positive focal lengths and image size".into())
            })?),
            None => None,
        };
        let config = perception_config(put, world_from_camera, limits)?;
        let perceive_started = std::time::Instant::now();
        let cloud = decode(raw_cloud(&put.cloud), limits.max_points).map_err(perception_error)?;
        let perception: Perception = perceive_decoded(&cloud, &config).map_err(perception_error)?;
        let perceive_time = perceive_started.elapsed();
        let map_started = std::time::Instant::now();
        let k = given
            .or_else(|| estimate_intrinsics(&cloud))
            .unwrap_or(Intrinsics::KINECT);
        let pose = world_from_camera.unwrap_or_else(Isometry3::identity);
        let objects = perception.objects.len() as u32;
        let sensor = SensorModel::default();
        let changed = match &mut self.mapped {
            None => {
                let frame = frame_of(
                    perception.clone(),
                    std::slice::from_ref(&cloud),
                    &[pose],
                    &config,
                    limits.margin,
                )
                .map_err(|e| RequestError::Perception(e.to_string()))?;
                let mut world = WorldModel::new(frame.min, frame.max, limits.resolution)
                    .map_err(|e| RequestError::InvalidParameter(e.to_string()))?;
                let model_from_camera = frame.model_from_camera[0];
                let changed = integrate(&mut world, &cloud, &model_from_camera, Some(&k), &sensor).changed();
                self.mapped = Some(Mapped {
                    model_from_world: model_from_camera * pose.inverse(),
                    model_from_camera,
                    intrinsics: k,
                    extent: perception.extent,
                    objects: perception.objects,
                    world: Arc::new(world),
                    failed: Vec::new(),
                });
                changed
            }
            Some(m) => {
                let model_from_camera = m.model_from_world * pose;
                let model_from_support = model_from_camera * perception.frame.support_from_camera.inverse();
                let mut boxes = perception.objects;
                let mut extent = perception.extent;
                rebase(&mut boxes, &mut extent, &model_from_support);
                let world = Arc::make_mut(&mut m.world);
                let changed = integrate(world, &cloud, &model_from_camera, Some(&k), &sensor).changed();
                m.model_from_camera = model_from_camera;
                m.intrinsics = k;
                m.objects = boxes;
                m.extent = extent;
                changed
            }
        };
        self.observations += 1;
        self.last_sequence = Some(put.sequence);
        Ok(Integrated {
            sequence: put.sequence,
            objects,
            changed,
            perceive_time,
            map_time: map_started.elapsed(),
        })
    }

    /// The job that plans `request` on the current state.
    pub fn plan_job(&self, request: &PlanRequest) -> Result<PlanJob, RequestError> {
        let mapped = self
            .mapped
            .clone()
            .ok_or_else(|| RequestError::UnknownScene(self.id.clone()))?;
        let size = crate::math::Vector3::from(request.target.size);
        Ok(PlanJob {
            mapped,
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
            strategy: Strategy::Adaptive {
                initial: usize::from(request.horizon),
                cap: Some(usize::from(request.max_horizon)),
            },
            limits: SearchLimits::default(),
        })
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
            observation_sequence: self.last_sequence.unwrap_or(0),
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
        let mapped = self
            .mapped
            .as_mut()
            .ok_or_else(|| RequestError::UnknownScene(self.id.clone()))?;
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
                .ok_or_else(|| {
                    RequestError::InvalidParameter(format!(
                        "executed report for iteration {}, the latest plan is iteration {}",
                        put.iteration, self.iteration
                    ))
                })?;
            for outcome in &put.outcomes {
                let action = plan.actions.get(outcome.index as usize).ok_or_else(|| {
                    RequestError::InvalidParameter(format!(
                        "action {} is not in the plan ({} actions)",
                        outcome.index,
                        plan.actions.len()
                    ))
                })?;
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
        for (object, _) in &moves {
            if !mapped.objects.iter().any(|o| o.id == *object) {
                return Err(RequestError::InvalidParameter(format!(
                    "no object {object} in the scene"
                )));
            }
        }
        if takes_outcomes {
            self.executed_iteration = Some(put.iteration);
            self.executed_actions = applied;
        }
        mapped.failed.extend(failed);
        let excess = mapped.failed.len().saturating_sub(MAX_FAILED_MOVES);
        mapped.failed.drain(..excess);
        let world = Arc::make_mut(&mut mapped.world);
        for (object, to) in &moves {
            let Some(o) = mapped.objects.iter_mut().find(|o| o.id == *object) else {
                continue;
            };
            let from = UprightBox {
                center: o.center,
                size: o.size,
                yaw: o.yaw,
            };
            o.center = Point3::new(to.position[0], to.position[1], o.center.z);
            o.yaw = to.yaw;
            let moved = UprightBox {
                center: o.center,
                yaw: o.yaw,
                ..from
            };
            world.apply_move(&from, &moved);
        }
        Ok(moves.len() as u32)
    }

    /// Failed moves remembered (not planned again).
    pub fn failed_moves(&self) -> usize {
        self.mapped.as_ref().map_or(0, |m| m.failed.len())
    }

    /// The summary a world query returns.
    pub fn summary(&self) -> SceneSummary {
        let (voxels, hidden, objects) = match &self.mapped {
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
            last_sequence: self.last_sequence,
            observations: self.observations,
            voxels,
            hidden_fraction: hidden,
            objects,
            last_plan: self.last_plan.clone(),
        }
    }

    /// The world model's snapshot, if any.
    pub fn snapshot(&self) -> Option<rummage_schemas::world::WorldSnapshot> {
        self.mapped.as_ref().map(|m| world_snapshot(&m.world))
    }

    /// Its durable form (`None` until it has seen something).
    pub fn record(&self) -> Option<SceneRecord> {
        let m = self.mapped.as_ref()?;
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
            observations: self.observations,
            last_sequence: self.last_sequence,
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
        Ok(Self {
            id: record.scene.clone(),
            mapped: Some(Mapped {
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
            }),
            iteration: record.iteration,
            observations: record.observations,
            last_sequence: record.last_sequence,
            last_plan: record.last_plan.clone(),
            executed_iteration: record.executed_iteration,
            executed_actions: record.executed_actions.clone(),
        })
    }
}
