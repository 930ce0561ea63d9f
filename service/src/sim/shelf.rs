//! The true scene the simulator renders and acts on: a shelf (support, back and side walls)
//! and upright boxes and cylinders the size of kitchen items, one of them the target.
//! World frame: x along the shelf's width, y into it, z up; the support is z = 0.

use parry3d::math::{Isometry, Vector};
use parry3d::shape::{Cuboid, Cylinder, SharedShape};
use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::math::{Isometry3, Point2, Vector2, Vector3};

/// The shelf's size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShelfSize {
    /// Along x, metres (default 0.8).
    pub width: f32,
    /// Along y, metres (default 0.4).
    pub depth: f32,
    /// Wall height, metres (default 0.4).
    pub height: f32,
}

impl Default for ShelfSize {
    fn default() -> Self {
        Self {
            width: 0.8,
            depth: 0.4,
            height: 0.4,
        }
    }
}

/// An object's shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Solid {
    /// A box: footprint x, y (along its yaw) and height.
    Box(Vector3),
    /// A cylinder: radius and height.
    Cylinder {
        /// Radius, metres.
        radius: f32,
        /// Height, metres.
        height: f32,
    },
}

impl Solid {
    /// Height, metres.
    pub fn height(&self) -> f32 {
        match *self {
            Solid::Box(s) => s.z,
            Solid::Cylinder { height, .. } => height,
        }
    }

    /// Footprint half-extent bound (circumradius), metres.
    pub fn radius(&self) -> f32 {
        match *self {
            Solid::Box(s) => (s.x * s.x + s.y * s.y).sqrt() / 2.0,
            Solid::Cylinder { radius, .. } => radius,
        }
    }

    /// The parry shape, centred, axis along z.
    pub fn shape(&self) -> SharedShape {
        match *self {
            Solid::Box(s) => SharedShape::new(Cuboid::new(Vector::new(s.x / 2.0, s.y / 2.0, s.z / 2.0))),
            Solid::Cylinder { radius, height } => SharedShape::new(Cylinder::new(height / 2.0, radius)),
        }
    }
}

/// One object of the true scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SimObject {
    /// Its shape.
    pub solid: Solid,
    /// Footprint centre, world x, y.
    pub position: Point2,
    /// Rotation about z, radians.
    pub yaw: f32,
    /// Colour.
    pub colour: [u8; 3],
    /// The target.
    pub is_target: bool,
}

impl SimObject {
    /// Its pose (centre of the solid) in the world.
    pub fn pose(&self) -> Isometry3 {
        self.pose_at(self.position, self.yaw)
    }

    /// Its pose were it at `position`, `yaw`.
    pub fn pose_at(&self, position: Point2, yaw: f32) -> Isometry3 {
        let centre = Vector3::new(position.x, position.y, self.solid.height() / 2.0);
        let turn = Isometry3::rotation(Vector3::z() * yaw);
        match self.solid {
            Solid::Box(_) => Isometry3::new(centre, Vector3::zeros()) * turn,
            // parry's cylinders stand along y: turn them up.
            Solid::Cylinder { .. } => {
                Isometry3::new(centre, Vector3::zeros())
                    * turn
                    * Isometry3::rotation(Vector3::x() * std::f32::consts::FRAC_PI_2)
            }
        }
    }
}

/// The shelf and what stands on it.
#[derive(Debug, Clone, PartialEq)]
pub struct SimShelf {
    /// Its size.
    pub size: ShelfSize,
    /// The objects; one is the target.
    pub objects: Vec<SimObject>,
}

/// Wall thickness, metres.
pub const WALL: f32 = 0.02;

impl SimShelf {
    /// The walls (back, left, right) as boxes and their poses.
    pub fn walls(&self) -> Vec<(SharedShape, Isometry<f32>)> {
        let s = self.size;
        let half =
            |x: f32, y: f32, z: f32| SharedShape::new(Cuboid::new(Vector::new(x / 2.0, y / 2.0, z / 2.0)));
        let at = |x: f32, y: f32, z: f32| Isometry::translation(x, y, z);
        vec![
            (
                half(s.width + 2.0 * WALL, WALL, s.height),
                at(0.0, s.depth + WALL / 2.0, s.height / 2.0),
            ),
            (
                half(WALL, s.depth, s.height),
                at(-s.width / 2.0 - WALL / 2.0, s.depth / 2.0, s.height / 2.0),
            ),
            (
                half(WALL, s.depth, s.height),
                at(s.width / 2.0 + WALL / 2.0, s.depth / 2.0, s.height / 2.0),
            ),
        ]
    }

