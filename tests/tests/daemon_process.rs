//! `rummaged` as a separate process (issue 6): after kill -9 and a restart every scene
//! resumes where it was; SIGINT stops it cleanly with exit 0.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Duration;

use rummage_client::{Client, SceneId};
use rummage_tests::daemon::{
    Process, client_config, endpoint, fixture_observation, free_port, small_plan, wait_for_daemon,
};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_6_restart_after_kill_9_keeps_every_scene() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let daemon = Process::start(port, dir.path(), "durable");
    wait_for_daemon(&endpoint(port), "durable", Duration::from_secs(30)).await;
    let client = Client::connect(client_config(&endpoint(port))).await.unwrap();
    let scene = SceneId::new("kept").unwrap();
    let reply = client
        .observe_and_plan(&scene, fixture_observation(5), small_plan())
        .await
        .unwrap();
    let before = client.world(&scene, true).await.unwrap();
    client.close().await.unwrap();
    // The reply acknowledged the plan: it must survive a crash right after.
    daemon.kill();

    let daemon = Process::start(port, dir.path(), "durable");
    wait_for_daemon(&endpoint(port), "durable", Duration::from_secs(30)).await;
    let client = Client::connect(client_config(&endpoint(port))).await.unwrap();
    let after = client.world(&scene, true).await.unwrap();
    assert_eq!(after.summary, before.summary);
    assert_eq!(
        after.snapshot, before.snapshot,
        "the world model is bit-identical"
    );
    assert_eq!(after.summary.last_plan.as_ref(), Some(&reply.plan));
    // And it goes on from there.
    let next = client.plan(&scene, &small_plan()).await.unwrap();
    assert_eq!(next.iteration, reply.iteration + 1);
    client.close().await.unwrap();
    assert_eq!(daemon.interrupt(), Some(0), "SIGINT exits 0");
}
