//! A tiny ray caster for known-answer tests: axis-aligned boxes in a world frame (z up),
//! seen by a pinhole camera, rendered into an organized x, y, z, rgb cloud with depth noise.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::math::{Isometry3, Point3, Vector3};
use crate::perception::XyzRgbCloud;

/// An axis-aligned box, world frame.
#[derive(Debug, Clone, Copy)]
pub struct Solid {
    pub min: Point3,
    pub max: Point3,
    pub rgb: [u8; 3],
}

/// A pinhole camera at `eye`, looking along world +y pitched down by `pitch_deg` and rolled
/// by `roll_deg` about its view axis.
pub fn camera(eye: Point3, pitch_deg: f32, roll_deg: f32) -> Isometry3 {
    let (p, r) = (pitch_deg.to_radians(), roll_deg.to_radians());
    let forward = Vector3::new(0.0, p.cos(), -p.sin());
    let right0 = Vector3::x();
    let down0 = forward.cross(&right0);
    let right = right0 * r.cos() + down0 * r.sin();
    let down = forward.cross(&right);
    let rotation =
        nalgebra::Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[right, down, forward]));
    Isometry3::from_parts(
        nalgebra::Translation3::from(eye.coords),
        nalgebra::UnitQuaternion::from_rotation_matrix(&rotation),
    )
}

fn hit(solid: &Solid, origin: &Point3, dir: &Vector3) -> Option<f32> {
    let (mut t0, mut t1) = (0.0f32, f32::INFINITY);
    for k in 0..3 {
        if dir[k].abs() < 1e-12 {
            if origin[k] < solid.min[k] || origin[k] > solid.max[k] {
                return None;
            }
            continue;
        }
        let (a, b) = (
            (solid.min[k] - origin[k]) / dir[k],
            (solid.max[k] - origin[k]) / dir[k],
        );
        t0 = t0.max(a.min(b));
        t1 = t1.min(a.max(b));
    }
    (t0 <= t1 && t0 > 1e-6).then_some(t0)
}

/// Renders `solids` from `world_from_camera` at `width` x `height` (fx = fy = 0.82 width,
/// about a Kinect's 58° horizontal view), with Kinect-like depth noise when `noise`.
pub fn render(
    solids: &[Solid],
    world_from_camera: &Isometry3,
    width: u32,
    height: u32,
    noise: bool,
    seed: u64,
) -> XyzRgbCloud {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let f = 0.82 * width as f32;
    let (cx, cy) = (width as f32 / 2.0 - 0.5, height as f32 / 2.0 - 0.5);
    let origin = world_from_camera * Point3::origin();
    let mut data = Vec::with_capacity((width * height * 16) as usize);
    for v in 0..height {
        for u in 0..width {
            let ray_cam = Vector3::new((u as f32 - cx) / f, (v as f32 - cy) / f, 1.0);
            let dir = world_from_camera * ray_cam;
            let nearest = solids
                .iter()
                .filter_map(|s| hit(s, &origin, &dir).map(|t| (t, s.rgb)))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            let (p, rgb) = match nearest {
                Some((t, rgb)) if t < 4.0 => {
                    let mut z = t; // ray_cam has z = 1, so t is the depth
                    if noise {
                        let sigma = 0.0012 + 0.0019 * (z - 0.4).powi(2);
                        let (a, b): (f32, f32) = (rng.random_range(1e-6..1.0), rng.random_range(0.0..1.0));
                        z += sigma * (-2.0 * a.ln()).sqrt() * (std::f32::consts::TAU * b).cos();
                    }
                    (ray_cam * z, rgb)
                }
                _ => (Vector3::repeat(f32::NAN), [0, 0, 0]),
            };
            for c in p.iter() {
                data.extend(c.to_le_bytes());
            }
            let packed = u32::from(rgb[0]) << 16 | u32::from(rgb[1]) << 8 | u32::from(rgb[2]);
            data.extend(packed.to_le_bytes());
        }
    }
    XyzRgbCloud { height, width, data }
}

/// A board (the support) of `x` by `y` metres, its top at z = 0, front edge at y = 0.
pub fn board(x: f32, y: f32) -> Solid {
    Solid {
        min: Point3::new(-x / 2.0, 0.0, -0.02),
        max: Point3::new(x / 2.0, y, 0.0),
        rgb: [200, 200, 200],
    }
}

/// A box standing on the support: centre x, y, footprint and height.
pub fn block(x: f32, y: f32, dx: f32, dy: f32, h: f32, rgb: [u8; 3]) -> Solid {
    Solid {
        min: Point3::new(x - dx / 2.0, y - dy / 2.0, 0.0),
        max: Point3::new(x + dx / 2.0, y + dy / 2.0, h),
        rgb,
    }
}
