//! Why the daemon refused a request: one enum, each variant mapped to its wire code.

use rummage_engine::perception::PerceptionError;
use rummage_engine::scene::SceneError;
use rummage_schemas::bus::{ErrorCode, VersionError};
use rummage_schemas::ros2::Ros2Error;

use super::scene::MAX_REPORT_MOVES;
use crate::wire::{ObservationError, PlanRequestError};

/// Why a request's parameter was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParameterError {
    /// A plan request's parameter is out of its range.
    #[error(transparent)]
    Plan(#[from] PlanRequestError),
    /// An observation's pose, intrinsics or workspace is not valid.
    #[error(transparent)]
    Observation(#[from] ObservationError),
    /// The scene refused it: an old sequence number, bounds the world model refuses, an
    /// object it does not have.
    #[error(transparent)]
    Scene(SceneError),
    /// An executed report does not fit the scene's plans.
    #[error(transparent)]
    Executed(#[from] ExecutedError),
    /// A payload is over its size limit.
    #[error(transparent)]
    TooLarge(Oversize),
}

/// A payload over its size limit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{what} of {bytes} bytes is over the {max_bytes}-byte limit")]
pub struct Oversize {
    /// What the payload is.
    pub what: &'static str,
    /// Its size.
    pub bytes: usize,
    /// The limit.
    pub max_bytes: usize,
}

/// A cloud over the daemon's size limits.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CloudSizeError {
    /// More points than `limits.max_points`.
    #[error(transparent)]
    Points(PerceptionError),
    /// A payload of more bytes than those points take.
    #[error("{0} (limits.max_points)")]
    Bytes(Oversize),
}

/// A cloud that is malformed or has no usable point.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BadCloudError {
    /// What perception refused.
    #[error(transparent)]
    Perception(PerceptionError),
    /// A ROS 2 payload that is not a PointCloud2.
    #[error(transparent)]
    Ros2(#[from] Ros2Error),
}

/// Why an executed report was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExecutedError {
    /// More outcomes and manual moves than [`MAX_REPORT_MOVES`].
    #[error("an executed report holds at most {MAX_REPORT_MOVES} outcomes and manual moves (got {0})")]
    TooManyMoves(usize),
    /// Outcomes for a plan that is not the latest.
    #[error("executed report for iteration {reported}, the latest plan is iteration {latest}")]
    NotTheLatestPlan {
        /// The iteration the report names.
        reported: u64,
        /// The latest plan's.
        latest: u64,
    },
    /// An outcome for an action the plan does not have.
    #[error("action {index} is not in the plan ({actions} actions)")]
    NoSuchAction {
        /// The outcome's action index.
        index: u32,
        /// The plan's actions.
        actions: usize,
    },
    /// A reported pose that is not finite or lies off the support.
    #[error(
        "reported pose {position:?} yaw {yaw} is not a finite pose within {margin} m of the support ({:.3}..{:.3}, {:.3}..{:.3})",
        support[0], support[1], support[2], support[3]
    )]
    ReportedPose {
        /// Its position.
        position: [f32; 3],
        /// Its yaw.
        yaw: f32,
        /// How far off the support a pose may lie, metres.
        margin: f32,
        /// The support's extent: min x, max x, min y, max y.
        support: [f32; 4],
    },
}

