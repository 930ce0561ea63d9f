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

fn rss_mb(pid: u32) -> f64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap();
    kb / 1024.0
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_6_idle_under_30_mb_and_ten_scenes_at_1_cm_under_200_mb() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let daemon = Process::start(port, dir.path(), "memory");
    wait_for_daemon(&endpoint(port), "memory", Duration::from_secs(30)).await;
    let pid = daemon.child.id();
    let idle = rss_mb(pid);
    let client = Client::connect(client_config(&endpoint(port))).await.unwrap();
    // One shelf after the other, each integrated before the next is sent (a debug build
    // perceives slowly): the steady state of ten scenes, not ten clouds in flight.
    for k in 0..10 {
        let scene = SceneId::new(format!("shelf-{k}")).unwrap();
        client.observe(&scene, &fixture_observation(1)).await.unwrap();
        let deadline = std::time::Instant::now() + Duration::from_secs(60);
        loop {
            match client.world(&scene, false).await {
                Ok(w) if w.summary.last_sequence == Some(1) => break,
                _ => assert!(std::time::Instant::now() < deadline, "scene {k} never integrated"),
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    }
    let loaded = rss_mb(pid);
    eprintln!("rummaged RSS: idle {idle:.1} MB, 10 scenes at 1 cm {loaded:.1} MB");
    // A debug binary maps megabytes of debug info and unoptimized code: the idle goal
    // holds for the release build (`cargo test --release`), which is what runs.
    if !cfg!(debug_assertions) {
        assert!(idle < 30.0, "idle RSS {idle:.1} MB");
    }
    assert!(loaded < 200.0, "10 scenes: RSS {loaded:.1} MB");
    client.close().await.unwrap();
    assert_eq!(daemon.interrupt(), Some(0));
}

/// Issue 17, item 14: memory taken by a burst comes back. 300 refused payloads of 1 MB
/// each: with glibc's malloc the daemon stayed about 150 MB larger for good; with jemalloc
/// and its background purging it is back within a few tens of MB in seconds.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_17_memory_taken_by_a_burst_comes_back() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let daemon = Process::start(port, dir.path(), "burst");
    wait_for_daemon(&endpoint(port), "burst", Duration::from_secs(30)).await;
    let pid = daemon.child.id();
    let raw = rummage_tests::daemon::raw_session(&endpoint(port)).await;
    let publisher = raw
        .declare_publisher("rummage/burst/observation")
        .encoding(zenoh::bytes::Encoding::APPLICATION_JSON)
        .congestion_control(zenoh::qos::CongestionControl::Block)
        .await
        .unwrap();
    let matched = std::time::Instant::now();
    while !publisher.matching_status().await.unwrap().matching() {
        assert!(
            matched.elapsed() < Duration::from_secs(10),
            "the daemon never subscribed"
        );
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    // Valid JSON with our version and a sequence that is a 1 MB string: refused on decode.
    let body = format!(
        "{{\"version\":{},\"sequence\":\"{}\"}}",
        rummage_client::schemas::PROTOCOL_VERSION,
        "x".repeat(1_000_000)
    );
    let events = raw.declare_subscriber("rummage/burst/events").await.unwrap();
    let idle = rss_mb(pid);
    for _ in 0..300 {
        publisher.put(body.clone()).await.unwrap();
    }
    // Every put was refused (300 error events), so the daemon has seen them all.
    for k in 0..300 {
        let got = tokio::time::timeout(Duration::from_secs(60), events.recv_async()).await;
        assert!(matches!(got, Ok(Ok(_))), "error event {k} of 300 never came");
    }
    let peak = rss_mb(pid);
    let started = std::time::Instant::now();
    let settled = loop {
        let now = rss_mb(pid);
        if now < idle + 40.0 || started.elapsed() > Duration::from_secs(30) {
            break now;
        }
        tokio::time::sleep(Duration::from_millis(500)).await;
    };
    eprintln!(
        "rummaged RSS: idle {idle:.1} MB, after the burst {peak:.1} MB, {:.1} s later {settled:.1} MB",
        started.elapsed().as_secs_f64()
    );
    assert!(
        settled < idle + 40.0,
        "RSS stayed at {settled:.1} MB after the burst (idle {idle:.1} MB)"
    );
    drop(events);
    raw.close().await.unwrap();
    assert_eq!(daemon.interrupt(), Some(0));
}
