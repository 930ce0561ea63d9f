//! The model in plain parts, canonical (bricks numbered in slot order, no spare storage),
//! so that a snapshot restores bit-identically and two equal models give equal parts. The
//! wire form lives in `rummage-schemas`; `wire/` converts.

use super::bricks::{BRICK, Brick, BrickGrid};
use super::error::WorldError;
use super::model::WorldModel;
use super::state::StateCounts;
use crate::math::Point3;

/// A model as numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldParts {
    /// Voxel edge, metres.
    pub resolution: f32,
    /// Corner of voxel (0, 0, 0).
    pub origin: [f32; 3],
    /// Voxels along x, y, z (multiples of 8).
    pub dims: [u32; 3],
    /// Per brick position: 0, 1, 2 for a uniform state, 3 + n for the n-th dense brick.
    pub slots: Vec<u32>,
    /// The dense bricks, 16 words each.
    pub bricks: Vec<u64>,
}

impl WorldModel {
    /// The model's canonical parts.
    pub fn to_parts(&self) -> WorldParts {
        let mut slots = Vec::with_capacity(self.grid.slots.len());
        let mut bricks = Vec::new();
        for slot in 0..self.grid.slots.len() {
            match self.grid.uniform(slot) {
                Some(state) => slots.push(state as u32),
                None => {
                    slots.push(3 + (bricks.len() / 16) as u32);
                    if let Some(b) = self.grid.brick(slot) {
                        bricks.extend_from_slice(b);
                    }
                }
            }
        }
        WorldParts {
            resolution: self.resolution,
            origin: self.origin.coords.into(),
            dims: self.dims,
            slots,
            bricks,
        }
    }

    /// Rebuilds a model from parts, checking that they agree.
    pub fn from_parts(parts: &WorldParts) -> Result<Self, WorldError> {
        let bad = |m: String| WorldError::BadSnapshot(m);
        let mut model = WorldModel::with_dims(Point3::from(parts.origin), parts.dims, parts.resolution)?;
        if parts.slots.len() != model.grid.slots.len() {
            return Err(bad(format!(
                "{} slots for {} bricks",
                parts.slots.len(),
                model.grid.slots.len()
            )));
        }
        if !parts.bricks.len().is_multiple_of(16) {
            return Err(bad("brick words are not whole bricks".into()));
        }
        let dense = parts.bricks.len() / 16;
        let mut grid = BrickGrid::new(model.grid.brick_dims);
        let mut counts = StateCounts::default();
        for (slot, &value) in parts.slots.iter().enumerate() {
            if value < 3 {
                grid.slots[slot] = value;
                counts.0[value as usize] += u64::from(BRICK * BRICK * BRICK);
            } else {
                let n = (value - 3) as usize;
                if n >= dense || n != grid.bricks.len() {
                    return Err(bad(format!("slot {slot} names brick {n} out of order or range")));
                }
                let mut brick: Brick = [0; 16];
                brick.copy_from_slice(&parts.bricks[n * 16..n * 16 + 16]);
                if brick.iter().any(|w| (w & (w >> 1) & 0x5555_5555_5555_5555) != 0) {
                    return Err(bad(format!("brick {n} holds an invalid state code")));
                }
                let c = super::bricks::brick_counts(&brick);
                for (total, n) in counts.0.iter_mut().zip(c) {
                    *total += n;
                }
                grid.bricks.push(brick);
                grid.slots[slot] = value;
            }
        }
        if grid.bricks.len() != dense {
            return Err(bad("bricks that no slot names".into()));
        }
        grid.counts = counts;
        model.grid = grid;
        Ok(model)
    }
}
