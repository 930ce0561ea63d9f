//! What the shelf planner is given: the objects as boxes on the support, the world model,
//! the camera, and the parameters of the search.

use crate::math::{Isometry3, Point2, Point3, Vector2, Vector3};
use crate::perception::{Intrinsics, ObjectBox, Rectangle};
use crate::world::{UprightBox, WorldModel};

/// How deep the front of a box with a guessed depth counts as seen, metres (perception
/// calls a cluster shallower than 4 cm a front face).
pub const SEEN_FRONT: f32 = 0.04;

/// One object the planner may move.
#[derive(Debug, Clone, PartialEq)]
pub struct ShelfObject {
    /// The id perception gave it.
    pub id: u32,
    /// Footprint on the support.
    pub footprint: Rectangle,
    /// Height.
    pub height: f32,
    /// The gripper can pick it (else it can only be pushed).
    pub graspable: bool,
    /// Movable in the observation (not partially occluded, clear front path).
    pub movable: bool,
    /// Ids of the objects that occlude it in the observation.
    pub occluded_by: Vec<u32>,
    /// Mean colour, when the cloud had colour.
    pub colour: Option<[u8; 3]>,
    /// How its points' colours spread.
    pub colours: crate::perception::ColourHistogram,
    /// Only its front was seen: its depth (along the view) is a guess.
    pub depth_guessed: bool,
}

impl ShelfObject {
    /// The object as perception saw it.
    pub fn from_box(o: &ObjectBox) -> Self {
        Self {
            id: o.id,
            footprint: o.footprint(),
            height: o.size.z,
            graspable: o.graspable,
            movable: o.movable,
            occluded_by: o.occluded_by.clone(),
            colour: o.colour,
            colours: o.colours.clone(),
            depth_guessed: o.depth_extended,
        }
    }

    /// The footprint side seen across the view (the one less aligned with support y).
    pub fn seen_width(&self) -> f32 {
        let (u, v) = self.footprint.axes();
        if u.y.abs() <= v.y.abs() {
            self.footprint.size.x
        } else {
            self.footprint.size.y
        }
    }

    /// The part of the footprint that was seen: all of it, or, when the depth was guessed,
    /// its front [`SEEN_FRONT`] along the view (support y).
    pub fn seen_footprint(&self) -> Rectangle {
        if !self.depth_guessed {
            return self.footprint;
        }
        let (u, v) = self.footprint.axes();
        let (axis, dir) = if u.y.abs() > v.y.abs() { (0, u) } else { (1, v) };
        let depth = self.footprint.size[axis];
        if depth <= SEEN_FRONT {
            return self.footprint;
        }
        let away = if dir.y < 0.0 { -dir } else { dir };
        let mut seen = self.footprint;
        seen.size[axis] = SEEN_FRONT;
        seen.center -= away * (depth - SEEN_FRONT) / 2.0;
        seen
    }

    /// Its box standing with footprint `at`.
    pub fn upright(&self, at: &Rectangle) -> UprightBox {
        UprightBox {
            center: Point3::new(at.center.x, at.center.y, self.height / 2.0),
            size: Vector3::new(at.size.x, at.size.y, self.height),
            yaw: at.yaw,
        }
    }
}

/// An arm and the part of the support it reaches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmReach {
    /// Lower corner of the reachable area (support x, y).
    pub min: Point2,
    /// Upper corner.
    pub max: Point2,
}

