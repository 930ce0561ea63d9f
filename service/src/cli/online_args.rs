//! The arguments of the commands that talk to a running `rummaged`.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use super::args::{PoseArg, WorkspaceArg, parse_colour, parse_pose, parse_size, parse_workspace};

/// How to reach the daemon (every online command).
#[derive(Debug, Clone, Args)]
pub struct BusArgs {
    /// A daemon's (or router's) endpoint, e.g. tcp/127.0.0.1:7447 (repeatable); none:
    /// find daemons by multicast scouting.
    #[arg(long, global = true, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// Longest wait for a reply, milliseconds (a plan's deadline is added).
    #[arg(long, global = true, default_value_t = 10_000)]
    pub timeout_ms: u64,
    /// The encoding requests are sent in.
    #[arg(long, global = true, value_enum, default_value_t = Wire::Bincode)]
    pub wire: Wire,
    /// The user for Zenoh's user-password authentication (the password comes from the
    /// RUMMAGE_PASSWORD environment variable, never the command line).
    #[arg(long, global = true, value_name = "USER")]
    pub user: Option<String>,
}

/// A wire encoding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Wire {
    /// bincode 2 (the native Rust path).
    Bincode,
    /// JSON.
    Json,
}

/// What every scene command names.
#[derive(Debug, Clone, Args)]
pub struct SceneArg {
    /// The scene (one robot's shelf): 1-64 characters of A-Z a-z 0-9 _ . -
    #[arg(long)]
    pub scene: String,
}

/// An observation from a file.
#[derive(Debug, Clone, Args)]
pub struct ObservationArgs {
    /// The camera's pose in a world frame with +z up, `x,y,z,qx,qy,qz,qw`; none: a fixed
    /// camera whose -y is up.
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true)]
    pub camera_pose: Option<PoseArg>,
    /// `auto` (everything within 1.5 m) or a box `xmin,ymin,zmin,xmax,ymax,zmax` (camera
    /// frame, or world frame with --camera-pose).
    #[arg(long, default_value = "auto", value_parser = parse_workspace, allow_hyphen_values = true)]
    pub workspace: WorkspaceArg,
    /// The observation's sequence number [default: milliseconds since the Unix epoch, so
    /// that successive runs increase].
    #[arg(long)]
    pub sequence: Option<u64>,
}

/// `rummage observe`.
#[derive(Debug, Clone, Args)]
pub struct ObserveArgs {
    /// The scene.
    #[command(flatten)]
    pub scene: SceneArg,
    /// The cloud (.pcd or .ply).
    pub file: PathBuf,
    /// How the cloud was taken.
    #[command(flatten)]
    pub observation: ObservationArgs,
    /// Do not wait for the daemon's `observation_integrated` (or error) event.
    #[arg(long)]
    pub no_wait: bool,
    /// Print the event as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `rummage plan`.
#[derive(Debug, Clone, Args)]
pub struct PlanArgs {
    /// The scene.
    #[command(flatten)]
    pub scene: SceneArg,
    /// The target's footprint and height, `x,y,z` metres.
    #[arg(long, value_parser = parse_size, allow_hyphen_values = true)]
    pub target_size: [f32; 3],
    /// The target's colour `r,g,b`, if known.
    #[arg(long, value_parser = parse_colour)]
    pub target_colour: Option<[u8; 3]>,
    /// H0: the first horizon tried.
    #[arg(long, default_value_t = 1)]
    pub horizon: u8,
    /// The largest horizon the search grows to.
    #[arg(long, default_value_t = 3)]
    pub max_horizon: u8,
    /// How the moves are chosen: `belief` (the fewest expected actions until the target is
    /// seen) or `adaptive` (the paper's Algorithm 1).
    #[arg(long, value_parser = super::args::parse_strategy, default_value = "belief")]
    pub strategy: rummage_schemas::plan::PlanStrategy,
    /// The belief planner's prior of unseen objects, per metre of a line of sight across
    /// hidden floor (0: every target sample counts alike). Absent: learnt from what the
    /// scene has revealed (0 until an object the first cloud did not show comes into view).
    #[arg(long, value_parser = super::args::parse_hidden_density)]
    pub hidden_density: Option<f32>,
    /// Target poses sampled (k_t).
    #[arg(long, default_value_t = 20_000)]
    pub target_samples: u32,
    /// Destinations per movable object (k_v).
    #[arg(long, default_value_t = 50)]
    pub placement_samples: u32,
    /// Seed of the samples.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The plan is due within this, milliseconds.
    #[arg(long, default_value_t = 10_000)]
    pub deadline_ms: u32,
    /// The plan must include observation N (waits for it, bounded).
    #[arg(long, value_name = "N")]
    pub after: Option<u64>,
    /// Observe this cloud first, in the same round trip.
    #[arg(long, value_name = "FILE")]
    pub observe: Option<PathBuf>,
    /// How the --observe cloud was taken.
    #[command(flatten)]
    pub observation: ObservationArgs,
    /// Print the reply as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `rummage world`.
#[derive(Debug, Clone, Args)]
pub struct WorldArgs {
    /// The scene.
    #[command(flatten)]
    pub scene: SceneArg,
    /// Write the world model snapshot (bincode) here.
    #[arg(long, value_name = "FILE")]
    pub snapshot: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `rummage report`.
#[derive(Debug, Clone, Args)]
pub struct ReportArgs {
    /// The scene.
    #[command(flatten)]
    pub scene: SceneArg,
    /// The plan's iteration (the plan reply's `iteration`).
    #[arg(long)]
    pub iteration: u64,
    /// Indices of the plan's actions that succeeded, e.g. `0,1`.
    #[arg(long, value_delimiter = ',')]
    pub succeeded: Vec<u32>,
    /// Indices of the plan's actions that failed.
    #[arg(long, value_delimiter = ',')]
    pub failed: Vec<u32>,
    /// An object a person moved, `ID:x,y,yaw` (support frame; repeatable).
    #[arg(long, value_parser = parse_manual, allow_hyphen_values = true)]
    pub moved: Vec<(u32, [f32; 3])>,
}

fn parse_manual(text: &str) -> Result<(u32, [f32; 3]), String> {
    let (id, pose) = text
        .split_once(':')
        .ok_or_else(|| format!("{text:?} is not ID:x,y,yaw"))?;
    let id = id
        .trim()
        .parse()
        .map_err(|_| format!("{id:?} is not an object id"))?;
    let v: Vec<f32> = pose
        .split(',')
        .map(|p| p.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{pose:?} is not x,y,yaw"))?;
    match v.as_slice() {
        [x, y, yaw] if v.iter().all(|f| f.is_finite()) => Ok((id, [*x, *y, *yaw])),
        _ => Err(format!("{pose:?} is not three finite numbers x,y,yaw")),
    }
}

/// `rummage watch`.
#[derive(Debug, Clone, Args)]
pub struct WatchArgs {
    /// The scene; none: every scene.
    #[arg(long)]
    pub scene: Option<String>,
    /// Stop after this many events.
    #[arg(long)]
    pub count: Option<u64>,
    /// One JSON object per line.
    #[arg(long)]
    pub json: bool,
}

/// `rummage status`.
#[derive(Debug, Clone, Args)]
pub struct StatusArgs {
    /// Print the statuses as a JSON array.
    #[arg(long)]
    pub json: bool,
}

/// `rummage reset`.
#[derive(Debug, Clone, Args)]
pub struct ResetArgs {
    /// The scene.
    #[command(flatten)]
    pub scene: SceneArg,
}
