//! What a `rummage` command can fail with, and the exit code each failure maps to.

use std::path::PathBuf;

use thiserror::Error;

use rummage_client::cloud::CloudFileError;

use crate::perception::PerceptionError;
use crate::picture::PictureError;
use crate::planner::grid::GridError;
use crate::study::plot::PlotError;
use crate::world::{MapError, OctomapError, WorldError};

/// A failed command. Input problems exit with 2, everything else with 1.
#[derive(Debug, Error)]
pub enum CliError {
    /// The grid or a placement is not valid.
    #[error("{0}")]
    Grid(#[from] GridError),
    /// A placements file could not be read.
    #[error("cannot read placements file {path}: {source}")]
    PlacementsUnreadable {
        /// The file.
        path: PathBuf,
        /// What the file system said.
        source: std::io::Error,
    },
    /// A placements file is not a JSON array of arrays of cell indices.
    #[error("placements file {path} is malformed (want a JSON array of arrays of cell indices): {message}")]
    PlacementsMalformed {
        /// The file.
        path: PathBuf,
        /// What the JSON parser said.
        message: String,
    },
    /// An input file could not be read.
    #[error("cannot read {path}: {source}")]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// What the file system said.
        source: std::io::Error,
    },
    /// A cloud file is not a valid PCD or PLY file.
    #[error("{path}: {source}")]
    CloudFile {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        source: CloudFileError,
    },
    /// Perception refused the cloud.
    #[error("{0}")]
    Perception(#[from] PerceptionError),
    /// The world model refused its bounds or a snapshot.
    #[error("{0}")]
    World(#[from] WorldError),
    /// The scene could not be mapped.
    #[error("{0}")]
    Map(#[from] MapError),
    /// The engine's scene refused the cloud.
    #[error("{0}")]
    Scene(#[from] rummage_engine::scene::SceneError),
    /// The arguments disagree with each other.
    #[error("{0}")]
    Usage(String),
    /// The Foxglove view could not start or finish its recording.
    #[error("{0}")]
    Viz(#[from] crate::viz::VizError),
    /// An output file could not be written.
    #[error("cannot write {path}: {source}")]
    Unwritable {
        /// The file.
        path: PathBuf,
        /// What the file system said.
        source: std::io::Error,
    },
    /// The model cannot be written as OctoMap.
    #[error("{0}")]
    Octomap(#[from] OctomapError),
    /// A figure could not be written.
    #[error("{0}")]
    Plot(#[from] PlotError),
    /// A picture could not be written.
    #[error("{0}")]
    Picture(#[from] PictureError),
    /// The daemon refused, or could not be reached.
    #[error("{0}")]
    Client(#[from] rummage_client::ClientError),
    /// A report could not be encoded as JSON.
    #[error("cannot encode the report as JSON: {0}")]
    Json(serde_json::Error),
    /// Standard output could not be written.
    #[error("cannot write output: {0}")]
    Output(#[from] std::io::Error),
}

impl CliError {
    /// 2 for bad input, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Grid(_)
            | CliError::PlacementsUnreadable { .. }
            | CliError::PlacementsMalformed { .. }
            | CliError::Unreadable { .. }
            | CliError::CloudFile { .. }
            | CliError::Perception(_)
            | CliError::World(_)
            | CliError::Map(_)
            | CliError::Scene(_)
            | CliError::Usage(_) => 2,
            CliError::Client(e) => match e {
                rummage_client::ClientError::Daemon { .. } => 2,
                _ => 1,
            },
            CliError::Plot(_)
            | CliError::Picture(_)
            | CliError::Output(_)
            | CliError::Json(_)
            | CliError::Unwritable { .. }
            | CliError::Viz(_)
            | CliError::Octomap(_) => 1,
        }
    }
}
