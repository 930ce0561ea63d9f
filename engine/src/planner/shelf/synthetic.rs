//! Scenes built in code with known answers, for tests and benchmarks: a world model over a
//! shelf in which the voxels inside the objects are occupied, those in their shadows (seen
//! from the camera) unknown, and the rest free, exactly as a perfect sensor would leave it.

use super::geometry::Slab;
use super::scene::ShelfObject;
use crate::math::{Isometry3, Point2, Point3, Vector3};
use crate::world::{VoxelState, WorldError, WorldModel};

/// A camera `height` metres above the support origin, looking along +y pitched down by
/// `pitch_deg`, as `model_from_camera` (camera optical frame: x right, y down, z forward).
pub fn camera_over_support(height: f32, pitch_deg: f32) -> Isometry3 {
    let p = pitch_deg.to_radians();
    let forward = Vector3::new(0.0, p.cos(), -p.sin());
    let right = Vector3::x();
    let down = forward.cross(&right);
    let rotation =
        nalgebra::Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[right, down, forward]));
    Isometry3::from_parts(
        nalgebra::Translation3::new(0.0, 0.0, height),
        nalgebra::UnitQuaternion::from_rotation_matrix(&rotation),
    )
}

/// The world model a perfect sensor at `model_from_camera` would build of `objects` on a
/// support spanning `extent`, up to `top` metres, at `resolution`.
pub fn synthetic_world(
    objects: &[ShelfObject],
    extent: (Point2, Point2),
    top: f32,
    model_from_camera: &Isometry3,
    resolution: f32,
) -> Result<WorldModel, WorldError> {
    let (lo, hi) = extent;
    let mut model = WorldModel::new(
        Point3::new(lo.x, lo.y, 0.0),
        Point3::new(hi.x, hi.y, top),
        resolution,
    )?;
    let eye = model_from_camera * Point3::origin();
    let boxes: Vec<_> = objects.iter().map(|o| o.upright(&o.footprint)).collect();
    let slabs: Vec<Slab> = boxes.iter().map(Slab::from).collect();
    let dims = model.dims();
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let c = model.center([x, y, z]);
                let state = if boxes.iter().any(|b| b.contains(&c)) {
                    VoxelState::Occupied
                } else if slabs.iter().any(|s| s.hit(&eye, &c)) {
                    VoxelState::Unknown
                } else {
                    VoxelState::Free
                };
                model.set([x, y, z], state);
            }
        }
    }
    Ok(model)
}
