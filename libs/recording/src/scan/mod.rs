//! MCAP records read front to back with every length checked before it is trusted.
//!
//! Every reading command goes through this scanner rather than the mcap crate's readers,
//! because those trust a corrupt file too far: a chunk header whose uncompressed size is one
//! byte too large makes their zstd loop spin forever, and a record length of 2^60 without a
//! length limit is an allocation that aborts the process. Here:
//!
//! - a record's length must fit in what is left of the file (or of its chunk) before a byte
//!   of it is read, so no input allocates more than its own size (a chunk: its declared
//!   uncompressed size, capped at [`MAX_CHUNK_BYTES`], and only as its data decompresses);
//! - a chunk is decompressed by the zstd (or lz4) crate's reader over exactly its compressed
//!   bytes, must produce exactly its declared size, and its CRC is checked when it has one;
//! - a bad chunk whose framing is intact is reported and the scan goes on after it
//!   ([`Scanner::next`] yields the error, then the next record), so a repair keeps every whole
//!   chunk; a record whose framing is broken ends the scan, and [`find_chunk`] looks for the
//!   next chunk that opens cleanly (what `zcoach mcap recover` does next);
//! - parse errors name the record and its byte offset, in one line.
//!
//! The mcap crate still parses each record's fields (`mcap::parse_record`) once its bytes are
//! known to be all there.

use mcap::records::{Record, op};
use std::fmt;
use std::io::Read;

mod channels;
mod chunk;

pub use channels::{ChannelInfo, Channels};
use chunk::ChunkRecords;
pub use chunk::find_chunk;

/// The largest chunk (uncompressed) this reader opens, 256 MiB: far above what writers cut
/// (Z-COACH's logger: about 200 kB; the mcap crate's default: 8 MB; rosbag2's: 768 KiB), and
/// small enough that a 65 kB file declaring gigabytes of zeros costs a reader a fraction of
/// a second. A chunk that claims more is refused before it is decompressed; one within it
/// is decompressed into a buffer of exactly its declared size (never grown by doubling), so
/// the memory a chunk takes is at most this cap.
pub const MAX_CHUNK_BYTES: u64 = 1 << 28;

/// Opcode and length in front of every record.
const FRAME: u64 = 9;

/// What went wrong, and at which byte of the file.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanError {
    /// Offset of the record (for a record inside a chunk: of the chunk).
    pub offset: u64,
    pub what: String,
    /// The record's own framing was intact, so the scan can continue after it.
    pub resumable: bool,
}

impl fmt::Display for ScanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (at byte {})", self.what, self.offset)
    }
}

impl std::error::Error for ScanError {}

/// A record and where it starts in the file; `chunk` is the offset of the chunk it came out
/// of.
#[derive(Debug)]
pub struct Scanned {
    pub offset: u64,
    pub chunk: Option<u64>,
    pub record: Record<'static>,
}

/// The name of a record type, for messages.
pub fn opcode_name(opcode: u8) -> &'static str {
    match opcode {
        op::HEADER => "header",
        op::FOOTER => "footer",
        op::SCHEMA => "schema",
        op::CHANNEL => "channel",
        op::MESSAGE => "message",
        op::CHUNK => "chunk",
        op::MESSAGE_INDEX => "message index",
        op::CHUNK_INDEX => "chunk index",
        op::ATTACHMENT => "attachment",
        op::ATTACHMENT_INDEX => "attachment index",
        op::STATISTICS => "statistics",
        op::METADATA => "metadata",
        op::METADATA_INDEX => "metadata index",
        op::SUMMARY_OFFSET => "summary offset",
        op::DATA_END => "data end",
        _ => "unknown",
    }
}

/// Reads the records of an MCAP file from any byte source whose length is known.
pub struct Scanner<R> {
    src: R,
    /// Bytes of the source read so far (offset of the next record).
    pos: u64,
    len: u64,
    /// Records of the chunk being read, and the chunk's offset.
    chunk: Option<(u64, ChunkRecords)>,
    footer_seen: bool,
    end_magic_seen: bool,
    failed: bool,
}

impl<'a> Scanner<&'a [u8]> {
    /// A whole file in memory (checks the leading magic).
    pub fn new(bytes: &'a [u8]) -> Result<Self, ScanError> {
        Scanner::from_reader(bytes, bytes.len() as u64)
    }

