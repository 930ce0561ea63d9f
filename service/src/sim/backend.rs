//! The two planners a simulated robot can ask: the daemon over Zenoh (through the client
//! library, like any robot), or the same scene code in process (the studies measure
//! planning, not transport).

use std::time::{Duration, Instant};

use rummage_client::{Client, SceneId};
use rummage_engine::scene::{ObservationLimits, PlanJob};
use rummage_schemas::bus::{ExecutedPut, ObservationPut, PlanReply, PlanRequest};

use super::episode::PlanBackend;
use crate::daemon::Scene;
use crate::math::Isometry3;
use crate::planner::Strategy;
use crate::planner::shelf::ShelfPlan;
use crate::wire::check_plan;

/// The engine in process, with a chosen strategy.
#[derive(Debug)]
pub struct InProcessPlanner {
    scene: Scene,
    limits: ObservationLimits,
    strategy: Option<Strategy>,
    /// The oracle: plans as if the target's true pose were the only target sample.
    oracle: bool,
    truth: Option<Isometry3>,
}

impl InProcessPlanner {
    /// A fresh scene planned with `strategy`, the daemon's default limits.
    pub fn new(strategy: Strategy) -> Self {
        Self {
            strategy: Some(strategy),
            ..Self::like_the_daemon()
        }
    }

    /// A fresh scene planned as the daemon plans (the strategy of each request).
    pub fn like_the_daemon() -> Self {
        Self {
            scene: Scene::new("sim"),
            limits: ObservationLimits::default(),
            strategy: None,
            oracle: false,
            truth: None,
        }
    }

    /// Whether later clouds integrate only the tiles that changed (the daemon's way) or in
    /// full.
    pub fn with_incremental_integration(mut self, incremental: bool) -> Self {
        self.limits.incremental = incremental;
        self
    }

    /// Perception on every `stride`-th pixel of every `stride`-th row (1: every pixel).
    pub fn with_pixel_stride(mut self, stride: usize) -> Self {
        self.limits.pixel_stride = stride;
        self
    }

    /// The studies' oracle, a yardstick: it knows where the target is, and plans the
    /// fewest moves that bring that pose into view (its one target sample is the truth: one
    /// move if one does it, else the shortest chain the search finds up to `cap`, else the
    /// chain reasoning), with the same move generator as every planner.
    pub fn oracle(cap: usize) -> Self {
        Self {
            oracle: true,
            ..Self::new(Strategy::Belief {
                initial: 1,
                cap: Some(cap),
            })
        }
    }

    /// Integrates `observation` and plans `request`: the job (what it looked at) and the
    /// whole plan (with its target samples), before the plan is committed.
    pub fn plan_in_detail(
        &mut self,
        observation: &ObservationPut,
        request: &PlanRequest,
    ) -> Result<(PlanJob, ShelfPlan), String> {
        let started = Instant::now();
        check_plan(request).map_err(|e| e.to_string())?;
        self.scene
            .observe(observation, &self.limits, Duration::MAX)
            .map_err(|e| e.to_string())?;
        let mut job = self
            .scene
            .plan_job(request)
            .map_err(|e| e.to_string())?
            .with_deadline(started + Duration::from_millis(u64::from(request.deadline_ms)));
        if let Some(strategy) = self.strategy {
            job = job.with_strategy(strategy);
        }
        if let (true, Some(truth)) = (self.oracle, &self.truth) {
            job = job.with_known_target(truth);
        }
        let plan = job.run();
        Ok((job, plan))
    }

    /// Commits `plan` as the next iteration, as the daemon does before it replies.
    pub fn commit(&mut self, plan: &ShelfPlan, total_ms: f64) -> PlanReply {
        let (iteration, report) = self.scene.commit_plan(plan, total_ms, None);
        self.scene.plan_reply(iteration, report)
    }
}

impl PlanBackend for InProcessPlanner {
    fn observe_and_plan(
        &mut self,
        observation: ObservationPut,
        request: &PlanRequest,
    ) -> Result<PlanReply, String> {
        let started = Instant::now();
        let (_, plan) = self.plan_in_detail(&observation, request)?;
        Ok(self.commit(&plan, started.elapsed().as_secs_f64() * 1e3))
    }

    fn report(&mut self, executed: ExecutedPut) -> Result<(), String> {
        self.scene
            .executed(&executed)
            .map(drop)
            .map_err(|e| e.to_string())
    }

    fn hidden_fraction(&mut self) -> Result<f64, String> {
        Ok(self.scene.summary().hidden_fraction)
    }

    fn know_target(&mut self, world_from_target: &Isometry3) {
        self.truth = Some(*world_from_target);
    }
}

/// The daemon over Zenoh.
#[derive(Debug)]
pub struct BusPlanner {
    client: Client,
    scene: SceneId,
    runtime: tokio::runtime::Handle,
}

impl BusPlanner {
    /// Plans scene `scene` through `client`; blocks on `runtime` (call from outside it).
    pub fn new(client: Client, scene: SceneId, runtime: tokio::runtime::Handle) -> Self {
        Self {
            client,
            scene,
            runtime,
        }
    }
}

impl PlanBackend for BusPlanner {
    fn observe_and_plan(
        &mut self,
        observation: ObservationPut,
        request: &PlanRequest,
    ) -> Result<PlanReply, String> {
        self.runtime
            .block_on(
                self.client
                    .observe_and_plan(&self.scene, observation, request.clone()),
            )
            .map_err(|e| e.to_string())
    }

    fn report(&mut self, executed: ExecutedPut) -> Result<(), String> {
        self.runtime
            .block_on(self.client.report(&self.scene, &executed))
            .map_err(|e| e.to_string())
    }

    fn hidden_fraction(&mut self) -> Result<f64, String> {
        self.runtime
            .block_on(self.client.world(&self.scene, false))
            .map(|w| w.summary.hidden_fraction)
            .map_err(|e| e.to_string())
    }
}
