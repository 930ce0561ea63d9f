//! The closed loop on a simulated shelf: render, observe and plan, execute, report, until
//! the target is in view or the search ends. The planner behind it is either the daemon
//! over Zenoh (`rummage demo`) or the same engine in process (`rummage sim-study`).

use rummage_schemas::PROTOCOL_VERSION;
use rummage_schemas::bus::{
    ActionOutcome, ExecutedPut, ObservationPut, PlanReply, PlanRequest, WorkspaceBox,
};
use rummage_schemas::plan::{MoveKind, PlanStatus};
use rummage_schemas::study::SimOutcome;

use super::camera::{Rendered, SimCamera};
use super::robot::execute;
use super::shelf::{SceneSpec, SimShelf};
use crate::wire::{camera_intrinsics, isometry, pose3};

/// Whatever answers plans: the daemon through the client, or the engine in process.
pub trait PlanBackend {
    /// Integrates `observation` and plans.
    fn observe_and_plan(
        &mut self,
        observation: ObservationPut,
        request: &PlanRequest,
    ) -> Result<PlanReply, String>;
    /// Reports what was executed.
    fn report(&mut self, executed: ExecutedPut) -> Result<(), String>;
    /// The share of the model's voxels still unknown.
    fn hidden_fraction(&mut self) -> Result<f64, String>;
    /// Told before every plan where the target really is (world frame): only the studies'
    /// oracle listens.
    fn know_target(&mut self, world_from_target: &crate::math::Isometry3) {
        let _ = world_from_target;
    }
}

/// One closed-loop run's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeConfig {
    /// The camera.
    pub camera: SimCamera,
    /// The plan request of every iteration (sequence numbers are filled in).
    pub request: PlanRequest,
    /// Iterations before giving up.
    pub max_iterations: u32,
    /// Seed of the depth noise.
    pub seed: u64,
}

