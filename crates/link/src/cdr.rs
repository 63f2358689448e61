//! CDR, as ROS 2 puts messages on the wire: the 4-byte encapsulation header
//! (`00 01 00 00`: plain CDR, little-endian) and the message's fields in
//! order, aligned to their size from the end of the header.
//!
//! How it works: the `cdr-encoding` crate serialises the serde structs of
//! [`crate`]'s messages; this module adds and checks the header and
//! bounds what it decodes (a payload over [`MAX_PAYLOAD_BYTES`] is refused
//! before it is read, and serde's sequences grow only as their bytes arrive).

use byteorder::LittleEndian;
use serde::de::DeserializeOwned;
use serde::Serialize;

/// The encapsulation header of little-endian plain CDR.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// The largest payload decoded, bytes (a trajectory of 10 000 points of six
/// joints is about 2 MB).
pub const MAX_PAYLOAD_BYTES: usize = 16 << 20;

/// A payload that is not a message of the expected type.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum CdrError {
    /// Too short for the header, or another representation than plain CDR LE/BE.
    #[error("not a CDR payload: {0}")]
    Header(String),
    /// Larger than [`MAX_PAYLOAD_BYTES`].
    #[error("payload of {0} bytes: over the {MAX_PAYLOAD_BYTES} bytes a message may have")]
    TooLarge(usize),
    /// The fields did not decode.
    #[error("CDR decode: {0}")]
    Decode(String),
    /// The message could not be encoded.
    #[error("CDR encode: {0}")]
    Encode(String),
}

/// `msg` as a CDR payload with its header.
pub fn encode<T: Serialize>(msg: &T) -> Result<Vec<u8>, CdrError> {
    let body = cdr_encoding::to_vec::<T, LittleEndian>(msg)
        .map_err(|e| CdrError::Encode(e.to_string()))?;
    let mut out = Vec::with_capacity(4 + body.len());
    out.extend_from_slice(&CDR_LE_HEADER);
    out.extend_from_slice(&body);
    Ok(out)
}

/// A message from a CDR payload (little- or big-endian plain CDR).
pub fn decode<T: DeserializeOwned>(payload: &[u8]) -> Result<T, CdrError> {
    if payload.len() > MAX_PAYLOAD_BYTES {
        return Err(CdrError::TooLarge(payload.len()));
    }
    if payload.len() < 4 {
        return Err(CdrError::Header(format!("{} bytes", payload.len())));
    }
    let body = &payload[4..];
    let r = match (payload[0], payload[1]) {
        (0x00, 0x01) => cdr_encoding::from_bytes::<T, LittleEndian>(body),
        (0x00, 0x00) => cdr_encoding::from_bytes::<T, byteorder::BigEndian>(body),
        (a, b) => {
            return Err(CdrError::Header(format!(
                "representation {a:02x} {b:02x} (plain CDR is 00 00 or 00 01)"
            )))
        }
    };
    r.map(|(m, _)| m)
        .map_err(|e| CdrError::Decode(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Bool, Header, JointState, Time};

    #[test]
    fn a_bool_is_five_bytes_and_round_trips() {
        let b = encode(&Bool { data: true }).expect("encode");
        assert_eq!(b, [0, 1, 0, 0, 1]);
        assert_eq!(decode::<Bool>(&b), Ok(Bool { data: true }));
    }

    #[test]
    fn a_joint_state_round_trips_and_hostile_bytes_are_errors() {
        let m = JointState {
            header: Header {
                stamp: Time { sec: 3, nanosec: 5 },
                frame_id: "world".into(),
            },
            name: vec!["cu_x".into(), "mc".into()],
            position: vec![0.5, 1.25],
            velocity: vec![0.0, -0.1],
            effort: vec![27.4, 3.0],
        };
        let b = encode(&m).expect("encode");
        assert_eq!(decode::<JointState>(&b).as_ref(), Ok(&m));
        // Every truncation, and a length prefix claiming 4 G names.
        for n in 0..b.len() {
            assert!(decode::<JointState>(&b[..n]).is_err(), "cut at {n}");
        }
        let mut huge = b.clone();
        huge[24..28].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(decode::<JointState>(&huge).is_err());
        assert!(decode::<JointState>(&[9, 9, 0, 0, 1]).is_err());
    }
}
