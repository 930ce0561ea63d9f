//! `rummage plan-offline`: one cloud file through perception, the world model and the
//! shelf planner.

use std::io::Write;
use std::time::Instant;

use rummage_schemas::plan::PlanTimings;

use super::args::PlanOfflineArgs;
use super::error::CliError;
use super::perceive::read_cloud;
use super::report::{action_line, median};
use crate::math::Isometry3;
use crate::math::Vector3;
use crate::perception::{Intrinsics, PerceptionConfig, decode, estimate_intrinsics, perceive_decoded};
use crate::picture::plan_picture;
use crate::planner::shelf::{ShelfParams, ShelfPlan, ShelfScene, TargetSpec, plan_shelf};
use crate::planner::{SearchLimits, Strategy};
use crate::wire::{millis, plan_report, raw_cloud};
use crate::world::{SensorModel, frame_of, map_clouds};

/// Runs `rummage plan-offline`.
pub fn run(args: &PlanOfflineArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if args.max_horizon < args.horizon {
        return Err(CliError::Usage(format!(
            "--max-horizon {} is below --horizon {}",
            args.max_horizon, args.horizon
        )));
    }
    let file = read_cloud(&args.file, 5_000_000)?;
    let cloud = decode(raw_cloud(&file.cloud), 5_000_000)?;
    let config = PerceptionConfig {
        workspace: args.workspace.workspace(args.max_range),
        ..PerceptionConfig::default()
    };
    let params = ShelfParams {
        target_size: Vector3::from(args.target_size),
        target_samples: args.target_samples as usize,
        placement_samples: args.placement_samples as usize,
        seed: args.seed,
        ..ShelfParams::default()
    };
    let target = TargetSpec {
        colour: args.target_colour,
        ..TargetSpec::of_size(params.target_size)
    };
    let strategy = Strategy::Adaptive {
        initial: usize::from(args.horizon),
        cap: Some(usize::from(args.max_horizon)),
    };
    let intrinsics = estimate_intrinsics(&cloud).unwrap_or(Intrinsics::KINECT);
    let mut times: [Vec<f64>; 5] = Default::default();
    let mut last: Option<ShelfPlan> = None;
    for _ in 0..args.repeat.max(1) {
        let t0 = Instant::now();
        let perception = perceive_decoded(&cloud, &config)?;
        let t_perceive = t0.elapsed();
        let t1 = Instant::now();
        let clouds = std::slice::from_ref(&cloud);
        let frame = frame_of(
            perception.clone(),
            clouds,
            &[Isometry3::identity()],
            &config,
            args.resolution,
        )?;
        let (world, _) = map_clouds(&frame, clouds, args.resolution, &SensorModel::default())?;
        let t_map = t1.elapsed();
        let scene = ShelfScene::new(&perception, &world, frame.model_from_camera[0], intrinsics);
        let plan = plan_shelf(&scene, &params, &target, strategy, SearchLimits::default());
        let t_total = t0.elapsed();
        if let Some(path) = args.picture.as_ref().filter(|_| last.is_none()) {
            plan_picture(path, &world, perception.extent, &scene.objects, &plan, None)?;
        }
        for (k, ms) in [
            millis(t_perceive),
            millis(t_map),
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
    }
    let Some(plan) = last else {
        return Ok(());
    };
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
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&report).unwrap_or_default())?;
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
