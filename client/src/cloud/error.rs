//! Why a cloud file could not be read.

use thiserror::Error;

/// A PCD or PLY file that cannot become a [`PointCloud2`](crate::schemas::cloud::PointCloud2).
#[derive(Debug, Error)]
pub enum CloudFileError {
    /// The header is missing, malformed or names something unsupported.
    #[error("bad {format} header: {message}")]
    Header {
        /// `PCD` or `PLY`.
        format: &'static str,
        /// What is wrong.
        message: String,
    },
    /// A field has a type this reader does not carry (64-bit integers, lists).
    #[error("unsupported field `{field}` of type {kind} in {format}")]
    UnsupportedField {
        /// `PCD` or `PLY`.
        format: &'static str,
        /// The field.
        field: String,
        /// Its declared type.
        kind: String,
    },
    /// The file holds no x, y and z fields.
    #[error("{format} file has no x, y and z fields")]
    NoCoordinates {
        /// `PCD` or `PLY`.
        format: &'static str,
    },
    /// Fewer data bytes or values than the header promises.
    #[error("{format} data is truncated: expected {expected} {unit}, found {found}")]
    Truncated {
        /// `PCD` or `PLY`.
        format: &'static str,
        /// What the header promises.
        expected: usize,
        /// What is there.
        found: usize,
        /// `bytes` or `values`.
        unit: &'static str,
    },
    /// The header is inconsistent with itself (WIDTH x HEIGHT != POINTS, sizes disagree).
    #[error("inconsistent {format} header: {message}")]
    Inconsistent {
        /// `PCD` or `PLY`.
        format: &'static str,
        /// What disagrees.
        message: String,
    },
    /// The data after the header does not parse (truncated or malformed).
    #[error("{format} data does not parse: {message}")]
    Payload {
        /// `PCD` or `PLY`.
        format: &'static str,
        /// The parser's message.
        message: String,
    },
    /// The binary_compressed block does not decompress.
    #[error("PCD binary_compressed data is corrupt: {0}")]
    Compression(String),
    /// A value in an ascii body does not parse.
    #[error("{format} value `{token}` on data line {line} is not a {kind}")]
    BadValue {
        /// `PCD` or `PLY`.
        format: &'static str,
        /// The offending text.
        token: String,
        /// 1-based data line.
        line: usize,
        /// The expected type.
        kind: String,
    },
    /// The cloud has more points than the configured cap.
    #[error("cloud of {points} points exceeds the cap of {cap}")]
    TooManyPoints {
        /// Points in the file.
        points: usize,
        /// The cap.
        cap: usize,
    },
    /// The file name's extension is neither `.pcd` nor `.ply`.
    #[error("cannot tell the format of `{0}`: expected a .pcd or .ply file")]
    UnknownFormat(String),
}
