//! The `rummage` command line: arguments only, no behaviour.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

/// `--pixel-stride`'s largest value: the engine's.
const MAX_PIXEL_STRIDE: i64 = crate::perception::PerceptionConfig::MAX_PIXEL_STRIDE as i64;

/// `--pixel-stride`, for the commands that perceive.
#[derive(Debug, Clone, Copy, Args)]
pub struct PixelStrideArg {
    /// Perceive every N-th pixel of every N-th row of the camera image (1: every pixel).
    /// The point counts and the pixel radius keep their meaning at full resolution; the
    /// world model integrates every pixel either way.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=MAX_PIXEL_STRIDE))]
    pub pixel_stride: u32,
}

impl PixelStrideArg {
    /// The stride, as the engine takes it.
    pub fn get(self) -> usize {
        self.pixel_stride as usize
    }
}

pub use super::online_args::{
    BusArgs, ObservationArgs, ObserveArgs, PlanArgs, ReportArgs, ResetArgs, StatusArgs, WatchArgs, Wire,
    WorldArgs,
};
pub use super::sim_args::{DemoArgs, SimStudyArgs};

/// Rummage: plan which objects a robot should move so that its camera sees what they hide.
#[derive(Debug, Parser)]
#[command(name = "rummage", version, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
    /// How the online commands reach the daemon.
    #[command(flatten)]
    pub bus: BusArgs,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Explore seeded grid worlds (paper Sections III-IV) and summarise each object count.
    ///
    /// Each placement is explored until every cell is known, no move is left, or (fixed,
    /// greedy) no sequence reveals anything. Placements are drawn from --seed, so every
    /// planner sees the same ones. Example:
    ///
    ///   rummage grid-study --rows 3 --cols 4 --objects 2-10 --placements 50 --horizon 2 --json
    #[command(name = "grid-study")]
    GridStudy(GridStudyArgs),
    /// Find the support and the objects on it in one cloud file (PCD or PLY).
    ///
    /// Positions are in the support frame: z along the support normal (up), y along the
    /// camera's view projected on the support, x = y × z, origin under the camera. Example:
    ///
    ///   rummage perceive scene.pcd --max-range 1.1 --json
    Perceive(PerceiveArgs),
    /// Build the world model (free, occupied, unknown voxels) from one or more clouds.
    ///
    /// The model lives in the support frame of the first cloud (z up), over the workspace
    /// the first cloud shows. Later clouds fuse in by their camera poses. Example:
    ///
    ///   rummage map scene.pcd --resolution 0.01 --export-octomap scene.bt --json
    Map(MapArgs),
    /// Plan the moves that reveal the most hidden space, from one cloud file.
    ///
    /// Perceives the cloud, maps it, samples target poses in the hidden space and runs the
    /// adaptive-horizon search. Poses are in the support frame; object ids are those
    /// `rummage perceive` reports for the same cloud. Example:
    ///
    ///   rummage plan-offline scene.pcd --target-size 0.04,0.04,0.1 --json
    #[command(name = "plan-offline")]
    PlanOffline(PlanOfflineArgs),
    /// Send a cloud file to the daemon as the scene's next observation.
    ///
    /// Waits for the daemon's event saying it was integrated (or why not). Example:
    ///
    ///   rummage --connect tcp/127.0.0.1:7447 observe --scene fridge shelf.pcd
    Observe(ObserveArgs),
    /// Ask the daemon for the scene's next moves.
    ///
    /// Example (observe and plan in one round trip):
    ///
    ///   rummage plan --scene fridge --target-size 0.04,0.04,0.1 --observe shelf.pcd --json
    Plan(PlanArgs),
    /// Print what the daemon holds of a scene: voxels, objects, the latest plan.
    World(WorldArgs),
    /// Tell the daemon which planned actions succeeded, and what a person moved.
    ///
    /// Example: rummage report --scene fridge --iteration 3 --succeeded 0 --failed 1
    Report(ReportArgs),
    /// Print a scene's events (or every scene's) as they happen.
    Watch(WatchArgs),
    /// List the daemons on the bus, their scenes and request counts.
    Status(StatusArgs),
    /// Make the daemon forget a scene.
    Reset(ResetArgs),
    /// Watch a simulated robot search a cluttered shelf through the real daemon over Zenoh.
    ///
    /// Starts an embedded daemon (loopback, multicast off, a temporary state directory)
    /// unless --connect names one, draws a shelf whose target starts hidden, and loops
    /// observe -> plan -> execute -> report until the target is in view. Example:
    ///
    ///   rummage demo --seed 3 --objects 8 --pictures demo-run
    Demo(DemoArgs),
    /// Compare planners on seeded simulated shelves (in process, no Zenoh).
    ///
    /// Example: rummage sim-study --scenes 50 --objects 4-8 --planner adaptive,greedy,random --json
    #[command(name = "sim-study")]
    SimStudy(SimStudyArgs),
}

