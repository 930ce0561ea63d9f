//! The daemon on the bus: a subscriber per put, a queryable per query, the liveliness
//! token and the event publisher; one tracked task per query so scenes answer in parallel.

use std::sync::Arc;

use rummage_schemas::Encoding;
use rummage_schemas::bus::{Event, ExecutedPut, ObservationPut, PlanRequest, WorldRequest};
use rummage_schemas::keys::{self, SceneId, SceneKey};
use tokio::sync::mpsc;
use tokio_util::task::TaskTracker;
use zenoh::Session;
use zenoh::handlers::{FifoChannel, FifoChannelHandler, IntoHandler};
use zenoh::query::Query;
use zenoh::sample::Sample;

use super::events::{count_refusal, publish, publish_refusal};
use super::payload::{decode_request_aside, encode_reply, encoding_of, error_payload, zenoh_encoding};
use super::session::BusError;
use crate::controller::TaskController;
use crate::daemon::{CloudSizeError, Oversize, ParameterError, PutKind, PutsAhead, RequestError, Scenes};

/// What the daemon serves besides its own protocol's defaults: the scenes it owns, the
/// scenes fed from ROS 2 topics, and the largest CDR payload accepted.
#[derive(Debug, Clone, Copy)]
pub struct ServeOptions<'a> {
    /// The feeds of the config.
    pub feeds: &'a [rummage_schemas::config::Ros2Feed],
    /// Bytes.
    pub max_bytes: u64,
    /// The scenes whose keys the daemon declares.
    pub owned: &'a rummage_schemas::keys::ScenePattern,
}

fn declare_error(key: &str, e: impl std::fmt::Display) -> BusError {
    BusError::Declare {
        key: key.to_string(),
        message: e.to_string(),
    }
}

/// Declares the daemon's keys on `session`; requests go to `scenes`, events from
/// `events` are published. Its loops and the tasks answering requests run on the
/// controller's tracker. On its stop signal every key and token is undeclared and the
/// loops drop their handles on the scenes (the requests in flight finish, the daemon bounds
/// that); the event loop goes on until the last scene has ended, so what a scene says
/// while it finishes its queue still goes out.
pub async fn serve(
    session: Session,
    scenes: Arc<Scenes>,
    mut events: mpsc::Receiver<Event>,
    daemon_id: &SceneId,
    controller: &TaskController,
    options: &ServeOptions<'_>,
) -> Result<(), BusError> {
    let (stop, tasks) = (controller.stop(), controller.tracker());
    super::ros2::serve_feeds(&session, &scenes, options.feeds, options.max_bytes, controller).await?;

    let max_bytes = usize::try_from(options.max_bytes).unwrap_or(usize::MAX);
    let status_key = keys::daemon_status(daemon_id);
    let token_key = keys::daemon_token(daemon_id);
    let mut subscribers = Vec::new();
    for part in [SceneKey::Observation, SceneKey::Executed] {
        let key = part.of_scenes(options.owned);
        let sub = session
            .declare_subscriber(&key)
            .with(counted_puts(&scenes, part))
            .await
            .map_err(|e| declare_error(&key, e))?;
        subscribers.push((part, sub));
    }
    // One queryable over every part of the owned scenes: plan, world and reset are answered,
    // any other part gets the `key` error (a query nothing matched would get no reply).
    let queries_key = keys::scene_queries(options.owned);
    let scene_queries = session
        .declare_queryable(&queries_key)
        .with(queries_behind_puts(&scenes))
        .await
        .map_err(|e| declare_error(&queries_key, e))?;
    let status = session
        .declare_queryable(&status_key)
        .with(queries_behind_puts(&scenes))
        .await
        .map_err(|e| declare_error(&status_key, e))?;
    // The daemon's token, and the one naming the session its replies come from (clients
    // trust only replies from sessions so named).
    let session_key = keys::daemon_session_token(daemon_id, &session.zid().to_string());
    let mut tokens = Vec::new();
    for key in [&token_key, &session_key] {
        let token = session
            .liveliness()
            .declare_token(key)
            .await
            .map_err(|e| declare_error(key, e))?;
        tokens.push(token);
    }

    for (part, sub) in subscribers {
        let (scenes, session, stop) = (scenes.clone(), session.clone(), stop.clone());
        let queries = tasks.clone();
        tasks.spawn(async move {
            loop {
                let sample = tokio::select! {
                    s = sub.recv_async() => match s { Ok(s) => s, Err(_) => break },
                    () = stop.cancelled() => break,
                };
                on_put(&scenes, &session, part, &sample, &queries, max_bytes).await;
            }
            if let Err(e) = sub.undeclare().await {
                tracing::warn!("undeclaring a subscriber: {e}");
            }
        });
    }
    for q in [scene_queries, status] {
        let (scenes, stop, queries) = (scenes.clone(), stop.clone(), tasks.clone());
        tasks.spawn(async move {
            loop {
                let (ahead, query) = tokio::select! {
                    q = q.recv_async() => match q { Ok(q) => q, Err(_) => break },
                    () = stop.cancelled() => break,
                };
                let scenes = scenes.clone();
                queries.spawn(async move { on_query(&scenes, query, ahead, max_bytes).await });
            }
            if let Err(e) = q.undeclare().await {
                tracing::warn!("undeclaring a queryable: {e}");
            }
        });
    }
    {
        let session = session.clone();
        tasks.spawn(async move {
            // Ends when every sender is gone: the scenes' tasks and the scene table.
            while let Some(event) = events.recv().await {
                publish(&session, &event).await;
            }
        });
    }
    // The daemon's tokens go when it stops taking requests, with its keys.
    let stop = stop.clone();
    tasks.spawn(async move {
        stop.cancelled().await;
        for token in tokens {
            if let Err(e) = token.undeclare().await {
                tracing::warn!("undeclaring a liveliness token: {e}");
            }
        }
    });
    Ok(())
}

