//! What the daemon says on a scene's events key: its events, and the refusals of puts (which
//! have no one to reply to). Shared by the protocol's subscribers and the ROS 2 feeds.

use std::sync::Arc;

use rummage_schemas::bus::{Event, EventKind};
use rummage_schemas::keys::{SceneId, SceneKey};
use rummage_schemas::{Encoding, PROTOCOL_VERSION, encode};
use tokio_util::task::TaskTracker;
use zenoh::Session;

use super::payload::zenoh_encoding;
use crate::daemon::{Pending, RequestError, Scenes, now_ms};

/// Publishes `event` on its scene's events key, as JSON.
pub(super) async fn publish(session: &Session, event: &Event) {
    // The scenes make events of valid scene ids and plain data: neither can fail, but if it
    // did, the event is logged and dropped rather than published half-made.
    let id = match SceneId::new(event.scene.as_str()) {
        Ok(id) => id,
        Err(e) => return tracing::warn!("an event of scene {:?} not published: {e}", event.scene),
    };
    // Events are JSON: small, and readable by every dashboard.
    let bytes = match encode(event, Encoding::Json) {
        Ok(b) => b,
        Err(e) => return tracing::warn!("an event of scene {id} not published: {e}"),
    };
    let key = SceneKey::Events.of(&id);
    if let Err(e) = session
        .put(&key, bytes)
        .encoding(zenoh_encoding(Encoding::Json))
        .await
    {
        tracing::warn!("publishing on {key}: {e}");
    }
}

/// Awaits a queued put's outcome aside, counting it if the scene refused it.
pub(super) fn count_refusal<T: Send + 'static>(
    scenes: &Arc<Scenes>,
    tasks: &TaskTracker,
    pending: Pending<T>,
) {
    let scenes = scenes.clone();
    tasks.spawn(async move {
        if Scenes::outcome(pending).await.is_err() {
            scenes.refused();
        }
    });
}

/// Counts a put refused before it reached its scene and says so as an error event.
pub(super) async fn publish_refusal(session: &Session, scenes: &Scenes, scene: &SceneId, e: &RequestError) {
    scenes.refused();
    let event = Event {
        version: PROTOCOL_VERSION,
        scene: scene.to_string(),
        stamp_ms: now_ms(),
        event: EventKind::Error {
            code: e.code(),
            message: e.message(),
        },
    };
    publish(session, &event).await;
}
