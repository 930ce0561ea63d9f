//! What the world model refuses.

use thiserror::Error;

/// A world model that cannot be built or changed as asked.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WorldError {
    /// The resolution is not a positive, finite length.
    #[error("resolution {0} m is not a positive length")]
    BadResolution(f32),
    /// The bounds are empty, inverted or not finite.
    #[error("world bounds {min:?}..{max:?} are empty or not finite")]
    BadBounds {
        /// Lower corner.
        min: [f32; 3],
        /// Upper corner.
        max: [f32; 3],
    },
    /// More voxels than the model allows (default cap: 2^31).
    #[error("{voxels} voxels exceed the cap of {cap} (a coarser resolution or smaller workspace)")]
    TooLarge {
        /// Voxels asked for.
        voxels: u64,
        /// The cap.
        cap: u64,
    },
    /// A snapshot's sizes disagree with each other.
    #[error("inconsistent snapshot: {0}")]
    BadSnapshot(String),
}
