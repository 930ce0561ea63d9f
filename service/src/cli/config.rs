//! Command-line arguments into engine configurations.

use nalgebra::{Quaternion, Translation3};

use super::args::{PerceiveArgs, PoseArg, WorkspaceArg};
use crate::math::{Isometry3, Point3, UnitQuaternion};
use crate::perception::{PerceptionConfig, Workspace};

impl PoseArg {
    /// The pose as `world_from_camera`.
    pub fn isometry(&self) -> Isometry3 {
        let p = self.0;
        let rotation = UnitQuaternion::from_quaternion(Quaternion::new(p[6], p[3], p[4], p[5]));
        Isometry3::from_parts(Translation3::new(p[0], p[1], p[2]), rotation)
    }
}

impl WorkspaceArg {
    /// The workspace, with `max_range` for `auto`.
    pub fn workspace(&self, max_range: f32) -> Workspace {
        match *self {
            WorkspaceArg::Auto => Workspace::Auto { max_range },
            WorkspaceArg::Box(b) => Workspace::Box {
                min: Point3::new(b[0], b[1], b[2]),
                max: Point3::new(b[3], b[4], b[5]),
            },
        }
    }
}

impl PerceiveArgs {
    /// The perception configuration these arguments ask for.
    pub fn config(&self) -> PerceptionConfig {
        let mut config = PerceptionConfig {
            max_points: self.max_points,
            workspace: self.workspace.workspace(self.max_range),
            world_from_camera: self.camera_pose.map(|p| p.isometry()),
            cluster_tolerance: self.cluster_tolerance,
            min_cluster_points: self.min_cluster_points,
            pixel_radius: self.pixel_radius,
            pixel_stride: self.stride.get(),
            voxel: self.voxel,
            ..PerceptionConfig::default()
        };
        config.plane.seed = self.seed;
        config
    }
}
