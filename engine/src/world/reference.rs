//! What a fixed camera last integrated, tile by tile: the depth each 8 x 8 pixel tile was
//! last integrated with, so that the next cloud from the same camera integrates only the
//! tiles whose depth moved beyond the noise band, and those a reported move touched.
//! Everything else in the image says again what the model already holds.

use super::depth_tiles::{TILE, TileDepth};
use super::integrate::{LEAST_BAND_VOXELS, SensorModel};
use super::region::UprightBox;
use super::silhouettes::Silhouettes;
use crate::math::{Isometry3, Point3};
use crate::perception::{CameraCloud, Intrinsics};

/// Camera poses closer than this (metres, radians) are the same camera.
const SAME_POSE: f32 = 1e-5;

/// One tile's depth bounds, kept per pixel column of the tile: [`TileDepth`] in lanes
/// side by side.
#[derive(Debug, Clone, Copy)]
struct TileLanes {
    min: [f32; TILE],
    max: [f32; TILE],
    holes: [bool; TILE],
}

impl TileLanes {
    const EMPTY: Self = Self {
        min: [f32::INFINITY; TILE],
        max: [f32::NEG_INFINITY; TILE],
        holes: [false; TILE],
    };

    /// Takes in one row of the tile (`z`, and `was`, its depth last integrated); whether
    /// every pixel of it is within `least_band` of `was` (the common case: noise).
    #[inline]
    fn push(&mut self, z: &[f32; TILE], was: &[f32; TILE], least_band: f32) -> bool {
        let mut quiet = true;
        for i in 0..TILE {
            let d = z[i];
            // As TileDepth::push: a NaN compares false and leaves the bounds as they are.
            self.min[i] = if d < self.min[i] { d } else { self.min[i] };
            self.max[i] = if d > self.max[i] { d } else { self.max[i] };
            self.holes[i] |= d.is_nan();
            quiet &= (d - was[i]).abs() <= least_band;
        }
        quiet
    }

    /// The tile's bounds.
    fn fold(&self) -> TileDepth {
        let mut tile = TileDepth::EMPTY;
        for i in 0..TILE {
            // A column with any valid depth has finite bounds; one of NaN only has none.
            if self.min[i].is_finite() {
                tile.push(self.min[i]);
                tile.push(self.max[i]);
            }
            if self.holes[i] {
                tile.push(f32::NAN);
            }
        }
        tile
    }
}

/// Whether a pixel's depth moved from `was` to `now` past the surface band, or is seen in
/// one of the two only (past `least_band`, it is weighed at its own depth).
fn moved(now: f32, was: f32, least_band: f32, sensor: &SensorModel, resolution: f32) -> bool {
    let moved = (now - was).abs();
    if moved.is_nan() {
        now.is_nan() != was.is_nan()
    } else {
        moved > least_band && moved > sensor.band(now.min(was), resolution)
    }
}

/// One flag per 8 x 8 pixel tile: integrate it or not; and, for a mask of
/// [`DepthReference::changed_tiles`], each tile's depth in the cloud it compared (read in the
/// same pass, so that integrating that cloud does not read every pixel again).
#[derive(Debug, Clone, PartialEq)]
pub struct TileMask {
    cols: usize,
    rows: usize,
    dirty: Vec<bool>,
    depths: Option<Vec<TileDepth>>,
}

impl TileMask {
    /// No tile of a `width` x `height` image.
    pub fn none(width: usize, height: usize) -> Self {
        let (cols, rows) = (width.div_ceil(TILE), height.div_ceil(TILE));
        Self {
            cols,
            rows,
            dirty: vec![false; cols * rows],
            depths: None,
        }
    }

    /// Every tile of a `width` x `height` image.
    #[cfg(test)]
    pub(crate) fn all(width: usize, height: usize) -> Self {
        let mut mask = Self::none(width, height);
        mask.dirty.fill(true);
        mask
    }

    /// Each tile's depth in the cloud the mask was made from, if it was read.
    pub(crate) fn depths(&self) -> Option<&[TileDepth]> {
        self.depths.as_deref()
    }

    /// Tiles to integrate.
    pub fn count(&self) -> usize {
        self.dirty.iter().filter(|&&d| d).count()
    }