/// One iteration, as `rummage demo` prints it.
#[derive(Debug, Clone, PartialEq)]
pub struct IterationLog {
    /// 1, 2, ...
    pub iteration: u32,
    /// The plan.
    pub reply: PlanReply,
    /// How each executed action went: (kind, succeeded, message).
    pub executed: Vec<(MoveKind, bool, String)>,
    /// Pixels of the rendered image showing the target (ground truth).
    pub target_pixels: usize,
    /// The frame the camera rendered.
    pub rendered: super::camera::Rendered,
    /// The observation sent (its cloud is the rendered one).
    pub observation: ObservationPut,
    /// The plan request sent.
    pub request: PlanRequest,
    /// What was reported executed, if anything was.
    pub report: Option<ExecutedPut>,
    /// The target where it stood when the frame was rendered (ground truth).
    pub target: super::shelf::SimObject,
    /// Every object where it stood when the frame was rendered (ground truth), in the
    /// order `rendered`'s labels number them.
    pub truth: Vec<super::shelf::SimObject>,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeEnd {
    /// The daemon saw the target.
    pub found: bool,
    /// The last plan's status (`None` before the first plan).
    pub status: Option<PlanStatus>,
    /// Actions executed (attempted).
    pub actions: u32,
    /// Observe-plan iterations.
    pub iterations: u32,
    /// Share of the model's voxels known at the end.
    pub explored_fraction: f64,
    /// Each plan's time inside the planner (daemon's total), milliseconds.
    pub plan_ms: Vec<f64>,
    /// Of the actions, those that failed.
    pub failed_actions: u32,
    /// Target pixels in the last frame (ground truth).
    pub target_pixels: usize,
}

/// Target pixels in view from which a miss counts as perception's (`not_recognised`).
pub const RECOGNISABLE_PIXELS: usize = 200;

impl EpisodeEnd {
    /// How the run ended: found, the target in view but not recognised, or else what the
    /// last plan said (a run that was still planning ran out of iterations).
    pub fn outcome(&self) -> SimOutcome {
        if self.found {
            return SimOutcome::Found;
        }
        if self.target_pixels >= RECOGNISABLE_PIXELS {
            return SimOutcome::NotRecognised;
        }
        match self.status {
            Some(PlanStatus::Explored) => SimOutcome::Explored,
            Some(PlanStatus::NoMovesLeft) => SimOutcome::NoMovesLeft,
            Some(PlanStatus::NoInformativePlan) => SimOutcome::NoInformativePlan,
            // The loop stops at a visible target (found) or at any status but planned, so
            // a planned (or no) last status means the iterations ran out.
            Some(PlanStatus::Planned | PlanStatus::TargetVisible) | None => SimOutcome::Iterations,
        }
    }
}

/// A shelf from `spec` and `seed` whose target, and every extra hidden object, `camera`
/// cannot see (the first such draw).
pub fn hidden_scene(spec: &SceneSpec, camera: &SimCamera, seed: u64) -> Option<SimShelf> {
    let probe = SimCamera {
        width: camera.width / 4,
        height: camera.height / 4,
        noise: false,
        ..*camera
    };
    (0..50).find_map(|k| {
        let shelf = spec.scene(seed.wrapping_mul(1_000).wrapping_add(k))?;
        let target = shelf.target()?;
        let extras = shelf.objects.len() - spec.hidden.min(shelf.objects.len())..shelf.objects.len();
        let seen = probe.render(&shelf, 0);
        (seen.pixels_of(target) == 0 && extras.into_iter().all(|i| seen.pixels_of(i) == 0)).then_some(shelf)
    })
}

/// The workspace the simulated robot reports: the shelf's inside, world frame.
pub fn workspace(shelf: &SimShelf) -> WorkspaceBox {
    let s = shelf.size;
    WorkspaceBox {
        min: [-s.width / 2.0 - 0.01, -0.05, -0.05],
        max: [s.width / 2.0 + 0.01, s.depth + 0.01, s.height + 0.05],
    }
}

/// What `camera` sends of `shelf` as observation `sequence` (its noise drawn with `seed`):
/// the rendered cloud with the camera's pose and pinhole and the shelf's workspace, and the
/// rendering itself.
pub fn observation(
    camera: &SimCamera,
    shelf: &SimShelf,
    sequence: u64,
    seed: u64,
) -> (Rendered, ObservationPut) {
    let rendered = camera.render(shelf, seed);
    let observation = ObservationPut {
        version: PROTOCOL_VERSION,
        sequence,
        stamp_ns: 0,
        cloud: rendered.cloud.clone(),
        world_from_camera: Some(pose3(&camera.world_from_camera)),
        intrinsics: Some(camera_intrinsics(&camera.intrinsics())),
        workspace: Some(workspace(shelf)),
    };
    (rendered, observation)
}

/// A closed loop on one shelf.
#[derive(Debug)]
pub struct Episode {
    /// The true scene (moved as the robot acts).
    pub shelf: SimShelf,
    /// Its settings.
    pub config: EpisodeConfig,
}

impl Episode {
    /// Runs until the target is seen, the search ends, or the iterations run out; calls
    /// `each` after every iteration.
    pub fn run(
        &mut self,
        backend: &mut dyn PlanBackend,
        mut each: impl FnMut(&IterationLog),
    ) -> Result<EpisodeEnd, String> {
        let camera = self.config.camera;
        let target = self.shelf.target().ok_or("the scene has no target")?;
        let mut end = EpisodeEnd {
            found: false,
            status: None,
            actions: 0,
            iterations: 0,
            explored_fraction: 0.0,
            plan_ms: Vec::new(),
            failed_actions: 0,
            target_pixels: 0,
        };
        for iteration in 1..=self.config.max_iterations {
            let (rendered, observation) = observation(
                &camera,
                &self.shelf,
                u64::from(iteration),
                self.config.seed.wrapping_add(u64::from(iteration)),
            );
            backend.know_target(&self.shelf.objects[target].pose());
            let reply = backend.observe_and_plan(observation.clone(), &self.config.request)?;
            end.iterations = iteration;
            end.plan_ms.push(reply.plan.timings_ms.total);
            end.status = Some(reply.plan.status);
            end.target_pixels = rendered.pixels_of(target);
            let mut log = IterationLog {
                iteration,
                reply: reply.clone(),
                executed: Vec::new(),
                target_pixels: rendered.pixels_of(target),
                rendered,
                observation,
                request: self.config.request.clone(),
                report: None,
                target: self.shelf.objects[target].clone(),
                truth: self.shelf.objects.clone(),
            };
            if reply.plan.status == PlanStatus::TargetVisible {
                end.found = true;
                each(&log);
                break;
            }
            if reply.plan.status != PlanStatus::Planned {
                each(&log);
                break;
            }
            let world_from_support =
                isometry(&reply.world_from_support).ok_or("the reply's support frame is not a pose")?;
            let mut outcomes = Vec::new();
            for (index, action) in reply.plan.actions.iter().enumerate() {
                let done = execute(&mut self.shelf, action, &world_from_support);
                end.actions += 1;
                log.executed
                    .push((action.kind, done.succeeded, done.message.clone()));
                outcomes.push(ActionOutcome {
                    index: index as u32,
                    succeeded: done.succeeded,
                    reached: done.reached,
                    message: done.message,
                });
                if !done.succeeded {
                    end.failed_actions += 1;
                    break; // the rest was planned for a world that did not happen
                }
            }
            let report = ExecutedPut {
                version: PROTOCOL_VERSION,
                iteration: reply.iteration,
                outcomes,
                manual: Vec::new(),
            };
            backend.report(report.clone())?;
            log.report = Some(report);
            each(&log);
        }
        end.explored_fraction = 1.0 - backend.hidden_fraction()?;
        Ok(end)
    }
}