    /// The target's index.
    pub fn target(&self) -> Option<usize> {
        self.objects.iter().position(|o| o.is_target)
    }

    /// Adds `object` if it stands [`GAP`] clear of the others and the walls; whether it did.
    fn add_if_free(&mut self, object: SimObject) -> bool {
        let (position, yaw) = (object.position, object.yaw);
        self.objects.push(object);
        let i = self.objects.len() - 1;
        let free = self.is_free(i, position, yaw, GAP);
        if !free {
            self.objects.pop();
        }
        free
    }

    /// Whether object `i` at `position`, `yaw` would stand inside the shelf, clear of the
    /// walls and (by `gap`) of every other object.
    pub fn is_free(&self, i: usize, position: Point2, yaw: f32, gap: f32) -> bool {
        self.blocker(i, position, yaw, gap).is_none()
    }

    /// What keeps object `i` from standing at `position`, `yaw` (`None`: nothing).
    pub fn blocker(&self, i: usize, position: Point2, yaw: f32, gap: f32) -> Option<Blocker> {
        let o = &self.objects[i];
        let shape = o.solid.shape();
        let pose = o.pose_at(position, yaw);
        let s = self.size;
        let aabb = shape.compute_aabb(&pose);
        let inside =
            |p: &parry3d::math::Point<f32>| p.y >= 0.0 && p.x.abs() <= s.width / 2.0 && p.y <= s.depth;
        if !inside(&aabb.mins) || !inside(&aabb.maxs) {
            return Some(Blocker::Outside);
        }
        for (wall, at) in self.walls() {
            if parry3d::query::intersection_test(&pose, shape.as_ref(), &at, wall.as_ref()).unwrap_or(true) {
                return Some(Blocker::Wall);
            }
        }
        let r = o.solid.radius();
        self.objects.iter().enumerate().find_map(|(j, other)| {
            if j == i || (other.position - position).norm() > r + other.solid.radius() + gap {
                return None;
            }
            let other_shape = other.solid.shape();
            let blocked = if gap > 0.0 {
                parry3d::query::distance(&pose, shape.as_ref(), &other.pose(), other_shape.as_ref())
                    .map_or(true, |d| d < gap)
            } else {
                parry3d::query::intersection_test(&pose, shape.as_ref(), &other.pose(), other_shape.as_ref())
                    .unwrap_or(true)
            };
            blocked.then_some(Blocker::Object(j))
        })
    }
}

/// What is in an object's way.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Blocker {
    /// It would stand off the shelf.
    Outside,
    /// A wall.
    Wall,
    /// Another object (its index).
    Object(usize),
}

impl std::fmt::Display for Blocker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Blocker::Outside => f.write_str("off the shelf"),
            Blocker::Wall => f.write_str("a wall"),
            Blocker::Object(j) => write!(f, "object {j}"),
        }
    }
}

/// How random shelves are drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSpec {
    /// The shelf.
    pub size: ShelfSize,
    /// Objects besides the target.
    pub objects: usize,
    /// The target's box: footprint x, y and height.
    pub target_size: Vector3,
    /// The target's colour.
    pub target_colour: [u8; 3],
    /// Extra objects drawn behind others, after every other object (the last `hidden` of
    /// a drawn shelf): [`super::hidden_scene`] keeps only draws where the camera sees none
    /// of them, so the planner knows nothing of them until they come into view or a move
    /// runs into one.
    pub hidden: usize,
}

impl Default for SceneSpec {
    fn default() -> Self {
        Self {
            size: ShelfSize::default(),
            objects: 6,
            target_size: Vector3::new(0.04, 0.04, 0.1),
            target_colour: [220, 30, 30],
            hidden: 0,
        }
    }
}

const PALETTE: [[u8; 3]; 8] = [
    [40, 90, 200],
    [40, 160, 70],
    [230, 200, 40],
    [150, 80, 170],
    [240, 140, 40],
    [90, 200, 200],
    [160, 160, 160],
    [120, 80, 40],
];

