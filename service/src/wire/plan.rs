//! Shelf plans into their wire form.

use rummage_schemas::plan::{BoxPose, PlanReport, PlanTimings, PlanarPose, PlannedAction, SampleCounts};
use rummage_schemas::store::FailedMoveRecord;

use crate::math::{Point2, Vector2};
use crate::perception::Rectangle;
use crate::planner::shelf::{Arm, FailedMove, MoveKind, PlannedMove, ShelfPlan, ShelfStatus};

fn kind_name(kind: MoveKind) -> &'static str {
    match kind {
        MoveKind::PickAndPlace => "pick_and_place",
        MoveKind::Push => "push",
    }
}

fn kind_of(name: &str) -> Option<MoveKind> {
    match name {
        "pick_and_place" => Some(MoveKind::PickAndPlace),
        "push" => Some(MoveKind::Push),
        _ => None,
    }
}

/// The footprint of size `size` at `pose`, when every number is finite.
fn rectangle(pose: &PlanarPose, size: [f32; 2]) -> Option<Rectangle> {
    let r = Rectangle {
        center: Point2::new(pose.position[0], pose.position[1]),
        size: Vector2::new(size[0], size[1]),
        yaw: pose.yaw,
    };
    (r.center.coords.iter().chain(r.size.iter()).all(|v| v.is_finite()) && r.yaw.is_finite()).then_some(r)
}

/// A planned action that failed, the object left at `reached` (`None`: where it stood).
pub fn failed_move(action: &PlannedAction, reached: Option<&PlanarPose>) -> Option<FailedMove> {
    let size = [action.shape.size[0], action.shape.size[1]];
    Some(FailedMove {
        kind: kind_of(&action.kind)?,
        from: rectangle(reached.unwrap_or(&action.from), size)?,
        to: rectangle(&action.to, size)?,
    })
}

/// A failed move's durable form.
pub fn failed_move_record(f: &FailedMove) -> FailedMoveRecord {
    FailedMoveRecord {
        kind: kind_name(f.kind).to_string(),
        size: [f.from.size.x, f.from.size.y],
        from: planar(&f.from),
        to: planar(&f.to),
    }
}

/// A stored failed move (`None` if it does not parse).
pub fn failed_move_from_record(r: &FailedMoveRecord) -> Option<FailedMove> {
    Some(FailedMove {
        kind: kind_of(&r.kind)?,
        from: rectangle(&r.from, r.size)?,
        to: rectangle(&r.to, r.size)?,
    })
}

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
        kind: kind_name(m.kind).to_string(),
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
