//! Reading a message's protocol version before decoding the rest, so that a peer speaking
//! another version gets told so instead of a decode error.

use crate::codec::Encoding;

/// Why a payload's version is not ours.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum VersionError {
    /// The payload does not start with a version.
    #[error("the payload carries no protocol version")]
    Missing,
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
        None => Err(VersionError::Missing),
        Some(got) if got != crate::PROTOCOL_VERSION => Err(VersionError::Unsupported {
            got,
            expected: crate::PROTOCOL_VERSION,
        }),
        Some(_) => Ok(()),
    }
}
