//! One encode and one decode for each of the two encodings.

use serde::Serialize;
use serde::de::DeserializeOwned;
use thiserror::Error;

/// How a payload is encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Encoding {
    /// bincode 2, standard configuration (little-endian, variable-length integers).
    Bincode,
    /// UTF-8 JSON.
    Json,
}

/// Why a payload could not be encoded or decoded.
#[derive(Debug, Error)]
pub enum CodecError {
    /// The bincode form could not be written.
    #[error("bincode encode failed: {0}")]
    BincodeEncode(#[from] bincode::error::EncodeError),
    /// The bytes are not a valid bincode form of the expected message.
    #[error("bincode decode failed: {0}")]
    BincodeDecode(#[from] bincode::error::DecodeError),
    /// The bytes were a valid message, with bytes left over.
    #[error("{0} trailing bytes after the bincode message")]
    TrailingBytes(usize),
    /// The JSON form could not be written or read.
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
}

impl Encoding {
    /// The Zenoh encoding (MIME-like string) a payload of this encoding travels with.
    pub fn mime(self) -> &'static str {
        match self {
            Self::Bincode => BINCODE_MIME,
            Self::Json => JSON_MIME,
        }
    }

    /// The encoding a Zenoh encoding string names: `application/json` (or `text/json`)
    /// is JSON; `application/octet-stream` and `zenoh/bytes` (Zenoh's default when a
    /// sender sets none) are bincode; a `;schema` suffix is ignored. Anything else: `None`.
    pub fn from_mime(mime: &str) -> Option<Self> {
        let base = mime.split(';').next().unwrap_or("").trim();
        match base {
            "application/json" | "text/json" => Some(Self::Json),
            "application/octet-stream" | "zenoh/bytes" | "" => Some(Self::Bincode),
            _ => None,
        }
    }
}

/// The Zenoh encoding of JSON payloads.
pub const JSON_MIME: &str = "application/json";
/// The Zenoh encoding of bincode payloads.
pub const BINCODE_MIME: &str = "application/octet-stream";

fn bincode_config() -> bincode::config::Configuration {
    bincode::config::standard()
}

/// Encodes `value` as `encoding`.
pub fn encode<T: Serialize>(value: &T, encoding: Encoding) -> Result<Vec<u8>, CodecError> {
    Ok(match encoding {
        Encoding::Bincode => bincode::serde::encode_to_vec(value, bincode_config())?,
        Encoding::Json => serde_json::to_vec(value)?,
    })
}

/// Decodes a `T` from `bytes` in `encoding`; the whole input must be one message.
///
/// A bincode length prefix is trusted only as far as the input could hold it: bincode
/// allocates a string's or a vector's claimed length before it reads it, so the decode runs
/// under a limit of eight bytes in memory per byte of input (a varint is at least one byte
/// for a value of at most eight), and a claim past it is a decode error, not a huge
/// allocation (found by the `bus_message` fuzz target).
pub fn decode<T: DeserializeOwned>(bytes: &[u8], encoding: Encoding) -> Result<T, CodecError> {
    match encoding {
        Encoding::Bincode => {
            let (value, read) = decode_bincode_bounded(bytes)?;
            if read != bytes.len() {
                return Err(CodecError::TrailingBytes(bytes.len() - read));
            }
            Ok(value)
        }
        Encoding::Json => Ok(serde_json::from_slice(bytes)?),
    }
}

/// bincode's decode under the smallest of a few limits that is at least eight times the
/// input (the limit is a const generic, so it comes in steps).
fn decode_bincode_bounded<T: DeserializeOwned>(
    bytes: &[u8],
) -> Result<(T, usize), bincode::error::DecodeError> {
    let need = bytes.len().saturating_mul(8);
    macro_rules! under {
        ($limit:expr) => {
            bincode::serde::decode_from_slice(bytes, bincode_config().with_limit::<{ $limit }>())
        };
    }
    if need <= 1 << 12 {
        under!(1 << 12)
    } else if need <= 1 << 16 {
        under!(1 << 16)
    } else if need <= 1 << 20 {
        under!(1 << 20)
    } else if need <= 1 << 24 {
        under!(1 << 24)
    } else if need <= 1 << 28 {
        under!(1 << 28)
    } else if need <= 1 << 32 {
        under!(1 << 32)
    } else {
        under!(1 << 36)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Found by the `bus_message` fuzz target: a few bytes whose string claims a terabyte
    /// made bincode allocate it (the process aborts); now the claim is a decode error.
    #[test]
    fn issue_17_a_bincode_length_past_the_input_is_an_error_not_an_allocation() {
        // An ErrorReply: version 3, code 7, then a message claiming 2^40 bytes (a u64 varint).
        let mut bytes = vec![3, 7, 253];
        bytes.extend((1u64 << 40).to_le_bytes());
        let e = decode::<crate::bus::ErrorReply>(&bytes, Encoding::Bincode).unwrap_err();
        assert!(e.to_string().contains("LimitExceeded"), "{e}");
        // A real message of the same layout still decodes.
        let fine = encode(
            &crate::bus::ErrorReply {
                version: 3,
                code: crate::bus::ErrorCode::Busy,
                message: "x".repeat(100_000),
            },
            Encoding::Bincode,
        )
        .unwrap();
        assert!(decode::<crate::bus::ErrorReply>(&fine, Encoding::Bincode).is_ok());
    }
}
