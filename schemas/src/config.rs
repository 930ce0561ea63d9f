//! The daemon's configuration file (TOML): every field has a default, so an empty file
//! (or none) is a working configuration. `deploy/rummaged.toml` lists them all.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// `rummaged`'s configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DaemonConfig {
    /// The daemon's id, in its liveliness token `rummage/@daemons/<id>` (default
    /// `rummaged`).
    pub id: String,
    /// The scenes this daemon owns, a glob over scene ids (`*`, `kitchen-*`; default `*`):
    /// it declares its key expressions only for those, so several daemons behind one
    /// Zenoh router split the scenes between them by key.
    pub scenes: String,
    /// Where scene state is kept; `None`: `$XDG_STATE_HOME/rummage` (or
    /// `~/.local/state/rummage`).
    pub state_dir: Option<PathBuf>,
    /// The Zenoh session.
    pub zenoh: ZenohConfig,
    /// Limits on what the daemon accepts.
    pub limits: LimitsConfig,
    /// The world model.
    pub world: WorldConfig,
    /// Scenes fed by ROS 2 `PointCloud2` topics (`[[ros2]]` tables), besides the bus's
    /// own observation puts.
    pub ros2: Vec<Ros2Feed>,
    /// What the daemon believes, for the Foxglove app: a live WebSocket, a recording, or
    /// both (default neither).
    pub foxglove: FoxgloveConfig,
}

/// The Foxglove view of every scene (the topics are in docs/foxglove.md).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FoxgloveConfig {
    /// Serve a Foxglove WebSocket (`foxglove.websocket.v1`) here, e.g. `127.0.0.1:8765`;
    /// `None`: no server.
    pub listen: Option<String>,
    /// Record the same channels to this MCAP file (overwritten); `None`: no recording.
    pub record: Option<PathBuf>,
}

/// One scene fed from a ROS 2 topic published through rmw_zenoh (or the
/// zenoh-bridge-ros2dds): each cloud is integrated with the camera pose fixed here.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ros2Feed {
    /// The scene the clouds go to.
    pub scene: String,
    /// The ROS domain id (default 0).
    #[serde(default)]
    pub domain: u32,
    /// The topic, e.g. `/camera/depth/points`.
    pub topic: String,
    /// `rmw_zenoh` (default) or `bridge`.
    #[serde(default)]
    pub key_style: crate::ros2::Ros2KeyStyle,
    /// The camera in a world frame whose +z is up; `None`: a fixed camera, up is its -y.
    #[serde(default)]
    pub world_from_camera: Option<crate::bus::Pose3>,
    /// The camera's intrinsics; `None`: estimated from an organized cloud.
    #[serde(default)]
    pub intrinsics: Option<crate::bus::CameraIntrinsics>,
    /// The workspace; `None`: everything within 1.5 m of the camera.
    #[serde(default)]
    pub workspace: Option<crate::bus::WorkspaceBox>,
}

/// The Zenoh session.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ZenohConfig {
    /// Zenoh's own JSON5 configuration file; the fields below override it.
    pub config_file: Option<PathBuf>,
    /// `peer` or `client` (default `peer`).
    pub mode: String,
    /// Endpoints to listen on, e.g. `tcp/0.0.0.0:7447` (default: Zenoh's).
    pub listen: Vec<String>,
    /// Endpoints to connect to, e.g. a router's `tcp/10.0.0.2:7447`.
    pub connect: Vec<String>,
    /// Multicast scouting (default on; turn off on shared networks and in tests).
    pub multicast: bool,
    /// Gossip scouting (default on).
    pub gossip: bool,
}

/// Limits on what the daemon accepts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LimitsConfig {
    /// Most points in one cloud (default 5,000,000).
    pub max_points: usize,
    /// Most scenes held at once (default 64).
    pub max_scenes: usize,
    /// Requests queued per scene before it answers `busy` (default 32).
    pub mailbox: usize,
    /// Longest a plan waits for the observation it names, milliseconds (default 5,000;
    /// never past the plan's own deadline).
    pub observation_wait_ms: u64,
    /// On shutdown, how long in-flight work may take before it is cancelled,
    /// milliseconds (default 5,000).
    pub shutdown_grace_ms: u64,
    /// After how long without observations an older sequence number is taken as its
    /// source starting over (a restarted robot, a clock stepped back), milliseconds
    /// (default 5,000); within it, an old number is refused.
    pub sequence_restart_ms: u64,
    /// Memory the clouds queued in all scenes may hold, MiB (default 1,024): a cloud past
    /// it is refused as `busy`.
    pub queued_mib: u64,
    /// Memory the clouds queued in one scene may hold, MiB (default 256).
    pub scene_queued_mib: u64,
}

/// The world model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorldConfig {
    /// Voxel edge, metres (default 0.01).
    pub resolution: f32,
    /// Margin around the first cloud's workspace, metres (default 0.01, as `rummage plan-offline`).
    pub margin: f32,
    /// Range of the automatic workspace when an observation gives none, metres (default
    /// 1.5).
    pub max_range: f32,
    /// Perception looks at every N-th pixel of every N-th row of an organized cloud, 1 to 8
    /// (default 1: every pixel). The world model integrates every pixel either way.
    pub pixel_stride: u32,
}

impl Default for DaemonConfig {
    fn default() -> Self {
        Self {
            id: "rummaged".into(),
            scenes: "*".into(),
            state_dir: None,
            zenoh: ZenohConfig::default(),
            limits: LimitsConfig::default(),
            world: WorldConfig::default(),
            ros2: Vec::new(),
            foxglove: FoxgloveConfig::default(),
        }
    }
}

impl Default for ZenohConfig {
    fn default() -> Self {
        Self {
            config_file: None,
            mode: "peer".into(),
            listen: Vec::new(),
            connect: Vec::new(),
            multicast: true,
            gossip: true,
        }
    }
}

impl Default for LimitsConfig {
    fn default() -> Self {
        Self {
            max_points: 5_000_000,
            max_scenes: 64,
            mailbox: 32,
            observation_wait_ms: 5_000,
            shutdown_grace_ms: 5_000,
            sequence_restart_ms: 5_000,
            queued_mib: 1_024,
            scene_queued_mib: 256,
        }
    }
}

impl Default for WorldConfig {
    fn default() -> Self {
        Self {
            resolution: 0.01,
            margin: 0.01,
            max_range: 1.5,
            pixel_stride: 1,
        }
    }
}
