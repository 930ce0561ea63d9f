//! Where docs/protocol.md and the daemon disagreed (issue 14), checked over real Zenoh: a
//! truncated JSON message is undecodable, every scene part answers a query, a plan that
//! carried its cloud reports perception and mapping times, snapshot words are exact in JSON.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use base64::Engine;
use rummage_client::schemas::bus::{ErrorCode, WorldReply, WorldRequest};
use rummage_client::schemas::keys::SceneKey;
use rummage_client::schemas::{Encoding, decode, encode};
use rummage_client::{Client, SceneId};
use rummage_tests::daemon::{
    InProcess, client_config, config, fixture_observation, free_port, raw_query, raw_session, small_plan,
};
use zenoh::bytes::Encoding as ZEncoding;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_14_the_daemon_does_what_the_protocol_doc_says() {
    let dir = tempfile::tempdir().unwrap();
    let daemon = InProcess::start(config(free_port(), dir.path())).await;
    let client = Client::connect(client_config(&daemon.endpoint)).await.unwrap();
    let scene = SceneId::new("doc").unwrap();

    // 4. A plan that carried its cloud says how long perceiving and mapping it took.
    let reply = client
        .observe_and_plan(&scene, fixture_observation(1), small_plan())
        .await
        .unwrap();
    let t = &reply.plan.timings_ms;
    assert!(t.perceive > 0.0 && t.map > 0.0, "{t:?}");
    assert!(t.perceive + t.map + t.sample + t.plan <= t.total + 1e-6, "{t:?}");
    // Without a cloud, there was nothing to perceive.
    let again = client.plan(&scene, &small_plan()).await.unwrap();
    assert_eq!(
        (again.plan.timings_ms.perceive, again.plan.timings_ms.map),
        (0.0, 0.0)
    );

    let raw = raw_session(&daemon.endpoint).await;
    let json = ZEncoding::APPLICATION_JSON;

    // 2. A JSON syntax error is `decode`, not `version`.
    let truncated = br#"{"version":2,"horizon":"#.to_vec();
    let e = raw_query(&raw, &SceneKey::Plan.of(&scene), truncated, json.clone())
        .await
        .unwrap_err();
    assert_eq!(e.code, ErrorCode::Decode, "{e:?}");

    // 3. A query on a part that is no query, or on no part at all, gets the `key` error.
    for part in ["nosuchpart", "observation", "executed", "events"] {
        let key = format!("rummage/{scene}/{part}");
        let e = raw_query(&raw, &key, b"{}".to_vec(), json.clone())
            .await
            .unwrap_err();
        assert_eq!(e.code, ErrorCode::Key, "{key}: {e:?}");
        assert!(e.message.contains(part), "{e:?}");
    }

    // 5. Snapshot words are a base64 string in JSON, and read back exactly the words of
    // the bincode form.
    let request = WorldRequest {
        version: rummage_client::schemas::PROTOCOL_VERSION,
        snapshot: true,
    };
    let text = raw_query(
        &raw,
        &SceneKey::World.of(&scene),
        encode(&request, Encoding::Json).unwrap(),
        json.clone(),
    )
    .await
    .unwrap();
    let value: serde_json::Value = serde_json::from_slice(&text).unwrap();
    let bricks = value["snapshot"]["bricks"].as_str().expect("bricks is a string");
    let bytes = base64::engine::general_purpose::STANDARD.decode(bricks).unwrap();
    let dense = value["snapshot"]["slots"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s.as_u64().unwrap() >= 3)
        .count();
    assert!(dense > 0);
    assert_eq!(bytes.len(), dense * 128, "16 words of 8 bytes a dense brick");
    let from_json: WorldReply = decode(&text, Encoding::Json).unwrap();
    let binary = raw_query(
        &raw,
        &SceneKey::World.of(&scene),
        encode(&request, Encoding::Bincode).unwrap(),
        ZEncoding::APPLICATION_OCTET_STREAM,
    )
    .await
    .unwrap();
    let from_bincode: WorldReply = decode(&binary, Encoding::Bincode).unwrap();
    assert_eq!(from_json.snapshot, from_bincode.snapshot);
    assert!(
        from_bincode
            .snapshot
            .unwrap()
            .bricks
            .iter()
            .any(|&w| w > (1 << 53))
    );

    raw.close().await.unwrap();
    client.close().await.unwrap();
    daemon.stop().await;
}
