//! The math aliases every layer uses (f32, as the clouds are), in one place.

/// A point.
pub type Point3 = nalgebra::Point3<f32>;
/// A direction or displacement.
pub type Vector3 = nalgebra::Vector3<f32>;
/// A unit-length direction.
pub type UnitVector3 = nalgebra::Unit<Vector3>;
/// A rigid transform, named `<to>_from_<from>` in values.
pub type Isometry3 = nalgebra::Isometry3<f32>;
/// A rotation.
pub type UnitQuaternion = nalgebra::UnitQuaternion<f32>;
/// A point on the support plane (support-frame x, y).
pub type Point2 = nalgebra::Point2<f32>;
/// A 2D direction.
pub type Vector2 = nalgebra::Vector2<f32>;
/// A 3x3 matrix (covariances, rotations).
pub type Matrix3 = nalgebra::Matrix3<f32>;
