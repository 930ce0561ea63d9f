//! The arguments of the simulator commands.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use super::args::{ObjectCounts, PixelStrideArg};

/// The closed loop's settings shared by `demo` and `sim-study`.
#[derive(Debug, Clone, Args)]
pub struct LoopArgs {
    /// H0: the horizon the search starts from.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=4))]
    pub horizon: u8,
    /// How the daemon chooses the moves: `belief` (the fewest expected actions until the
    /// target is seen) or `adaptive` (the paper's Algorithm 1). `sim-study --planner`
    /// overrides it per planner.
    #[arg(long, value_parser = super::args::parse_strategy, default_value = "belief")]
    pub strategy: rummage_schemas::plan::PlanStrategy,
    /// The belief planner's prior of unseen objects, per metre of a line of sight across
    /// hidden floor (0: every target sample counts alike). Absent: learnt from what the
    /// scene has revealed (0 until an object the first cloud did not show comes into view).
    #[arg(long, value_parser = super::args::parse_hidden_density)]
    pub hidden_density: Option<f32>,
    /// The largest horizon the adaptive search grows to.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u8).range(1..=4))]
    pub max_horizon: u8,
    /// Target poses sampled (k_t).
    #[arg(long, default_value_t = 20_000, value_parser = clap::value_parser!(u32).range(1..=200_000))]
    pub target_samples: u32,
    /// Destinations per movable object (k_v).
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u32).range(1..=1_000))]
    pub placement_samples: u32,
    /// Observe-plan-act iterations before giving up.
    #[arg(long, default_value_t = 15)]
    pub max_iterations: u32,
    /// Each plan is due within this, milliseconds (the search stops at 80% of it with the
    /// best found): a robot should not wait longer for a plan than for a move.
    #[arg(long, default_value_t = 3_000, value_parser = clap::value_parser!(u32).range(1..=600_000))]
    pub deadline_ms: u32,
}

/// Three numbers, comma-separated (`--shelf`, `--camera`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triple(pub [f32; 3]);

/// Parses `a,b,c`, each within its `ranges` entry (named by `names`).
fn parse_triple(text: &str, names: [&str; 3], ranges: [(f32, f32); 3]) -> Result<Triple, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [a, b, c] = parts.as_slice() else {
        return Err(format!(
            "`{text}`: give {} as three comma-separated numbers",
            names.join(", ")
        ));
    };
    let mut out = [0.0f32; 3];
    for (k, part) in [a, b, c].into_iter().enumerate() {
        let v: f32 = part
            .parse()
            .map_err(|_| format!("{} `{part}` is not a number", names[k]))?;
        let (lo, hi) = ranges[k];
        if !(lo..=hi).contains(&v) {
            return Err(format!("{} {v} is not in {lo}..={hi}", names[k]));
        }
        out[k] = v;
    }
    Ok(Triple(out))
}

fn parse_shelf(text: &str) -> Result<Triple, String> {
    parse_triple(
        text,
        ["width (m)", "depth (m)", "wall height (m)"],
        [(0.3, 3.0), (0.2, 1.5), (0.15, 1.5)],
    )
}

fn parse_camera(text: &str) -> Result<Triple, String> {
    parse_triple(
        text,
        ["distance in front (m)", "height (m)", "pitch down (degrees)"],
        [(0.2, 3.0), (0.0, 2.0), (0.0, 80.0)],
    )
}

/// The simulated shelf and camera, shared by `demo` and `sim-study`.
#[derive(Debug, Clone, Args)]
pub struct SceneArgs {
    /// Extra objects drawn where the camera cannot see them, behind others: the planner
    /// learns of them only when they come into view, or when a move runs into one.
    #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u64).range(0..=6))]
    pub hidden: u64,
    /// The shelf's inside: width, depth, wall height, metres.
    #[arg(long, value_name = "W,D,H", default_value = "0.8,0.4,0.4", value_parser = parse_shelf)]
    pub shelf: Triple,
    /// The camera, centred on the shelf: distance in front of its front edge and height
    /// above its board, metres, and pitch down, degrees.
    #[arg(long, value_name = "DIST,HEIGHT,PITCH", default_value = "0.55,0.35,25", value_parser = parse_camera)]
    pub camera: Triple,
}

impl SceneArgs {
    /// The scenes to draw with `objects` objects besides the target.
    pub fn spec(&self, objects: usize) -> crate::sim::SceneSpec {
        let [width, depth, height] = self.shelf.0;
        crate::sim::SceneSpec {
            size: crate::sim::ShelfSize { width, depth, height },
            objects,
            hidden: self.hidden as usize,
            ..crate::sim::SceneSpec::default()
        }
    }