/// `rummage plan-offline`.
#[derive(Debug, Args)]
pub struct PlanOfflineArgs {
    /// The cloud (.pcd or .ply).
    pub file: PathBuf,
    /// The target's footprint and height, `x,y,z` metres.
    #[arg(long, value_parser = parse_size, allow_hyphen_values = true)]
    pub target_size: [f32; 3],
    /// The target's colour `r,g,b` (0-255), if known: a cluster of that colour is the target.
    #[arg(long, value_parser = parse_colour)]
    pub target_colour: Option<[u8; 3]>,
    /// H0: the horizon the search starts from.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..=8))]
    pub horizon: u16,
    /// The largest horizon the search grows to.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u16).range(1..=8))]
    pub max_horizon: u16,
    /// How the moves are chosen: `belief` (the fewest expected actions until the target is
    /// seen) or `adaptive` (the paper's Algorithm 1).
    #[arg(long, value_parser = parse_strategy, default_value = "belief")]
    pub strategy: rummage_schemas::plan::PlanStrategy,
    /// The belief planner's prior of unseen objects, per metre of a line of sight across
    /// hidden floor (0: every target sample counts alike). Absent: learnt from what the
    /// scene has revealed (0 until an object the first cloud did not show comes into view).
    #[arg(long, value_parser = parse_hidden_density)]
    pub hidden_density: Option<f32>,
    /// Target poses sampled in the hidden space (k_t).
    #[arg(long, default_value_t = 20_000, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub target_samples: u32,
    /// Destinations sampled per movable object (k_v).
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub placement_samples: u32,
    /// Seed of the samples.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// `auto` or a box, as for `rummage perceive`.
    #[arg(long, default_value = "auto", value_parser = parse_workspace, allow_hyphen_values = true)]
    pub workspace: WorkspaceArg,
    /// Range limit of `--workspace auto`, metres.
    #[arg(long, default_value_t = 1.5)]
    pub max_range: f32,
    /// Voxel edge of the world model, metres.
    #[arg(long, default_value_t = 0.01)]
    pub resolution: f32,
    #[command(flatten)]
    pub stride: PixelStrideArg,
    /// Run N times and report the median time of each stage.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub repeat: u32,
    /// Draw a top view: free and unknown space, objects, target samples (green: revealed by
    /// the plan), and the moves as numbered arrows, as PNG.
    #[arg(long, value_name = "OUT.png")]
    pub picture: Option<std::path::PathBuf>,
    /// Write the scene as the daemon's Foxglove view shows it (cloud, world, objects,
    /// samples, plan, status, transforms under /rummage/plan-offline/) to an MCAP file
    /// (overwritten), for the Foxglove app (docs/foxglove.md).
    #[arg(long, value_name = "OUT.mcap")]
    pub record: Option<std::path::PathBuf>,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
}

pub(crate) fn parse_size(text: &str) -> Result<[f32; 3], String> {
    let v = parse_numbers::<3>(text, "a target size")?;
    if v.iter().any(|x| *x <= 0.0 || *x > 1.0) {
        return Err("target sizes must be between 0 and 1 m".into());
    }
    Ok(v)
}

pub(crate) fn parse_colour(text: &str) -> Result<[u8; 3], String> {
    let v = parse_numbers::<3>(text, "a colour")?;
    if v.iter().any(|x| !(0.0..=255.0).contains(x)) {
        return Err("colour channels are 0-255".into());
    }
    Ok(v.map(|x| x as u8))
}

