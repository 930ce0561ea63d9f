//! The world model: free, occupied and unknown voxels over an axis-aligned workspace in
//! the model frame (the support frame: z up), kept across observations and moves.
//!
//! Costs: `state_at` O(1) (two array steps); `counts` O(1) (maintained on every change);
//! box queries O(voxels in the box); `memory_bytes` O(1).

use super::bricks::{BRICK, BrickGrid};
use super::error::WorldError;
use super::state::{StateCounts, VoxelState};
use crate::math::{Point3, Vector3};

/// Most voxels a model may hold.
pub const MAX_VOXELS: u64 = 1 << 31;

/// Voxel coordinates (x, y, z indices).
pub type VoxelKey = [u32; 3];

/// The persistent map of one scene.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldModel {
    /// Voxel edge, metres.
    pub(super) resolution: f32,
    /// Corner of voxel (0, 0, 0), model frame; a multiple of the resolution.
    pub(super) origin: Point3,
    /// Voxels along x, y, z (multiples of 8).
    pub(super) dims: [u32; 3],
    /// The store.
    pub(super) grid: BrickGrid,
}

/// Refuses more voxels than [`MAX_VOXELS`].
fn within_cap(voxels: u64) -> Result<(), WorldError> {
    if voxels > MAX_VOXELS {
        return Err(WorldError::TooLarge {
            voxels,
            cap: MAX_VOXELS,
        });
    }
    Ok(())
}

impl WorldModel {
    /// An all-unknown model covering `min..max` (model frame) at `resolution` metres. The
    /// bounds grow to whole bricks, aligned to multiples of the resolution (as OctoMap's
    /// keys are).
    pub fn new(min: Point3, max: Point3, resolution: f32) -> Result<Self, WorldError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(WorldError::BadResolution(resolution));
        }
        let finite = min.iter().chain(max.iter()).all(|c| c.is_finite());
        if !finite || (0..3).any(|k| min[k] >= max[k]) {
            return Err(WorldError::BadBounds {
                min: min.coords.into(),
                max: max.coords.into(),
            });
        }
        let origin = min.map(|c| (c / resolution).floor() * resolution);
        let mut dims = [0u32; 3];
        let mut voxels = 1u64;
        for k in 0..3 {
            let n = ((max[k] - origin[k]) / resolution).ceil().max(1.0) as u64;
            let n = n.div_ceil(u64::from(BRICK)) * u64::from(BRICK);
            voxels = voxels.saturating_mul(n);
            dims[k] = n.min(u64::from(u32::MAX)) as u32;
        }
        within_cap(voxels)?;
        Ok(Self::unknown(origin, dims, resolution))
    }

    /// An all-unknown model of exactly `dims` voxels (multiples of 8) from `origin`: how a
    /// snapshot is restored, without recomputing the grid from bounds (which float rounding
    /// could move by a voxel).
    pub(super) fn with_dims(origin: Point3, dims: [u32; 3], resolution: f32) -> Result<Self, WorldError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(WorldError::BadResolution(resolution));
        }
        if !origin.iter().all(|c| c.is_finite()) || dims.iter().any(|&d| d == 0 || d % BRICK != 0) {
            return Err(WorldError::BadSnapshot(format!(
                "dims {dims:?} are not whole bricks or origin {:?} is not finite",
                origin.coords
            )));
        }
        let voxels = dims.iter().fold(1u64, |v, &d| v.saturating_mul(u64::from(d)));
        within_cap(voxels)?;
        Ok(Self::unknown(origin, dims, resolution))
    }

    /// Every voxel unknown; `dims` already checked.
    fn unknown(origin: Point3, dims: [u32; 3], resolution: f32) -> Self {
        Self {
            resolution,
            origin,
            dims,
            grid: BrickGrid::new([dims[0] / BRICK, dims[1] / BRICK, dims[2] / BRICK]),
        }
    }

    /// Voxel edge, metres.
    pub fn resolution(&self) -> f32 {
        self.resolution
    }

    /// Corner of voxel (0, 0, 0).
    pub fn origin(&self) -> Point3 {
        self.origin
    }

    /// Voxels along x, y, z.
    pub fn dims(&self) -> [u32; 3] {
        self.dims
    }

    /// The far corner of the model.
    pub fn max_corner(&self) -> Point3 {
        self.origin
            + Vector3::new(self.dims[0] as f32, self.dims[1] as f32, self.dims[2] as f32) * self.resolution
    }

    /// The voxel holding `p`, if inside.
    pub fn voxel_of(&self, p: &Point3) -> Option<VoxelKey> {
        let mut key = [0u32; 3];
        for k in 0..3 {
            let t = ((p[k] - self.origin[k]) / self.resolution).floor();
            if !(t >= 0.0 && t < self.dims[k] as f32) {
                return None;
            }
            key[k] = t as u32;
        }
        Some(key)
    }

    /// The centre of voxel `v`.
    pub fn center(&self, v: VoxelKey) -> Point3 {
        self.origin + Vector3::new(v[0] as f32 + 0.5, v[1] as f32 + 0.5, v[2] as f32 + 0.5) * self.resolution
    }

    /// The state of voxel `v`.
    #[inline]
    pub fn state(&self, v: VoxelKey) -> VoxelState {
        self.grid.get(v)
    }

    /// The state at point `p`; outside the model everything is unknown.
    pub fn state_at(&self, p: &Point3) -> VoxelState {
        self.voxel_of(p).map_or(VoxelState::Unknown, |v| self.grid.get(v))
    }

    /// Sets voxel `v`; returns its previous state.
    pub fn set(&mut self, v: VoxelKey, state: VoxelState) -> VoxelState {
        self.grid.set(v, state)
    }

    /// Voxels per state, over the whole model.
    pub fn counts(&self) -> StateCounts {
        self.grid.counts()
    }

    /// Bytes the voxel store holds.
    pub fn memory_bytes(&self) -> usize {
        self.grid.memory_bytes()
    }
}
