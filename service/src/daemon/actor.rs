//! One task per scene, owning its state: requests arrive through a bounded mailbox and are
//! applied in order; planning runs on the blocking pool under the request's deadline; the
//! state is stored before the reply that acknowledges it.

use rummage_schemas::plan::PlanStatus;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rummage_schemas::PROTOCOL_VERSION;
use rummage_schemas::bus::{
    Event, EventKind, ExecutedPut, ObservationPut, PlanReply, PlanRequest, ResetReply, SceneBrief, WorldReply,
};
use tokio::sync::{mpsc, oneshot, watch};

use super::budget::{Charge, SceneBudget};
use super::cores::{Cores, is_heavy};
use super::error::{ParameterError, RequestError};
use super::scene::Scene;
use super::stats::{Counter, Stats};
use crate::store::SceneStore;
use crate::viz::{Frame, now_ns};
use crate::wire::check_plan;
use rummage_engine::scene::Integrated;
use rummage_engine::scene::ObservationLimits;

/// Where a reply goes.
pub type Reply<T> = oneshot::Sender<Result<T, RequestError>>;

/// A request to a scene.
#[derive(Debug)]
pub enum Command {
    /// Integrate an observation (its cloud charged to the budgets until it is done).
    Observe(Box<ObservationPut>, Option<Reply<Integrated>>, Charge),
    /// Plan (integrating the request's observation first, if it has one).
    Plan(Box<PlanRequest>, Reply<PlanReply>, Charge),
    /// Summarize.
    World(bool, Reply<WorldReply>),
    /// Apply an executed report.
    Executed(Box<ExecutedPut>, Option<Reply<u32>>),
    /// Forget everything.
    Reset(Reply<ResetReply>),
}

/// What every scene task shares.
#[derive(Debug, Clone)]
pub struct SceneContext {
    /// Durable state.
    pub store: Arc<SceneStore>,
    /// Counters.
    pub stats: Arc<Stats>,
    /// Where events go (the bus publishes them).
    pub events: mpsc::Sender<Event>,
    /// Observation limits.
    pub limits: ObservationLimits,
    /// After how long without observations an older sequence number starts the scene's
    /// sequence over.
    pub sequence_restart: Duration,
    /// One permit per core: engine work (perception, integration, planning) of all scenes
    /// runs at most this many at once, so parallel scenes share the cores instead of
    /// oversubscribing them (and each blocking thread's allocations stay bounded); heavy
    /// plans get one core fewer, so light work always finds one.
    pub cpu: Cores,
    /// Seams for tests on the engine thread; none in the daemon.
    pub hooks: EngineHooks,
    /// The Foxglove view, when one is on: each request hands it a frame without waiting.
    pub viz: Option<crate::viz::Viz>,
}

/// Functions run on the engine thread before a request's engine work: seams for tests (one
/// that panics shows that an engine panic loses nothing; one that blocks shows that engine
/// work never holds an async worker).
#[derive(Debug, Clone, Copy, Default)]
pub struct EngineHooks {
    /// Before each observation is integrated.
    pub observe: Option<fn(&ObservationPut)>,
    /// Before each executed report is applied.
    pub executed: Option<fn(&ExecutedPut)>,
}

/// Milliseconds since the Unix epoch.
pub fn now_ms() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_millis() as u64)
        .unwrap_or(0)
}

struct Actor {
    scene: Scene,
    /// Set when the scene could not be restored after an engine panic: every request is
    /// then refused and nothing is stored, so the stored record stays as it was.
    poisoned: bool,
    cx: SceneContext,
    sequence: watch::Sender<Option<u64>>,
    brief: Arc<Mutex<SceneBrief>>,
}

impl Actor {
    fn update_brief(&self) {
        let mut b = self.brief.lock().unwrap_or_else(|p| p.into_inner());
        b.iteration = self.scene.iteration();
        b.last_sequence = self.scene.last_sequence();
    }

    fn emit(&self, event: EventKind) {
        let event = Event {
            version: PROTOCOL_VERSION,
            scene: self.scene.id().to_string(),
            stamp_ms: now_ms(),
            event,
        };
        if let Some(viz) = &self.cx.viz {
            viz.send(Frame::Event(event.clone()));
        }
        if self.cx.events.try_send(event).is_err() {
            tracing::warn!("event queue full or closed; an event was dropped");
        }
    }

