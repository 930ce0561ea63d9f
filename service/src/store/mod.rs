//! Durability: each scene's record, written before the reply that acknowledges it.

mod scenes;

pub use scenes::{RecordError, SceneStore, StoreError, Unreadable, decode_stored, encode_stored};
