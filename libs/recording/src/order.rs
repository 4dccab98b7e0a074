//! A recording rewritten in a canonical order, so that the same messages always make the same
//! bytes. The logger writes messages as they arrive, and arrival interleaves topics by timing
//! (log time went backwards thousands of times per file; chunks were cut by the wall clock).
//! At the end of a session it writes the file again through here: schemas and channels as
//! they were, every metadata record and attachment first (in their order), then the messages
//! sorted by log time, then channel, then the order they were written in on their channel
//! (one publisher's order, kept); chunks cut every `cut_ns` of log time. In lockstep the
//! messages are the same from run to run, so the bytes are too; in real time the file is in
//! log-time order throughout.

use crate::copy::copy_record;
use crate::scan::Scanner;
use crate::viz;
use anyhow::{Context, Result};
use mcap::records::{MessageHeader, Record};
use mcap::{Compression, WriteOptions};
use std::collections::BTreeMap;
use std::io::Cursor;

/// How the ordered file is written.
pub struct OrderOptions<'a> {
    pub profile: &'a str,
    pub library: &'a str,
    /// Largest chunk (bytes) before a cut.
    pub chunk_size: u64,
    /// A chunk ends where log time reaches the next multiple of this (ns).
    pub cut_ns: u64,
    /// Add the `viz/` channels (`crate::viz`), whose log time of tick k is k x this (s).
    pub viz_period: Option<f64>,
}

/// The MCAP `bytes` in the canonical order, with how many messages it holds. Bad input is
/// an error (the logger's own file is read).
pub fn ordered(bytes: &[u8], opts: &OrderOptions) -> Result<(Vec<u8>, usize)> {
    let mut definitions = Vec::new();
    let mut extras = Vec::new();
    let mut messages: Vec<(MessageHeader, Vec<u8>)> = Vec::new();
    for scanned in Scanner::new(bytes)? {
        let record = scanned
            .context("reading the recording to put it in order")?
            .record;
        match record {
            Record::Schema { .. } | Record::Channel(_) => definitions.push(record),
            Record::Metadata(_) | Record::Attachment { .. } => extras.push(record),
            Record::Message { header, data } => messages.push((header, data.into_owned())),
            _ => {}
        }
    }
    // A file without a single sim/state (a session that never ran) has nothing to show.
    let has_states = {
        let state_channels: Vec<u16> = definitions
            .iter()
            .filter_map(|r| match r {
                Record::Channel(c) if c.topic == zcoach_schemas::topics::SIM_STATE => Some(c.id),
                _ => None,
            })
            .collect();
        messages
            .iter()
            .any(|(h, _)| state_channels.contains(&h.channel_id))
    };
    let mut w = WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .chunk_size(Some(opts.chunk_size))
        .profile(opts.profile)
        .library(opts.library)
        .create(Cursor::new(Vec::new()))?;
    let mut top_schema = 0;
    let mut top_channel = 0;
    for r in &definitions {
        match r {
            Record::Schema { header, .. } => top_schema = top_schema.max(header.id),
            Record::Channel(c) => top_channel = top_channel.max(c.id),
            _ => {}
        }
    }
    for r in definitions.into_iter().chain(extras) {
        copy_record(&mut w, r)?;
    }
    if let Some(period) = opts.viz_period.filter(|_| has_states) {
        let recording = crate::Recording::from_bytes(bytes)?;
        let time_of = |tick: u64| (tick as f64 * period * 1e9).round() as u64;
        let mut ids: BTreeMap<&str, (u16, u32)> = BTreeMap::new();
        let mut schemas: BTreeMap<&str, u16> = BTreeMap::new();
        for m in viz::messages(&recording, time_of) {
            let schema = match schemas.get(m.schema) {
                Some(id) => *id,
                None => {
                    top_schema += 1;
                    let text = viz::schema_text(m.schema);
                    w.add_schema_with_id(top_schema, m.schema, "ros2msg", text.as_bytes())?;
                    schemas.insert(m.schema, top_schema);
                    top_schema
                }
            };
            let (channel, sequence) = match ids.get_mut(m.topic) {
                Some(entry) => {
                    entry.1 += 1;
                    *entry
                }
                None => {
                    top_channel += 1;
                    w.add_channel_with_id(top_channel, schema, m.topic, "cdr", &BTreeMap::new())?;
                    ids.insert(m.topic, (top_channel, 0));
                    (top_channel, 0)
                }
            };
            let header = MessageHeader {
                channel_id: channel,
                sequence,
                log_time: m.log_time,
                publish_time: m.log_time,
            };
            messages.push((header, m.data));
        }
    }
    // A stable sort: equal keys keep the order they were written in.
    messages.sort_by_key(|(h, _)| (h.log_time, h.channel_id, h.sequence));
    let cut = opts.cut_ns.max(1);
    let mut window = None;
    for (header, data) in &messages {
        let this = header.log_time / cut;
        if window.is_some_and(|w| w != this) {
            w.flush()?;
        }
        window = Some(this);
        w.write_to_known_channel(header, data)?;
    }
    w.finish()?;
    let mut out = w.into_inner().into_inner();
    sort_summary_definitions(&mut out)?;
    Ok((out, messages.len()))
}

const OP_SCHEMA: u8 = 0x03;
const OP_CHANNEL: u8 = 0x04;
/// Footer: opcode, length, summary start, summary offset start, summary CRC.
const FOOTER_LEN: usize = 1 + 8 + 8 + 8 + 4;

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().expect("8 bytes"))
}

