//! The error a query is refused with (or an error event for a put).

use serde::{Deserialize, Serialize};

/// What kind of error, for programs; the message is for people.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ErrorCode {
    /// The payload is not a valid message of the key's type.
    Decode,
    /// The Zenoh encoding is neither JSON nor bincode.
    Encoding,
    /// The message speaks another protocol version.
    Version,
    /// The key names no valid scene or part.
    Key,
    /// The cloud has more points than the daemon accepts.
    CloudTooLarge,
    /// The cloud is malformed or has no usable point.
    BadCloud,
    /// A parameter is out of its range.
    InvalidParameter,
    /// The scene has no observation yet.
    UnknownScene,
    /// The observation the plan names was not integrated in time.
    ObservationTimeout,
    /// The observation was seen, but perception found no support in it.
    Perception,
    /// The plan was not ready before the deadline.
    Deadline,
    /// The scene's mailbox is full; try again.
    Busy,
    /// The daemon is shutting down.
    ShuttingDown,
    /// State could not be made durable.
    Storage,
    /// A bug: please report it.
    Internal,
    /// The scene's stored record failed its check on load and is kept aside; the scene is
    /// refused until it is reset.
    Quarantined,
}

impl ErrorCode {
    /// The code in words, for people (`unknown_scene` is "unknown scene").
    pub fn words(self) -> &'static str {
        match self {
            Self::Decode => "undecodable message",
            Self::Encoding => "unsupported encoding",
            Self::Version => "another protocol version",
            Self::Key => "no such key",
            Self::CloudTooLarge => "cloud too large",
            Self::BadCloud => "bad cloud",
            Self::InvalidParameter => "invalid parameter",
            Self::UnknownScene => "unknown scene",
            Self::ObservationTimeout => "observation not integrated in time",
            Self::Perception => "perception failed",
            Self::Deadline => "deadline passed",
            Self::Busy => "busy",
            Self::ShuttingDown => "shutting down",
            Self::Storage => "state not stored",
            Self::Internal => "internal error",
            Self::Quarantined => "scene quarantined",
        }
    }
}

/// The payload of a `reply_err`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ErrorReply {
    /// [`crate::PROTOCOL_VERSION`].
    pub version: u16,
    /// What kind.
    pub code: ErrorCode,
    /// Why, in a sentence.
    pub message: String,
}
