//! ROS 2 clouds as rmw_zenoh publishes them: `sensor_msgs/msg/PointCloud2` in CDR
//! (little- or big-endian encapsulation), and the key expressions rmw_zenoh and
//! zenoh-bridge-ros2dds put them on. The daemon subscribes to them for the scenes its
//! config feeds from ROS 2 (issue 8).

use serde::{Deserialize, Serialize};

use crate::cloud::{PointCloud2, PointField};

/// The DDS type name rmw_zenoh puts in its key expressions.
pub const POINT_CLOUD2_TYPE: &str = "sensor_msgs::msg::dds_::PointCloud2_";

/// The type hash of `sensor_msgs/msg/PointCloud2` (ROS 2 Jazzy and later), as rmw_zenoh
/// puts it in keys and liveliness tokens.
pub const POINT_CLOUD2_TYPE_HASH: &str =
    "RIHS01_9198cabf7da3796ae6fe19c4cb3bdd3525492988c70522628af5daa124bae2b5";

/// The ROS 2 node name the daemon's rmw_zenoh liveliness tokens give it.
pub const RMW_NODE_NAME: &str = "rummaged";

/// The QoS a subscription token announces, in rmw_zenoh's key form (reliability, durability,
/// history and depth, deadline, lifespan, liveliness; empty is the default): best effort with
/// a depth of 5, ROS 2's sensor-data profile, which matches reliable and best-effort
/// publishers alike.
const SENSOR_QOS: &str = "2::,5:,:,:,,";

/// A name in a liveliness token: rmw_zenoh writes each `/` as `%`.
fn mangle(name: &str) -> String {
    name.replace('/', "%")
}

/// The liveliness token rmw_zenoh's graph reads as node [`RMW_NODE_NAME`] of the session
/// `zid` (`ros2 node list` shows it): `@ros2_lv/<domain>/<zid>/<node id>/<node id>/NN/
/// <enclave>/<namespace>/<name>`, the root enclave and namespace mangled to `%`.
pub fn rmw_node_token(domain: u32, zid: &str) -> String {
    format!("@ros2_lv/{domain}/{zid}/0/0/NN/%/%/{RMW_NODE_NAME}")
}

/// The liveliness token of a `PointCloud2` subscription of that node on `topic`, entity
/// `entity` (unique within the session, above 0), so that `ros2 topic info` on the robot
/// lists the daemon among the topic's subscribers.
pub fn rmw_subscription_token(domain: u32, zid: &str, entity: u32, topic: &str) -> String {
    let topic = format!("/{}", topic.trim_start_matches('/').trim_end_matches('/'));
    format!(
        "@ros2_lv/{domain}/{zid}/0/{entity}/MS/%/%/{RMW_NODE_NAME}/{}/{POINT_CLOUD2_TYPE}/{POINT_CLOUD2_TYPE_HASH}/{SENSOR_QOS}",
        mangle(&topic)
    )
}

/// How a ROS 2 topic reaches Zenoh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Ros2KeyStyle {
    /// rmw_zenoh: `<domain>/<topic>/<type>/<type hash>`.
    #[default]
    RmwZenoh,
    /// zenoh-bridge-ros2dds: the topic name alone (without its leading slash).
    Bridge,
}

/// The key expression a `PointCloud2` topic arrives on; the type-hash chunk of
/// rmw_zenoh is matched with `*`.
///
/// ```
/// use rummage_schemas::ros2::{Ros2KeyStyle, point_cloud_key};
/// assert_eq!(
///     point_cloud_key(Ros2KeyStyle::RmwZenoh, 0, "/camera/depth/points"),
///     "0/camera/depth/points/sensor_msgs::msg::dds_::PointCloud2_/*"
/// );
/// assert_eq!(point_cloud_key(Ros2KeyStyle::Bridge, 0, "/camera/points"), "camera/points");
/// ```
pub fn point_cloud_key(style: Ros2KeyStyle, domain: u32, topic: &str) -> String {
    let topic = topic.trim_start_matches('/').trim_end_matches('/');
    match style {
        Ros2KeyStyle::RmwZenoh => format!("{domain}/{topic}/{POINT_CLOUD2_TYPE}/*"),
        Ros2KeyStyle::Bridge => topic.to_string(),
    }
}

