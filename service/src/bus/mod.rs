//! The Zenoh adapter: the only module that touches Zenoh. It opens the session, declares
//! the daemon's key expressions, decodes requests, hands them to the scenes and encodes
//! the replies.

mod events;
mod payload;
mod ros2;
mod server;
mod session;

pub use server::{ServeOptions, serve};
pub use session::{BusError, open_session};
