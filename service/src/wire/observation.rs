//! An observation from the bus as the engine's: the camera pose, the intrinsics and the
//! workspace checked, the cloud borrowed.

use rummage_engine::scene::Observation;
use rummage_schemas::bus::ObservationPut;

use super::cloud::raw_cloud;
use super::scene::{intrinsics, isometry};
use crate::math::Point3;
use crate::perception::Workspace;

/// Why an observation's parameters are refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ObservationError {
    /// The camera pose has a non-finite value or a quaternion that is not unit.
    #[error("world_from_camera is not a finite unit-quaternion pose")]
    Pose,
    /// The intrinsics are not a usable pinhole camera.
    #[error("intrinsics need positive focal lengths and image size")]
    Intrinsics,
    /// The workspace is not a box.
    #[error("workspace {min:?}..{max:?} is not a finite box (min below max, under 20 m a side)")]
    Workspace {
        /// Its lower corner.
        min: [f32; 3],
        /// Its upper corner.
        max: [f32; 3],
    },
}

/// The longest side of a workspace box, metres.
const MAX_WORKSPACE_SIDE: f32 = 20.0;

/// `put` as the engine's observation.
pub fn observation(put: &ObservationPut) -> Result<Observation<'_>, ObservationError> {
    let world_from_camera = match &put.world_from_camera {
        Some(p) => Some(isometry(p).ok_or(ObservationError::Pose)?),
        None => None,
    };
    let intrinsics = match &put.intrinsics {
        Some(k) => Some(intrinsics(k).ok_or(ObservationError::Intrinsics)?),
        None => None,
    };
    let workspace = match &put.workspace {
        None => None,
        Some(w) => {
            let ok = w.min.iter().chain(&w.max).all(|v| v.is_finite())
                && w.min.iter().zip(&w.max).all(|(a, b)| a < b)
                && w.min.iter().zip(&w.max).all(|(a, b)| b - a <= MAX_WORKSPACE_SIDE);
            if !ok {
                return Err(ObservationError::Workspace {
                    min: w.min,
                    max: w.max,
                });
            }
            Some(Workspace::Box {
                min: Point3::from(w.min),
                max: Point3::from(w.max),
            })
        }
    };
    Ok(Observation {
        sequence: put.sequence,
        sequence_rule: Default::default(),
        cloud: raw_cloud(&put.cloud),
        world_from_camera,
        intrinsics,
        workspace,
    })
}
