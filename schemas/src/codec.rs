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
pub fn decode<T: DeserializeOwned>(bytes: &[u8], encoding: Encoding) -> Result<T, CodecError> {
    match encoding {
        Encoding::Bincode => {
            let (value, read) = bincode::serde::decode_from_slice(bytes, bincode_config())?;
            if read != bytes.len() {
                return Err(CodecError::TrailingBytes(bytes.len() - read));
            }
            Ok(value)
        }
        Encoding::Json => Ok(serde_json::from_slice(bytes)?),
    }
}
