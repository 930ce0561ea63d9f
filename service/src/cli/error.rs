//! What a `rummage` command can fail with, and the exit code each failure maps to.

use std::path::PathBuf;

use thiserror::Error;

use crate::planner::grid::GridError;
use crate::study::plot::PlotError;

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
    /// A figure could not be written.
    #[error("{0}")]
    Plot(#[from] PlotError),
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
            | CliError::PlacementsMalformed { .. } => 2,
            CliError::Plot(_) | CliError::Output(_) => 1,
        }
    }
}