/// What a put is, by the part of the scene's keys it came on.
fn put_kind(part: SceneKey) -> Option<PutKind> {
    match part {
        SceneKey::Observation => Some(PutKind::Observation),
        SceneKey::Executed => Some(PutKind::Executed),
        SceneKey::Plan | SceneKey::World | SceneKey::Reset | SceneKey::Events => None,
    }
}

/// A subscriber's handler that counts each put of a scene as it comes off the bus, in
/// Zenoh's delivery order, before queueing it for its loop (Zenoh's own FIFO channel).
fn counted_puts(
    scenes: &Arc<Scenes>,
    part: SceneKey,
) -> (
    impl Fn(Sample) + Send + Sync + 'static,
    FifoChannelHandler<Sample>,
) {
    let (forward, handler) = FifoChannel::default().into_handler();
    let scenes = scenes.clone();
    let count = move |sample: Sample| {
        if let (Some((scene, _)), Some(kind)) = (keys::parse(sample.key_expr().as_str()), put_kind(part)) {
            scenes.put_arrived(&scene, kind);
        }
        forward.call(sample);
    };
    (count, handler)
}

/// A queryable's handler that hands each plan query over with the puts of its scene that
/// came off the bus before it (Zenoh delivers a session's puts and queries in the order
/// they were sent), which the plan waits for.
fn queries_behind_puts(
    scenes: &Arc<Scenes>,
) -> (
    impl Fn(Query) + Send + Sync + 'static,
    FifoChannelHandler<(PutsAhead, Query)>,
) {
    let (forward, handler) = FifoChannel::default().into_handler();
    let scenes = scenes.clone();
    let behind = move |query: Query| {
        let ahead = match keys::parse(query.key_expr().as_str()) {
            Some((scene, SceneKey::Plan)) => scenes.puts_ahead(&scene),
            _ => PutsAhead::default(),
        };
        forward.call((ahead, query));
    };
    (behind, handler)
}

/// The largest executed report accepted, bytes: [`crate::daemon::MAX_REPORT_MOVES`] moves
/// in JSON fit in well under this.
pub const MAX_EXECUTED_BYTES: usize = 256 << 10;

/// The largest world, reset or status request accepted, bytes (each is a few bytes).
pub const MAX_SMALL_REQUEST_BYTES: usize = 4 << 10;

fn oversize(what: &'static str, max_bytes: usize, bytes: usize) -> Oversize {
    Oversize {
        what,
        bytes,
        max_bytes,
    }
}

fn cloud_too_large(what: &'static str, max_bytes: usize) -> impl FnOnce(usize) -> RequestError {
    move |bytes| RequestError::CloudTooLarge(CloudSizeError::Bytes(oversize(what, max_bytes, bytes)))
}

fn too_large(what: &'static str, max_bytes: usize) -> impl FnOnce(usize) -> RequestError {
    move |bytes| RequestError::InvalidParameter(ParameterError::TooLarge(oversize(what, max_bytes, bytes)))
}

