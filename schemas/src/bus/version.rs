//! Reading a message's protocol version before decoding the rest, so that a peer speaking
//! another version gets told so instead of a decode error.

use crate::codec::Encoding;

/// Why a payload's version is not ours.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum VersionError {
    /// The payload does not start with a version.
    #[error("the payload carries no protocol version")]
    Missing,
    /// The payload is not JSON at all (a syntax error, or it ends early): not a version
    /// problem, the message is undecodable.
    #[error("not valid JSON (line {line}, column {column})")]
    Malformed {
        /// Where the JSON breaks, 1-based.
        line: usize,
        /// Where the JSON breaks, 1-based.
        column: usize,
    },
    /// Another version.
    #[error("protocol version {got}, this side speaks {expected}")]
    Unsupported {
        /// The payload's.
        got: u16,
        /// Ours.
        expected: u16,
    },
}

/// The version a message starts with (bincode: its first field; JSON: `"version"`).
pub fn peek_version(bytes: &[u8], encoding: Encoding) -> Option<u16> {
    match encoding {
        Encoding::Bincode => bincode::decode_from_slice::<u16, _>(bytes, bincode::config::standard())
            .ok()
            .map(|(v, _)| v),
        Encoding::Json => {
            #[derive(serde::Deserialize)]
            struct Versioned {
                version: u16,
            }
            serde_json::from_slice::<Versioned>(bytes).ok().map(|v| v.version)
        }
    }
}

/// Checks that a payload speaks [`crate::PROTOCOL_VERSION`].
pub fn check_version(bytes: &[u8], encoding: Encoding) -> Result<(), VersionError> {
    match peek_version(bytes, encoding) {
        None => Err(json_syntax_error(bytes, encoding).unwrap_or(VersionError::Missing)),
        Some(got) if got != crate::PROTOCOL_VERSION => Err(VersionError::Unsupported {
            got,
            expected: crate::PROTOCOL_VERSION,
        }),
        Some(_) => Ok(()),
    }
}

/// Where a JSON payload without a readable version does not parse at all: then it is
/// undecodable ([`VersionError::Malformed`]), not of another version. Only the refusal path
/// pays for this second scan.
fn json_syntax_error(bytes: &[u8], encoding: Encoding) -> Option<VersionError> {
    if encoding != Encoding::Json {
        return None;
    }
    let e = serde_json::from_slice::<serde::de::IgnoredAny>(bytes).err()?;
    (e.is_syntax() || e.is_eof()).then(|| VersionError::Malformed {
        line: e.line(),
        column: e.column(),
    })
}
