//! Planning: Algorithm 1 (adaptive horizon) over any [`ExplorationModel`], and its worlds.

mod explorer;
pub mod grid;
mod horizon;
mod model;
mod reach;
mod rollout;
mod search;
pub mod shelf;

pub use explorer::{
    Environment, ExplorationEnd, ExplorationReport, ExploreConfig, Policy, explore, explore_with,
};
pub use horizon::{Plan, PlanDecision, Strategy, plan};
pub use model::{ExplorationModel, Gain, ObjectKey};
pub use reach::{Reach, informative_reachable};
pub use rollout::{
    CHAIN_MOVES, REFINED_CANDIDATES, ROLLOUT_CANDIDATES, ROLLOUT_DEPTH, ROLLOUT_PER_OBJECT, UNSEEN_COST,
    plan_by_rollout,
};
pub use search::{BestSequence, SearchLimits, SearchOutcome, best_sequence};
