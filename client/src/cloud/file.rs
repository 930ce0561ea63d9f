//! Choosing the reader by file name.

use super::error::CloudFileError;
use super::pcd::read_pcd;
use super::ply::read_ply;
use crate::schemas::cloud::PointCloud2;

/// The default cap on points per cloud (5 million).
pub const DEFAULT_MAX_POINTS: usize = 5_000_000;

/// A cloud read from a file, with the sensor pose it records when it has one.
#[derive(Debug, Clone, PartialEq)]
pub struct CloudFile {
    /// The points.
    pub cloud: PointCloud2,
    /// PCD's VIEWPOINT (tx ty tz qw qx qy qz); `None` for PLY.
    pub viewpoint: Option<[f64; 7]>,
}

/// Reads `bytes` as PCD or PLY, chosen by `name`'s extension (case-insensitive).
///
/// ```no_run
/// let bytes = std::fs::read("scene.pcd")?;
/// let file = rummage_client::cloud::read_cloud_file("scene.pcd", &bytes, 5_000_000)?;
/// println!("{} x {} points", file.cloud.width, file.cloud.height);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_cloud_file(name: &str, bytes: &[u8], max_points: usize) -> Result<CloudFile, CloudFileError> {
    let lower = name.to_ascii_lowercase();
    if lower.ends_with(".pcd") {
        let pcd = read_pcd(bytes, max_points)?;
        Ok(CloudFile {
            cloud: pcd.cloud,
            viewpoint: Some(pcd.viewpoint),
        })
    } else if lower.ends_with(".ply") {
        Ok(CloudFile {
            cloud: read_ply(bytes, max_points)?,
            viewpoint: None,
        })
    } else {
        Err(CloudFileError::UnknownFormat(name.to_string()))
    }
}
