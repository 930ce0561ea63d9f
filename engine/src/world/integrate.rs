//! Integrating an observation: organized clouds projectively (every voxel in the camera's
//! frustum is compared with the depth at its pixel: in front free, within the surface band
//! occupied, behind unchanged), unorganized clouds by a ray per point (3D DDA). NaN pixels
//! say nothing. Whole bricks are settled at once where the depth tiles allow (all in front
//! of the surface: free; all behind: untouched), so the cost follows the surface, not the
//! frustum's volume.

use super::bricks::{BRICK, BRICK_VOXELS};
use super::depth_tiles::DepthTiles;
use super::model::WorldModel;
use super::reference::{TileMask, TileSums};
use super::silhouettes::{Silhouette, Silhouettes};
use super::state::VoxelState;
use super::visibility::pixel_index;
use crate::math::{Isometry3, Point3, Vector3};
use crate::perception::{CameraCloud, Intrinsics, estimate_intrinsics};

/// Depth noise of the sensor and the surface band derived from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorModel {
    /// σ at `sigma_at` metres (Kinect: 0.0012 m).
    pub sigma_base: f32,
    /// Growth of σ with the square of the distance from `sigma_at` (Kinect: 0.0019).
    pub sigma_quadratic: f32,
    /// Depth of the smallest σ (Kinect: 0.4 m).
    pub sigma_at: f32,
    /// Half-width of the surface band in σ (default 3).
    pub band_sigmas: f32,
}

impl Default for SensorModel {
    fn default() -> Self {
        Self {
            sigma_base: 0.0012,
            sigma_quadratic: 0.0019,
            sigma_at: 0.4,
            band_sigmas: 3.0,
        }
    }
}

/// The surface band is never narrower than this many voxels (half a voxel diagonal).
pub(crate) const LEAST_BAND_VOXELS: f32 = 0.87;

impl SensorModel {
    /// Depth noise σ at depth `z`: σ = base + quadratic (z - at)².
    pub fn sigma(&self, z: f32) -> f32 {
        self.sigma_base + self.sigma_quadratic * (z - self.sigma_at).powi(2)
    }

    /// Half-width of the occupied band at depth `z` for voxels of `resolution`: the noise
    /// band, and never less than half a voxel diagonal.
    pub fn band(&self, z: f32, resolution: f32) -> f32 {
        (self.band_sigmas * self.sigma(z)).max(LEAST_BAND_VOXELS * resolution)
    }
}

/// What one integration changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Changes {
    /// Voxels that became free.
    pub newly_free: u64,
    /// Voxels that became occupied.
    pub newly_occupied: u64,
    /// Voxels the observation gave a state to (changed or not).
    pub observed: u64,
}

impl Changes {
    /// Voxels whose state changed.
    pub fn changed(&self) -> u64 {
        self.newly_free + self.newly_occupied
    }

    fn record(&mut self, before: VoxelState, after: VoxelState) {
        self.observed += 1;
        if before != after {
            match after {
                VoxelState::Free => self.newly_free += 1,
                VoxelState::Occupied => self.newly_occupied += 1,
                VoxelState::Unknown => {}
            }
        }
    }
}

/// Integrates `cloud` (camera frame) seen from `model_from_camera`. Organized clouds are
/// integrated projectively with `intrinsics` (estimated from the cloud when `None`);
/// unorganized ones, or organized ones whose intrinsics cannot be estimated, by rays.
pub fn integrate(
    model: &mut WorldModel,
    cloud: &CameraCloud,
    model_from_camera: &Isometry3,
    intrinsics: Option<&Intrinsics>,
    sensor: &SensorModel,
) -> Changes {
    let estimated;
    let intrinsics = match intrinsics {
        Some(i) => Some(i),
        None => {
            estimated = estimate_intrinsics(cloud);
            estimated.as_ref()
        }
    };
    match intrinsics {
        Some(k) if cloud.is_organized() && k.width == cloud.width && k.height == cloud.height => {
            integrate_projective(model, cloud, model_from_camera, k, sensor, None, None)
        }
        _ => integrate_rays(model, cloud, model_from_camera),
    }
}

/// Integrates only what `cloud` shows in the tiles of `only`: every voxel whose image falls
/// in other tiles is left as it is. The cloud must be organized with `k`'s size (as
/// [`super::DepthReference`] checks); otherwise the whole cloud is integrated. A mask made
/// by [`super::DepthReference::changed_tiles`] carries the tiles' depths of the cloud it
/// compared, and must be given that cloud. `silhouettes` keeps where the model's bricks fall
/// in this camera's image for its next cloud ([`super::DepthReference::silhouettes`]).
pub fn integrate_tiles(
    model: &mut WorldModel,
    cloud: &CameraCloud,
    model_from_camera: &Isometry3,
    k: &Intrinsics,
    sensor: &SensorModel,
    only: &TileMask,
    silhouettes: &mut Silhouettes,
) -> Changes {
    if cloud.is_organized() && k.width == cloud.width && k.height == cloud.height {
        integrate_projective(
            model,
            cloud,
            model_from_camera,
            k,
            sensor,
            Some(only),
            Some(silhouettes),
        )
    } else {
        integrate(model, cloud, model_from_camera, Some(k), sensor)
    }
}

