//! What can go wrong between a cloud and the objects on its support.

use thiserror::Error;

/// A cloud that perception cannot use.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PerceptionError {
    /// The PointCloud2 layout is inconsistent (sizes, offsets, data length).
    #[error("malformed cloud: {0}")]
    MalformedCloud(String),
    /// A coordinate field is missing or not a float.
    #[error("cloud field `{field}`: {problem}")]
    BadField {
        /// x, y or z.
        field: &'static str,
        /// What is wrong with it.
        problem: String,
    },
    /// More points than the configured cap.
    #[error("cloud of {points} points exceeds the cap of {cap}")]
    TooManyPoints {
        /// Points in the cloud.
        points: usize,
        /// The cap.
        cap: usize,
    },
    /// Every point is NaN or infinite.
    #[error("the cloud has no valid points ({total} points, all NaN or infinite)")]
    NoValidPoints {
        /// Points in the cloud.
        total: usize,
    },
    /// No valid point lies inside the workspace.
    #[error("no valid point lies inside the workspace ({valid} valid points outside it)")]
    EmptyWorkspace {
        /// Valid points in the cloud.
        valid: usize,
    },
    /// The workspace box is empty or inverted.
    #[error("the workspace box is empty: min {min:?} is not below max {max:?}")]
    BadWorkspace {
        /// Lower corner.
        min: [f32; 3],
        /// Upper corner.
        max: [f32; 3],
    },
    /// No plane facing up (within the configured angle) has enough inliers.
    #[error("no support plane found: no plane within {max_tilt_deg}° of up has {min_inliers} inliers")]
    NoSupportPlane {
        /// The largest tilt from "up" accepted.
        max_tilt_deg: f32,
        /// Inliers required.
        min_inliers: usize,
    },
}
