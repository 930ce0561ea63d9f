//! `rummage demo`: a simulated robot searching a cluttered shelf through the real daemon
//! over real Zenoh — embedded in this process (loopback, multicast off, a temporary state
//! directory) unless `--connect` names a running one.

use rummage_schemas::plan::PlanStatus;
use std::io::Write;
use std::time::{Duration, Instant};

use rummage_client::{Client, ClientConfig, SceneId};
use rummage_schemas::bus::PlanRequest;
use tokio_util::sync::CancellationToken;

use super::args::BusArgs;
use super::error::CliError;
use super::online::client_config;
use super::report::median;
use super::sim_args::{DemoArgs, LoopArgs};
use crate::sim::{BusPlanner, Episode, EpisodeConfig, IterationLog, SceneSpec, hidden_scene};

/// The plan request of the loop's settings.
pub fn loop_request(args: &LoopArgs, spec: &SceneSpec, seed: u64) -> PlanRequest {
    let mut request = PlanRequest::for_target(spec.target_size.into());
    request.target.colour = Some(spec.target_colour);
    request.horizon = args.horizon;
    request.max_horizon = args.max_horizon.max(args.horizon);
    request.target_samples = args.target_samples;
    request.placement_samples = args.placement_samples;
    request.seed = seed;
    request.deadline_ms = args.deadline_ms;
    request.strategy = args.strategy;
    request.hidden_density_per_m = args.hidden_density;
    request
}

/// One line per iteration.
pub fn iteration_line(log: &IterationLog) -> String {
    let p = &log.reply.plan;
    let moves: Vec<String> = log
        .executed
        .iter()
        .map(|(kind, ok, why)| {
            if *ok {
                kind.to_string()
            } else {
                format!("{kind} failed ({why})")
            }
        })
        .collect();
    format!(
        "iteration {:>2}: {:<19} horizon {} gain {:.3}  {} action{}{}  plan {:.0} ms{}",
        log.iteration,
        p.status,
        p.horizon_used,
        p.info_gain,
        log.executed.len(),
        if log.executed.len() == 1 { "" } else { "s" },
        if moves.is_empty() {
            String::new()
        } else {
            format!(": {}", moves.join(", "))
        },
        p.timings_ms.total,
        if log.target_pixels > 0 && p.status != PlanStatus::TargetVisible {
            format!("  (target: {} pixels in view)", log.target_pixels)
        } else {
            String::new()
        }
    )
}

/// A plan's actions for the `--json` line.
fn plan_json(actions: &[rummage_schemas::plan::PlannedAction]) -> serde_json::Value {
    actions
        .iter()
        .map(|a| {
            serde_json::json!({
                "object": a.object,
                "kind": a.kind,
                "from": [a.from.position[0], a.from.position[1]],
                "to": [a.to.position[0], a.to.position[1]],
            })
        })
        .collect()
}

/// The simulator's truth at an iteration's rendered frame.
fn truth(scene: &str, log: &IterationLog) -> crate::viz::SimTruth {
    use crate::sim::Solid;
    use crate::viz::{TruthObject, TruthShape};
    use rummage_engine::math::{Isometry3, Vector3};
    crate::viz::SimTruth {
        scene: scene.to_string(),
        stamp_ns: crate::viz::now_ns(),
        objects: log
            .truth
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let height = o.solid.height();
                TruthObject {
                    shape: match o.solid {
                        Solid::Box(s) => TruthShape::Box(s),
                        Solid::Cylinder { radius, height } => TruthShape::Cylinder { radius, height },
                    },
                    world_from_object: Isometry3::new(
                        Vector3::new(o.position.x, o.position.y, height / 2.0),
                        Vector3::z() * o.yaw,
                    ),
                    colour: o.colour,
                    is_target: o.is_target,
                    hidden: log.rendered.pixels_of(i) == 0,
                }
            })
            .collect(),
    }
}

struct Embedded {
    shutdown: CancellationToken,
    task: tokio::task::JoinHandle<Result<(), String>>,
    _state: tempfile::TempDir,
}

fn free_port() -> Result<u16, CliError> {
    Ok(std::net::TcpListener::bind("127.0.0.1:0")?.local_addr()?.port())
}

