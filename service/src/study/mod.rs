//! Seeded experiments on the engine: the paper's grid study and its figures.

pub mod grid;
pub mod paper;
pub mod plot;

pub use rummage_engine::seed::{StudyRng, stream};
