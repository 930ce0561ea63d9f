//! The commands that talk to a running `rummaged` through the client library.

use std::io::Write;
use std::time::Duration;

use rummage_client::schemas::bus::{
    ActionOutcome, Event, EventKind, ExecutedPut, ManualMove, ObservationPut, PlanRequest, TargetRequest,
    WorkspaceBox,
};
use rummage_client::schemas::plan::PlanarPose;
use rummage_client::schemas::{Encoding, PROTOCOL_VERSION};
use rummage_client::{Client, ClientConfig, SceneId, observation};

use super::args::{
    BusArgs, ObservationArgs, ObserveArgs, PlanArgs, ReportArgs, ResetArgs, StatusArgs, WatchArgs, Wire,
    WorkspaceArg, WorldArgs,
};
use super::error::CliError;
use super::perceive::read_cloud;
use super::report::{action_line, json_line};
use crate::wire::pose3;

fn runtime() -> Result<tokio::runtime::Runtime, CliError> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(CliError::Output)
}

/// The client configuration of the command line.
pub fn client_config(bus: &BusArgs) -> ClientConfig {
    let base = match bus.connect.as_slice() {
        [] => ClientConfig::default(),
        [first, rest @ ..] => {
            let mut c = ClientConfig::connect_to(first);
            c.connect.extend(rest.iter().cloned());
            c
        }
    };
    ClientConfig {
        timeout: Duration::from_millis(bus.timeout_ms),
        encoding: match bus.wire {
            Wire::Bincode => Encoding::Bincode,
            Wire::Json => Encoding::Json,
        },
        credentials: bus.user.as_ref().map(|user| rummage_client::Credentials {
            user: user.clone(),
            password: std::env::var("RUMMAGE_PASSWORD").unwrap_or_default(),
        }),
        ..base
    }
}

fn scene_id(text: &str) -> Result<SceneId, CliError> {
    SceneId::new(text).map_err(|e| CliError::Usage(format!("--scene {text:?}: {e}")))
}

fn now_ms() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_millis() as u64)
        .unwrap_or(0)
}

fn observation_of(file: &std::path::Path, args: &ObservationArgs) -> Result<ObservationPut, CliError> {
    let cloud = read_cloud(file, 5_000_000)?.cloud;
    let mut put = observation(cloud, args.sequence.unwrap_or_else(now_ms));
    put.world_from_camera = args.camera_pose.map(|p| pose3(&p.isometry()));
    if let WorkspaceArg::Box(b) = args.workspace {
        put.workspace = Some(WorkspaceBox {
            min: [b[0], b[1], b[2]],
            max: [b[3], b[4], b[5]],
        });
    }
    Ok(put)
}

/// A one-line account of an event.
pub fn describe(event: &Event) -> String {
    let what = match &event.event {
        EventKind::ObservationIntegrated {
            sequence,
            objects,
            changed_voxels,
        } => format!("observation {sequence} integrated: {objects} objects, {changed_voxels} voxels changed"),
        EventKind::PlanMade {
            iteration,
            status,
            actions,
            info_gain,
        } => format!("plan {iteration}: {status}, {actions} actions, gain {info_gain:.3}"),
        EventKind::TargetFound { object } => match object {
            Some(o) => format!("target found: object {o}"),
            None => "target found".into(),
        },
        EventKind::Executed { iteration, applied } => {
            format!("executed report for plan {iteration}: {applied} moves applied")
        }
        EventKind::Reset => "reset".into(),
        EventKind::Error { code, message } => format!("error ({code:?}): {message}"),
    };
    format!("[{}] {what}", event.scene)
}