/// `rummage map`.
#[derive(Debug, Args)]
pub struct MapArgs {
    /// The clouds (.pcd or .ply), integrated in order.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Voxel edge, metres.
    #[arg(long, default_value_t = 0.01)]
    pub resolution: f32,
    /// `auto` (points within --max-range of the first camera) or a box
    /// `xmin,ymin,zmin,xmax,ymax,zmax` (camera frame, or world frame with --camera-pose).
    #[arg(long, default_value = "auto", value_parser = parse_workspace, allow_hyphen_values = true)]
    pub workspace: WorkspaceArg,
    /// Range limit of `--workspace auto`, metres.
    #[arg(long, default_value_t = 1.5)]
    pub max_range: f32,
    /// One pose `x,y,z,qx,qy,qz,qw` per file, in a common world frame (identity if none).
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true)]
    pub camera_pose: Vec<PoseArg>,
    /// Stamp the objects perceived in the first cloud as occupied boxes.
    #[arg(long)]
    pub stamp_objects: bool,
    /// Clouds with more points are refused.
    #[arg(long, default_value_t = 5_000_000)]
    pub max_points: usize,
    /// Integrate N times (each into a fresh model) and report the median time.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub repeat: u32,
    /// Write the model as an OctoMap binary tree (.bt).
    #[arg(long, value_name = "OUT.bt")]
    pub export_octomap: Option<PathBuf>,
    /// Write the known voxel centres with a `state` field (1 free, 2 occupied) as PCD.
    #[arg(long, value_name = "OUT.pcd")]
    pub export_pcd: Option<PathBuf>,
    /// Write the model's snapshot (bincode), which `rummaged` and tests restore.
    #[arg(long, value_name = "OUT.bin")]
    pub export_snapshot: Option<PathBuf>,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Planners to compare.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PlannerKind {
    /// Algorithm 1: grow the horizon from --horizon while nothing is revealed.
    Adaptive,
    /// The best sequence within --horizon, never grown; stops at zero gain.
    Fixed,
    /// A uniformly random valid sequence of --horizon actions (seeded).
    Random,
    /// Fixed with a horizon of 1.
    Greedy,
    /// Expectimax over every placement of the hidden objects that agrees with what was
    /// seen (the object count is known): the fewest expected actions to explore.
    Belief,
    /// The omniscient lower bound, for measuring: knows the placement and finds the
    /// fewest moves that make every cell known (`unsolvable` where none do).
    Oracle,
}

/// `rummage grid-study`.
#[derive(Debug, Args)]
pub struct GridStudyArgs {
    /// Grid rows (row 0 is nearest the camera); rows x cols at most 64.
    #[arg(long, default_value_t = 3)]
    pub rows: usize,
    /// Grid columns.
    #[arg(long, default_value_t = 4)]
    pub cols: usize,
    /// Object counts: `N` or an inclusive range `A-B`.
    #[arg(long, default_value = "2-10", value_parser = parse_objects, conflicts_with = "placements_file")]
    pub objects: ObjectCounts,
    /// Random placements per object count.
    #[arg(long, default_value_t = 50, conflicts_with = "placements_file")]
    pub placements: usize,
    /// A JSON array of placements, each an array of 0-based row-major cell indices.
    #[arg(long, value_name = "FILE")]
    pub placements_file: Option<PathBuf>,
    /// H0 for adaptive, H for fixed and random (greedy always uses 1).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u16).range(1..=16))]
    pub horizon: u16,
    /// Largest horizon the adaptive planner may grow to (default: known objects + 1).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=64))]
    pub max_horizon: Option<u16>,
    /// The planners, comma-separated, each over the same placements. With `oracle` among
    /// them, every other planner's line reports `versus_oracle`.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "adaptive")]
    pub planner: Vec<PlannerKind>,
    /// Seed of every random choice (placements, random planner).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Actions an exploration may execute before it gives up (`action_cap`).
    #[arg(long, default_value_t = 200)]
    pub max_actions: usize,
    /// Beliefs one search may expand before it settles for the best sequence found.
    #[arg(long, default_value_t = 5_000_000)]
    pub max_expansions: u64,
    /// One JSON line per object count (and per placement with --per-placement).
    #[arg(long)]
    pub json: bool,
    /// With --json: one line per exploration before each summary line.
    #[arg(long, requires = "json")]
    pub per_placement: bool,
    /// Write figures (SVG and PNG) into DIR.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// Run exactly the paper's setups (Figs. 2-5) instead; figures go to --plot
    /// (default `paper-figures/`).
    #[arg(long)]
    pub paper_figures: bool,
}

/// Object counts from `--objects`, in increasing order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ObjectCounts(pub Vec<usize>);

/// `rummage perceive`.
#[derive(Debug, Args)]
pub struct PerceiveArgs {
    /// The cloud: a .pcd (ascii, binary, binary_compressed) or .ply file.
    pub file: PathBuf,
    /// `auto` (points within --max-range of the camera) or a box
    /// `xmin,ymin,zmin,xmax,ymax,zmax` in metres, in the camera frame (or the world frame
    /// with --camera-pose).
    #[arg(long, default_value = "auto", value_parser = parse_workspace, allow_hyphen_values = true)]
    pub workspace: WorkspaceArg,
    /// Range limit of `--workspace auto`, metres.
    #[arg(long, default_value_t = 1.5)]
    pub max_range: f32,
    /// The camera's pose in the world, `x,y,z,qx,qy,qz,qw`; "up" is then the world's +z.
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true)]
    pub camera_pose: Option<PoseArg>,
    /// Clouds with more points are refused.
    #[arg(long, default_value_t = 5_000_000)]
    pub max_points: usize,
    /// Seed of the plane search.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Largest gap between two points of one object, metres.
    #[arg(long, default_value_t = 0.02)]
    pub cluster_tolerance: f32,
    /// Fewest points in an object.
    #[arg(long, default_value_t = 500)]
    pub min_cluster_points: usize,
    /// Pixel radius searched for neighbours in an organized cloud (at full resolution).
    #[arg(long, default_value_t = 2)]
    pub pixel_radius: usize,
    #[command(flatten)]
    pub stride: PixelStrideArg,
    /// Voxel edge of the downsampled object points, metres.
    #[arg(long, default_value_t = 0.01)]
    pub voxel: f32,
    /// Run perception N times and report the median time of each stage.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub repeat: u32,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Draw the camera image with the object boxes beside a top view, as PNG.
    #[arg(long, value_name = "OUT.png")]
    pub picture: Option<PathBuf>,
}

