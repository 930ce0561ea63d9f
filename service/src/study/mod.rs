//! Seeded experiments on the engine: the paper's grid study and its figures.

pub mod grid;
pub mod paper;
pub mod plot;
mod seed;

pub use seed::{StudyRng, stream};
