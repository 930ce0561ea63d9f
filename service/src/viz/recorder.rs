//! The view's one handle: a Foxglove context with its sinks (a WebSocket server, an MCAP
//! recording, or both) and a thread that turns frames into messages. Scenes hand frames
//! over a bounded queue and never wait: a full queue drops the frame and counts it, and
//! each WebSocket client's own backlog drops its oldest messages, so a slow viewer slows
//! nothing.

use std::collections::HashMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::sync::{Arc, Mutex};

use foxglove::messages::{FrameTransforms, Log, PointCloud, SceneUpdate, VoxelGrid};
use foxglove::{
    Channel, Context, Encode, McapCompression, McapWriteOptions, McapWriterHandle, WebSocketServerHandle,
};
use rummage_schemas::config::FoxgloveConfig;

use super::error::VizError;
use super::frame::Frame;
use super::topics::{SceneTopic, SimTopic};
use super::{entities, status, world};

/// Where `--foxglove` listens when given no address.
pub const DEFAULT_LISTEN: &str = "127.0.0.1:8765";
/// Frames waiting for the converting thread; past it, new frames are dropped.
const QUEUE: usize = 64;
/// Memory the waiting frames may hold ([`Frame::weight`]); past it, new frames are dropped.
const QUEUE_BYTES: usize = 128 << 20;
/// Scenes with channels at once; the least recently shown one's channels close first.
const MAX_SCENES: usize = 256;
/// Messages each WebSocket client may have waiting; past it, its oldest are dropped.
const CLIENT_BACKLOG: usize = 256;

/// What the view did.
#[derive(Debug, Default)]
pub struct VizStats {
    /// Frames converted.
    pub shown: AtomicU64,
    /// Frames dropped because the converting thread was behind.
    pub dropped: AtomicU64,
    /// What the waiting frames hold, bytes ([`Frame::weight`]).
    queued_bytes: AtomicUsize,
}

type Recording = McapWriterHandle<BufWriter<File>>;

struct Inner {
    /// Kept until the sinks are closed.
    _context: Arc<Context>,
    tx: Mutex<Option<SyncSender<(Frame, usize)>>>,
    worker: Mutex<Option<std::thread::JoinHandle<()>>>,
    server: Mutex<Option<WebSocketServerHandle>>,
    recording: Mutex<Option<(PathBuf, Recording)>>,
    port: Option<u16>,
    stats: Arc<VizStats>,
}

/// The Foxglove view: clone it freely, [`Viz::send`] frames, [`Viz::close`] once at the end
/// (it finishes the recording).
#[derive(Clone)]
pub struct Viz {
    inner: Arc<Inner>,
}