async fn on_put(
    scenes: &Arc<Scenes>,
    session: &Session,
    part: SceneKey,
    sample: &Sample,
    tasks: &TaskTracker,
    max_bytes: usize,
) {
    let key = sample.key_expr().as_str().to_string();
    let Some((scene, _)) = keys::parse(&key) else {
        scenes.refused();
        tracing::debug!("put on {key}: not a scene key");
        return;
    };
    // Decoded aside, and queued here in arrival order; the outcome is awaited aside (the
    // scene publishes its own refusals as events, this only counts them).
    let payload = sample.payload().clone();
    let queued = match (encoding_of(Some(sample.encoding())), part) {
        (Err(e), _) => Err(e),
        (Ok(enc), SceneKey::Observation) => {
            let limit = cloud_too_large("an observation", max_bytes);
            decode_request_aside::<ObservationPut>(payload, enc, max_bytes, limit)
                .await
                .and_then(|put| scenes.observe(&scene, put))
                .map(|pending| count_refusal(scenes, tasks, pending))
        }
        (Ok(enc), SceneKey::Executed) => {
            let limit = too_large("an executed report", MAX_EXECUTED_BYTES);
            decode_request_aside::<ExecutedPut>(payload, enc, MAX_EXECUTED_BYTES, limit)
                .await
                .and_then(|put| scenes.executed(&scene, put))
                .map(|pending| count_refusal(scenes, tasks, pending))
        }
        (Ok(_), SceneKey::Plan | SceneKey::World | SceneKey::Reset | SceneKey::Events) => {
            Err(RequestError::Key(key.clone()))
        }
    };
    // Queued or refused: plans that came after it need not wait for it any longer.
    if let Some(kind) = put_kind(part) {
        scenes.put_done(&scene, kind);
    }
    // A refused put has no reply: it becomes an error event on the scene.
    if let Err(e) = queued {
        tracing::debug!("put on {key} refused: {e}");
        publish_refusal(session, scenes, &scene, &e).await;
    }
}

async fn on_query(scenes: &Scenes, query: Query, ahead: PutsAhead, max_bytes: usize) {
    let key = query.key_expr().as_str().to_string();
    let encoding = match encoding_of(query.encoding()) {
        Ok(e) => e,
        Err(e) => {
            scenes.refused();
            reply_err(&query, &e, Encoding::Json).await;
            return;
        }
    };
    let payload = query.payload().cloned().unwrap_or_default();
    let result = answer(scenes, &key, payload, encoding, ahead, max_bytes).await;
    match result {
        Ok(payload) => {
            if let Err(e) = query
                .reply(query.key_expr().clone(), payload)
                .encoding(zenoh_encoding(encoding))
                .await
            {
                tracing::warn!("replying on {key}: {e}");
            }
        }
        Err(e) => {
            scenes.refused();
            tracing::debug!("query on {key} refused: {e}");
            reply_err(&query, &e, encoding).await;
        }
    }
}

async fn reply_err(query: &Query, e: &RequestError, encoding: Encoding) {
    if let Err(err) = query
        .reply_err(error_payload(e, encoding))
        .encoding(zenoh_encoding(encoding))
        .await
    {
        tracing::warn!("replying an error on {}: {err}", query.key_expr());
    }
}

async fn answer(
    scenes: &Scenes,
    key: &str,
    payload: zenoh::bytes::ZBytes,
    encoding: Encoding,
    ahead: PutsAhead,
    max_bytes: usize,
) -> Result<Vec<u8>, RequestError> {
    let small = |what| too_large(what, MAX_SMALL_REQUEST_BYTES);
    if key.starts_with(keys::DAEMONS) {
        if payload.len() > MAX_SMALL_REQUEST_BYTES {
            return Err(small("a status request")(payload.len()));
        }
        return encode_reply(&scenes.status(), encoding);
    }
    let (scene, part) = keys::parse(key).ok_or_else(|| RequestError::Key(key.to_string()))?;
    match part {
        SceneKey::Plan => {
            let limit = cloud_too_large("a plan request", max_bytes);
            let request: PlanRequest = decode_request_aside(payload, encoding, max_bytes, limit).await?;
            encode_reply(&scenes.plan_behind(&scene, request, ahead).await?, encoding)
        }
        SceneKey::World => {
            let limit = small("a world request");
            let request: WorldRequest =
                decode_request_aside(payload, encoding, MAX_SMALL_REQUEST_BYTES, limit).await?;
            let reply = scenes.world(&scene, request.snapshot).await?;
            // A snapshot's encoding is megabytes: aside too.
            tokio::task::spawn_blocking(move || encode_reply(&reply, encoding))
                .await
                .map_err(|e| RequestError::Internal(format!("encoding the reply: {e}")))?
        }
        SceneKey::Reset => {
            let limit = small("a reset request");
            let _: rummage_schemas::bus::ResetRequest =
                decode_request_aside(payload, encoding, MAX_SMALL_REQUEST_BYTES, limit).await?;
            encode_reply(&scenes.reset(&scene).await?, encoding)
        }
        SceneKey::Observation | SceneKey::Executed | SceneKey::Events => {
            Err(RequestError::Key(key.to_string()))
        }
    }
}
