//! Scenes with known answers for tests and benchmarks: a small ray caster (not used by the
//! engine itself).

pub mod scene;
