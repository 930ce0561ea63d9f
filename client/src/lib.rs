//! The thin library robots link to talk to `rummaged`.
//!
//! It depends on `rummage-schemas` only (Zenoh, tokio and the cloud file readers join as
//! the service and perception land) and never on the engine.
#![warn(missing_docs)]

pub use rummage_schemas as schemas;
