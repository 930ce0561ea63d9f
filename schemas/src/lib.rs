//! Rummage's wire types: the only crate that derives serde.
//!
//! Every message has one bincode form (the native Rust path, bincode 2 wire format) and
//! one JSON form (for every other language), both through [`codec`]. Engine types stay
//! private to `rummage-service` and are converted at its boundary.
#![warn(missing_docs)]

pub mod bus;
mod bytes;
mod cdr_lengths;
pub mod cloud;
pub mod codec;
pub mod config;
pub mod keys;
pub mod perception;
pub mod plan;
pub mod ros2;
pub mod store;
pub mod study;
mod words;
pub mod world;

pub use codec::{CodecError, Encoding, decode, encode};

/// The version of the protocol this crate speaks, carried by every bus message.
pub const PROTOCOL_VERSION: u16 = 5;
