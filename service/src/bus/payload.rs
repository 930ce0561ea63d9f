//! Payloads in and out: the Zenoh encoding picks bincode or JSON, the version is checked
//! before the rest is decoded, and replies go out in the request's encoding.

use rummage_schemas::bus::{ErrorReply, VersionError, check_version};
use rummage_schemas::{Encoding, PROTOCOL_VERSION, decode, encode};
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::daemon::RequestError;

/// The encoding a Zenoh encoding names (none set: bincode).
pub fn encoding_of(encoding: Option<&zenoh::bytes::Encoding>) -> Result<Encoding, RequestError> {
    let Some(e) = encoding else {
        return Ok(Encoding::Bincode);
    };
    let mime = e.to_string();
    Encoding::from_mime(&mime).ok_or(RequestError::Encoding(mime))
}

/// Decodes a request after checking its protocol version.
pub fn decode_request<T: DeserializeOwned>(bytes: &[u8], encoding: Encoding) -> Result<T, RequestError> {
    check_version(bytes, encoding).map_err(|e| match e {
        VersionError::Malformed { .. } => RequestError::Decode(e.to_string()),
        VersionError::Missing | VersionError::Unsupported { .. } => RequestError::Version(e),
    })?;
    decode(bytes, encoding).map_err(|e| RequestError::Decode(e.to_string()))
}

/// Decodes a request of at most `max_bytes` bytes on the blocking pool: a cloud's decode
/// takes milliseconds per megabyte, and must not hold an async worker. Over the limit, the
/// error `too_large` makes (nothing is decoded).
pub async fn decode_request_aside<T: DeserializeOwned + Send + 'static>(
    payload: zenoh::bytes::ZBytes,
    encoding: Encoding,
    max_bytes: usize,
    too_large: impl FnOnce(usize) -> RequestError,
) -> Result<T, RequestError> {
    if payload.len() > max_bytes {
        return Err(too_large(payload.len()));
    }
    tokio::task::spawn_blocking(move || decode_request(&payload.to_bytes(), encoding))
        .await
        .map_err(|e| RequestError::Internal(format!("decoding the request: {e}")))?
}

/// A reply's bytes.
pub fn encode_reply<T: Serialize>(value: &T, encoding: Encoding) -> Result<Vec<u8>, RequestError> {
    encode(value, encoding).map_err(|e| RequestError::Internal(format!("encoding the reply: {e}")))
}

/// An error reply's bytes.
pub fn error_payload(e: &RequestError, encoding: Encoding) -> Vec<u8> {
    let reply = ErrorReply {
        version: PROTOCOL_VERSION,
        code: e.code(),
        message: e.message(),
    };
    encode(&reply, encoding).unwrap_or_else(|_| e.message().into_bytes())
}

/// The Zenoh encoding of a reply.
pub fn zenoh_encoding(encoding: Encoding) -> zenoh::bytes::Encoding {
    match encoding {
        Encoding::Json => zenoh::bytes::Encoding::APPLICATION_JSON,
        Encoding::Bincode => zenoh::bytes::Encoding::APPLICATION_OCTET_STREAM,
    }
}
