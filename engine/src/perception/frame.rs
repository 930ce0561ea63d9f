//! The support frame every later stage works in: z along the support normal (towards the
//! camera's side), y along the camera's viewing direction projected on the plane (away from
//! the camera), x = y × z, origin at the camera centre projected onto the plane.

use nalgebra::{Matrix3, Rotation3, Translation3};

use super::plane::Plane;
use crate::math::{Isometry3, Point3, UnitQuaternion, Vector3};

/// The support frame, as a transform from the camera frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportFrame {
    /// Maps camera-frame points into the support frame.
    pub support_from_camera: Isometry3,
}

impl SupportFrame {
    /// The frame of `plane` (in the camera frame) for a camera looking along its +z.
    pub fn new(plane: &Plane) -> Self {
        let z = plane.normal;
        let view = Vector3::z();
        let mut y = view - z * view.dot(&z);
        if y.norm() < 1e-6 {
            // Looking straight at the plane: take the camera's "up" (-y) projected instead.
            let up = -Vector3::y();
            y = up - z * up.dot(&z);
        }
        let y = y.normalize();
        let x = y.cross(&z);
        // Rows are the support axes in camera coordinates.
        let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_rows(&[
            x.transpose(),
            y.transpose(),
            z.transpose(),
        ]));
        let origin_in_camera = Point3::from(-z * plane.offset);
        let rotation = UnitQuaternion::from_rotation_matrix(&rotation);
        let translation = -(rotation * origin_in_camera.coords);
        Self {
            support_from_camera: Isometry3::from_parts(Translation3::from(translation), rotation),
        }
    }

    /// The camera centre in the support frame (x = y = 0, z = height above the support).
    pub fn camera_in_support(&self) -> Point3 {
        self.support_from_camera * Point3::origin()
    }

    /// Maps a camera-frame point into the support frame.
    pub fn to_support(&self, point_in_camera: &Point3) -> Point3 {
        self.support_from_camera * point_in_camera
    }

    /// Maps a support-frame point into the camera frame.
    pub fn to_camera(&self, point_in_support: &Point3) -> Point3 {
        self.support_from_camera.inverse_transform_point(point_in_support)
    }
}
