//! Plans: what the robot should do next, as `rummage plan-offline` prints it and the daemon
//! replies. Poses are in the support frame of the observation.

use serde::{Deserialize, Serialize};

/// An object's box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct BoxPose {
    /// Centre, metres.
    pub center: [f32; 3],
    /// Extent along its first axis (at `yaw`), its second, and height, metres.
    pub size: [f32; 3],
    /// Rotation about the support normal, radians.
    pub yaw: f32,
}

/// A footprint pose on the support.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PlanarPose {
    /// Footprint centre x, y and the support (z = 0), metres.
    pub position: [f32; 3],
    /// Rotation about the support normal, radians.
    pub yaw: f32,
}

/// How the daemon chooses the moves. In bincode, the variant index in this order.
#[derive(
    Debug,
    Clone,
    Copy,
    Default,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum PlanStrategy {
    /// The paper's Algorithm 1: the best sequence within the horizon, the horizon grown
    /// while nothing is revealed.
    Adaptive,
    /// The default: each move scored by the expected actions until the target is seen
    /// (a two-level rollout over the target samples), one move per plan; when no single
    /// move reveals anything, the horizon grows as adaptive's, then a chain is built from
    /// what hides what and what stands in whose way.
    #[default]
    Belief,
}

impl PlanStrategy {
    /// The name in JSON and on the command line.
    pub fn as_str(&self) -> &'static str {
        match self {
            PlanStrategy::Adaptive => "adaptive",
            PlanStrategy::Belief => "belief",
        }
    }
}

/// How a plan ended. In bincode, the variant index in this order.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum PlanStatus {
    /// A cluster matches the target: it is in view.
    TargetVisible,
    /// No hidden target sample is left.
    Explored,
    /// Actions follow.
    Planned,
    /// No valid move, or none that any sequence could turn into information.
    NoMovesLeft,
    /// Nothing up to the horizon cap reveals anything.
    NoInformativePlan,
}

impl PlanStatus {
    /// Its name on the wire (`target_visible`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::TargetVisible => "target_visible",
            Self::Explored => "explored",
            Self::Planned => "planned",
            Self::NoMovesLeft => "no_moves_left",
            Self::NoInformativePlan => "no_informative_plan",
        }
    }

    /// The status named `name`, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        [
            Self::TargetVisible,
            Self::Explored,
            Self::Planned,
            Self::NoMovesLeft,
            Self::NoInformativePlan,
        ]
        .into_iter()
        .find(|s| s.as_str() == name)
    }
}

impl std::fmt::Display for PlanStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.as_str())
    }
}

/// What kind of manipulation. In bincode, the variant index in this order.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum MoveKind {
    /// Grasp, lift, place elsewhere.
    PickAndPlace,
    /// Slide along the support.
    Push,
}

impl MoveKind {
    /// Its name on the wire (`pick_and_place` or `push`).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::PickAndPlace => "pick_and_place",
            Self::Push => "push",
        }
    }

    /// The kind named `name`, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        [Self::PickAndPlace, Self::Push]
            .into_iter()
            .find(|k| k.as_str() == name)
    }
}

impl std::fmt::Display for MoveKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.as_str())
    }
}

/// Which arm makes a move. In bincode, the variant index in this order.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Arm {
    /// The robot's left arm.
    Left,
    /// The robot's right arm.
    Right,
}

impl Arm {
    /// Its name on the wire (`left` or `right`).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Left => "left",
            Self::Right => "right",
        }
    }

    /// The arm named `name`, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        [Self::Left, Self::Right].into_iter().find(|a| a.as_str() == name)
    }
}

impl std::fmt::Display for Arm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.as_str())
    }
}

/// One planned manipulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PlannedAction {
    /// The object id perception reports for the same cloud.
    pub object: u32,
    /// Pick-and-place or push.
    pub kind: MoveKind,
    /// The object's box before the move.
    #[serde(rename = "box")]
    pub shape: BoxPose,
    /// Where it stands before.
    pub from: PlanarPose,
    /// Where it should stand after.
    pub to: PlanarPose,
    /// The arm that makes it (`left` if the destination lies in the left half of the
    /// workspace).
    pub arm: Arm,
    /// Gripper waypoints (pick: pre-grasp, grasp, lift, over the place, place, retreat;
    /// push: push start, push end, retreat), metres.
    pub waypoints: Vec<[f32; 3]>,
    /// Share of the hidden target samples this step reveals.
    pub gain: f64,
}

/// Target sample counts.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SampleCounts {
    /// Drawn.
    pub target: usize,
    /// Hidden in the observation.
    pub hidden: u64,
}

/// Stage times, milliseconds (medians over `--repeat`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PlanTimings {
    /// Perception.
    pub perceive: f64,
    /// World model.
    pub map: f64,
    /// Target samples, moves and what hides what.
    pub sample: f64,
    /// The adaptive-horizon search.
    pub plan: f64,
    /// Everything.
    pub total: f64,
}

/// The report of `rummage plan-offline --json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PlanReport {
    /// How the plan ended.
    pub status: PlanStatus,
    /// The id of the object matching the target, when visible.
    pub target_object: Option<u32>,
    /// The moves, in order.
    pub actions: Vec<PlannedAction>,
    /// Share of the hidden samples the whole plan reveals.
    pub info_gain: f64,
    /// The horizon that produced the plan.
    pub horizon_used: usize,
    /// Target samples.
    pub samples: SampleCounts,
    /// Candidate moves over all objects.
    pub moves_considered: usize,
    /// Stage times.
    pub timings_ms: PlanTimings,
}