    /// Records starting at `offset` of `bytes` (no magic expected): a scan resumed after a
    /// break, e.g. at a chunk found by [`find_chunk`].
    pub fn resume_at(bytes: &'a [u8], offset: u64) -> Self {
        let start = (offset as usize).min(bytes.len());
        Scanner::at(&bytes[start..], start as u64, bytes.len() as u64)
    }
}

impl<R: Read> Scanner<R> {
    /// A source of `len` bytes from its start (checks the leading magic).
    pub fn from_reader(mut src: R, len: u64) -> Result<Self, ScanError> {
        let mut magic = [0u8; 8];
        if len < 8 || src.read_exact(&mut magic).is_err() || magic != *mcap::MAGIC {
            return Err(ScanError {
                offset: 0,
                what: "not an MCAP file (no MCAP magic at the start)".into(),
                resumable: false,
            });
        }
        Ok(Scanner::at(src, 8, len))
    }

    /// A scan of `src`, which starts at byte `pos` of a file of `len` bytes.
    fn at(src: R, pos: u64, len: u64) -> Self {
        Scanner {
            src,
            pos,
            len,
            chunk: None,
            footer_seen: false,
            end_magic_seen: false,
            failed: false,
        }
    }

    /// Bytes of the source consumed so far.
    pub fn offset(&self) -> u64 {
        self.pos
    }

    /// Whether the file ended as a finalised one does: a footer record, then the magic.
    pub fn finalised(&self) -> bool {
        self.footer_seen && self.end_magic_seen
    }

    fn fail(&mut self, offset: u64, what: String) -> Option<Result<Scanned, ScanError>> {
        self.failed = true;
        self.chunk = None;
        Some(Err(ScanError {
            offset,
            what,
            resumable: false,
        }))
    }

    /// The next record of the file (chunks opened), an error, or the end.
    fn next_record(&mut self) -> Option<Result<Scanned, ScanError>> {
        if self.failed {
            return None;
        }
        if let Some((chunk_at, records)) = &mut self.chunk {
            let chunk_at = *chunk_at;
            match records.next() {
                Some(Ok(record)) => {
                    return Some(Ok(Scanned {
                        offset: chunk_at,
                        chunk: Some(chunk_at),
                        record,
                    }));
                }
                Some(Err(what)) => {
                    // The chunk itself was whole (its CRC matched or it decompressed to its
                    // size), but a record inside is malformed: the rest of the chunk is lost,
                    // the file goes on.
                    self.chunk = None;
                    return Some(Err(ScanError {
                        offset: chunk_at,
                        what,
                        resumable: true,
                    }));
                }
                None => self.chunk = None,
            }
        }
        if self.footer_seen {
            return self.expect_end_magic();
        }
        let offset = self.pos;
        let left = self.len - self.pos;
        if left == 0 {
            return None;
        }
        if left < FRAME {
            return self.fail(
                offset,
                format!("the file ends inside a record's opcode and length ({left} bytes left)"),
            );
        }
        let mut frame = [0u8; FRAME as usize];
        if let Err(e) = self.src.read_exact(&mut frame) {
            return self.fail(offset, format!("cannot read: {e}"));
        }
        self.pos += FRAME;
        let opcode = frame[0];
        let body_len = u64::from_le_bytes(frame[1..].try_into().expect("8 bytes"));
        let name = opcode_name(opcode);
        if opcode == 0 {
            return self.fail(offset, "not a record (opcode 0)".to_string());
        }
        if body_len > self.len - self.pos {
            return self.fail(
                offset,
                format!(
                    "{name} record (opcode {opcode:#04x}) of {body_len} bytes runs past the end \
                     of the file ({} bytes left): the file was cut short or is corrupt",
                    self.len - self.pos
                ),
            );
        }
        // Grown as the bytes arrive, so that a source shorter than it said costs nothing.
        let mut body = Vec::with_capacity(body_len.min(1 << 20) as usize);
        match (&mut self.src).take(body_len).read_to_end(&mut body) {
            Ok(n) if n as u64 == body_len => {}
            Ok(n) => {
                return self.fail(
                    offset,
                    format!("the file ends inside a record ({n} of its {body_len} bytes)"),
                );
            }
            Err(e) => return self.fail(offset, format!("cannot read: {e}")),
        }
        self.pos += body_len;
        if opcode == op::CHUNK {
            return match ChunkRecords::open(&body) {
                Ok(records) => {
                    self.chunk = Some((offset, records));
                    self.next_record()
                }
                Err(what) => Some(Err(ScanError {
                    offset,
                    what,
                    resumable: true,
                })),
            };
        }
        match parse(opcode, &body) {
            Ok(record) => {
                if opcode == op::FOOTER {
                    self.footer_seen = true;
                }
                Some(Ok(Scanned {
                    offset,
                    chunk: None,
                    record,
                }))
            }
            Err(what) => Some(Err(ScanError {
                offset,
                what,
                resumable: true,
            })),
        }
    }

