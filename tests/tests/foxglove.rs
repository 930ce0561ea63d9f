//! The Foxglove view (issue 18): a recording of `rummage demo` read back with an MCAP
//! reader holds every channel, decodable with its schema, once per iteration, and its
//! plan arrows are the demo's planned moves; and a WebSocket client speaking Foxglove's
//! WebSocket protocol v1 (written here from the protocol's text, not the SDK's) receives a
//! scene's cloud, objects and plan live from `rummaged --foxglove`.
//!
//! The SDK's server names the protocol `foxglove.sdk.v1`, its messages those of
//! `foxglove.websocket.v1`, and refuses a client that offers only the old name (HTTP 400):
//! the client here offers both, as current viewers do.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::{BTreeMap, HashMap};
use std::process::Command;
use std::time::{Duration, Instant};

use foxglove::Decode;
use foxglove::messages::{FrameTransforms, Log, PointCloud, SceneUpdate, VoxelGrid};
use futures_util::{SinkExt, StreamExt};
use rummage_client::SceneId;
use rummage_tests::daemon::{InProcess, config, fixture_observation, free_port, small_plan};
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;

/// The schema of each of a scene's topics.
const SCENE_TOPICS: [(&str, &str); 7] = [
    ("cloud", "foxglove.PointCloud"),
    ("world", "foxglove.VoxelGrid"),
    ("objects", "foxglove.SceneUpdate"),
    ("samples", "foxglove.PointCloud"),
    ("plan", "foxglove.SceneUpdate"),
    ("status", "foxglove.Log"),
    ("transforms", "foxglove.FrameTransforms"),
];

/// A JSON array of numbers.
fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Decodes `data` as the message `schema` names; an error says why not.
fn decodes(schema: &str, data: &[u8]) -> Result<(), String> {
    let e = |e: &dyn std::fmt::Display| e.to_string();
    match schema {
        "foxglove.PointCloud" => PointCloud::decode(data).map(|_| ()).map_err(|x| e(&x)),
        "foxglove.VoxelGrid" => VoxelGrid::decode(data).map(|_| ()).map_err(|x| e(&x)),
        "foxglove.SceneUpdate" => SceneUpdate::decode(data).map(|_| ()).map_err(|x| e(&x)),
        "foxglove.Log" => Log::decode(data).map(|_| ()).map_err(|x| e(&x)),
        "foxglove.FrameTransforms" => FrameTransforms::decode(data).map(|_| ()).map_err(|x| e(&x)),
        other => Err(format!("unexpected schema {other}")),
    }
}

