//! The scene's executed-report rule (issue 14): outcomes accumulate per action index of the
//! latest plan, idempotent by index; manual moves are absolute and always applied.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test fails loudly on bad data

use rummage_schemas::bus::{ActionOutcome, ExecutedPut, ManualMove};
use rummage_schemas::perception::ObjectInfo;
use rummage_schemas::plan::{
    BoxPose, MoveKind, PlanReport, PlanStatus, PlanTimings, PlanarPose, PlannedAction, SampleCounts,
};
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
        kind: MoveKind::PickAndPlace,
        shape: BoxPose {
            center: [from.position[0], from.position[1], 0.05],
            size: [0.06, 0.06, 0.1],
            yaw: 0.0,
        },
        from,
        to,
        arm: rummage_schemas::plan::Arm::Left,
        waypoints: Vec::new(),
        gain: 0.1,
    }
}

/// A scene that has planned iteration 1: move object 0 to (-0.2, 0.2), then object 1 to
/// (0.2, 0.2).
fn planned_scene() -> Scene {
    let world = WorldModel::new(Point3::new(-0.4, 0.0, 0.0), Point3::new(0.4, 0.6, 0.3), 0.02).unwrap();
    let plan = PlanReport {
        status: PlanStatus::Planned,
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
        timings_ms: PlanTimings::default(),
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
fn issue_17_reported_poses_that_are_not_finite_or_far_off_the_support_are_refused() {
    let mut scene = planned_scene();
    let before = scene.record();
    let bad = |position: [f32; 3], yaw: f32| PlanarPose { position, yaw };
    for to in [
        bad([f32::NAN, 0.2, 0.0], 0.0),
        bad([0.1, f32::INFINITY, 0.0], 0.0),
        bad([1e38, 0.2, 0.0], 0.0),
        bad([0.1, 0.2, 0.0], f32::NEG_INFINITY),
    ] {
        let manual = ManualMove {
            object: 1,
            to: to.clone(),
        };
        let e = scene.executed(&report(1, Vec::new(), vec![manual])).unwrap_err();
        assert!(
            matches!(
                e,
                super::RequestError::InvalidParameter(crate::daemon::ParameterError::Executed(
                    crate::daemon::ExecutedError::ReportedPose { .. }
                ))
            ),
            "{to:?}: {e:?}"
        );
        let mut reached = outcome(0);
        reached.succeeded = false;
        reached.reached = Some(to.clone());
        let e = scene.executed(&report(1, vec![reached], Vec::new())).unwrap_err();
        assert!(
            matches!(
                e,
                super::RequestError::InvalidParameter(crate::daemon::ParameterError::Executed(
                    crate::daemon::ExecutedError::ReportedPose { .. }
                ))
            ),
            "{to:?}: {e:?}"
        );
    }
    assert_eq!(scene.record(), before, "nothing applied, nothing stored");
    // A pose on the support still goes through.
    let manual = ManualMove {
        object: 1,
        to: pose(0.3, 0.4),
    };
    assert_eq!(scene.executed(&report(1, Vec::new(), vec![manual])), Ok(1));
}

#[test]
fn issue_17_a_report_of_too_many_moves_is_refused_before_any_work() {
    let mut scene = planned_scene();
    let before = scene.record();
    let manual: Vec<ManualMove> = (0..super::scene::MAX_REPORT_MOVES + 1)
        .map(|_| ManualMove {
            object: 1,
            to: pose(0.3, 0.4),
        })
        .collect();
    let e = scene.executed(&report(1, Vec::new(), manual)).unwrap_err();
    assert_eq!(
        e,
        super::RequestError::InvalidParameter(crate::daemon::ParameterError::Executed(
            crate::daemon::ExecutedError::TooManyMoves(super::scene::MAX_REPORT_MOVES + 1)
        ))
    );
    assert_eq!(scene.record(), before);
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

pub(crate) mod engine_panic {
    //! An engine panic during an observation (issue 15): the scene and its stored record
    //! stay as they were, and the request is answered with the `internal` error.

    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::time::Duration;

    use rummage_engine::math::Point3;
    use rummage_engine::perception::XyzRgbCloud;
    use rummage_engine::testing::scene::{block, board, camera, render};
    use rummage_schemas::bus::ObservationPut;
    use rummage_schemas::cloud::{PointCloud2, PointField};
    use rummage_schemas::keys::SceneId;
    use tokio_util::task::TaskTracker;

    use crate::daemon::actor::SceneContext;
    use crate::daemon::scenes::ScenesConfig;
    use crate::daemon::stats::Stats;
    use crate::daemon::{ObservationLimits, RequestError, Scenes};
    use crate::store::SceneStore;
    use crate::wire::pose3;

    /// The engine hook: a bug that strikes observation 666.
    fn panic_on_666(put: &ObservationPut) {
        assert_ne!(put.sequence, 666, "an engine bug");
    }

    /// A shelf board with two boxes, seen from above and in front.
    pub(crate) fn observation(sequence: u64) -> ObservationPut {
        let pose = camera(Point3::new(0.0, -0.5, 0.45), 30.0, 0.0);
        let scene = [
            board(1.2, 1.2),
            block(-0.15, 0.3, 0.06, 0.06, 0.12, [255, 0, 0]),
            block(0.15, 0.3, 0.06, 0.06, 0.12, [0, 255, 0]),
        ];
        let rendered = render(&scene, &pose, 160, 120, false, 1);
        let cloud = PointCloud2 {
            height: rendered.height,
            width: rendered.width,
            fields: XyzRgbCloud::FIELDS
                .iter()
                .map(|f| PointField {
                    name: f.name.into(),
                    offset: f.offset,
                    datatype: f.datatype,
                    count: 1,
                })
                .collect(),
            is_bigendian: false,
            point_step: XyzRgbCloud::POINT_STEP,
            row_step: rendered.width * XyzRgbCloud::POINT_STEP,
            data: rendered.data,
            is_dense: false,
        };
        ObservationPut {
            version: rummage_schemas::PROTOCOL_VERSION,
            sequence,
            stamp_ns: sequence,
            cloud,
            world_from_camera: Some(pose3(&pose)),
            intrinsics: None,
            workspace: None,
        }
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn issue_15_an_engine_panic_during_an_observation_loses_nothing_stored() {
        let dir = tempfile::tempdir().unwrap();
        let store = Arc::new(SceneStore::open(dir.path()).unwrap());
        let (events, _events) = tokio::sync::mpsc::channel(64);
        let cx = SceneContext {
            store: store.clone(),
            stats: Arc::new(Stats::default()),
            events,
            limits: ObservationLimits {
                max_points: 1_000_000,
                resolution: 0.01,
                margin: 0.01,
                max_range: 1.5,
                incremental: true,
                pixel_stride: 1,
            },
            sequence_restart: Duration::from_secs(5),
            cpu: crate::daemon::Cores::new(2).expect("two engine threads"),
            hooks: crate::daemon::actor::EngineHooks {
                observe: Some(panic_on_666),
                ..Default::default()
            },
            viz: None,
        };
        let config = ScenesConfig {
            id: "test".into(),
            mailbox: 8,
            max_scenes: 4,
            queued_bytes: (1 << 30, 1 << 28),
            observation_wait: Duration::from_secs(30),
        };
        let scenes = Scenes::new(config, cx, TaskTracker::new(), Vec::new());
        let id = SceneId::new("shelf").unwrap();

        Scenes::outcome(scenes.observe(&id, observation(1)).unwrap())
            .await
            .unwrap();
        let stored = store
            .get("shelf")
            .unwrap()
            .expect("the first observation is stored");

        let e = Scenes::outcome(scenes.observe(&id, observation(666)).unwrap())
            .await
            .unwrap_err();
        assert!(matches!(e, RequestError::Internal(_)), "{e:?}");
        assert_eq!(
            store.get("shelf").unwrap().as_ref(),
            Some(&stored),
            "the stored record is untouched"
        );
        let world = scenes.world(&id, false).await.expect("the scene still answers");
        assert_eq!(
            (world.summary.observations, world.summary.last_sequence),
            (1, Some(1))
        );

        // It goes on from where it was.
        Scenes::outcome(scenes.observe(&id, observation(2)).unwrap())
            .await
            .unwrap();
        let stored = store.get("shelf").unwrap().unwrap();
        assert_eq!((stored.observations, stored.last_sequence), (2, Some(2)));
    }

    /// The engine hook: observations 10 to 17 take 60 ms each.
    fn slow_from_10(put: &ObservationPut) {
        if (10..=17).contains(&put.sequence) {
            std::thread::sleep(Duration::from_millis(60));
        }
    }

    /// The daemon's teardown: the stop signal lets go of the scenes, and a scene's task
    /// does the work already queued to it before it ends (it used to refuse it on a second
    /// stop signal), its results stored; the teardown waits for that within its grace.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn issue_15_on_shutdown_a_scene_does_its_queued_work_and_stores_it() {
        let dir = tempfile::tempdir().unwrap();
        let store = Arc::new(SceneStore::open(dir.path()).unwrap());
        let controller = crate::controller::TaskController::new();
        let cx = SceneContext {
            hooks: crate::daemon::actor::EngineHooks {
                observe: Some(slow_from_10),
                ..Default::default()
            },
            ..context(store.clone())
        };
        let scenes = Scenes::new(
            scenes_config(4, Duration::from_secs(30)),
            cx,
            controller.tracker().clone(),
            Vec::new(),
        );
        let id = SceneId::new("shelf").unwrap();
        Scenes::outcome(scenes.observe(&id, observation(1)).unwrap())
            .await
            .unwrap();
        let queued: Vec<_> = (10..=17)
            .map(|sequence| scenes.observe(&id, observation(sequence)).unwrap())
            .collect();
        // What the bus loops do on the stop signal: let go of the scenes.
        drop(scenes);
        let teardown = controller.terminate(Duration::from_secs(10)).await;
        assert_eq!(teardown, crate::controller::Teardown::Finished);
        for pending in queued {
            Scenes::outcome(pending)
                .await
                .expect("work queued before the stop is done, not refused");
        }
        let stored = store.get("shelf").unwrap().unwrap();
        assert_eq!((stored.observations, stored.last_sequence), (9, Some(17)));
    }

    /// What the test scenes share: `store`, the default limits, two cores, no hooks.
    pub(crate) fn context(store: Arc<SceneStore>) -> SceneContext {
        let (events, _) = tokio::sync::mpsc::channel(64);
        SceneContext {
            store,
            stats: Arc::new(Stats::default()),
            events,
            limits: ObservationLimits::default(),
            sequence_restart: Duration::from_secs(5),
            cpu: crate::daemon::Cores::new(2).expect("two engine threads"),
            hooks: Default::default(),
            viz: None,
        }
    }

    /// At most `max_scenes`, waiting `wait` for a named observation, 8 requests a scene,
    /// 1 GiB of queued clouds (256 MiB a scene).
    pub(crate) fn scenes_config(max_scenes: usize, wait: Duration) -> ScenesConfig {
        ScenesConfig {
            id: "test".into(),
            mailbox: 8,
            max_scenes,
            queued_bytes: (1 << 30, 1 << 28),
            observation_wait: wait,
        }
    }

    /// Scenes over `store`, at most `max_scenes`, waiting `wait` for a named observation.
    pub(crate) fn scenes_of(store: Arc<SceneStore>, max_scenes: usize, wait: Duration) -> Scenes {
        Scenes::new(
            scenes_config(max_scenes, wait),
            context(store),
            TaskTracker::new(),
            Vec::new(),
        )
    }

    /// Observes `sequence` into scene `name`, waiting for up to 5 s (the slots of scenes
    /// without state come free within a second) while the daemon says its table is full.
    async fn observe_when_a_slot_is_free(
        scenes: &Scenes,
        name: &str,
        sequence: u64,
    ) -> Result<rummage_engine::scene::Integrated, RequestError> {
        let id = SceneId::new(name).unwrap();
        let started = std::time::Instant::now();
        loop {
            match scenes.observe(&id, observation(sequence)) {
                Ok(pending) => return Scenes::outcome(pending).await,
                Err(RequestError::TooManyScenes { .. }) if started.elapsed() < Duration::from_secs(5) => {
                    tokio::time::sleep(Duration::from_millis(100)).await;
                }
                Err(e) => return Err(e),
            }
        }
    }

    /// Plans `request` in scene `name`, waiting for up to 5 s while the daemon says its
    /// table is full (as [`observe_when_a_slot_is_free`]).
    async fn plan_when_a_slot_is_free(
        scenes: &Scenes,
        name: &str,
        request: rummage_schemas::bus::PlanRequest,
    ) -> Result<rummage_schemas::bus::PlanReply, RequestError> {
        let id = SceneId::new(name).unwrap();
        let started = std::time::Instant::now();
        loop {
            match scenes.plan(&id, request.clone()).await {
                Err(RequestError::TooManyScenes { .. }) if started.elapsed() < Duration::from_secs(5) => {
                    tokio::time::sleep(Duration::from_millis(100)).await;
                }
                other => return other,
            }
        }
    }

    /// Item 7: a name that never got state (a refused cloud, a plan that waited in vain for
    /// its observation) holds no scene slot, and a reset frees one.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn issue_17_names_without_state_hold_no_scene_slot() {
        let dir = tempfile::tempdir().unwrap();
        let store = Arc::new(SceneStore::open(dir.path()).unwrap());
        let scenes = scenes_of(store, 2, Duration::from_millis(200));
        observe_when_a_slot_is_free(&scenes, "kept", 1).await.unwrap();

        // A cloud of NaN points: `bad_cloud`.
        let mut bad = observation(1);
        bad.cloud.data.fill(0xff);
        let refused = Scenes::outcome(
            scenes
                .observe(&SceneId::new("refused").unwrap(), bad.clone())
                .unwrap(),
        )
        .await
        .unwrap_err();
        assert!(matches!(refused, RequestError::BadCloud(_)), "{refused:?}");
        // A plan on a new name that waits for an observation that never comes.
        let waiting = rummage_schemas::bus::PlanRequest {
            after_sequence: Some(5),
            ..rummage_schemas::bus::PlanRequest::for_target([0.04, 0.04, 0.1])
        };
        // The refused name's task retires just after its reply, so this may briefly find
        // the table full.
        let timed_out = plan_when_a_slot_is_free(&scenes, "waited", waiting)
            .await
            .unwrap_err();
        assert!(
            matches!(timed_out, RequestError::ObservationTimeout { .. }),
            "{timed_out:?}"
        );
        // A plan that brings a refused cloud.
        let brought = rummage_schemas::bus::PlanRequest {
            observation: Some(bad),
            ..rummage_schemas::bus::PlanRequest::for_target([0.04, 0.04, 0.1])
        };
        let brought = plan_when_a_slot_is_free(&scenes, "brought", brought).await;
        assert!(matches!(brought, Err(RequestError::BadCloud(_))), "{brought:?}");

        // Three names without state, one scene with it, two slots: a new scene gets in.
        observe_when_a_slot_is_free(&scenes, "second", 1)
            .await
            .expect("the names without state hold no slot");
        // The table is full of scenes with state now.
        let full = scenes.observe(&SceneId::new("third").unwrap(), observation(1));
        assert!(
            matches!(full, Err(RequestError::TooManyScenes { .. })),
            "{full:?}"
        );
        // A reset frees its slot.
        assert!(
            scenes
                .reset(&SceneId::new("kept").unwrap())
                .await
                .unwrap()
                .existed
        );
        observe_when_a_slot_is_free(&scenes, "third", 1)
            .await
            .expect("a reset frees a slot");
        let names: Vec<String> = scenes.status().scenes.into_iter().map(|b| b.scene).collect();
        assert_eq!(names, ["second", "third"]);
    }

    /// The gate an executed report waits at on the engine thread (item 6's test), and what
    /// the report saw there.
    static GATE: (std::sync::Mutex<bool>, std::sync::Condvar) =
        (std::sync::Mutex::new(false), std::sync::Condvar::new());
    static AT_GATE: AtomicBool = AtomicBool::new(false);
    static GATE_TIMED_OUT: AtomicBool = AtomicBool::new(false);

    /// The executed hook: waits (at most 10 s) until the test opens [`GATE`].
    fn wait_at_the_gate(_: &rummage_schemas::bus::ExecutedPut) {
        AT_GATE.store(true, Ordering::SeqCst);
        let (open, changed) = &GATE;
        let guard = open.lock().unwrap_or_else(|p| p.into_inner());
        let (_guard, waited) = changed
            .wait_timeout_while(guard, Duration::from_secs(10), |open| !*open)
            .unwrap_or_else(|p| p.into_inner());
        if waited.timed_out() {
            GATE_TIMED_OUT.store(true, Ordering::SeqCst);
        }
    }

    /// Item 6: a scene's executed report is applied on the blocking pool, never on an async
    /// worker, so other scenes answer while it runs. On one async thread (this test's
    /// runtime) a report applied in place would hold that thread until the gate timed out.
    #[tokio::test(flavor = "current_thread")]
    async fn issue_17_an_executed_report_never_holds_an_async_worker() {
        let dir = tempfile::tempdir().unwrap();
        let store = Arc::new(SceneStore::open(dir.path()).unwrap());
        let cx = SceneContext {
            hooks: crate::daemon::actor::EngineHooks {
                executed: Some(wait_at_the_gate),
                ..Default::default()
            },
            ..context(store)
        };
        let scenes = Scenes::new(
            scenes_config(4, Duration::from_secs(30)),
            cx,
            TaskTracker::new(),
            Vec::new(),
        );
        let (held, free) = (SceneId::new("held").unwrap(), SceneId::new("free").unwrap());
        for id in [&held, &free] {
            Scenes::outcome(scenes.observe(id, observation(1)).unwrap())
                .await
                .unwrap();
        }
        let pending = scenes
            .executed(&held, super::report(0, Vec::new(), Vec::new()))
            .unwrap();
        while !AT_GATE.load(Ordering::SeqCst) {
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
        let world = scenes.world(&free, false).await.unwrap();
        assert_eq!(world.summary.last_sequence, Some(1));
        assert!(
            !GATE_TIMED_OUT.load(Ordering::SeqCst),
            "the other scene answered only after the report let go of the async thread"
        );
        *GATE.0.lock().unwrap() = true;
        GATE.1.notify_all();
        // The report itself is answered: an empty one applies nothing.
        assert_eq!(Scenes::outcome(pending).await.unwrap(), 0);
    }

    /// Item 9: the clouds queued are bounded by bytes, per scene and in all, and a cloud
    /// past either budget is refused as `busy`; the budget comes back once a cloud is done.
    /// On one async thread the scenes cannot take a cloud off their queue between the
    /// puts below, so what is queued is exactly what was put.
    #[tokio::test(flavor = "current_thread")]
    async fn issue_17_queued_clouds_are_bounded_by_bytes_per_scene_and_in_all() {
        let dir = tempfile::tempdir().unwrap();
        let store = Arc::new(SceneStore::open(dir.path()).unwrap());
        let cloud = observation(1).cloud.data.len();
        let config = ScenesConfig {
            mailbox: 32,
            queued_bytes: (cloud * 3, cloud * 2),
            ..scenes_config(4, Duration::from_secs(30))
        };
        let scenes = Scenes::new(config, context(store), TaskTracker::new(), Vec::new());
        let (a, b) = (SceneId::new("a").unwrap(), SceneId::new("b").unwrap());
        let a1 = scenes.observe(&a, observation(1)).unwrap();
        let a2 = scenes.observe(&a, observation(2)).unwrap();
        let e = scenes.observe(&a, observation(3)).unwrap_err();
        assert!(
            matches!(
                e,
                RequestError::OverBudget {
                    whose: "the scene's",
                    ..
                }
            ),
            "{e:?}"
        );
        assert_eq!(e.code(), rummage_schemas::bus::ErrorCode::Busy);
        let b1 = scenes.observe(&b, observation(1)).unwrap();
        let e = scenes.observe(&b, observation(2)).unwrap_err();
        assert!(
            matches!(
                e,
                RequestError::OverBudget {
                    whose: "the daemon's",
                    ..
                }
            ),
            "{e:?}"
        );
        // A plan that brings a cloud is charged the same way.
        let brings = rummage_schemas::bus::PlanRequest {
            observation: Some(observation(2)),
            ..rummage_schemas::bus::PlanRequest::for_target([0.04, 0.04, 0.1])
        };
        let e = scenes.plan(&b, brings).await.unwrap_err();
        assert!(matches!(e, RequestError::OverBudget { .. }), "{e:?}");
        for pending in [a1, a2, b1] {
            Scenes::outcome(pending).await.unwrap();
        }
        // Integrated clouds hold nothing of the budgets.
        let a3 = scenes.observe(&a, observation(3)).unwrap();
        let b2 = scenes.observe(&b, observation(2)).unwrap();
        Scenes::outcome(a3).await.unwrap();
        Scenes::outcome(b2).await.unwrap();
    }

    /// A plan's own observation and the plan are stored in one write after both (issue
    /// 19); when the plan fails after the observation was integrated (its deadline), the
    /// observation is stored all the same before the error reply.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn issue_19_a_plans_observation_is_stored_with_it_or_alone() {
        let dir = tempfile::tempdir().unwrap();
        let store = Arc::new(SceneStore::open(dir.path()).unwrap());
        let scenes = scenes_of(store.clone(), 4, Duration::from_secs(30));
        let id = SceneId::new("stored").unwrap();
        let planned = scenes
            .plan(
                &id,
                rummage_schemas::bus::PlanRequest {
                    observation: Some(observation(1)),
                    target_samples: 500,
                    placement_samples: 5,
                    deadline_ms: 60_000,
                    ..rummage_schemas::bus::PlanRequest::for_target([0.04, 0.04, 0.1])
                },
            )
            .await
            .unwrap();
        let record = store.get("stored").unwrap().unwrap();
        assert_eq!(
            (record.last_sequence, record.iteration),
            (Some(1), planned.iteration)
        );
        // A deadline of 1 ms cannot be met: the reply is an error, the observation stays.
        let late = scenes
            .plan(
                &id,
                rummage_schemas::bus::PlanRequest {
                    observation: Some(observation(2)),
                    deadline_ms: 1,
                    ..rummage_schemas::bus::PlanRequest::for_target([0.04, 0.04, 0.1])
                },
            )
            .await
            .unwrap_err();
        assert!(matches!(late, RequestError::Deadline(1)), "{late:?}");
        let record = store.get("stored").unwrap().unwrap();
        assert_eq!(
            (record.last_sequence, record.iteration),
            (Some(2), planned.iteration)
        );
    }

    /// Item 13: a source whose sequence goes back (a robot restarted, its clock stepped
    /// back) is refused while it streams on, and taken as starting over once the scene has
    /// been quiet for `limits.sequence_restart_ms`; it is not locked out until a reset.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn issue_17_a_source_that_starts_its_sequence_over_is_not_locked_out() {
        let dir = tempfile::tempdir().unwrap();
        let store = Arc::new(SceneStore::open(dir.path()).unwrap());
        // The gap is long beside what storing one observation and decoding the next take
        // in a debug build on a loaded machine (a CI run took over 300 ms between them).
        let cx = SceneContext {
            sequence_restart: Duration::from_secs(2),
            ..context(store)
        };
        let scenes = Scenes::new(
            scenes_config(4, Duration::from_secs(30)),
            cx,
            TaskTracker::new(),
            Vec::new(),
        );
        let id = SceneId::new("restarted").unwrap();
        let observe = |sequence| Scenes::outcome(scenes.observe(&id, observation(sequence)).unwrap());
        observe(1_000).await.unwrap();
        // Right after, an older number is a late or repeated put: refused.
        let e = observe(5).await.unwrap_err();
        assert!(
            matches!(
                e,
                RequestError::InvalidParameter(crate::daemon::ParameterError::Scene(
                    rummage_engine::scene::SceneError::OldSequence {
                        sequence: 5,
                        latest: 1_000
                    }
                ))
            ),
            "{e:?}"
        );
        // After a quiet gap it is the source starting over.
        tokio::time::sleep(Duration::from_millis(2_500)).await;
        observe(5).await.expect("taken as a restart");
        let world = scenes.world(&id, false).await.unwrap();
        assert_eq!(
            (world.summary.last_sequence, world.summary.observations),
            (Some(5), 2),
            "the world model is kept"
        );
        // And ordering goes on from the new sequence.
        assert!(observe(4).await.is_err());
        observe(6).await.unwrap();
    }

    /// Flips one bit inside the stored record of `scene` (past its tag and checksum).
    fn flip_a_bit(dir: &std::path::Path, scene: &str) {
        use redb::ReadableTable;
        let table: redb::TableDefinition<&str, &[u8]> = redb::TableDefinition::new("scenes");
        let db = redb::Database::create(dir.join("scenes.redb")).unwrap();
        let txn = db.begin_write().unwrap();
        {
            let mut t = txn.open_table(table).unwrap();
            let mut bytes = t.get(scene).unwrap().unwrap().value().to_vec();
            let at = bytes.len() / 2;
            bytes[at] ^= 0x10;
            t.insert(scene, bytes.as_slice()).unwrap();
        }
        txn.commit().unwrap();
    }

    /// A record whose bytes changed is caught by its checksum, kept aside, reported, and
    /// its scene refused until an explicit reset; nothing overwrites it meanwhile.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn issue_17_a_corrupted_record_is_quarantined_until_reset() {
        let dir = tempfile::tempdir().unwrap();
        {
            let store = SceneStore::open(dir.path()).unwrap();
            let scene = crate::daemon::Scene::new("shelf");
            let mut scene = scene;
            let limits = ObservationLimits::default();
            scene.observe(&observation(1), &limits, Duration::MAX).unwrap();
            store.put(&scene.record().unwrap()).unwrap();
        }
        flip_a_bit(dir.path(), "shelf");

        let store = Arc::new(SceneStore::open(dir.path()).unwrap());
        let loaded = store.load_all().unwrap();
        let reason = match loaded.as_slice() {
            [Err(u)] => {
                assert_eq!(u.scene, "shelf");
                assert!(
                    matches!(u.reason, crate::store::RecordError::Checksum { .. }),
                    "{:?}",
                    u.reason
                );
                u.reason.to_string()
            }
            other => panic!("expected one unreadable record, got {other:?}"),
        };
        store.quarantine("shelf").unwrap();
        let kept = store.quarantined("shelf").unwrap().expect("kept aside");

        let (events, mut events_rx) = tokio::sync::mpsc::channel(64);
        let cx = SceneContext {
            store: store.clone(),
            stats: Arc::new(Stats::default()),
            events,
            limits: ObservationLimits::default(),
            sequence_restart: Duration::from_secs(5),
            cpu: crate::daemon::Cores::new(2).expect("two engine threads"),
            hooks: Default::default(),
            viz: None,
        };
        let config = ScenesConfig {
            id: "test".into(),
            mailbox: 8,
            max_scenes: 4,
            queued_bytes: (1 << 30, 1 << 28),
            observation_wait: Duration::from_secs(30),
        };
        let id = SceneId::new("shelf").unwrap();
        let scenes = Scenes::with_quarantined(
            config,
            cx,
            TaskTracker::new(),
            Vec::new(),
            std::collections::BTreeMap::from([(id.clone(), reason)]),
        );
        let event = events_rx.try_recv().expect("an error event");
        assert!(
            matches!(
                event.event,
                rummage_schemas::bus::EventKind::Error {
                    code: rummage_schemas::bus::ErrorCode::Quarantined,
                    ..
                }
            ),
            "{event:?}"
        );
        assert_eq!(scenes.status().quarantined.len(), 1);
        let refused = scenes.observe(&id, observation(2)).unwrap_err();
        assert!(matches!(refused, RequestError::Quarantined { .. }), "{refused:?}");
        assert!(matches!(
            scenes.world(&id, false).await,
            Err(RequestError::Quarantined { .. })
        ));
        assert_eq!(
            store.quarantined("shelf").unwrap().as_ref(),
            Some(&kept),
            "never overwritten"
        );

        let reset = scenes.reset(&id).await.unwrap();
        assert!(reset.existed);
        assert!(scenes.status().quarantined.is_empty());
        assert_eq!(store.quarantined("shelf").unwrap(), None);
        Scenes::outcome(scenes.observe(&id, observation(3)).unwrap())
            .await
            .unwrap();
        assert_eq!(store.get("shelf").unwrap().unwrap().last_sequence, Some(3));
    }
}

