//! What `rummage perceive` reports: the support and the objects on it, positions in the
//! support frame (z up along the support normal, y away from the camera, x = y × z).

use serde::{Deserialize, Serialize};

/// Point counts through the crop.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PointCounts {
    /// Points in the cloud.
    pub total: usize,
    /// The pixels counted below, and by the support's inliers: every `pixel_stride`-th
    /// pixel of every `pixel_stride`-th row; 1 for every pixel (always, for an unorganized
    /// cloud). The objects' points are counted at the camera's resolution either way.
    pub pixel_stride: u32,
    /// Finite points, of the pixels perceived.
    pub valid: usize,
    /// Finite points inside the workspace, of the pixels perceived.
    pub in_workspace: usize,
}

/// The support plane `normal · p + offset = 0` in the camera frame, normal towards the
/// camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SupportInfo {
    /// Unit normal, camera frame.
    pub normal: [f32; 3],
    /// Distance of the camera centre from the plane, metres.
    pub offset: f32,
    /// Points within the inlier threshold.
    pub inliers: usize,
}

/// One object as a box in the support frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ObjectInfo {
    /// Object id (left to right); plans name objects by it.
    pub id: u32,
    /// Box centre, metres.
    pub center: [f32; 3],
    /// Extent along the box's first axis (at `yaw`), its second axis, and height, metres.
    pub size: [f32; 3],
    /// Rotation about the support normal, radians.
    pub yaw: f32,
    /// Points of its cluster.
    pub points: usize,
    /// Whether the gripper can close around it (else it can only be pushed).
    pub graspable: bool,
    /// Whether it can be moved now (not partially occluded, clear front path).
    pub movable: bool,
    /// Ids of the objects in front of it in the image.
    pub occluded_by: Vec<u32>,
    /// Its box was extended backwards (only its front was seen).
    pub depth_extended: bool,
    /// Its box was extended down to the support (it rests on something hidden).
    pub extended_to_support: bool,
    /// Mean colour, when the cloud has colour.
    pub colour: Option<[u8; 3]>,
}

/// Per-stage times, milliseconds (medians over `--repeat` runs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PerceptionTimings {
    /// Decoding and cropping.
    pub crop: f64,
    /// Support plane, frame, object points and walls.
    pub plane: f64,
    /// Voxel grid.
    pub downsample: f64,
    /// Clustering.
    pub cluster: f64,
    /// Boxes and relations.
    pub boxes: f64,
    /// Everything.
    pub total: f64,
}

/// The report of `rummage perceive --json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PerceptionReport {
    /// Point counts.
    pub points: PointCounts,
    /// The support plane.
    pub support: SupportInfo,
    /// The camera centre in the support frame.
    pub camera_in_support: [f32; 3],
    /// The objects.
    pub objects: Vec<ObjectInfo>,
    /// Stage times.
    pub timings_ms: PerceptionTimings,
}