    /// Tiles of the image.
    pub fn len(&self) -> usize {
        self.dirty.len()
    }

    /// Whether the image has no tile.
    pub fn is_empty(&self) -> bool {
        self.dirty.is_empty()
    }

    fn mark_pixel(&mut self, u: usize, v: usize) {
        let t = (v / TILE) * self.cols + u / TILE;
        if let Some(d) = self.dirty.get_mut(t) {
            *d = true;
        }
    }

    /// The mask's tiles summed, to ask of any rectangle in constant time.
    pub(crate) fn sums(&self) -> TileSums {
        let stride = self.cols + 1;
        let mut sums = vec![0u32; stride * (self.rows + 1)];
        for tv in 0..self.rows {
            let mut row = 0u32;
            for tu in 0..self.cols {
                row += u32::from(self.dirty[tv * self.cols + tu]);
                sums[(tv + 1) * stride + tu + 1] = sums[tv * stride + tu + 1] + row;
            }
        }
        TileSums {
            cols: self.cols,
            rows: self.rows,
            sums,
        }
    }

    /// Marks every tile the box's image covers (all of them when it reaches behind the
    /// camera).
    pub fn mark_box(&mut self, k: &Intrinsics, camera_from_model: &Isometry3, shape: &UprightBox) {
        let (lo, hi) = shape.bounds();
        let (mut umin, mut umax, mut vmin, mut vmax) =
            (f32::INFINITY, f32::NEG_INFINITY, f32::INFINITY, f32::NEG_INFINITY);
        for c in 0..8u32 {
            let corner = Point3::new(
                if c & 1 == 0 { lo.x } else { hi.x },
                if c & 2 == 0 { lo.y } else { hi.y },
                if c & 4 == 0 { lo.z } else { hi.z },
            );
            let p = camera_from_model * corner;
            if p.z <= 0.02 {
                self.dirty.fill(true);
                return;
            }
            let (u, v) = (k.fx * p.x / p.z + k.cx, k.fy * p.y / p.z + k.cy);
            umin = umin.min(u);
            umax = umax.max(u);
            vmin = vmin.min(v);
            vmax = vmax.max(v);
        }
        let (w, h) = (k.width as f32, k.height as f32);
        if umax < 0.0 || vmax < 0.0 || umin >= w || vmin >= h {
            return;
        }
        let clamp = |x: f32, n: usize| (x.max(0.0) as usize).min(n - 1);
        let (u0, u1) = (clamp(umin - 1.0, k.width), clamp(umax + 1.0, k.width));
        let (v0, v1) = (clamp(vmin - 1.0, k.height), clamp(vmax + 1.0, k.height));
        for v in (v0..=v1).step_by(TILE).chain([v1]) {
            for u in (u0..=u1).step_by(TILE).chain([u1]) {
                self.mark_pixel(u, v);
            }
        }
    }
}

/// A [`TileMask`]'s summed-area table: how many tiles to integrate above and left of each.
pub(crate) struct TileSums {
    cols: usize,
    rows: usize,
    sums: Vec<u32>,
}

impl TileSums {
    /// Whether any tile over pixels `u0..=u1`, `v0..=v1` is to be integrated.
    pub(crate) fn any_in(&self, u0: usize, u1: usize, v0: usize, v1: usize) -> bool {
        if self.cols == 0 || self.rows == 0 {
            return false;
        }
        let (tu0, tu1) = ((u0 / TILE).min(self.cols), (u1 / TILE).min(self.cols - 1) + 1);
        let (tv0, tv1) = ((v0 / TILE).min(self.rows), (v1 / TILE).min(self.rows - 1) + 1);
        if tu0 >= tu1 || tv0 >= tv1 {
            return false;
        }
        let stride = self.cols + 1;
        let at = |u: usize, v: usize| self.sums[v * stride + u];
        at(tu1, tv1) + at(tu0, tv0) > at(tu0, tv1) + at(tu1, tv0)
    }
}

/// The depth image a camera last integrated, with that camera.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthReference {
    intrinsics: Intrinsics,
    model_from_camera: Isometry3,
    /// Per pixel, the depth its tile was last integrated with (NaN: nothing seen).
    depth: Vec<f32>,
    /// Where the model's bricks fall in this camera's image.
    silhouettes: Silhouettes,
}

