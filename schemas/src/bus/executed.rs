//! What the robot (or a person) did after a plan.

use serde::{Deserialize, Serialize};

use crate::plan::PlanarPose;

/// How one planned action went.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ActionOutcome {
    /// Its index in the plan's actions.
    pub index: u32,
    /// Whether the object ended where planned (or at `reached`).
    pub succeeded: bool,
    /// Where the object ended when not where planned (a push stopped short).
    pub reached: Option<PlanarPose>,
    /// Free text, e.g. why it failed.
    pub message: String,
}

/// An object a person moved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ManualMove {
    /// The object id of the scene's latest observation.
    pub object: u32,
    /// Its new pose.
    pub to: PlanarPose,
}

/// `rummage/<scene>/executed` (put).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ExecutedPut {
    /// [`crate::PROTOCOL_VERSION`].
    pub version: u16,
    /// The plan's iteration ([`super::PlanReply::iteration`]).
    pub iteration: u64,
    /// One outcome per action tried.
    pub outcomes: Vec<ActionOutcome>,
    /// Moves made by hand.
    pub manual: Vec<ManualMove>,
}
