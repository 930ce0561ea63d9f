//! The simulated RGB-D camera: ray casting the true scene (parry3d) into an organized
//! cloud with colour and Kinect-like depth noise, σ = 0.0012 + 0.0019 (z − 0.4)² m.

use parry3d::math::{Isometry, Point, Vector};
use parry3d::query::Ray;
use parry3d::shape::{Cuboid, SharedShape};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rummage_schemas::cloud::{PointCloud2, PointField, datatype};

use super::shelf::SimShelf;
use crate::math::{Isometry3, Matrix3, UnitQuaternion, Vector3};
use crate::perception::Intrinsics;

/// A pinhole RGB-D camera in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimCamera {
    /// Image width, pixels (default 640).
    pub width: usize,
    /// Image height, pixels (default 480).
    pub height: usize,
    /// Horizontal field of view, degrees (default 58).
    pub hfov_deg: f32,
    /// The camera in the world (camera frame: x right, y down, z forward).
    pub world_from_camera: Isometry3,
    /// Points farther than this are invalid, metres (default 3.5).
    pub max_range: f32,
    /// Depth noise on or off.
    pub noise: bool,
}

/// The shelf board's colour.
const FLOOR_COLOUR: [u8; 3] = [200, 190, 170];
const WALL_COLOUR: [u8; 3] = [235, 235, 230];

/// What a pixel saw.
pub const SAW_NOTHING: i16 = -1;
/// The support or a wall.
pub const SAW_SHELF: i16 = -2;

impl SimCamera {
    /// A camera `distance` metres in front of the shelf's front edge, `height` above the
    /// support, looking into the shelf pitched down by `pitch_deg`.
    pub fn in_front(distance: f32, height: f32, pitch_deg: f32) -> Self {
        let p = pitch_deg.to_radians();
        let x = Vector3::x();
        let z = Vector3::new(0.0, p.cos(), -p.sin());
        let y = z.cross(&x);
        let rotation = UnitQuaternion::from_matrix(&Matrix3::from_columns(&[x, y, z]));
        Self {
            width: 640,
            height: 480,
            hfov_deg: 58.0,
            world_from_camera: Isometry3::from_parts(Vector3::new(0.0, -distance, height).into(), rotation),
            max_range: 3.5,
            noise: true,
        }
    }

    /// Its pinhole intrinsics.
    pub fn intrinsics(&self) -> Intrinsics {
        let fx = (self.width as f32 / 2.0) / (self.hfov_deg.to_radians() / 2.0).tan();
        Intrinsics {
            width: self.width,
            height: self.height,
            fx,
            fy: fx,
            cx: (self.width as f32 - 1.0) / 2.0,
            cy: (self.height as f32 - 1.0) / 2.0,
        }
    }

    /// Kinect-like depth noise at depth `z`, metres.
    pub fn sigma(z: f32) -> f32 {
        0.0012 + 0.0019 * (z - 0.4) * (z - 0.4)
    }

