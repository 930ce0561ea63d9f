//! A plan, detached from its scene so that it runs on another thread.

use super::state::Mapped;
use crate::planner::shelf::{ShelfObject, ShelfParams, ShelfPlan, ShelfScene, TargetSpec, plan_shelf};
use crate::planner::{SearchLimits, Strategy};

/// What to plan for: the samples, the target, the strategy and the search's limits.
#[derive(Debug, Clone)]
pub struct PlanSettings {
    /// Target and destination samples, seed.
    pub params: ShelfParams,
    /// What is searched for.
    pub target: TargetSpec,
    /// How the horizon is chosen.
    pub strategy: Strategy,
    /// Deadline and memory.
    pub limits: SearchLimits,
}

/// Everything a plan needs: the scene as it is now and the settings.
#[derive(Debug, Clone)]
pub struct PlanJob {
    pub(super) mapped: Mapped,
    pub(super) settings: PlanSettings,
}

impl PlanJob {
    /// The same job with another strategy (the studies compare planners).
    pub fn with_strategy(mut self, strategy: Strategy) -> Self {
        self.settings.strategy = strategy;
        self
    }

    /// The same job, its search stopped at `deadline` with the best sequence found.
    pub fn with_deadline(mut self, deadline: std::time::Instant) -> Self {
        self.settings.limits.deadline = Some(deadline);
        self
    }

    /// Plans (CPU-bound: run it off an async executor).
    pub fn run(&self) -> ShelfPlan {
        let s = &self.settings;
        plan_shelf(&self.scene(), &s.params, &s.target, s.strategy, s.limits)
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
