//! # zcoach-recording
//!
//! A session recording (one MCAP written by the logger) read back: every topic decoded into
//! its typed payloads, the metadata records and the attachments. One reader for everything
//! that reads recordings: the offline commands, the replay input source, the system tests.
//! The whole file is read at once (session files are tens of MB); for columns, streaming and
//! Parquet, `zcoach-tables` reads the same files into Arrow tables.

pub mod copy;

use anyhow::{Context, Result, bail};
use std::collections::BTreeMap;
use std::path::Path;
use zcoach_schemas::*;

/// A recording decoded into typed messages, in file order per topic.
#[derive(Default)]
pub struct Recording {
    pub states: Vec<SimState>,
    pub sim_events: Vec<SimEvent>,
    pub students: Vec<StudentInput>,
    pub agents: Vec<AgentCommand>,
    pub applied: Vec<AppliedCommand>,
    pub commands: Vec<CoachCommand>,
    pub coach_events: Vec<CoachEvent>,
    pub feedback: Vec<CoachFeedback>,
    pub system_events: Vec<SystemEvent>,
    /// Channels by topic: (schema name, schema encoding, message encoding).
    pub channels: BTreeMap<String, (String, String, String)>,
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    pub attachments: BTreeMap<String, Vec<u8>>,
    /// Log time of every message, in file order, with its topic.
    pub log_times: Vec<(String, u64)>,
}

/// Decodes a message of a topic whose schema must be `M`'s.
fn push<M: Message>(v: &mut Vec<M>, schema: &str, data: &[u8]) -> Result<()> {
    if schema != M::SCHEMA_NAME {
        bail!(
            "{} has schema \"{schema}\", expected {}",
            M::TOPIC,
            M::SCHEMA_NAME
        );
    }
    v.push(cdr::decode::<M>(data)?);
    Ok(())
}

impl Recording {
    /// Reads a finalised recording (its summary holds the metadata and attachment indexes).
    /// Errors name the file: unreadable, not MCAP, cut short, corrupt, a Z-COACH topic with
    /// another schema, no `sim/state`. Other tools' topics are listed in `channels`, not decoded.
    pub fn read(path: &Path) -> Result<Self> {
        let bytes =
            std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        Self::from_bytes(&bytes).with_context(|| path.display().to_string())
    }

    fn from_bytes(bytes: &[u8]) -> Result<Self> {
        let magic = mcap::MAGIC;
        if bytes.len() < magic.len() || &bytes[..magic.len()] != magic {
            bail!("not an MCAP file (no MCAP magic at the start)");
        }
        if bytes.len() < 2 * magic.len() || &bytes[bytes.len() - magic.len()..] != magic {
            bail!(
                "truncated MCAP: no footer at the end (the recording was cut short; repair it \
                 with `zcoach mcap recover`)"
            );
        }
        let summary = mcap::Summary::read(bytes)
            .map_err(|e| anyhow::anyhow!("not a readable MCAP file ({e})"))?
            .context("no summary (not finalised): repair it with `zcoach mcap recover`")?;
        let mut r = Recording::default();
        for idx in &summary.metadata_indexes {
            let md = mcap::read::metadata(bytes, idx)?;
            r.metadata.insert(md.name, md.metadata);
        }
        for idx in &summary.attachment_indexes {
            let a = mcap::read::attachment(bytes, idx)?;
            r.attachments.insert(a.name, a.data.into_owned());
        }
        for m in mcap::MessageStream::new(bytes)? {
            let m = m.context("corrupt MCAP: a chunk cannot be read")?;
            let topic = m.channel.topic.as_str();
            let (schema, encoding) = m
                .channel
                .schema
                .as_ref()
                .map(|s| (s.name.clone(), s.encoding.clone()))
                .unwrap_or_default();
            if !r.channels.contains_key(topic)
                && (encoding != "ros2msg" || m.channel.message_encoding != "cdr")
            {
                bail!(
                    "{topic}: schema {schema} is {encoding:?} with {:?} messages, expected \
                     ros2msg with cdr",
                    m.channel.message_encoding
                );
            }
            r.channels.entry(topic.to_string()).or_insert((
                schema.clone(),
                encoding,
                m.channel.message_encoding.clone(),
            ));
            r.log_times.push((topic.to_string(), m.log_time));
            let d = &m.data;
            match topic {
                topics::SIM_STATE => push(&mut r.states, &schema, d)?,
                topics::SIM_EVENT => push(&mut r.sim_events, &schema, d)?,
                topics::INPUT_STUDENT => push(&mut r.students, &schema, d)?,
                topics::SA_AGENT => push(&mut r.agents, &schema, d)?,
                topics::SA_APPLIED => push(&mut r.applied, &schema, d)?,
                topics::COACH_COMMAND => push(&mut r.commands, &schema, d)?,
                topics::COACH_EVENT => push(&mut r.coach_events, &schema, d)?,
                topics::SYSTEM_EVENT => push(&mut r.system_events, &schema, d)?,
                topics::COACH_FEEDBACK => push(&mut r.feedback, &schema, d)?,
                // Another tool's topic: listed in `channels`, not decoded.
                _ => {}
            }
        }
        if r.states.is_empty() {
            bail!("no sim/state messages: not a Z-COACH session recording");
        }
        Ok(r)
    }

    /// A metadata value.
    pub fn meta(&self, record: &str, key: &str) -> Option<&str> {
        self.metadata
            .get(record)
            .and_then(|m| m.get(key))
            .map(String::as_str)
    }

    /// An attachment as text.
    pub fn attachment_text(&self, name: &str) -> Option<String> {
        self.attachments
            .get(name)
            .map(|d| String::from_utf8_lossy(d).into_owned())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_files_are_named_and_explained() {
        let e = Recording::from_bytes(b"not an mcap").err().unwrap();
        assert!(format!("{e:#}").contains("not an MCAP file"), "{e:#}");
        let mut cut = mcap::MAGIC.to_vec();
        cut.extend_from_slice(&[0; 32]);
        let e = Recording::from_bytes(&cut).err().unwrap();
        assert!(format!("{e:#}").contains("truncated MCAP"), "{e:#}");
        let e = Recording::read(Path::new("/nonexistent/x.mcap"))
            .err()
            .unwrap();
        assert!(format!("{e:#}").contains("/nonexistent/x.mcap"), "{e:#}");
    }
}
