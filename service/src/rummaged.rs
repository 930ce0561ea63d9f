//! The composition root of the service: `run(config, shutdown)` opens the store, restores
//! the scenes, serves them on the bus and tears down in bounded time, as `rummaged` and the
//! tests start it. It sits above `daemon` and `bus`, so `bus` depends on `daemon` only.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use rummage_schemas::config::DaemonConfig;
use rummage_schemas::keys::SceneId;
use tokio::sync::mpsc;
use tokio_util::sync::CancellationToken;

use crate::bus::{BusError, open_session, serve};
use crate::controller::TaskController;
use crate::daemon::{Scene, SceneContext, Scenes, ScenesConfig, Stats};
use crate::store::{SceneStore, StoreError};
use crate::viz::Viz;
use rummage_engine::perception::PerceptionConfig;
use rummage_engine::scene::ObservationLimits;

/// Why the daemon could not start (or stop cleanly).
#[derive(Debug, thiserror::Error)]
pub enum DaemonError {
    /// The configuration is unusable.
    #[error("configuration: {0}")]
    Config(String),
    /// The state directory is unusable.
    #[error("{0}")]
    Store(#[from] StoreError),
    /// Zenoh refused.
    #[error("{0}")]
    Bus(#[from] BusError),
    /// The Foxglove view could not start or finish its recording.
    #[error("{0}")]
    Viz(#[from] crate::viz::VizError),
    /// The engine's threads could not start.
    #[error("the engine's threads could not start: {0}")]
    Threads(#[from] rayon::ThreadPoolBuildError),
}

/// `n` MiB in bytes (saturating).
fn mib(n: u64) -> usize {
    usize::try_from(n.saturating_mul(1 << 20)).unwrap_or(usize::MAX)
}

/// Where state goes when the configuration names no directory.
pub fn default_state_dir() -> PathBuf {
    dirs::state_dir()
        .or_else(dirs::data_local_dir)
        .unwrap_or_else(|| PathBuf::from("."))
        .join("rummage")
}

/// Runs the daemon until `shutdown` is cancelled: restores the stored scenes, serves the
/// bus, then stops taking requests, lets in-flight work finish within the grace period,
/// and closes the session. Every acknowledged state was stored before its reply.
pub async fn run(config: DaemonConfig, shutdown: CancellationToken) -> Result<(), DaemonError> {
    let viz = Viz::start(&config.foxglove).await?;
    let served = run_with(config, shutdown, viz.clone()).await;
    let closed = close_viz(viz).await;
    served.and(closed.map_err(DaemonError::from))
}

/// Finishes the Foxglove view (its recording's index and footer) off the async workers.
pub async fn close_viz(viz: Option<Viz>) -> Result<(), crate::viz::VizError> {
    let Some(viz) = viz else { return Ok(()) };
    match tokio::task::spawn_blocking(move || viz.close()).await {
        Ok(r) => r,
        Err(e) => {
            tracing::error!("closing the Foxglove view failed: {e}");
            Ok(())
        }
    }
}

/// [`run`] with a Foxglove view the caller started (and closes), as `rummage demo` does
/// to show the simulator's truth beside the daemon's belief; the configuration's
/// `[foxglove]` is not read.
pub async fn run_with(
    config: DaemonConfig,
    shutdown: CancellationToken,
    viz: Option<Viz>,
) -> Result<(), DaemonError> {
    let id = SceneId::new(config.id.as_str()).map_err(|e| DaemonError::Config(format!("id: {e}")))?;
    let owned = rummage_schemas::keys::ScenePattern::new(&config.scenes)
        .map_err(|e| DaemonError::Config(format!("scenes {:?}: {e}", config.scenes)))?;
    let world = &config.world;
    if !(world.resolution.is_finite() && (0.002..=0.2).contains(&world.resolution)) {
        return Err(DaemonError::Config(format!(
            "world.resolution {} is not in 0.002..=0.2 m",
            world.resolution
        )));
    }
    if !(1..=PerceptionConfig::MAX_PIXEL_STRIDE as u32).contains(&world.pixel_stride) {
        return Err(DaemonError::Config(format!(
            "world.pixel_stride {} is not in 1..={}",
            world.pixel_stride,
            PerceptionConfig::MAX_PIXEL_STRIDE
        )));
    }
    let state_dir = config.state_dir.clone().unwrap_or_else(default_state_dir);
    let store = Arc::new(SceneStore::open(&state_dir)?);
    let mut restored = Vec::new();
    let mut quarantined = std::collections::BTreeMap::new();
    for record in store.load_all()? {
        let (scene, reason) = match record {
            Err(u) => (u.scene, u.reason.to_string()),
            Ok(r) => match Scene::from_record(&r) {
                Ok(scene) => {
                    restored.push(scene);
                    continue;
                }
                Err(e) => (r.scene.clone(), format!("does not restore ({e})")),
            },
        };
        tracing::error!(
            "scene {scene}: its stored record {reason}; it is kept aside and the scene is refused until it is reset"
        );
        store.quarantine(&scene)?;
        match SceneId::new(&scene) {
            Ok(id) => {
                quarantined.insert(id, reason);
            }
            Err(e) => tracing::error!("a stored scene has an invalid id {scene:?}: {e}"),
        }
    }
    tracing::info!(
        "state in {}; {} scene(s) restored",
        store.path().display(),
        restored.len()
    );

    let (events_tx, events_rx) = mpsc::channel(1024);
    let controller = TaskController::new();
    let cx = SceneContext {
        store,
        stats: Arc::new(Stats::default()),
        events: events_tx,
        limits: ObservationLimits {
            max_points: config.limits.max_points,
            resolution: world.resolution,
            margin: world.margin,
            max_range: world.max_range,
            incremental: true,
            pixel_stride: world.pixel_stride as usize,
        },
        sequence_restart: Duration::from_millis(config.limits.sequence_restart_ms),
        cpu: crate::daemon::Cores::new(std::thread::available_parallelism().map_or(2, |n| n.get()))?,
        hooks: Default::default(),
        viz,
    };
    let scenes = Arc::new(Scenes::with_quarantined(
        ScenesConfig {
            id: id.to_string(),
            mailbox: config.limits.mailbox,
            max_scenes: config.limits.max_scenes,
            queued_bytes: (mib(config.limits.queued_mib), mib(config.limits.scene_queued_mib)),
            observation_wait: Duration::from_millis(config.limits.observation_wait_ms),
        },
        cx,
        controller.tracker().clone(),
        restored,
        quarantined,
    ));
    let grace = Duration::from_millis(config.limits.shutdown_grace_ms);
    let session = match open_session(&config.zenoh).await {
        Ok(session) => session,
        Err(e) => {
            drop(scenes);
            controller.terminate(grace).await;
            return Err(e.into());
        }
    };
    let options = crate::bus::ServeOptions {
        owned: &owned,
        feeds: &config.ros2,
        // A cloud of max_points points of x, y, z, rgb and padding, and its header.
        max_bytes: (config.limits.max_points as u64)
            .saturating_mul(64)
            .saturating_add(1 << 16),
    };
    let served = serve(
        session.clone(),
        scenes.clone(),
        events_rx,
        &id,
        &controller,
        &options,
    )
    .await;
    drop(scenes);
    // A declaration that failed is returned after the teardown of what did start.
    if served.is_ok() {
        tracing::info!("rummaged {id} serving as zenoh {}", session.zid());
        shutdown.cancelled().await;
        tracing::info!("shutting down");
    }
    // No new requests (keys and tokens undeclared); the requests in flight and the work
    // queued to the scenes get the grace period, their state stored as it is done.
    if controller.terminate(grace).await == crate::controller::Teardown::TimedOut {
        tracing::warn!("the daemon's tasks did not end within {grace:?}; dropping them");
    }
    if let Err(e) = tokio::time::timeout(grace, session.close()).await {
        tracing::warn!("closing the zenoh session timed out: {e}");
    }
    served.map_err(DaemonError::from)
}
