//! The world model on the wire: a compact snapshot that restores bit-identically, and the
//! summary `rummage map` prints.

use serde::{Deserialize, Serialize};

/// A world model snapshot (bincode), canonical: equal models give equal bytes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct WorldSnapshot {
    /// [`crate::PROTOCOL_VERSION`] when written.
    pub version: u16,
    /// Voxel edge, metres.
    pub resolution: f32,
    /// Corner of voxel (0, 0, 0), model (support) frame.
    pub origin: [f32; 3],
    /// Voxels along x, y, z (multiples of 8).
    pub dims: [u32; 3],
    /// Per 8 x 8 x 8 brick, x fastest then y then z over the brick grid (`dims / 8`
    /// bricks along each axis): 0 unknown, 1 free, 2 occupied (uniform), or 3 + n for dense
    /// brick n.
    pub slots: Vec<u32>,
    /// Dense bricks, 16 words each: voxel (x, y, z) of a brick, each 0..8, is number
    /// x + 8 y + 64 z, held in word number / 32 at bits 2 (number % 32) and up; 0 unknown,
    /// 1 free, 2 occupied. In JSON, base64 of the words' little-endian bytes (128 bytes a
    /// brick), so that every language reads them exactly.
    #[serde(with = "crate::words")]
    #[schemars(with = "String")]
    pub bricks: Vec<u64>,
}

/// Voxels per state.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct VoxelCounts {
    /// Known free.
    pub free: u64,
    /// Known occupied.
    pub occupied: u64,
    /// Neither.
    pub unknown: u64,
}

/// The report of `rummage map --json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct MapReport {
    /// Voxel edge, metres.
    pub resolution: f32,
    /// Voxels along x, y, z.
    pub dims: [u32; 3],
    /// Voxels per state after every file was integrated.
    pub voxels: VoxelCounts,
    /// Voxels whose state the integrations changed.
    pub changed: u64,
    /// Median time to integrate all the files, milliseconds (over `--repeat`).
    pub integrate_ms_median: f64,
    /// Bytes the voxel store holds.
    pub memory_bytes: usize,
}
