//! The daemon and its clients in one process over loopback Zenoh (issue 6): round trips,
//! observe-and-plan, parallel scenes, events, liveliness, reset.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Duration;

use rummage_client::schemas::bus::{ErrorCode, EventKind};
use rummage_client::schemas::plan::{MoveKind, PlanStatus};
use rummage_client::{Client, SceneId};
use rummage_tests::daemon::{InProcess, client_config, config, fixture_observation, free_port, small_plan};

async fn daemon() -> (InProcess, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let daemon = InProcess::start(config(free_port(), dir.path())).await;
    (daemon, dir)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_6_observe_then_plan_round_trip() {
    let (daemon, _dir) = daemon().await;
    let client = Client::connect(client_config(&daemon.endpoint)).await.unwrap();
    let scene = SceneId::new("kitchen").unwrap();
    let mut events = client.events(Some(&scene)).await.unwrap();
    client.observe(&scene, &fixture_observation(7)).await.unwrap();
    // The plan names the observation, so it waits until it is integrated.
    let reply = client
        .plan(
            &scene,
            &rummage_client::schemas::bus::PlanRequest {
                after_sequence: Some(7),
                ..small_plan()
            },
        )
        .await
        .unwrap();
    assert_eq!(reply.iteration, 1);
    assert_eq!(reply.observation_sequence, 7);
    assert_eq!(reply.plan.status, PlanStatus::Planned);
    assert!(reply.plan.info_gain > 0.0);
    let laptop = &reply.plan.actions[0];
    assert_eq!(laptop.kind, MoveKind::Push, "the laptop is only pushed");

    let first = tokio::time::timeout(Duration::from_secs(10), events.next())
        .await
        .unwrap()
        .unwrap()
        .unwrap();
    assert!(
        matches!(first.event, EventKind::ObservationIntegrated { sequence: 7, objects, .. } if objects >= 2),
        "{first:?}"
    );

    let world = client.world(&scene, true).await.unwrap();
    assert_eq!(world.summary.observations, 1);
    assert_eq!(world.summary.last_sequence, Some(7));
    assert_eq!(world.summary.last_plan.as_ref(), Some(&reply.plan));
    assert!(world.snapshot.is_some());
    assert!(world.summary.hidden_fraction > 0.0 && world.summary.hidden_fraction < 1.0);

    // A stale sequence is refused; the scene is untouched.
    let err = client
        .observe_and_plan(&scene, fixture_observation(3), small_plan())
        .await
        .unwrap_err();
    assert_eq!(err.code(), Some(ErrorCode::InvalidParameter), "{err}");

    let status = client.status().await.unwrap();
    assert_eq!(status.len(), 1);
    assert_eq!(status[0].requests.observations, 1);
    assert_eq!(status[0].requests.plans, 1);
    assert_eq!(status[0].requests.errors, 1);
    assert_eq!(status[0].scenes[0].scene, "kitchen");
    client.close().await.unwrap();
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_6_observe_and_plan_in_one_query_then_report_and_reset() {
    let (daemon, _dir) = daemon().await;
    let client = Client::connect(client_config(&daemon.endpoint)).await.unwrap();
    let scene = SceneId::new("one-trip").unwrap();
    let reply = client
        .observe_and_plan(&scene, fixture_observation(1), small_plan())
        .await
        .unwrap();
    assert_eq!((reply.iteration, reply.observation_sequence), (1, 1));
    assert_eq!(reply.plan.status, PlanStatus::Planned);

    // The robot did the first action: the model moves the object.
    let action = reply.plan.actions[0].clone();
    let report = rummage_client::schemas::bus::ExecutedPut {
        version: rummage_client::schemas::PROTOCOL_VERSION,
        iteration: reply.iteration,
        outcomes: vec![rummage_client::schemas::bus::ActionOutcome {
            index: 0,
            succeeded: true,
            reached: None,
            message: String::new(),
        }],
        manual: Vec::new(),
    };
    let mut events = client.events(Some(&scene)).await.unwrap();
    client.report(&scene, &report).await.unwrap();
    let applied = tokio::time::timeout(Duration::from_secs(10), events.next())
        .await
        .unwrap()
        .unwrap()
        .unwrap();
    assert!(
        matches!(
            applied.event,
            EventKind::Executed {
                iteration: 1,
                applied: 1
            }
        ),
        "{applied:?}"
    );
    let world = client.world(&scene, false).await.unwrap();
    let moved = world
        .summary
        .objects
        .iter()
        .find(|o| o.id == action.object)
        .unwrap();
    assert!((moved.center[0] - action.to.position[0]).abs() < 1e-5);
    assert!((moved.center[1] - action.to.position[1]).abs() < 1e-5);

    let reset = client.reset(&scene).await.unwrap();
    assert!(reset.existed);
    let err = client.world(&scene, false).await.unwrap_err();
    assert_eq!(err.code(), Some(ErrorCode::UnknownScene));
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_6_two_scenes_in_parallel_from_two_clients() {
    let (daemon, _dir) = daemon().await;
    let mut tasks = Vec::new();
    for name in ["left-fridge", "right-fridge"] {
        let endpoint = daemon.endpoint.clone();
        tasks.push(tokio::spawn(async move {
            let client = Client::connect(client_config(&endpoint)).await.unwrap();
            let scene = SceneId::new(name).unwrap();
            let reply = client
                .observe_and_plan(&scene, fixture_observation(1), small_plan())
                .await
                .unwrap();
            (reply.scene, reply.iteration, reply.plan.status)
        }));
    }
    let mut results = Vec::new();
    for t in tasks {
        results.push(t.await.unwrap());
    }
    results.sort();
    assert_eq!(
        results,
        vec![
            ("left-fridge".to_string(), 1, PlanStatus::Planned),
            ("right-fridge".to_string(), 1, PlanStatus::Planned)
        ]
    );
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_6_liveliness_is_seen_and_lost() {
    let (daemon, _dir) = daemon().await;
    let endpoint = daemon.endpoint.clone();
    // A peer of its own, listening, so it outlives the daemon's session.
    let watcher = Client::connect(client_config(&endpoint)).await.unwrap();
    let id = format!("test-{}", endpoint.rsplit(':').next().unwrap());
    assert_eq!(watcher.daemons().await.unwrap(), vec![id.clone()]);
    daemon.stop().await;
    let deadline = std::time::Instant::now() + Duration::from_secs(10);
    loop {
        let seen = watcher.daemons().await.unwrap_or_default();
        if !seen.contains(&id) {
            break;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "the token outlived the daemon"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// Issue 19: a plan naming the observation just put plans on that observation, even when
/// the scene's last sequence is already past it (its source started over after a quiet
/// gap). The put is decoded before it is queued to its scene, and such a plan used to pass
/// the sequence wait at once and plan on the world before the put.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_19_a_plan_after_a_restarted_sequence_waits_for_its_put() {
    let dir = tempfile::tempdir().unwrap();
    let mut c = config(free_port(), dir.path());
    c.limits.sequence_restart_ms = 200;
    let daemon = InProcess::start(c).await;
    // JSON: the cloud takes long to decode, so a plan overtaking it would show.
    let client = Client::connect(rummage_client::ClientConfig {
        encoding: rummage_client::schemas::Encoding::Json,
        ..client_config(&daemon.endpoint)
    })
    .await
    .unwrap();
    let scene = SceneId::new("restarted").unwrap();
    let after = |sequence| rummage_client::schemas::bus::PlanRequest {
        after_sequence: Some(sequence),
        ..small_plan()
    };
    let (before, restarted) = (fixture_observation(1000), fixture_observation(1));
    client.observe(&scene, &before).await.unwrap();
    let first = client.plan(&scene, &after(1000)).await.unwrap();
    assert_eq!(first.observation_sequence, 1000);
    // Quiet for longer than the restart gap: sequence 1 is the source starting over.
    tokio::time::sleep(Duration::from_millis(400)).await;
    client.observe(&scene, &restarted).await.unwrap();
    let reply = client.plan(&scene, &after(1)).await.unwrap();
    assert_eq!(
        reply.observation_sequence, 1,
        "the plan after sequence 1 ran on the world before that put"
    );
    assert_eq!(reply.iteration, 2);
    client.close().await.unwrap();
    daemon.stop().await;
}