/// `builtin_interfaces/msg/Time`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct RosTime {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds within the second.
    pub nanosec: u32,
}

/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct RosHeader {
    /// When the cloud was taken.
    pub stamp: RosTime,
    /// The frame it is expressed in.
    pub frame_id: String,
}

/// `sensor_msgs/msg/PointField`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RosPointField {
    /// Name.
    pub name: String,
    /// Byte offset within a point.
    pub offset: u32,
    /// Datatype code (the same codes as [`crate::cloud::datatype`]).
    pub datatype: u8,
    /// Values.
    pub count: u32,
}

/// `sensor_msgs/msg/PointCloud2`, field for field as CDR lays it out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RosPointCloud2 {
    /// Stamp and frame.
    pub header: RosHeader,
    /// Rows.
    pub height: u32,
    /// Points per row.
    pub width: u32,
    /// The fields of each point.
    pub fields: Vec<RosPointField>,
    /// Byte order of `data`.
    pub is_bigendian: bool,
    /// Bytes per point.
    pub point_step: u32,
    /// Bytes per row.
    pub row_step: u32,
    /// The points.
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
    /// No invalid points.
    pub is_dense: bool,
}

/// Why a ROS 2 payload was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Ros2Error {
    /// Not a CDR-encoded `PointCloud2` (or one larger than the limit).
    #[error("not a CDR sensor_msgs/msg/PointCloud2: {0}")]
    Cdr(String),
}

impl RosPointCloud2 {
    /// Decodes a CDR payload (with its 4-byte encapsulation header), reading at most
    /// `max_bytes`.
    pub fn from_cdr(payload: &[u8], max_bytes: u64) -> Result<Self, Ros2Error> {
        // Every length must fit in the payload before `cdr` allocates it.
        crate::cdr_lengths::check_point_cloud2(payload).map_err(|e| Ros2Error::Cdr(e.to_string()))?;
        cdr::deserialize_from(payload, cdr::Bounded(max_bytes)).map_err(|e| Ros2Error::Cdr(e.to_string()))
    }

    /// Encodes as little-endian CDR, as rmw_zenoh publishes.
    pub fn to_cdr(&self) -> Result<Vec<u8>, Ros2Error> {
        cdr::serialize::<_, _, cdr::CdrLe>(self, cdr::Infinite).map_err(|e| Ros2Error::Cdr(e.to_string()))
    }

    /// The stamp, nanoseconds since the Unix epoch (0 before it).
    pub fn stamp_ns(&self) -> u64 {
        u64::try_from(self.header.stamp.sec)
            .map_or(0, |s| s * 1_000_000_000 + u64::from(self.header.stamp.nanosec))
    }

    /// The cloud without its header.
    pub fn into_cloud(self) -> PointCloud2 {
        PointCloud2 {
            height: self.height,
            width: self.width,
            fields: self
                .fields
                .into_iter()
                .map(|f| PointField {
                    name: f.name,
                    offset: f.offset,
                    datatype: f.datatype,
                    count: f.count,
                })
                .collect(),
            is_bigendian: self.is_bigendian,
            point_step: self.point_step,
            row_step: self.row_step,
            data: self.data,
            is_dense: self.is_dense,
        }
    }

    /// `cloud` with a header.
    pub fn from_cloud(cloud: &PointCloud2, header: RosHeader) -> Self {
        Self {
            header,
            height: cloud.height,
            width: cloud.width,
            fields: cloud
                .fields
                .iter()
                .map(|f| RosPointField {
                    name: f.name.clone(),
                    offset: f.offset,
                    datatype: f.datatype,
                    count: f.count,
                })
                .collect(),
            is_bigendian: cloud.is_bigendian,
            point_step: cloud.point_step,
            row_step: cloud.row_step,
            data: cloud.data.clone(),
            is_dense: cloud.is_dense,
        }
    }
}

