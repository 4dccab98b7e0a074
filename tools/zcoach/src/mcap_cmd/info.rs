//! `zcoach mcap info`.

use anyhow::Result;
use mcap::read::{ChunkFlattener, Options};
use mcap::records::Record;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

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
    /// False when the file has no summary (not finalised): counts come from a scan.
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
    /// Why a scan of a file that is not finalised stopped early.
    pub stopped: Option<String>,
}

/// Reads everything by a linear scan (works on files cut short too).
pub fn scan(file: &Path, bytes: &[u8]) -> Info {
    let mut info = Info {
        file: file.display().to_string(),
        bytes: bytes.len() as u64,
        start_ns: u64::MAX,
        ..Info::default()
    };
    let mut schemas: BTreeMap<u16, (String, String)> = BTreeMap::new();
    let mut channels: BTreeMap<u16, ChannelInfo> = BTreeMap::new();
    let reader = match ChunkFlattener::new_with_options(bytes, Options::IgnoreEndMagic.into()) {
        Ok(r) => r,
        Err(e) => {
            info.stopped = Some(e.to_string());
            return info;
        }
    };
    for record in reader {
        match record {
            Ok(Record::Header(h)) => {
                info.profile = h.profile;
                info.library = h.library;
            }
            Ok(Record::Schema { header, .. }) => {
                schemas.insert(header.id, (header.name, header.encoding));
            }
            Ok(Record::Channel(c)) => {
                // The summary section repeats the channels: keep the first (and its count).
                let (schema, enc) = schemas.get(&c.schema_id).cloned().unwrap_or_default();
                channels.entry(c.id).or_insert(ChannelInfo {
                    topic: c.topic,
                    schema,
                    schema_encoding: enc,
                    message_encoding: c.message_encoding,
                    messages: 0,
                });
            }
            Ok(Record::Message { header, .. }) => {
                info.messages += 1;
                info.start_ns = info.start_ns.min(header.log_time);
                info.end_ns = info.end_ns.max(header.log_time);
                if let Some(c) = channels.get_mut(&header.channel_id) {
                    c.messages += 1;
                }
            }
            Ok(Record::Metadata(m)) => {
                info.metadata.insert(m.name, m.metadata);
            }
            Ok(Record::Attachment { header, data, .. }) => {
                info.attachments
                    .push((header.name, header.media_type, data.len() as u64));
            }
            Ok(Record::ChunkIndex(_)) => info.chunks += 1,
            Ok(Record::Footer(_)) => info.finalised = true,
            Ok(_) => {}
            Err(e) => {
                info.stopped = Some(e.to_string());
                break;
            }
        }
    }
    if info.start_ns == u64::MAX {
        info.start_ns = 0;
    }
    info.channels = channels.into_values().collect();
    info
}

pub fn run(file: &Path, json: bool) -> Result<()> {
    let bytes = super::read(file)?;
    let info = scan(file, &bytes);
    if json {
        println!("{}", serde_json::to_string_pretty(&info)?);
        return Ok(());
    }
    println!("file:      {} ({} bytes)", info.file, info.bytes);
    println!(
        "state:     {}",
        if info.finalised {
            "finalised (summary and index present)".to_string()
        } else {
            format!(
                "NOT finalised{}; run `zcoach mcap recover {}`",
                info.stopped
                    .as_deref()
                    .map(|s| format!(" (stops: {s})"))
                    .unwrap_or_default(),
                file.display()
            )
        }
    );
    println!("profile:   {}  library: {}", info.profile, info.library);
    let chunks = if info.finalised {
        format!(" in {} chunks", info.chunks)
    } else {
        String::new()
    };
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
