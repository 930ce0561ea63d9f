//! The daemon's scenes: one task each, started on a scene's first observation (or on
//! restart, from the store), and the requests the bus hands over.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rummage_schemas::PROTOCOL_VERSION;
use rummage_schemas::bus::{
    DaemonStatus, ExecutedPut, ObservationPut, PlanReply, PlanRequest, ResetReply, SceneBrief, WorldReply,
};
use rummage_schemas::keys::SceneId;
use tokio::sync::oneshot;
use tokio_util::task::TaskTracker;

use super::actor::{Command, SceneContext, SceneHandle};
use super::error::RequestError;
use super::scene::Scene;
use super::stats::Counter;
use rummage_engine::scene::Integrated;

/// The scenes and what they share.
#[derive(Debug)]
pub struct Scenes {
    handles: Mutex<BTreeMap<SceneId, Entry>>,
    cx: SceneContext,
    tracker: TaskTracker,
    mailbox: usize,
    max_scenes: usize,
    observation_wait: Duration,
    id: String,
    started: Instant,
}

/// How the scenes are run.
#[derive(Debug, Clone)]
pub struct ScenesConfig {
    /// The daemon id.
    pub id: String,
    /// Queued requests per scene.
    pub mailbox: usize,
    /// Most scenes.
    pub max_scenes: usize,
    /// Longest wait for a named observation.
    pub observation_wait: Duration,
}

/// A scene's mailbox and its brief (which its task keeps current).
type Entry = (SceneHandle, Arc<Mutex<SceneBrief>>);

/// A queued request's result, to come.
pub type Pending<T> = oneshot::Receiver<Result<T, RequestError>>;

async fn receive<T>(rx: oneshot::Receiver<Result<T, RequestError>>) -> Result<T, RequestError> {
    rx.await.unwrap_or(Err(RequestError::ShuttingDown))
}

impl Scenes {
    /// Scenes restored from `restored`, their tasks on `tracker`.
    pub fn new(config: ScenesConfig, cx: SceneContext, tracker: TaskTracker, restored: Vec<Scene>) -> Self {
        let scenes = Self {
            handles: Mutex::new(BTreeMap::new()),
            cx,
            tracker,
            mailbox: config.mailbox,
            max_scenes: config.max_scenes,
            observation_wait: config.observation_wait,
            id: config.id,
            started: Instant::now(),
        };
        for scene in restored {
            if let Ok(id) = SceneId::new(scene.id()) {
                scenes.start(id, scene);
            }
        }
        scenes
    }

    fn start(&self, id: SceneId, scene: Scene) -> SceneHandle {
        let brief = Arc::new(Mutex::new(SceneBrief {
            scene: id.to_string(),
            iteration: scene.iteration(),
            last_sequence: scene.last_sequence(),
        }));
        let handle = SceneHandle::spawn(scene, self.cx.clone(), brief.clone(), self.mailbox, &self.tracker);
        let mut map = self.handles.lock().unwrap_or_else(|p| p.into_inner());
        map.insert(id, (handle.clone(), brief));
        handle
    }

    fn existing(&self, id: &SceneId) -> Option<SceneHandle> {
        let map = self.handles.lock().unwrap_or_else(|p| p.into_inner());
        map.get(id).map(|(h, _)| h.clone())
    }

    fn get_or_start(&self, id: &SceneId) -> Result<SceneHandle, RequestError> {
        if let Some(h) = self.existing(id) {
            return Ok(h);
        }
        let count = self.handles.lock().unwrap_or_else(|p| p.into_inner()).len();
        if count >= self.max_scenes {
            return Err(RequestError::Busy(format!(
                "{id}: the daemon holds its maximum of {} scenes",
                self.max_scenes
            )));
        }
        Ok(self.start(id.clone(), Scene::new(id.as_str())))
    }

    fn known(&self, id: &SceneId) -> Result<SceneHandle, RequestError> {
        self.existing(id)
            .ok_or_else(|| RequestError::UnknownScene(id.to_string()))
    }

    /// Counts a request refused before it reached a scene.
    pub fn refused(&self) {
        self.cx.stats.count(Counter::Error);
    }

    /// Queues an observation (puts of one scene are queued in the order they arrive);
    /// await the result with [`Scenes::outcome`]. A refused put is also published as an
    /// error event.
    pub fn observe(&self, id: &SceneId, put: ObservationPut) -> Result<Pending<Integrated>, RequestError> {
        let handle = self.get_or_start(id)?;
        let (tx, rx) = oneshot::channel();
        handle.send(id.as_str(), Command::Observe(Box::new(put), Some(tx)))?;
        Ok(rx)
    }

    /// What a queued request came to.
    pub async fn outcome<T>(pending: Pending<T>) -> Result<T, RequestError> {
        receive(pending).await
    }

    /// Plans, after waiting (bounded) for the observation the request names.
    pub async fn plan(&self, id: &SceneId, request: PlanRequest) -> Result<PlanReply, RequestError> {
        // A plan that brings or names an observation may be the scene's first request.
        let handle = if request.observation.is_some() || request.after_sequence.is_some() {
            self.get_or_start(id)?
        } else {
            self.known(id)?
        };
        if let (Some(wanted), None) = (request.after_sequence, &request.observation) {
            let wait = self
                .observation_wait
                .min(Duration::from_millis(u64::from(request.deadline_ms)));
            handle.wait_for(wanted, wait).await?;
        }
        let (tx, rx) = oneshot::channel();
        handle.send(id.as_str(), Command::Plan(Box::new(request), tx))?;
        receive(rx).await
    }

    /// The scene's summary (and snapshot).
    pub async fn world(&self, id: &SceneId, snapshot: bool) -> Result<WorldReply, RequestError> {
        let handle = self.known(id)?;
        let (tx, rx) = oneshot::channel();
        handle.send(id.as_str(), Command::World(snapshot, tx))?;
        receive(rx).await
    }

    /// Queues an executed report, like [`Scenes::observe`].
    pub fn executed(&self, id: &SceneId, put: ExecutedPut) -> Result<Pending<u32>, RequestError> {
        let handle = self.known(id)?;
        let (tx, rx) = oneshot::channel();
        handle.send(id.as_str(), Command::Executed(Box::new(put), Some(tx)))?;
        Ok(rx)
    }

    /// Forgets a scene.
    pub async fn reset(&self, id: &SceneId) -> Result<ResetReply, RequestError> {
        let Some(handle) = self.existing(id) else {
            return Ok(ResetReply {
                version: PROTOCOL_VERSION,
                scene: id.to_string(),
                existed: false,
            });
        };
        let (tx, rx) = oneshot::channel();
        handle.send(id.as_str(), Command::Reset(tx))?;
        receive(rx).await
    }

    /// The daemon's status.
    pub fn status(&self) -> DaemonStatus {
        let scenes = {
            let map = self.handles.lock().unwrap_or_else(|p| p.into_inner());
            map.values()
                .map(|(_, b)| b.lock().unwrap_or_else(|p| p.into_inner()).clone())
                .collect()
        };
        DaemonStatus {
            version: PROTOCOL_VERSION,
            id: self.id.clone(),
            build: env!("CARGO_PKG_VERSION").to_string(),
            uptime_s: self.started.elapsed().as_secs_f64(),
            scenes,
            requests: self.cx.stats.counts(),
            plan_latency_ms: self.cx.stats.latency(),
        }
    }
}
