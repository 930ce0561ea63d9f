//! The scene's executed-report rule (issue 14): outcomes accumulate per action index of the
//! latest plan, idempotent by index; manual moves are absolute and always applied.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test fails loudly on bad data

use rummage_schemas::bus::{ActionOutcome, ExecutedPut, ManualMove};
use rummage_schemas::perception::ObjectInfo;
use rummage_schemas::plan::{BoxPose, PlanReport, PlanTimings, PlanarPose, PlannedAction, SampleCounts};
use rummage_schemas::store::SceneRecord;

use super::Scene;
use crate::math::{Isometry3, Point3};
use crate::perception::Intrinsics;
use crate::wire::{camera_intrinsics, pose3, world_snapshot};
use crate::world::WorldModel;

fn object(id: u32, x: f32) -> ObjectInfo {
    ObjectInfo {
        id,
        center: [x, 0.3, 0.05],
        size: [0.06, 0.06, 0.1],
        yaw: 0.0,
        points: 900,
        graspable: true,
        movable: true,
        occluded_by: Vec::new(),
        depth_extended: false,
        extended_to_support: false,
        colour: None,
    }
}

fn pose(x: f32, y: f32) -> PlanarPose {
    PlanarPose {
        position: [x, y, 0.0],
        yaw: 0.0,
    }
}

fn action(object: u32, from: PlanarPose, to: PlanarPose) -> PlannedAction {
    PlannedAction {
        object,
        kind: "pick_and_place".into(),
        shape: BoxPose {
            center: [from.position[0], from.position[1], 0.05],
            size: [0.06, 0.06, 0.1],
            yaw: 0.0,
        },
        from,
        to,
        arm: "left".into(),
        waypoints: Vec::new(),
        gain: 0.1,
    }
}

/// A scene that has planned iteration 1: move object 0 to (-0.2, 0.2), then object 1 to
/// (0.2, 0.2).
fn planned_scene() -> Scene {
    let world = WorldModel::new(Point3::new(-0.4, 0.0, 0.0), Point3::new(0.4, 0.6, 0.3), 0.02).unwrap();
    let plan = PlanReport {
        status: "planned".into(),
        target_object: None,
        actions: vec![
            action(0, pose(-0.1, 0.3), pose(-0.2, 0.2)),
            action(1, pose(0.1, 0.3), pose(0.2, 0.2)),
        ],
        info_gain: 0.2,
        horizon_used: 2,
        samples: SampleCounts {
            target: 100,
            hidden: 100,
        },
        moves_considered: 10,
        timings_ms: PlanTimings {
            perceive: 0.0,
            map: 0.0,
            sample: 0.0,
            plan: 0.0,
            total: 0.0,
        },
    };
    let record = SceneRecord {
        version: rummage_schemas::PROTOCOL_VERSION,
        scene: "shelf".into(),
        model_from_world: pose3(&Isometry3::identity()),
        model_from_camera: pose3(&Isometry3::translation(0.0, -0.5, 0.3)),
        intrinsics: camera_intrinsics(&Intrinsics::KINECT),
        extent: [-0.4, 0.0, 0.4, 0.6],
        objects: vec![object(0, -0.1), object(1, 0.1)],
        world: world_snapshot(&world),
        iteration: 1,
        observations: 1,
        last_sequence: Some(1),
        last_plan: Some(plan),
        executed_iteration: None,
        failed_moves: Vec::new(),
        executed_actions: Vec::new(),
    };
    Scene::from_record(&record).unwrap()
}

fn outcome(index: u32) -> ActionOutcome {
    ActionOutcome {
        index,
        succeeded: true,
        reached: None,
        message: String::new(),
    }
}

fn report(iteration: u64, outcomes: Vec<ActionOutcome>, manual: Vec<ManualMove>) -> ExecutedPut {
    ExecutedPut {
        version: rummage_schemas::PROTOCOL_VERSION,
        iteration,
        outcomes,
        manual,
    }
}

fn centre(scene: &Scene, id: u32) -> [f32; 2] {
    let o = scene.summary().objects.into_iter().find(|o| o.id == id).unwrap();
    [o.center[0], o.center[1]]
}

#[test]
fn issue_14_outcomes_sent_in_separate_reports_are_each_applied_once() {
    let mut scene = planned_scene();
    assert_eq!(scene.executed(&report(1, vec![outcome(0)], Vec::new())), Ok(1));
    assert_eq!(centre(&scene, 0), [-0.2, 0.2]);
    // The next index, in a report of its own: applied (it used to be dropped).
    assert_eq!(scene.executed(&report(1, vec![outcome(1)], Vec::new())), Ok(1));
    assert_eq!(centre(&scene, 1), [0.2, 0.2]);
    // Either again, or both at once: nothing more happens.
    assert_eq!(
        scene.executed(&report(1, vec![outcome(0), outcome(1)], Vec::new())),
        Ok(0)
    );
    assert_eq!(scene.executed(&report(1, vec![outcome(1)], Vec::new())), Ok(0));
    assert_eq!(centre(&scene, 0), [-0.2, 0.2]);
    // The per-index progress survives the durable record.
    let restored = Scene::from_record(&scene.record().unwrap()).unwrap();
    assert_eq!(restored.record(), scene.record());
    let mut restored = restored;
    assert_eq!(restored.executed(&report(1, vec![outcome(0)], Vec::new())), Ok(0));
}

#[test]
fn issue_14_a_repeated_report_changes_nothing_and_a_manual_move_is_always_applied() {
    let mut scene = planned_scene();
    let first = report(1, vec![outcome(0)], Vec::new());
    assert_eq!(scene.executed(&first), Ok(1));
    let before = scene.record();
    assert_eq!(scene.executed(&first), Ok(0));
    assert_eq!(scene.record(), before, "a repeated report changes nothing");
    // A later report for the same iteration with a person's move: applied, as documented.
    let manual = ManualMove {
        object: 1,
        to: pose(0.3, 0.4),
    };
    assert_eq!(
        scene.executed(&report(1, Vec::new(), vec![manual.clone()])),
        Ok(1)
    );
    assert_eq!(centre(&scene, 1), [0.3, 0.4]);
    // Sent again, it puts the object where it already is.
    assert_eq!(scene.executed(&report(1, Vec::new(), vec![manual])), Ok(1));
    assert_eq!(centre(&scene, 1), [0.3, 0.4]);
}

#[test]
fn issue_14_outcomes_for_another_plan_or_action_are_refused() {
    let mut scene = planned_scene();
    assert!(scene.executed(&report(2, vec![outcome(0)], Vec::new())).is_err());
    assert!(scene.executed(&report(1, vec![outcome(2)], Vec::new())).is_err());
    // A refused report applies none of its outcomes.
    assert!(
        scene
            .executed(&report(1, vec![outcome(0), outcome(5)], Vec::new()))
            .is_err()
    );
    assert_eq!(centre(&scene, 0), [-0.1, 0.3]);
    assert_eq!(scene.executed(&report(1, vec![outcome(0)], Vec::new())), Ok(1));
}