    /// Publishes a refused request, and hands the error on to its reply (the bus counts
    /// it).
    fn refused(&self, e: RequestError) -> RequestError {
        self.emit(EventKind::Error {
            code: e.code(),
            message: e.message(),
        });
        e
    }

    /// Stores the scene's record (or removes it, once the scene holds nothing). The record
    /// is built on the blocking pool too: it encodes the whole world model.
    async fn persist(&mut self) -> Result<(), RequestError> {
        let store = self.cx.store.clone();
        let stored = self
            .on_blocking(false, move |scene| {
                let id = scene.id().to_string();
                match scene.record() {
                    Some(r) => store.put(&r),
                    None => store.remove(&id).map(|_| ()),
                }
            })
            .await?;
        stored.map_err(|e| RequestError::Storage(e.to_string()))
    }

    /// Runs `work` on the scene on the blocking pool (under a CPU permit if `cpu`), never on
    /// an async worker: the scene travels there and back. If the engine panics, the scene
    /// is restored as it was stored and the request gets the `internal` error.
    async fn on_blocking<R: Send + 'static>(
        &mut self,
        cpu: bool,
        work: impl FnOnce(&mut Scene) -> R + Send + 'static,
    ) -> Result<R, RequestError> {
        let id = self.scene.id().to_string();
        let mut scene = std::mem::replace(&mut self.scene, Scene::new(&id));
        let permit = if cpu {
            Some(self.cx.cpu.acquire(false).await)
        } else {
            None
        };
        let joined = tokio::task::spawn_blocking(move || {
            let r = match &permit {
                Some(permit) => permit.run(|| work(&mut scene)),
                None => work(&mut scene),
            };
            (scene, r)
        })
        .await;
        match joined {
            Ok((scene, r)) => {
                self.scene = scene;
                Ok(r)
            }
            Err(e) => Err(self.recover(e).await),
        }
    }

    async fn observe(&mut self, put: Box<ObservationPut>) -> Result<Integrated, RequestError> {
        let (done, put) = self.integrate(put).await?;
        self.persist().await?;
        self.integrated(done, put);
        Ok(done)
    }

    /// Integrates an observation, not yet stored (a refused observation changes nothing).
    async fn integrate(
        &mut self,
        put: Box<ObservationPut>,
    ) -> Result<(Integrated, Box<ObservationPut>), RequestError> {
        let (limits, start_over_after) = (self.cx.limits, self.cx.sequence_restart);
        // Perception and integration take milliseconds of CPU: off the executor.
        let hook = self.cx.hooks.observe;
        let (done, put) = self
            .on_blocking(true, move |scene| {
                if let Some(hook) = hook {
                    hook(&put);
                }
                (scene.observe(&put, &limits, start_over_after), put)
            })
            .await?;
        Ok((done?, put))
    }

    /// Once an integrated observation is stored: counted, its sequence told to the plans
    /// waiting for it, its event, its frame for the view.
    fn integrated(&mut self, done: Integrated, put: Box<ObservationPut>) {
        self.cx.stats.count(Counter::Observation);
        tracing::debug!(
            scene = self.scene.id(),
            sequence = done.sequence,
            perceive_ms = done.perceive_time.as_secs_f64() * 1e3,
            map_ms = done.map_time.as_secs_f64() * 1e3,
            planes_tracked = done.planes_tracked,
            "observation integrated"
        );
        self.sequence.send_replace(self.scene.last_sequence());
        self.emit(EventKind::ObservationIntegrated {
            sequence: done.sequence,
            objects: done.objects,
            changed_voxels: done.changed,
        });
        if let Some(viz) = &self.cx.viz
            && let Some(mapped) = self.scene.mapped()
        {
            viz.send(Frame::Observed {
                scene: self.scene.id().to_string(),
                stamp_ns: now_ns(),
                put,
                mapped: mapped.clone(),
                integrated: done,
            });
        }
    }

    /// After the engine panicked on a scene it held: the scene as it was stored before this
    /// request (every acknowledged change is stored), and the `internal` error to answer.
    async fn recover(&mut self, panic: tokio::task::JoinError) -> RequestError {
        let id = self.scene.id().to_string();
        tracing::error!(scene = id.as_str(), "the engine failed on a request: {panic}");
        let store = self.cx.store.clone();
        let key = id.clone();
        let stored = tokio::task::spawn_blocking(move || store.get(&key)).await;
        let restored = match stored {
            Ok(Ok(Some(record))) => Scene::from_record(&record).map_err(|e| e.to_string()),
            Ok(Ok(None)) => Ok(Scene::new(&id)),
            Ok(Err(e)) => Err(e.to_string()),
            Err(e) => Err(e.to_string()),
        };
        match restored {
            Ok(scene) => self.scene = scene,
            Err(e) => {
                tracing::error!(
                    scene = id.as_str(),
                    "the scene cannot be restored ({e}): it refuses every request until a restart"
                );
                self.poisoned = true;
            }
        }
        RequestError::Internal(format!(
            "the engine failed on this request ({panic}); the scene is as it was before it"
        ))
    }

    /// Plans, integrating the request's observation first: the observation and the plan
    /// are stored once, after both (or after the observation alone if the plan fails), and
    /// before the reply acknowledges either.
    async fn plan(&mut self, mut request: PlanRequest) -> Result<PlanReply, RequestError> {
        let started = Instant::now();
        check_plan(&request).map_err(ParameterError::from)?;
        let integrated = match request.observation.take() {
            Some(put) => Some(self.integrate(Box::new(put)).await?),
            None => None,
        };
        let planned = self
            .plan_now(request, started, integrated.as_ref().map(|(done, _)| done))
            .await;
        if integrated.is_some() || planned.is_ok() {
            self.persist().await?;
        }
        if let Some((done, put)) = integrated {
            self.integrated(done, put);
        }
        let (reply, samples) = planned?;
        self.cx.stats.count(Counter::Plan);
        self.cx.stats.plan_latency(started.elapsed().as_secs_f64() * 1e3);
        let report = &reply.plan;
        self.emit(EventKind::PlanMade {
            iteration: reply.iteration,
            status: report.status,
            actions: report.actions.len() as u32,
            info_gain: report.info_gain,
        });
        if report.status == PlanStatus::TargetVisible {
            self.emit(EventKind::TargetFound {
                object: report.target_object,
            });
        }
        if let Some(viz) = &self.cx.viz
            && let Some(mapped) = self.scene.mapped()
        {
            viz.send(Frame::Planned {
                scene: self.scene.id().to_string(),
                stamp_ns: now_ns(),
                mapped: mapped.clone(),
                reply: Box::new(reply.clone()),
                samples,
            });
        }
        Ok(reply)
    }

    /// The plan on the scene as it is, committed (not yet stored), and its samples for the
    /// view.
    async fn plan_now(
        &mut self,
        request: PlanRequest,
        started: Instant,
        observed: Option<&Integrated>,
    ) -> Result<(PlanReply, Vec<(rummage_engine::math::Point2, bool)>), RequestError> {
        if let Some(wanted) = request.after_sequence
            && self.scene.last_sequence().is_none_or(|s| s < wanted)
        {
            return Err(RequestError::ObservationTimeout {
                wanted,
                latest: self.scene.last_sequence(),
                waited_ms: started.elapsed().as_millis() as u64,
            });
        }
        let deadline = Duration::from_millis(u64::from(request.deadline_ms));
        // The search stops at 80% of the deadline with the best found, leaving the rest
        // for sampling overruns, storing and replying.
        let job = self
            .scene
            .plan_job(&request)?
            .with_deadline(started + deadline.mul_f64(0.8));
        let left = deadline.saturating_sub(started.elapsed());
        let cpu = self.cx.cpu.clone();
        let heavy = is_heavy(&request);
        let run = async move {
            // Waiting for a core counts against the deadline.
            let permit = cpu.acquire(heavy).await;
            tokio::task::spawn_blocking(move || permit.run(|| job.run())).await
        };
        let plan = match tokio::time::timeout(left, run).await {
            Ok(Ok(plan)) => plan,
            Ok(Err(e)) => return Err(RequestError::Internal(e.to_string())),
            Err(_) => return Err(RequestError::Deadline(request.deadline_ms)),
        };
        let total_ms = started.elapsed().as_secs_f64() * 1e3;
        let (iteration, report) = self.scene.commit_plan(&plan, total_ms, observed);
        Ok((self.scene.plan_reply(iteration, report), plan.samples))
    }

    async fn executed(&mut self, put: Box<ExecutedPut>) -> Result<u32, RequestError> {
        let failed_before = self.scene.failed_moves();
        let iteration = put.iteration;
        let hook = self.cx.hooks.executed;
        let applied = self
            .on_blocking(true, move |scene| {
                if let Some(hook) = hook {
                    hook(&put);
                }
                scene.executed(&put)
            })
            .await??;
        if self.scene.failed_moves() != failed_before {
            tracing::info!(
                scene = self.scene.id(),
                iteration,
                remembered = self.scene.failed_moves(),
                "a move failed; it is not planned again"
            );
        }
        self.persist().await?;
        self.cx.stats.count(Counter::Executed);
        if let Some(viz) = &self.cx.viz
            && let Some(mapped) = self.scene.mapped()
        {
            viz.send(Frame::Moved {
                scene: self.scene.id().to_string(),
                stamp_ns: now_ns(),
                mapped: mapped.clone(),
            });
        }
        self.emit(EventKind::Executed { iteration, applied });
        Ok(applied)
    }

    async fn reset(&mut self) -> Result<ResetReply, RequestError> {
        let existed = self.scene.is_mapped();
        let id = self.scene.id().to_string();
        self.scene = Scene::new(&id);
        self.persist().await?;
        self.sequence.send_replace(None);
        self.cx.stats.count(Counter::Reset);
        self.emit(EventKind::Reset);
        Ok(ResetReply {
            version: PROTOCOL_VERSION,
            scene: id,
            existed,
        })
    }

    async fn world(&mut self, snapshot: bool) -> Result<WorldReply, RequestError> {
        if !self.scene.is_mapped() {
            return Err(RequestError::UnknownScene(self.scene.id().to_string()));
        }
        self.cx.stats.count(Counter::World);
        // A snapshot encodes the whole world model: off the executor too.
        self.on_blocking(false, move |scene| WorldReply {
            version: PROTOCOL_VERSION,
            summary: scene.summary(),
            snapshot: if snapshot { scene.snapshot() } else { None },
        })
        .await
    }

    async fn handle(&mut self, command: Command) {
        if self.poisoned {
            let why = || {
                RequestError::Internal(
                    "the scene could not be restored after an engine failure; restart the daemon".into(),
                )
            };
            let _ = self.refused(why());
            refuse(command, why);
            return;
        }
        self.dispatch(command).await;
        self.update_brief();
    }

    async fn dispatch(&mut self, command: Command) {
        fn answer<T>(reply: Option<Reply<T>>, r: Result<T, RequestError>) {
            if let Some(reply) = reply {
                // The asker may have given up (its own timeout); nothing to do then.
                let _ = reply.send(r);
            }
        }
        match command {
            Command::Observe(put, reply, _charge) => {
                let r = self.observe(put).await.map_err(|e| self.refused(e));
                answer(reply, r);
            }
            Command::Plan(request, reply, _charge) => {
                let r = self.plan(*request).await.map_err(|e| self.refused(e));
                answer(Some(reply), r);
            }
            Command::World(snapshot, reply) => {
                let r = self.world(snapshot).await;
                answer(Some(reply), r);
            }
            Command::Executed(put, reply) => {
                let r = self.executed(put).await.map_err(|e| self.refused(e));
                answer(reply, r);
            }
            Command::Reset(reply) => {
                let r = self.reset().await.map_err(|e| self.refused(e));
                answer(Some(reply), r);
            }
        }
    }
}

