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
use rummage_schemas::ros2::{
    Ros2KeyStyle, RosPointCloud2, point_cloud_key, rmw_node_token, rmw_subscription_token,
};
use tokio_util::task::TaskTracker;
use zenoh::Session;
use zenoh::sample::Sample;

use super::events::{count_refusal, publish_refusal};
use super::session::BusError;
use crate::controller::TaskController;
use crate::daemon::{RequestError, Scenes};

/// One configured feed, ready to subscribe.
struct Feed {
    config: Ros2Feed,
    scene: SceneId,
    key: String,
}

/// Declares a liveliness token on `key`, as rmw_zenoh's entities do.
async fn declare_token(session: &Session, key: &str) -> Result<zenoh::liveliness::LivelinessToken, BusError> {
    session
        .liveliness()
        .declare_token(key)
        .await
        .map_err(|e| BusError::Declare {
            key: key.to_string(),
            message: e.to_string(),
        })
}

/// Subscribes to every feed of `feeds`; each runs on the controller's tracker until its
/// stop signal. A feed over
/// rmw_zenoh also declares the liveliness tokens of a ROS 2 node and its subscription, so
/// the robot's ROS 2 graph shows the daemon; they live as long as the feed's loop.
pub(super) async fn serve_feeds(
    session: &Session,
    scenes: &Arc<Scenes>,
    feeds: &[Ros2Feed],
    max_bytes: u64,
    controller: &TaskController,
) -> Result<(), BusError> {
    let (stop, tasks) = (controller.stop(), controller.tracker());
    let zid = session.zid().to_string();
    // One node token per ROS 2 domain, shared by that domain's feeds.
    let mut nodes: Vec<(u32, Arc<zenoh::liveliness::LivelinessToken>)> = Vec::new();
    for (n, config) in feeds.iter().enumerate() {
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
        let mut tokens = Vec::new();
        let mut node = None;
        if config.key_style == Ros2KeyStyle::RmwZenoh {
            if !nodes.iter().any(|(d, _)| *d == config.domain) {
                let token = declare_token(session, &rmw_node_token(config.domain, &zid)).await?;
                nodes.push((config.domain, Arc::new(token)));
            }
            node = nodes
                .iter()
                .find(|(d, _)| *d == config.domain)
                .map(|(_, t)| t.clone());
            let entity = u32::try_from(n).unwrap_or(u32::MAX - 1).saturating_add(1);
            let token = rmw_subscription_token(config.domain, &zid, entity, &config.topic);
            tokens.push(declare_token(session, &token).await?);
        }
        let feed = Feed {
            config: config.clone(),
            scene,
            key,
        };
        let (scenes, session, stop, feed_tasks) =
            (scenes.clone(), session.clone(), stop.clone(), tasks.clone());
        tasks.spawn(async move {
            loop {
                let sample = tokio::select! {
                    s = sub.recv_async() => match s { Ok(s) => s, Err(_) => break },
                    () = stop.cancelled() => break,
                };
                on_cloud(&scenes, &session, &feed, &sample, max_bytes, &feed_tasks).await;
            }
            if let Err(e) = sub.undeclare().await {
                tracing::warn!("undeclaring {}: {e}", feed.key);
            }
            for token in tokens {
                if let Err(e) = token.undeclare().await {
                    tracing::warn!("undeclaring a liveliness token of {}: {e}", feed.key);
                }
            }
            drop(node);
        });
    }
    Ok(())
}

/// The observation one CDR payload makes.
fn observation(feed: &Ros2Feed, payload: &[u8], max_bytes: u64) -> Result<ObservationPut, RequestError> {
    let cloud = RosPointCloud2::from_cdr(payload, max_bytes).map_err(|e| RequestError::BadCloud(e.into()))?;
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

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)] // a test fails loudly on bad data

    use rummage_schemas::cloud::{PointCloud2, PointField, datatype};
    use rummage_schemas::ros2::{RosHeader, RosTime};

    use super::*;

    fn cdr(sec: i32, nanosec: u32) -> Vec<u8> {
        let field = |name: &str, offset| PointField {
            name: name.into(),
            offset,
            datatype: datatype::FLOAT32,
            count: 1,
        };
        let cloud = PointCloud2 {
            height: 1,
            width: 1,
            fields: vec![field("x", 0), field("y", 4), field("z", 8)],
            is_bigendian: false,
            point_step: 12,
            row_step: 12,
            data: [0.0f32, 0.0, 1.0].iter().flat_map(|v| v.to_le_bytes()).collect(),
            is_dense: true,
        };
        let header = RosHeader {
            stamp: RosTime { sec, nanosec },
            frame_id: "camera".into(),
        };
        RosPointCloud2::from_cloud(&cloud, header).to_cdr().unwrap()
    }

    fn feed() -> Ros2Feed {
        Ros2Feed {
            scene: "shelf".into(),
            domain: 0,
            topic: "/camera/depth/points".into(),
            key_style: Ros2KeyStyle::RmwZenoh,
            world_from_camera: None,
            intrinsics: None,
            workspace: None,
        }
    }

    #[test]
    fn issue_14_a_stamp_of_zero_becomes_the_daemons_clock() {
        let before = crate::daemon::now_ms() * 1_000_000;
        let put = observation(&feed(), &cdr(0, 0), 1 << 20).unwrap();
        let after = crate::daemon::now_ms() * 1_000_000;
        assert!(
            (before..=after).contains(&put.sequence),
            "{} not in {before}..={after}",
            put.sequence
        );
        assert_eq!(put.stamp_ns, put.sequence);
        // A stamped cloud keeps its stamp as its sequence number.
        let put = observation(&feed(), &cdr(1_700_000_000, 5), 1 << 20).unwrap();
        assert_eq!(put.sequence, 1_700_000_000_000_000_005);
    }
}
