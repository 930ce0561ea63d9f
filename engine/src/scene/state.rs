//! A scene's state: what it has seen (the model frame, the camera, the objects, the world
//! model, the moves that failed) and how each observation and each move changes it.

use std::sync::Arc;
use std::time::Instant;

use super::error::SceneError;
use super::job::{PlanJob, PlanSettings};
use super::observe::{Integrated, Observation, ObservationLimits, SequenceRule};
use crate::math::{Isometry3, Point2, Point3, Vector3};
use crate::perception::{
    CameraCloud, Intrinsics, ObjectBox, PerceptionConfig, PlaneTracks, Workspace, decode,
    estimate_intrinsics, perceive_support,
};
use crate::planner::shelf::{DensityEvidence, DensityPrior, FailedMove, hidden_floor_m2};
use crate::world::{
    Changes, DepthReference, SensorModel, UprightBox, WorldModel, frame_of, integrate, integrate_tiles,
    same_pose,
};

/// Failed moves a scene remembers (the oldest are forgotten first).
pub const MAX_FAILED_MOVES: usize = 64;

/// What a scene has seen, once it has an observation; every pose in the model (support)
/// frame of its first cloud.
#[derive(Debug, Clone)]
pub struct Mapped {
    /// The model frame from the observations' world frame.
    pub model_from_world: Isometry3,
    /// The latest camera.
    pub model_from_camera: Isometry3,
    /// The latest camera's pinhole.
    pub intrinsics: Intrinsics,
    /// The support's extent (min and max corner).
    pub extent: (Point2, Point2),
    /// The objects of the latest observation, with moves applied since.
    pub objects: Vec<ObjectBox>,
    /// The voxels (shared with plans in flight; copied on write).
    pub world: Arc<WorldModel>,
    /// Moves that failed, oldest first, at most [`MAX_FAILED_MOVES`].
    pub failed: Vec<FailedMove>,
}

impl Mapped {
    /// The model (support) frame in the observations' world frame: every pose of a plan
    /// is in it.
    pub fn world_from_support(&self) -> Isometry3 {
        self.model_from_world.inverse()
    }
}

/// Where an object now stands: a planned move done, a push stopped short, or a person's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectMove {
    /// The object's id in the scene.
    pub object: u32,
    /// Its footprint centre, model frame.
    pub to: Point2,
    /// Its yaw about z, radians.
    pub yaw: f32,
}

/// One scene of the engine.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    mapped: Option<Mapped>,
    observations: u64,
    last_sequence: Option<u64>,
    /// The depth the latest camera integrated, tile by tile (not stored: after a restore
    /// the next cloud is integrated in full).
    reference: Option<DepthReference>,
    /// The boxes moves have touched since the latest observation (where they were and
    /// where they went): their tiles are integrated again whatever the depth says.
    pub(super) moved: Vec<UprightBox>,
    /// The support and the walls the latest camera saw, with that camera: its next cloud
    /// checks them before any RANSAC search (not stored: after a restore the next cloud
    /// searches).
    planes: Option<CameraPlanes>,
    /// The first cloud's hidden floor and objects, and its support extent, whose floor is
    /// looked at again at plan time (not stored: after a restore it starts again at the
    /// next cloud).
    density: Option<(DensityEvidence, (Point2, Point2))>,
}

/// The planes one camera saw, and that camera: its pose as the observation gave it, its
/// pinhole and its image size.
#[derive(Debug, Clone)]
struct CameraPlanes {
    tracks: PlaneTracks,
    world_from_camera: Option<Isometry3>,
    intrinsics: Intrinsics,
    size: (usize, usize),
}

impl CameraPlanes {
    /// Whether `cloud`, seen from `world_from_camera` through `k`, comes from this camera.
    fn same_camera(
        &self,
        world_from_camera: Option<&Isometry3>,
        k: &Intrinsics,
        cloud: &CameraCloud,
    ) -> bool {
        let pose = match (&self.world_from_camera, world_from_camera) {
            (Some(a), Some(b)) => same_pose(a, b),
            (None, None) => true,
            _ => false,
        };
        pose && *k == self.intrinsics && (cloud.width, cloud.height) == self.size
    }
}

