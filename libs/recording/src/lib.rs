//! # zcoach-recording
//!
//! A session recording (one MCAP written by the logger) read back: every topic decoded into
//! its typed payloads, the metadata records and the attachments. One reader for everything
//! that reads recordings: the offline commands, the replay input source, the system tests.
//! The whole file is read at once (session files are tens of MB); for columns, streaming and
//! Parquet, `zcoach-tables` reads the same files into Arrow tables.

pub mod copy;
pub mod laps;
pub mod order;
pub mod redone;
pub mod scan;
pub mod trials;
pub mod viz;

use anyhow::{Context, Result, bail};
use mcap::records::Record;
use scan::{ChannelInfo, Channels, Scanner};
use std::collections::BTreeMap;
use std::path::Path;
use zcoach_schemas::*;

/// A recording decoded into typed messages, in file order per topic.
#[derive(Default)]
pub struct Recording {
    pub states: Vec<SimState>,
    pub sim_events: Vec<SimEvent>,
    pub students: Vec<StudentInput>,
    /// A simulated student's hidden profile at the start of every run (none for a person).
    pub truths: Vec<StudentTruth>,
    pub agents: Vec<AgentCommand>,
    pub applied: Vec<AppliedCommand>,
    pub commands: Vec<CoachCommand>,
    pub coach_events: Vec<CoachEvent>,
    pub feedback: Vec<CoachFeedback>,
    pub system_events: Vec<SystemEvent>,
    /// A session with gates (a person at the wheel): the requests of the driver and the
    /// experimenter, and what the coach did at each trial's gate. Empty otherwise.
    pub requests: Vec<ControlRequest>,
    pub gates: Vec<GateEvent>,
    /// Channels by topic: (schema name, schema encoding, message encoding).
    pub channels: BTreeMap<String, (String, String, String)>,
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    pub attachments: BTreeMap<String, Vec<u8>>,
    /// Attempts of trials the experimenter redid, set aside: their messages are not in the
    /// lists above (the file keeps them), so every analysis reads the attempt that counts.
    pub redone: Vec<redone::RedoneAttempt>,
    /// The set-aside attempts' `sim/state`, for a view that shows them.
    pub redone_states: Vec<SimState>,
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
    /// another schema, no `sim/state`. Other tools' topics are listed in `channels`, not decoded;
    /// the derived `viz/` channels (`viz`) are skipped.
    pub fn read(path: &Path) -> Result<Self> {
        let bytes =
            std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        Self::from_bytes(&bytes).with_context(|| path.display().to_string())
    }

    /// Reads a recording held in memory (what [`Recording::read`] does after reading the file).
    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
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
        let mut r = Recording::default();
        let mut channels = Channels::default();
        let mut scanner = Scanner::new(bytes)?;
        for item in &mut scanner {
            let item = item.map_err(|e| anyhow::anyhow!("corrupt MCAP: {e}"))?;
            channels.observe(&item.record);
            match item.record {
                Record::Metadata(md) => {
                    r.metadata.insert(md.name, md.metadata);
                }
                Record::Attachment { header, data, .. } => {
                    r.attachments.insert(header.name, data.into_owned());
                }
                Record::Message { header, data } => {
                    let Some(c) = channels.get(header.channel_id) else {
                        bail!(
                            "corrupt MCAP: a message of channel {} comes before that channel's \
                             record",
                            header.channel_id
                        );
                    };
                    r.message(c, header.log_time, &data)?;
                }
                _ => {}
            }
        }
        if !scanner.finalised() {
            bail!("no footer (not finalised): repair it with `zcoach mcap recover`");
        }
        if r.states.is_empty() {
            bail!("no sim/state messages: not a Z-COACH session recording");
        }
        r.set_aside_redone();
        Ok(r)
    }

    /// Decodes one message of `topic` into its typed list.
    fn message(&mut self, c: &ChannelInfo, log_time: u64, d: &[u8]) -> Result<()> {
        let r = self;
        let topic = c.topic.as_str();
        // The derived channels for viewers repeat these topics in standard types.
        if viz::is_derived(topic) {
            return Ok(());
        }
        let schema = c.schema_name.as_str();
        if !r.channels.contains_key(topic)
            && (c.schema_encoding != "ros2msg" || c.message_encoding != "cdr")
        {
            bail!(
                "{topic}: schema {schema} is {:?} with {:?} messages, expected ros2msg with cdr",
                c.schema_encoding,
                c.message_encoding
            );
        }
        r.channels.entry(topic.to_string()).or_insert((
            schema.to_string(),
            c.schema_encoding.clone(),
            c.message_encoding.clone(),
        ));
        r.log_times.push((topic.to_string(), log_time));
        match topic {
            topics::SIM_STATE => push(&mut r.states, schema, d)?,
            topics::SIM_EVENT => push(&mut r.sim_events, schema, d)?,
            topics::INPUT_STUDENT => push(&mut r.students, schema, d)?,
            topics::INPUT_TRUTH => push(&mut r.truths, schema, d)?,
            topics::SA_AGENT => push(&mut r.agents, schema, d)?,
            topics::SA_APPLIED => push(&mut r.applied, schema, d)?,
            topics::COACH_COMMAND => push(&mut r.commands, schema, d)?,
            topics::COACH_EVENT => push(&mut r.coach_events, schema, d)?,
            topics::SYSTEM_EVENT => push(&mut r.system_events, schema, d)?,
            topics::COACH_FEEDBACK => push(&mut r.feedback, schema, d)?,
            topics::SESSION_CONTROL => push(&mut r.requests, schema, d)?,
            topics::COACH_GATE => push(&mut r.gates, schema, d)?,
            // Another tool's topic: listed in `channels`, not decoded.
            _ => {}
        }
        Ok(())
    }

    /// The `sim/state` of a tick (states are in tick order).
    pub fn state_at(&self, tick: u64) -> Option<&SimState> {
        let i = self.states.partition_point(|s| s.tick < tick);
        self.states.get(i).filter(|s| s.tick == tick)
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