impl std::fmt::Debug for Viz {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Viz")
            .field("port", &self.inner.port)
            .finish_non_exhaustive()
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

fn split_addr(addr: &str) -> Result<(String, u16), VizError> {
    let bad = || VizError::Address(addr.to_string());
    let (host, port) = addr.rsplit_once(':').ok_or_else(bad)?;
    let port: u16 = port.parse().map_err(|_| bad())?;
    let host = host.trim_start_matches('[').trim_end_matches(']');
    if host.is_empty() {
        return Err(bad());
    }
    Ok((host.to_string(), port))
}

impl Viz {
    /// Starts what `config` asks for; `None` when it asks for nothing (no cost at all).
    /// Must run inside a tokio runtime (the WebSocket server runs on it).
    pub async fn start(config: &FoxgloveConfig) -> Result<Option<Viz>, VizError> {
        if config.listen.is_none() && config.record.is_none() {
            return Ok(None);
        }
        let context = Context::new();
        let recording = match &config.record {
            None => None,
            Some(path) => {
                let file = File::create(path).map_err(|source| VizError::File {
                    path: path.clone(),
                    source,
                })?;
                let options = McapWriteOptions::default().compression(Some(McapCompression::Lz4));
                let handle = context
                    .mcap_writer_with_options(options)
                    .create(BufWriter::new(file))
                    .map_err(|source| VizError::Recording {
                        path: path.clone(),
                        source,
                    })?;
                tracing::info!("recording the Foxglove channels to {}", path.display());
                Some((path.clone(), handle))
            }
        };
        let (server, port) = match &config.listen {
            None => (None, None),
            Some(addr) => {
                let (host, port) = split_addr(addr)?;
                let server = context
                    .websocket_server()
                    .name("rummaged")
                    .bind(host, port)
                    .message_backlog_size(CLIENT_BACKLOG)
                    .start()
                    .await
                    .map_err(|source| VizError::Server {
                        addr: addr.clone(),
                        source,
                    })?;
                let port = server.port();
                tracing::info!(
                    "Foxglove WebSocket on ws://{addr} (port {port}); docs/foxglove.md has the layout"
                );
                (Some(server), Some(port))
            }
        };
        let (tx, rx) = sync_channel(QUEUE);
        let stats = Arc::new(VizStats::default());
        let worker_stats = stats.clone();
        let worker_context = context.clone();
        let worker = std::thread::Builder::new()
            .name("foxglove".into())
            .spawn(move || convert_frames(&worker_context, &rx, &worker_stats))
            .map_err(VizError::Thread)?;
        Ok(Some(Viz {
            inner: Arc::new(Inner {
                _context: context,
                tx: Mutex::new(Some(tx)),
                worker: Mutex::new(Some(worker)),
                server: Mutex::new(server),
                recording: Mutex::new(recording),
                port,
                stats,
            }),
        }))
    }

    /// The WebSocket server's port, if it serves one.
    pub fn port(&self) -> Option<u16> {
        self.inner.port
    }

    /// What it has shown and dropped.
    pub fn stats(&self) -> &VizStats {
        &self.inner.stats
    }

    /// Hands a frame to the converting thread without waiting: dropped if it is behind
    /// (64 frames, or 128 MiB of clouds and models, wait already).
    pub fn send(&self, frame: Frame) {
        let stats = &self.inner.stats;
        let weight = frame.weight();
        let queued = stats.queued_bytes.fetch_add(weight, Ordering::Relaxed);
        let tx = lock(&self.inner.tx);
        let Some(tx) = tx.as_ref() else {
            stats.queued_bytes.fetch_sub(weight, Ordering::Relaxed);
            return;
        };
        let sent = if queued + weight > QUEUE_BYTES && queued > 0 {
            Err(TrySendError::Full(frame))
        } else {
            tx.try_send((frame, weight)).map_err(|e| match e {
                TrySendError::Full((f, _)) => TrySendError::Full(f),
                TrySendError::Disconnected((f, _)) => TrySendError::Disconnected(f),
            })
        };
        if let Err(e) = sent {
            stats.queued_bytes.fetch_sub(weight, Ordering::Relaxed);
            if matches!(e, TrySendError::Full(_)) {
                let n = stats.dropped.fetch_add(1, Ordering::Relaxed);
                if n.is_power_of_two() {
                    tracing::warn!("the Foxglove view is behind: {} frame(s) dropped so far", n + 1);
                }
            }
        }
    }

    /// Converts what is queued, stops the server and finishes the recording. Blocks while
    /// the queue drains: call it from a blocking context.
    pub fn close(&self) -> Result<(), VizError> {
        drop(lock(&self.inner.tx).take());
        if let Some(worker) = lock(&self.inner.worker).take()
            && worker.join().is_err()
        {
            tracing::error!("the Foxglove worker panicked; the view stopped early");
        }
        if let Some(server) = lock(&self.inner.server).take() {
            drop(server.stop());
        }
        if let Some((path, recording)) = lock(&self.inner.recording).take() {
            recording
                .close()
                .map_err(|source| VizError::Recording { path, source })?;
        }
        Ok(())
    }
}

/// The channels of one scene.
struct SceneChannels {
    cloud: Channel<PointCloud>,
    world: Channel<VoxelGrid>,
    objects: Channel<SceneUpdate>,
    samples: Channel<PointCloud>,
    plan: Channel<SceneUpdate>,
    status: Channel<Log>,
    transforms: Channel<FrameTransforms>,
    last_used: u64,
}

impl SceneChannels {
    fn new(context: &Arc<Context>, scene: &str) -> Self {
        fn open<T: Encode>(context: &Arc<Context>, scene: &str, topic: SceneTopic) -> Channel<T> {
            context.channel_builder(topic.of(scene)).build()
        }
        Self {
            cloud: open(context, scene, SceneTopic::Cloud),
            world: open(context, scene, SceneTopic::World),
            objects: open(context, scene, SceneTopic::Objects),
            samples: open(context, scene, SceneTopic::Samples),
            plan: open(context, scene, SceneTopic::Plan),
            status: open(context, scene, SceneTopic::Status),
            transforms: open(context, scene, SceneTopic::Transforms),
            last_used: 0,
        }
    }

