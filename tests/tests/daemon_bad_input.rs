//! Every kind of bad input of issue 6, sent with a raw Zenoh session: each is refused with
//! a typed error (a `reply_err` for queries, an error event for puts), and the daemon keeps
//! serving the other scenes.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Duration;

use rummage_client::schemas::bus::{ErrorCode, ErrorReply, Event, EventKind, PlanRequest};
use rummage_client::schemas::cloud::{PointCloud2, PointField, datatype};
use rummage_client::schemas::keys::{SceneKey, daemon_status};
use rummage_client::schemas::{Encoding, decode, encode};
use rummage_client::{Client, SceneId, observation};
use rummage_tests::daemon::{
    InProcess, client_config, config, fixture_observation, free_port, raw_query, raw_session, small_plan,
};
use zenoh::bytes::Encoding as ZEncoding;

/// Sends one query and returns the daemon's error reply.
async fn refused(session: &zenoh::Session, key: &str, payload: Vec<u8>, encoding: ZEncoding) -> ErrorReply {
    raw_query(session, key, payload, encoding)
        .await
        .expect_err("the daemon refuses")
}

fn nan_cloud() -> PointCloud2 {
    let field = |name: &str, offset| PointField {
        name: name.into(),
        offset,
        datatype: datatype::FLOAT32,
        count: 1,
    };
    let (w, h) = (64u32, 48u32);
    let data = (0..w * h * 3).flat_map(|_| f32::NAN.to_le_bytes()).collect();
    PointCloud2 {
        height: h,
        width: w,
        fields: vec![field("x", 0), field("y", 4), field("z", 8)],
        is_bigendian: false,
        point_step: 12,
        row_step: 12 * w,
        data,
        is_dense: false,
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_6_bad_input_is_refused_with_typed_errors_and_the_daemon_keeps_running() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(free_port(), dir.path());
    cfg.limits.max_points = 310_000; // the fixture has 307,200
    let daemon = InProcess::start(cfg).await;
    let client = Client::connect(client_config(&daemon.endpoint)).await.unwrap();
    let good = SceneId::new("good").unwrap();
    client
        .observe_and_plan(&good, fixture_observation(1), small_plan())
        .await
        .unwrap();

    let raw = raw_session(&daemon.endpoint).await;
    let plan_key = SceneKey::Plan.of(&good);
    let json = ZEncoding::APPLICATION_JSON;
    let bincode = ZEncoding::APPLICATION_OCTET_STREAM;

    // Our version, then bytes that are no plan request.
    let garbage = |tail: &[u8]| {
        let mut bytes = encode(&rummage_client::schemas::PROTOCOL_VERSION, Encoding::Bincode).unwrap();
        bytes.extend(tail);
        bytes
    };
    let e = refused(&raw, &plan_key, garbage(&[0xff, 0xff, 0xff]), bincode.clone()).await;
    assert_eq!(e.code, ErrorCode::Decode, "{e:?}");
    let e = refused(&raw, &plan_key, b"{}".to_vec(), ZEncoding::TEXT_PLAIN).await;
    assert_eq!(e.code, ErrorCode::Encoding, "{e:?}");
    let e = refused(&raw, &plan_key, br#"{"version":9}"#.to_vec(), json.clone()).await;
    assert_eq!(e.code, ErrorCode::Version, "{e:?}");
    assert!(e.message.contains('9'), "{e:?}");
    let e = refused(&raw, &plan_key, b"not json".to_vec(), json.clone()).await;
    assert_eq!(e.code, ErrorCode::Decode, "not JSON at all: {e:?}");
    let e = refused(&raw, &plan_key, br#"{"horizon":1}"#.to_vec(), json.clone()).await;
    assert_eq!(e.code, ErrorCode::Version, "JSON with no version to read: {e:?}");

    let absurd = [
        PlanRequest {
            horizon: 50,
            max_horizon: 50,
            ..small_plan()
        },
        PlanRequest {
            target_samples: 0,
            ..small_plan()
        },
        PlanRequest::for_target([-0.04, 0.04, 0.1]),
    ];
    for request in absurd {
        let e = refused(
            &raw,
            &plan_key,
            encode(&request, Encoding::Json).unwrap(),
            json.clone(),
        )
        .await;
        assert_eq!(e.code, ErrorCode::InvalidParameter, "{e:?}");
    }
    let unknown = SceneId::new("nobody").unwrap();
    let e = refused(
        &raw,
        &SceneKey::Plan.of(&unknown),
        encode(&small_plan(), Encoding::Bincode).unwrap(),
        bincode.clone(),
    )
    .await;
    assert_eq!(e.code, ErrorCode::UnknownScene, "{e:?}");
    let world = rummage_client::schemas::bus::WorldRequest {
        version: rummage_client::schemas::PROTOCOL_VERSION,
        snapshot: false,
    };
    let e = refused(
        &raw,
        &SceneKey::World.of(&unknown),
        encode(&world, Encoding::Json).unwrap(),
        json.clone(),
    )
    .await;
    assert_eq!(e.code, ErrorCode::UnknownScene, "{e:?}");

    // Puts: each refusal is an error event on its scene.
    let bad = SceneId::new("bad-puts").unwrap();
    let events = raw.declare_subscriber(SceneKey::Events.of(&bad)).await.unwrap();
    // A query the daemon answers on the same link comes after the subscriber's declaration:
    // once it is answered, the daemon routes its events to the subscriber (without it the
    // first refusal's event could go out before, and the wait for it time out).
    let port = daemon.endpoint.rsplit(':').next().unwrap();
    let status_key = daemon_status(&SceneId::new(format!("test-{port}")).unwrap());
    let replies = raw.get(&status_key).encoding(json.clone()).await.unwrap();
    replies.recv_async().await.unwrap().into_result().unwrap();
    let put = |bytes: Vec<u8>, enc: ZEncoding| {
        let raw = raw.clone();
        let key = SceneKey::Observation.of(&bad);
        async move { raw.put(key, bytes).encoding(enc).await.unwrap() }
    };
    let mut huge = fixture_observation(1).cloud;
    huge.data.extend(huge.data.clone());
    huge.height *= 2; // 614,400 points, over the cap
    let cases = [
        (garbage(&[0xfe, 0xfe]), bincode.clone(), ErrorCode::Decode),
        (b"garbage".to_vec(), bincode.clone(), ErrorCode::Version),
        (b"{}".to_vec(), ZEncoding::TEXT_PLAIN, ErrorCode::Encoding),
        (
            encode(&observation(huge, 1), Encoding::Bincode).unwrap(),
            bincode.clone(),
            ErrorCode::CloudTooLarge,
        ),
        (
            encode(&observation(nan_cloud(), 2), Encoding::Json).unwrap(),
            json.clone(),
            ErrorCode::BadCloud,
        ),
    ];
    for (bytes, enc, code) in cases {
        put(bytes, enc).await;
        let sample = tokio::time::timeout(Duration::from_secs(30), events.recv_async())
            .await
            .expect("an error event")
            .unwrap();
        let event: Event = decode(&sample.payload().to_bytes(), Encoding::Json).unwrap();
        assert!(
            matches!(&event.event, EventKind::Error { code: c, .. } if *c == code),
            "wanted {code:?}: {event:?}"
        );
    }

    // Still serving, and the good scene is untouched.
    // The status queryable answers JSON to a JSON query with no payload.
    let replies = raw.get(&status_key).encoding(json.clone()).await.unwrap();
    let sample = replies.recv_async().await.unwrap().into_result().unwrap();
    assert_eq!(sample.encoding().to_string(), "application/json");
    let status: rummage_client::schemas::bus::DaemonStatus =
        serde_json::from_slice(&sample.payload().to_bytes()).unwrap();
    assert_eq!(status.scenes.iter().filter(|s| s.scene == "good").count(), 1);
    let world = client.world(&good, false).await.unwrap();
    assert_eq!((world.summary.observations, world.summary.iteration), (1, 1));
    let again = client.plan(&good, &small_plan()).await.unwrap();
    assert_eq!(again.iteration, 2);
    let status = client.status().await.unwrap();
    assert!(status[0].requests.errors >= 12, "{:?}", status[0].requests);
    raw.close().await.unwrap();
    daemon.stop().await;
}

/// Issue 17, item 6: a payload over its key's byte limit is refused before it is decoded:
/// clouds (a put or a plan) by `limits.max_points`, world and reset requests at 4 KiB.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_17_payloads_over_their_byte_limit_are_refused_before_decoding() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(free_port(), dir.path());
    cfg.limits.max_points = 1_000; // 64,000 bytes of points and 64 KiB of header
    let daemon = InProcess::start(cfg).await;
    let raw = raw_session(&daemon.endpoint).await;
    let scene = SceneId::new("bytes").unwrap();
    let json = ZEncoding::APPLICATION_JSON;
    // Valid JSON with our version, padded past the limit: only its size is wrong.
    let padded = |bytes: usize| {
        let head = format!(
            "{{\"version\":{},\"pad\":\"",
            rummage_client::schemas::PROTOCOL_VERSION
        );
        let mut v = head.into_bytes();
        v.resize(bytes, b'x');
        v.extend(b"\"}");
        v
    };
    let e = refused(&raw, &SceneKey::Plan.of(&scene), padded(200_000), json.clone()).await;
    assert_eq!(e.code, ErrorCode::CloudTooLarge, "{e:?}");
    assert!(e.message.contains("129536-byte limit"), "{e:?}");
    for key in [SceneKey::World.of(&scene), SceneKey::Reset.of(&scene)] {
        let e = refused(&raw, &key, padded(10_000), json.clone()).await;
        assert_eq!(e.code, ErrorCode::InvalidParameter, "{key}: {e:?}");
        assert!(e.message.contains("4096-byte limit"), "{key}: {e:?}");
    }
    let events = raw.declare_subscriber(SceneKey::Events.of(&scene)).await.unwrap();
    raw.put(SceneKey::Observation.of(&scene), padded(200_000))
        .encoding(json.clone())
        .await
        .unwrap();
    let sample = tokio::time::timeout(Duration::from_secs(30), events.recv_async())
        .await
        .expect("an error event")
        .unwrap();
    let event: Event = decode(&sample.payload().to_bytes(), Encoding::Json).unwrap();
    assert!(
        matches!(
            &event.event,
            EventKind::Error {
                code: ErrorCode::CloudTooLarge,
                ..
            }
        ),
        "{event:?}"
    );
    raw.close().await.unwrap();
    daemon.stop().await;
}
