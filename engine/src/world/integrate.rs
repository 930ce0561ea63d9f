//! Integrating an observation: organized clouds projectively (every voxel in the camera's
//! frustum is compared with the depth at its pixel: in front free, within the surface band
//! occupied, behind unchanged), unorganized clouds by a ray per point (3D DDA). NaN pixels
//! say nothing. Whole bricks are settled at once where the depth tiles allow (all in front
//! of the surface: free; all behind: untouched), so the cost follows the surface, not the
//! frustum's volume.

use super::bricks::{BRICK, BRICK_VOXELS, Brick, BrickGrid, set_in};
use super::depth_tiles::{DepthTiles, RowRuns};
use super::depth_view::{Cube, DepthBounds, View};
use super::model::WorldModel;
use super::reference::TileMask;
use super::silhouettes::{Silhouette, Silhouettes};
use super::state::VoxelState;
use crate::math::{Isometry3, Point3, Vector3};
use crate::parallel::in_pieces;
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

    fn add(&mut self, other: &Self) {
        self.newly_free += other.newly_free;
        self.newly_occupied += other.newly_occupied;
        self.observed += other.observed;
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

/// Bricks one parallel task of a full integration works out (a brick takes from well under
/// a microsecond, settled whole, to tens of them voxel by voxel).
const BRICKS_PER_TASK: usize = 64;

fn integrate_projective(
    model: &mut WorldModel,
    cloud: &CameraCloud,
    model_from_camera: &Isometry3,
    k: &Intrinsics,
    sensor: &SensorModel,
    only: Option<&TileMask>,
    silhouettes: Option<&mut Silhouettes>,
) -> Changes {
    if only.is_some_and(|m| m.count() == 0) {
        return Changes::default(); // every cube's image is where nothing changed
    }
    let camera_from_model = model_from_camera.inverse();
    let layout = Layout::new(model, &camera_from_model);
    // The depth bounds each arm reads come in below.
    let camera = View::new(
        k,
        &camera_from_model,
        &cloud.points,
        sensor,
        model.resolution,
        only,
        (),
    );
    let mut changes = Changes::default();
    match silhouettes {
        // A steady camera's next cloud: where the bricks fall is kept from the cloud before,
        // and the few bricks its changed tiles touch are worked out in turn.
        Some(kept) => {
            kept.prepare(
                model_from_camera,
                k,
                model.origin,
                model.resolution,
                model.grid.brick_dims,
            );
            let view = camera.with_tiles(DepthTiles::new(
                &cloud.points,
                k.width,
                k.height,
                only.and_then(TileMask::depths),
            ));
            for slot in 0..layout.bricks {
                let corner0 = layout.corner(slot);
                let silhouette = kept.brick(slot, || view.project(&corner0, layout.brick_edge));
                let octants = || {
                    kept.octants(slot, |o| {
                        view.project(&layout.octant_corner(&corner0, o), layout.half_edge)
                    })
                };
                if let Some(update) = update_of(&view, &model.grid, &layout, slot, &silhouette, octants) {
                    apply(&mut model.grid, slot, update, &mut changes);
                }
            }
        }
        // Every brick: worked out in parallel from the model as it was (every tile's depth
        // first), then written in brick order, as one loop writes them.
        None => {
            let view = camera.with_tiles(RowRuns::of_image(
                &cloud.points,
                k.width,
                k.height,
                only.and_then(TileMask::depths),
            ));
            let grid = &model.grid;
            let updates: Vec<(usize, BrickUpdate)> = in_pieces(layout.bricks, BRICKS_PER_TASK, |r| {
                r.filter_map(|slot| {
                    let corner0 = layout.corner(slot);
                    let silhouette = view.project(&corner0, layout.brick_edge);
                    let octants = || {
                        std::array::from_fn(|o| {
                            view.project(&layout.octant_corner(&corner0, o as u32), layout.half_edge)
                        })
                    };
                    update_of(&view, grid, &layout, slot, &silhouette, octants).map(|u| (slot, u))
                })
                .collect()
            });
            for (slot, update) in updates {
                apply(&mut model.grid, slot, update, &mut changes);
            }
        }
    }
    changes
}

/// Half a brick's voxels along each side: a brick is looked at in octants.
const HALF: u32 = BRICK / 2;

/// Where a model's bricks and their octants lie, and the camera-frame step of a voxel
/// along each model axis.
struct Layout {
    origin: Point3,
    dims: [u32; 3],
    bricks: usize,
    res: f32,
    brick_edge: f32,
    half_edge: f32,
    steps: [Vector3; 3],
}

impl Layout {
    fn new(model: &WorldModel, camera_from_model: &Isometry3) -> Self {
        let rotation = camera_from_model.rotation.to_rotation_matrix();
        let res = model.resolution;
        let dims = model.grid.brick_dims;
        Self {
            origin: model.origin,
            dims,
            bricks: dims.iter().map(|&d| d as usize).product(),
            res,
            brick_edge: res * BRICK as f32,
            half_edge: res * HALF as f32,
            steps: [
                rotation * Vector3::new(res, 0.0, 0.0),
                rotation * Vector3::new(0.0, res, 0.0),
                rotation * Vector3::new(0.0, 0.0, res),
            ],
        }
    }

    /// The model-frame corner of brick `slot` (slots run x fastest, then y, then z).
    fn corner(&self, slot: usize) -> Point3 {
        let (dx, dy) = (self.dims[0] as usize, self.dims[1] as usize);
        let (bx, by, bz) = (slot % dx, (slot / dx) % dy, slot / (dx * dy));
        self.origin + Vector3::new(bx as f32, by as f32, bz as f32) * self.brick_edge
    }

    /// The first voxel of an octant within its brick.
    fn offset(octant: u32) -> [u32; 3] {
        [
            (octant & 1) * HALF,
            ((octant >> 1) & 1) * HALF,
            ((octant >> 2) & 1) * HALF,
        ]
    }

    /// The model-frame corner of `octant` of the brick with corner `corner0`.
    fn octant_corner(&self, corner0: &Point3, octant: u32) -> Point3 {
        let o = Self::offset(octant);
        corner0 + Vector3::new(o[0] as f32, o[1] as f32, o[2] as f32) * self.res
    }
}

/// What integrating one brick does to it, worked out without writing it.
enum BrickUpdate {
    /// Every voxel free.
    Free,
    /// Voxel by voxel, an octant at a time: the brick as it becomes (`None` when every
    /// octant was skipped), and what changed.
    Mixed {
        brick: Option<Brick>,
        changes: Changes,
        /// Voxels gained (lost, when negative) per state.
        moved: [i64; 3],
    },
}

/// How brick `slot`, which falls at `silhouette` (its octants at `octants()`), is
/// integrated; `None` when it is untouched.
fn update_of<T: DepthBounds>(
    view: &View<'_, T>,
    grid: &BrickGrid,
    layout: &Layout,
    slot: usize,
    silhouette: &Silhouette,
    octants: impl FnOnce() -> [Silhouette; 8],
) -> Option<BrickUpdate> {
    match view.classify(silhouette) {
        Cube::Skip => None,
        Cube::Free => Some(BrickUpdate::Free),
        Cube::Mixed => Some(mixed(view, grid, layout, slot, &octants())),
    }
}

/// A mixed brick: halves get their own test; mixed ones go voxel by voxel, with camera
/// coordinates stepping linearly.
fn mixed<T: DepthBounds>(
    view: &View<'_, T>,
    grid: &BrickGrid,
    layout: &Layout,
    slot: usize,
    octants: &[Silhouette; 8],
) -> BrickUpdate {
    let corner0 = layout.corner(slot);
    let steps = &layout.steps;
    let mut brick = None;
    let mut changes = Changes::default();
    let mut moved = [0i64; 3];
    for (octant, silhouette) in (0..8u32).zip(octants) {
        let class = view.classify(silhouette);
        if class == Cube::Skip {
            continue;
        }
        let o = Layout::offset(octant);
        let first =
            view.to_camera(&(layout.octant_corner(&corner0, octant) + Vector3::repeat(0.5 * layout.res)));
        let words = brick.get_or_insert_with(|| grid.words(slot));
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
                    let before = set_in(words, [o[0] + x, o[1] + y, o[2] + z], state);
                    if before != state {
                        moved[before as usize] -= 1;
                        moved[state as usize] += 1;
                    }
                    changes.record(before, state);
                }
            }
        }
    }
    BrickUpdate::Mixed {
        brick,
        changes,
        moved,
    }
}

/// Writes what [`update_of`] worked out for brick `slot`.
fn apply(grid: &mut BrickGrid, slot: usize, update: BrickUpdate, changes: &mut Changes) {
    match update {
        BrickUpdate::Free => {
            let before = grid.fill(slot, VoxelState::Free);
            changes.observed += u64::from(BRICK_VOXELS);
            changes.newly_free += u64::from(BRICK_VOXELS) - before[VoxelState::Free as usize];
        }
        BrickUpdate::Mixed {
            brick,
            changes: its,
            moved,
        } => {
            if let Some(brick) = brick {
                grid.replace(slot, &brick, moved);
            }
            changes.add(&its);
            grid.collapse(slot);
        }
    }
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
