//! Durability: each scene's record, written before the reply that acknowledges it.

mod scenes;

#[cfg(test)]
pub(crate) use scenes::RecordError;
pub(crate) use scenes::{SceneStore, StoreError};
pub use scenes::{decode_stored, encode_stored};
