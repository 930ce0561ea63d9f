//! What the daemon keeps of a scene, to and from its wire form: poses, intrinsics and
//! object boxes.

use rummage_schemas::bus::{CameraIntrinsics, Pose3};
use rummage_schemas::perception::ObjectInfo;

use crate::math::{Isometry3, Point3, UnitQuaternion, Vector3};
use crate::perception::{Intrinsics, ObjectBox};

/// A pose on the wire.
pub fn pose3(pose: &Isometry3) -> Pose3 {
    let t = pose.translation.vector;
    let q = pose.rotation.coords;
    Pose3 {
        translation: [t.x, t.y, t.z].map(f64::from),
        rotation_xyzw: [q.x, q.y, q.z, q.w].map(f64::from),
    }
}

/// The pose a wire pose names, or `None` if it is not finite or its quaternion is not
/// (within 1%) of unit length.
pub fn isometry(pose: &Pose3) -> Option<Isometry3> {
    let [x, y, z, w] = pose.rotation_xyzw.map(|v| v as f32);
    let t = pose.translation.map(|v| v as f32);
    if !(t.iter().chain(&[x, y, z, w]).all(|v| v.is_finite())) {
        return None;
    }
    let q = nalgebra::Quaternion::new(w, x, y, z);
    if (q.norm() - 1.0).abs() > 0.01 {
        return None;
    }
    Some(Isometry3::from_parts(
        Vector3::from(t).into(),
        UnitQuaternion::from_quaternion(q),
    ))
}

/// Intrinsics on the wire.
pub fn camera_intrinsics(k: &Intrinsics) -> CameraIntrinsics {
    CameraIntrinsics {
        width: k.width as u32,
        height: k.height as u32,
        fx: k.fx,
        fy: k.fy,
        cx: k.cx,
        cy: k.cy,
    }
}

/// The intrinsics a wire form names, or `None` if they are not a usable pinhole camera.
pub fn intrinsics(k: &CameraIntrinsics) -> Option<Intrinsics> {
    let finite = [k.fx, k.fy, k.cx, k.cy].iter().all(|v| v.is_finite());
    (finite && k.fx > 0.0 && k.fy > 0.0 && k.width > 0 && k.height > 0).then_some(Intrinsics {
        width: k.width as usize,
        height: k.height as usize,
        fx: k.fx,
        fy: k.fy,
        cx: k.cx,
        cy: k.cy,
    })
}

/// An object box back from its wire form.
pub fn object_box(o: &ObjectInfo) -> ObjectBox {
    ObjectBox {
        id: o.id,
        center: Point3::from(o.center),
        size: Vector3::from(o.size),
        yaw: o.yaw,
        points: o.points,
        colour: o.colour,
        colours: Default::default(),
        depth_extended: o.depth_extended,
        extended_to_support: o.extended_to_support,
        graspable: o.graspable,
        occluded_by: o.occluded_by.clone(),
        movable: o.movable,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::object_info;

    #[test]
    fn poses_round_trip() {
        let pose = Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.2, 0.1, -0.4));
        let back = isometry(&pose3(&pose)).unwrap();
        assert!((back.to_homogeneous() - pose.to_homogeneous()).abs().max() < 1e-6);
        let mut bad = pose3(&pose);
        bad.rotation_xyzw = [0.0, 0.0, 0.0, 2.0];
        assert_eq!(isometry(&bad), None);
        bad.rotation_xyzw = [f64::NAN, 0.0, 0.0, 1.0];
        assert_eq!(isometry(&bad), None);
    }

    #[test]
    fn objects_round_trip() {
        let o = ObjectBox {
            id: 3,
            center: Point3::new(0.1, 0.2, 0.05),
            size: Vector3::new(0.05, 0.06, 0.1),
            yaw: 0.3,
            points: 900,
            colour: Some([1, 2, 3]),
            // Not on the wire: a box back from its wire form has none.
            colours: Default::default(),
            depth_extended: true,
            extended_to_support: false,
            graspable: true,
            occluded_by: vec![1],
            movable: false,
        };
        assert_eq!(object_box(&object_info(&o)), o);
    }
}
