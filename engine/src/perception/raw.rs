//! A point cloud's bytes as the sensor laid them out (the `sensor_msgs/PointCloud2`
//! layout), borrowed: what perception decodes. The service's wire cloud converts into it
//! without copying its data.

/// `sensor_msgs/PointField` datatypes.
pub mod datatype {
    /// int8.
    pub const INT8: u8 = 1;
    /// uint8.
    pub const UINT8: u8 = 2;
    /// int16.
    pub const INT16: u8 = 3;
    /// uint16.
    pub const UINT16: u8 = 4;
    /// int32.
    pub const INT32: u8 = 5;
    /// uint32.
    pub const UINT32: u8 = 6;
    /// float32.
    pub const FLOAT32: u8 = 7;
    /// float64.
    pub const FLOAT64: u8 = 8;
}

/// One field of every point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RawField<'a> {
    /// Its name (`x`, `rgb`, ...).
    pub name: &'a str,
    /// Its byte offset within a point.
    pub offset: u32,
    /// One of [`datatype`].
    pub datatype: u8,
}

/// A cloud's layout and bytes; every size is checked when it is decoded.
#[derive(Debug, Clone, PartialEq)]
pub struct RawCloud<'a> {
    /// Rows (1 when unorganized).
    pub height: u32,
    /// Points per row.
    pub width: u32,
    /// The fields of a point.
    pub fields: Vec<RawField<'a>>,
    /// Whether the values are big-endian.
    pub is_bigendian: bool,
    /// Bytes per point.
    pub point_step: u32,
    /// Bytes per row.
    pub row_step: u32,
    /// The points, row by row.
    pub data: &'a [u8],
}

impl RawCloud<'_> {
    /// The field called `name`.
    pub fn field(&self, name: &str) -> Option<&RawField<'_>> {
        self.fields.iter().find(|f| f.name == name)
    }
}

/// An owned cloud of x, y, z (float32) and a packed `rgb` (uint32) per point, little-endian:
/// what the engine's test renderer (`testing`, behind the `testing` feature) makes.
#[derive(Debug, Clone, PartialEq)]
pub struct XyzRgbCloud {
    /// Rows (1 when unorganized).
    pub height: u32,
    /// Points per row.
    pub width: u32,
    /// 16 bytes a point: x, y, z, rgb.
    pub data: Vec<u8>,
}

impl XyzRgbCloud {
    /// Bytes per point.
    pub const POINT_STEP: u32 = 16;

    /// The fields of every point.
    pub const FIELDS: [RawField<'static>; 4] = [
        RawField {
            name: "x",
            offset: 0,
            datatype: datatype::FLOAT32,
        },
        RawField {
            name: "y",
            offset: 4,
            datatype: datatype::FLOAT32,
        },
        RawField {
            name: "z",
            offset: 8,
            datatype: datatype::FLOAT32,
        },
        RawField {
            name: "rgb",
            offset: 12,
            datatype: datatype::UINT32,
        },
    ];

    /// Its layout, borrowed.
    pub fn raw(&self) -> RawCloud<'_> {
        RawCloud {
            height: self.height,
            width: self.width,
            fields: Self::FIELDS.to_vec(),
            is_bigendian: false,
            point_step: Self::POINT_STEP,
            row_step: self.width * Self::POINT_STEP,
            data: &self.data,
        }
    }
}

impl<'a> From<&'a XyzRgbCloud> for RawCloud<'a> {
    fn from(cloud: &'a XyzRgbCloud) -> Self {
        cloud.raw()
    }
}
