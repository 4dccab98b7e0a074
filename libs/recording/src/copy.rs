//! MCAP records copied into a new file as they were: what `zcoach mcap recover` does with every
//! record it can still read, and what a tool that alters a few messages does with the rest.

use mcap::records::Record;
use mcap::{Attachment, McapResult, Writer};
use std::borrow::Cow;
use std::io::{Seek, Write};

/// Writes `record` to `w` unchanged: schemas and channels keep their ids, messages their
/// channel and times; metadata and attachments as they were. Framing, index and summary
/// records are the writer's own to produce, so they are skipped (returns false).
pub fn copy_record<W: Write + Seek>(w: &mut Writer<W>, record: Record<'_>) -> McapResult<bool> {
    match record {
        Record::Schema { header, data } => {
            w.add_schema_with_id(header.id, &header.name, &header.encoding, &data)?;
        }
        Record::Channel(c) => {
            w.add_channel_with_id(
                c.id,
                c.schema_id,
                &c.topic,
                &c.message_encoding,
                &c.metadata,
            )?;
        }
        Record::Message { header, data } => w.write_to_known_channel(&header, &data)?,
        Record::Metadata(m) => w.write_metadata(&m)?,
        Record::Attachment { header, data, .. } => w.attach(&Attachment {
            log_time: header.log_time,
            create_time: header.create_time,
            name: header.name,
            media_type: header.media_type,
            data: Cow::Borrowed(&data),
        })?,
        _ => return Ok(false),
    }
    Ok(true)
}
