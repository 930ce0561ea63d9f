//! 64-bit words on the wire: a plain `u64` sequence in bincode, base64 of their
//! little-endian bytes in JSON, since a JSON parser that reads numbers as doubles
//! (JavaScript, Python's `json` with floats) cannot hold a word above 2^53 exactly.

use base64::Engine;
use base64::engine::general_purpose::STANDARD;
use serde::de::{Error, SeqAccess, Visitor};
use serde::ser::SerializeSeq;
use serde::{Deserializer, Serializer};

/// Bytes in a word.
const WORD_BYTES: usize = 8;

/// Serialises words as base64 of their little-endian bytes for human-readable formats, as a
/// sequence of `u64` otherwise.
pub fn serialize<S: Serializer>(words: &[u64], serializer: S) -> Result<S::Ok, S::Error> {
    if serializer.is_human_readable() {
        let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
        serializer.serialize_str(&STANDARD.encode(bytes))
    } else {
        let mut seq = serializer.serialize_seq(Some(words.len()))?;
        for w in words {
            seq.serialize_element(w)?;
        }
        seq.end()
    }
}

struct WordsVisitor;

impl<'de> Visitor<'de> for WordsVisitor {
    type Value = Vec<u64>;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a base64 string of little-endian 64-bit words, or a sequence of u64")
    }

    fn visit_str<E: Error>(self, text: &str) -> Result<Vec<u64>, E> {
        let bytes = STANDARD
            .decode(text)
            .map_err(|e| E::custom(format!("invalid base64: {e}")))?;
        if bytes.len() % WORD_BYTES != 0 {
            return Err(E::custom(format!(
                "{} bytes is not a whole number of 8-byte words",
                bytes.len()
            )));
        }
        Ok(bytes
            .chunks_exact(WORD_BYTES)
            .map(|c| {
                let mut word = [0u8; WORD_BYTES];
                word.copy_from_slice(c);
                u64::from_le_bytes(word)
            })
            .collect())
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<u64>, A::Error> {
        let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1 << 20));
        while let Some(w) = seq.next_element::<u64>()? {
            out.push(w);
        }
        Ok(out)
    }
}

/// Inverse of [`serialize`]. JSON may also give the words as an array of numbers (how
/// snapshots were written before).
pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Vec<u64>, D::Error> {
    if deserializer.is_human_readable() {
        deserializer.deserialize_any(WordsVisitor)
    } else {
        deserializer.deserialize_seq(WordsVisitor)
    }
}