/// The mcap writer lists schemas and channels in its summary section in hash-map order,
/// which changes from process to process. Each run of schema records and of channel records
/// there is sorted by id, in place (the records and so the groups' offsets and lengths stay
/// the same), and the summary CRC of the footer is computed again.
fn sort_summary_definitions(file: &mut [u8]) -> Result<()> {
    let magic = mcap::MAGIC.len();
    anyhow::ensure!(file.len() >= 2 * magic + FOOTER_LEN, "no footer");
    let footer = file.len() - magic - FOOTER_LEN;
    let summary_start = u64_at(file, footer + 9) as usize;
    if summary_start == 0 {
        return Ok(());
    }
    // (start, end, opcode, id) of each record of the summary section.
    let mut records = Vec::new();
    let mut at = summary_start;
    while at < footer {
        let op = file[at];
        let end = at + 9 + u64_at(file, at + 1) as usize;
        anyhow::ensure!(end <= footer, "a summary record runs past the footer");
        let id = u16::from_le_bytes([file[at + 9], file[at + 10]]);
        records.push((at, end, op, id));
        at = end;
    }
    let mut i = 0;
    while i < records.len() {
        let op = records[i].2;
        let run_end = (i..records.len())
            .find(|&j| records[j].2 != op)
            .unwrap_or(records.len());
        if (op == OP_SCHEMA || op == OP_CHANNEL) && run_end - i > 1 {
            let run = &records[i..run_end];
            let (start, end) = (run[0].0, run[run.len() - 1].1);
            let mut sorted: Vec<_> = run.to_vec();
            sorted.sort_by_key(|r| r.3);
            let bytes: Vec<u8> = sorted
                .iter()
                .flat_map(|r| file[r.0..r.1].to_vec())
                .collect();
            file[start..end].copy_from_slice(&bytes);
        }
        i = run_end;
    }
    let crc = crc32fast::hash(&file[summary_start..footer + FOOTER_LEN - 4]);
    file[footer + FOOTER_LEN - 4..footer + FOOTER_LEN].copy_from_slice(&crc.to_le_bytes());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// A file with two channels whose messages were written in `order` (tick, channel).
    fn file(order: &[(u64, u16)]) -> Vec<u8> {
        let mut w = mcap::Writer::new(Cursor::new(Vec::new())).unwrap();
        let s = w.add_schema("S", "ros2msg", b"uint64 tick").unwrap();
        let a = w.add_channel(s, "a", "cdr", &BTreeMap::new()).unwrap();
        let b = w.add_channel(s, "b", "cdr", &BTreeMap::new()).unwrap();
        let mut seq = [0u32; 2];
        for (i, &(tick, ch)) in order.iter().enumerate() {
            if i == 2 {
                w.write_metadata(&mcap::records::Metadata {
                    name: "session".into(),
                    metadata: BTreeMap::from([("participant".into(), "P-01".into())]),
                })
                .unwrap();
            }
            let k = usize::from(ch);
            let header = MessageHeader {
                channel_id: [a, b][k],
                sequence: seq[k],
                log_time: tick * 50_000_000,
                publish_time: tick * 50_000_000,
            };
            seq[k] += 1;
            w.write_to_known_channel(&header, &tick.to_le_bytes())
                .unwrap();
            if i % 3 == 1 {
                w.flush().unwrap();
            }
        }
        w.finish().unwrap();
        w.into_inner().into_inner()
    }

    fn in_order(bytes: &[u8]) -> Vec<u8> {
        let opts = OrderOptions {
            profile: "ros2",
            library: "test",
            chunk_size: 1 << 20,
            cut_ns: 2 * 50_000_000,
            viz_period: None,
        };
        ordered(bytes, &opts).unwrap().0
    }

    #[test]
    fn the_same_messages_in_another_arrival_order_make_the_same_bytes() {
        let one = file(&[
            (0, 0),
            (0, 1),
            (1, 0),
            (2, 0),
            (1, 1),
            (2, 1),
            (3, 1),
            (3, 0),
        ]);
        let two = file(&[
            (0, 1),
            (1, 1),
            (0, 0),
            (1, 0),
            (2, 1),
            (2, 0),
            (3, 0),
            (3, 1),
        ]);
        assert_ne!(one, two);
        let (a, b) = (in_order(&one), in_order(&two));
        assert_eq!(a, b, "arrival order and chunk cuts left no trace");
        // In log-time order, the metadata kept, chunks cut every two ticks.
        let records: Vec<Record> = Scanner::new(&a)
            .unwrap()
            .map(|s| s.unwrap().record)
            .collect();
        let times: Vec<u64> = records
            .iter()
            .filter_map(|r| match r {
                Record::Message { header, .. } => Some(header.log_time),
                _ => None,
            })
            .collect();
        assert_eq!(times.len(), 8);
        assert!(times.windows(2).all(|w| w[0] <= w[1]), "{times:?}");
        assert!(
            records
                .iter()
                .any(|r| matches!(r, Record::Metadata(m) if m.metadata["participant"] == "P-01"))
        );
        let chunks: std::collections::BTreeSet<u64> = Scanner::new(&a)
            .unwrap()
            .map(|s| s.unwrap())
            .filter(|s| matches!(s.record, Record::Message { .. }))
            .filter_map(|s| s.chunk)
            .collect();
        assert_eq!(chunks.len(), 2, "messages of ticks 0-1 and 2-3");
    }
}
