//! The object-search planner on the shelf (paper V-A Planning b-f): target samples in the
//! hidden space, moves, information gain, and the one adaptive-horizon search.

mod chain;
mod free_columns;
mod geometry;
mod mask;
mod model;
mod moves;
mod plan;
mod prior;
mod sample_set;
mod samples;
mod scene;
mod shadow;
mod synthetic;

pub use geometry::{footprints_overlap, halton, segment_hits};
pub use mask::{MAX_OBJECTS, ObjectMask};
pub use model::{Place, ShelfBelief, ShelfModel, ShelfMove};
pub use moves::{Arm, MoveKind, Placement};
pub use plan::{PlannedMove, ShelfPlan, ShelfStatus, TargetSpec, plan_shelf};
pub use prior::{DensityEvidence, DensityPrior, FLOOR_BAND_M, PRIOR_AREA_M2, hidden_floor_m2};
pub use sample_set::SampleSet;
pub use samples::TargetSamples;
pub use scene::{ArmReach, FailedMove, ShelfObject, ShelfParams, ShelfScene};
pub use synthetic::{camera_over_support, synthetic_world};

#[cfg(test)]
mod tests;
