//! The PointCloud2 layout both file readers build: packed fields, little-endian.

use super::error::CloudFileError;
use crate::schemas::cloud::{PointCloud2, PointField, datatype};

/// The most bytes one point may take: wider than any point type PCL defines (a VFH
/// signature of 308 floats is 1,232 bytes), and small enough that a header cannot claim
/// gigabytes with a few digits (the `cloud_file` fuzz target found `COUNT 1 177777777777777`).
pub const MAX_POINT_BYTES: u32 = 4_096;

/// Packed fields of one point.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Layout {
    pub fields: Vec<PointField>,
    pub point_step: u32,
}

/// Bytes `field` takes in a point.
pub(crate) fn field_bytes(field: &PointField) -> usize {
    datatype::size(field.datatype).unwrap_or(0) as usize * field.count as usize
}

impl Layout {
    /// Packs `(name, datatype, count)` fields in order; x, y and z must be among them, and a
    /// point may take at most [`MAX_POINT_BYTES`].
    pub fn new(format: &'static str, fields: Vec<(String, u8, u32)>) -> Result<Self, CloudFileError> {
        let mut offset = 0u32;
        let mut packed = Vec::with_capacity(fields.len());
        for (name, datatype, count) in fields {
            let size = datatype::size(datatype).ok_or_else(|| CloudFileError::UnsupportedField {
                format,
                field: name.clone(),
                kind: format!("datatype {datatype}"),
            })?;
            packed.push(PointField {
                name,
                offset,
                datatype,
                count,
            });
            offset = offset.checked_add(size.saturating_mul(count)).ok_or_else(|| {
                CloudFileError::Inconsistent {
                    format,
                    message: "point size overflows".into(),
                }
            })?;
        }
        if offset > MAX_POINT_BYTES {
            return Err(CloudFileError::Inconsistent {
                format,
                message: format!("a point of {offset} bytes is over the {MAX_POINT_BYTES}-byte limit"),
            });
        }
        if ["x", "y", "z"]
            .iter()
            .any(|axis| !packed.iter().any(|f| f.name == *axis))
        {
            return Err(CloudFileError::NoCoordinates { format });
        }
        Ok(Self {
            fields: packed,
            point_step: offset,
        })
    }

    pub fn values_per_point(&self) -> usize {
        self.fields.iter().map(|f| f.count as usize).sum()
    }

    pub fn into_cloud(self, width: u32, height: u32, data: Vec<u8>) -> PointCloud2 {
        let is_dense = !has_nan(&self, &data);
        PointCloud2 {
            height,
            width,
            row_step: width * self.point_step,
            point_step: self.point_step,
            fields: self.fields,
            is_bigendian: false,
            data,
            is_dense,
        }
    }
}

fn has_nan(layout: &Layout, data: &[u8]) -> bool {
    let Some(x) = layout
        .fields
        .iter()
        .find(|f| f.name == "x" && f.datatype == datatype::FLOAT32)
    else {
        return false;
    };
    let step = layout.point_step as usize;
    data.chunks_exact(step).any(|p| {
        let o = x.offset as usize;
        f32::from_le_bytes([p[o], p[o + 1], p[o + 2], p[o + 3]]).is_nan()
    })
}

/// Parses one ascii value of `datatype` and appends its little-endian bytes.
pub(crate) fn parse_ascii_value(
    format: &'static str,
    token: &str,
    datatype: u8,
    line: usize,
    out: &mut Vec<u8>,
) -> Result<(), CloudFileError> {
    let bad = |kind: &str| CloudFileError::BadValue {
        format,
        token: token.to_string(),
        line,
        kind: kind.to_string(),
    };
    match datatype {
        datatype::FLOAT32 => out.extend(token.parse::<f32>().map_err(|_| bad("float32"))?.to_le_bytes()),
        datatype::FLOAT64 => out.extend(token.parse::<f64>().map_err(|_| bad("float64"))?.to_le_bytes()),
        datatype::UINT8 => out.push(token.parse::<u8>().map_err(|_| bad("uint8"))?),
        datatype::INT8 => out.extend(token.parse::<i8>().map_err(|_| bad("int8"))?.to_le_bytes()),
        datatype::UINT16 => out.extend(token.parse::<u16>().map_err(|_| bad("uint16"))?.to_le_bytes()),
        datatype::INT16 => out.extend(token.parse::<i16>().map_err(|_| bad("int16"))?.to_le_bytes()),
        datatype::UINT32 => {
            // PCL writes packed rgb as a float in ascii files; accept both spellings.
            let v = match token.parse::<u32>() {
                Ok(v) => v,
                Err(_) => token.parse::<f32>().map_err(|_| bad("uint32"))?.to_bits(),
            };
            out.extend(v.to_le_bytes());
        }
        datatype::INT32 => out.extend(token.parse::<i32>().map_err(|_| bad("int32"))?.to_le_bytes()),
        _ => return Err(bad("known datatype")),
    }
    Ok(())
}
