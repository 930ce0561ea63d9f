//! A plan request and its reply.

use serde::{Deserialize, Serialize};

use super::observation::{ObservationPut, Pose3};
use crate::plan::{PlanReport, PlanStrategy};

/// What is searched for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct TargetRequest {
    /// Footprint x, y and height, metres (e.g. a salt shaker: 0.04, 0.04, 0.1).
    pub size: [f32; 3],
    /// Its colour, if known.
    pub colour: Option<[u8; 3]>,
}

/// `rummage/<scene>/plan` (query): plan the next moves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PlanRequest {
    /// [`crate::PROTOCOL_VERSION`].
    pub version: u16,
    /// The target.
    pub target: TargetRequest,
    /// The first horizon tried (H0, 1 to 4).
    pub horizon: u8,
    /// The largest horizon the adaptive search grows to (H0 to 4).
    pub max_horizon: u8,
    /// Target poses sampled (k_t, 1 to 200,000).
    pub target_samples: u32,
    /// Destinations sampled per movable object (k_v, 1 to 1,000).
    pub placement_samples: u32,
    /// Seed of the samples.
    pub seed: u64,
    /// The reply is due within this, milliseconds (1 to 600,000).
    pub deadline_ms: u32,
    /// The plan must include the observation with this sequence number (it waits, within
    /// the deadline, until it is integrated).
    pub after_sequence: Option<u64>,
    /// An observation to integrate first: observe and plan in one round trip.
    pub observation: Option<ObservationPut>,
    /// How the moves are chosen (JSON: `"belief"`, the default when absent, or
    /// `"adaptive"`).
    #[serde(default)]
    pub strategy: PlanStrategy,
    /// The belief planner's prior of unseen objects, per metre of a line of sight across
    /// hidden floor (0 to 1,000; 0: every target sample counts alike). Absent or `null`:
    /// learnt from what the scene has revealed (0 until an object the first cloud did not
    /// show comes into view).
    #[serde(default)]
    pub hidden_density_per_m: Option<f32>,
}

impl PlanRequest {
    /// The defaults for a target of `size`: H0 1, cap 3, 20,000 samples, 50 destinations,
    /// seed 1, 10 s deadline, the belief strategy with the prior learnt from the scene.
    pub fn for_target(size: [f32; 3]) -> Self {
        Self {
            version: crate::PROTOCOL_VERSION,
            target: TargetRequest { size, colour: None },
            horizon: 1,
            max_horizon: 3,
            target_samples: 20_000,
            placement_samples: 50,
            seed: 1,
            deadline_ms: 10_000,
            after_sequence: None,
            observation: None,
            strategy: PlanStrategy::Belief,
            hidden_density_per_m: None,
        }
    }
}

/// The reply to a [`PlanRequest`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PlanReply {
    /// [`crate::PROTOCOL_VERSION`].
    pub version: u16,
    /// The scene.
    pub scene: String,
    /// The scene's iteration this plan belongs to (1 for the first plan).
    pub iteration: u64,
    /// The latest observation the plan includes.
    pub observation_sequence: u64,
    /// The support frame (the frame of every pose in the plan) in the frame of the
    /// observations' `world_from_camera` (the first camera's frame when they carry none).
    pub world_from_support: Pose3,
    /// The plan: status, actions (poses in the scene's support frame), gain, timings.
    pub plan: PlanReport,
}
