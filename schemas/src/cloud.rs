//! Point clouds on the wire, laid out as ROS 2's `sensor_msgs/msg/PointCloud2`, so one
//! decoder serves files, bus messages and ROS 2 topics.

use serde::{Deserialize, Serialize};

/// The datatype codes of `sensor_msgs/msg/PointField`.
pub mod datatype {
    /// `int8`.
    pub const INT8: u8 = 1;
    /// `uint8`.
    pub const UINT8: u8 = 2;
    /// `int16`.
    pub const INT16: u8 = 3;
    /// `uint16`.
    pub const UINT16: u8 = 4;
    /// `int32`.
    pub const INT32: u8 = 5;
    /// `uint32`.
    pub const UINT32: u8 = 6;
    /// `float32`.
    pub const FLOAT32: u8 = 7;
    /// `float64`.
    pub const FLOAT64: u8 = 8;

    /// Bytes of one value of `datatype`, or `None` for an unknown code.
    pub fn size(datatype: u8) -> Option<u32> {
        match datatype {
            INT8 | UINT8 => Some(1),
            INT16 | UINT16 => Some(2),
            INT32 | UINT32 | FLOAT32 => Some(4),
            FLOAT64 => Some(8),
            _ => None,
        }
    }
}

/// One field of each point (`sensor_msgs/msg/PointField`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PointField {
    /// Name: `x`, `y`, `z`, `rgb`, `rgba`, ...
    pub name: String,
    /// Byte offset of the field within a point.
    pub offset: u32,
    /// One of [`datatype`]'s codes.
    pub datatype: u8,
    /// Values in the field (1 for x, y, z and colour).
    pub count: u32,
}

/// A point cloud (`sensor_msgs/msg/PointCloud2` without the header).
///
/// `height > 1` means organized: `data` holds `height` rows of `width` points, as the
/// camera's pixels. Invalid points are NaN.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PointCloud2 {
    /// Rows (1 for an unorganized cloud).
    pub height: u32,
    /// Points per row.
    pub width: u32,
    /// The fields of each point.
    pub fields: Vec<PointField>,
    /// Whether multi-byte values are big-endian (Rummage writes little-endian).
    pub is_bigendian: bool,
    /// Bytes per point.
    pub point_step: u32,
    /// Bytes per row.
    pub row_step: u32,
    /// `row_step * height` bytes; base64 in JSON.
    #[serde(with = "crate::bytes")]
    #[schemars(with = "String")]
    pub data: Vec<u8>,
    /// Whether every point is valid (no NaN).
    pub is_dense: bool,
}

impl PointCloud2 {
    /// Number of points (`width * height`).
    pub fn len(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// Whether the cloud has no points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether the cloud keeps the camera's pixel grid.
    pub fn is_organized(&self) -> bool {
        self.height > 1
    }

    /// The field called `name`, if any.
    pub fn field(&self, name: &str) -> Option<&PointField> {
        self.fields.iter().find(|f| f.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Encoding, decode, encode};

    fn tiny() -> PointCloud2 {
        PointCloud2 {
            height: 1,
            width: 1,
            fields: vec![PointField {
                name: "x".into(),
                offset: 0,
                datatype: datatype::FLOAT32,
                count: 1,
            }],
            is_bigendian: false,
            point_step: 4,
            row_step: 4,
            data: 1.5f32.to_le_bytes().to_vec(),
            is_dense: true,
        }
    }

    #[test]
    fn cloud_json_golden_has_base64_data() {
        let json = String::from_utf8(encode(&tiny(), Encoding::Json).unwrap()).unwrap();
        assert_eq!(
            json,
            r#"{"height":1,"width":1,"fields":[{"name":"x","offset":0,"datatype":7,"count":1}],"is_bigendian":false,"point_step":4,"row_step":4,"data":"AADAPw==","is_dense":true}"#
        );
        assert_eq!(
            decode::<PointCloud2>(json.as_bytes(), Encoding::Json).unwrap(),
            tiny()
        );
    }

    #[test]
    fn cloud_bincode_golden_has_raw_data() {
        let bytes = encode(&tiny(), Encoding::Bincode).unwrap();
        let expected: Vec<u8> = [
            &[1u8, 1, 1, 1, b'x', 0, 7, 1, 0, 4, 4, 4][..],
            &1.5f32.to_le_bytes(),
            &[1],
        ]
        .concat();
        assert_eq!(bytes, expected);
        assert_eq!(decode::<PointCloud2>(&bytes, Encoding::Bincode).unwrap(), tiny());
    }

    #[test]
    fn cloud_bytes_decode_from_a_slice_or_a_reader_and_are_checked_against_the_input() {
        let bytes = encode(&tiny(), Encoding::Bincode).unwrap();
        // A reading decoder cannot lend the bytes: it reads them into a buffer of its own.
        let read: PointCloud2 =
            bincode::serde::decode_from_std_read(&mut &bytes[..], bincode::config::standard()).unwrap();
        assert_eq!(read, tiny());
        // The data's length (the byte before its four) claiming more than the input holds is
        // an error, not a read past the end.
        let mut long = bytes.clone();
        assert_eq!(long[11], 4);
        long[11] = 200;
        assert!(decode::<PointCloud2>(&long, Encoding::Bincode).is_err());
        assert!(decode::<PointCloud2>(&bytes[..bytes.len() - 2], Encoding::Bincode).is_err());
    }

    #[test]
    fn bad_base64_is_a_decode_error() {
        let json = r#"{"height":1,"width":1,"fields":[],"is_bigendian":false,"point_step":4,"row_step":4,"data":"!!","is_dense":true}"#;
        assert!(decode::<PointCloud2>(json.as_bytes(), Encoding::Json).is_err());
    }
}
