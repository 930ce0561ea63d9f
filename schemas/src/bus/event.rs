//! What the daemon publishes on `rummage/<scene>/events` for dashboards and teleop tools.

use serde::{Deserialize, Serialize};

use super::error::ErrorCode;

/// One thing that happened to a scene (in JSON an object with one key, the kind in
/// snake case; `"reset"` alone for a reset).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// An observation was integrated.
    ObservationIntegrated {
        /// Its sequence number.
        sequence: u64,
        /// Objects perceived.
        objects: u32,
        /// Voxels it changed.
        changed_voxels: u64,
    },
    /// A plan was made.
    PlanMade {
        /// Its iteration.
        iteration: u64,
        /// Its status.
        status: crate::plan::PlanStatus,
        /// Actions planned.
        actions: u32,
        /// Its information gain.
        info_gain: f64,
    },
    /// The target is in view.
    TargetFound {
        /// The matching object.
        object: Option<u32>,
    },
    /// An executed report was applied.
    Executed {
        /// The plan's iteration.
        iteration: u64,
        /// Moves applied to the model.
        applied: u32,
    },
    /// The scene was reset.
    Reset,
    /// A put for this scene was refused.
    Error {
        /// What kind of error.
        code: ErrorCode,
        /// Why.
        message: String,
    },
}

/// An event of one scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Event {
    /// [`crate::PROTOCOL_VERSION`].
    pub version: u16,
    /// The scene.
    pub scene: String,
    /// When, milliseconds since the Unix epoch.
    pub stamp_ms: u64,
    /// What.
    pub event: EventKind,
}