/// The attachment rmw_zenoh sends with every sample: sequence number (i64), source
/// timestamp (i64, ns), then the publisher's GID (a length byte, 16 bytes), 33 bytes in
/// all, little-endian.
pub fn rmw_attachment(sequence: i64, source_timestamp_ns: i64, gid: [u8; 16]) -> Vec<u8> {
    let mut out = Vec::with_capacity(33);
    out.extend_from_slice(&sequence.to_le_bytes());
    out.extend_from_slice(&source_timestamp_ns.to_le_bytes());
    out.push(16);
    out.extend_from_slice(&gid);
    out
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn small() -> RosPointCloud2 {
        RosPointCloud2 {
            header: RosHeader {
                stamp: RosTime { sec: 2, nanosec: 5 },
                frame_id: "cam".into(),
            },
            height: 1,
            width: 1,
            fields: vec![RosPointField {
                name: "x".into(),
                offset: 0,
                datatype: 7,
                count: 1,
            }],
            is_bigendian: false,
            point_step: 4,
            row_step: 4,
            data: 1.5f32.to_le_bytes().to_vec(),
            is_dense: true,
        }
    }

    /// The CDR layout by hand: encapsulation, then each member aligned to its size
    /// (relative to the end of the header), strings with their NUL and a u32 length.
    #[test]
    fn golden_cdr_of_a_one_point_cloud() {
        let bytes = small().to_cdr().unwrap();
        let mut want = vec![0, 1, 0, 0];
        want.extend_from_slice(&2i32.to_le_bytes());
        want.extend_from_slice(&5u32.to_le_bytes());
        want.extend_from_slice(&4u32.to_le_bytes());
        want.extend_from_slice(b"cam\0");
        want.extend_from_slice(&1u32.to_le_bytes()); // height
        want.extend_from_slice(&1u32.to_le_bytes()); // width
        want.extend_from_slice(&1u32.to_le_bytes()); // one field
        want.extend_from_slice(&2u32.to_le_bytes());
        want.extend_from_slice(b"x\0");
        want.extend_from_slice(&[0, 0]); // align offset to 4
        want.extend_from_slice(&0u32.to_le_bytes());
        want.push(7);
        want.extend_from_slice(&[0, 0, 0]); // align count to 4
        want.extend_from_slice(&1u32.to_le_bytes());
        want.push(0); // is_bigendian
        want.extend_from_slice(&[0, 0, 0]);
        want.extend_from_slice(&4u32.to_le_bytes()); // point_step
        want.extend_from_slice(&4u32.to_le_bytes()); // row_step
        want.extend_from_slice(&4u32.to_le_bytes()); // data length
        want.extend_from_slice(&1.5f32.to_le_bytes());
        want.push(1); // is_dense
        assert_eq!(bytes, want);
        assert_eq!(RosPointCloud2::from_cdr(&bytes, 1 << 20).unwrap(), small());
    }

    #[test]
    fn truncated_or_oversized_payloads_are_refused() {
        let bytes = small().to_cdr().unwrap();
        assert!(RosPointCloud2::from_cdr(&bytes[..bytes.len() - 3], 1 << 20).is_err());
        assert!(RosPointCloud2::from_cdr(&bytes, 16).is_err());
        assert!(RosPointCloud2::from_cdr(b"nonsense", 1 << 20).is_err());
    }

    /// Found by the `ros2_cdr` fuzz target: a payload whose byte sequence claims 4 GiB made
    /// the `cdr` crate allocate it before reading; every length is now checked first.
    #[test]
    fn issue_17_a_cdr_length_past_the_payload_is_refused_before_any_allocation() {
        let mut payload = small().to_cdr().unwrap();
        // The data sequence's length prefix sits 4 bytes before the data and its flag.
        let data = small().data.len();
        let at = payload.len() - 1 - data - 4;
        payload[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
        let e = RosPointCloud2::from_cdr(&payload, u64::MAX).unwrap_err();
        assert!(e.to_string().contains("data runs past the end"), "{e}");
    }

    #[test]
    fn attachment_is_33_bytes() {
        assert_eq!(rmw_attachment(1, 2, [7; 16]).len(), 33);
    }
}
