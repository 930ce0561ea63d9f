//! The thin library robots link to talk to `rummaged`.
//!
//! It holds the wire types (re-exported from `rummage-schemas`), the cloud file readers
//! (PCD and PLY bytes into a PointCloud2 layout) and the Zenoh [`Client`], and never the
//! engine.
//!
//! ```no_run
//! use rummage_client::{Client, ClientConfig, SceneId, observation};
//! use rummage_client::schemas::bus::PlanRequest;
//!
//! # async fn demo() -> Result<(), Box<dyn std::error::Error>> {
//! let client = Client::connect(ClientConfig::connect_to("tcp/127.0.0.1:7447")).await?;
//! let scene = SceneId::new("fridge")?;
//! let bytes = std::fs::read("shelf.pcd")?;
//! let file = rummage_client::cloud::read_cloud_file("shelf.pcd", &bytes, 5_000_000)?;
//! let reply = client
//!     .observe_and_plan(&scene, observation(file.cloud, 1), PlanRequest::for_target([0.04, 0.04, 0.1]))
//!     .await?;
//! for action in &reply.plan.actions {
//!     println!("{} object {} to {:?}", action.kind, action.object, action.to.position);
//! }
//! # Ok(())
//! # }
//! ```
#![warn(missing_docs)]

mod client;
pub mod cloud;
mod config;
mod error;
mod events;
mod trust;

pub use client::{Client, observation};
pub use config::{ClientConfig, Credentials};
pub use error::ClientError;
pub use events::EventStream;
pub use rummage_schemas as schemas;
pub use rummage_schemas::keys::SceneId;
