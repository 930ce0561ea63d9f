//! Shelf plans into their wire form.

use rummage_schemas::plan::{
    Arm as WireArm, BoxPose, MoveKind as WireKind, PlanReport, PlanStatus, PlanTimings, PlanarPose,
    PlannedAction, SampleCounts,
};
use rummage_schemas::store::FailedMoveRecord;

use crate::math::{Point2, Vector2};
use crate::perception::Rectangle;
use crate::planner::shelf::{Arm, FailedMove, MoveKind, PlannedMove, ShelfPlan, ShelfStatus};

/// A move kind on the wire.
pub fn wire_kind(kind: MoveKind) -> WireKind {
    match kind {
        MoveKind::PickAndPlace => WireKind::PickAndPlace,
        MoveKind::Push => WireKind::Push,
    }
}

/// A move kind from the wire.
pub fn engine_kind(kind: WireKind) -> MoveKind {
    match kind {
        WireKind::PickAndPlace => MoveKind::PickAndPlace,
        WireKind::Push => MoveKind::Push,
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
        kind: engine_kind(action.kind),
        from: rectangle(reached.unwrap_or(&action.from), size)?,
        to: rectangle(&action.to, size)?,
    })
}

/// A failed move's durable form.
pub fn failed_move_record(f: &FailedMove) -> FailedMoveRecord {
    FailedMoveRecord {
        kind: wire_kind(f.kind),
        size: [f.from.size.x, f.from.size.y],
        from: planar(&f.from),
        to: planar(&f.to),
    }
}

/// A stored failed move (`None` if its footprints are not finite).
pub fn failed_move_from_record(r: &FailedMoveRecord) -> Option<FailedMove> {
    Some(FailedMove {
        kind: engine_kind(r.kind),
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
        kind: wire_kind(m.kind),
        shape: BoxPose {
            center: m.shape.center.coords.into(),
            size: m.shape.size.into(),
            yaw: m.shape.yaw,
        },
        from: planar(&m.from),
        to: planar(&m.to),
        arm: match m.arm {
            Arm::Left => WireArm::Left,
            Arm::Right => WireArm::Right,
        },
        waypoints: m.waypoints.iter().map(|p| p.coords.into()).collect(),
        gain: m.gain,
    }
}

/// A plan's status on the wire.
pub fn plan_status(s: &ShelfStatus) -> PlanStatus {
    match s {
        ShelfStatus::TargetVisible { .. } => PlanStatus::TargetVisible,
        ShelfStatus::Explored => PlanStatus::Explored,
        ShelfStatus::Planned => PlanStatus::Planned,
        ShelfStatus::NoMovesLeft => PlanStatus::NoMovesLeft,
        ShelfStatus::NoInformativePlan => PlanStatus::NoInformativePlan,
    }
}

/// The report of a plan, with the given stage times.
pub fn plan_report(plan: &ShelfPlan, timings_ms: PlanTimings) -> PlanReport {
    PlanReport {
        status: plan_status(&plan.status),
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