/// Search parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct ShelfParams {
    /// The target's box: x, y footprint and height, metres.
    pub target_size: Vector3,
    /// Target poses sampled in the hidden space (k_t).
    pub target_samples: usize,
    /// Destinations sampled per movable object (k_v).
    pub placement_samples: usize,
    /// Seed of the samples.
    pub seed: u64,
    /// Reach of the left and right arms; `None`: each reaches the whole support.
    pub arms: Option<[ArmReach; 2]>,
    /// Clearance, metres (default 0.01): kept on each side between a pushed object's slide
    /// or destination and other objects, and in total between the gripper's corridor and
    /// other boxes.
    pub clearance: f32,
    /// Gap kept between a picked-and-placed object and its new neighbours, metres (default
    /// 0.025: above perception's 2 cm cluster tolerance, so the placed object is seen apart
    /// from them in the next cloud).
    pub placement_gap: f32,
    /// Push distances tried, metres.
    pub push_steps: Vec<f32>,
    /// For measuring only (the oracle of the studies): the target's true footprint, model
    /// frame. The target samples are then this one pose; `None` (the default) samples the
    /// hidden space.
    pub known_target: Option<Rectangle>,
    /// The belief planner's prior of unseen objects, per metre of hidden floor: a target
    /// sample `d` metres from the nearest floor seen free pays off, once revealed, with
    /// probability `exp(-hidden_density_per_m * d)` (an unseen object may stand across
    /// that stretch). 0: every sample counts alike.
    pub hidden_density_per_m: f64,
}

impl Default for ShelfParams {
    fn default() -> Self {
        Self {
            target_size: Vector3::new(0.04, 0.04, 0.1),
            target_samples: 20_000,
            placement_samples: 50,
            seed: 1,
            arms: None,
            clearance: 0.01,
            placement_gap: 0.025,
            push_steps: vec![0.05, 0.1, 0.15, 0.2, 0.3],
            known_target: None,
            hidden_density_per_m: 0.0,
        }
    }
}

impl<'a> ShelfScene<'a> {
    /// The scene of one perception and the world model built in its support frame.
    pub fn new(
        perception: &crate::perception::Perception,
        world: &'a WorldModel,
        model_from_camera: Isometry3,
        intrinsics: Intrinsics,
    ) -> Self {
        Self {
            objects: perception.objects.iter().map(ShelfObject::from_box).collect(),
            extent: perception.extent,
            world,
            model_from_camera,
            intrinsics,
            failed: Vec::new(),
        }
    }
}

/// A move the robot tried that did not happen as planned (the report said it failed, or a
/// push stopped short): the planner does not plan it again. Perception's ids change from
/// cloud to cloud, so a failed move is known by where its object stood.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FailedMove {
    /// Pick-and-place or push.
    pub kind: super::MoveKind,
    /// The object's footprint when the move stopped (where a stopped push left it).
    pub from: Rectangle,
    /// Where the move was to take it.
    pub to: Rectangle,
}

impl FailedMove {
    /// Whether `footprint` is the object that failed: each centre lies in the other's
    /// footprint (clouds refit a box by a centimetre or so, and merged boxes change size).
    pub fn same_object(&self, footprint: &Rectangle) -> bool {
        use super::geometry::Obb2;
        Obb2::from(&self.from).contains(&footprint.center)
            && Obb2::from(footprint).contains(&self.from.center)
    }

    /// Whether pushing `footprint` along `direction` (unit) is the push that stopped:
    /// the same object, within 45 degrees of the push that failed.
    pub fn blocks_push(&self, footprint: &Rectangle, direction: &Vector2) -> bool {
        let failed = self.to.center - self.from.center;
        self.kind == super::MoveKind::Push
            && self.same_object(footprint)
            && failed.norm() > 1e-3
            && failed.normalize().dot(direction) > std::f32::consts::FRAC_1_SQRT_2
    }

    /// Whether placing anything at `footprint` repeats a pick-and-place that failed at its
    /// destination (something unseen stands there).
    pub fn blocks_place(&self, footprint: &Rectangle) -> bool {
        self.kind == super::MoveKind::PickAndPlace && super::footprints_overlap(&self.to, footprint, 0.0)
    }
}

/// Everything the planner looks at.
#[derive(Debug, Clone)]
pub struct ShelfScene<'a> {
    /// The objects, in perception's order.
    pub objects: Vec<ShelfObject>,
    /// The support's extent (support x, y).
    pub extent: (Point2, Point2),
    /// The world model (support frame).
    pub world: &'a WorldModel,
    /// The camera in the support frame.
    pub model_from_camera: Isometry3,
    /// The camera's intrinsics.
    pub intrinsics: Intrinsics,
    /// Moves that failed earlier in this scene, not planned again.
    pub failed: Vec<FailedMove>,
}