    fn expect_end_magic(&mut self) -> Option<Result<Scanned, ScanError>> {
        if self.end_magic_seen {
            return None;
        }
        let offset = self.pos;
        let mut magic = [0u8; 8];
        if self.len - self.pos < 8 || self.src.read_exact(&mut magic).is_err() {
            return self.fail(offset, "no MCAP magic after the footer".into());
        }
        self.pos += 8;
        if magic != *mcap::MAGIC {
            return self.fail(offset, "no MCAP magic after the footer".into());
        }
        self.end_magic_seen = true;
        if self.pos != self.len {
            return self.fail(
                self.pos,
                format!("{} bytes after the end magic", self.len - self.pos),
            );
        }
        None
    }
}

impl<R: Read> Iterator for Scanner<R> {
    type Item = Result<Scanned, ScanError>;

    fn next(&mut self) -> Option<Self::Item> {
        self.next_record()
    }
}

/// One record's fields parsed from its complete body; the error in one line.
fn parse(opcode: u8, body: &[u8]) -> Result<Record<'static>, String> {
    mcap::parse_record(opcode, body)
        .map(Record::into_owned)
        .map_err(|e| {
            // binrw's errors carry a multi-line backtrace drawn with box characters: keep the
            // first line's words.
            let text = e.to_string();
            let first = text
                .lines()
                .map(|l| l.trim_matches(|c: char| !c.is_alphanumeric() && c != ')'))
                .find(|l| !l.is_empty())
                .unwrap_or("")
                .to_string();
            format!(
                "malformed {} record ({} bytes): {first}",
                opcode_name(opcode),
                body.len()
            )
        })
}

