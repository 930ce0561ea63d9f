//! One observation: the camera cloud with what is known of the camera, the limits every
//! observation is held to, and what integrating it did.

use std::time::Duration;

use crate::math::Isometry3;
use crate::perception::{Intrinsics, RawCloud, Workspace};

/// How an observation's sequence number must follow the scene's latest.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum SequenceRule {
    /// After the latest: an older or repeated observation is refused.
    #[default]
    After,
    /// Any number: its source started its sequence over (a robot restarted, or its clock
    /// stepped back), and the scene's ordering goes on from this one. The caller decides
    /// when that is sound.
    StartOver,
}

/// A cloud from the scene's camera.
#[derive(Debug, Clone)]
pub struct Observation<'a> {
    /// Increases per scene.
    pub sequence: u64,
    /// How `sequence` must follow the scene's latest.
    pub sequence_rule: SequenceRule,
    /// The points, camera frame (x right, y down, z forward).
    pub cloud: RawCloud<'a>,
    /// The camera in a world frame whose +z is up; `None`: a fixed camera whose "up" is its
    /// -y.
    pub world_from_camera: Option<Isometry3>,
    /// The camera's pinhole; `None`: estimated from an organized cloud, else a Kinect's.
    pub intrinsics: Option<Intrinsics>,
    /// What of the cloud to keep (`None`: every point within the limits' range).
    pub workspace: Option<Workspace>,
}

/// What every observation of a scene is held to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObservationLimits {
    /// Most points in one cloud.
    pub max_points: usize,
    /// World model voxel edge, metres.
    pub resolution: f32,
    /// Margin of the model bounds around the first cloud's workspace, metres.
    pub margin: f32,
    /// Range of the automatic workspace, metres.
    pub max_range: f32,
    /// A later cloud from the same camera integrates only the tiles whose depth changed
    /// and those a reported move touched, and its perception refines the support and walls
    /// of the camera's last cloud where they still hold (true); false: every cloud in full,
    /// its planes searched by RANSAC.
    pub incremental: bool,
    /// Perception looks at every `pixel_stride`-th pixel of an organized cloud's every
    /// `pixel_stride`-th row ([`crate::perception::PerceptionConfig::pixel_stride`]; 1:
    /// every pixel). The world model integrates every pixel either way.
    pub pixel_stride: usize,
}

impl Default for ObservationLimits {
    /// 5 million points, 1 cm voxels, a 1 cm margin, 1.5 m of range, incremental, every
    /// pixel perceived.
    fn default() -> Self {
        Self {
            max_points: 5_000_000,
            resolution: 0.01,
            margin: 0.01,
            max_range: 1.5,
            incremental: true,
            pixel_stride: 1,
        }
    }
}

/// What an integrated observation did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Integrated {
    /// Its sequence number.
    pub sequence: u64,
    /// Objects perceived.
    pub objects: u32,
    /// Voxels changed.
    pub changed: u64,
    /// Decoding the cloud and perceiving it.
    pub perceive_time: Duration,
    /// Framing the cloud and integrating it into the world model.
    pub map_time: Duration,
    /// Whether perception refined the support and walls of the same camera's last cloud
    /// instead of searching them.
    pub planes_tracked: bool,
}
