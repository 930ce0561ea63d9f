//! Zenoh's authentication and access control in front of rummaged (issue 8), with the
//! deploy example `deploy/secure/rummaged-zenoh.json5`: a client without credentials, or
//! with a user the rules do not name, cannot observe or plan; a robot with them can. And the
//! daemon refuses to start on a Zenoh config it cannot parse.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::{Duration, Instant};

use rummage_client::{Client, ClientConfig, Credentials, SceneId};
use rummage_tests::daemon::{
    InProcess, config, fixture_observation, free_port, secure_zenoh_config, small_plan,
};

fn client(endpoint: &str, credentials: Option<(&str, &str)>) -> ClientConfig {
    ClientConfig {
        timeout: Duration::from_secs(5),
        credentials: credentials.map(|(user, password)| Credentials {
            user: user.into(),
            password: password.into(),
        }),
        ..ClientConfig::connect_to(endpoint)
    }
}

/// Whether `config` gets a plan for `scene` (connect, observe and plan).
async fn plans(config: ClientConfig, scene: &SceneId) -> Result<(), String> {
    let client = Client::connect(config)
        .await
        .map_err(|e| format!("connect: {e}"))?;
    let result = client
        .observe_and_plan(scene, fixture_observation(1), small_plan())
        .await
        .map(drop)
        .map_err(|e| e.to_string());
    let _ = client.close().await;
    result
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_8_only_clients_with_credentials_and_rights_observe_and_plan() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let mut cfg = config(port, dir.path());
    cfg.zenoh.config_file = Some(secure_zenoh_config(
        dir.path(),
        "kitchen-1:secret\nkitchen-2:other\nvisitor:guest\n",
    ));
    let endpoint = cfg.zenoh.listen[0].clone();
    let daemon = InProcess::spawn(cfg);

    let robot = client(&endpoint, Some(("kitchen-1", "secret")));
    // The daemon may still be opening: the robot retries for a while.
    let started = Instant::now();
    let scene = SceneId::new("kitchen-1").unwrap();
    loop {
        match plans(robot.clone(), &scene).await {
            Ok(()) => break,
            Err(e) if started.elapsed() > Duration::from_secs(60) => panic!("the robot could not plan: {e}"),
            Err(_) => tokio::time::sleep(Duration::from_millis(200)).await,
        }
    }
    // The robot sees the daemon's liveliness token and status too.
    let seen = Client::connect(robot.clone()).await.unwrap();
    assert!(
        !seen.daemons().await.unwrap().is_empty(),
        "the robot sees no daemon"
    );
    seen.close().await.unwrap();
    for (who, credentials) in [
        ("no credentials", None),
        ("a wrong password", Some(("kitchen-1", "guess"))),
        ("a user the rules do not name", Some(("visitor", "guest"))),
    ] {
        let other = SceneId::new(format!("intruder-{}", who.len())).unwrap();
        let refused = plans(client(&endpoint, credentials), &other).await;
        assert!(refused.is_err(), "{who}: planned");
        // And nothing it sent reached a scene.
        let seen = Client::connect(robot.clone()).await.unwrap();
        let world = seen.world(&other, false).await;
        assert!(world.is_err(), "{who}: the scene exists: {world:?}");
        seen.close().await.unwrap();
    }
    daemon.stop().await;
}

#[test]
fn issue_8_the_daemon_refuses_to_start_on_a_zenoh_config_it_cannot_parse() {
    let dir = tempfile::tempdir().unwrap();
    let broken = dir.path().join("broken.json5");
    std::fs::write(&broken, "{ mode: \"peer\", access_control: { enabled: tru").unwrap();
    let output = std::process::Command::new(rummage_tests::daemon::daemon_binary())
        .arg("--zenoh-config")
        .arg(&broken)
        .args(["--no-multicast", "--state-dir"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("broken.json5"), "{stderr}");
}