/// Answers `command` with the error `why` makes, without running it.
fn refuse(command: Command, why: impl Fn() -> RequestError) {
    fn send<T>(reply: Reply<T>, e: RequestError) {
        let _ = reply.send(Err(e));
    }
    match command {
        Command::Observe(_, Some(r), _) => send(r, why()),
        Command::Plan(_, r, _) => send(r, why()),
        Command::World(_, r) => send(r, why()),
        Command::Executed(_, Some(r)) => send(r, why()),
        Command::Reset(r) => send(r, why()),
        Command::Observe(_, None, _) | Command::Executed(_, None) => {}
    }
}

/// Takes an idle scene out of the daemon's table, so that a name without state holds no
/// slot: called with the check "nothing is queued and no handle is out but the table's",
/// under the lock the table hands handles out under (so none can be handed out meanwhile);
/// true if the scene was taken out, and its task then ends.
pub type Retire = Arc<dyn Fn(&dyn Fn() -> bool) -> bool + Send + Sync>;

/// How often a scene that holds nothing checks whether it can retire while no request comes
/// (a plan that waited in vain for an observation leaves no command behind).
const IDLE_CHECK: Duration = Duration::from_secs(1);

/// The sending side of a scene's mailbox.
#[derive(Debug, Clone)]
pub struct SceneHandle {
    tx: mpsc::Sender<Command>,
    sequence: watch::Receiver<Option<u64>>,
    /// The scene's share of the memory budget for queued clouds.
    pub budget: SceneBudget,
}

