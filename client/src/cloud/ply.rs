//! PLY (ascii, binary little- and big-endian) vertices into a PointCloud2 layout.
//!
//! Parsing is the `ply-rs-bw` crate's; this file keeps the vertex element's x, y, z (as
//! float32) and, when present, red, green, blue packed into a uint32 `rgb` field.

use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{DefaultElement, Property};

use super::error::CloudFileError;
use super::layout::Layout;
use crate::schemas::cloud::{PointCloud2, datatype};

const FORMAT: &str = "PLY";

fn scalar(p: &Property) -> Option<f64> {
    Some(match *p {
        Property::Char(v) => f64::from(v),
        Property::UChar(v) => f64::from(v),
        Property::Short(v) => f64::from(v),
        Property::UShort(v) => f64::from(v),
        Property::Int(v) => f64::from(v),
        Property::UInt(v) => f64::from(v),
        Property::Float(v) => f64::from(v),
        Property::Double(v) => v,
        _ => return None,
    })
}

fn channel(p: &Property) -> Option<u8> {
    match *p {
        Property::UChar(v) => Some(v),
        // Float colours are in [0, 1].
        Property::Float(v) => Some((v.clamp(0.0, 1.0) * 255.0).round() as u8),
        Property::Double(v) => Some((v.clamp(0.0, 1.0) * 255.0).round() as u8),
        _ => scalar(p).map(|v| v.clamp(0.0, 255.0) as u8),
    }
}

/// Reads the vertices of a PLY file held in `bytes`, refusing more than `max_points`.
pub fn read_ply(bytes: &[u8], max_points: usize) -> Result<PointCloud2, CloudFileError> {
    let parser = Parser::<DefaultElement>::new();
    let header = parser
        .read_ply_header(&mut &bytes[..])
        .map_err(|e| CloudFileError::Header {
            format: FORMAT,
            message: e.to_string(),
        })?;
    let vertex = header
        .elements
        .get("vertex")
        .ok_or_else(|| CloudFileError::Header {
            format: FORMAT,
            message: "no `vertex` element".into(),
        })?;
    if vertex.count > max_points {
        return Err(CloudFileError::TooManyPoints {
            points: vertex.count,
            cap: max_points,
        });
    }
    let has = |name: &str| vertex.properties.contains_key(name);
    if !(has("x") && has("y") && has("z")) {
        return Err(CloudFileError::NoCoordinates { format: FORMAT });
    }
    let colour = has("red") && has("green") && has("blue");
    let expected = vertex.count;

    let ply = parser
        .read_ply(&mut &bytes[..])
        .map_err(|e| CloudFileError::Payload {
            format: FORMAT,
            message: e.to_string(),
        })?;
    let vertices = ply.payload.get("vertex").map_or(&[][..], Vec::as_slice);
    if vertices.len() != expected {
        return Err(CloudFileError::Truncated {
            format: FORMAT,
            expected,
            found: vertices.len(),
            unit: "vertices",
        });
    }

    let mut fields = vec![
        ("x".to_string(), datatype::FLOAT32, 1),
        ("y".to_string(), datatype::FLOAT32, 1),
        ("z".to_string(), datatype::FLOAT32, 1),
    ];
    if colour {
        fields.push(("rgb".to_string(), datatype::UINT32, 1));
    }
    let layout = Layout::new(FORMAT, fields)?;
    let mut data = Vec::with_capacity(vertices.len() * layout.point_step as usize);
    for (i, v) in vertices.iter().enumerate() {
        for axis in ["x", "y", "z"] {
            let value = v
                .get(axis)
                .and_then(scalar)
                .ok_or_else(|| CloudFileError::BadValue {
                    format: FORMAT,
                    token: format!("{:?}", v.get(axis)),
                    line: i + 1,
                    kind: "scalar coordinate".into(),
                })?;
            data.extend((value as f32).to_le_bytes());
        }
        if colour {
            let c = |name: &str| v.get(name).and_then(channel).unwrap_or(0);
            let rgb = u32::from(c("red")) << 16 | u32::from(c("green")) << 8 | u32::from(c("blue"));
            data.extend(rgb.to_le_bytes());
        }
    }
    Ok(layout.into_cloud(vertices.len() as u32, 1, data))
}
