//! The boundary between engine types and wire types: conversions only.

mod perception;

pub use perception::{millis, object_info, perception_report, timings};
