//! The thin library robots link to talk to `rummaged`.
//!
//! It holds the wire types (re-exported from `rummage-schemas`) and the cloud file
//! readers (PCD and PLY bytes into a PointCloud2 layout), and never the engine. The Zenoh
//! client joins with the daemon.
#![warn(missing_docs)]

pub mod cloud;

pub use rummage_schemas as schemas;
