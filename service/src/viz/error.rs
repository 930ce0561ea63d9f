//! Why the Foxglove view could not start or finish.

use std::path::PathBuf;

/// Why the Foxglove view could not start or finish.
#[derive(Debug, thiserror::Error)]
pub enum VizError {
    /// The WebSocket address is not `HOST:PORT`.
    #[error("foxglove listen address {0:?} is not HOST:PORT (e.g. 127.0.0.1:8765)")]
    Address(String),
    /// The WebSocket server did not start.
    #[error("foxglove WebSocket on {addr}: {source}")]
    Server {
        /// Where it was to listen.
        addr: String,
        /// The SDK's reason.
        source: foxglove::FoxgloveError,
    },
    /// The recording could not be created or finished.
    #[error("recording {path}: {source}")]
    Recording {
        /// The MCAP file.
        path: PathBuf,
        /// The SDK's reason.
        source: foxglove::FoxgloveError,
    },
    /// The recording's file could not be created.
    #[error("recording {path}: {source}")]
    File {
        /// The MCAP file.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The converting thread could not start.
    #[error("the foxglove worker thread: {0}")]
    Thread(std::io::Error),
}
