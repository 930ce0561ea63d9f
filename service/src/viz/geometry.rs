//! Engine poses, points and colours as Foxglove's message fields.

use foxglove::messages::{Color, Point3, Pose, Quaternion, Timestamp, Vector3};
use rummage_engine::math::{self, Isometry3, UnitQuaternion};

/// A pose.
pub fn pose(p: &Isometry3) -> Pose {
    let t = p.translation.vector;
    let q = p.rotation;
    Pose {
        position: Some(vector3(t.x, t.y, t.z)),
        orientation: Some(Quaternion {
            x: f64::from(q.i),
            y: f64::from(q.j),
            z: f64::from(q.k),
            w: f64::from(q.w),
        }),
    }
}

/// A pose at `center`, turned by `yaw` about z.
pub fn yaw_pose(center: [f32; 3], yaw: f32) -> Pose {
    pose(&Isometry3::from_parts(
        math::Vector3::from(center).into(),
        UnitQuaternion::from_axis_angle(&math::Vector3::z_axis(), yaw),
    ))
}

/// A vector.
pub fn vector3(x: f32, y: f32, z: f32) -> Vector3 {
    Vector3 {
        x: f64::from(x),
        y: f64::from(y),
        z: f64::from(z),
    }
}

/// A point.
pub fn point3(p: [f32; 3]) -> Point3 {
    Point3 {
        x: f64::from(p[0]),
        y: f64::from(p[1]),
        z: f64::from(p[2]),
    }
}

/// An 8-bit colour with an opacity in 0..=1.
pub fn colour(rgb: [u8; 3], alpha: f64) -> Color {
    Color {
        r: f64::from(rgb[0]) / 255.0,
        g: f64::from(rgb[1]) / 255.0,
        b: f64::from(rgb[2]) / 255.0,
        a: alpha,
    }
}

/// A time, nanoseconds since the Unix epoch.
pub fn timestamp(ns: u64) -> Timestamp {
    let sec = u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX);
    Timestamp::new(sec, (ns % 1_000_000_000) as u32)
}

/// Nanoseconds since the Unix epoch, now.
pub fn now_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn issue_18_a_yaw_pose_turns_about_z() {
        let p = yaw_pose([1.0, 2.0, 3.0], std::f32::consts::FRAC_PI_2);
        let q = p.orientation.unwrap();
        assert!((q.z - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-6 && q.x.abs() < 1e-9);
        assert_eq!(p.position.unwrap().y, 2.0);
        let t = timestamp(3_000_000_007);
        assert_eq!((t.sec(), t.nsec()), (3, 7));
    }
}
