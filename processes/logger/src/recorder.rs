//! The MCAP side of the logger: channels, messages, metadata, gap checks, and the
//! write-then-rename that keeps an incomplete file from looking complete.

use anyhow::{Context, Result, bail};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, Compression, WriteOptions, Writer};
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use zcoach_runtime::CommonArgs;
use zcoach_schemas::codes::{ConditionCode, ProcessCode, SystemEventKind};
use zcoach_schemas::{
    AgentCommand, AppliedCommand, CoachCommand, CoachEvent, CoachFeedback, Message, SimEvent,
    SimState, StudentInput, SystemEvent, cdr, text, topics,
};

/// Chunks are closed at this size at the latest (the flush interval usually comes first).
const CHUNK_SIZE: u64 = 1 << 20;

struct Channel {
    id: u16,
    sequence: u32,
    messages: u64,
    /// Per-tick topics: the next tick expected.
    next_tick: Option<u64>,
    per_tick_index: Option<usize>,
}

pub struct Recorder {
    writer: Writer<BufWriter<File>>,
    partial: PathBuf,
    output: PathBuf,
    channels: BTreeMap<&'static str, Channel>,
    buf: Vec<u8>,
    gaps: u64,
    duplicates: u64,
    session_metadata_written: bool,
    participant: String,
    session: String,
    last_tick: u64,
    /// Seconds per tick (the session's control period).
    period: f64,
}

/// Nanoseconds of sim time at a tick.
fn sim_time_ns(tick: u64, period: f64) -> u64 {
    (tick as f64 * period * 1e9).round() as u64
}

