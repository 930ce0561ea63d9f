//! Shelf plans into their wire form.

use rummage_schemas::plan::{BoxPose, PlanReport, PlanTimings, PlanarPose, PlannedAction, SampleCounts};

use crate::perception::Rectangle;
use crate::planner::shelf::{Arm, MoveKind, PlannedMove, ShelfPlan, ShelfStatus};

fn planar(r: &Rectangle) -> PlanarPose {
    PlanarPose {
        position: [r.center.x, r.center.y, 0.0],
        yaw: r.yaw,
    }
}

/// One move on the wire.
pub fn planned_action(m: &PlannedMove) -> PlannedAction {
    PlannedAction {
        object: m.object,
        kind: match m.kind {
            MoveKind::PickAndPlace => "pick_and_place",
            MoveKind::Push => "push",
        }
        .to_string(),
        shape: BoxPose {
            center: m.shape.center.coords.into(),
            size: m.shape.size.into(),
            yaw: m.shape.yaw,
        },
        from: planar(&m.from),
        to: planar(&m.to),
        arm: match m.arm {
            Arm::Left => "left",
            Arm::Right => "right",
        }
        .to_string(),
        waypoints: m.waypoints.iter().map(|p| p.coords.into()).collect(),
        gain: m.gain,
    }
}

/// The status name.
pub fn status_name(s: &ShelfStatus) -> &'static str {
    match s {
        ShelfStatus::TargetVisible { .. } => "target_visible",
        ShelfStatus::Explored => "explored",
        ShelfStatus::Planned => "planned",
        ShelfStatus::NoMovesLeft => "no_moves_left",
        ShelfStatus::NoInformativePlan => "no_informative_plan",
    }
}

/// The report of a plan, with the given stage times.
pub fn plan_report(plan: &ShelfPlan, timings_ms: PlanTimings) -> PlanReport {
    PlanReport {
        status: status_name(&plan.status).to_string(),
        target_object: match plan.status {
            ShelfStatus::TargetVisible { object } => Some(object),
            _ => None,
        },
        actions: plan.moves.iter().map(planned_action).collect(),
        info_gain: plan.info_gain,
        horizon_used: plan.horizon_used,
        samples: SampleCounts {
            target: plan.samples_total,
            hidden: plan.samples_hidden,
        },
        moves_considered: plan.moves_considered,
        timings_ms,
    }
}