    fn close(&self) {
        self.cloud.close();
        self.world.close();
        self.objects.close();
        self.samples.close();
        self.plan.close();
        self.status.close();
        self.transforms.close();
    }
}

/// Logs `make()` on `channel` at `stamp_ns`, building it only if someone listens.
fn show<T: Encode>(channel: &Channel<T>, stamp_ns: u64, make: impl FnOnce() -> T) {
    if channel.has_sinks() {
        channel.log_with_time(&make(), stamp_ns);
    }
}

struct Converter<'a> {
    context: &'a Arc<Context>,
    scenes: HashMap<String, SceneChannels>,
    sim: Option<(Channel<SceneUpdate>, Channel<SceneUpdate>)>,
    clock: u64,
}

impl Converter<'_> {
    fn scene(&mut self, scene: &str) -> &SceneChannels {
        self.clock += 1;
        if !self.scenes.contains_key(scene) && self.scenes.len() >= MAX_SCENES {
            let oldest = self
                .scenes
                .iter()
                .min_by_key(|(_, c)| c.last_used)
                .map(|(name, _)| name.clone());
            if let Some(c) = oldest.and_then(|name| self.scenes.remove(&name)) {
                c.close();
            }
        }
        let context = self.context;
        let channels = self
            .scenes
            .entry(scene.to_string())
            .or_insert_with(|| SceneChannels::new(context, scene));
        channels.last_used = self.clock;
        channels
    }

    fn convert(&mut self, frame: Frame) {
        match frame {
            Frame::Observed {
                scene,
                stamp_ns,
                put,
                mapped,
                integrated,
            } => {
                let c = self.scene(&scene);
                show(&c.transforms, stamp_ns, || {
                    world::transforms(&scene, stamp_ns, &mapped)
                });
                if c.cloud.has_sinks() {
                    let raw = crate::wire::raw_cloud(&put.cloud);
                    match rummage_engine::perception::decode(raw, usize::MAX) {
                        Ok(cloud) => c
                            .cloud
                            .log_with_time(&world::cloud(&scene, stamp_ns, &cloud), stamp_ns),
                        Err(e) => tracing::warn!(scene, "the Foxglove view cannot show a cloud: {e}"),
                    }
                }
                show(&c.world, stamp_ns, || {
                    world::world(&scene, stamp_ns, &mapped.world)
                });
                show(&c.objects, stamp_ns, || {
                    entities::objects(&scene, stamp_ns, &mapped)
                });
                show(&c.status, stamp_ns, || {
                    status::observed(&scene, stamp_ns, &integrated)
                });
            }
            Frame::Planned {
                scene,
                stamp_ns,
                mapped,
                reply,
                samples,
            } => {
                let c = self.scene(&scene);
                show(&c.transforms, stamp_ns, || {
                    world::transforms(&scene, stamp_ns, &mapped)
                });
                show(&c.plan, stamp_ns, || {
                    entities::plan(&scene, stamp_ns, &reply.plan.actions)
                });
                show(&c.samples, stamp_ns, || {
                    world::samples(&scene, stamp_ns, &samples)
                });
                show(&c.status, stamp_ns, || status::planned(&scene, stamp_ns, &reply));
            }
            Frame::Moved {
                scene,
                stamp_ns,
                mapped,
            } => {
                let c = self.scene(&scene);
                show(&c.world, stamp_ns, || {
                    world::world(&scene, stamp_ns, &mapped.world)
                });
                show(&c.objects, stamp_ns, || {
                    entities::objects(&scene, stamp_ns, &mapped)
                });
            }
            Frame::Event(event) => {
                if let Some(log) = status::event(&event) {
                    let stamp_ns = event.stamp_ms.saturating_mul(1_000_000);
                    let c = self.scene(&event.scene);
                    show(&c.status, stamp_ns, || log);
                }
            }
            Frame::Truth(truth) => {
                let context = self.context;
                let (objects, target) = self.sim.get_or_insert_with(|| {
                    (
                        context.channel_builder(SimTopic::Objects.topic()).build(),
                        context.channel_builder(SimTopic::Target.topic()).build(),
                    )
                });
                if objects.has_sinks() || target.has_sinks() {
                    let (all, only_target) = entities::truth(&truth);
                    objects.log_with_time(&all, truth.stamp_ns);
                    target.log_with_time(&only_target, truth.stamp_ns);
                }
            }
        }
    }
}

