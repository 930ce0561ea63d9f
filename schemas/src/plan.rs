//! Plans: what the robot should do next, as `rummage plan-offline` prints it and (later)
//! the daemon replies. Poses are in the support frame of the observation.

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

/// One planned manipulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PlannedAction {
    /// The object id perception reports for the same cloud.
    pub object: u32,
    /// `pick_and_place` or `push`.
    pub kind: String,
    /// The object's box before the move.
    #[serde(rename = "box")]
    pub shape: BoxPose,
    /// Where it stands before.
    pub from: PlanarPose,
    /// Where it should stand after.
    pub to: PlanarPose,
    /// `left` or `right`.
    pub arm: String,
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
    /// `target_visible`, `explored`, `planned`, `no_moves_left` or `no_informative_plan`.
    pub status: String,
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
