//! The two planners a simulated robot can ask: the daemon over Zenoh (through the client
//! library, like any robot), or the same scene code in process (the studies measure
//! planning, not transport).

use std::time::Instant;

use rummage_client::{Client, SceneId};
use rummage_schemas::bus::{ExecutedPut, ObservationPut, PlanReply, PlanRequest};

use super::episode::PlanBackend;
use crate::daemon::{ObservationLimits, Scene, check_plan};
use crate::planner::Strategy;

/// The engine in process, with a chosen strategy.
#[derive(Debug)]
pub struct InProcessPlanner {
    scene: Scene,
    limits: ObservationLimits,
    strategy: Strategy,
}

impl InProcessPlanner {
    /// A fresh scene planned with `strategy`, the daemon's default limits.
    pub fn new(strategy: Strategy) -> Self {
        Self {
            scene: Scene::new("sim"),
            limits: ObservationLimits {
                max_points: 5_000_000,
                resolution: 0.01,
                margin: 0.01,
                max_range: 1.5,
            },
            strategy,
        }
    }
}

impl PlanBackend for InProcessPlanner {
    fn observe_and_plan(
        &mut self,
        observation: ObservationPut,
        request: &PlanRequest,
    ) -> Result<PlanReply, String> {
        let started = Instant::now();
        check_plan(request).map_err(|e| e.to_string())?;
        self.scene
            .observe(&observation, &self.limits)
            .map_err(|e| e.to_string())?;
        let job = self
            .scene
            .plan_job(request)
            .map_err(|e| e.to_string())?
            .with_strategy(self.strategy)
            .with_deadline(started + std::time::Duration::from_millis(u64::from(request.deadline_ms)));
        let plan = job.run();
        let (iteration, report) = self
            .scene
            .commit_plan(&plan, started.elapsed().as_secs_f64() * 1e3);
        Ok(self.scene.plan_reply(iteration, report))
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
