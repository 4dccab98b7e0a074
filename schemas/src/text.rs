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

/// Free text into a fixed field, cut at a character boundary to fit (the rest NUL).
pub fn pack_lossy<const N: usize>(text: &str) -> [u8; N] {
    let mut end = text.len().min(N);
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let mut out = [0u8; N];
    out[..end].copy_from_slice(&text.as_bytes()[..end]);
    out
}

/// Serialises a NUL-padded field as its text (serde has no impl for long arrays).
pub fn serialize_padded<S: serde::Serializer, const N: usize>(
    field: &[u8; N],
    serializer: S,
) -> Result<S::Ok, S::Error> {
    serializer.serialize_str(&unpack(field))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn free_text_is_cut_at_a_character_boundary() {
        let p: [u8; 4] = pack_lossy("ab\u{e9}c"); // a b é(2 bytes) c: 5 bytes
        assert_eq!(unpack(&p), "ab\u{e9}");
        let q: [u8; 4] = pack_lossy("abc\u{e9}");
        assert_eq!(unpack(&q), "abc");
    }

    #[test]
    fn packs_and_refuses() {
        let f: [u8; 16] = pack("P-07").unwrap();
        assert_eq!(unpack(&f), "P-07");
        assert!(pack::<16>("").is_err());
        assert!(pack::<4>("toolong").is_err());
        assert!(pack::<16>("a b").is_err());
    }
}
