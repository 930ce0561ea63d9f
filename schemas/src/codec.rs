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