impl SceneHandle {
    /// Starts the task of `scene`; it ends when every handle is dropped (on shutdown, once
    /// the bus and the requests in flight have let go of it, after what is queued), or when
    /// `retire` takes it out of the table (it holds no state and is idle).
    pub fn spawn(
        scene: Scene,
        cx: SceneContext,
        brief: Arc<Mutex<SceneBrief>>,
        mailbox: usize,
        tracker: &tokio_util::task::TaskTracker,
        retire: Retire,
        budget: SceneBudget,
    ) -> Self {
        let (tx, mut rx) = mpsc::channel(mailbox.max(1));
        let (sequence, sequence_rx) = watch::channel(scene.last_sequence());
        let mut actor = Actor {
            scene,
            poisoned: false,
            cx,
            sequence,
            brief,
        };
        tracker.spawn(async move {
            loop {
                let holds_state = actor.scene.is_mapped() || actor.poisoned;
                let command = tokio::select! {
                    c = rx.recv() => c,
                    () = tokio::time::sleep(IDLE_CHECK), if !holds_state => {
                        if retire(&|| rx.is_empty() && actor.sequence.receiver_count() == 1) {
                            break;
                        }
                        continue;
                    }
                };
                let Some(command) = command else { break };
                actor.handle(command).await;
                let holds_state = actor.scene.is_mapped() || actor.poisoned;
                if !holds_state && retire(&|| rx.is_empty() && actor.sequence.receiver_count() == 1) {
                    break;
                }
            }
            // Refuse whatever came in after a retire, so no asker waits for nothing.
            rx.close();
            while let Ok(command) = rx.try_recv() {
                refuse(command, || RequestError::ShuttingDown);
            }
        });
        Self {
            tx,
            sequence: sequence_rx,
            budget,
        }
    }

