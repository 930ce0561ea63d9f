//! PCD v0.7 (ascii, binary, binary_compressed) into a PointCloud2 layout.
//!
//! The header is parsed by the `pcd-rs` crate; the body is laid out here, straight into
//! the PointCloud2 byte layout (pcd-rs yields one allocation per point, about 120 ms for a
//! 640 x 480 frame; this path takes a few). LZF comes from the `lzf` crate.

use std::io::Cursor;

use pcd_rs::metas::{DataKind, PcdMeta, ValueKind};

use super::error::CloudFileError;
use super::layout::{Layout, field_bytes, parse_ascii_value};
use crate::schemas::cloud::{PointCloud2, datatype};

const FORMAT: &str = "PCD";

/// A cloud read from a PCD file, with the sensor pose the file records.
#[derive(Debug, Clone, PartialEq)]
pub struct PcdCloud {
    /// The points, in the file's own fields.
    pub cloud: PointCloud2,
    /// VIEWPOINT: translation x y z then rotation qw qx qy qz, as written.
    pub viewpoint: [f64; 7],
}

fn datatype_of(kind: ValueKind, field: &str) -> Result<u8, CloudFileError> {
    Ok(match kind {
        ValueKind::U8 => datatype::UINT8,
        ValueKind::U16 => datatype::UINT16,
        ValueKind::U32 => datatype::UINT32,
        ValueKind::I8 => datatype::INT8,
        ValueKind::I16 => datatype::INT16,
        ValueKind::I32 => datatype::INT32,
        ValueKind::F32 => datatype::FLOAT32,
        ValueKind::F64 => datatype::FLOAT64,
        ValueKind::U64 | ValueKind::I64 => {
            return Err(CloudFileError::UnsupportedField {
                format: FORMAT,
                field: field.to_string(),
                kind: format!("{kind:?}"),
            });
        }
    })
}

/// Reads a PCD file held in `bytes`, refusing clouds of more than `max_points` points.
pub fn read_pcd(bytes: &[u8], max_points: usize) -> Result<PcdCloud, CloudFileError> {
    let mut cursor = Cursor::new(bytes);
    let meta = PcdMeta::from_reader(&mut cursor).map_err(|e| CloudFileError::Header {
        format: FORMAT,
        message: e.to_string(),
    })?;
    let body = &bytes[(cursor.position() as usize).min(bytes.len())..];

    let points = usize::try_from(meta.num_points).unwrap_or(usize::MAX);
    if points > max_points {
        return Err(CloudFileError::TooManyPoints {
            points,
            cap: max_points,
        });
    }
    if meta.width.checked_mul(meta.height) != Some(meta.num_points) {
        return Err(CloudFileError::Inconsistent {
            format: FORMAT,
            message: format!(
                "WIDTH {} x HEIGHT {} is not POINTS {}",
                meta.width, meta.height, meta.num_points
            ),
        });
    }
    let fields = meta
        .field_defs
        .iter()
        .map(|f| {
            let count = u32::try_from(f.count).map_err(|_| CloudFileError::Inconsistent {
                format: FORMAT,
                message: format!("field {} has COUNT {}", f.name, f.count),
            })?;
            Ok((f.name.clone(), datatype_of(f.kind, &f.name)?, count))
        })
        .collect::<Result<Vec<_>, CloudFileError>>()?;
    let layout = Layout::new(FORMAT, fields)?;
    let step = layout.point_step as usize;
    // At most MAX_POINT_BYTES a point and the caller's most points: no overflow.
    let data_len = points.saturating_mul(step);

    let data = match meta.data {
        DataKind::Binary => {
            if body.len() < data_len {
                return Err(truncated(data_len, body.len()));
            }
            body[..data_len].to_vec()
        }
        DataKind::BinaryCompressed => decompress(body, &layout, points)?,
        DataKind::Ascii => read_ascii(body, &layout, points)?,
    };
    let v = &meta.viewpoint;
    Ok(PcdCloud {
        cloud: layout.into_cloud(meta.width as u32, meta.height as u32, data),
        viewpoint: [v.tx, v.ty, v.tz, v.qw, v.qx, v.qy, v.qz],
    })
}

fn truncated(expected: usize, found: usize) -> CloudFileError {
    CloudFileError::Truncated {
        format: FORMAT,
        expected,
        found,
        unit: "bytes",
    }
}

/// binary_compressed: two little-endian u32 (compressed and raw sizes), then LZF of the
/// points stored field by field (all x, then all y, ...), which is transposed back here.
fn decompress(body: &[u8], layout: &Layout, points: usize) -> Result<Vec<u8>, CloudFileError> {
    let word = |at: usize| -> Result<usize, CloudFileError> {
        let b = body
            .get(at..at + 4)
            .ok_or_else(|| truncated(at + 4, body.len()))?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
    };
    let (compressed, raw) = (word(0)?, word(4)?);
    let step = layout.point_step as usize;
    // LZF expands at most about 100-fold: a larger claim is not allocated.
    if raw > compressed.saturating_mul(LZF_MAX_EXPANSION) {
        return Err(CloudFileError::Inconsistent {
            format: FORMAT,
            message: format!("binary_compressed block claims {raw} bytes from {compressed}"),
        });
    }
    if raw != points.saturating_mul(step) {
        return Err(CloudFileError::Inconsistent {
            format: FORMAT,
            message: format!(
                "binary_compressed block holds {raw} bytes, {points} points of {step} bytes need {}",
                points * step
            ),
        });
    }
    if points == 0 {
        return Ok(Vec::new());
    }
    let block = body
        .get(8..8 + compressed)
        .ok_or_else(|| truncated(8 + compressed, body.len()))?;
    let by_field = lzf::decompress(block, raw).map_err(|e| CloudFileError::Compression(format!("{e:?}")))?;
    if by_field.len() != raw {
        return Err(CloudFileError::Compression(format!(
            "decompressed to {} bytes, expected {raw}",
            by_field.len()
        )));
    }
    let mut data = vec![0u8; raw];
    for field in &layout.fields {
        let (offset, width) = (field.offset as usize, field_bytes(field));
        let column = &by_field[offset * points..(offset + width) * points];
        for (i, value) in column.chunks_exact(width).enumerate() {
            data[i * step + offset..i * step + offset + width].copy_from_slice(value);
        }
    }
    Ok(data)
}

/// The most an LZF block expands: a back reference of at most 264 bytes takes 2 or 3.
const LZF_MAX_EXPANSION: usize = 132;

fn read_ascii(body: &[u8], layout: &Layout, points: usize) -> Result<Vec<u8>, CloudFileError> {
    let text = String::from_utf8_lossy(body);
    // Reserve what the header says only as far as the text could hold it (a value is at
    // least one character and a separator, at most 8 bytes): it grows as lines are read.
    let claimed = points.saturating_mul(layout.point_step as usize);
    let mut data = Vec::with_capacity(claimed.min(body.len().saturating_mul(4)));
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    for line_no in 1..=points {
        let line = lines.next().ok_or(CloudFileError::Truncated {
            format: FORMAT,
            expected: points,
            found: line_no - 1,
            unit: "points",
        })?;
        let mut tokens = line.split_ascii_whitespace();
        for field in &layout.fields {
            for _ in 0..field.count {
                let token = tokens.next().ok_or_else(|| CloudFileError::Truncated {
                    format: FORMAT,
                    expected: layout.values_per_point(),
                    found: line.split_ascii_whitespace().count(),
                    unit: "values",
                })?;
                parse_ascii_value(FORMAT, token, field.datatype, line_no, &mut data)?;
            }
        }
    }
    Ok(data)
}
