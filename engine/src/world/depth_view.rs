//! A camera's view of the model for one projective integration: where a cube of voxels
//! falls in the depth image, how it stands against the depths there (all free, untouched,
//! or mixed), and what a voxel's own pixel says of it.

use super::depth_tiles::{DepthTiles, RowRuns};
use super::integrate::SensorModel;
use super::reference::{TileMask, TileSums};
use super::silhouettes::Silhouette;
use super::state::VoxelState;
use super::visibility::pixel_index;
use crate::math::{Isometry3, Point3, Vector3};
use crate::perception::Intrinsics;

/// The depth tiles' bounds over a pixel rectangle, as a view reads them.
pub(super) trait DepthBounds {
    /// Nearest and farthest depth and any hole over pixels `u0..=u1`, `v0..=v1`.
    fn over(&self, u0: usize, u1: usize, v0: usize, v1: usize) -> (f32, f32, bool);
}

impl DepthBounds for DepthTiles<'_> {
    fn over(&self, u0: usize, u1: usize, v0: usize, v1: usize) -> (f32, f32, bool) {
        DepthTiles::over(self, u0, u1, v0, v1)
    }
}

impl DepthBounds for RowRuns<'_> {
    fn over(&self, u0: usize, u1: usize, v0: usize, v1: usize) -> (f32, f32, bool) {
        self.over_pixels(u0, u1, v0, v1)
    }
}

/// Cubes and voxels nearer the camera plane than this, metres, are not projected.
const NEAR: f32 = 0.02;

/// How a cube of voxels stands against the depth image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Cube {
    /// Behind the camera, outside the image, behind the surface, or only NaN: untouched.
    Skip,
    /// Entirely in front of valid depths, inside the image: every voxel free.
    Free,
    /// Near the surface, a hole or the image edge: voxel by voxel.
    Mixed,
}

/// The camera, the depth image and its tiles, for one projective integration.
pub(super) struct View<'a, T> {
    k: &'a Intrinsics,
    /// `camera_from_model` as a matrix and a translation (a quaternion per point is slow).
    rotation: nalgebra::Matrix3<f32>,
    translation: Vector3,
    /// The cloud's points, camera frame (a point's z is its pixel's depth).
    points: &'a [Point3],
    tiles: T,
    sensor: &'a SensorModel,
    resolution: f32,
    /// Only the voxels whose image falls in these tiles (all, when `None`).
    only: Option<TileSums>,
}

/// The smaller of two finite values.
fn lesser(a: f32, b: f32) -> f32 {
    if b < a { b } else { a }
}

/// The larger of two finite values.
fn greater(a: f32, b: f32) -> f32 {
    if b > a { b } else { a }
}

impl<'a, T> View<'a, T> {
    /// The view of `points` (an organized cloud seen through `k`) from `camera_from_model`,
    /// its depth bounds read from `tiles`; with `only`, of the voxels whose image falls in
    /// its tiles.
    pub(super) fn new(
        k: &'a Intrinsics,
        camera_from_model: &Isometry3,
        points: &'a [Point3],
        sensor: &'a SensorModel,
        resolution: f32,
        only: Option<&TileMask>,
        tiles: T,
    ) -> Self {
        Self {
            k,
            rotation: camera_from_model.rotation.to_rotation_matrix().into_inner(),
            translation: camera_from_model.translation.vector,
            points,
            tiles,
            sensor,
            resolution,
            only: only.map(TileMask::sums),
        }
    }
}

impl<'a, T> View<'a, T> {
    /// The same view, its depth bounds read from `tiles`.
    pub(super) fn with_tiles<U>(self, tiles: U) -> View<'a, U> {
        View {
            k: self.k,
            rotation: self.rotation,
            translation: self.translation,
            points: self.points,
            tiles,
            sensor: self.sensor,
            resolution: self.resolution,
            only: self.only,
        }
    }
}