/// `rummage observe`.
pub fn observe(bus: &BusArgs, args: &ObserveArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let scene = scene_id(&args.scene.scene)?;
    let put = observation_of(&args.file, &args.observation)?;
    let config = client_config(bus);
    runtime()?.block_on(async {
        let client = Client::connect(config.clone()).await?;
        // Listen before sending, so the answer cannot be missed.
        let mut events = client.events(Some(&scene)).await?;
        client.observe(&scene, &put).await?;
        if args.no_wait {
            writeln!(out, "sent observation {} to {scene}", put.sequence)?;
            return Ok(());
        }
        let wait = tokio::time::timeout(config.timeout, async {
            while let Some(event) = events.next().await {
                let Ok(event) = event else { continue };
                match &event.event {
                    EventKind::ObservationIntegrated { sequence, .. } if *sequence == put.sequence => {
                        return Ok(event);
                    }
                    EventKind::Error { .. } => return Err(event),
                    _ => {}
                }
            }
            Err(Event {
                version: PROTOCOL_VERSION,
                scene: scene.to_string(),
                stamp_ms: 0,
                event: EventKind::Error {
                    code: rummage_client::schemas::bus::ErrorCode::Internal,
                    message: "the event stream ended".into(),
                },
            })
        })
        .await;
        match wait {
            Ok(Ok(event)) => {
                if args.json {
                    json_line(out, &event)?;
                } else {
                    writeln!(out, "{}", describe(&event))?;
                }
                Ok(())
            }
            Ok(Err(event)) => match event.event {
                EventKind::Error { code, message } => {
                    Err(CliError::Client(rummage_client::ClientError::Daemon {
                        code,
                        message,
                    }))
                }
                _ => Err(CliError::Usage("unexpected event".into())),
            },
            Err(_) => Err(CliError::Client(rummage_client::ClientError::NoReply {
                key: rummage_client::schemas::keys::SceneKey::Observation.of(&scene),
                timeout_ms: config.timeout.as_millis() as u64,
            })),
        }
    })
}

/// `rummage plan`.
pub fn plan(bus: &BusArgs, args: &PlanArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let scene = scene_id(&args.scene.scene)?;
    let request = PlanRequest {
        version: PROTOCOL_VERSION,
        target: TargetRequest {
            size: args.target_size,
            colour: args.target_colour,
        },
        horizon: args.horizon,
        max_horizon: args.max_horizon,
        target_samples: args.target_samples,
        placement_samples: args.placement_samples,
        seed: args.seed,
        deadline_ms: args.deadline_ms,
        after_sequence: args.after,
        observation: args
            .observe
            .as_ref()
            .map(|f| observation_of(f, &args.observation))
            .transpose()?,
        strategy: args.strategy,
        hidden_density_per_m: args.hidden_density,
    };
    let reply = runtime()?.block_on(async {
        let client = Client::connect(client_config(bus)).await?;
        Ok::<_, CliError>(client.plan(&scene, &request).await?)
    })?;
    if args.json {
        return json_line(out, &reply);
    }
    let p = &reply.plan;
    writeln!(
        out,
        "{} plan {} (observation {}): {}, horizon {}, gain {:.3}, {} of {} samples hidden, {:.1} ms",
        reply.scene,
        reply.iteration,
        reply.observation_sequence,
        p.status,
        p.horizon_used,
        p.info_gain,
        p.samples.hidden,
        p.samples.target,
        p.timings_ms.total
    )?;
    for (i, a) in p.actions.iter().enumerate() {
        // Numbered from 0: `rummage report --succeeded` takes these indices.
        writeln!(out, "{}", action_line(i, a))?;
    }
    Ok(())
}

/// `rummage world`.
pub fn world(bus: &BusArgs, args: &WorldArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let scene = scene_id(&args.scene.scene)?;
    let reply = runtime()?.block_on(async {
        let client = Client::connect(client_config(bus)).await?;
        Ok::<_, CliError>(client.world(&scene, args.snapshot.is_some()).await?)
    })?;
    if let (Some(path), Some(snapshot)) = (&args.snapshot, &reply.snapshot) {
        let bytes = rummage_client::schemas::encode(snapshot, Encoding::Bincode)
            .map_err(|e| CliError::Usage(e.to_string()))?;
        std::fs::write(path, bytes).map_err(|source| CliError::Unwritable {
            path: path.clone(),
            source,
        })?;
    }
    let s = &reply.summary;
    if args.json {
        return json_line(out, s);
    }
    writeln!(
        out,
        "{}: {} observations (latest {}), {} plans; voxels free {} occupied {} unknown {} ({:.1}% unknown)",
        s.scene,
        s.observations,
        sequence_text(s.last_sequence),
        s.iteration,
        s.voxels.free,
        s.voxels.occupied,
        s.voxels.unknown,
        100.0 * s.hidden_fraction
    )?;
    for o in &s.objects {
        writeln!(
            out,
            "  object {} at ({:.3}, {:.3}) size {:.3} x {:.3} x {:.3}{}{}",
            o.id,
            o.center[0],
            o.center[1],
            o.size[0],
            o.size[1],
            o.size[2],
            if o.graspable { ", graspable" } else { ", push only" },
            if o.movable { ", movable" } else { "" }
        )?;
    }
    if let Some(p) = &s.last_plan {
        writeln!(
            out,
            "  latest plan: {}, {} actions, gain {:.3}",
            p.status,
            p.actions.len(),
            p.info_gain
        )?;
    }
    Ok(())
}

