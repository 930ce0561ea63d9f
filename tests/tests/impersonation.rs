//! Issue 17, items 1 and 2: under the deploy example `deploy/secure`, one robot can neither
//! answer in the daemon's place nor touch another robot's scene; and on any bus a client
//! takes a reply only from a session that a daemon's token names.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::{Duration, Instant};

use rummage_client::schemas::bus::{Event, WorldReply};
use rummage_client::schemas::{Encoding, encode};
use rummage_client::{Client, ClientConfig, Credentials, SceneId};
use rummage_tests::daemon::{
    InProcess, config, fixture_observation, free_port, raw_session, secure_zenoh_config, small_plan,
};

const CREDENTIALS: &str = "kitchen-1:secret\nkitchen-2:other\n";

fn robot(endpoint: &str, user: &str, password: &str, encoding: Encoding) -> ClientConfig {
    ClientConfig {
        timeout: Duration::from_secs(5),
        encoding,
        credentials: Some(Credentials {
            user: user.into(),
            password: password.into(),
        }),
        ..ClientConfig::connect_to(endpoint)
    }
}

/// A secured daemon, and a world of scene `kitchen-1` made by robot kitchen-1 (retried
/// while the daemon opens).
async fn secured_daemon_with_a_scene(dir: &std::path::Path) -> (InProcess, WorldReply) {
    let mut cfg = config(free_port(), dir);
    cfg.zenoh.config_file = Some(secure_zenoh_config(dir, CREDENTIALS));
    let daemon = InProcess::spawn(cfg);
    let kitchen_1 = robot(&daemon.endpoint, "kitchen-1", "secret", Encoding::Bincode);
    let scene = SceneId::new("kitchen-1").unwrap();
    let started = Instant::now();
    loop {
        // The daemon may not listen yet: connecting fails until it does.
        if let Ok(client) = Client::connect(kitchen_1.clone()).await {
            let planned = client
                .observe_and_plan(&scene, fixture_observation(1), small_plan())
                .await;
            if planned.is_ok() {
                let world = client.world(&scene, false).await.unwrap();
                client.close().await.unwrap();
                return (daemon, world);
            }
            client.close().await.unwrap();
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "kitchen-1 could not plan within 60 s"
        );
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
}

/// A session on `endpoint` (as `user`, if given) that answers every query it can see
/// under `rummage/**` with `forged` in JSON, and holds liveliness tokens that look like a
/// daemon's, naming its own session. Dropping the session ends it.
async fn forger(endpoint: &str, user: Option<(&str, &str)>, forged: Vec<u8>) -> zenoh::Session {
    let session = match user {
        None => raw_session(endpoint).await,
        Some((user, password)) => {
            let mut c = zenoh::Config::default();
            c.insert_json5("mode", "\"client\"").unwrap();
            c.insert_json5("connect/endpoints", &format!("[\"{endpoint}\"]"))
                .unwrap();
            c.insert_json5("scouting/multicast/enabled", "false").unwrap();
            c.insert_json5("transport/auth/usrpwd/user", &format!("\"{user}\""))
                .unwrap();
            c.insert_json5("transport/auth/usrpwd/password", &format!("\"{password}\""))
                .unwrap();
            zenoh::open(c).await.unwrap()
        }
    };
    for key in ["rummage/**", "rummage/kitchen-1/world", "rummage/plain/world"] {
        let queryable = session.declare_queryable(key).await.unwrap();
        let forged = forged.clone();
        tokio::spawn(async move {
            while let Ok(query) = queryable.recv_async().await {
                let _ = query
                    .reply(query.key_expr().clone(), forged.clone())
                    .encoding(zenoh::bytes::Encoding::APPLICATION_JSON)
                    .await;
            }
        });
    }
    if user.is_some() {
        let zid = session.zid().to_string();
        for key in [
            "rummage/@daemons/forged".to_string(),
            format!("rummage/@daemons/forged/session/{zid}"),
        ] {
            std::mem::forget(session.liveliness().declare_token(key).await.unwrap());
        }
    }
    // Let the declarations reach the daemon (or be refused there).
    tokio::time::sleep(Duration::from_millis(500)).await;
    session
}

fn forged_copy(genuine: &WorldReply) -> Vec<u8> {
    let mut forged = genuine.clone();
    forged.summary.observations = 999_999;
    encode(&forged, Encoding::Json).unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_17_a_robot_cannot_pose_as_the_daemon() {
    let dir = tempfile::tempdir().unwrap();
    let (daemon, genuine) = secured_daemon_with_a_scene(dir.path()).await;
    let intruder = forger(
        &daemon.endpoint,
        Some(("kitchen-2", "other")),
        forged_copy(&genuine),
    )
    .await;
    let scene = SceneId::new("kitchen-1").unwrap();
    for encoding in [Encoding::Bincode, Encoding::Json] {
        let client = Client::connect(robot(&daemon.endpoint, "kitchen-1", "secret", encoding))
            .await
            .unwrap();
        for attempt in 0..5 {
            let world = client.world(&scene, false).await.unwrap();
            assert_eq!(
                world.summary.observations, genuine.summary.observations,
                "{encoding:?}, attempt {attempt}: the forged world was taken"
            );
        }
        let daemons = client.daemons().await.unwrap();
        assert!(
            !daemons.iter().any(|d| d == "forged"),
            "kitchen-2's token reached kitchen-1: {daemons:?}"
        );
        client.close().await.unwrap();
    }
    intruder.close().await.unwrap();
    daemon.stop().await;
}

/// The next event of `events` within `within`, if any.
async fn next_event(events: &mut rummage_client::EventStream, within: Duration) -> Option<Event> {
    tokio::time::timeout(within, events.next())
        .await
        .ok()
        .flatten()
        .and_then(Result::ok)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_17_a_robot_cannot_touch_another_robots_scene() {
    let dir = tempfile::tempdir().unwrap();
    let (daemon, genuine) = secured_daemon_with_a_scene(dir.path()).await;
    let theirs = SceneId::new("kitchen-1").unwrap();
    let kitchen_1 = Client::connect(robot(&daemon.endpoint, "kitchen-1", "secret", Encoding::Bincode))
        .await
        .unwrap();
    let kitchen_2 = Client::connect(robot(&daemon.endpoint, "kitchen-2", "other", Encoding::Bincode))
        .await
        .unwrap();

    // kitchen-2 is a robot in good standing: it sees the daemon and plans in its own scene.
    assert!(!kitchen_2.daemons().await.unwrap().is_empty());
    let own = SceneId::new("kitchen-2").unwrap();
    kitchen_2
        .observe_and_plan(&own, fixture_observation(1), small_plan())
        .await
        .unwrap();

    // But it cannot read kitchen-1's scene, reset it, or listen to it.
    assert!(kitchen_2.world(&theirs, false).await.is_err(), "read");
    assert!(kitchen_2.world(&theirs, true).await.is_err(), "snapshot");
    assert!(kitchen_2.reset(&theirs).await.is_err(), "reset");
    let mut overheard = kitchen_2.events(Some(&theirs)).await.unwrap();
    let mut every = kitchen_2.events(None).await.unwrap();
    // Nor put an observation into it: whatever the put says, nothing reaches the scene.
    let _ = kitchen_2.observe(&theirs, &fixture_observation(50)).await;

    let mut own_events = kitchen_1.events(Some(&theirs)).await.unwrap();
    tokio::time::sleep(Duration::from_millis(300)).await;
    kitchen_1
        .observe_and_plan(&theirs, fixture_observation(2), small_plan())
        .await
        .unwrap();
    assert!(
        next_event(&mut own_events, Duration::from_secs(30))
            .await
            .is_some(),
        "kitchen-1 hears its own scene"
    );
    let heard = next_event(&mut overheard, Duration::from_secs(2)).await;
    assert!(heard.is_none(), "kitchen-2 heard kitchen-1's scene: {heard:?}");
    while let Some(event) = next_event(&mut every, Duration::from_secs(1)).await {
        assert!(
            !format!("{event:?}").contains("\"kitchen-1\""),
            "kitchen-2 heard kitchen-1's scene on every scene's events: {event:?}"
        );
    }
    let world = kitchen_1.world(&theirs, false).await.unwrap();
    assert_eq!(
        world.summary.last_sequence,
        Some(2),
        "kitchen-2's observation got in"
    );
    assert_eq!(world.summary.observations, genuine.summary.observations + 1);
    kitchen_1.close().await.unwrap();
    kitchen_2.close().await.unwrap();
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_17_a_client_takes_replies_only_from_a_daemon_session() {
    let dir = tempfile::tempdir().unwrap();
    let daemon = InProcess::start(config(free_port(), dir.path())).await;
    let scene = SceneId::new("plain").unwrap();
    let client = Client::connect(rummage_tests::daemon::client_config(&daemon.endpoint))
        .await
        .unwrap();
    client
        .observe_and_plan(&scene, fixture_observation(1), small_plan())
        .await
        .unwrap();
    let genuine = client.world(&scene, false).await.unwrap();
    // No access control here: the forger's queryable is heard, and it answers too.
    let intruder = forger(&daemon.endpoint, None, forged_copy(&genuine)).await;
    for attempt in 0..5 {
        let world = client.world(&scene, false).await.unwrap();
        assert_eq!(
            world.summary.observations, genuine.summary.observations,
            "attempt {attempt}: the forged world was taken"
        );
    }
    client.close().await.unwrap();
    intruder.close().await.unwrap();
    daemon.stop().await;
}
