//! A daemon's status, for `rummage status` and fleet tools.

use serde::{Deserialize, Serialize};

/// One scene in brief.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SceneBrief {
    /// The scene id.
    pub scene: String,
    /// Plans made.
    pub iteration: u64,
    /// The latest observation integrated.
    pub last_sequence: Option<u64>,
}

/// A scene whose stored record failed its check when the daemon started: kept aside, never
/// overwritten, refused until `reset`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct QuarantinedScene {
    /// The scene id.
    pub scene: String,
    /// Why its record was not loaded.
    pub reason: String,
}

/// Requests handled since start.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct RequestCounts {
    /// Observations integrated.
    pub observations: u64,
    /// Plans answered.
    pub plans: u64,
    /// World queries answered.
    pub worlds: u64,
    /// Executed reports applied.
    pub executed: u64,
    /// Resets.
    pub resets: u64,
    /// Requests refused with an error.
    pub errors: u64,
}

/// Plan latency percentiles over the latest plans, milliseconds.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct LatencyMs {
    /// Plans measured.
    pub count: u64,
    /// Median.
    pub p50: f64,
    /// 90th percentile.
    pub p90: f64,
    /// 99th percentile.
    pub p99: f64,
}

/// The reply of `rummage/@daemons/<id>/status`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct DaemonStatus {
    /// [`crate::PROTOCOL_VERSION`].
    pub version: u16,
    /// The daemon id.
    pub id: String,
    /// The daemon's build version.
    pub build: String,
    /// Seconds since start.
    pub uptime_s: f64,
    /// Its scenes.
    pub scenes: Vec<SceneBrief>,
    /// Requests since start.
    pub requests: RequestCounts,
    /// Plan latencies.
    pub plan_latency_ms: LatencyMs,
    /// Scenes refused until reset, their stored records kept aside.
    #[serde(default)]
    pub quarantined: Vec<QuarantinedScene>,
}
