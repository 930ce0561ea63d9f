//! Which points the camera sees, given what the model knows is occupied: a depth buffer
//! rendered once per view from the occupied voxels, so each query is one projection and one
//! lookup (not a ray through the model).

use super::bricks::BRICK;
use super::model::WorldModel;
use super::state::VoxelState;
use crate::math::{Isometry3, Point3};
use crate::perception::Intrinsics;

/// The nearest occupied depth per pixel of one view.
#[derive(Debug, Clone, PartialEq)]
pub struct VisibilityMap {
    intrinsics: Intrinsics,
    /// `camera_from_model` as a matrix and a translation (cheaper per point).
    rotation: nalgebra::Matrix3<f32>,
    translation: crate::math::Vector3,
    nearest: Vec<f32>,
}

impl VisibilityMap {
    /// Renders the occupied voxels of `model` seen from `model_from_camera`. Cost: one
    /// splat per occupied voxel (a few pixels each).
    pub fn new(model: &WorldModel, model_from_camera: &Isometry3, intrinsics: &Intrinsics) -> Self {
        let camera_from_model = model_from_camera.inverse();
        let (w, h) = (intrinsics.width, intrinsics.height);
        let mut nearest = vec![f32::INFINITY; w * h];
        let res = model.resolution();
        let half_diagonal = 0.87 * res;
        let dims = model.dims();
        let mut splat = |v: [u32; 3]| {
            let p = camera_from_model * model.center(v);
            if p.z <= half_diagonal {
                return;
            }
            let (u, vv) = (
                intrinsics.fx * p.x / p.z + intrinsics.cx,
                intrinsics.fy * p.y / p.z + intrinsics.cy,
            );
            let r = (half_diagonal * intrinsics.fx / p.z).ceil().max(1.0);
            let z = p.z - half_diagonal;
            let (u0, u1) = (
                (u - r).floor().max(0.0) as usize,
                ((u + r).ceil().max(0.0) as usize).min(w),
            );
            let (v0, v1) = (
                (vv - r).floor().max(0.0) as usize,
                ((vv + r).ceil().max(0.0) as usize).min(h),
            );
            for y in v0..v1 {
                for x in u0..u1 {
                    let d = &mut nearest[y * w + x];
                    if z < *d {
                        *d = z;
                    }
                }
            }
        };
        let brick_dims = [dims[0] / BRICK, dims[1] / BRICK, dims[2] / BRICK];
        for bz in 0..brick_dims[2] {
            for by in 0..brick_dims[1] {
                for bx in 0..brick_dims[0] {
                    let slot = model.grid.slot_index([bx, by, bz]);
                    if let Some(VoxelState::Unknown | VoxelState::Free) = model.grid.uniform(slot) {
                        continue;
                    }
                    for z in 0..BRICK {
                        for y in 0..BRICK {
                            for x in 0..BRICK {
                                let v = [bx * BRICK + x, by * BRICK + y, bz * BRICK + z];
                                if model.state(v) == VoxelState::Occupied {
                                    splat(v);
                                }
                            }
                        }
                    }
                }
            }
        }
        Self {
            intrinsics: *intrinsics,
            rotation: camera_from_model.rotation.to_rotation_matrix().into_inner(),
            translation: camera_from_model.translation.vector,
            nearest,
        }
    }

    /// Whether the camera sees `point_in_model`: inside the image and nearer than every
    /// occupied voxel on its pixel.
    pub fn visible(&self, point_in_model: &Point3) -> bool {
        let p = Point3::from(self.rotation * point_in_model.coords + self.translation);
        let Some((u, v)) = self.intrinsics.project(&p) else {
            return false;
        };
        // Nearest pixel (the bounds test keeps the sums non-negative for the cast).
        let (u, v) = (u + 0.5, v + 0.5);
        if !(u >= 0.0 && v >= 0.0 && u < self.intrinsics.width as f32 && v < self.intrinsics.height as f32) {
            return false;
        }
        p.z < self.nearest[v as usize * self.intrinsics.width + u as usize]
    }
}