impl Recorder {
    pub fn create(output: &Path, period: f64) -> Result<Self> {
        if output.exists() {
            bail!(
                "{} exists already: refusing to overwrite a recording",
                output.display()
            );
        }
        let mut partial = output.as_os_str().to_owned();
        partial.push(".partial");
        let partial = PathBuf::from(partial);
        if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
        }
        let file = File::create(&partial)
            .with_context(|| format!("cannot create {}", partial.display()))?;
        let writer = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .chunk_size(Some(CHUNK_SIZE))
            .profile("ros2")
            .library(concat!("zcoach-logger ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))?;
        let mut rec = Self {
            writer,
            partial,
            output: output.to_path_buf(),
            channels: BTreeMap::new(),
            buf: Vec::with_capacity(256),
            gaps: 0,
            duplicates: 0,
            session_metadata_written: false,
            participant: String::new(),
            session: String::new(),
            last_tick: 0,
            period,
        };
        rec.add::<SimState>()?;
        rec.add::<SimEvent>()?;
        rec.add::<StudentInput>()?;
        rec.add::<AgentCommand>()?;
        rec.add::<AppliedCommand>()?;
        rec.add::<CoachCommand>()?;
        rec.add::<CoachEvent>()?;
        rec.add::<CoachFeedback>()?;
        rec.add::<SystemEvent>()?;
        Ok(rec)
    }

    fn add<M: Message>(&mut self) -> Result<()> {
        let schema = self
            .writer
            .add_schema(M::SCHEMA_NAME, "ros2msg", M::SCHEMA.as_bytes())?;
        let id = self
            .writer
            .add_channel(schema, M::TOPIC, "cdr", &BTreeMap::new())?;
        let per_tick_index = topics::PER_TICK.iter().position(|t| *t == M::TOPIC);
        self.channels.insert(
            M::TOPIC,
            Channel {
                id,
                sequence: 0,
                messages: 0,
                next_tick: None,
                per_tick_index,
            },
        );
        Ok(())
    }

    /// Metadata known at start (versions, the run's settings) and the study config attachment.
    pub fn write_start(
        &mut self,
        args: &CommonArgs,
        input: &str,
        clock: &str,
        study: &str,
    ) -> Result<()> {
        self.participant = args.participant.clone();
        self.session = args.session.clone();
        let versions = BTreeMap::from([
            ("zcoach".to_string(), env!("CARGO_PKG_VERSION").to_string()),
            ("iceoryx2".to_string(), "0.10".to_string()),
            ("mcap".to_string(), "0.25".to_string()),
            ("schema_package".to_string(), "zcoach_msgs".to_string()),
        ]);
        self.writer.write_metadata(&Metadata {
            name: "versions".into(),
            metadata: versions,
        })?;
        let run = BTreeMap::from([
            ("session".to_string(), args.session.clone()),
            ("input".to_string(), input.to_string()),
            ("clock".to_string(), clock.to_string()),
            ("rate_hz".to_string(), args.rate.to_string()),
            (
                "track".to_string(),
                args.track
                    .as_ref()
                    .map(|p| p.display().to_string())
                    .unwrap_or_else(|| "embedded Z-Park".into()),
            ),
        ]);
        self.writer.write_metadata(&Metadata {
            name: "run".into(),
            metadata: run,
        })?;
        self.writer.write_metadata(&Metadata {
            name: "config".into(),
            metadata: BTreeMap::from([("study.toml".to_string(), study.to_string())]),
        })?;
        self.writer.attach(&Attachment {
            log_time: 0,
            create_time: 0,
            name: "study.toml".into(),
            media_type: "application/toml".into(),
            data: Cow::Borrowed(study.as_bytes()),
        })?;
        Ok(())
    }

    fn put(
        &mut self,
        topic: &'static str,
        tick: u64,
        data_of: impl FnOnce(&mut Vec<u8>),
    ) -> Result<()> {
        self.buf.clear();
        data_of(&mut self.buf);
        let ch = self
            .channels
            .get_mut(topic)
            .expect("channel added at start");
        let header = MessageHeader {
            channel_id: ch.id,
            sequence: ch.sequence,
            log_time: sim_time_ns(tick, self.period),
            publish_time: sim_time_ns(tick, self.period),
        };
        ch.sequence = ch.sequence.wrapping_add(1);
        ch.messages += 1;
        self.writer.write_to_known_channel(&header, &self.buf)?;
        Ok(())
    }

    pub fn write<M: Message>(&mut self, msg: &M) -> Result<()> {
        let tick = msg.tick();
        if M::TOPIC == topics::SIM_STATE {
            self.last_tick = tick;
        }
        let ch = self
            .channels
            .get_mut(M::TOPIC)
            .expect("channel added at start");
        let mut gap = None;
        if let Some(index) = ch.per_tick_index {
            match ch.next_tick {
                Some(next) if tick > next => gap = Some((index, next, tick - next)),
                Some(next) if tick < next => self.duplicates += 1,
                _ => {}
            }
            ch.next_tick = Some(ch.next_tick.map_or(tick + 1, |n| n.max(tick + 1)));
        }
        self.put(M::TOPIC, tick, |b| cdr::encode_into(msg, b))?;
        if let Some((index, first_missing, missing)) = gap {
            self.gaps += 1;
            eprintln!(
                "zcoach-logger: gap on {}: ticks {first_missing}..{} missing",
                topics::PER_TICK[index],
                first_missing + missing - 1
            );
            let ev = SystemEvent {
                tick: first_missing,
                value: missing as i64,
                pid: std::process::id(),
                restarts: 0,
                kind: SystemEventKind::TickGap.code(),
                process: ProcessCode::Logger.code(),
                topic: index as u8,
                reserved: [0; 5],
            };
            self.put(topics::SYSTEM_EVENT, first_missing, |b| {
                cdr::encode_into(&ev, b)
            })?;
        }
        Ok(())
    }

    /// A coach command; the first one also gives the session metadata (the condition).
    pub fn write_command(&mut self, c: &CoachCommand) -> Result<()> {
        if !self.session_metadata_written {
            let condition = ConditionCode::from_code(c.condition)
                .map(|c| c.name().to_string())
                .unwrap_or_else(|| format!("unknown ({})", c.condition));
            self.writer.write_metadata(&Metadata {
                name: "session".into(),
                metadata: BTreeMap::from([
                    ("participant".to_string(), text::unpack(&c.participant)),
                    ("condition".to_string(), condition),
                    ("session".to_string(), self.session.clone()),
                ]),
            })?;
            self.session_metadata_written = true;
        }
        self.write(c)
    }

    /// The newest `sim/state` tick written.
    pub fn last_tick(&self) -> u64 {
        self.last_tick
    }

    /// Closes the current chunk and pushes it to the file.
    pub fn flush(&mut self) -> Result<()> {
        self.writer.flush()?;
        Ok(())
    }

    /// Writes summary and index, then gives the file its final name.
    pub fn finish(mut self) -> Result<String> {
        if !self.session_metadata_written {
            self.writer.write_metadata(&Metadata {
                name: "session".into(),
                metadata: BTreeMap::from([
                    ("participant".to_string(), self.participant.clone()),
                    (
                        "condition".to_string(),
                        "none (no coach command received)".to_string(),
                    ),
                    ("session".to_string(), self.session.clone()),
                ]),
            })?;
        }
        self.writer.finish()?;
        let file = self
            .writer
            .into_inner()
            .into_inner()
            .map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&self.partial, &self.output).with_context(|| {
            format!(
                "cannot rename {} to {}",
                self.partial.display(),
                self.output.display()
            )
        })?;
        let counts: Vec<String> = self
            .channels
            .iter()
            .map(|(t, c)| format!("{t} {}", c.messages))
            .collect();
        Ok(format!(
            "{}: {}; {} gaps, {} duplicate ticks, last tick {}",
            self.output.display(),
            counts.join(", "),
            self.gaps,
            self.duplicates,
            self.last_tick
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(tick: u64) -> SimState {
        SimState {
            tick,
            ..bytemuck::Zeroable::zeroed()
        }
    }

    #[test]
    fn a_missing_tick_is_counted_and_written_as_a_system_event() {
        let dir = std::env::temp_dir().join(format!("zcoach-recorder-{}", std::process::id()));
        let out = dir.join("gap.mcap");
        let _ = std::fs::remove_file(&out);
        let mut rec = Recorder::create(&out, 0.05).unwrap();
        for t in [0, 1, 2, 5, 6, 6] {
            rec.write(&state(t)).unwrap();
        }
        assert_eq!((rec.gaps, rec.duplicates), (1, 1));
        rec.finish().unwrap();
        assert!(out.exists(), "renamed to the final name");
        let bytes = std::fs::read(&out).unwrap();
        let gaps: Vec<SystemEvent> = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| m.unwrap())
            .filter(|m| m.channel.topic == topics::SYSTEM_EVENT)
            .map(|m| cdr::decode(&m.data).unwrap())
            .collect();
        assert_eq!(gaps.len(), 1);
        assert_eq!(
            (gaps[0].tick, gaps[0].value),
            (3, 2),
            "ticks 3 and 4 missing"
        );
        assert_eq!(gaps[0].kind, SystemEventKind::TickGap.code());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn an_existing_recording_is_never_overwritten() {
        let dir = std::env::temp_dir().join(format!("zcoach-recorder-x-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("exists.mcap");
        std::fs::write(&out, b"keep me").unwrap();
        let err = Recorder::create(&out, 0.05).err().expect("refused");
        assert!(err.to_string().contains("refusing to overwrite"), "{err}");
        assert_eq!(std::fs::read(&out).unwrap(), b"keep me");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
