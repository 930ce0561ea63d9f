//! The paper's grid world (Section III).

mod board;
mod model;
mod world;

pub use board::{Board, CellMask, GridError, bit, cells_of, has};
pub use model::{GridBelief, GridModel, GridMove};
pub use world::GridWorld;

#[cfg(test)]
mod tests;
