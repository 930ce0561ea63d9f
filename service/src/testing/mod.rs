//! Helpers for the engine's unit tests.

pub mod scene;