/// The daemon's default observation limits are the engine's (the simulator and
/// `plan-offline` use the engine's), so the studies measure what the daemon does.
#[test]
fn issue_15_the_daemons_default_limits_are_the_engines() {
    let config = rummage_schemas::config::DaemonConfig::default();
    let engine = rummage_engine::scene::ObservationLimits::default();
    assert_eq!(
        (
            config.limits.max_points,
            config.world.resolution,
            config.world.margin,
            config.world.max_range,
            config.world.pixel_stride as usize
        ),
        (
            engine.max_points,
            engine.resolution,
            engine.margin,
            engine.max_range,
            engine.pixel_stride
        )
    );
}

/// A pixel stride outside 1..=8 is a configuration error, before any state is opened.
#[tokio::test(flavor = "current_thread")]
async fn issue_19_a_pixel_stride_out_of_range_is_refused_as_configuration() {
    for stride in [0, 9] {
        let mut config = rummage_schemas::config::DaemonConfig::default();
        config.world.pixel_stride = stride;
        config.state_dir = Some(std::path::PathBuf::from("/nonexistent/rummage-never-opened"));
        let refused = crate::rummaged::run(config, tokio_util::sync::CancellationToken::new()).await;
        match refused {
            Err(crate::rummaged::DaemonError::Config(why)) => {
                assert!(why.contains("world.pixel_stride"), "{why}")
            }
            other => panic!("stride {stride}: {other:?}"),
        }
    }
}
