//! One chunk opened: its header read by hand, its data decompressed within the declared size
//! (and [`super::MAX_CHUNK_BYTES`]), its CRC checked, its records read in turn; and the search
//! for the next chunk that opens cleanly after a break.

use super::{FRAME, MAX_CHUNK_BYTES, opcode_name, parse};
use mcap::records::{Record, op};
use std::io::Read;

/// The records inside one chunk, decompressed and checked.
pub(super) struct ChunkRecords {
    data: Vec<u8>,
    at: usize,
}

/// A chunk's header fields, read by hand so that a corrupt compression-name length is an
/// error instead of a reservation of gigabytes.
struct ChunkHeader {
    uncompressed_size: u64,
    uncompressed_crc: u32,
    compression: String,
    compressed: std::ops::Range<usize>,
}

fn chunk_header(body: &[u8]) -> Result<ChunkHeader, String> {
    let short = || format!("chunk header cut short ({} bytes)", body.len());
    let u64_at = |at: usize| -> Result<u64, String> {
        body.get(at..at + 8)
            .map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")))
            .ok_or_else(short)
    };
    let u32_at = |at: usize| -> Result<u32, String> {
        body.get(at..at + 4)
            .map(|b| u32::from_le_bytes(b.try_into().expect("4 bytes")))
            .ok_or_else(short)
    };
    let uncompressed_size = u64_at(16)?;
    let uncompressed_crc = u32_at(24)?;
    let name_len = u32_at(28)? as usize;
    let name = body.get(32..32 + name_len).ok_or_else(short)?;
    let compression = String::from_utf8(name.to_vec())
        .map_err(|_| "chunk compression name is not UTF-8".to_string())?;
    let size_at = 32 + name_len;
    let compressed_size = u64_at(size_at)?;
    let start = size_at + 8;
    let left = (body.len() - start) as u64;
    if compressed_size > left {
        return Err(format!(
            "chunk claims {compressed_size} compressed bytes, its record holds {left}"
        ));
    }
    Ok(ChunkHeader {
        uncompressed_size,
        uncompressed_crc,
        compression,
        compressed: start..start + compressed_size as usize,
    })
}

impl ChunkRecords {
    pub(super) fn open(body: &[u8]) -> Result<Self, String> {
        let h = chunk_header(body)?;
        if h.uncompressed_size > MAX_CHUNK_BYTES {
            return Err(format!(
                "chunk claims {} bytes uncompressed, more than this reader opens ({MAX_CHUNK_BYTES})",
                h.uncompressed_size
            ));
        }
        let compressed = &body[h.compressed.clone()];
        let data = match h.compression.as_str() {
            "" => compressed.to_vec(),
            "zstd" => ZSTD.with(|context| {
                let mut context = context.borrow_mut();
                let decoder = zstd::stream::read::Decoder::with_context(compressed, &mut context)
                    .single_frame();
                read_bounded(decoder, h.uncompressed_size, "zstd")
            })?,
            "lz4" => {
                let decoder = lz4::Decoder::new(compressed).map_err(|e| format!("lz4: {e}"))?;
                read_bounded(decoder, h.uncompressed_size, "lz4")?
            }
            other => return Err(format!("chunk compression {other:?} is not supported")),
        };
        if data.len() as u64 != h.uncompressed_size {
            return Err(format!(
                "chunk decompresses to {} bytes, its header says {}",
                data.len(),
                h.uncompressed_size
            ));
        }
        if h.uncompressed_crc != 0 {
            let crc = crc32fast::hash(&data);
            if crc != h.uncompressed_crc {
                return Err(format!(
                    "chunk CRC mismatch (saved {:#010x}, calculated {crc:#010x})",
                    h.uncompressed_crc
                ));
            }
        }
        Ok(ChunkRecords { data, at: 0 })
    }
}

thread_local! {
    /// One zstd context per thread, reused for every chunk: making one costs more than
    /// decompressing a small chunk. (The decoder resets its session first.)
    static ZSTD: std::cell::RefCell<zstd::zstd_safe::DCtx<'static>> =
        std::cell::RefCell::new(zstd::zstd_safe::DCtx::create());
}

/// At most `size + 1` bytes out of a decoder, grown as they come (so a lying size costs
/// nothing), errors as text.
fn read_bounded(decoder: impl Read, size: u64, name: &str) -> Result<Vec<u8>, String> {
    // The declared size (at most MAX_CHUNK_BYTES) and the one byte that shows it is too
    // small: a vector grown by doubling would reach twice the cap.
    let mut out = Vec::with_capacity(size as usize + 1);
    decoder
        .take(size + 1)
        .read_to_end(&mut out)
        .map_err(|e| format!("chunk does not decompress ({name}: {e})"))?;
    Ok(out)
}

impl Iterator for ChunkRecords {
    type Item = Result<Record<'static>, String>;

    fn next(&mut self) -> Option<Self::Item> {
        let left = self.data.len() - self.at;
        if left == 0 {
            return None;
        }
        let fail = |this: &mut Self, what: String| {
            this.at = this.data.len();
            Some(Err(what))
        };
        if left < FRAME as usize {
            return fail(
                self,
                format!("chunk ends inside a record ({left} bytes left)"),
            );
        }
        let opcode = self.data[self.at];
        let len = u64::from_le_bytes(
            self.data[self.at + 1..self.at + 9]
                .try_into()
                .expect("8 bytes"),
        );
        let body_left = (left - FRAME as usize) as u64;
        if len > body_left {
            return fail(
                self,
                format!(
                    "{} record of {len} bytes inside a chunk runs past its end ({body_left} bytes left)",
                    opcode_name(opcode)
                ),
            );
        }
        let start = self.at + FRAME as usize;
        let end = start + len as usize;
        self.at = end;
        match parse(opcode, &self.data[start..end]) {
            Ok(r) => Some(Ok(r)),
            Err(what) => fail(self, what),
        }
    }
}

/// The offset of the first chunk at or after `from` that opens cleanly (whole, its size and
/// CRC right): where a scan broken by a corrupt record can pick up again.
pub fn find_chunk(bytes: &[u8], from: u64) -> Option<u64> {
    let mut at = from as usize;
    while at + FRAME as usize <= bytes.len() {
        let next = bytes[at..].iter().position(|&b| b == op::CHUNK)? + at;
        if next + FRAME as usize > bytes.len() {
            return None;
        }
        let len = u64::from_le_bytes(bytes[next + 1..next + 9].try_into().expect("8 bytes"));
        let body_start = next + FRAME as usize;
        if len <= (bytes.len() - body_start) as u64 {
            let body = &bytes[body_start..body_start + len as usize];
            let plausible = chunk_header(body)
                .is_ok_and(|h| h.uncompressed_size <= MAX_CHUNK_BYTES && h.uncompressed_crc != 0);
            if plausible && ChunkRecords::open(body).is_ok_and(|c| c.into_iter().all(|r| r.is_ok()))
            {
                return Some(next as u64);
            }
        }
        at = next + 1;
    }
    None
}
