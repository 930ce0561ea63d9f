//! A scene fed by a ROS 2 robot through rmw_zenoh (issue 8): a CDR `PointCloud2` of the
//! real fixture cloud, published on the key rmw_zenoh uses with its 33-byte attachment,
//! changes the scene's world model; a payload that is not CDR becomes an error event and
//! the daemon keeps serving.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::{Duration, Instant};

use rummage_client::schemas::bus::{ErrorCode, EventKind};
use rummage_client::schemas::config::{DaemonConfig, Ros2Feed};
use rummage_client::schemas::ros2::{RosHeader, RosPointCloud2, RosTime, rmw_attachment};
use rummage_client::{Client, SceneId};
use rummage_tests::daemon::{InProcess, client_config, config, fixture_observation, free_port, raw_session};

/// `cfg` with `scene` fed from the ROS 2 topic `/camera/depth/points` of domain 0 over
/// rmw_zenoh, the camera fixed at the origin.
fn fed_from_ros2(mut cfg: DaemonConfig, scene: &str) -> DaemonConfig {
    cfg.ros2 = vec![Ros2Feed {
        scene: scene.into(),
        domain: 0,
        topic: "/camera/depth/points".into(),
        key_style: Default::default(),
        world_from_camera: None,
        intrinsics: None,
        workspace: None,
    }];
    cfg
}

/// The session id in the daemon's node token.
fn daemon_zid(tokens: &[String]) -> String {
    tokens
        .iter()
        .find(|t| t.ends_with("/NN/%/%/rummaged"))
        .and_then(|t| t.split('/').nth(2))
        .unwrap_or_else(|| panic!("no node token among {tokens:#?}"))
        .to_string()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_8_a_ros2_point_cloud_over_rmw_zenoh_changes_the_world_model() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let cfg = fed_from_ros2(config(port, dir.path()), "ros-shelf");
    let endpoint = cfg.zenoh.listen[0].clone();
    let daemon = InProcess::start(cfg).await;
    let client = Client::connect(client_config(&endpoint)).await.unwrap();
    let scene = SceneId::new("ros-shelf").unwrap();
    let ros = raw_session(&endpoint).await;
    // rmw_zenoh's key: domain, topic, DDS type name, type hash.
    let key = "0/camera/depth/points/sensor_msgs::msg::dds_::PointCloud2_/RIHS01_9198cabf7da3796ae6fe19c4cb3bdd3525492988c70522628af5daa124bae2b5";
    // Not CDR: refused, said on the scene's events, and nothing else happens.
    let mut events = client.events(Some(&scene)).await.unwrap();
    let started = Instant::now();
    let event = loop {
        // Again until the subscription has reached the daemon's session.
        ros.put(key, b"not a cloud".to_vec()).await.unwrap();
        match tokio::time::timeout(Duration::from_secs(1), events.next()).await {
            Ok(Some(Ok(event))) => break event,
            _ if started.elapsed() > Duration::from_secs(30) => panic!("no error event within 30 s"),
            _ => {}
        }
    };
    match &event.event {
        EventKind::Error { code, .. } => assert_eq!(*code, ErrorCode::BadCloud, "{event:?}"),
        other => panic!("expected an error event, got {other:?}"),
    }

    let cloud = fixture_observation(1).cloud;
    let message = RosPointCloud2::from_cloud(
        &cloud,
        RosHeader {
            stamp: RosTime {
                sec: 1_765_000_000,
                nanosec: 5,
            },
            frame_id: "camera_depth_optical_frame".into(),
        },
    );
    ros.put(key, message.to_cdr().unwrap())
        .attachment(rmw_attachment(1, 1_765_000_000_000_000_005, [3; 16]))
        .await
        .unwrap();
    let started = Instant::now();
    let summary = loop {
        match client.world(&scene, false).await {
            Ok(w) if w.summary.observations >= 1 => break w.summary,
            _ if started.elapsed() > Duration::from_secs(60) => {
                panic!("the ROS 2 cloud never reached the scene")
            }
            _ => tokio::time::sleep(Duration::from_millis(100)).await,
        }
    };
    assert_eq!(summary.observations, 1);
    assert!(
        summary.voxels.free > 0 && summary.voxels.occupied > 0,
        "{summary:?}"
    );
    assert!(summary.hidden_fraction < 1.0);
    ros.close().await.unwrap();
    client.close().await.unwrap();
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_14_the_robots_ros2_graph_shows_the_daemon_subscribed() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = fed_from_ros2(config(free_port(), dir.path()), "ros-graph");
    let endpoint = cfg.zenoh.listen[0].clone();
    let daemon = InProcess::start(cfg).await;
    let ros = raw_session(&endpoint).await;
    // The robot's ROS 2 graph sees the daemon: a node and a PointCloud2 subscription on the
    // topic, as rmw_zenoh's liveliness tokens (issue 14).
    let replies = ros.liveliness().get("@ros2_lv/0/**").await.unwrap();
    let mut tokens = Vec::new();
    while let Ok(reply) = replies.recv_async().await {
        if let Ok(sample) = reply.result() {
            tokens.push(sample.key_expr().as_str().to_string());
        }
    }
    let zid = daemon_zid(&tokens);
    assert!(
        tokens.contains(&format!("@ros2_lv/0/{zid}/0/0/NN/%/%/rummaged")),
        "{tokens:#?}"
    );
    assert!(
        tokens.iter().any(|t| t.starts_with(&format!("@ros2_lv/0/{zid}/0/1/MS/%/%/rummaged/%camera%depth%points/sensor_msgs::msg::dds_::PointCloud2_/RIHS01_"))),
        "{tokens:#?}"
    );
    ros.close().await.unwrap();
    daemon.stop().await;
}
