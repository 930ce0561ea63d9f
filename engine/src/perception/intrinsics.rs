//! Pinhole intrinsics of an organized cloud, estimated from the cloud itself: each valid
//! pixel (u, v) with point (x, y, z) gives u = fx x/z + cx and v = fy y/z + cy, solved by
//! least squares.

use super::cloud::CameraCloud;
use crate::math::Point3;

/// A pinhole camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Image width, pixels.
    pub width: usize,
    /// Image height, pixels.
    pub height: usize,
    /// Focal lengths, pixels.
    pub fx: f32,
    /// Focal lengths, pixels.
    pub fy: f32,
    /// Principal point, pixels.
    pub cx: f32,
    /// Principal point, pixels.
    pub cy: f32,
}

impl Intrinsics {
    /// A Kinect-class 640 x 480 camera (fx = fy = 525).
    pub const KINECT: Intrinsics = Intrinsics {
        width: 640,
        height: 480,
        fx: 525.0,
        fy: 525.0,
        cx: 319.5,
        cy: 239.5,
    };

    /// The pixel a camera-frame point falls on (may lie outside the image), or `None`
    /// behind the camera.
    pub fn project(&self, p: &Point3) -> Option<(f32, f32)> {
        (p.z > 1e-4).then(|| (self.fx * p.x / p.z + self.cx, self.fy * p.y / p.z + self.cy))
    }
}

/// Solves `a = f * t + c` by least squares over `(t, a)` pairs.
fn line_fit(pairs: impl Iterator<Item = (f64, f64)>) -> Option<(f64, f64)> {
    let (mut n, mut st, mut sa, mut stt, mut sta) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (t, a) in pairs {
        n += 1.0;
        st += t;
        sa += a;
        stt += t * t;
        sta += t * a;
    }
    let det = n * stt - st * st;
    if n < 2.0 || det.abs() < 1e-12 {
        return None;
    }
    let f = (n * sta - st * sa) / det;
    Some((f, (sa - f * st) / n))
}

/// Estimates the intrinsics of an organized cloud; `None` when unorganized or too sparse.
pub fn estimate_intrinsics(cloud: &CameraCloud) -> Option<Intrinsics> {
    if !cloud.is_organized() {
        return None;
    }
    let w = cloud.width;
    let valid = || {
        cloud
            .points
            .iter()
            .enumerate()
            .step_by(31)
            .filter(|(_, p)| p.z.is_finite() && p.z > 1e-3)
    };
    let (fx, cx) = line_fit(valid().map(|(i, p)| (f64::from(p.x / p.z), (i % w) as f64)))?;
    let (fy, cy) = line_fit(valid().map(|(i, p)| (f64::from(p.y / p.z), (i / w) as f64)))?;
    Some(Intrinsics {
        width: w,
        height: cloud.height,
        fx: fx as f32,
        fy: fy as f32,
        cx: cx as f32,
        cy: cy as f32,
    })
}