    /// Queues a command; a full mailbox is `busy`.
    pub fn send(&self, scene: &str, command: Command) -> Result<(), RequestError> {
        self.tx.try_send(command).map_err(|e| match e {
            mpsc::error::TrySendError::Full(_) => RequestError::Busy(scene.to_string()),
            mpsc::error::TrySendError::Closed(_) => RequestError::ShuttingDown,
        })
    }

    /// Waits until observation `wanted` is integrated, at most `wait` (a timeout tells the
    /// time since `since`).
    pub async fn wait_for(&self, wanted: u64, wait: Duration, since: Instant) -> Result<(), RequestError> {
        let mut rx = self.sequence.clone();
        let r = tokio::time::timeout(wait, rx.wait_for(|s| s.is_some_and(|s| s >= wanted))).await;
        match r {
            Ok(Ok(_)) => Ok(()),
            Ok(Err(_)) => Err(RequestError::ShuttingDown),
            Err(_) => Err(RequestError::ObservationTimeout {
                wanted,
                latest: self.latest_sequence(),
                waited_ms: since.elapsed().as_millis() as u64,
            }),
        }
    }

    /// The scene's latest integrated sequence number.
    pub fn latest_sequence(&self) -> Option<u64> {
        *self.sequence.borrow()
    }
}
