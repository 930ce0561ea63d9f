//! Why a scene refused an observation, a plan or a move.

use crate::perception::PerceptionError;
use crate::world::{MapError, WorldError};

/// A refused scene operation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// An observation's sequence number is not after the latest one's.
    #[error(
        "observation sequence {sequence} is not after the latest, {latest} (reset the scene to start over)"
    )]
    OldSequence {
        /// The observation's.
        sequence: u64,
        /// The latest integrated.
        latest: u64,
    },
    /// The cloud could not be perceived.
    #[error("{0}")]
    Perception(#[from] PerceptionError),
    /// The first cloud gave no model frame.
    #[error("{0}")]
    Frame(#[from] MapError),
    /// The world model refused the first cloud's bounds.
    #[error("{0}")]
    World(#[from] WorldError),
    /// The scene has seen nothing yet.
    #[error("the scene has no observation yet")]
    NotObserved,
    /// A move names an object the scene does not have.
    #[error("no object {0} in the scene")]
    NoSuchObject(u32),
}