/// `support_from_camera` of a later cloud re-expressed in the model frame: the objects'
/// boxes stay upright (the support normals of two clouds of one shelf agree), their yaw
/// turns by the frames' rotation about z.
fn rebase(objects: &mut [ObjectBox], extent: &mut (Point2, Point2), model_from_support: &Isometry3) {
    let x = model_from_support.rotation * Vector3::x();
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

/// Integrates a later cloud: only the tiles that changed since what this camera last
/// integrated and those the moves since touched, when `incremental` and the camera is the
/// same one; in full otherwise. Leaves the reference at what is now integrated.
fn integrate_again(
    world: &mut WorldModel,
    cloud: &crate::perception::CameraCloud,
    model_from_camera: &Isometry3,
    k: &Intrinsics,
    sensor: &SensorModel,
    (reference, moved): (&mut Option<DepthReference>, &mut Vec<UprightBox>),
    incremental: bool,
) -> Changes {
    let mask = reference
        .as_ref()
        .filter(|_| incremental)
        .and_then(|r| r.changed_tiles(cloud, k, model_from_camera, sensor, world.resolution()));
    let changes = match (mask, reference.as_mut()) {
        (Some(mut mask), Some(r)) => {
            let camera_from_model = model_from_camera.inverse();
            for shape in moved.iter() {
                mask.mark_box(k, &camera_from_model, shape);
            }
            let changes = integrate_tiles(world, cloud, model_from_camera, k, sensor, &mask, r.silhouettes());
            r.update(cloud, &mask);
            changes
        }
        _ => {
            let changes = integrate(world, cloud, model_from_camera, Some(k), sensor);
            *reference = DepthReference::new(cloud, k, model_from_camera);
            changes
        }
    };
    moved.clear();
    changes
}

impl Scene {
    /// A scene as it was: what it had seen, how many observations, the latest one's
    /// sequence number.
    pub fn from_parts(mapped: Option<Mapped>, observations: u64, last_sequence: Option<u64>) -> Self {
        Self {
            mapped,
            observations,
            last_sequence,
            reference: None,
            planes: None,
            moved: Vec::new(),
            density: None,
        }
    }

    /// What it has seen, once it has.
    pub fn mapped(&self) -> Option<&Mapped> {
        self.mapped.as_ref()
    }

    /// Observations integrated.
    pub fn observations(&self) -> u64 {
        self.observations
    }

    /// The latest observation integrated.
    pub fn last_sequence(&self) -> Option<u64> {
        self.last_sequence
    }

    /// Refuses a sequence number that is not after the latest one's.
    pub fn check_sequence(&self, sequence: u64) -> Result<(), SceneError> {
        match self.last_sequence {
            Some(latest) if sequence <= latest => Err(SceneError::OldSequence { sequence, latest }),
            _ => Ok(()),
        }
    }

    /// Integrates one observation: the first fixes the model frame and bounds, later ones
    /// are placed by their camera pose. A refused observation changes nothing.
    pub fn observe(
        &mut self,
        obs: &Observation<'_>,
        limits: &ObservationLimits,
    ) -> Result<Integrated, SceneError> {
        if obs.sequence_rule == SequenceRule::After {
            self.check_sequence(obs.sequence)?;
        }
        let config = PerceptionConfig {
            max_points: limits.max_points,
            workspace: obs.workspace.unwrap_or(Workspace::Auto {
                max_range: limits.max_range,
            }),
            world_from_camera: obs.world_from_camera,
            pixel_stride: limits.pixel_stride,
            ..PerceptionConfig::default()
        };
        let perceive_started = Instant::now();
        let cloud = decode(obs.cloud.clone(), limits.max_points)?;
        let k = obs
            .intrinsics
            .or_else(|| estimate_intrinsics(&cloud))
            .unwrap_or(Intrinsics::KINECT);
        // A fixed camera's support and walls are where they were: checked first.
        let last = self
            .planes
            .as_ref()
            .filter(|p| limits.incremental && p.same_camera(obs.world_from_camera.as_ref(), &k, &cloud))
            .map(|p| &p.tracks);
        // Only the crop and the support can refuse the cloud: past them, nothing fails, so a
        // later cloud is integrated beside the rest of its perception.
        let supported = perceive_support(&cloud, &config, last)?;
        let decode_time = perceive_started.elapsed().saturating_sub(supported.elapsed());
        let pose = obs.world_from_camera.unwrap_or_else(Isometry3::identity);
        let sensor = SensorModel::default();
        // Each arm moves the objects into the scene and says how many there are.
        let (perception, objects, changed, map_time) = match &mut self.mapped {
            None => {
                let mut perception = supported.finish();
                let map_started = Instant::now();
                let frame = frame_of(
                    perception.clone(),
                    std::slice::from_ref(&cloud),
                    &[pose],
                    &config,
                    limits.margin,
                )?;
                let mut world = WorldModel::new(frame.min, frame.max, limits.resolution)?;
                let model_from_camera = frame.model_from_camera[0];
                let changed = integrate(&mut world, &cloud, &model_from_camera, Some(&k), &sensor).changed();
                self.reference = DepthReference::new(&cloud, &k, &model_from_camera);
                self.moved.clear();
                let objects = std::mem::take(&mut perception.objects);
                let count = objects.len();
                self.mapped = Some(Mapped {
                    model_from_world: model_from_camera * pose.inverse(),
                    model_from_camera,
                    intrinsics: k,
                    extent: perception.extent,
                    objects,
                    world: Arc::new(world),
                    failed: Vec::new(),
                });
                (perception, count, changed, map_started.elapsed())
            }
            Some(m) => {
                let model_from_camera = m.model_from_world * pose;
                let world = Arc::make_mut(&mut m.world);
                let (reference, moved) = (&mut self.reference, &mut self.moved);
                let (mut perception, (changed, map_time)) = rayon::join(
                    || supported.finish(),
                    || {
                        let map_started = Instant::now();
                        let changed = integrate_again(
                            world,
                            &cloud,
                            &model_from_camera,
                            &k,
                            &sensor,
                            (reference, moved),
                            limits.incremental,
                        )
                        .changed();
                        (changed, map_started.elapsed())
                    },
                );
                let model_from_support = model_from_camera * perception.frame.support_from_camera.inverse();
                let mut boxes = std::mem::take(&mut perception.objects);
                let mut extent = perception.extent;
                rebase(&mut boxes, &mut extent, &model_from_support);
                let count = boxes.len();
                m.model_from_camera = model_from_camera;
                m.intrinsics = k;
                m.objects = boxes;
                m.extent = extent;
                (perception, count, changed, map_time)
            }
        };
        let planes_tracked = perception.tracked;
        let perceive_time = decode_time + perception.timings.total;
        let planes = CameraPlanes {
            tracks: perception.tracks,
            world_from_camera: obs.world_from_camera,
            intrinsics: k,
            size: (cloud.width, cloud.height),
        };
        if let Some(m) = &self.mapped
            && self.density.is_none()
        {
            let evidence = DensityEvidence::first(hidden_floor_m2(&m.world, &m.extent), m.objects.len());
            self.density = Some((evidence, m.extent));
        }
        self.planes = Some(planes);
        self.observations += 1;
        self.last_sequence = Some(obs.sequence);
        Ok(Integrated {
            sequence: obs.sequence,
            objects: objects as u32,
            changed,
            perceive_time,
            map_time,
            planes_tracked,
        })
    }

    /// The job that plans with `settings` on the scene as it is now.
    pub fn plan_job(&self, mut settings: PlanSettings) -> Result<PlanJob, SceneError> {
        let mapped = self.mapped.clone().ok_or(SceneError::NotObserved)?;
        settings.params.hidden_density_per_m = match settings.density {
            DensityPrior::Fixed(per_m) => per_m,
            DensityPrior::Learnt => self.learnt_density_per_m(&mapped, &settings),
        };
        Ok(PlanJob { mapped, settings })
    }

    /// What the scene has revealed: hidden floor and objects since its first cloud. The
    /// floor still hidden is looked at only when an object has come out of hiding (until
    /// then the density is 0 whatever it is), so a later cloud costs nothing here.
    pub fn density_evidence(&self) -> Option<DensityEvidence> {
        let (mut evidence, floor) = self.density?;
        let mapped = self.mapped.as_ref()?;
        evidence.update(evidence.hidden_m2(), mapped.objects.len());
        if evidence.new_objects() > 0 {
            evidence.update(hidden_floor_m2(&mapped.world, &floor), mapped.objects.len());
        }
        Some(evidence)
    }

    /// The prior of unseen objects learnt from what the scene has revealed, per metre of a
    /// line of sight: its corridor as wide as the mean object's footprint and the target's.
    fn learnt_density_per_m(&self, mapped: &Mapped, settings: &PlanSettings) -> f64 {
        let Some(evidence) = self.density_evidence() else {
            return 0.0;
        };
        let width = |x: f32, y: f32| f64::from(x + y) / 2.0;
        let target = settings.params.target_size;
        let objects = &mapped.objects;
        let object = if objects.is_empty() {
            width(target.x, target.y)
        } else {
            objects.iter().map(|o| width(o.size.x, o.size.y)).sum::<f64>() / objects.len() as f64
        };
        evidence.per_m(object + width(target.x, target.y))
    }

    /// Applies moves the robot (or a person) made, and remembers the moves that failed
    /// (the oldest forgotten beyond [`MAX_FAILED_MOVES`]). Every object must exist, else
    /// nothing changes. Each move frees the object's old box and occupies its new one in
    /// the world model, until an observation shows the truth. Returns the moves applied.
    pub fn apply_moves(&mut self, moves: &[ObjectMove], failed: Vec<FailedMove>) -> Result<u32, SceneError> {
        let mapped = self.mapped.as_mut().ok_or(SceneError::NotObserved)?;
        if let Some(m) = moves
            .iter()
            .find(|m| !mapped.objects.iter().any(|o| o.id == m.object))
        {
            return Err(SceneError::NoSuchObject(m.object));
        }
        mapped.failed.extend(failed);
        let excess = mapped.failed.len().saturating_sub(MAX_FAILED_MOVES);
        mapped.failed.drain(..excess);
        let world = Arc::make_mut(&mut mapped.world);
        for m in moves {
            let Some(o) = mapped.objects.iter_mut().find(|o| o.id == m.object) else {
                continue;
            };
            let from = UprightBox {
                center: o.center,
                size: o.size,
                yaw: o.yaw,
            };
            o.center = Point3::new(m.to.x, m.to.y, o.center.z);
            o.yaw = m.yaw;
            let moved = UprightBox {
                center: o.center,
                yaw: o.yaw,
                ..from
            };
            world.apply_move(&from, &moved);
            self.moved.extend([from, moved]);
        }
        Ok(moves.len() as u32)
    }
}
