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
use super::arrivals::{Arrivals, PutKind, PutsAhead};
use super::budget::{Budget, Charge};
use super::error::RequestError;
use super::scene::Scene;
use super::stats::Counter;
use rummage_engine::scene::Integrated;

/// The scenes and what they share.
#[derive(Debug)]
pub struct Scenes {
    handles: Arc<Mutex<BTreeMap<SceneId, Entry>>>,
    cx: SceneContext,
    tracker: TaskTracker,
    mailbox: usize,
    max_scenes: usize,
    budget: Budget,
    observation_wait: Duration,
    id: String,
    started: Instant,
    /// Scenes whose stored record failed its check, and why: refused until reset.
    quarantined: Mutex<BTreeMap<SceneId, String>>,
    /// The puts off the bus not yet queued, which plans that came after them wait for.
    arrivals: Arrivals,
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
    /// Bytes of queued clouds: in all scenes, and in one.
    pub queued_bytes: (usize, usize),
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
    #[cfg(test)]
    pub fn new(config: ScenesConfig, cx: SceneContext, tracker: TaskTracker, restored: Vec<Scene>) -> Self {
        Self::with_quarantined(config, cx, tracker, restored, BTreeMap::new())
    }

    /// Scenes restored from `restored`, their tasks on `tracker`, with the scenes whose
    /// stored records failed their check (and why): each is refused until reset, and
    /// announced as an `error` event.
    pub fn with_quarantined(
        config: ScenesConfig,
        cx: SceneContext,
        tracker: TaskTracker,
        restored: Vec<Scene>,
        quarantined: BTreeMap<SceneId, String>,
    ) -> Self {
        for (id, reason) in &quarantined {
            let event = rummage_schemas::bus::Event {
                version: PROTOCOL_VERSION,
                scene: id.to_string(),
                stamp_ms: super::actor::now_ms(),
                event: rummage_schemas::bus::EventKind::Error {
                    code: rummage_schemas::bus::ErrorCode::Quarantined,
                    message: format!("the stored record {reason}; refused until reset"),
                },
            };
            if cx.events.try_send(event).is_err() {
                tracing::warn!("event queue full or closed; an event was dropped");
            }
        }
        let scenes = Self {
            quarantined: Mutex::new(quarantined),
            handles: Arc::new(Mutex::new(BTreeMap::new())),
            cx,
            tracker,
            mailbox: config.mailbox,
            max_scenes: config.max_scenes,
            budget: Budget::new(config.queued_bytes.0, config.queued_bytes.1),
            observation_wait: config.observation_wait,
            id: config.id,
            started: Instant::now(),
            arrivals: Arrivals::default(),
        };
        {
            let mut map = scenes.handles.lock().unwrap_or_else(|p| p.into_inner());
            for scene in restored {
                if let Ok(id) = SceneId::new(scene.id()) {
                    scenes.start(&mut map, id, scene);
                }
            }
        }
        scenes
    }

    /// Starts `scene`'s task and enters it in `map` (the table, locked by the caller).
    fn start(&self, map: &mut BTreeMap<SceneId, Entry>, id: SceneId, scene: Scene) -> SceneHandle {
        let brief = Arc::new(Mutex::new(SceneBrief {
            scene: id.to_string(),
            iteration: scene.iteration(),
            last_sequence: scene.last_sequence(),
        }));
        let table = Arc::downgrade(&self.handles);
        let key = id.clone();
        let retire: super::actor::Retire = Arc::new(move |idle: &dyn Fn() -> bool| {
            let Some(table) = table.upgrade() else {
                return false;
            };
            let mut map = table.lock().unwrap_or_else(|p| p.into_inner());
            if !idle() {
                return false;
            }
            map.remove(&key);
            true
        });
        let handle = SceneHandle::spawn(
            scene,
            self.cx.clone(),
            brief.clone(),
            self.mailbox,
            &self.tracker,
            retire,
            self.budget.scene(),
        );
        map.insert(id, (handle.clone(), brief));
        handle
    }

    fn existing(&self, id: &SceneId) -> Option<SceneHandle> {
        let map = self.handles.lock().unwrap_or_else(|p| p.into_inner());
        map.get(id).map(|(h, _)| h.clone())
    }

    /// Refuses a quarantined scene.
    fn not_quarantined(&self, id: &SceneId) -> Result<(), RequestError> {
        let map = self.quarantined.lock().unwrap_or_else(|p| p.into_inner());
        match map.get(id) {
            Some(reason) => Err(RequestError::Quarantined {
                scene: id.to_string(),
                reason: reason.clone(),
            }),
            None => Ok(()),
        }
    }

