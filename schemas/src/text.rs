//! Fixed-size text fields (participant ids): CDR has no fixed-length string, so they travel as
//! `uint8[N]`, NUL-padded UTF-8.

/// Bytes of a participant id field.
pub const PARTICIPANT_LEN: usize = 16;

#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("participant id \"{id}\" must be 1 to {max} bytes of letters, digits, '-' or '_'")]
pub struct TextError {
    pub id: String,
    pub max: usize,
}

/// Packs an id into a fixed field; refuses empty, too long or unusual ids (they become file
/// names and metadata values).
pub fn pack<const N: usize>(id: &str) -> Result<[u8; N], TextError> {
    let ok = !id.is_empty()
        && id.len() <= N
        && id
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_');
    if !ok {
        return Err(TextError {
            id: id.to_string(),
            max: N,
        });
    }
    let mut out = [0u8; N];
    out[..id.len()].copy_from_slice(id.as_bytes());
    Ok(out)
}

/// The id in a fixed field (up to the first NUL).
pub fn unpack(field: &[u8]) -> String {
    let end = field.iter().position(|&b| b == 0).unwrap_or(field.len());
    String::from_utf8_lossy(&field[..end]).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packs_and_refuses() {
        let f: [u8; 16] = pack("P-07").unwrap();
        assert_eq!(unpack(&f), "P-07");
        assert!(pack::<16>("").is_err());
        assert!(pack::<4>("toolong").is_err());
        assert!(pack::<16>("a b").is_err());
    }
}