/// The converting thread: until every sender is gone.
fn convert_frames(context: &Arc<Context>, rx: &Receiver<(Frame, usize)>, stats: &VizStats) {
    let mut converter = Converter {
        context,
        scenes: HashMap::new(),
        sim: None,
        clock: 0,
    };
    while let Ok((frame, weight)) = rx.recv() {
        converter.convert(frame);
        stats.queued_bytes.fetch_sub(weight, Ordering::Relaxed);
        stats.shown.fetch_add(1, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A viewer that cannot keep up costs the scenes nothing: frames past the queue are
    /// dropped and counted, never waited for, and every frame is either shown or dropped.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn issue_18_a_view_that_falls_behind_drops_frames_and_never_waits() {
        use crate::daemon::tests::engine_panic::observation;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("flood.mcap");
        let config = FoxgloveConfig {
            listen: None,
            record: Some(path.clone()),
        };
        let viz = Viz::start(&config).await.unwrap().unwrap();
        let mut scene = crate::daemon::Scene::new("flood");
        let put = observation(1);
        let integrated = scene
            .observe(&put, &Default::default(), std::time::Duration::from_secs(5))
            .unwrap();
        let mapped = scene.mapped().unwrap().clone();
        const SENT: u64 = 2_000;
        for _ in 0..SENT {
            viz.send(Frame::Observed {
                scene: "flood".into(),
                stamp_ns: 1,
                put: Box::new(put.clone()),
                mapped: mapped.clone(),
                integrated,
            });
        }
        let closing = viz.clone();
        tokio::task::spawn_blocking(move || closing.close())
            .await
            .unwrap()
            .unwrap();
        let (shown, dropped) = (
            viz.stats().shown.load(Ordering::Relaxed),
            viz.stats().dropped.load(Ordering::Relaxed),
        );
        assert!(dropped > 0, "{shown} shown");
        assert_eq!(shown + dropped, SENT);
        assert_eq!(viz.stats().queued_bytes.load(Ordering::Relaxed), 0);
        let bytes = std::fs::read(&path).unwrap();
        let clouds = mcap::MessageStream::new(&bytes)
            .unwrap()
            .filter(|m| {
                m.as_ref()
                    .is_ok_and(|m| m.channel.topic == "/rummage/flood/cloud")
            })
            .count() as u64;
        assert_eq!(clouds, shown, "one cloud per frame shown");
    }

    #[test]
    fn issue_18_listen_addresses_are_host_and_port() {
        assert_eq!(split_addr("127.0.0.1:8765").unwrap(), ("127.0.0.1".into(), 8765));
        assert_eq!(split_addr("[::1]:9000").unwrap(), ("::1".into(), 9000));
        for bad in ["8765", "host:", ":80", "h:99999", "h:x"] {
            assert!(matches!(split_addr(bad), Err(VizError::Address(_))), "{bad}");
        }
    }
}
