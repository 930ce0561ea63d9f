//! An observation: one cloud from the shelf's camera, with what the daemon needs to place it.

use serde::{Deserialize, Serialize};

use crate::cloud::PointCloud2;

/// A rigid pose: translation and unit quaternion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Pose3 {
    /// Translation, metres.
    pub translation: [f64; 3],
    /// Rotation as a unit quaternion, x, y, z, w.
    pub rotation_xyzw: [f64; 4],
}

impl Pose3 {
    /// No translation, no rotation.
    pub fn identity() -> Self {
        Self {
            translation: [0.0; 3],
            rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
        }
    }
}

/// A pinhole camera, pixels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct CameraIntrinsics {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Focal length along x.
    pub fx: f32,
    /// Focal length along y.
    pub fy: f32,
    /// Principal point x.
    pub cx: f32,
    /// Principal point y.
    pub cy: f32,
}

/// An axis-aligned workspace box: in the world frame when the camera pose is given, else
/// in the camera frame (x right, y down, z forward).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct WorkspaceBox {
    /// Lower corner, metres.
    pub min: [f32; 3],
    /// Upper corner, metres.
    pub max: [f32; 3],
}

/// `rummage/<scene>/observation`: a cloud to integrate into the scene's world model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ObservationPut {
    /// [`crate::PROTOCOL_VERSION`].
    pub version: u16,
    /// The client's sequence number, increasing per scene; plans name it.
    pub sequence: u64,
    /// When the cloud was taken, nanoseconds since the Unix epoch.
    pub stamp_ns: u64,
    /// The cloud (x, y, z float32 in the camera frame, optional rgb), organized if the
    /// camera gives it so.
    pub cloud: PointCloud2,
    /// The camera in a world frame whose +z is up; `None`: a fixed camera, up is its -y.
    pub world_from_camera: Option<Pose3>,
    /// The camera's intrinsics; `None`: estimated from an organized cloud.
    pub intrinsics: Option<CameraIntrinsics>,
    /// The workspace; `None`: everything within 1.5 m of the camera.
    pub workspace: Option<WorkspaceBox>,
}
