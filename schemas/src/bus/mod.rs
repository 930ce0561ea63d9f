//! The messages of the bus, named by direction: `*Put` and `*Request` travel to the
//! daemon, `*Reply`, [`Event`] and [`DaemonStatus`] come from it. Each carries the
//! protocol version as its first field; see [`crate::keys`] for where each travels.

mod error;
mod event;
mod executed;
mod observation;
mod plan;
mod status;
#[cfg(test)]
mod tests;
mod version;
mod world;

pub use error::{ErrorCode, ErrorReply};
pub use event::{Event, EventKind};
pub use executed::{ActionOutcome, ExecutedPut, ManualMove};
pub use observation::{CameraIntrinsics, ObservationPut, Pose3, WorkspaceBox};
pub use plan::{PlanReply, PlanRequest, TargetRequest};
pub use status::{DaemonStatus, LatencyMs, QuarantinedScene, RequestCounts, SceneBrief};
pub use version::{VersionError, check_version, peek_version};
pub use world::{ResetReply, ResetRequest, SceneSummary, WorldReply, WorldRequest};