/// A refused request.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RequestError {
    /// The payload is not a valid message of the key's type.
    #[error("undecodable payload: {0}")]
    Decode(String),
    /// The Zenoh encoding is neither JSON nor bincode.
    #[error("unsupported encoding {0:?} (use application/json or application/octet-stream)")]
    Encoding(String),
    /// Another protocol version.
    #[error("{0}")]
    Version(VersionError),
    /// The key names no valid scene or part.
    #[error("no query is answered on {0:?} (the queries are rummage/<scene>/plan, world and reset)")]
    Key(String),
    /// The cloud has more points than the daemon accepts.
    #[error("{0}")]
    CloudTooLarge(CloudSizeError),
    /// The cloud is malformed or has no usable point.
    #[error("{0}")]
    BadCloud(BadCloudError),
    /// A parameter is out of its range.
    #[error("{0}")]
    InvalidParameter(#[from] ParameterError),
    /// The scene has no observation yet.
    #[error("scene {0:?} has no observation yet")]
    UnknownScene(String),
    /// The observation a plan names was not integrated in time.
    #[error("observation {wanted} was not integrated within {waited_ms} ms (latest: {latest:?})")]
    ObservationTimeout {
        /// The sequence number asked for.
        wanted: u64,
        /// The latest integrated.
        latest: Option<u64>,
        /// How long the plan waited.
        waited_ms: u64,
    },
    /// Perception found no support in the observation, or no model frame in the first.
    #[error("{0}")]
    Perception(SceneError),
    /// The plan was not ready before the deadline.
    #[error("no plan within the {0} ms deadline")]
    Deadline(u32),
    /// The scene's mailbox is full.
    #[error("scene {0:?} is busy (its mailbox is full); try again")]
    Busy(String),
    /// The clouds queued would take more memory than a budget allows.
    #[error(
        "scene {scene:?} is busy: a cloud of {bytes} bytes is over {whose} budget of {budget} bytes of queued clouds; try again"
    )]
    OverBudget {
        /// The scene.
        scene: String,
        /// The cloud's bytes.
        bytes: usize,
        /// Which budget: "the scene's" or "the daemon's".
        whose: &'static str,
        /// That budget, bytes.
        budget: usize,
    },
    /// The daemon already holds its most scenes, and this one is new.
    #[error("scene {scene:?} is refused: the daemon holds its maximum of {max} scenes")]
    TooManyScenes {
        /// The new scene.
        scene: String,
        /// `limits.max_scenes`.
        max: usize,
    },
    /// The daemon is shutting down.
    #[error("the daemon is shutting down")]
    ShuttingDown,
    /// State could not be made durable.
    #[error("state not stored: {0}")]
    Storage(String),
    /// A bug.
    #[error("internal error: {0}")]
    Internal(String),
    /// The scene's stored record failed its check on load.
    #[error(
        "scene {scene:?} is quarantined: its stored record {reason}; it is kept aside, and the scene is refused until it is reset"
    )]
    Quarantined {
        /// The scene.
        scene: String,
        /// Why its record was not loaded.
        reason: String,
    },
}

/// The longest message an error reply or event carries, bytes: an error quotes bad input
/// (a decode error, say), and the input may be a megabyte.
pub const MAX_MESSAGE_BYTES: usize = 512;

impl RequestError {
    /// What the error says, at most [`MAX_MESSAGE_BYTES`] (then cut at a character boundary
    /// and marked with how much was left out): what error replies and events carry.
    pub fn message(&self) -> String {
        let full = self.to_string();
        if full.len() <= MAX_MESSAGE_BYTES {
            return full;
        }
        let mut end = MAX_MESSAGE_BYTES;
        while !full.is_char_boundary(end) {
            end -= 1;
        }
        format!("{}... ({} bytes more)", &full[..end], full.len() - end)
    }

    /// Its wire code.
    pub fn code(&self) -> ErrorCode {
        match self {
            Self::Decode(_) => ErrorCode::Decode,
            Self::Encoding(_) => ErrorCode::Encoding,
            Self::Version(_) => ErrorCode::Version,
            Self::Key(_) => ErrorCode::Key,
            Self::CloudTooLarge(_) => ErrorCode::CloudTooLarge,
            Self::BadCloud(_) => ErrorCode::BadCloud,
            Self::InvalidParameter(_) => ErrorCode::InvalidParameter,
            Self::UnknownScene(_) => ErrorCode::UnknownScene,
            Self::ObservationTimeout { .. } => ErrorCode::ObservationTimeout,
            Self::Perception(_) => ErrorCode::Perception,
            Self::Deadline(_) => ErrorCode::Deadline,
            Self::Busy(_) | Self::TooManyScenes { .. } | Self::OverBudget { .. } => ErrorCode::Busy,
            Self::ShuttingDown => ErrorCode::ShuttingDown,
            Self::Storage(_) => ErrorCode::Storage,
            Self::Internal(_) => ErrorCode::Internal,
            Self::Quarantined { .. } => ErrorCode::Quarantined,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn issue_17_an_error_quotes_at_most_a_short_prefix_of_bad_input() {
        let huge = "é".repeat(600_000);
        let e = RequestError::Decode(format!("invalid type: string {huge:?}"));
        let message = e.message();
        assert!(message.len() <= MAX_MESSAGE_BYTES + 40, "{} bytes", message.len());
        assert!(
            message.ends_with("bytes more)"),
            "{}",
            &message[message.len() - 30..]
        );
        let short = RequestError::Busy("shelf".into());
        assert_eq!(short.message(), short.to_string());
    }

    #[test]
    fn issue_17_the_scene_table_being_full_reads_as_such() {
        let e = RequestError::TooManyScenes {
            scene: "legit".into(),
            max: 3,
        };
        assert_eq!(
            e.message(),
            "scene \"legit\" is refused: the daemon holds its maximum of 3 scenes"
        );
        assert_eq!(e.code(), ErrorCode::Busy);
    }
}
