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
    SimState, StudentInput, StudentTruth, SystemEvent, cdr, text, topics,
};

/// The writing library named in the file's header.
const LIBRARY: &str = concat!("zcoach-logger ", env!("CARGO_PKG_VERSION"));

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

/// The recording could not be written (a full disk, an I/O error, the final name taken): the
/// logger stops for good, because a successor would fail the same way. What reached the file
/// before stays in the `.partial` file for `zcoach mcap recover`.
#[derive(Debug)]
pub struct StorageError(pub String);

impl std::fmt::Display for StorageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for StorageError {}

pub struct Recorder {
    /// `None` once a write failed: the mcap writer is then in no state to be used again (its
    /// own clean-up on drop would panic), so it is forgotten and the file left as it is.
    writer: Option<Writer<BufWriter<File>>>,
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
    /// Per-tick topics are expected from tick 0.
    from_start: bool,
}

/// An mcap error's text with the I/O error under it ("No space left on device"), which the
/// mcap error's own message leaves out.
fn io_text(e: &mcap::McapError) -> String {
    match e {
        mcap::McapError::Io(io) => io.to_string(),
        other => other.to_string(),
    }
}

/// Nanoseconds of sim time at a tick.
fn sim_time_ns(tick: u64, period: f64) -> u64 {
    (tick as f64 * period * 1e9).round() as u64
}