/// Whether two camera poses are the same within [`SAME_POSE`] (metres and radians).
pub(crate) fn same_pose(a: &Isometry3, b: &Isometry3) -> bool {
    let d = a.inverse() * b;
    d.translation.vector.norm() < SAME_POSE && d.rotation.angle() < SAME_POSE
}

impl DepthReference {
    /// What integrating `cloud` in full leaves: every tile at its depth. `None` unless the
    /// cloud is organized with `k`'s size (only projective integration goes by tiles).
    pub fn new(cloud: &CameraCloud, k: &Intrinsics, model_from_camera: &Isometry3) -> Option<Self> {
        (cloud.is_organized() && k.width == cloud.width && k.height == cloud.height).then(|| Self {
            intrinsics: *k,
            model_from_camera: *model_from_camera,
            depth: cloud.points.iter().map(|p| p.z).collect(),
            silhouettes: Silhouettes::new(),
        })
    }

    /// Where the model's bricks fall in this camera's image, for [`super::integrate_tiles`].
    pub fn silhouettes(&mut self) -> &mut Silhouettes {
        &mut self.silhouettes
    }

    /// The tiles of `cloud` that differ from what was integrated: a pixel that became or
    /// stopped being seen, or whose depth moved by more than the sensor's surface band at
    /// `resolution`. `None` when the camera is not this one (another pose, pinhole or image
    /// size): then the whole cloud is integrated.
    pub fn changed_tiles(
        &self,
        cloud: &CameraCloud,
        k: &Intrinsics,
        model_from_camera: &Isometry3,
        sensor: &SensorModel,
        resolution: f32,
    ) -> Option<TileMask> {
        if *k != self.intrinsics
            || !cloud.is_organized()
            || cloud.width != k.width
            || cloud.height != k.height
            || cloud.points.len() != self.depth.len()
            || !same_pose(model_from_camera, &self.model_from_camera)
        {
            return None;
        }
        let mut mask = TileMask::none(k.width, k.height);
        let mut depths = vec![TileDepth::EMPTY; mask.dirty.len()];
        let least_band = LEAST_BAND_VOXELS * resolution;
        // The whole tiles of a tile row keep their bounds lane by lane (a pixel column of
        // the tile a lane) while the row's 8 image rows go by, then fold them into one.
        let whole = k.width / TILE;
        let mut lanes = vec![TileLanes::EMPTY; whole];
        let rows = cloud
            .points
            .chunks_exact(k.width)
            .zip(self.depth.chunks_exact(k.width));
        for (v, (now_row, was_row)) in rows.enumerate() {
            let first = (v / TILE) * mask.cols;
            let (now_whole, now_rest) = now_row.split_at(whole * TILE);
            let (was_whole, was_rest) = was_row.split_at(whole * TILE);
            let tiles = now_whole.chunks_exact(TILE).zip(was_whole.chunks_exact(TILE));
            for (tu, ((now, was), lanes)) in tiles.zip(lanes.iter_mut()).enumerate() {
                let (Ok(now), Ok(was)) = (<&[Point3; TILE]>::try_from(now), <&[f32; TILE]>::try_from(was))
                else {
                    continue; // chunks_exact: every chunk is a whole tile row
                };
                let z: [f32; TILE] = std::array::from_fn(|i| now[i].z);
                if !lanes.push(&z, was, least_band) {
                    mask.dirty[first + tu] |= z
                        .iter()
                        .zip(was)
                        .any(|(&now, &was)| moved(now, was, least_band, sensor, resolution));
                }
            }
            // A tile cut by the image's right edge: pixel by pixel.
            if !now_rest.is_empty() {
                let tile = &mut depths[first + whole];
                for (p, &was) in now_rest.iter().zip(was_rest) {
                    tile.push(p.z);
                    mask.dirty[first + whole] |= moved(p.z, was, least_band, sensor, resolution);
                }
            }
            if v % TILE == TILE - 1 || v + 1 == k.height {
                for (tile, lanes) in depths[first..first + whole].iter_mut().zip(&mut lanes) {
                    *tile = lanes.fold();
                    *lanes = TileLanes::EMPTY;
                }
            }
        }
        mask.depths = Some(depths);
        Some(mask)
    }