#[test]
fn issue_18_a_demo_recording_holds_every_channel_and_the_planned_moves() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("run.mcap");
    let binary = rummage_tests::daemon::daemon_binary().with_file_name("rummage");
    let output = Command::new(binary)
        .args([
            "demo",
            "--objects",
            "4",
            "--json",
            "--deadline-ms",
            "120000",
            "--record",
        ])
        .arg(&file)
        .output()
        .expect("rummage runs");
    let (line, stdout) = rummage_tests::demo_summary(&output);
    assert_eq!(line["found"], true, "{stdout}");
    let iterations = line["iterations"].as_u64().unwrap() as usize;
    assert!(iterations >= 2, "the target starts hidden: {line}");

    let bytes = std::fs::read(&file).unwrap();
    let mut by_topic: BTreeMap<String, Vec<(String, Vec<u8>)>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).expect("an MCAP file") {
        let m = m.expect("every record reads");
        let schema = m
            .channel
            .schema
            .as_ref()
            .map(|s| s.name.clone())
            .unwrap_or_default();
        assert_eq!(m.channel.message_encoding, "protobuf", "{}", m.channel.topic);
        by_topic
            .entry(m.channel.topic.clone())
            .or_default()
            .push((schema, m.data.into_owned()));
    }
    let scene = "demo-1";
    let mut expected: Vec<(String, &str)> = SCENE_TOPICS
        .iter()
        .map(|(t, s)| (format!("/rummage/{scene}/{t}"), *s))
        .collect();
    expected.push(("/sim/objects".into(), "foxglove.SceneUpdate"));
    expected.push(("/sim/target".into(), "foxglove.SceneUpdate"));
    for (topic, schema) in &expected {
        let messages = by_topic.get(topic).unwrap_or_else(|| {
            panic!(
                "no {topic} in the recording: {:?}",
                by_topic.keys().collect::<Vec<_>>()
            )
        });
        assert!(
            messages.len() >= iterations,
            "{topic}: {} messages for {iterations} iterations",
            messages.len()
        );
        for (s, data) in messages {
            assert_eq!(s, schema, "{topic}");
            decodes(s, data).unwrap_or_else(|e| panic!("{topic}: {e}"));
        }
    }

    // The recorded plans are the demo's, move for move: an arrow from each `from` whose
    // tip is at its `to`, numbered in order.
    let plans: Vec<SceneUpdate> = by_topic[&format!("/rummage/{scene}/plan")]
        .iter()
        .map(|(_, d)| SceneUpdate::decode(d.as_slice()).unwrap())
        .collect();
    let json_plans = line["plans"].as_array().unwrap();
    assert_eq!(plans.len(), json_plans.len(), "one plan message per iteration");
    let mut arrows = 0;
    for (recorded, planned) in plans.iter().zip(json_plans) {
        let planned = planned.as_array().unwrap();
        assert_eq!(recorded.entities.len(), planned.len());
        for (step, (entity, action)) in recorded.entities.iter().zip(planned).enumerate() {
            assert_eq!(entity.id, format!("move-{}", step + 1));
            let arrow = &entity.arrows[0];
            let pose = arrow.pose.as_ref().unwrap();
            let (p, q) = (
                pose.position.as_ref().unwrap(),
                pose.orientation.as_ref().unwrap(),
            );
            let (from, to) = (numbers(&action["from"]), numbers(&action["to"]));
            assert!(
                (p.x - from[0]).abs() < 1e-4 && (p.y - from[1]).abs() < 1e-4,
                "{p:?} vs {from:?}"
            );
            // The arrow points along its yaw about z; its tip is shaft plus head away.
            let yaw = 2.0 * q.z.atan2(q.w);
            let length = arrow.shaft_length + arrow.head_length;
            let tip = (p.x + length * yaw.cos(), p.y + length * yaw.sin());
            assert!(
                (tip.0 - to[0]).abs() < 2e-3 && (tip.1 - to[1]).abs() < 2e-3,
                "tip {tip:?} vs {to:?}"
            );
            let object = action["object"].as_u64().unwrap().to_string();
            let meta: HashMap<_, _> = entity
                .metadata
                .iter()
                .map(|kv| (kv.key.as_str(), kv.value.as_str()))
                .collect();
            assert_eq!(meta["object"], object);
            arrows += 1;
        }
    }
    assert_eq!(
        arrows,
        json_plans
            .iter()
            .map(|p| p.as_array().unwrap().len())
            .sum::<usize>()
    );
    assert!(arrows >= 1, "the target started hidden, so something was moved");

    // The truth shows the target, hidden at first and in view at the end.
    let targets: Vec<SceneUpdate> = by_topic["/sim/target"]
        .iter()
        .map(|(_, d)| SceneUpdate::decode(d.as_slice()).unwrap())
        .collect();
    let hidden = |u: &SceneUpdate| {
        u.entities[0]
            .metadata
            .iter()
            .any(|kv| kv.key == "hidden" && kv.value == "true")
    };
    assert!(hidden(&targets[0]));
    assert!(!hidden(targets.last().unwrap()));
}

/// A `foxglove.websocket.v1` client: the channels the server advertised, by topic, and
/// the binary messages of each subscription.
struct Viewer {
    socket: tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>,
    channels: HashMap<String, (u64, String)>,
}

impl Viewer {
    async fn connect(port: u16) -> Self {
        let mut request = format!("ws://127.0.0.1:{port}").into_client_request().unwrap();
        request.headers_mut().insert(
            "Sec-WebSocket-Protocol",
            "foxglove.websocket.v1, foxglove.sdk.v1".parse().unwrap(),
        );
        let (socket, response) = tokio_tungstenite::connect_async(request)
            .await
            .expect("the server accepts");
        assert_eq!(
            response.headers().get("Sec-WebSocket-Protocol").unwrap(),
            "foxglove.sdk.v1"
        );
        Self {
            socket,
            channels: HashMap::new(),
        }
    }

    /// Reads until `topics` are advertised (or `within` passes), returning what else
    /// came: binary frames, in order.
    async fn next(&mut self, within: Duration) -> Option<Message> {
        tokio::time::timeout(within, self.socket.next())
            .await
            .ok()
            .flatten()
            .map(|m| m.expect("the socket reads"))
    }

    /// Takes in a text message: an advertisement adds channels.
    fn take_text(&mut self, text: &str) {
        let v: serde_json::Value = serde_json::from_str(text).expect("server text is JSON");
        if v["op"] == "advertise" {
            for c in v["channels"].as_array().unwrap() {
                self.channels.insert(
                    c["topic"].as_str().unwrap().to_string(),
                    (
                        c["id"].as_u64().unwrap(),
                        c["schemaName"].as_str().unwrap().to_string(),
                    ),
                );
            }
        }
    }