/// `--workspace`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WorkspaceArg {
    /// Within --max-range.
    Auto,
    /// A box: min then max corner.
    Box([f32; 6]),
}

/// `--camera-pose`: translation then quaternion (x, y, z, w).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseArg(pub [f32; 7]);

fn parse_numbers<const N: usize>(text: &str, what: &str) -> Result<[f32; N], String> {
    let values: Vec<f32> = text
        .split(',')
        .map(|s| {
            s.trim()
                .parse::<f32>()
                .map_err(|_| format!("`{s}` is not a number"))
        })
        .collect::<Result<_, _>>()?;
    let values: [f32; N] = values
        .try_into()
        .map_err(|v: Vec<f32>| format!("{what} needs {N} comma-separated numbers, got {}", v.len()))?;
    if values.iter().any(|v| !v.is_finite()) {
        return Err(format!("{what} must be finite"));
    }
    Ok(values)
}

pub(crate) fn parse_workspace(text: &str) -> Result<WorkspaceArg, String> {
    if text.eq_ignore_ascii_case("auto") {
        return Ok(WorkspaceArg::Auto);
    }
    let b = parse_numbers::<6>(text, "a workspace box")?;
    if b[0] >= b[3] || b[1] >= b[4] || b[2] >= b[5] {
        return Err("a workspace box needs xmin < xmax, ymin < ymax and zmin < zmax".into());
    }
    Ok(WorkspaceArg::Box(b))
}

pub(crate) fn parse_pose(text: &str) -> Result<PoseArg, String> {
    let p = parse_numbers::<7>(text, "a camera pose")?;
    let norm = (p[3] * p[3] + p[4] * p[4] + p[5] * p[5] + p[6] * p[6]).sqrt();
    if (norm - 1.0).abs() > 1e-3 {
        return Err(format!(
            "the quaternion of a camera pose must have unit length (it has {norm:.4})"
        ));
    }
    Ok(PoseArg(p))
}

/// A prior of unseen objects per metre: a number in 0..=1000.
pub(crate) fn parse_hidden_density(text: &str) -> Result<f32, String> {
    let max = crate::wire::MAX_HIDDEN_DENSITY_PER_M;
    text.parse::<f32>()
        .ok()
        .filter(|d| (0.0..=max).contains(d))
        .ok_or_else(|| format!("`{text}` is not a density in 0..={max} per metre"))
}

/// `adaptive` or `belief`.
pub(crate) fn parse_strategy(text: &str) -> Result<rummage_schemas::plan::PlanStrategy, String> {
    use rummage_schemas::plan::PlanStrategy;
    [PlanStrategy::Adaptive, PlanStrategy::Belief]
        .into_iter()
        .find(|s| s.as_str() == text)
        .ok_or_else(|| format!("`{text}` is not a strategy (adaptive, belief)"))
}

pub(crate) fn parse_objects(text: &str) -> Result<ObjectCounts, String> {
    let number = |s: &str| {
        s.trim()
            .parse::<usize>()
            .map_err(|_| format!("`{s}` is not a whole number of objects"))
    };
    match text.split_once('-') {
        None => Ok(ObjectCounts(vec![number(text)?])),
        Some((a, b)) => {
            let (a, b) = (number(a)?, number(b)?);
            if a > b {
                return Err(format!("the range {a}-{b} is empty"));
            }
            Ok(ObjectCounts((a..=b).collect()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objects_parse_as_numbers_and_ranges() {
        assert_eq!(parse_objects("5").unwrap().0, vec![5]);
        assert_eq!(parse_objects("2-4").unwrap().0, vec![2, 3, 4]);
        assert!(parse_objects("4-2").is_err());
        assert!(parse_objects("x").is_err());
        assert!(parse_objects("-3").is_err());
    }

    #[test]
    fn cli_is_well_formed() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