/// Runs `rummage demo`.
pub fn run(bus: &BusArgs, args: &DemoArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let wall = Instant::now();
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    let camera = args.scene.camera();
    let spec = args.scene.spec(args.objects as usize);
    let shelf = hidden_scene(&spec, &camera, args.seed).ok_or_else(|| {
        CliError::Usage(format!(
            "{} objects ({} of them hidden) do not fit on the shelf, or no draw keeps the target hidden from the camera",
            args.objects + args.scene.hidden,
            args.scene.hidden
        ))
    })?;

    // The Foxglove view, shared by the embedded daemon (its belief) and this loop (the
    // simulator's truth).
    let viz = runtime.block_on(crate::viz::Viz::start(&rummage_schemas::config::FoxgloveConfig {
        listen: args.foxglove.clone(),
        record: args.record.clone(),
    }))?;
    if let Some(port) = viz.as_ref().and_then(|v| v.port()) {
        eprintln!("Foxglove: open ws://127.0.0.1:{port} in the app (docs/foxglove.md)");
    }
    // The daemon: embedded unless --connect names one.
    let (endpoint_config, embedded) = if bus.connect.is_empty() {
        let state = tempfile::tempdir()?;
        let port = free_port()?;
        let endpoint = format!("tcp/127.0.0.1:{port}");
        let mut config = rummage_schemas::config::DaemonConfig {
            id: format!("demo-{port}"),
            state_dir: Some(state.path().to_path_buf()),
            ..Default::default()
        };
        config.zenoh.listen = vec![endpoint.clone()];
        config.zenoh.multicast = false;
        config.zenoh.gossip = false;
        let shutdown = CancellationToken::new();
        let token = shutdown.clone();
        let daemon_viz = viz.clone();
        let task = runtime.spawn(async move {
            crate::rummaged::run_with(config, token, daemon_viz)
                .await
                .map_err(|e| e.to_string())
        });
        let client = ClientConfig {
            timeout: Duration::from_millis(bus.timeout_ms),
            ..ClientConfig::connect_to(&endpoint)
        };
        (
            client,
            Some(Embedded {
                shutdown,
                task,
                _state: state,
            }),
        )
    } else {
        (client_config(bus), None)
    };
    let client = runtime.block_on(async {
        // The embedded daemon may not listen yet: retry, then wait for its liveliness
        // token before the first request.
        let started = Instant::now();
        let client = loop {
            match Client::connect(endpoint_config.clone()).await {
                Ok(c) => break c,
                Err(e) if started.elapsed() > Duration::from_secs(15) => return Err(CliError::Client(e)),
                Err(_) => tokio::time::sleep(Duration::from_millis(50)).await,
            }
        };
        while client.daemons().await?.is_empty() {
            if started.elapsed() > Duration::from_secs(15) {
                return Err(CliError::Usage("no daemon came up on the bus within 15 s".into()));
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        Ok(client)
    })?;
    let scene = SceneId::new(format!("demo-{}", args.seed)).map_err(|e| CliError::Usage(e.to_string()))?;
    let scene_name = scene.to_string();
    runtime.block_on(client.reset(&scene))?;
    let mut backend = BusPlanner::new(client.clone(), scene, runtime.handle().clone());
    let mut episode = Episode {
        shelf,
        config: EpisodeConfig {
            camera,
            request: loop_request(&args.run, &spec, args.seed),
            max_iterations: args.run.max_iterations,
            seed: args.seed,
        },
    };
    let pictures = args.pictures.clone();
    let mut logs = Vec::new();
    let mut first_error = None;
    let end = episode.run(&mut backend, |log| {
        if !args.json {
            let _ = writeln!(out, "{}", iteration_line(log));
            let _ = out.flush();
        }
        if let Some(viz) = &viz {
            viz.send(crate::viz::Frame::Truth(truth(&scene_name, log)));
            if args.step_ms > 0 {
                std::thread::sleep(Duration::from_millis(args.step_ms));
            }
        }
        logs.push(log.clone());
    });
    if let Some(dir) = &pictures {
        let replay = format!(
            "rummage demo --seed {} --objects {}{}",
            args.seed,
            args.objects,
            if args.scene.hidden > 0 {
                format!(" --hidden {}", args.scene.hidden)
            } else {
                String::new()
            }
        );
        let outcome = match &end {
            Ok(e) => super::demo_pictures::Outcome::Ended {
                found: e.found,
                actions: e.actions,
                iterations: e.iterations,
                status: e.status,
                seconds: wall.elapsed().as_secs_f64(),
                replay,
            },
            Err(message) => super::demo_pictures::Outcome::Stopped {
                message: message.clone(),
                replay,
            },
        };
        if let Err(e) = super::demo_pictures::write(dir, &logs, &camera, &episode.shelf, &outcome) {
            first_error = Some(e);
        }
    }
    runtime.block_on(async {
        let _ = client.close().await;
        if let Some(e) = embedded {
            e.shutdown.cancel();
            let _ = tokio::time::timeout(Duration::from_secs(10), e.task).await;
        }
        crate::rummaged::close_viz(viz).await
    })?;
    // A search cut by its deadline may still hold a core: do not wait for it.
    runtime.shutdown_timeout(Duration::from_millis(100));
    let end = end.map_err(CliError::Usage)?;
    if let Some(e) = first_error {
        return Err(e);
    }
    let wall_ms = wall.elapsed().as_secs_f64() * 1e3;
    if args.json {
        let line = serde_json::json!({
            "found": end.found,
            "actions": end.actions,
            "iterations": end.iterations,
            "explored_fraction": end.explored_fraction,
            "plan_ms_median": median(&end.plan_ms),
            "wall_ms": wall_ms,
            "plans": logs.iter().map(|l| plan_json(&l.reply.plan.actions)).collect::<Vec<_>>(),
        });
        writeln!(out, "{line}")?;
    } else {
        writeln!(
            out,
            "{} after {} actions in {} iterations ({}); {:.0}% of the shelf's voxels known; plan median {:.0} ms; {:.1} s in all",
            if end.found {
                "target found"
            } else {
                "target not found"
            },
            end.actions,
            end.iterations,
            end.status.map_or("no plan", PlanStatus::as_str),
            100.0 * end.explored_fraction,
            median(&end.plan_ms),
            wall_ms / 1e3
        )?;
    }
    Ok(())
}
