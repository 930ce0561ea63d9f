//! A plan, detached from its scene so that it runs on another thread.

use super::state::Mapped;
use crate::math::{Isometry3, Point2, Vector3};
use crate::perception::Rectangle;
use crate::planner::shelf::{
    DensityPrior, ShelfObject, ShelfParams, ShelfPlan, ShelfScene, TargetSpec, plan_shelf,
};
use crate::planner::{SearchLimits, Strategy};

/// What to plan for: the samples, the target, the strategy and the search's limits.
#[derive(Debug, Clone)]
pub struct PlanSettings {
    /// Target and destination samples, seed (its `hidden_density_per_m` is set from
    /// `density` when the job is made).
    pub params: ShelfParams,
    /// The belief planner's prior of unseen objects.
    pub density: DensityPrior,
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

    /// The same job told where the target really is (`world_from_target`, the observations'
    /// world frame): its only target sample is that pose. For measuring (the studies'
    /// oracle), never for a robot that does not know.
    pub fn with_known_target(mut self, world_from_target: &Isometry3) -> Self {
        let model_from_target = self.mapped.model_from_world * world_from_target;
        let centre = model_from_target.translation.vector;
        let x_axis = model_from_target.rotation * Vector3::x();
        self.settings.params.known_target = Some(Rectangle {
            center: Point2::new(centre.x, centre.y),
            size: self.settings.params.target_size.xy(),
            yaw: x_axis.y.atan2(x_axis.x),
        });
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
