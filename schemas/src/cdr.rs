//! The CDR framing around a payload: a 4-byte encapsulation header, then the payload's own
//! bytes (they already are its XCDR1 little-endian body).

use crate::Message;

/// Encapsulation header of plain CDR, little-endian (representation id 0x0001, options 0).
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum DecodeError {
    #[error("{schema}: message of {len} bytes is shorter than the {need} bytes of the type")]
    TooShort {
        schema: &'static str,
        len: usize,
        need: usize,
    },
    #[error("{schema}: encapsulation header {header:02x?} is not little-endian CDR (00 01 00 00)")]
    Header {
        schema: &'static str,
        header: [u8; 4],
    },
}

/// Appends the CDR message of `msg` (header and body) to `out`.
pub fn encode_into<M: Message>(msg: &M, out: &mut Vec<u8>) {
    out.extend_from_slice(&CDR_LE_HEADER);
    out.extend_from_slice(bytemuck::bytes_of(msg));
}

/// The CDR message of `msg`.
pub fn encode<M: Message>(msg: &M) -> Vec<u8> {
    let mut out = Vec::with_capacity(4 + size_of::<M>());
    encode_into(msg, &mut out);
    out
}

/// Reads a payload back from a CDR message (trailing bytes are ignored, as CDR readers do).
pub fn decode<M: Message>(data: &[u8]) -> Result<M, DecodeError> {
    let need = 4 + size_of::<M>();
    if data.len() < need {
        return Err(DecodeError::TooShort {
            schema: M::SCHEMA_NAME,
            len: data.len(),
            need,
        });
    }
    let header: [u8; 4] = data[..4].try_into().expect("four bytes");
    if header != CDR_LE_HEADER {
        return Err(DecodeError::Header {
            schema: M::SCHEMA_NAME,
            header,
        });
    }
    Ok(bytemuck::pod_read_unaligned(&data[4..need]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::StudentInput;

    #[test]
    fn round_trip_and_errors() {
        let m = StudentInput {
            tick: 7,
            steer: -0.25,
            ..bytemuck::Zeroable::zeroed()
        };
        let bytes = encode(&m);
        assert_eq!(bytes.len(), 4 + size_of::<StudentInput>());
        assert_eq!(decode::<StudentInput>(&bytes).unwrap(), m);
        assert!(matches!(
            decode::<StudentInput>(&bytes[..10]),
            Err(DecodeError::TooShort { .. })
        ));
        let mut big_endian = bytes.clone();
        big_endian[1] = 0x00;
        assert!(matches!(
            decode::<StudentInput>(&big_endian),
            Err(DecodeError::Header { .. })
        ));
    }
}