    /// The scene's handle, its task started if it has none. One lock over the lookup, the
    /// count and the start: two first requests of a scene start one task, not two.
    fn get_or_start(&self, id: &SceneId) -> Result<SceneHandle, RequestError> {
        self.not_quarantined(id)?;
        let mut map = self.handles.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((handle, _)) = map.get(id) {
            return Ok(handle.clone());
        }
        if map.len() >= self.max_scenes {
            return Err(RequestError::TooManyScenes {
                scene: id.to_string(),
                max: self.max_scenes,
            });
        }
        Ok(self.start(&mut map, id.clone(), Scene::new(id.as_str())))
    }

    fn known(&self, id: &SceneId) -> Result<SceneHandle, RequestError> {
        self.not_quarantined(id)?;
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
        let charge = self
            .budget
            .charge(id.as_str(), &handle.budget, put.cloud.data.len())?;
        let (tx, rx) = oneshot::channel();
        handle.send(id.as_str(), Command::Observe(Box::new(put), Some(tx), charge))?;
        Ok(rx)
    }

    /// What a queued request came to.
    pub async fn outcome<T>(pending: Pending<T>) -> Result<T, RequestError> {
        receive(pending).await
    }

    /// A put of scene `id` has come off the bus (call in the bus's delivery order, before
    /// decoding it): a plan that comes after it waits until it is queued or refused
    /// ([`Scenes::put_done`]).
    pub fn put_arrived(&self, id: &SceneId, kind: PutKind) {
        self.arrivals.arrived(id.as_str(), kind);
    }

    /// The oldest put of scene `id` of this kind that came off the bus is queued, or
    /// refused.
    pub fn put_done(&self, id: &SceneId, kind: PutKind) {
        self.arrivals.queued(id.as_str(), kind);
    }

    /// The puts of scene `id` off the bus and not yet queued (call in the bus's delivery
    /// order, when a plan query comes): [`Scenes::plan_behind`] waits for them.
    pub fn puts_ahead(&self, id: &SceneId) -> PutsAhead {
        self.arrivals.ahead(id.as_str())
    }

    /// Plans, after waiting (bounded) for the observation the request names.
    #[cfg(test)]
    pub async fn plan(&self, id: &SceneId, request: PlanRequest) -> Result<PlanReply, RequestError> {
        self.plan_behind(id, request, PutsAhead::default()).await
    }

    /// Plans once the puts of the scene that came before the request (`ahead`) are queued
    /// to it, and the observation the request names is integrated; both waits are bounded
    /// together by the observation wait and the request's deadline. When a put takes longer
    /// to be queued, a plan that names an observation fails (`observation_timeout`), and one
    /// that names none plans on the scene as it is.
    pub async fn plan_behind(
        &self,
        id: &SceneId,
        request: PlanRequest,
        ahead: PutsAhead,
    ) -> Result<PlanReply, RequestError> {
        let started = Instant::now();
        let wait = self
            .observation_wait
            .min(Duration::from_millis(u64::from(request.deadline_ms)));
        let puts_queued = tokio::time::timeout(wait, ahead.queued()).await.is_ok();
        // A plan that brings or names an observation may be the scene's first request.
        let handle = if request.observation.is_some() || request.after_sequence.is_some() {
            self.get_or_start(id)?
        } else {
            self.known(id)?
        };
        if let (Some(wanted), None) = (request.after_sequence, &request.observation) {
            if !puts_queued {
                return Err(RequestError::ObservationTimeout {
                    wanted,
                    latest: handle.latest_sequence(),
                    waited_ms: started.elapsed().as_millis() as u64,
                });
            }
            handle
                .wait_for(wanted, wait.saturating_sub(started.elapsed()), started)
                .await?;
        }
        let charge = match &request.observation {
            Some(put) => self
                .budget
                .charge(id.as_str(), &handle.budget, put.cloud.data.len())?,
            None => Charge::none(),
        };
        let (tx, rx) = oneshot::channel();
        handle.send(id.as_str(), Command::Plan(Box::new(request), tx, charge))?;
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
        let quarantined = self
            .quarantined
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .contains_key(id);
        if quarantined {
            // The explicit way out: the record and its quarantined copy go.
            self.cx
                .store
                .remove(id.as_str())
                .map_err(|e| RequestError::Storage(e.to_string()))?;
            self.quarantined
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .remove(id);
            tracing::info!("scene {id}: quarantined record removed by reset");
            return Ok(ResetReply {
                version: PROTOCOL_VERSION,
                scene: id.to_string(),
                existed: true,
            });
        }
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
            quarantined: self
                .quarantined
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .iter()
                .map(|(scene, reason)| rummage_schemas::bus::QuarantinedScene {
                    scene: scene.to_string(),
                    reason: reason.clone(),
                })
                .collect(),
        }
    }
}
