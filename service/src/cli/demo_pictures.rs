//! `rummage demo --pictures`: per iteration the camera image with the object boxes
//! perception finds in it (the daemon's perception code and settings, run again here on
//! the same cloud), the cloud itself as PCD, and an index.html that shows the run in order.

use std::path::Path;

use super::error::CliError;
use crate::math::Point3;
use crate::perception::{PerceptionConfig, Workspace, decode, perceive_decoded};
use crate::picture::perception_picture;
use crate::sim::{IterationLog, SimCamera, SimShelf, workspace};

/// Writes the pictures of `logs` into `dir`.
pub fn write(
    dir: &Path,
    logs: &[IterationLog],
    camera: &SimCamera,
    shelf: &SimShelf,
) -> Result<(), CliError> {
    let w = workspace(shelf);
    let config = PerceptionConfig {
        workspace: Workspace::Box {
            min: Point3::from(w.min),
            max: Point3::from(w.max),
        },
        world_from_camera: Some(camera.world_from_camera),
        ..PerceptionConfig::default()
    };
    std::fs::create_dir_all(dir).map_err(|source| CliError::Unwritable {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut html = String::from(
        "<!doctype html><meta charset=utf-8><title>rummage demo</title>\n<h1>rummage demo</h1>\n",
    );
    for log in logs {
        let cloud = dir.join(format!("iteration-{:02}.pcd", log.iteration));
        std::fs::write(&cloud, log.rendered.to_pcd()).map_err(|source| CliError::Unwritable {
            path: cloud.clone(),
            source,
        })?;
        let image = format!("iteration-{:02}.png", log.iteration);
        let cloud = decode(&log.rendered.cloud, 5_000_000)?;
        let perception = perceive_decoded(&cloud, &config)?;
        perception_picture(&dir.join(&image), &cloud, &perception)?;
        let p = &log.reply.plan;
        html.push_str(&format!(
            "<h2>Iteration {}: {} (gain {:.3}, horizon {})</h2>\n<img src=\"{image}\" width=\"720\">\n<p>",
            log.iteration, p.status, p.info_gain, p.horizon_used
        ));
        for (k, (kind, ok, message)) in log.executed.iter().enumerate() {
            html.push_str(&format!(
                "{}. {kind}: {}{} ",
                k + 1,
                if *ok { "done" } else { "failed" },
                if message.is_empty() {
                    String::new()
                } else {
                    format!(" ({message})")
                }
            ));
        }
        html.push_str("</p>\n");
    }
    let path = dir.join("index.html");
    std::fs::write(&path, html).map_err(|source| CliError::Unwritable { path, source })
}
