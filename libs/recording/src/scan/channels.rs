//! The channels a scan has met, with their schemas: what a reader needs to decode a message.

use mcap::records::Record;
use std::collections::BTreeMap;

/// A channel as its records describe it: topic, encodings and schema.
#[derive(Debug, Clone, Default)]
pub struct ChannelInfo {
    pub topic: String,
    pub message_encoding: String,
    pub schema_name: String,
    pub schema_encoding: String,
}

/// The schemas and channels a scan has seen, so that messages can be given their topic. The
/// first definition of an id wins (the summary section repeats them).
#[derive(Debug, Default)]
pub struct Channels {
    schemas: BTreeMap<u16, (String, String)>,
    channels: BTreeMap<u16, ChannelInfo>,
}

impl Channels {
    /// Takes note of a schema or channel record (other records are ignored).
    pub fn observe(&mut self, record: &Record<'_>) {
        match record {
            Record::Schema { header, .. } => {
                self.schemas
                    .entry(header.id)
                    .or_insert_with(|| (header.name.clone(), header.encoding.clone()));
            }
            Record::Channel(c) => {
                let (schema_name, schema_encoding) =
                    self.schemas.get(&c.schema_id).cloned().unwrap_or_default();
                self.channels.entry(c.id).or_insert_with(|| ChannelInfo {
                    topic: c.topic.clone(),
                    message_encoding: c.message_encoding.clone(),
                    schema_name,
                    schema_encoding,
                });
            }
            _ => {}
        }
    }

    pub fn get(&self, id: u16) -> Option<&ChannelInfo> {
        self.channels.get(&id)
    }
}
