//! Several daemons behind one Zenoh router (issue 8): each owns its scenes by key
//! (`scenes = "kitchen-*"`), one client reaches both through the router, and when one
//! daemon dies its scenes end with a clear "no daemon serves scene X" at once while the
//! other's keep working.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::{Duration, Instant};

use rummage_client::schemas::plan::PlanStatus;
use rummage_client::{Client, ClientError, SceneId};
use rummage_tests::daemon::{Process, client_config, endpoint, fixture_observation, free_port, small_plan};

async fn router(port: u16) -> zenoh::Session {
    let mut c = zenoh::Config::default();
    c.insert_json5("mode", "\"router\"").unwrap();
    c.insert_json5("listen/endpoints", &format!("[\"{}\"]", endpoint(port)))
        .unwrap();
    c.insert_json5("scouting/multicast/enabled", "false").unwrap();
    c.insert_json5("scouting/gossip/enabled", "false").unwrap();
    zenoh::open(c).await.unwrap()
}

/// A daemon in client mode behind the router at `port`, owning `scenes`.
fn daemon(dir: &std::path::Path, id: &str, scenes: &str, port: u16) -> Process {
    let config = dir.join(format!("{id}.toml"));
    let state = dir.join(id);
    std::fs::write(
        &config,
        format!(
            "id = \"{id}\"\nscenes = \"{scenes}\"\nstate_dir = {state:?}\n\n[zenoh]\nmode = \"client\"\nconnect = [\"{}\"]\nlisten = []\nmulticast = false\ngossip = false\n",
            endpoint(port)
        ),
    )
    .unwrap();
    Process::start_with(&["--config".as_ref(), config.as_os_str()])
}

async fn daemons_seen(client: &Client) -> Vec<String> {
    client.daemons().await.unwrap_or_default()
}

async fn wait_until(what: &str, within: Duration, mut check: impl AsyncFnMut() -> bool) {
    let started = Instant::now();
    while !check().await {
        assert!(started.elapsed() < within, "{what} within {within:?}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_8_two_daemons_behind_a_router_own_their_scenes_by_key() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let router = router(port).await;
    let kitchen = daemon(dir.path(), "kitchen", "kitchen-*", port);
    let pantry = daemon(dir.path(), "pantry", "pantry-*", port);
    let client = Client::connect(client_config(&endpoint(port))).await.unwrap();
    wait_until("both daemons up", Duration::from_secs(60), async || {
        let seen = daemons_seen(&client).await;
        seen.iter().any(|d| d == "kitchen") && seen.iter().any(|d| d == "pantry")
    })
    .await;

    let fridge = SceneId::new("kitchen-fridge").unwrap();
    let shelf = SceneId::new("pantry-shelf").unwrap();
    for (scene, sequence) in [(&fridge, 1), (&shelf, 1)] {
        let reply = client
            .observe_and_plan(scene, fixture_observation(sequence), small_plan())
            .await
            .unwrap();
        assert_eq!(reply.scene, scene.as_str());
        assert_eq!(
            reply.plan.status,
            PlanStatus::Planned,
            "{scene}: {:?}",
            reply.plan
        );
    }
    // Neither daemon serves the other's scenes: a scene no glob matches has no daemon.
    let nobody = SceneId::new("garage-rack").unwrap();
    match client.world(&nobody, false).await {
        Err(ClientError::NoDaemon { scene, .. }) => assert_eq!(scene, "garage-rack"),
        other => panic!("expected no daemon for garage-rack, got {other:?}"),
    }

    pantry.kill();
    wait_until("the pantry daemon gone", Duration::from_secs(30), async || {
        !daemons_seen(&client).await.iter().any(|d| d == "pantry")
    })
    .await;
    let world = client.world(&fridge, false).await.unwrap();
    assert_eq!(world.summary.observations, 1);
    let asked = Instant::now();
    match client.world(&shelf, false).await {
        Err(e @ ClientError::NoDaemon { .. }) => {
            assert!(
                e.to_string().contains("no daemon serves scene pantry-shelf"),
                "{e}"
            );
        }
        other => panic!("expected no daemon for pantry-shelf, got {other:?}"),
    }
    assert!(
        asked.elapsed() < Duration::from_secs(30),
        "not a hang: {:?}",
        asked.elapsed()
    );

    client.close().await.unwrap();
    drop(kitchen);
    router.close().await.unwrap();
}

/// Issue 17: the router is recreated (closed, and a new one opened on the same endpoint).
/// Both daemons and the client reconnect by themselves within a bounded time, their
/// declarations are made again (no stale state: puts, queries and liveliness all reach
/// the daemons), and no acknowledged observation is lost.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_17_the_daemons_and_a_client_carry_on_after_the_router_restarts() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let router_session = router(port).await;
    let kitchen = daemon(dir.path(), "kitchen", "kitchen-*", port);
    let pantry = daemon(dir.path(), "pantry", "pantry-*", port);
    let client = Client::connect(client_config(&endpoint(port))).await.unwrap();
    let both_up = async || {
        let seen = daemons_seen(&client).await;
        seen.iter().any(|d| d == "kitchen") && seen.iter().any(|d| d == "pantry")
    };
    wait_until("both daemons up", Duration::from_secs(60), both_up).await;
    let scenes = [
        SceneId::new("kitchen-fridge").unwrap(),
        SceneId::new("pantry-shelf").unwrap(),
    ];
    for scene in &scenes {
        client
            .observe_and_plan(scene, fixture_observation(1), small_plan())
            .await
            .unwrap();
    }

    router_session.close().await.unwrap();
    wait_until(
        "both daemons gone from the client's view",
        Duration::from_secs(30),
        async || daemons_seen(&client).await.is_empty(),
    )
    .await;
    let restarted = Instant::now();
    let router_session = router(port).await;
    wait_until("both daemons back", Duration::from_secs(60), both_up).await;
    eprintln!(
        "both daemons seen again {:?} after the router restarted",
        restarted.elapsed()
    );

    for scene in &scenes {
        // The acknowledged observation is still there, and new work goes through: a put
        // (the daemon's subscription was declared again) and a query.
        let world = client.world(scene, false).await.unwrap();
        assert_eq!(world.summary.last_sequence, Some(1), "{scene}");
        client.observe(scene, &fixture_observation(2)).await.unwrap();
        // (A put and a query travel apart: the put is integrated before the plan is sent.)
        wait_until("the put integrated", Duration::from_secs(60), async || {
            client
                .world(scene, false)
                .await
                .is_ok_and(|w| w.summary.last_sequence == Some(2))
        })
        .await;
        let reply = client
            .observe_and_plan(scene, fixture_observation(3), small_plan())
            .await
            .unwrap();
        assert_eq!(reply.plan.status, PlanStatus::Planned, "{scene}");
        let world = client.world(scene, false).await.unwrap();
        assert_eq!(
            (world.summary.observations, world.summary.last_sequence),
            (3, Some(3)),
            "{scene}"
        );
    }
    client.close().await.unwrap();
    drop((kitchen, pantry));
    router_session.close().await.unwrap();
}