/// `rummage report`.
pub fn report(bus: &BusArgs, args: &ReportArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let scene = scene_id(&args.scene.scene)?;
    let outcome = |index: u32, succeeded: bool| ActionOutcome {
        index,
        succeeded,
        reached: None,
        message: String::new(),
    };
    let put = ExecutedPut {
        version: PROTOCOL_VERSION,
        iteration: args.iteration,
        outcomes: args
            .succeeded
            .iter()
            .map(|&i| outcome(i, true))
            .chain(args.failed.iter().map(|&i| outcome(i, false)))
            .collect(),
        manual: args
            .moved
            .iter()
            .map(|(object, [x, y, yaw])| ManualMove {
                object: *object,
                to: PlanarPose {
                    position: [*x, *y, 0.0],
                    yaw: *yaw,
                },
            })
            .collect(),
    };
    runtime()?.block_on(async {
        let client = Client::connect(client_config(bus)).await?;
        client.report(&scene, &put).await?;
        Ok::<_, CliError>(())
    })?;
    writeln!(
        out,
        "reported plan {}: {} outcomes, {} manual moves",
        args.iteration,
        put.outcomes.len(),
        put.manual.len()
    )?;
    Ok(())
}

/// `rummage watch`.
pub fn watch(bus: &BusArgs, args: &WatchArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let scene = args.scene.as_deref().map(scene_id).transpose()?;
    runtime()?.block_on(async {
        let client = Client::connect(client_config(bus)).await?;
        let mut events = client.events(scene.as_ref()).await?;
        let mut seen = 0;
        while args.count.is_none_or(|n| seen < n) {
            let Some(event) = events.next().await else { break };
            match event {
                Ok(e) if args.json => json_line(out, &e)?,
                Ok(e) => writeln!(out, "{}", describe(&e))?,
                Err(e) => tracing::warn!("an event did not decode: {e}"),
            }
            out.flush()?;
            seen += 1;
        }
        Ok(())
    })
}

/// `rummage status`.
pub fn status(bus: &BusArgs, args: &StatusArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let statuses = runtime()?.block_on(async {
        let client = Client::connect(client_config(bus)).await?;
        Ok::<_, CliError>(client.status().await?)
    })?;
    if args.json {
        return json_line(out, &statuses);
    }
    if statuses.is_empty() {
        writeln!(out, "no daemon on the bus")?;
    }
    for s in &statuses {
        let r = &s.requests;
        writeln!(
            out,
            "{} (rummaged {}), up {:.0} s: {} scenes; {} observations, {} plans, {} errors; plan ms p50 {:.1} p90 {:.1} p99 {:.1}",
            s.id,
            s.build,
            s.uptime_s,
            s.scenes.len(),
            r.observations,
            r.plans,
            r.errors,
            s.plan_latency_ms.p50,
            s.plan_latency_ms.p90,
            s.plan_latency_ms.p99
        )?;
        for scene in &s.scenes {
            writeln!(
                out,
                "  {}: {} plans, latest observation {}",
                scene.scene,
                scene.iteration,
                sequence_text(scene.last_sequence)
            )?;
        }
    }
    Ok(())
}

/// `rummage reset`.
pub fn reset(bus: &BusArgs, args: &ResetArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let scene = scene_id(&args.scene.scene)?;
    let reply = runtime()?.block_on(async {
        let client = Client::connect(client_config(bus)).await?;
        Ok::<_, CliError>(client.reset(&scene).await?)
    })?;
    writeln!(
        out,
        "{}: {}",
        reply.scene,
        if reply.existed { "reset" } else { "held nothing" }
    )?;
    Ok(())
}

/// An observation's sequence number for people: the number, or "none".
fn sequence_text(sequence: Option<u64>) -> String {
    sequence.map_or_else(|| "none".to_string(), |s| s.to_string())
}
