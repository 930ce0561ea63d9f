//! Cloud files (PCD, PLY) read from bytes into the wire's PointCloud2 layout, so a thin
//! client can send a file without the engine.

mod error;
mod file;
mod layout;
mod pcd;
mod ply;

pub use error::CloudFileError;
pub use file::{CloudFile, DEFAULT_MAX_POINTS, read_cloud_file};
pub use pcd::{PcdCloud, read_pcd};
pub use ply::read_ply;
