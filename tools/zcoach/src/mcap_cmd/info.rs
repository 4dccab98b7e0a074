//! `zcoach mcap info`.

use anyhow::Result;
use mcap::records::Record;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;
use zcoach_recording::scan::{Channels, Scanner};

#[derive(Serialize, Default)]
pub struct ChannelInfo {
    pub topic: String,
    pub schema: String,
    pub schema_encoding: String,
    pub message_encoding: String,
    pub messages: u64,
}

#[derive(Serialize, Default)]
pub struct Info {
    pub file: String,
    pub bytes: u64,
    /// Whether the file ends with a footer and the magic. Counts always come from a scan.
    pub finalised: bool,
    pub profile: String,
    pub library: String,
    pub messages: u64,
    pub chunks: u64,
    pub start_ns: u64,
    pub end_ns: u64,
    pub channels: Vec<ChannelInfo>,
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    pub attachments: Vec<(String, String, u64)>,
    /// Why a scan stopped early (a record whose framing is broken).
    pub stopped: Option<String>,
    /// Records (chunks, mostly) that could not be read; the scan went on after each.
    pub bad_records: Vec<String>,
}

/// Reads everything by a linear scan (works on files cut short or with bad chunks too: a bad
/// chunk is listed and the scan goes on; a broken record ends it).
pub fn scan(file: &Path, bytes: &[u8]) -> Info {
    let mut info = Info {
        file: file.display().to_string(),
        bytes: bytes.len() as u64,
        start_ns: u64::MAX,
        ..Info::default()
    };
    let mut known = Channels::default();
    let mut channels: BTreeMap<u16, ChannelInfo> = BTreeMap::new();
    let mut scanner = match Scanner::new(bytes) {
        Ok(s) => s,
        Err(e) => {
            info.stopped = Some(e.to_string());
            return info;
        }
    };
    let mut last_chunk = None;
    for item in &mut scanner {
        let item = match item {
            Ok(item) => item,
            Err(e) if e.resumable => {
                info.bad_records.push(e.to_string());
                continue;
            }
            Err(e) => {
                info.stopped = Some(e.to_string());
                break;
            }
        };
        if item.chunk.is_some() && item.chunk != last_chunk {
            info.chunks += 1;
            last_chunk = item.chunk;
        }
        known.observe(&item.record);
        match item.record {
            Record::Header(h) => {
                info.profile = h.profile;
                info.library = h.library;
            }
            Record::Channel(c) => {
                // The summary section repeats the channels: keep the first (and its count).
                let k = known.get(c.id).cloned().unwrap_or_default();
                channels.entry(c.id).or_insert(ChannelInfo {
                    topic: k.topic,
                    schema: k.schema_name,
                    schema_encoding: k.schema_encoding,
                    message_encoding: k.message_encoding,
                    messages: 0,
                });
            }
            Record::Message { header, .. } => {
                info.messages += 1;
                info.start_ns = info.start_ns.min(header.log_time);
                info.end_ns = info.end_ns.max(header.log_time);
                if let Some(c) = channels.get_mut(&header.channel_id) {
                    c.messages += 1;
                }
            }
            Record::Metadata(m) => {
                info.metadata.insert(m.name, m.metadata);
            }
            Record::Attachment { header, data, .. } => {
                info.attachments
                    .push((header.name, header.media_type, data.len() as u64));
            }
            _ => {}
        }
    }
    info.finalised = scanner.finalised();
    if info.start_ns == u64::MAX {
        info.start_ns = 0;
    }
    info.channels = channels.into_values().collect();
    info
}

/// The state line: finalised or not, and what could not be read.
fn state(info: &Info, file: &Path) -> String {
    let bad = match info.bad_records.as_slice() {
        [] => String::new(),
        [one] => format!(", 1 unreadable record ({one})"),
        many => format!(", {} unreadable records (first: {})", many.len(), many[0]),
    };
    let repair = format!(
        "; `zcoach mcap recover {}` copies what is readable",
        file.display()
    );
    match (info.finalised, bad.is_empty()) {
        (true, true) => "finalised (summary and index present)".to_string(),
        (true, false) => format!("finalised{bad}{repair}"),
        (false, _) => format!(
            "NOT finalised{}{bad}{repair}",
            info.stopped
                .as_deref()
                .map(|s| format!(" (stops: {s})"))
                .unwrap_or_default(),
        ),
    }
}

pub fn run(file: &Path, json: bool) -> Result<()> {
    let bytes = super::read(file)?;
    let info = scan(file, &bytes);
    if json {
        println!("{}", serde_json::to_string_pretty(&info)?);
        return Ok(());
    }
    println!("file:      {} ({} bytes)", info.file, info.bytes);
    println!("state:     {}", state(&info, file));
    println!("profile:   {}  library: {}", info.profile, info.library);
    let chunks = format!(" in {} chunks", info.chunks);
    println!(
        "messages:  {}{chunks}, log time {:.2} s to {:.2} s",
        info.messages,
        info.start_ns as f64 * 1e-9,
        info.end_ns as f64 * 1e-9
    );
    println!("channels:");
    for c in &info.channels {
        println!(
            "  {:<16} {:>8} msgs  {} ({}, {})",
            c.topic, c.messages, c.schema, c.schema_encoding, c.message_encoding
        );
    }
    println!("metadata:");
    for (name, kv) in &info.metadata {
        let shown: Vec<String> = kv
            .iter()
            .map(|(k, v)| {
                if v.contains('\n') {
                    format!("{k}=<{} lines>", v.lines().count())
                } else {
                    format!("{k}={v}")
                }
            })
            .collect();
        println!("  {name}: {}", shown.join(", "));
    }
    println!("attachments:");
    for (name, media, len) in &info.attachments {
        println!("  {name} ({media}, {len} bytes)");
    }
    Ok(())
}
