//! `rummage plan-offline`: one cloud file through the engine's scene, as the daemon's first
//! observation and plan.

use std::io::Write;
use std::time::Instant;

use rummage_schemas::plan::PlanTimings;

use super::args::PlanOfflineArgs;
use super::error::CliError;
use super::perceive::read_cloud;
use super::report::{action_line, json_line, median};
use crate::math::Vector3;
use crate::picture::plan_picture;
use crate::planner::SearchLimits;
use crate::planner::shelf::{ShelfParams, ShelfPlan, TargetSpec};
use crate::wire::{millis, plan_report, raw_cloud};
use rummage_engine::scene::{Observation, ObservationLimits, PlanSettings, Scene};

/// The scene name of a `plan-offline` recording.
const RECORDED_SCENE: &str = "plan-offline";

/// Writes one frame of everything the daemon's view would show for this cloud and plan.
fn record(
    path: &std::path::Path,
    cloud: rummage_schemas::cloud::PointCloud2,
    scene: &Scene,
    integrated: rummage_engine::scene::Integrated,
    plan: &ShelfPlan,
    report: &rummage_schemas::plan::PlanReport,
) -> Result<(), CliError> {
    use crate::viz::{Frame, Viz, now_ns};
    use rummage_schemas::PROTOCOL_VERSION;
    let Some(mapped) = scene.mapped() else {
        return Ok(());
    };
    let runtime = tokio::runtime::Builder::new_current_thread().build()?;
    let config = rummage_schemas::config::FoxgloveConfig {
        listen: None,
        record: Some(path.to_path_buf()),
    };
    let Some(viz) = runtime.block_on(Viz::start(&config))? else {
        return Ok(());
    };
    let stamp_ns = now_ns();
    viz.send(Frame::Observed {
        scene: RECORDED_SCENE.into(),
        stamp_ns,
        put: Box::new(rummage_schemas::bus::ObservationPut {
            version: PROTOCOL_VERSION,
            sequence: 1,
            stamp_ns: 0,
            cloud,
            world_from_camera: None,
            intrinsics: None,
            workspace: None,
        }),
        mapped: mapped.clone(),
        integrated,
    });
    viz.send(Frame::Planned {
        scene: RECORDED_SCENE.into(),
        stamp_ns,
        mapped: mapped.clone(),
        reply: Box::new(rummage_schemas::bus::PlanReply {
            version: PROTOCOL_VERSION,
            scene: RECORDED_SCENE.into(),
            iteration: 1,
            observation_sequence: 1,
            world_from_support: crate::wire::pose3(&mapped.world_from_support()),
            plan: report.clone(),
        }),
        samples: plan.samples.clone(),
    });
    viz.close()?;
    Ok(())
}

/// Runs `rummage plan-offline`.
pub fn run(args: &PlanOfflineArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if args.max_horizon < args.horizon {
        return Err(CliError::Usage(format!(
            "--max-horizon {} is below --horizon {}",
            args.max_horizon, args.horizon
        )));
    }
    let file = read_cloud(&args.file, 5_000_000)?;
    let observation = Observation {
        sequence: 1,
        sequence_rule: Default::default(),
        cloud: raw_cloud(&file.cloud),
        world_from_camera: None,
        intrinsics: None,
        workspace: Some(args.workspace.workspace(args.max_range)),
    };
    let limits = ObservationLimits {
        resolution: args.resolution,
        margin: args.resolution,
        pixel_stride: args.stride.get(),
        ..ObservationLimits::default()
    };
    let params = ShelfParams {
        target_size: Vector3::from(args.target_size),
        target_samples: args.target_samples as usize,
        placement_samples: args.placement_samples as usize,
        seed: args.seed,
        ..ShelfParams::default()
    };
    let settings = PlanSettings {
        target: TargetSpec {
            colour: args.target_colour,
            ..TargetSpec::of_size(params.target_size)
        },
        params,
        density: crate::wire::engine_density(args.hidden_density),
        strategy: crate::wire::engine_strategy(
            args.strategy,
            usize::from(args.horizon),
            usize::from(args.max_horizon),
        ),
        limits: SearchLimits::default(),
    };
    let mut times: [Vec<f64>; 5] = Default::default();
    let mut last: Option<ShelfPlan> = None;
    let mut scene_of_last = None;
    for _ in 0..args.repeat.max(1) {
        // A fresh scene each time: every repeat perceives, maps and plans from scratch.
        let t0 = Instant::now();
        let mut scene = Scene::default();
        let integrated = scene.observe(&observation, &limits)?;
        let job = scene.plan_job(settings.clone())?;
        let plan = job.run();
        let t_total = t0.elapsed();
        if let Some(path) = args.picture.as_ref().filter(|_| last.is_none()) {
            let shelf = job.scene();
            plan_picture(path, shelf.world, shelf.extent, &shelf.objects, &plan, None)?;
        }
        for (k, ms) in [
            millis(integrated.perceive_time),
            millis(integrated.map_time),
            millis(plan.sample_time),
            millis(plan.plan_time),
            millis(t_total),
        ]
        .into_iter()
        .enumerate()
        {
            times[k].push(ms);
        }
        last = Some(plan);
        scene_of_last = Some((scene, integrated));
    }
    let Some(plan) = last else {
        return Ok(());
    };
    let recorded = args.record.as_ref().map(|path| (path, scene_of_last.take()));
    let [perceive, map, sample, search, total] = times.map(|t| median(&t));
    let report = plan_report(
        &plan,
        PlanTimings {
            perceive,
            map,
            sample,
            plan: search,
            total,
        },
    );
    if let Some((path, Some((scene, integrated)))) = recorded {
        record(path, file.cloud, &scene, integrated, &plan, &report)?;
    }
    if args.json {
        json_line(out, &report)?;
        return Ok(());
    }
    writeln!(
        out,
        "status {}: {} of {} target samples hidden, {} candidate moves, horizon {}, gain {:.3}",
        report.status,
        report.samples.hidden,
        report.samples.target,
        report.moves_considered,
        report.horizon_used,
        report.info_gain
    )?;
    for (i, a) in report.actions.iter().enumerate() {
        writeln!(out, "{}", action_line(i + 1, a))?;
    }
    let t = &report.timings_ms;
    writeln!(
        out,
        "ms: perceive {:.2}  map {:.2}  sample {:.2}  plan {:.2}  total {:.2}",
        t.perceive, t.map, t.sample, t.plan, t.total
    )?;
    Ok(())
}
