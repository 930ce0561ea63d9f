//! `rummage demo --pictures`: per iteration the camera image with the object boxes
//! perception finds in it (the daemon's perception code and settings, run again here on
//! the same cloud), a top view of the plan (known-free and unknown space, target samples,
//! the moves, and the target's true place), the cloud itself as PCD, and an index.html that
//! shows the run in order. The top view comes from replaying the run's observations, plans
//! and reports in process: the engine is deterministic, so it holds what the daemon held.

use std::path::Path;

use super::error::CliError;
use crate::math::{Point3, Vector3};
use crate::perception::{PerceptionConfig, Rectangle, Workspace, decode, perceive_decoded};
use crate::picture::{perception_picture, plan_picture};
use crate::sim::{InProcessPlanner, IterationLog, PlanBackend, SimCamera, SimObject, SimShelf, workspace};
use crate::wire::{isometry, raw_cloud};

/// The target's true footprint in the support frame of `log`'s reply.
fn truth(log: &IterationLog) -> Option<Rectangle> {
    let target: &SimObject = &log.target;
    let support_from_world = isometry(&log.reply.world_from_support)?.inverse();
    let centre = support_from_world * Point3::new(target.position.x, target.position.y, 0.0);
    let x = support_from_world.rotation * Vector3::x();
    let r = target.solid.radius();
    let size = match target.solid {
        crate::sim::Solid::Box(s) => s.xy(),
        crate::sim::Solid::Cylinder { .. } => nalgebra::Vector2::repeat(2.0 * r),
    };
    Some(Rectangle {
        center: centre.xy(),
        size,
        yaw: target.yaw + x.y.atan2(x.x),
    })
}

/// How the run ended, for the top of the page.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// The loop ended: found or not, after so many actions.
    Ended {
        /// The target came into view.
        found: bool,
        /// Actions executed.
        actions: u32,
        /// Plans asked for.
        iterations: u32,
        /// The last plan's status (`None` before the first plan).
        status: Option<rummage_schemas::plan::PlanStatus>,
        /// Wall time of the run.
        seconds: f64,
        /// The command that replays it.
        replay: String,
    },
    /// The loop stopped on an error.
    Stopped {
        /// Why.
        message: String,
        /// The command that replays it.
        replay: String,
    },
}

impl Outcome {
    /// One paragraph of HTML.
    fn html(&self) -> String {
        match self {
            Self::Ended {
                found,
                actions,
                iterations,
                status,
                seconds,
                replay,
            } => format!(
                "<p><strong>{}</strong> after {actions} action(s) in {iterations} iteration(s) ({}), {seconds:.1} s in all. Replay: <code>{}</code></p>\n",
                if *found {
                    "Target found"
                } else {
                    "Target not found"
                },
                status.map_or("no plan", rummage_schemas::plan::PlanStatus::as_str),
                escape(replay)
            ),
            Self::Stopped { message, replay } => format!(
                "<p><strong>The run stopped</strong>: {}. Replay: <code>{}</code></p>\n",
                escape(message),
                escape(replay)
            ),
        }
    }
}

/// Text made safe for HTML.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Writes the pictures of `logs` into `dir`, the run's outcome at the top of the page.
pub fn write(
    dir: &Path,
    logs: &[IterationLog],
    camera: &SimCamera,
    shelf: &SimShelf,
    outcome: &Outcome,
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
    html.push_str(&outcome.html());
    let mut replay = InProcessPlanner::like_the_daemon();
    for log in logs {
        let cloud = dir.join(format!("iteration-{:02}.pcd", log.iteration));
        std::fs::write(&cloud, log.rendered.to_pcd()).map_err(|source| CliError::Unwritable {
            path: cloud.clone(),
            source,
        })?;
        let image = format!("iteration-{:02}.png", log.iteration);
        let cloud = decode(raw_cloud(&log.rendered.cloud), 5_000_000)?;
        let perception = perceive_decoded(&cloud, &config)?;
        perception_picture(&dir.join(&image), &cloud, &perception)?;
        let p = &log.reply.plan;
        html.push_str(&format!(
            "<h2>Iteration {}: {} (gain {:.3}, horizon {})</h2>\n<img src=\"{image}\" width=\"720\">\n",
            log.iteration, p.status, p.info_gain, p.horizon_used
        ));
        match replay.plan_in_detail(&log.observation, &log.request) {
            Ok((job, plan)) => {
                let top = format!("iteration-{:02}-plan.png", log.iteration);
                let scene = job.scene();
                let truth = truth(log);
                plan_picture(
                    &dir.join(&top),
                    scene.world,
                    scene.extent,
                    &scene.objects,
                    &plan,
                    truth.as_ref(),
                )?;
                let replayed = replay.commit(&plan, 0.0);
                html.push_str(&format!("<img src=\"{top}\" width=\"540\">\n"));
                if replayed.plan.status != p.status || replayed.plan.actions.len() != p.actions.len() {
                    html.push_str(&format!(
                        "<p><em>The replay planned {} with {} action(s); the daemon {} with {} (a search cut by its deadline stops where the clock says).</em></p>\n",
                        replayed.plan.status,
                        replayed.plan.actions.len(),
                        p.status,
                        p.actions.len()
                    ));
                }
            }
            Err(e) => html.push_str(&format!("<p>(no top view: the replay failed: {e})</p>\n")),
        }
        if let Some(report) = &log.report
            && let Err(e) = replay.report(report.clone())
        {
            html.push_str(&format!("<p>(the replay refused the report: {e})</p>\n"));
        }
        html.push_str("<p>");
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