    /// The camera.
    pub fn camera(&self) -> crate::sim::SimCamera {
        let [distance, height, pitch] = self.camera.0;
        crate::sim::SimCamera::in_front(distance, height, pitch)
    }
}

/// `rummage demo`.
#[derive(Debug, Clone, Args)]
pub struct DemoArgs {
    /// Seed of the scene and of the camera noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Objects on the shelf besides the target.
    #[arg(long, default_value_t = 6, value_parser = clap::value_parser!(u64).range(1..=14))]
    pub objects: u64,
    /// The shelf and camera.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// The loop.
    #[command(flatten)]
    pub run: LoopArgs,
    /// Write per iteration the camera image and a top view, and an index.html, here.
    #[arg(long, value_name = "DIR")]
    pub pictures: Option<PathBuf>,
    /// End with one JSON line: {"found","actions","iterations","explored_fraction",
    /// "plan_ms_median","wall_ms","plans"}; "plans" holds each iteration's planned
    /// actions as {"object","kind","from","to"} (support-frame x, y).
    #[arg(long)]
    pub json: bool,
    /// Serve the run live to the Foxglove app at ADDR [default ADDR: 127.0.0.1:8765]: the
    /// daemon's belief under /rummage/<scene>/ and the simulator's truth under /sim/
    /// (docs/foxglove.md).
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = crate::viz::DEFAULT_LISTEN)]
    pub foxglove: Option<String>,
    /// Record the same channels to an MCAP file (overwritten).
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<std::path::PathBuf>,
    /// With --foxglove, wait this long after each iteration so that a person can follow,
    /// milliseconds.
    #[arg(long, value_name = "MS", default_value_t = 0, requires = "foxglove")]
    pub step_ms: u64,
}

/// A planner of the studies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SimPlanner {
    /// Algorithm 1: grow the horizon while nothing is revealed.
    Adaptive,
    /// The best single move, never looking further.
    Greedy,
    /// A random valid move.
    Random,
    /// The fewest expected actions until the target is seen: each move scored by rollout
    /// over the target samples; Algorithm 1's horizon growth when no move reveals anything.
    Belief,
    /// The yardstick, not a product planner: knows where the target is and plans the
    /// fewest moves that bring it into view (horizon up to 6).
    Oracle,
}

/// `rummage sim-study`.
#[derive(Debug, Clone, Args)]
pub struct SimStudyArgs {
    /// Seeded scenes per object count.
    #[arg(long, default_value_t = 50)]
    pub scenes: usize,
    /// Object counts besides the target: `N` or `A-B`.
    #[arg(long, default_value = "4-8", value_parser = super::args::parse_objects)]
    pub objects: ObjectCounts,
    /// Planners to compare (comma-separated).
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "adaptive,greedy,random"
    )]
    pub planner: Vec<SimPlanner>,
    /// Seed of every scene (scene k of N objects is the same for every planner).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The shelf and camera.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// The loop.
    #[command(flatten)]
    pub run: LoopArgs,
    /// Draw actions vs objects for the planners side by side (SVG and PNG) here.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// One JSON line per planner and object count.
    #[arg(long)]
    pub json: bool,
    /// Before the summaries, one line per scene run: its seed (replay it with `rummage
    /// demo --seed S --objects N`), whether the target was found, how the run ended.
    #[arg(long)]
    pub per_scene: bool,
    /// Integrate every cloud in full, not only the image tiles that changed since the
    /// camera's last cloud, and search every cloud's support and walls by RANSAC instead of
    /// refining the last cloud's (to compare the two; the daemon does both incrementally).
    #[arg(long)]
    pub full_integration: bool,
    #[command(flatten)]
    pub stride: PixelStrideArg,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--shelf` and `--camera` take three numbers, each in its range, and say which one
    /// is wrong.
    #[test]
    fn issue_7_shelf_and_camera_parse_and_name_what_is_wrong() {
        assert_eq!(parse_shelf("0.8,0.4,0.4"), Ok(Triple([0.8, 0.4, 0.4])));
        assert_eq!(parse_camera(" 0.6, 0.4 ,30"), Ok(Triple([0.6, 0.4, 30.0])));
        let e = parse_shelf("1,2").unwrap_err();
        assert!(e.contains("three comma-separated numbers"), "{e}");
        let e = parse_shelf("0.8,x,0.4").unwrap_err();
        assert!(e.contains("depth") && e.contains("`x`"), "{e}");
        let e = parse_camera("0.5,0.3,95").unwrap_err();
        assert!(e.contains("pitch") && e.contains("95"), "{e}");
        let e = parse_shelf("0.8,0.4,NaN").unwrap_err();
        assert!(e.contains("wall height"), "{e}");
    }
}
