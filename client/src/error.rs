//! What can go wrong talking to a daemon.

use rummage_schemas::bus::ErrorCode;

/// A failed request.
#[derive(Debug, thiserror::Error)]
pub enum ClientError {
    /// Zenoh refused (configuration, session, declaration).
    #[error("zenoh: {0}")]
    Zenoh(String),
    /// No daemon answered on the key within the timeout.
    #[error("no daemon answered on {key} within {timeout_ms} ms")]
    NoReply {
        /// The key expression asked.
        key: String,
        /// The wait, milliseconds.
        timeout_ms: u64,
    },
    /// No daemon declares the key: nobody serves the scene (its daemon is down, or no
    /// daemon's `scenes` match it). Zenoh says so at once, not after the timeout.
    #[error("no daemon serves scene {scene} (nothing answers {key})")]
    NoDaemon {
        /// The scene.
        scene: String,
        /// The key expression asked.
        key: String,
    },
    /// Only sessions that no daemon's token names answered: something else on the bus
    /// replied in a daemon's place, and its replies were dropped.
    #[error("{replies} replies on {key} came from no known daemon, and were dropped")]
    Untrusted {
        /// The key expression asked.
        key: String,
        /// How many replies were dropped.
        replies: usize,
    },
    /// The daemon refused the request.
    #[error("the daemon refused ({}): {message}", code.words())]
    Daemon {
        /// What kind of error.
        code: ErrorCode,
        /// Why.
        message: String,
    },
    /// A payload could not be encoded or decoded.
    #[error("payload: {0}")]
    Codec(String),
}

impl ClientError {
    /// The daemon's error code, if the daemon refused.
    pub fn code(&self) -> Option<ErrorCode> {
        match self {
            Self::Daemon { code, .. } => Some(*code),
            _ => None,
        }
    }
}