    /// Renders `shelf`: an organized cloud (x, y, z, rgb) in the camera frame, and what
    /// each pixel saw (object index, [`SAW_SHELF`] or [`SAW_NOTHING`]). Noise from `seed`.
    pub fn render(&self, shelf: &SimShelf, seed: u64) -> Rendered {
        let mut targets: Vec<(SharedShape, Isometry<f32>, [u8; 3], i16)> = Vec::new();
        // The support: the shelf's board, 2 cm thick, its top at z = 0, its front edge at
        // y = 0 (beyond it the camera sees nothing: invalid points).
        let size = shelf.size;
        targets.push((
            SharedShape::new(Cuboid::new(Vector::new(
                size.width / 2.0 + super::shelf::WALL,
                size.depth / 2.0 + super::shelf::WALL / 2.0,
                0.01,
            ))),
            Isometry::translation(0.0, size.depth / 2.0 + super::shelf::WALL / 2.0, -0.01),
            FLOOR_COLOUR,
            SAW_SHELF,
        ));
        for (shape, pose) in shelf.walls() {
            targets.push((shape, pose, WALL_COLOUR, SAW_SHELF));
        }
        for (i, o) in shelf.objects.iter().enumerate() {
            targets.push((o.solid.shape(), o.pose(), o.colour, i as i16));
        }
        // Bounding spheres: most rays miss most objects.
        let spheres: Vec<(Vector3, f32)> = targets
            .iter()
            .map(|(shape, pose, _, _)| {
                let aabb = shape.compute_aabb(pose);
                let centre = (aabb.mins.coords + aabb.maxs.coords) / 2.0;
                (centre, (aabb.maxs - aabb.mins).norm() / 2.0)
            })
            .collect();
        let k = self.intrinsics();
        let origin = self.world_from_camera.translation.vector;
        let rotation = self.world_from_camera.rotation;
        let (width, height) = (self.width, self.height);
        let pixel = |u: usize, v: usize, rng: &mut ChaCha8Rng| {
            // Unnormalised with z = 1: the time of impact is the depth.
            let dir_cam = Vector3::new((u as f32 - k.cx) / k.fx, (v as f32 - k.cy) / k.fy, 1.0);
            let dir = rotation * dir_cam;
            let ray = Ray::new(Point::from(origin), dir);
            let dir_len2 = dir.norm_squared();
            let mut best: Option<(f32, [u8; 3], i16)> = None;
            for ((shape, pose, colour, label), (centre, radius)) in targets.iter().zip(&spheres) {
                let limit = best.map_or(self.max_range, |b| b.0);
                let to_centre = centre - origin;
                let along = to_centre.dot(&dir) / dir_len2;
                let miss2 = (to_centre - dir * along).norm_squared();
                if miss2 > radius * radius || along < -radius {
                    continue;
                }
                if let Some(toi) = shape.cast_ray(pose, &ray, limit, true) {
                    best = Some((toi, *colour, *label));
                }
            }
            match best {
                Some((z, colour, label)) => {
                    let noisy = if self.noise {
                        let e: f32 = StandardNormal.sample(rng);
                        z + e * Self::sigma(z)
                    } else {
                        z
                    };
                    (dir_cam * noisy, colour, label)
                }
                None => (Vector3::repeat(f32::NAN), [0, 0, 0], SAW_NOTHING),
            }
        };
        // Rows in parallel; each row's noise from its own stream, so the frame does not
        // depend on the thread count.
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(8);
        let rows_per = height.div_ceil(threads.max(1)).max(1);
        let mut data = vec![0u8; width * height * 16];
        let mut labels = vec![SAW_NOTHING; width * height];
        let mut rgb = vec![[0u8; 3]; width * height];
        std::thread::scope(|scope| {
            let chunks = data
                .chunks_mut(rows_per * width * 16)
                .zip(labels.chunks_mut(rows_per * width))
                .zip(rgb.chunks_mut(rows_per * width))
                .enumerate();
            for (c, ((data, labels), rgb)) in chunks {
                let pixel = &pixel;
                scope.spawn(move || {
                    for (r, ((data, labels), rgb)) in data
                        .chunks_mut(width * 16)
                        .zip(labels.chunks_mut(width))
                        .zip(rgb.chunks_mut(width))
                        .enumerate()
                    {
                        let v = c * rows_per + r;
                        let mut rng =
                            ChaCha8Rng::seed_from_u64(seed ^ (v as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
                        for u in 0..width {
                            let (xyz, colour, label) = pixel(u, v, &mut rng);
                            let packed = (u32::from(colour[0]) << 16)
                                | (u32::from(colour[1]) << 8)
                                | u32::from(colour[2]);
                            let out = &mut data[u * 16..u * 16 + 16];
                            for (j, value) in [xyz.x, xyz.y, xyz.z, f32::from_bits(packed)].iter().enumerate()
                            {
                                out[j * 4..j * 4 + 4].copy_from_slice(&value.to_le_bytes());
                            }
                            labels[u] = label;
                            rgb[u] = colour;
                        }
                    }
                });
            }
        });
        let field = |name: &str, offset| PointField {
            name: name.into(),
            offset,
            datatype: datatype::FLOAT32,
            count: 1,
        };
        Rendered {
            cloud: PointCloud2 {
                height: self.height as u32,
                width: self.width as u32,
                fields: vec![field("x", 0), field("y", 4), field("z", 8), field("rgb", 12)],
                is_bigendian: false,
                point_step: 16,
                row_step: 16 * self.width as u32,
                data,
                is_dense: false,
            },
            labels,
            rgb,
        }
    }
}

/// One rendered frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Rendered {
    /// The organized cloud, camera frame.
    pub cloud: PointCloud2,
    /// Per pixel: the object index seen, [`SAW_SHELF`] or [`SAW_NOTHING`].
    pub labels: Vec<i16>,
    /// Per pixel: its colour.
    pub rgb: Vec<[u8; 3]>,
}

impl Rendered {
    /// The cloud as a binary PCD file (x, y, z, rgb), for `rummage perceive` and friends.
    pub fn to_pcd(&self) -> Vec<u8> {
        let c = &self.cloud;
        let mut out = format!(
            "# .PCD v0.7 - rendered by rummage's simulator\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\n\
             TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH {}\nHEIGHT {}\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {}\nDATA binary\n",
            c.width,
            c.height,
            c.len()
        )
        .into_bytes();
        out.extend_from_slice(&c.data);
        out
    }

    /// Pixels showing object `i`.
    pub fn pixels_of(&self, i: usize) -> usize {
        self.labels.iter().filter(|&&l| l == i as i16).count()
    }
}
