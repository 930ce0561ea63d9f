//! Step 1: keep the points inside the workspace.

use super::passes::positions_of;

use super::cloud::CameraCloud;
use super::config::Workspace;
use super::error::PerceptionError;
use crate::math::Isometry3;

/// Indices of the valid points inside `workspace`, in order (tested in parallel).
pub fn crop(
    cloud: &CameraCloud,
    workspace: &Workspace,
    world_from_camera: Option<&Isometry3>,
) -> Result<Vec<u32>, PerceptionError> {
    let kept: Vec<u32> = match *workspace {
        Workspace::Auto { max_range } => {
            let r2 = max_range * max_range;
            positions_of(&cloud.points, |p| {
                p.x.is_finite() && p.coords.norm_squared() <= r2
            })
        }
        Workspace::Box { min, max } => {
            if (0..3).any(|k| min[k] >= max[k]) {
                return Err(PerceptionError::BadWorkspace {
                    min: min.coords.into(),
                    max: max.coords.into(),
                });
            }
            let pose = world_from_camera.copied().unwrap_or_else(Isometry3::identity);
            // The rotation as a matrix, once: a quaternion applied per point costs more.
            let (rotation, translation) = (pose.rotation.to_rotation_matrix(), pose.translation.vector);
            positions_of(&cloud.points, |p| {
                if !p.x.is_finite() {
                    return false;
                }
                let q = rotation * p + translation;
                // The six bounds tested with no branch between them.
                (q.x >= min.x)
                    & (q.x <= max.x)
                    & (q.y >= min.y)
                    & (q.y <= max.y)
                    & (q.z >= min.z)
                    & (q.z <= max.z)
            })
        }
    };
    if kept.is_empty() {
        return Err(PerceptionError::EmptyWorkspace { valid: cloud.valid });
    }
    Ok(kept)
}