    /// After integrating the tiles of `mask` from `cloud`: those tiles now hold its depth.
    pub fn update(&mut self, cloud: &CameraCloud, mask: &TileMask) {
        let width = self.intrinsics.width;
        let rows = cloud
            .points
            .chunks_exact(width)
            .zip(self.depth.chunks_exact_mut(width));
        for (v, (now_row, row)) in rows.enumerate() {
            let first = (v / TILE) * mask.cols;
            for (tu, (now, kept)) in now_row.chunks(TILE).zip(row.chunks_mut(TILE)).enumerate() {
                if mask.dirty[first + tu] {
                    for (d, p) in kept.iter_mut().zip(now) {
                        *d = p.z;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vector3;

    fn flat(depth: f32, k: &Intrinsics) -> CameraCloud {
        let points = (0..k.width * k.height)
            .map(|i| {
                let (u, v) = ((i % k.width) as f32, (i / k.width) as f32);
                Point3::new((u - k.cx) * depth / k.fx, (v - k.cy) * depth / k.fy, depth)
            })
            .collect::<Vec<_>>();
        CameraCloud {
            width: k.width,
            height: k.height,
            valid: points.len(),
            points,
            colours: None,
        }
    }

    #[test]
    fn issue_19_the_comparison_pass_gives_each_tiles_own_bounds_and_changes() {
        use rand::{Rng, SeedableRng};
        // An image whose sides are not whole tiles, with holes, noise and moved pixels.
        let k = Intrinsics {
            width: 61,
            height: 30,
            fx: 50.0,
            fy: 50.0,
            cx: 30.0,
            cy: 15.0,
        };
        let (pose, sensor) = (Isometry3::identity(), SensorModel::default());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(19);
        let depth = |rng: &mut rand_chacha::ChaCha8Rng| match rng.random_range(0..20) {
            0 => f32::NAN,
            _ => rng.random_range(0.5..2.0f32),
        };
        let mut before = flat(1.0, &k);
        for p in &mut before.points {
            p.z = depth(&mut rng);
        }
        let mut now = before.clone();
        for p in &mut now.points {
            p.z = match rng.random_range(0..10) {
                0 => depth(&mut rng),
                1 => p.z + rng.random_range(-0.03..0.03f32),
                _ => p.z + rng.random_range(-0.002..0.002f32),
            };
        }
        // Two whole tiles of holes in both images.
        for v in 8..16 {
            for u in 8..24 {
                now.points[v * k.width + u].z = f32::NAN;
                before.points[v * k.width + u].z = f32::NAN;
            }
        }
        let reference = DepthReference::new(&before, &k, &pose).unwrap();
        let mask = reference.changed_tiles(&now, &k, &pose, &sensor, 0.01).unwrap();
        let least_band = LEAST_BAND_VOXELS * 0.01;
        for tv in 0..mask.rows {
            for tu in 0..mask.cols {
                let mut tile = TileDepth::EMPTY;
                let mut changed = false;
                for v in tv * TILE..((tv + 1) * TILE).min(k.height) {
                    for u in tu * TILE..((tu + 1) * TILE).min(k.width) {
                        let i = v * k.width + u;
                        tile.push(now.points[i].z);
                        changed |= moved(now.points[i].z, before.points[i].z, least_band, &sensor, 0.01);
                    }
                }
                let t = tv * mask.cols + tu;
                assert_eq!(mask.depths().unwrap()[t], tile, "tile {tu}, {tv}");
                assert_eq!(mask.dirty[t], changed, "tile {tu}, {tv}");
            }
        }
        assert!(mask.count() > 0 && mask.count() < mask.len(), "{}", mask.count());
        assert!(mask.depths().unwrap().contains(&TileDepth::EMPTY_WITH_HOLES));
    }

    #[test]
    fn issue_19_only_tiles_whose_depth_moved_past_the_band_are_changed() {
        let k = Intrinsics::KINECT;
        let pose = Isometry3::identity();
        let sensor = SensorModel::default();
        let first = flat(0.8, &k);
        let reference = DepthReference::new(&first, &k, &pose).unwrap();
        let mut again = first.clone();
        // Noise within the band changes nothing.
        for p in again.points.iter_mut().step_by(7) {
            p.z += 0.002;
        }
        assert_eq!(
            reference
                .changed_tiles(&again, &k, &pose, &sensor, 0.01)
                .unwrap()
                .count(),
            0
        );
        // A pixel 5 cm nearer, one that lost its depth: two tiles.
        again.points[100 * k.width + 100].z = 0.75;
        again.points[300 * k.width + 500].z = f32::NAN;
        let mask = reference.changed_tiles(&again, &k, &pose, &sensor, 0.01).unwrap();
        assert_eq!(mask.count(), 2);
        assert!(mask.sums().any_in(96, 103, 96, 103) && !mask.sums().any_in(0, 50, 0, 50));
        // Another camera: a full integration.
        let moved = Isometry3::translation(0.0, 0.0, 0.01);
        assert!(
            reference
                .changed_tiles(&again, &k, &moved, &sensor, 0.01)
                .is_none()
        );
    }

    #[test]
    fn issue_19_updated_tiles_take_the_new_depth_and_the_others_keep_theirs() {
        let k = Intrinsics::KINECT;
        let pose = Isometry3::identity();
        let sensor = SensorModel::default();
        let mut reference = DepthReference::new(&flat(0.8, &k), &k, &pose).unwrap();
        // The whole image drifts by 5 mm a frame: within the band each time, so nothing
        // is integrated, until it has drifted past the band from what was integrated.
        let mut integrated_at = None;
        for frame in 1..=4 {
            let now = flat(0.8 + 0.005 * frame as f32, &k);
            let mask = reference.changed_tiles(&now, &k, &pose, &sensor, 0.01).unwrap();
            if mask.count() > 0 {
                integrated_at.get_or_insert(frame);
                reference.update(&now, &mask);
            }
        }
        assert_eq!(
            integrated_at,
            Some(2),
            "0.010 m from the first depth is past the band"
        );
    }

    #[test]
    fn issue_19_a_moved_box_marks_the_tiles_it_covers() {
        let k = Intrinsics::KINECT;
        let camera_from_model = Isometry3::identity();
        let mut mask = TileMask::none(k.width, k.height);
        let shape = UprightBox {
            center: Point3::new(0.0, 0.0, 1.0),
            size: Vector3::new(0.1, 0.1, 0.1),
            yaw: 0.0,
        };
        mask.mark_box(&k, &camera_from_model, &shape);
        // About 0.1 m at 0.95-1.05 m: some 55 pixels, 7-8 tiles across, around the centre.
        assert!((36..=100).contains(&mask.count()), "{}", mask.count());
        assert!(mask.sums().any_in(319, 320, 239, 240));
        assert!(!mask.sums().any_in(0, 100, 0, 100));
        let behind = UprightBox {
            center: Point3::new(0.0, 0.0, -1.0),
            ..shape
        };
        mask.mark_box(&k, &camera_from_model, &behind);
        assert_eq!(mask.count(), mask.len());
    }

    #[test]
    fn summed_tiles_answer_as_the_tiles_do() {
        let k = Intrinsics::KINECT;
        let mut mask = TileMask::none(k.width, k.height);
        for (i, d) in mask.dirty.iter_mut().enumerate() {
            *d = (i * 7919) % 23 == 0;
        }
        let sums = mask.sums();
        let tiles = |u0: usize, u1: usize, v0: usize, v1: usize| {
            (v0 / TILE..=(v1 / TILE).min(mask.rows - 1)).any(|tv| {
                (u0 / TILE..=(u1 / TILE).min(mask.cols - 1)).any(|tu| mask.dirty[tv * mask.cols + tu])
            })
        };
        for (u0, v0) in [(0, 0), (5, 9), (100, 37), (630, 470), (300, 200)] {
            for (du, dv) in [(0, 0), (3, 1), (17, 8), (40, 90), (700, 700)] {
                let (u1, v1) = ((u0 + du).min(k.width - 1), (v0 + dv).min(k.height - 1));
                assert_eq!(
                    sums.any_in(u0, u1, v0, v1),
                    tiles(u0, u1, v0, v1),
                    "{u0}..{u1} x {v0}..{v1}"
                );
            }
        }
    }
}
