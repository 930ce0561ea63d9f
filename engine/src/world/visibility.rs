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
        Self::with_filter(model, model_from_camera, intrinsics, |_| true)
    }

    /// [`VisibilityMap::new`] over the occupied voxels whose centres pass `keep` only (the
    /// planner leaves out the objects it may move, and the support itself).
    pub fn with_filter(
        model: &WorldModel,
        model_from_camera: &Isometry3,
        intrinsics: &Intrinsics,
        keep: impl Fn(&Point3) -> bool,
    ) -> Self {
        let camera_from_model = model_from_camera.inverse();
        let rotation = camera_from_model.rotation.to_rotation_matrix().into_inner();
        let translation = camera_from_model.translation.vector;
        let (w, h) = (intrinsics.width, intrinsics.height);
        let mut nearest = vec![f32::INFINITY; w * h];
        let res = model.resolution();
        let half_diagonal = 0.87 * res;
        let mut splat = |c: Point3| {
            if !keep(&c) {
                return;
            }
            let p = rotation * c.coords + translation;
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
            if u0 >= u1 {
                return;
            }
            for y in v0..v1 {
                // A row at a time, with no branch: the compiler keeps the lanes side by side
                // (the nearest depths are never NaN).
                for d in &mut nearest[y * w + u0..y * w + u1] {
                    *d = if z < *d { z } else { *d };
                }
            }
        };
        let dims = model.dims();
        let brick_dims = [dims[0] / BRICK, dims[1] / BRICK, dims[2] / BRICK];
        for bz in 0..brick_dims[2] {
            for by in 0..brick_dims[1] {
                for bx in 0..brick_dims[0] {
                    let slot = model.grid.slot_index([bx, by, bz]);
                    let base = [bx * BRICK, by * BRICK, bz * BRICK];
                    match (model.grid.uniform(slot), model.grid.brick(slot)) {
                        (Some(VoxelState::Occupied), _) => {
                            for i in 0..BRICK * BRICK * BRICK {
                                let v = [
                                    base[0] + i % BRICK,
                                    base[1] + (i / BRICK) % BRICK,
                                    base[2] + i / (BRICK * BRICK),
                                ];
                                splat(model.center(v));
                            }
                        }
                        (None, Some(brick)) => {
                            // Occupied voxels have the high bit of their pair set.
                            for (word, &bits) in brick.iter().enumerate() {
                                let mut high = (bits >> 1) & 0x5555_5555_5555_5555;
                                while high != 0 {
                                    let bit = high.trailing_zeros();
                                    high &= high - 1;
                                    let i = (word as u32 * 64 + bit) / 2;
                                    let v = [
                                        base[0] + i % BRICK,
                                        base[1] + (i / BRICK) % BRICK,
                                        base[2] + i / (BRICK * BRICK),
                                    ];
                                    splat(model.center(v));
                                }
                            }
                        }
                        _ => {}
                    }
                }
            }
        }
        Self {
            intrinsics: *intrinsics,
            rotation,
            translation,
            nearest,
        }
    }

    /// [`VisibilityMap::visible`] for a point already in normalised image coordinates
    /// (x/z, y/z) at camera depth `z`.
    pub fn visible_normalised(&self, x: f32, y: f32, z: f32) -> bool {
        if z <= 1e-4 {
            return false;
        }
        let (u, v) = self.pixel_of(x, y);
        self.in_image(u, v) && self.nearer(u, v, z)
    }

    /// Whether every one of `points` (normalised image coordinates and camera depth) is
    /// [`Self::visible_normalised`], given their bounds (min and max x, min and max y, min
    /// depth). When the bounds lie inside the image in front of the camera, so does every
    /// point (the projection is monotonic in each coordinate for positive focal lengths),
    /// and each point takes only its lookup; the answer is the same.
    pub fn all_visible_normalised(&self, points: &[[f32; 3]], bounds: &[f32; 5]) -> bool {
        let k = &self.intrinsics;
        let inside = k.fx > 0.0 && k.fy > 0.0 && bounds[4] > 1e-4 && {
            let (u0, v0) = self.pixel_of(bounds[0], bounds[2]);
            let (u1, v1) = self.pixel_of(bounds[1], bounds[3]);
            // The lower bounds can only fall below the image, the upper only past it.
            u0 >= 0.0 && v0 >= 0.0 && u1 < k.width as f32 && v1 < k.height as f32
        };
        if !inside {
            return points.iter().all(|q| self.visible_normalised(q[0], q[1], q[2]));
        }
        points.iter().all(|&[x, y, z]| {
            let (u, v) = self.pixel_of(x, y);
            self.nearer(u, v, z)
        })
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
        self.in_image(u, v) && self.nearer(u, v, p.z)
    }

    /// Normalised image coordinates to pixel coordinates, rounded by the half pixel that
    /// [`pixel_index`]'s truncation makes the nearest pixel.
    fn pixel_of(&self, x: f32, y: f32) -> (f32, f32) {
        let k = &self.intrinsics;
        (k.fx * x + k.cx + 0.5, k.fy * y + k.cy + 0.5)
    }

    /// Whether pixel coordinates `u`, `v` (rounded) lie inside the image.
    fn in_image(&self, u: f32, v: f32) -> bool {
        u >= 0.0 && v >= 0.0 && u < self.intrinsics.width as f32 && v < self.intrinsics.height as f32
    }

    /// Whether depth `z` is nearer than every occupied voxel on the pixel at `u`, `v`
    /// (inside the image).
    fn nearer(&self, u: f32, v: f32, z: f32) -> bool {
        z < self.nearest[pixel_index(u, v, self.intrinsics.width)]
    }
}

/// The index of the pixel at `u`, `v` (both non-negative and inside an image `width` wide,
/// which its callers have checked) in row-major order. Converting through `u32` is one
/// instruction where a float's conversion to `usize` takes a branch, and gives the same
/// index for every coordinate an image holds.
#[inline]
pub(crate) fn pixel_index(u: f32, v: f32, width: usize) -> usize {
    v as u32 as usize * width + u as u32 as usize
}
