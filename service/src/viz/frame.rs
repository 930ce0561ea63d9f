//! What a scene hands the view after each request: owned copies (the world model shared,
//! not copied), so the conversion runs on the view's own thread, off the request path.

use rummage_engine::math::{Isometry3, Point2, Vector3};
use rummage_engine::scene::{Integrated, Mapped};
use rummage_schemas::bus::{Event, ObservationPut, PlanReply};

/// One thing to show.
#[derive(Debug)]
pub enum Frame {
    /// An observation was integrated: its cloud, the world model and objects after it.
    Observed {
        /// The scene.
        scene: String,
        /// When, nanoseconds since the Unix epoch.
        stamp_ns: u64,
        /// The observation (its cloud is shown in the camera frame).
        put: Box<ObservationPut>,
        /// The scene after it.
        mapped: Mapped,
        /// What the integration did.
        integrated: Integrated,
    },
    /// A plan was made.
    Planned {
        /// The scene.
        scene: String,
        /// When, nanoseconds since the Unix epoch.
        stamp_ns: u64,
        /// The scene it was made on.
        mapped: Mapped,
        /// The reply sent.
        reply: Box<PlanReply>,
        /// Every hidden target sample's footprint centre (support frame), and whether the
        /// plan reveals it.
        samples: Vec<(Point2, bool)>,
    },
    /// Moves were applied (an executed report): the world model and objects after them.
    Moved {
        /// The scene.
        scene: String,
        /// When, nanoseconds since the Unix epoch.
        stamp_ns: u64,
        /// The scene after them.
        mapped: Mapped,
    },
    /// An event of the scene (executed, reset, refused, target found), for its status log.
    Event(Event),
    /// The simulator's truth.
    Truth(SimTruth),
}

impl Frame {
    /// Roughly the memory it holds while queued: its cloud and the world models it keeps
    /// alive (a scene's next change copies a model a frame still shares).
    pub fn weight(&self) -> usize {
        match self {
            Frame::Observed { put, mapped, .. } => put.cloud.data.len() + mapped.world.memory_bytes(),
            Frame::Planned { mapped, samples, .. } => mapped.world.memory_bytes() + samples.len() * 12,
            Frame::Moved { mapped, .. } => mapped.world.memory_bytes(),
            Frame::Event(_) | Frame::Truth(_) => 1024,
        }
    }
}

/// The simulator's truth at one rendered frame, for `rummage demo`.
#[derive(Debug, Clone)]
pub struct SimTruth {
    /// The scene the robot searches (its `<scene>/world` frame is the simulator's world).
    pub scene: String,
    /// When, nanoseconds since the Unix epoch.
    pub stamp_ns: u64,
    /// Every object on the shelf.
    pub objects: Vec<TruthObject>,
}

/// One true object.
#[derive(Debug, Clone)]
pub struct TruthObject {
    /// Its shape.
    pub shape: TruthShape,
    /// The shape's centre in the simulator's world, upright (z along the object's axis).
    pub world_from_object: Isometry3,
    /// Its colour.
    pub colour: [u8; 3],
    /// The target.
    pub is_target: bool,
    /// No pixel of the rendered frame shows it.
    pub hidden: bool,
}

/// A true object's shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TruthShape {
    /// A box: extent along its x, y, z.
    Box(Vector3),
    /// An upright cylinder.
    Cylinder {
        /// Radius, metres.
        radius: f32,
        /// Height, metres.
        height: f32,
    },
}
