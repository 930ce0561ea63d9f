//! `rummage map`: clouds into the world model, with counts, timing and exports.

use std::io::Write;
use std::path::Path;
use std::time::Instant;

use rummage_schemas::world::MapReport;
use rummage_schemas::{Encoding, encode};

use super::args::MapArgs;
use super::error::CliError;
use super::perceive::read_cloud;
use super::report::json_line;
use crate::math::Isometry3;
use crate::perception::{CameraCloud, PerceptionConfig, decode};
use crate::wire::{millis, raw_cloud, voxel_counts, world_snapshot};
use crate::world::{SensorModel, UprightBox, map_clouds, scene_frame, write_octomap, write_voxel_pcd};

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    std::fs::write(path, bytes).map_err(|source| CliError::Unwritable {
        path: path.to_path_buf(),
        source,
    })
}

/// Runs `rummage map`.
pub fn run(args: &MapArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if !args.camera_pose.is_empty() && args.camera_pose.len() != args.files.len() {
        return Err(CliError::Usage(format!(
            "{} camera poses for {} files: give one per file, or none",
            args.camera_pose.len(),
            args.files.len()
        )));
    }
    let world_from_camera: Vec<Isometry3> = (0..args.files.len())
        .map(|i| {
            args.camera_pose
                .get(i)
                .map_or_else(Isometry3::identity, |p| p.isometry())
        })
        .collect();
    let clouds: Vec<CameraCloud> = args
        .files
        .iter()
        .map(|f| {
            let file = read_cloud(f, args.max_points)?;
            Ok(decode(raw_cloud(&file.cloud), args.max_points)?)
        })
        .collect::<Result<_, CliError>>()?;
    let config = PerceptionConfig {
        max_points: args.max_points,
        workspace: args.workspace.workspace(args.max_range),
        ..PerceptionConfig::default()
    };
    let poses = (!args.camera_pose.is_empty()).then_some(world_from_camera.as_slice());
    let frame = scene_frame(&clouds, poses, &config, args.resolution)?;
    let sensor = SensorModel::default();
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..args.repeat.max(1) {
        let started = Instant::now();
        let result = map_clouds(&frame, &clouds, args.resolution, &sensor)?;
        times.push(millis(started.elapsed()));
        last = Some(result);
    }
    times.sort_by(f64::total_cmp);
    let Some((mut model, changed)) = last else {
        return Ok(());
    };
    if args.stamp_objects {
        for o in &frame.perception.objects {
            model.stamp_object(&UprightBox {
                center: o.center,
                size: o.size,
                yaw: o.yaw,
            });
        }
    }
    let report = MapReport {
        resolution: model.resolution(),
        dims: model.dims(),
        voxels: voxel_counts(&model.counts()),
        changed,
        integrate_ms_median: times[times.len() / 2],
        memory_bytes: model.memory_bytes(),
    };
    if let Some(path) = &args.export_octomap {
        write_file(path, &write_octomap(&model)?)?;
    }
    if let Some(path) = &args.export_pcd {
        write_file(path, &write_voxel_pcd(&model))?;
    }
    if let Some(path) = &args.export_snapshot {
        let bytes =
            encode(&world_snapshot(&model), Encoding::Bincode).map_err(|e| CliError::Usage(e.to_string()))?;
        write_file(path, &bytes)?;
    }
    if args.json {
        json_line(out, &report)?;
    } else {
        let v = &report.voxels;
        writeln!(
            out,
            "{} x {} x {} voxels of {} m: {} free, {} occupied, {} unknown; {} changed",
            report.dims[0],
            report.dims[1],
            report.dims[2],
            report.resolution,
            v.free,
            v.occupied,
            v.unknown,
            report.changed
        )?;
        writeln!(
            out,
            "integrate {:.2} ms (median of {}), {} bytes",
            report.integrate_ms_median,
            times.len(),
            report.memory_bytes
        )?;
        let o = model.origin();
        writeln!(
            out,
            "model frame: the support frame of {}; origin {:.3},{:.3},{:.3}",
            args.files[0].display(),
            o.x,
            o.y,
            o.z
        )?;
    }
    Ok(())
}
