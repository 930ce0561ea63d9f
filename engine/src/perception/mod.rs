//! Perception (paper V-A): from one point cloud to the support frame and the objects on it.

mod cloud;
mod cluster;
mod colours;
mod config;
mod crop;
mod error;
mod footprint;
mod frame;
mod intrinsics;
mod objects;
mod parts;
mod passes;
mod pipeline;
mod plane;
mod raw;
mod support;
mod voxel;

pub use cloud::{CameraCloud, decode, decode_strided};
pub use colours::{COLOUR_BINS, COLOUR_LEVELS, ColourHistogram};
pub use config::{PerceptionConfig, PlaneConfig, Workspace};
pub use crop::crop;
pub use error::PerceptionError;
pub use footprint::{Rectangle, convex_hull, footprint_yaw, min_area_rectangle};
pub use frame::SupportFrame;
pub use intrinsics::{Intrinsics, estimate_intrinsics};
pub use objects::ObjectBox;
pub use pipeline::{
    Perception, StageTimings, Supported, perceive, perceive_decoded, perceive_support, perceive_tracked,
};
pub use plane::{Plane, PlaneTrack, PlaneTracks, TRACK_HOLDS, fit_least_squares};
pub use raw::{RawCloud, RawField, XyzRgbCloud, datatype};

#[cfg(test)]
mod tests;
