//! The paper's grid world (Section III).

mod belief;
mod board;
mod model;
mod oracle;
mod world;

pub use belief::{DEFAULT_MAX_BELIEFS, GridBeliefPlanner, NoBeliefPlan, UNKNOWN_CELL_COST};
pub use board::{Board, CellMask, GridError, bit, cells_of, has};
pub use model::{GridBelief, GridModel, GridMove};
pub use oracle::{OracleOutcome, oracle_plan};
pub use world::GridWorld;

#[cfg(test)]
mod belief_tests;
#[cfg(test)]
mod tests;
