//! The Zenoh client of `rummaged`: puts for observations and executed reports, queries
//! for plans, world summaries, resets and daemon status.

use std::time::Duration;

use rummage_schemas::bus::{
    DaemonStatus, ErrorReply, ExecutedPut, ObservationPut, PlanReply, PlanRequest, ResetReply, ResetRequest,
    WorldReply, WorldRequest,
};
use rummage_schemas::cloud::PointCloud2;
use rummage_schemas::keys::{self, SceneId, SceneKey};
use rummage_schemas::{Encoding, PROTOCOL_VERSION, decode, encode};
use serde::Serialize;
use serde::de::DeserializeOwned;
use zenoh::Session;
use zenoh::qos::CongestionControl;

use crate::config::ClientConfig;
use crate::error::ClientError;
use crate::events::EventStream;
use crate::trust::Daemons;

/// An observation of `cloud` with sequence number `sequence`, taken now, from a fixed
/// camera (no pose), intrinsics estimated, the automatic workspace.
pub fn observation(cloud: PointCloud2, sequence: u64) -> ObservationPut {
    let stamp_ns = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0);
    ObservationPut {
        version: PROTOCOL_VERSION,
        sequence,
        stamp_ns,
        cloud,
        world_from_camera: None,
        intrinsics: None,
        workspace: None,
    }
}

fn zenoh_error(e: impl std::fmt::Display) -> ClientError {
    ClientError::Zenoh(e.to_string())
}

fn zenoh_encoding(e: Encoding) -> zenoh::bytes::Encoding {
    match e {
        Encoding::Json => zenoh::bytes::Encoding::APPLICATION_JSON,
        Encoding::Bincode => zenoh::bytes::Encoding::APPLICATION_OCTET_STREAM,
    }
}

/// A connection to the daemons on the bus.
#[derive(Debug, Clone)]
pub struct Client {
    session: Session,
    config: ClientConfig,
    daemons: std::sync::Arc<Daemons>,
}

impl Client {
    /// Opens a Zenoh session as `config` says.
    pub async fn connect(config: ClientConfig) -> Result<Self, ClientError> {
        let z = config.zenoh().map_err(zenoh_error)?;
        let session = zenoh::open(z).await.map_err(zenoh_error)?;
        Ok(Self {
            session,
            config,
            daemons: Default::default(),
        })
    }

    /// The configuration it was opened with.
    pub fn config(&self) -> &ClientConfig {
        &self.config
    }

    fn encode<T: Serialize>(&self, value: &T) -> Result<Vec<u8>, ClientError> {
        encode(value, self.config.encoding).map_err(|e| ClientError::Codec(e.to_string()))
    }