impl<T: DepthBounds> View<'_, T> {
    pub(super) fn to_camera(&self, p: &Point3) -> Vector3 {
        self.rotation * p.coords + self.translation
    }

    /// Where the cube with corner `corner0` (model frame) and edge `edge` metres falls.
    pub(super) fn project(&self, corner0: &Point3, edge: f32) -> Silhouette {
        let (mut zmin, mut zmax) = (f32::INFINITY, f32::NEG_INFINITY);
        let (mut umin, mut umax, mut vmin, mut vmax) =
            (f32::INFINITY, f32::NEG_INFINITY, f32::INFINITY, f32::NEG_INFINITY);
        for c in 0..8u32 {
            let offset = Vector3::new((c & 1) as f32, ((c >> 1) & 1) as f32, ((c >> 2) & 1) as f32);
            let p = self.to_camera(&(corner0 + offset * edge));
            // Every value here is finite: plain comparisons (f32::min also weighs NaN).
            zmin = lesser(zmin, p.z);
            zmax = greater(zmax, p.z);
            if p.z > NEAR {
                let (u, v) = (
                    self.k.fx * p.x / p.z + self.k.cx,
                    self.k.fy * p.y / p.z + self.k.cy,
                );
                umin = lesser(umin, u);
                umax = greater(umax, u);
                vmin = lesser(vmin, v);
                vmax = greater(vmax, v);
            }
        }
        Silhouette {
            zmin,
            zmax,
            umin,
            umax,
            vmin,
            vmax,
        }
    }

    /// How a cube that falls at `s` stands against the depth image.
    pub(super) fn classify(&self, s: &Silhouette) -> Cube {
        let (w, h) = (self.k.width as f32, self.k.height as f32);
        if s.zmax <= NEAR {
            return Cube::Skip;
        }
        if s.zmin <= NEAR {
            return Cube::Mixed; // straddles the camera plane
        }
        if s.umax < -0.5 || s.vmax < -0.5 || s.umin > w - 0.5 || s.vmin > h - 0.5 {
            return Cube::Skip;
        }
        let clamp = |x: f32, n: usize| ((x + 0.5).max(0.0) as usize).min(n - 1);
        let (u0, u1) = (clamp(s.umin, self.k.width), clamp(s.umax, self.k.width));
        let (v0, v1) = (clamp(s.vmin, self.k.height), clamp(s.vmax, self.k.height));
        if self.only.as_ref().is_some_and(|m| !m.any_in(u0, u1, v0, v1)) {
            return Cube::Skip; // its image is where nothing changed
        }
        let (dmin, dmax, holes) = self.tiles.over(u0, u1, v0, v1);
        if dmin.is_infinite() {
            return Cube::Skip; // every pixel there is NaN: no information
        }
        if s.zmin > dmax + self.sensor.band(dmax, self.resolution) {
            return Cube::Skip; // entirely behind the surface
        }
        let inside = s.umin >= -0.5 && s.vmin >= -0.5 && s.umax <= w - 0.5 && s.vmax <= h - 0.5;
        let band = self
            .sensor
            .band(dmin, self.resolution)
            .max(self.sensor.band(dmax, self.resolution));
        if inside && !holes && s.zmax < dmin - band {
            Cube::Free
        } else {
            Cube::Mixed
        }
    }

    /// The state a voxel centred at `p` (camera frame) is observed in, if any.
    pub(super) fn observe(&self, p: &Vector3) -> Option<VoxelState> {
        if p.z <= NEAR {
            return None;
        }
        let inverse = 1.0 / p.z;
        // Nearest pixel; the bounds test keeps the sums non-negative, so a truncating cast
        // rounds (f32::round is a libm call here).
        let u = self.k.fx * p.x * inverse + self.k.cx + 0.5;
        let v = self.k.fy * p.y * inverse + self.k.cy + 0.5;
        if !(u >= 0.0 && v >= 0.0 && u < self.k.width as f32 && v < self.k.height as f32) {
            return None;
        }
        let d = self.points[pixel_index(u, v, self.k.width)].z;
        if d.is_nan() {
            return None;
        }
        let band = self.sensor.band(d, self.resolution);
        if p.z < d - band {
            Some(VoxelState::Free)
        } else if p.z <= d + band {
            Some(VoxelState::Occupied)
        } else {
            None
        }
    }
}
