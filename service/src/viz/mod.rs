//! What the daemon believes, for the Foxglove app: every scene's cloud, world model,
//! objects, target samples, plan and status as Foxglove messages, served live over a
//! WebSocket and recorded to MCAP. It only converts and sends; the engine knows nothing of
//! it.

mod entities;
mod error;
mod frame;
mod geometry;
mod recorder;
mod status;
mod topics;
mod world;

pub use error::VizError;
pub use frame::{Frame, SimTruth, TruthObject, TruthShape};
pub use geometry::now_ns;
pub use recorder::{DEFAULT_LISTEN, Viz};
