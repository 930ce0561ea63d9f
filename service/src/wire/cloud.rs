//! A wire cloud (`sensor_msgs/PointCloud2` of `rummage-schemas`) as the engine's raw cloud,
//! borrowed: the data is not copied.

use rummage_engine::perception::{RawCloud, RawField};
use rummage_schemas::cloud::PointCloud2;

/// `cloud`'s layout and bytes for perception.
pub fn raw_cloud(cloud: &PointCloud2) -> RawCloud<'_> {
    RawCloud {
        height: cloud.height,
        width: cloud.width,
        fields: cloud
            .fields
            .iter()
            .map(|f| RawField {
                name: &f.name,
                offset: f.offset,
                datatype: f.datatype,
            })
            .collect(),
        is_bigendian: cloud.is_bigendian,
        point_step: cloud.point_step,
        row_step: cloud.row_step,
        data: &cloud.data,
    }
}