impl Recorder {
    /// A new recording at `output` (written as `output.partial`). `from_start`: the session
    /// starts with this file, so every per-tick topic must begin at tick 0 and a later first
    /// tick is a gap; a successor's file (a restarted logger) begins wherever history does.
    pub fn create(output: &Path, period: f64, from_start: bool) -> Result<Self> {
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
        // Never over an earlier partial file: that is a recording cut short, to be recovered.
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&partial)
            .map_err(|e| {
                StorageError(format!(
                    "cannot create {}: {e}{}",
                    partial.display(),
                    if e.kind() == std::io::ErrorKind::AlreadyExists {
                        " (a recording cut short: recover it with `zcoach mcap recover`)"
                    } else {
                        ""
                    }
                ))
            })?;
        let writer = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .chunk_size(Some(CHUNK_SIZE))
            .profile("ros2")
            .library(LIBRARY)
            .create(BufWriter::new(file))
            .map_err(|e| {
                StorageError(format!(
                    "cannot write {}: {}",
                    partial.display(),
                    io_text(&e)
                ))
            })?;
        let mut rec = Self {
            writer: Some(writer),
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
            from_start,
        };
        rec.add::<SimState>()?;
        rec.add::<SimEvent>()?;
        rec.add::<StudentInput>()?;
        rec.add::<StudentTruth>()?;
        rec.add::<AgentCommand>()?;
        rec.add::<AppliedCommand>()?;
        rec.add::<CoachCommand>()?;
        rec.add::<CoachEvent>()?;
        rec.add::<CoachFeedback>()?;
        rec.add::<SystemEvent>()?;
        Ok(rec)
    }

    /// Runs one writer call; its failure is a [`StorageError`] naming the file, and the writer
    /// is not used again.
    fn w<T>(
        &mut self,
        f: impl FnOnce(&mut Writer<BufWriter<File>>) -> mcap::McapResult<T>,
    ) -> Result<T> {
        let Some(writer) = self.writer.as_mut() else {
            return Err(StorageError(format!(
                "{} is not writable any more (an earlier write failed)",
                self.partial.display()
            ))
            .into());
        };
        f(writer).map_err(|e| {
            std::mem::forget(self.writer.take());
            StorageError(format!(
                "cannot write {}: {}",
                self.partial.display(),
                io_text(&e)
            ))
            .into()
        })
    }

    /// The channels of a session with gates (`topics::GATED`): added only there, so that
    /// every other recording keeps its bytes.
    pub fn add_gated(&mut self) -> Result<()> {
        self.add::<zcoach_schemas::ControlRequest>()?;
        self.add::<zcoach_schemas::GateEvent>()
    }

    fn add<M: Message>(&mut self) -> Result<()> {
        let schema = self.w(|w| w.add_schema(M::SCHEMA_NAME, "ros2msg", M::SCHEMA.as_bytes()))?;
        let id = self.w(|w| w.add_channel(schema, M::TOPIC, "cdr", &BTreeMap::new()))?;
        let per_tick_index = topics::PER_TICK.iter().position(|t| *t == M::TOPIC);
        self.channels.insert(
            M::TOPIC,
            Channel {
                id,
                sequence: 0,
                messages: 0,
                next_tick: (self.from_start && per_tick_index.is_some()).then_some(0),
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
        norms: Option<(&str, String)>,
    ) -> Result<()> {
        self.participant = args.participant.clone();
        self.session = args.session.clone();
        let versions = BTreeMap::from([
            ("zcoach".to_string(), env!("CARGO_PKG_VERSION").to_string()),
            ("iceoryx2".to_string(), "0.10".to_string()),
            ("mcap".to_string(), "0.25".to_string()),
            ("schema_package".to_string(), "zcoach_msgs".to_string()),
        ]);
        self.w(|w| {
            w.write_metadata(&Metadata {
                name: "versions".into(),
                metadata: versions,
            })
        })?;
        let mut run = BTreeMap::from([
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
        // Named only when a lab's own: a recording without it used the simulated novices
        // (and keeps its bytes).
        if let Some((_, described)) = &norms {
            run.insert("coach_norms".to_string(), described.clone());
        }
        self.w(|w| {
            w.write_metadata(&Metadata {
                name: "run".into(),
                metadata: run,
            })?;
            w.write_metadata(&Metadata {
                name: "config".into(),
                metadata: BTreeMap::from([("study.toml".to_string(), study.to_string())]),
            })?;
            w.attach(&Attachment {
                log_time: 0,
                create_time: 0,
                name: "study.toml".into(),
                media_type: "application/toml".into(),
                data: Cow::Borrowed(study.as_bytes()),
            })?;
            if let Some((text, _)) = &norms {
                w.attach(&Attachment {
                    log_time: 0,
                    create_time: 0,
                    name: "norms.json".into(),
                    media_type: "application/json".into(),
                    data: Cow::Borrowed(text.as_bytes()),
                })?;
            }
            Ok(())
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
        let buf = std::mem::take(&mut self.buf);
        let written = self.w(|w| w.write_to_known_channel(&header, &buf));
        self.buf = buf;
        written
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
            zcoach_runtime::elog!(
                "zcoach-logger: gap on {}: ticks {first_missing}..{} missing",
                topics::PER_TICK[index],
                first_missing + missing - 1
            );
            let ev = SystemEvent {
                tick: first_missing,
                value: missing as i64,
                restarts: 0,
                kind: SystemEventKind::TickGap.code(),
                process: ProcessCode::Logger.code(),
                topic: index as u8,
                reserved: [0; 9],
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
            let metadata = Metadata {
                name: "session".into(),
                metadata: BTreeMap::from([
                    ("participant".to_string(), text::unpack(&c.participant)),
                    ("condition".to_string(), condition),
                    ("session".to_string(), self.session.clone()),
                ]),
            };
            self.w(|w| w.write_metadata(&metadata))?;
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
        self.w(|w| w.flush())
    }

    /// Writes summary and index, then gives the file its final name.
    pub fn finish(mut self) -> Result<String> {
        if !self.session_metadata_written {
            let metadata = Metadata {
                name: "session".into(),
                metadata: BTreeMap::from([
                    ("participant".to_string(), self.participant.clone()),
                    (
                        "condition".to_string(),
                        "none (no coach command received)".to_string(),
                    ),
                    ("session".to_string(), self.session.clone()),
                ]),
            };
            self.w(|w| w.write_metadata(&metadata))?;
        }
        self.w(|w| w.finish())?;
        if self
            .channels
            .get(topics::SIM_STATE)
            .is_none_or(|c| c.messages == 0)
        {
            return self.discard_empty();
        }
        let partial = self.partial.display().to_string();
        let storage =
            |what: &str, e: std::io::Error| StorageError(format!("cannot {what} {partial}: {e}"));
        let writer = self.writer.take().expect("checked by w()");
        let file = writer
            .into_inner()
            .into_inner()
            .map_err(|e| storage("write", e.into_error()))?;
        file.sync_all().map_err(|e| storage("write", e))?;
        let bytes = file.metadata().map(|m| m.len()).unwrap_or(0);
        drop(file);
        // The partial file is a finished recording from here on: the supervisor, told so,
        // gives the rewrite time by its size, and publishes the partial if it cannot finish.
        zcoach_runtime::ready::announce_finishing("logger", bytes);
        fault_delay();
        let ordered = self.write_ordered()?;
        // Never over a file that took the final name meanwhile.
        zcoach_runtime::publish::publish(&ordered, &self.output).map_err(|e| {
            let _ = std::fs::remove_file(&ordered);
            StorageError(format!(
                "cannot give {} its final name {}: {e} (the complete recording stays as {})",
                ordered.display(),
                self.output.display(),
                self.partial.display()
            ))
        })?;
        std::fs::remove_file(&self.partial).map_err(|e| storage("remove", e))?;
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

/// Fault injection for the tests of a slow end (`tests/faults.rs`): with
/// `ZCOACH_FAULT_FINISH_DELAY_MS` set, the rewrite in order starts that much later, as a
/// large recording on a slow disk would. Unset (every real run), nothing happens.
fn fault_delay() {
    if let Some(ms) = std::env::var("ZCOACH_FAULT_FINISH_DELAY_MS")
        .ok()
        .and_then(|v| v.parse::<u64>().ok())
    {
        std::thread::sleep(std::time::Duration::from_millis(ms));
    }
}

impl Recorder {
    /// Whether no tick was written.
    fn is_empty(&self) -> bool {
        self.channels
            .get(topics::SIM_STATE)
            .is_none_or(|c| c.messages == 0)
    }

    /// After a failure: the file goes if no tick reached it (see [`Self::discard_empty`]),
    /// otherwise it stays as the `.partial` to recover.
    pub fn abandon_if_empty(mut self) {
        if self.is_empty() {
            std::mem::forget(self.writer.take());
            let _ = std::fs::remove_file(&self.partial);
        }
    }

    /// A session that never ran its first tick (a missing game pad, a bad mapping, a ready
    /// timeout) has nothing to analyse: its file (this logger's own, never published) goes,
    /// so the same command can be run again once the cause is fixed.
    fn discard_empty(mut self) -> Result<String> {
        drop(self.writer.take());
        std::fs::remove_file(&self.partial)
            .map_err(|e| StorageError(format!("cannot remove {}: {e}", self.partial.display())))?;
        Ok(format!(
            "no tick was recorded (the session never ran its first tick): no recording kept \
             at {}",
            self.output.display()
        ))
    }

    /// The finished partial file written again in the canonical order
    /// (`zcoach_recording::order`): the same messages make the same bytes, whatever the
    /// arrival timing. Written as `NAME.ordering` next to the partial file, which stays until
    /// the ordered file has its final name.
    fn write_ordered(&self) -> Result<PathBuf> {
        let mut ordered = self.output.as_os_str().to_owned();
        ordered.push(".ordering");
        let ordered = PathBuf::from(ordered);
        let fail = |what: String| {
            let _ = std::fs::remove_file(&ordered);
            StorageError(format!(
                "{what} (the complete recording stays as {})",
                self.partial.display()
            ))
        };
        let bytes = std::fs::read(&self.partial)
            .map_err(|e| StorageError(format!("cannot read {}: {e}", self.partial.display())))?;
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&ordered)
            .map_err(|e| {
                StorageError(format!(
                    "cannot create {}: {e} (the complete recording stays as {})",
                    ordered.display(),
                    self.partial.display()
                ))
            })?;
        let opts = zcoach_recording::order::OrderOptions {
            profile: "ros2",
            library: LIBRARY,
            chunk_size: CHUNK_SIZE,
            cut_ns: sim_time_ns(crate::FLUSH_TICKS, self.period),
            viz_period: Some(self.period),
        };
        let started = std::time::Instant::now();
        let (out, messages) = zcoach_recording::order::ordered(&bytes, &opts).map_err(|e| {
            fail(format!(
                "cannot put {} in order: {e:#}",
                self.partial.display()
            ))
        })?;
        let mut file = file;
        std::io::Write::write_all(&mut file, &out)
            .map_err(|e| fail(format!("cannot write {}: {e}", ordered.display())))?;
        file.sync_all()
            .map_err(|e| fail(format!("cannot write {}: {e}", ordered.display())))?;
        zcoach_runtime::elog!(
            "zcoach-logger: {messages} messages put in order in {:.0} ms ({} bytes)",
            started.elapsed().as_secs_f64() * 1e3,
            out.len()
        );
        Ok(ordered)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An empty directory of its own for one test.
    fn scratch(tag: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("zcoach-recorder-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn state(tick: u64) -> SimState {
        SimState {
            tick,
            ..bytemuck::Zeroable::zeroed()
        }
    }

    #[test]
    fn a_missing_tick_is_counted_and_written_as_a_system_event() {
        let dir = scratch("gap");
        let out = dir.join("gap.mcap");
        let mut rec = Recorder::create(&out, 0.05, true).unwrap();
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

    fn gaps_in(out: &Path) -> Vec<SystemEvent> {
        let bytes = std::fs::read(out).unwrap();
        mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| m.unwrap())
            .filter(|m| m.channel.topic == topics::SYSTEM_EVENT)
            .map(|m| cdr::decode(&m.data).unwrap())
            .collect()
    }

    #[test]
    fn a_session_whose_first_tick_is_missing_says_so() {
        let dir = scratch("0");
        let out = dir.join("first.mcap");
        let mut rec = Recorder::create(&out, 0.05, true).unwrap();
        for t in [1, 2, 3] {
            rec.write(&state(t)).unwrap();
        }
        assert_eq!(rec.gaps, 1, "tick 0 never came");
        rec.finish().unwrap();
        let gaps = gaps_in(&out);
        assert_eq!((gaps.len(), gaps[0].tick, gaps[0].value), (1, 0, 1));
        // A successor's file begins wherever the history does: no gap.
        let next = dir.join("next.mcap");
        let mut rec = Recorder::create(&next, 0.05, false).unwrap();
        rec.write(&state(500)).unwrap();
        assert_eq!(rec.gaps, 0);
        rec.finish().unwrap();
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Issue 21, item 6: a session that never ran its first tick leaves no file (it used to
    /// leave an empty "complete" one that the same command then refused to write over).
    #[test]
    fn a_session_that_never_ran_leaves_no_file() {
        let dir = scratch("empty");
        let out = dir.join("empty.mcap");
        let rec = Recorder::create(&out, 0.05, true).unwrap();
        let said = rec.finish().expect("an empty session ends cleanly");
        assert!(said.contains("no recording kept"), "{said}");
        assert!(!out.exists() && !dir.join("empty.mcap.partial").exists());
        Recorder::create(&out, 0.05, true).expect("the same file can be made again");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_leftover_partial_file_is_never_written_over() {
        let dir = scratch("p");
        let out = dir.join("cut.mcap");
        let partial = dir.join("cut.mcap.partial");
        std::fs::write(&partial, b"570 ticks of a killed session").unwrap();
        let err = Recorder::create(&out, 0.05, true).err().expect("refused");
        assert!(
            format!("{err:#}").contains("zcoach mcap recover"),
            "{err:#}"
        );
        assert_eq!(
            std::fs::read(&partial).unwrap(),
            b"570 ticks of a killed session"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_final_name_taken_by_a_directory_is_a_storage_error_and_the_partial_stays() {
        let dir = scratch("d");
        let out = dir.join("taken.mcap");
        let mut rec = Recorder::create(&out, 0.05, true).unwrap();
        rec.write(&state(0)).unwrap();
        std::fs::create_dir_all(&out).unwrap();
        let err = rec.finish().expect_err("the final name is a directory");
        assert!(err.downcast_ref::<StorageError>().is_some(), "{err:#}");
        assert!(format!("{err:#}").contains("stays as"), "{err:#}");
        assert!(dir.join("taken.mcap.partial").is_file());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn an_existing_recording_is_never_overwritten() {
        let dir = scratch("x");
        let out = dir.join("exists.mcap");
        std::fs::write(&out, b"keep me").unwrap();
        let err = Recorder::create(&out, 0.05, true).err().expect("refused");
        assert!(err.to_string().contains("refusing to overwrite"), "{err}");
        assert_eq!(std::fs::read(&out).unwrap(), b"keep me");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
