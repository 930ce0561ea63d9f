//! `rummage perceive`: one cloud file through perception, as JSON, a table or a picture.

use std::io::Write;
use std::path::Path;

use rummage_client::cloud::read_cloud_file;
use rummage_schemas::perception::{PerceptionReport, PerceptionTimings};

use super::args::PerceiveArgs;
use super::error::CliError;
use super::report::json_line;
use crate::perception::{Perception, PerceptionConfig, StageTimings, decode, perceive};
use crate::picture::perception_picture;
use crate::wire::{perception_report, raw_cloud};

/// Reads a cloud file by name, mapping failures to input errors.
pub fn read_cloud(path: &Path, max_points: usize) -> Result<rummage_client::cloud::CloudFile, CliError> {
    let bytes = std::fs::read(path).map_err(|source| CliError::Unreadable {
        path: path.to_path_buf(),
        source,
    })?;
    read_cloud_file(&path.to_string_lossy(), &bytes, max_points).map_err(|source| CliError::CloudFile {
        path: path.to_path_buf(),
        source,
    })
}

/// The median of each stage over `runs`.
pub fn median_timings(runs: &[StageTimings]) -> PerceptionTimings {
    let median = |f: fn(&StageTimings) -> std::time::Duration| {
        let mut v: Vec<f64> = runs.iter().map(|t| crate::wire::millis(f(t))).collect();
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(0.0)
    };
    PerceptionTimings {
        crop: median(|t| t.crop),
        plane: median(|t| t.plane),
        downsample: median(|t| t.downsample),
        cluster: median(|t| t.cluster),
        boxes: median(|t| t.boxes),
        total: median(|t| t.total),
    }
}

/// Runs `rummage perceive`.
pub fn run(args: &PerceiveArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let config: PerceptionConfig = args.config();
    let file = read_cloud(&args.file, config.max_points)?;
    let mut runs = Vec::with_capacity(args.repeat as usize);
    let mut last: Option<Perception> = None;
    for _ in 0..args.repeat.max(1) as usize {
        let p = perceive(raw_cloud(&file.cloud), &config)?;
        runs.push(p.timings);
        last = Some(p);
    }
    let Some(perception) = last else {
        return Ok(());
    };
    let report = perception_report(&perception, median_timings(&runs));
    if let Some(path) = &args.picture {
        let decoded = decode(raw_cloud(&file.cloud), config.max_points)?;
        perception_picture(path, &decoded, &perception)?;
    }
    if args.json {
        json_line(out, &report)?;
    } else {
        write_table(out, &report)?;
        if let Some(path) = &args.picture {
            writeln!(out, "wrote {}", path.display())?;
        }
    }
    Ok(())
}

fn write_table(out: &mut dyn Write, r: &PerceptionReport) -> Result<(), CliError> {
    // Strided, the valid and workspace counts (and the support's inliers) are of the
    // pixels perceived; the objects' points are at the camera's resolution. The stride is
    // the one perceived: an unorganized cloud is perceived whole whatever was asked.
    let perceived = match r.points.pixel_stride {
        1 => String::new(),
        n => format!(" (perceived: 1 pixel in {n} x {n})"),
    };
    writeln!(
        out,
        "points: {} total, {} valid, {} in workspace{perceived}",
        r.points.total, r.points.valid, r.points.in_workspace
    )?;
    let n = r.support.normal;
    writeln!(
        out,
        "support: normal ({:.3}, {:.3}, {:.3}), camera {:.3} m above it, {} inliers",
        n[0], n[1], n[2], r.support.offset, r.support.inliers
    )?;
    writeln!(
        out,
        "{:>3} {:>22} {:>22} {:>7} {:>7} {:>9} {:>8} {:>11}",
        "id", "center (m)", "size (m)", "yaw", "points", "grasp", "movable", "occluded by"
    )?;
    for o in &r.objects {
        let v = |a: [f32; 3]| format!("{:.3},{:.3},{:.3}", a[0], a[1], a[2]);
        let occluded: Vec<String> = o.occluded_by.iter().map(u32::to_string).collect();
        writeln!(
            out,
            "{:>3} {:>22} {:>22} {:>7.2} {:>7} {:>9} {:>8} {:>11}",
            o.id,
            v(o.center),
            v(o.size),
            o.yaw,
            o.points,
            if o.graspable { "grasp" } else { "push" },
            if o.movable { "yes" } else { "no" },
            if occluded.is_empty() {
                "-".to_string()
            } else {
                occluded.join(",")
            }
        )?;
    }
    let t = &r.timings_ms;
    writeln!(
        out,
        "ms: crop {:.2}  plane {:.2}  downsample {:.2}  cluster {:.2}  boxes {:.2}  total {:.2}",
        t.crop, t.plane, t.downsample, t.cluster, t.boxes, t.total
    )?;
    Ok(())
}
