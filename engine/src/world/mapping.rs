//! Mapping a scene from its clouds: the model frame is the support frame of the first
//! cloud (z up), the bounds are what that cloud shows of the workspace (and its camera),
//! and every cloud is integrated by its camera pose.

use super::error::WorldError;
use super::integrate::{SensorModel, integrate};
use super::model::WorldModel;
use crate::math::{Isometry3, Point3, Vector3};
use crate::perception::{CameraCloud, Perception, PerceptionConfig, PerceptionError, crop, perceive_decoded};

/// Why a scene could not be mapped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MapError {
    /// No cloud was given.
    #[error("no cloud to map")]
    NoClouds,
    /// Poses and clouds disagree in number.
    #[error("{poses} camera poses for {clouds} clouds")]
    PoseCount {
        /// Poses given.
        poses: usize,
        /// Clouds given.
        clouds: usize,
    },
    /// The first cloud has no usable support.
    #[error("{0}")]
    Perception(#[from] PerceptionError),
    /// The model refused its bounds.
    #[error("{0}")]
    World(#[from] WorldError),
}

/// The frame and bounds of a scene, from its first cloud.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneFrame {
    /// Perception of the first cloud (its support frame is the model frame).
    pub perception: Perception,
    /// Per cloud: the model (support) frame from its camera.
    pub model_from_camera: Vec<Isometry3>,
    /// Lower corner of the model.
    pub min: Point3,
    /// Upper corner of the model.
    pub max: Point3,
}

/// Frames `clouds` seen from `world_from_camera` (one pose per cloud in a common world
/// frame whose +z is up; `None`: one camera that did not move, "up" its -y), with bounds
/// one `margin` wider than the first cloud's workspace and camera.
pub fn scene_frame(
    clouds: &[CameraCloud],
    world_from_camera: Option<&[Isometry3]>,
    config: &PerceptionConfig,
    margin: f32,
) -> Result<SceneFrame, MapError> {
    let first = clouds.first().ok_or(MapError::NoClouds)?;
    let fixed = vec![Isometry3::identity(); clouds.len()];
    let poses = world_from_camera.unwrap_or(&fixed);
    if poses.len() != clouds.len() {
        return Err(MapError::PoseCount {
            poses: poses.len(),
            clouds: clouds.len(),
        });
    }
    let config = PerceptionConfig {
        world_from_camera: world_from_camera.map(|_| poses[0]),
        ..config.clone()
    };
    let perception = perceive_decoded(first, &config)?;
    frame_of(perception, clouds, poses, &config, margin)
}

/// [`scene_frame`] for a first cloud already perceived with `config` (its camera pose, if
/// any, in `config.world_from_camera`).
pub fn frame_of(
    perception: Perception,
    clouds: &[CameraCloud],
    world_from_camera: &[Isometry3],
    config: &PerceptionConfig,
    margin: f32,
) -> Result<SceneFrame, MapError> {
    let first = clouds.first().ok_or(MapError::NoClouds)?;
    if world_from_camera.len() != clouds.len() {
        return Err(MapError::PoseCount {
            poses: world_from_camera.len(),
            clouds: clouds.len(),
        });
    }
    let support_from_camera0 = perception.frame.support_from_camera;
    let support_from_world = support_from_camera0 * world_from_camera[0].inverse();
    let model_from_camera = world_from_camera.iter().map(|w| support_from_world * w).collect();
    let cropped = crop(first, &config.workspace, config.world_from_camera.as_ref())?;
    let camera = perception.frame.camera_in_support();
    let (mut min, mut max) = (camera, camera);
    for &i in &cropped {
        let p = support_from_camera0 * first.points[i as usize];
        min = min.inf(&p);
        max = max.sup(&p);
    }
    let pad = Vector3::repeat(margin);
    Ok(SceneFrame {
        perception,
        model_from_camera,
        min: min - pad,
        max: max + pad,
    })
}

/// A fresh model over `frame` at `resolution` with every cloud integrated in order;
/// returns it and the voxels the integrations changed.
pub fn map_clouds(
    frame: &SceneFrame,
    clouds: &[CameraCloud],
    resolution: f32,
    sensor: &SensorModel,
) -> Result<(WorldModel, u64), MapError> {
    let mut model = WorldModel::new(frame.min, frame.max, resolution)?;
    let mut changed = 0;
    for (cloud, pose) in clouds.iter().zip(&frame.model_from_camera) {
        changed += integrate(&mut model, cloud, pose, None, sensor).changed();
    }
    Ok((model, changed))
}