    async fn subscribe(&mut self, subscriptions: &[(u32, u64)]) {
        let subs: Vec<_> = subscriptions
            .iter()
            .map(|(id, channel)| serde_json::json!({"id": id, "channelId": channel}))
            .collect();
        let text = serde_json::json!({"op": "subscribe", "subscriptions": subs}).to_string();
        self.socket.send(Message::Text(text.into())).await.unwrap();
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_18_a_foxglove_client_sees_a_scenes_cloud_objects_and_plan() {
    let dir = tempfile::tempdir().unwrap();
    let viz_port = free_port();
    let mut cfg = config(free_port(), dir.path());
    cfg.foxglove.listen = Some(format!("127.0.0.1:{viz_port}"));
    let (daemon, client) = InProcess::start_with_client(cfg).await;
    let scene = SceneId::new("live").unwrap();
    let mut viewer = Viewer::connect(viz_port).await;

    // The scene's channels appear with its first request.
    let mut last = client
        .observe_and_plan(&scene, fixture_observation(1), small_plan())
        .await
        .unwrap();
    let wanted = ["cloud", "objects", "plan"].map(|t| format!("/rummage/live/{t}"));
    let started = Instant::now();
    while !wanted.iter().all(|t| viewer.channels.contains_key(t)) {
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "advertised: {:?}",
            viewer.channels.keys()
        );
        if let Some(Message::Text(t)) = viewer.next(Duration::from_secs(1)).await {
            viewer.take_text(&t);
        }
    }
    let subscriptions: Vec<(u32, u64)> = wanted
        .iter()
        .enumerate()
        .map(|(i, t)| (i as u32 + 1, viewer.channels[t].0))
        .collect();
    viewer.subscribe(&subscriptions).await;
    // Subscriptions take effect asynchronously: keep sending until all three came.
    let mut received: HashMap<u32, Vec<u8>> = HashMap::new();
    let started = Instant::now();
    let mut sequence = 2;
    while received.len() < wanted.len() {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "received only {:?}",
            received.keys()
        );
        last = client
            .observe_and_plan(&scene, fixture_observation(sequence), small_plan())
            .await
            .unwrap();
        sequence += 1;
        let until = Instant::now() + Duration::from_secs(3);
        while Instant::now() < until {
            match viewer.next(Duration::from_millis(500)).await {
                // Message data: opcode 1, subscription id (u32 LE), log time (u64 LE),
                // the payload.
                Some(Message::Binary(b)) if b.first() == Some(&1) && b.len() >= 13 => {
                    let id = u32::from_le_bytes(b[1..5].try_into().unwrap());
                    received.insert(id, b[13..].to_vec());
                }
                Some(Message::Text(t)) => viewer.take_text(&t),
                _ => {}
            }
        }
    }
    let cloud = PointCloud::decode(received[&1].as_slice()).expect("a PointCloud");
    assert_eq!(cloud.frame_id, "live/camera");
    assert!(
        cloud.data.len() / cloud.point_stride as usize > 10_000,
        "{} points",
        cloud.data.len() / 16
    );
    let objects = SceneUpdate::decode(received[&2].as_slice()).expect("a SceneUpdate");
    let boxes = objects
        .entities
        .iter()
        .filter(|e| e.id.starts_with("object-"))
        .count();
    let world = client.world(&scene, false).await.unwrap();
    assert_eq!(boxes, world.summary.objects.len(), "one box per object");
    assert!(objects.entities.iter().any(|e| e.id == "support"));
    let plan = SceneUpdate::decode(received[&3].as_slice()).expect("a SceneUpdate");
    assert_eq!(
        plan.entities.len(),
        last.plan.actions.len(),
        "{:?}",
        last.plan.status
    );
    for (_, schema) in wanted.iter().map(|t| &viewer.channels[t]) {
        assert!(schema.starts_with("foxglove."), "{schema}");
    }
    client.close().await.unwrap();
    daemon.stop().await;
}

/// The layout in deploy/foxglove opens a 3D panel and a log panel on topics the view
/// publishes (the demo's scene), following the support frame.
#[test]
fn issue_18_the_layout_shows_the_views_topics() {
    let text =
        std::fs::read_to_string(rummage_tests::workspace_root().join("deploy/foxglove/rummage-layout.json"))
            .unwrap();
    let layout: serde_json::Value = serde_json::from_str(&text).unwrap();
    let panels = layout["configById"].as_object().unwrap();
    let three_d = panels
        .iter()
        .find(|(id, _)| id.starts_with("3D!"))
        .expect("a 3D panel")
        .1;
    let log = panels
        .iter()
        .find(|(id, _)| id.starts_with("Log!"))
        .expect("a log panel")
        .1;
    let published: Vec<String> = SCENE_TOPICS
        .iter()
        .map(|(t, _)| format!("/rummage/demo-1/{t}"))
        .chain(["/sim/objects".to_string(), "/sim/target".to_string()])
        .collect();
    let shown = three_d["topics"].as_object().unwrap();
    for topic in shown.keys() {
        assert!(published.contains(topic), "{topic} is not published");
    }
    for t in ["cloud", "world", "objects", "samples", "plan"] {
        assert_eq!(shown[&format!("/rummage/demo-1/{t}")]["visible"], true, "{t}");
    }
    assert_eq!(three_d["followTf"], "demo-1/support");
    assert_eq!(log["topicToRender"], "/rummage/demo-1/status");
    for side in ["first", "second"] {
        let id = layout["layout"][side].as_str().unwrap();
        assert!(panels.contains_key(id), "{id}");
    }
}
