//! Scenes fed by ROS 2: a subscriber per configured `PointCloud2` topic, on the key
//! expression rmw_zenoh (or the zenoh-bridge-ros2dds) publishes it on. Each CDR cloud
//! becomes an observation of its scene, with the camera pose, intrinsics and workspace the
//! config fixes; its sequence number is the cloud's stamp (nanoseconds), so clouds keep
//! their order across restarts of the robot and of the daemon.

use std::sync::Arc;

use rummage_schemas::PROTOCOL_VERSION;
use rummage_schemas::bus::ObservationPut;
use rummage_schemas::config::Ros2Feed;
use rummage_schemas::keys::SceneId;
use rummage_schemas::ros2::{RosPointCloud2, point_cloud_key};
use tokio_util::sync::CancellationToken;
use tokio_util::task::TaskTracker;
use zenoh::Session;
use zenoh::sample::Sample;

use super::server::{count_refusal, publish_refusal};
use super::session::BusError;
use crate::daemon::{RequestError, Scenes};

/// One configured feed, ready to subscribe.
struct Feed {
    config: Ros2Feed,
    scene: SceneId,
    key: String,
}

/// Subscribes to every feed of `feeds`; each runs on `loops` until `stop`.
pub(super) async fn serve_feeds(
    session: &Session,
    scenes: &Arc<Scenes>,
    feeds: &[Ros2Feed],
    max_bytes: u64,
    stop: &CancellationToken,
    loops: &TaskTracker,
    tasks: &TaskTracker,
) -> Result<(), BusError> {
    for config in feeds {
        let scene = SceneId::new(config.scene.as_str())
            .map_err(|e| BusError::Config(format!("ros2 feed of scene {:?}: {e}", config.scene)))?;
        let key = point_cloud_key(config.key_style, config.domain, &config.topic);
        let sub = session
            .declare_subscriber(&key)
            .await
            .map_err(|e| BusError::Declare {
                key: key.clone(),
                message: e.to_string(),
            })?;
        tracing::info!("scene {scene} fed from ROS 2 topic {} on {key}", config.topic);
        let feed = Feed {
            config: config.clone(),
            scene,
            key,
        };
        let (scenes, session, stop, tasks) = (scenes.clone(), session.clone(), stop.clone(), tasks.clone());
        loops.spawn(async move {
            loop {
                let sample = tokio::select! {
                    s = sub.recv_async() => match s { Ok(s) => s, Err(_) => break },
                    () = stop.cancelled() => break,
                };
                on_cloud(&scenes, &session, &feed, &sample, max_bytes, &tasks).await;
            }
            if let Err(e) = sub.undeclare().await {
                tracing::warn!("undeclaring {}: {e}", feed.key);
            }
        });
    }
    Ok(())
}

/// The observation one CDR payload makes.
fn observation(feed: &Ros2Feed, payload: &[u8], max_bytes: u64) -> Result<ObservationPut, RequestError> {
    let cloud =
        RosPointCloud2::from_cdr(payload, max_bytes).map_err(|e| RequestError::BadCloud(e.to_string()))?;
    let stamp_ns = match cloud.stamp_ns() {
        0 => crate::daemon::now_ms().saturating_mul(1_000_000),
        s => s,
    };
    Ok(ObservationPut {
        version: PROTOCOL_VERSION,
        sequence: stamp_ns,
        stamp_ns,
        cloud: cloud.into_cloud(),
        world_from_camera: feed.world_from_camera.clone(),
        intrinsics: feed.intrinsics.clone(),
        workspace: feed.workspace.clone(),
    })
}

async fn on_cloud(
    scenes: &Arc<Scenes>,
    session: &Session,
    feed: &Feed,
    sample: &Sample,
    max_bytes: u64,
    tasks: &TaskTracker,
) {
    let bytes = sample.payload().to_bytes();
    let queued =
        observation(&feed.config, &bytes, max_bytes).and_then(|put| scenes.observe(&feed.scene, put));
    match queued {
        Ok(pending) => count_refusal(scenes, tasks, pending),
        Err(e) => {
            tracing::debug!("ROS 2 cloud on {} refused: {e}", sample.key_expr());
            publish_refusal(session, scenes, &feed.scene, &e).await;
        }
    }
}