const NEAR: f32 = 0.02;

/// How a cube of voxels stands against the depth image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Cube {
    /// Behind the camera, outside the image, behind the surface, or only NaN: untouched.
    Skip,
    /// Entirely in front of valid depths, inside the image: every voxel free.
    Free,
    /// Near the surface, a hole or the image edge: voxel by voxel.
    Mixed,
}

/// The camera, the depth image and its tiles, for one projective integration.
struct View<'a> {
    k: &'a Intrinsics,
    camera_from_model: Isometry3,
    /// `camera_from_model` as a matrix and a translation (a quaternion per point is slow).
    rotation: nalgebra::Matrix3<f32>,
    translation: Vector3,
    /// The cloud's points, camera frame (a point's z is its pixel's depth).
    points: &'a [Point3],
    tiles: DepthTiles<'a>,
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

impl View<'_> {
    fn to_camera(&self, p: &Point3) -> Vector3 {
        self.rotation * p.coords + self.translation
    }

    /// Where the cube with corner `corner0` (model frame) and edge `edge` metres falls.
    fn project(&self, corner0: &Point3, edge: f32) -> Silhouette {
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
    fn classify(&self, s: &Silhouette) -> Cube {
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
    fn observe(&self, p: &Vector3) -> Option<VoxelState> {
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

fn integrate_projective(
    model: &mut WorldModel,
    cloud: &CameraCloud,
    model_from_camera: &Isometry3,
    k: &Intrinsics,
    sensor: &SensorModel,
    only: Option<&TileMask>,
    mut silhouettes: Option<&mut Silhouettes>,
) -> Changes {
    if only.is_some_and(|m| m.count() == 0) {
        return Changes::default(); // every cube's image is where nothing changed
    }
    let camera_from_model = model_from_camera.inverse();
    let view = View {
        k,
        camera_from_model,
        rotation: camera_from_model.rotation.to_rotation_matrix().into_inner(),
        translation: camera_from_model.translation.vector,
        tiles: DepthTiles::new(&cloud.points, k.width, k.height, only.and_then(TileMask::depths)),
        points: &cloud.points,
        sensor,
        resolution: model.resolution,
        only: only.map(TileMask::sums),
    };
    let rotation = view.camera_from_model.rotation.to_rotation_matrix();
    let res = model.resolution;
    if let Some(kept) = silhouettes.as_deref_mut() {
        kept.prepare(model_from_camera, k, model.origin, res, model.grid.brick_dims);
    }
    let steps = [
        rotation * Vector3::new(res, 0.0, 0.0),
        rotation * Vector3::new(0.0, res, 0.0),
        rotation * Vector3::new(0.0, 0.0, res),
    ];
    const HALF: u32 = BRICK / 2;
    let brick_edge = res * BRICK as f32;
    let dims = model.grid.brick_dims;
    let mut changes = Changes::default();
    for bz in 0..dims[2] {
        for by in 0..dims[1] {
            for bx in 0..dims[0] {
                let corner0 = model.origin + Vector3::new(bx as f32, by as f32, bz as f32) * brick_edge;
                let slot = model.grid.slot_index([bx, by, bz]);
                let project = || view.project(&corner0, brick_edge);
                let silhouette = match silhouettes.as_deref_mut() {
                    Some(kept) => kept.brick(slot, project),
                    None => project(),
                };
                match view.classify(&silhouette) {
                    Cube::Skip => continue,
                    Cube::Free => {
                        let before = model.grid.fill(slot, VoxelState::Free);
                        changes.observed += u64::from(BRICK_VOXELS);
                        changes.newly_free += u64::from(BRICK_VOXELS) - before[VoxelState::Free as usize];
                        continue;
                    }
                    Cube::Mixed => {}
                }
                // Halves of the brick get their own test; mixed ones go voxel by voxel, with
                // camera coordinates stepping linearly.
                let offset = |octant: u32| {
                    [
                        (octant & 1) * HALF,
                        ((octant >> 1) & 1) * HALF,
                        ((octant >> 2) & 1) * HALF,
                    ]
                };
                let sub_corner =
                    |o: [u32; 3]| corner0 + Vector3::new(o[0] as f32, o[1] as f32, o[2] as f32) * res;
                let project = |octant: u32| view.project(&sub_corner(offset(octant)), res * HALF as f32);
                let octants = match silhouettes.as_deref_mut() {
                    Some(kept) => kept.octants(slot, project),
                    None => std::array::from_fn(|o| project(o as u32)),
                };
                for (octant, silhouette) in (0..8u32).zip(&octants) {
                    let o = offset(octant);
                    let sub0 = sub_corner(o);
                    let class = view.classify(silhouette);
                    if class == Cube::Skip {
                        continue;
                    }
                    let first = view.to_camera(&(sub0 + Vector3::repeat(0.5 * res)));
                    let brick = model.grid.dense_index(slot);
                    for z in 0..HALF {
                        for y in 0..HALF {
                            let row = first + steps[1] * y as f32 + steps[2] * z as f32;
                            for x in 0..HALF {
                                let state = if class == Cube::Free {
                                    VoxelState::Free
                                } else {
                                    match view.observe(&(row + steps[0] * x as f32)) {
                                        Some(s) => s,
                                        None => continue,
                                    }
                                };
                                let local = [o[0] + x, o[1] + y, o[2] + z];
                                let before = model.grid.set_local(brick, local, state);
                                changes.record(before, state);
                            }
                        }
                    }
                }
                model.grid.collapse(slot);
            }
        }
    }
    changes
}

/// Voxels along the segment `from`..`to` (model frame), clipped to the model, in order
/// (Amanatides and Woo's traversal).
pub fn traverse(model: &WorldModel, from: &Point3, to: &Point3, mut visit: impl FnMut([u32; 3])) {
    let (lo, hi) = (model.origin, model.max_corner());
    let dir = to - from;
    // Clip to the box.
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for k in 0..3 {
        if dir[k].abs() < 1e-12 {
            if from[k] < lo[k] || from[k] >= hi[k] {
                return;
            }
            continue;
        }
        let (a, b) = ((lo[k] - from[k]) / dir[k], (hi[k] - from[k]) / dir[k]);
        t0 = t0.max(a.min(b));
        t1 = t1.min(a.max(b));
    }
    if t0 > t1 {
        return;
    }
    let res = model.resolution;
    let start = from + dir * (t0 + 1e-6);
    let Some(mut v) = model
        .voxel_of(&start)
        .or_else(|| model.voxel_of(&(from + dir * (t0 + 1e-4))))
    else {
        return;
    };
    let end = from + dir * (t1 - 1e-6);
    let last = model.voxel_of(&end);
    let mut step = [0i64; 3];
    let mut t_max = [f32::INFINITY; 3];
    let mut t_delta = [f32::INFINITY; 3];
    for k in 0..3 {
        if dir[k] > 0.0 {
            step[k] = 1;
            let boundary = model.origin[k] + (v[k] + 1) as f32 * res;
            t_max[k] = (boundary - from[k]) / dir[k];
            t_delta[k] = res / dir[k];
        } else if dir[k] < 0.0 {
            step[k] = -1;
            let boundary = model.origin[k] + v[k] as f32 * res;
            t_max[k] = (boundary - from[k]) / dir[k];
            t_delta[k] = -res / dir[k];
        }
    }
    let limit = model.dims.iter().map(|&d| d as usize).sum::<usize>() + 3;
    for _ in 0..limit {
        visit(v);
        if Some(v) == last {
            return;
        }
        let k = (0..3).min_by(|&a, &b| t_max[a].total_cmp(&t_max[b])).unwrap_or(0);
        if t_max[k] > t1 {
            return;
        }
        let next = v[k] as i64 + step[k];
        if next < 0 || next >= i64::from(model.dims[k]) {
            return;
        }
        v[k] = next as u32;
        t_max[k] += t_delta[k];
    }
}

fn integrate_rays(model: &mut WorldModel, cloud: &CameraCloud, model_from_camera: &Isometry3) -> Changes {
    let eye = model_from_camera * Point3::origin();
    let mut changes = Changes::default();
    let ends: Vec<Point3> = cloud
        .points
        .iter()
        .filter(|p| p.z.is_finite())
        .map(|p| model_from_camera * p)
        .collect();
    // Free along every ray first, then the end points: a surface seen by one ray is not
    // cleared by another that passes through it at a grazing angle.
    for end in &ends {
        let end_voxel = model.voxel_of(end);
        let mut free = Vec::new();
        traverse(model, &eye, end, |v| {
            if Some(v) != end_voxel {
                free.push(v);
            }
        });
        for v in free {
            let before = model.grid.set(v, VoxelState::Free);
            changes.record(before, VoxelState::Free);
        }
    }
    for end in &ends {
        if let Some(v) = model.voxel_of(end) {
            let before = model.grid.set(v, VoxelState::Occupied);
            changes.record(before, VoxelState::Occupied);
        }
    }
    changes
}