/// Gap kept between objects when a scene is drawn, metres (perception tells objects apart
/// at 2 cm).
pub const GAP: f32 = 0.035;

impl SceneSpec {
    /// A random object the size of a kitchen item.
    fn random_solid(rng: &mut ChaCha8Rng) -> Solid {
        if rng.random_bool(0.35) {
            Solid::Cylinder {
                radius: rng.random_range(0.025..0.045),
                height: rng.random_range(0.10..0.24),
            }
        } else {
            Solid::Box(Vector3::new(
                rng.random_range(0.05..0.09),
                rng.random_range(0.04..0.08),
                rng.random_range(0.12..0.26),
            ))
        }
    }

    /// Draws one layout from `rng`: the target in the back half, one occluder right in
    /// front of it (so it starts hidden from a camera in front), the rest anywhere free.
    /// `None` if the objects did not fit.
    pub fn draw(&self, rng: &mut ChaCha8Rng) -> Option<SimShelf> {
        let s = self.size;
        let mut shelf = SimShelf {
            size: s,
            objects: Vec::new(),
        };
        let t = self.target_size;
        let target = SimObject {
            solid: Solid::Box(t),
            position: Point2::new(
                rng.random_range(-s.width / 2.0 + 0.12..s.width / 2.0 - 0.12),
                rng.random_range(s.depth * 0.55..s.depth - t.y / 2.0 - 0.02),
            ),
            yaw: rng.random_range(-0.3..0.3),
            colour: self.target_colour,
            is_target: true,
        };
        let target_position = target.position;
        shelf.objects.push(target);
        for k in 0..self.objects {
            let mut solid = Self::random_solid(rng);
            if k == 0 {
                // The occluder: wider and taller than the target.
                solid = Solid::Box(Vector3::new(
                    rng.random_range(0.08..0.11),
                    rng.random_range(0.05..0.07),
                    rng.random_range(t.z + 0.05..t.z + 0.12),
                ));
            }
            let colour = PALETTE[k % PALETTE.len()];
            let mut placed = false;
            for _ in 0..200 {
                let position = if k == 0 {
                    Point2::new(
                        target_position.x + rng.random_range(-0.01..0.01),
                        target_position.y - rng.random_range(0.10..0.16),
                    )
                } else {
                    Point2::new(
                        rng.random_range(-s.width / 2.0..s.width / 2.0),
                        rng.random_range(0.0..s.depth),
                    )
                };
                let object = SimObject {
                    solid,
                    position,
                    yaw: rng.random_range(-0.4..0.4),
                    colour,
                    is_target: false,
                };
                if shelf.add_if_free(object) {
                    placed = true;
                    break;
                }
            }
            if !placed {
                return None;
            }
        }
        // The extras, each a box narrower and lower than an object already standing (not
        // the target) and 7-12 cm behind it, in its shadow. Drawn last, so a shelf without
        // them is the same draw.
        for h in 0..self.hidden {
            if shelf.objects.len() < 2 {
                return None;
            }
            let colour = PALETTE[(self.objects + h) % PALETTE.len()];
            let mut placed = false;
            for _ in 0..200 {
                let front = shelf.objects[rng.random_range(1..shelf.objects.len())].clone();
                let width = front.solid.radius() * 1.2;
                let height = front.solid.height() * 0.7;
                if width < 0.04 || height < 0.06 {
                    continue;
                }
                let solid = Solid::Box(Vector3::new(
                    rng.random_range(0.03..width),
                    rng.random_range(0.03..0.06),
                    rng.random_range(0.05..height),
                ));
                let position = front.position
                    + Vector2::new(rng.random_range(-0.01..0.01), rng.random_range(0.07..0.12));
                let object = SimObject {
                    solid,
                    position,
                    yaw: front.yaw + rng.random_range(-0.1..0.1),
                    colour,
                    is_target: false,
                };
                if shelf.add_if_free(object) {
                    placed = true;
                    break;
                }
            }
            if !placed {
                return None;
            }
        }
        Some(shelf)
    }

    /// A layout from `seed` (the first of its draws that fits).
    pub fn scene(&self, seed: u64) -> Option<SimShelf> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..100).find_map(|_| self.draw(&mut rng))
    }
}