    /// Puts `value` on `key` once some subscriber (the daemon serving `scene`) matches it:
    /// a put sent before the daemon's subscription has reached this session, just after
    /// [`Client::connect`], would be dropped unheard. Waits at most the client timeout.
    async fn put<T: Serialize>(&self, scene: &SceneId, key: &str, value: &T) -> Result<(), ClientError> {
        let bytes = self.encode(value)?;
        let publisher = self
            .session
            .declare_publisher(key.to_string())
            .encoding(zenoh_encoding(self.config.encoding))
            // A cloud must not be dropped under load: block instead.
            .congestion_control(CongestionControl::Block)
            .await
            .map_err(zenoh_error)?;
        let started = std::time::Instant::now();
        while !publisher.matching_status().await.map_err(zenoh_error)?.matching() {
            if started.elapsed() >= self.config.timeout {
                return Err(ClientError::NoDaemon {
                    scene: scene.as_str().to_string(),
                    key: key.to_string(),
                });
            }
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
        publisher.put(bytes).await.map_err(zenoh_error)?;
        publisher.undeclare().await.map_err(zenoh_error)
    }

    /// Sends one query and returns the first reply (a daemon's refusal is
    /// [`ClientError::Daemon`]).
    async fn query<R: DeserializeOwned>(
        &self,
        key: &str,
        payload: Option<Vec<u8>>,
        timeout: Duration,
    ) -> Result<R, ClientError> {
        let mut get = self
            .session
            .get(key)
            .encoding(zenoh_encoding(self.config.encoding))
            .consolidation(zenoh::query::ConsolidationMode::None)
            .timeout(timeout);
        if let Some(p) = payload {
            get = get.payload(p);
        }
        let replies = get.await.map_err(zenoh_error)?;
        let no_reply = || ClientError::NoReply {
            key: key.to_string(),
            timeout_ms: timeout.as_millis() as u64,
        };
        let asked = std::time::Instant::now();
        // Replies come as they arrive (no consolidation): the first from a daemon's session
        // is the answer, and any other replier is dropped.
        let (mut untrusted, mut refreshed) = (0_usize, false);
        let reply = loop {
            let Ok(reply) = replies.recv_async().await else {
                if untrusted > 0 {
                    return Err(ClientError::Untrusted {
                        key: key.to_string(),
                        replies: untrusted,
                    });
                }
                // The query ended with no reply before its timeout: no queryable matched.
                return Err(match rummage_schemas::keys::parse(key) {
                    Some((scene, _)) if asked.elapsed() + Duration::from_millis(50) < timeout => {
                        ClientError::NoDaemon {
                            scene: scene.to_string(),
                            key: key.to_string(),
                        }
                    }
                    _ => no_reply(),
                });
            };
            let Some(zid) = reply.replier_id().map(|id| id.zid().to_string()) else {
                untrusted += 1;
                continue;
            };
            if !self.daemons.knows(&zid) && !refreshed {
                // A daemon seen for the first time (or since restarted): look again, once.
                refreshed = true;
                self.daemons
                    .refresh(&self.session, self.config.timeout.min(Duration::from_secs(2)))
                    .await?;
            }
            if self.daemons.knows(&zid) {
                break reply;
            }
            untrusted += 1;
        };
        match reply.result() {
            Ok(sample) => {
                let encoding =
                    Encoding::from_mime(&sample.encoding().to_string()).unwrap_or(self.config.encoding);
                decode(&sample.payload().to_bytes(), encoding).map_err(|e| ClientError::Codec(e.to_string()))
            }
            Err(err) => {
                let encoding =
                    Encoding::from_mime(&err.encoding().to_string()).unwrap_or(self.config.encoding);
                let bytes = err.payload().to_bytes();
                match decode::<ErrorReply>(&bytes, encoding) {
                    Ok(e) => Err(ClientError::Daemon {
                        code: e.code,
                        message: e.message,
                    }),
                    // A reply_err from elsewhere (e.g. a timeout inside Zenoh).
                    Err(_) => Err(ClientError::Zenoh(String::from_utf8_lossy(&bytes).into_owned())),
                }
            }
        }
    }

    /// Sends an observation (a put, sent once a daemon subscribes to the scene's key, else
    /// [`ClientError::NoDaemon`] after the client timeout; its integration is confirmed by
    /// an `observation_integrated` event, or by a plan naming its sequence number).
    pub async fn observe(&self, scene: &SceneId, observation: &ObservationPut) -> Result<(), ClientError> {
        self.put(scene, &SceneKey::Observation.of(scene), observation)
            .await
    }

    /// Asks for a plan; waits the request's deadline plus the client timeout.
    pub async fn plan(&self, scene: &SceneId, request: &PlanRequest) -> Result<PlanReply, ClientError> {
        let bytes = self.encode(request)?;
        let wait = self.config.timeout + Duration::from_millis(u64::from(request.deadline_ms));
        self.query(&SceneKey::Plan.of(scene), Some(bytes), wait).await
    }

    /// Observes and plans in one round trip.
    pub async fn observe_and_plan(
        &self,
        scene: &SceneId,
        observation: ObservationPut,
        mut request: PlanRequest,
    ) -> Result<PlanReply, ClientError> {
        request.after_sequence = Some(observation.sequence);
        request.observation = Some(observation);
        self.plan(scene, &request).await
    }

    /// The scene's summary, and its world model if `snapshot`.
    pub async fn world(&self, scene: &SceneId, snapshot: bool) -> Result<WorldReply, ClientError> {
        let request = WorldRequest {
            version: PROTOCOL_VERSION,
            snapshot,
        };
        let bytes = self.encode(&request)?;
        self.query(&SceneKey::World.of(scene), Some(bytes), self.config.timeout)
            .await
    }

    /// Reports what was executed (a put; applied in order with the scene's observations).
    pub async fn report(&self, scene: &SceneId, executed: &ExecutedPut) -> Result<(), ClientError> {
        self.put(scene, &SceneKey::Executed.of(scene), executed).await
    }

    /// Forgets a scene.
    pub async fn reset(&self, scene: &SceneId) -> Result<ResetReply, ClientError> {
        let bytes = self.encode(&ResetRequest {
            version: PROTOCOL_VERSION,
        })?;
        self.query(&SceneKey::Reset.of(scene), Some(bytes), self.config.timeout)
            .await
    }

    /// A live stream of one scene's events (`None`: every scene's).
    pub async fn events(&self, scene: Option<&SceneId>) -> Result<EventStream, ClientError> {
        let key = match scene {
            Some(s) => SceneKey::Events.of(s),
            None => SceneKey::Events.every_scene(),
        };
        let subscriber = self.session.declare_subscriber(key).await.map_err(zenoh_error)?;
        Ok(EventStream { subscriber })
    }

    /// The ids of the daemons alive on the bus now (their liveliness tokens).
    pub async fn daemons(&self) -> Result<Vec<String>, ClientError> {
        let replies = self
            .session
            .liveliness()
            .get(keys::every_daemon())
            .timeout(self.config.timeout.min(Duration::from_secs(2)))
            .await
            .map_err(zenoh_error)?;
        let mut ids = Vec::new();
        while let Ok(reply) = replies.recv_async().await {
            if let Ok(sample) = reply.result()
                && let Some(id) = keys::daemon_of_token(sample.key_expr().as_str())
            {
                ids.push(id.to_string());
            }
        }
        ids.sort();
        ids.dedup();
        Ok(ids)
    }

    /// Every live daemon's status.
    pub async fn status(&self) -> Result<Vec<DaemonStatus>, ClientError> {
        let mut out = Vec::new();
        for id in self.daemons().await? {
            let id = SceneId::new(id).map_err(|e| ClientError::Codec(e.to_string()))?;
            out.push(
                self.query(&keys::daemon_status(&id), None, self.config.timeout)
                    .await?,
            );
        }
        Ok(out)
    }

    /// Closes the session.
    pub async fn close(self) -> Result<(), ClientError> {
        self.session.close().await.map_err(zenoh_error)
    }
}
