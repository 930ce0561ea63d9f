//! What is known of one voxel.

/// A voxel is unknown, known free or known occupied (2 bits).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum VoxelState {
    /// Never observed (or hidden since the last move).
    Unknown = 0,
    /// Observed empty.
    Free = 1,
    /// Observed or stamped as part of an object.
    Occupied = 2,
}

impl VoxelState {
    /// The 2-bit code.
    pub fn code(self) -> u64 {
        self as u64
    }

    /// The state of a 2-bit code (3 reads as occupied; it is never written).
    #[inline]
    pub fn from_code(code: u64) -> Self {
        match code & 3 {
            0 => VoxelState::Unknown,
            1 => VoxelState::Free,
            _ => VoxelState::Occupied,
        }
    }

    /// All three, in code order.
    pub const ALL: [VoxelState; 3] = [VoxelState::Unknown, VoxelState::Free, VoxelState::Occupied];
}

/// Voxels per state, indexed by code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StateCounts(pub [u64; 3]);

impl StateCounts {
    /// Unknown voxels.
    pub fn unknown(&self) -> u64 {
        self.0[0]
    }
    /// Free voxels.
    pub fn free(&self) -> u64 {
        self.0[1]
    }
    /// Occupied voxels.
    pub fn occupied(&self) -> u64 {
        self.0[2]
    }
    /// All voxels.
    pub fn total(&self) -> u64 {
        self.0.iter().sum()
    }
}
