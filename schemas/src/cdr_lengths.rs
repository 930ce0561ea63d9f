//! A walk over a CDR `sensor_msgs/msg/PointCloud2` that checks every length prefix against
//! the bytes left, before the `cdr` crate decodes it: that crate allocates a string's or a
//! byte sequence's claimed length (up to 4 GiB) before it reads a byte, so eight hostile
//! bytes could take the daemon's memory (found by the `ros2_cdr` fuzz target).

/// Why the walk stopped.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CdrLengthError {
    /// The payload is shorter than its 4-byte encapsulation header.
    #[error("no CDR encapsulation header")]
    NoHeader,
    /// The encapsulation is not plain CDR, little- or big-endian.
    #[error("unsupported CDR encapsulation {0:#06x}")]
    Encapsulation(u16),
    /// A value or a length prefix runs past the end.
    #[error("{what} runs past the end of the payload ({need} bytes at offset {at}, {left} left)")]
    PastTheEnd {
        /// What was being read.
        what: &'static str,
        /// Its bytes.
        need: u64,
        /// Where (from the start of the body).
        at: usize,
        /// Bytes left there.
        left: usize,
    },
}

struct Walk<'a> {
    body: &'a [u8],
    at: usize,
    little: bool,
}

impl Walk<'_> {
    fn take(&mut self, what: &'static str, n: u64, align: usize) -> Result<&[u8], CdrLengthError> {
        let aligned = self.at.next_multiple_of(align).min(self.body.len());
        let left = self.body.len() - aligned;
        let past = || CdrLengthError::PastTheEnd {
            what,
            need: n,
            at: aligned,
            left,
        };
        let n = usize::try_from(n).map_err(|_| past())?;
        if n > left {
            return Err(past());
        }
        self.at = aligned + n;
        Ok(&self.body[aligned..aligned + n])
    }

    fn u32(&mut self, what: &'static str) -> Result<u32, CdrLengthError> {
        let b: [u8; 4] = self.take(what, 4, 4)?.try_into().unwrap_or_default();
        Ok(if self.little {
            u32::from_le_bytes(b)
        } else {
            u32::from_be_bytes(b)
        })
    }

    /// A string or byte sequence: its length, then that many bytes.
    fn sequence(&mut self, what: &'static str) -> Result<(), CdrLengthError> {
        let len = self.u32(what)?;
        self.take(what, u64::from(len), 1).map(drop)
    }
}

/// Checks that every length prefix of the PointCloud2 in `payload` fits in it.
pub fn check_point_cloud2(payload: &[u8]) -> Result<(), CdrLengthError> {
    let (header, body) = payload.split_first_chunk::<4>().ok_or(CdrLengthError::NoHeader)?;
    let little = match u16::from_be_bytes([header[0], header[1]]) {
        0x0000 => false,
        0x0001 => true,
        other => return Err(CdrLengthError::Encapsulation(other)),
    };
    let mut w = Walk { body, at: 0, little };
    w.take("stamp", 8, 4)?;
    w.sequence("frame_id")?;
    w.take("height and width", 8, 4)?;
    let fields = w.u32("the field count")?;
    for _ in 0..fields {
        w.sequence("a field name")?;
        w.take("a field's offset", 4, 4)?;
        w.take("a field's datatype", 1, 1)?;
        w.take("a field's count", 4, 4)?;
    }
    w.take("is_bigendian", 1, 1)?;
    w.take("point_step and row_step", 8, 4)?;
    w.sequence("data")?;
    w.take("is_dense", 1, 1).map(drop)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_length_past_the_end_is_caught_before_any_allocation() {
        // Little-endian CDR; a stamp; then a frame id claiming 4 GiB.
        let mut payload = vec![0, 1, 0, 0];
        payload.extend([0; 8]);
        payload.extend(u32::MAX.to_le_bytes());
        let e = check_point_cloud2(&payload).unwrap_err();
        assert!(
            matches!(e, CdrLengthError::PastTheEnd { what: "frame_id", .. }),
            "{e}"
        );
        assert_eq!(check_point_cloud2(&[0, 1]), Err(CdrLengthError::NoHeader));
        assert_eq!(
            check_point_cloud2(&[0, 9, 0, 0]),
            Err(CdrLengthError::Encapsulation(9))
        );
    }
}
