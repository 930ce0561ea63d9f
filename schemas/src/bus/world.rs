//! What a scene holds, and its reset.

use serde::{Deserialize, Serialize};

use crate::perception::ObjectInfo;
use crate::plan::PlanReport;
use crate::world::{VoxelCounts, WorldSnapshot};

/// `rummage/<scene>/world` (query).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct WorldRequest {
    /// [`crate::PROTOCOL_VERSION`].
    pub version: u16,
    /// Also send the whole world model.
    pub snapshot: bool,
}

/// A scene's state in brief.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SceneSummary {
    /// The scene id.
    pub scene: String,
    /// Plans made so far.
    pub iteration: u64,
    /// The latest observation integrated.
    pub last_sequence: Option<u64>,
    /// Observations integrated.
    pub observations: u64,
    /// Voxels per state.
    pub voxels: VoxelCounts,
    /// Share of the model's voxels still unknown.
    pub hidden_fraction: f64,
    /// The objects of the latest observation (support frame), with executed moves applied.
    pub objects: Vec<ObjectInfo>,
    /// The latest plan.
    pub last_plan: Option<PlanReport>,
}

/// The reply to a [`WorldRequest`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct WorldReply {
    /// [`crate::PROTOCOL_VERSION`].
    pub version: u16,
    /// The summary.
    pub summary: SceneSummary,
    /// The world model, if asked for.
    pub snapshot: Option<WorldSnapshot>,
}

/// `rummage/<scene>/reset` (query): forget the scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ResetRequest {
    /// [`crate::PROTOCOL_VERSION`].
    pub version: u16,
}

/// The reply to a [`ResetRequest`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ResetReply {
    /// [`crate::PROTOCOL_VERSION`].
    pub version: u16,
    /// The scene.
    pub scene: String,
    /// Whether it held anything.
    pub existed: bool,
}