/// Every readable record of a damaged file, in file order: bad chunks are skipped, and after
/// a record whose framing is broken the scan picks up at the next chunk that opens cleanly.
/// Returns what could not be read, in order.
pub fn salvage(bytes: &[u8], mut each: impl FnMut(Scanned)) -> Result<Vec<ScanError>, ScanError> {
    let mut errors = Vec::new();
    let mut scanner = Scanner::new(bytes)?;
    loop {
        let mut broke_at = None;
        for item in &mut scanner {
            match item {
                Ok(s) => each(s),
                Err(e) => {
                    if !e.resumable {
                        broke_at = Some(e.offset);
                    }
                    errors.push(e);
                }
            }
        }
        let Some(at) = broke_at else {
            return Ok(errors);
        };
        let Some(next) = find_chunk(bytes, at + 1) else {
            return Ok(errors);
        };
        scanner = Scanner::resume_at(bytes, next);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mcap::records::MessageHeader;
    use std::collections::BTreeMap;
    use std::io::Cursor;

    /// A small zstd-chunked file: one channel, `n` messages, chunks of about `chunk` bytes.
    fn file(n: u32, chunk: u64) -> Vec<u8> {
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(chunk))
            .create(Cursor::new(Vec::new()))
            .unwrap();
        let s = w.add_schema("S", "ros2msg", b"uint32 x").unwrap();
        let c = w.add_channel(s, "t", "cdr", &BTreeMap::new()).unwrap();
        for i in 0..n {
            let header = MessageHeader {
                channel_id: c,
                sequence: i,
                log_time: i as u64,
                publish_time: i as u64,
            };
            w.write_to_known_channel(&header, &[i as u8; 64]).unwrap();
        }
        w.finish().unwrap();
        w.into_inner().into_inner()
    }

    /// (messages, errors, finalised)
    fn scan(bytes: &[u8]) -> (usize, Vec<ScanError>, bool) {
        let mut s = Scanner::new(bytes).unwrap();
        let mut n = 0;
        let mut errors = Vec::new();
        for r in &mut s {
            match r {
                Ok(Scanned {
                    record: Record::Message { .. },
                    ..
                }) => n += 1,
                Ok(_) => {}
                Err(e) => errors.push(e),
            }
        }
        (n, errors, s.finalised())
    }

    fn chunk_offsets(bytes: &[u8]) -> Vec<u64> {
        let mut s = Scanner::new(bytes).unwrap();
        let mut v: Vec<u64> = (&mut s).filter_map(|r| r.ok()?.chunk).collect();
        v.dedup();
        v
    }

    #[test]
    fn a_whole_file_reads_to_its_end() {
        let f = file(1000, 4096);
        let (n, errors, finalised) = scan(&f);
        assert_eq!((n, errors.len(), finalised), (1000, 0, true));
        assert!(chunk_offsets(&f).len() > 5);
    }

    #[test]
    fn an_uncompressed_size_one_too_large_is_an_error_not_a_hang() {
        let f = file(1000, 4096);
        let at = chunk_offsets(&f)[1] as usize;
        let mut bad = f.clone();
        // opcode, length, start time, end time, then the uncompressed size.
        let size_at = at + 9 + 16;
        let size = u64::from_le_bytes(bad[size_at..size_at + 8].try_into().unwrap());
        bad[size_at..size_at + 8].copy_from_slice(&(size + 1).to_le_bytes());
        let (n, errors, finalised) = scan(&bad);
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert!(
            errors[0].resumable && errors[0].offset == at as u64,
            "{errors:?}"
        );
        assert!(errors[0].what.contains("decompresses to"), "{}", errors[0]);
        // Every other chunk is read, the file still ends as a finalised one.
        assert!(n > 800 && n < 1000, "{n}");
        assert!(finalised);
    }

    /// Issue 21, item 5: a chunk declaring more than the cap (a 65 kB file of 2 GB of zeros
    /// made every reader take 20-38 s and 4.2 GB) is refused before it is decompressed.
    #[test]
    fn a_chunk_declaring_more_than_the_cap_is_refused_unopened() {
        let f = file(1000, 4096);
        let at = chunk_offsets(&f)[1] as usize;
        for declared in [MAX_CHUNK_BYTES + 1, 2_000_000_000, u64::MAX] {
            let mut bad = f.clone();
            let size_at = at + 9 + 16;
            bad[size_at..size_at + 8].copy_from_slice(&declared.to_le_bytes());
            let (n, errors, _) = scan(&bad);
            assert_eq!(errors.len(), 1, "{errors:?}");
            assert!(
                errors[0]
                    .what
                    .contains("more than this reader opens (268435456)"),
                "{}",
                errors[0]
            );
            assert!(n > 800, "the other chunks are read: {n}");
        }
    }

    #[test]
    fn a_huge_length_is_refused_before_anything_is_allocated() {
        let f = file(100, 4096);
        let at = chunk_offsets(&f)[0] as usize;
        let mut bad = f.clone();
        bad[at + 1..at + 9].copy_from_slice(&(1u64 << 62).to_le_bytes());
        let (_, errors, finalised) = scan(&bad);
        assert_eq!(errors.len(), 1);
        assert!(!errors[0].resumable && errors[0].what.contains("runs past the end"));
        assert!(!finalised);
        // find_chunk skips the broken one and finds the next whole chunk.
        let next = find_chunk(&bad, at as u64 + 1).expect("a later chunk");
        assert_eq!(next, chunk_offsets(&f)[1]);
        let resumed: usize = Scanner::resume_at(&bad, next)
            .filter(|r| {
                matches!(
                    r,
                    Ok(Scanned {
                        record: Record::Message { .. },
                        ..
                    })
                )
            })
            .count();
        assert!(resumed > 0 && resumed < 100, "{resumed}");
    }

    #[test]
    fn every_truncation_ends_in_an_error_or_a_clean_prefix() {
        let f = file(300, 2048);
        for cut in (0..f.len()).step_by(7) {
            let Ok(s) = Scanner::new(&f[..cut]) else {
                assert!(cut < 8);
                continue;
            };
            let mut s = s;
            let errors = (&mut s).filter(Result::is_err).count();
            assert!(!s.finalised(), "cut at {cut} read as finalised");
            assert!(errors <= 1, "cut at {cut}: {errors} errors");
        }
    }

    #[test]
    fn errors_are_one_line() {
        let f = file(10, 4096);
        // Corrupt the header record's profile length (the first record after the magic).
        let mut bad = f.clone();
        bad[8 + 9..8 + 13].copy_from_slice(&u32::MAX.to_le_bytes());
        let (_, errors, _) = scan(&bad);
        assert!(!errors.is_empty());
        for e in errors {
            let text = e.to_string();
            assert!(!text.contains('\n') && !text.contains('━'), "{text}");
            assert!(text.contains("header record"), "{text}");
        }
    }
}
