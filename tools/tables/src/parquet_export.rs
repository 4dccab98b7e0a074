//! Recordings written as Parquet datasets for pandas, polars, DuckDB or DataFusion: one
//! dataset directory per table, Hive-partitioned by participant and trial,
//!
//! ```text
//! OUT/sim_state/participant=P-05/trial=3/P-05-sample.parquet
//! OUT/ticks/participant=P-05/trial=3/P-05-sample.parquet      (the per-tick topics joined)
//! OUT/system_event/participant=P-05/P-05-sample.parquet       (topics without a trial)
//! ```
//!
//! The file is named after the recording, so several sessions share a dataset. The partition
//! columns live in the paths only (readers add them back; a column in both places confuses
//! some readers). Written streaming, a trial at a time; every file is written under a
//! `.partial` name and renamed only when the whole recording has been read, so a recording
//! that turns out corrupt leaves nothing behind.

use crate::reader::{TableReader, TopicBatch};
use crate::session::join_on_tick;
use anyhow::{Context, Result};
use arrow::array::RecordBatch;
use arrow::compute::concat_batches;
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::properties::WriterProperties;
use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use zcoach_schemas::topics;

/// The dataset directory name of a topic (`sim/state` -> `sim_state`).
pub fn dataset_name(topic: &str) -> String {
    topic.replace('/', "_")
}

/// The joined per-tick dataset.
pub const TICKS: &str = "ticks";

/// What an export wrote.
#[derive(Debug, Default)]
pub struct Exported {
    pub files: Vec<PathBuf>,
    pub rows: usize,
    pub bytes_read: u64,
}

/// A table an analysis derived from the recording, written with the recording's topics (and
/// removed with them when the export fails): `dataset/participant=P/[trial=T/]STEM.parquet`.
pub struct Derived {
    pub dataset: String,
    pub trial: Option<u32>,
    pub table: RecordBatch,
}

/// Exports one recording into `out`.
pub fn export(recording: &Path, out: &Path) -> Result<Exported> {
    export_with(recording, out, Vec::new())
}

/// Exports one recording into `out`, with tables derived from it.
pub fn export_with(recording: &Path, out: &Path, derived: Vec<Derived>) -> Result<Exported> {
    let stem = recording
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "recording".into());
    let mut job = Job::new(out, stem);
    let result = job.run(recording).and_then(|bytes| {
        let participant = job.participant.clone();
        for d in &derived {
            job.write(&d.dataset, &participant, d.trial, &d.table)?;
        }
        Ok(bytes)
    });
    job.finish(result)
}

/// Writes only tables derived from a recording (no topics), as [`export_with`] writes them:
/// `dataset/participant=P/[trial=T/]STEM.parquet`, all or nothing. `participant` names a
/// folder, so it must be an id (letters, digits, '-', '_').
pub fn export_derived(
    stem: &str,
    participant: &str,
    out: &Path,
    derived: Vec<Derived>,
) -> Result<Exported> {
    zcoach_schemas::text::pack::<{ zcoach_schemas::text::PARTICIPANT_LEN }>(participant)
        .map_err(|e| anyhow::anyhow!("participant id {participant:?}: {e}"))?;
    let mut job = Job::new(out, stem.to_string());
    let result = derived
        .iter()
        .try_for_each(|d| job.write(&d.dataset, participant, d.trial, &d.table))
        .map(|()| 0);
    job.finish(result)
}

struct Job {
    out: PathBuf,
    stem: String,
    /// Files written so far, still under their `.partial` names.
    partial: Vec<PathBuf>,
    /// Directories this export created, in the order it created them.
    created_dirs: Vec<PathBuf>,
    rows: usize,
    /// The recording's participant, once read.
    participant: String,
    /// Per topic: the trial being gathered and its batches.
    pending: BTreeMap<String, (Option<u32>, Vec<RecordBatch>)>,
    /// Per trial: the finished per-tick topics' tables, joined once all four are there.
    per_tick: BTreeMap<u32, BTreeMap<String, RecordBatch>>,
}

impl Job {
    fn new(out: &Path, stem: String) -> Self {
        Job {
            out: out.to_path_buf(),
            stem,
            partial: Vec::new(),
            created_dirs: Vec::new(),
            rows: 0,
            participant: String::new(),
            pending: BTreeMap::new(),
            per_tick: BTreeMap::new(),
        }
    }

    /// Ends the export: on success every file takes its final name; on failure every file
    /// and every folder this export made goes, and nothing that was there before.
    fn finish(self, result: Result<u64>) -> Result<Exported> {
        match result {
            Ok(bytes_read) => {
                let mut files = Vec::new();
                for p in &self.partial {
                    let done = p.with_extension("");
                    std::fs::rename(p, &done)
                        .with_context(|| format!("cannot rename {}", p.display()))?;
                    files.push(done);
                }
                Ok(Exported {
                    files,
                    rows: self.rows,
                    bytes_read,
                })
            }
            Err(e) => {
                for p in &self.partial {
                    let _ = std::fs::remove_file(p);
                }
                // Deepest first; `remove_dir` removes only empty ones.
                for d in self.created_dirs.iter().rev() {
                    let _ = std::fs::remove_dir(d);
                }
                Err(e)
            }
        }
    }

    fn run(&mut self, recording: &Path) -> Result<u64> {
        let mut reader = TableReader::open(recording)?;
        while let Some(b) = reader.next() {
            let b = b?;
            let participant = participant(reader.metadata())?;
            self.take(b, &participant)?;
        }
        let participant = participant(reader.metadata())?;
        self.participant = participant.clone();
        let topics: Vec<String> = self.pending.keys().cloned().collect();
        for t in topics {
            self.finish_topic(&t, &participant)?;
        }
        let trials: Vec<u32> = self.per_tick.keys().copied().collect();
        for trial in trials {
            self.write_ticks(trial, &participant)?;
        }
        Ok(reader.bytes_read())
    }

    /// Gathers a batch; a batch of a new trial first writes the topic's previous one.
    fn take(&mut self, b: TopicBatch, participant: &str) -> Result<()> {
        if let Some((trial, _)) = self.pending.get(&b.topic)
            && *trial != b.trial
        {
            self.finish_topic(&b.topic, participant)?;
        }
        let entry = self
            .pending
            .entry(b.topic.clone())
            .or_insert_with(|| (b.trial, Vec::new()));
        entry.1.push(b.batch);
        Ok(())
    }

    fn finish_topic(&mut self, topic: &str, participant: &str) -> Result<()> {
        let Some((trial, batches)) = self.pending.remove(topic) else {
            return Ok(());
        };
        let Some(first) = batches.first() else {
            return Ok(());
        };
        let table = concat_batches(&first.schema(), &batches)?;
        self.write(&dataset_name(topic), participant, trial, &table)?;
        if let Some(trial) = trial
            && topics::PER_TICK.contains(&topic)
        {
            let parts = self.per_tick.entry(trial).or_default();
            parts.insert(topic.to_string(), table);
            if parts.len() == topics::PER_TICK.len() {
                self.write_ticks(trial, participant)?;
            }
        }
        Ok(())
    }

    fn write_ticks(&mut self, trial: u32, participant: &str) -> Result<()> {
        let Some(parts) = self.per_tick.remove(&trial) else {
            return Ok(());
        };
        let ordered: Vec<(&str, &RecordBatch)> = topics::PER_TICK
            .iter()
            .filter_map(|t| parts.get(*t).map(|b| (*t, b)))
            .collect();
        if ordered.first().map(|(t, _)| *t) != Some(topics::SIM_STATE) {
            return Ok(());
        }
        let joined = join_on_tick(&ordered)?;
        self.write(TICKS, participant, Some(trial), &joined)
    }

    fn write(
        &mut self,
        dataset: &str,
        participant: &str,
        trial: Option<u32>,
        table: &RecordBatch,
    ) -> Result<()> {
        let mut dir = self
            .out
            .join(dataset)
            .join(format!("participant={participant}"));
        let mut table = table.clone();
        if let Some(t) = trial {
            dir = dir.join(format!("trial={t}"));
            if let Ok(i) = table.schema().index_of("trial") {
                table.remove_column(i);
            }
        }
        let missing: Vec<PathBuf> = dir
            .ancestors()
            .take_while(|d| !d.as_os_str().is_empty() && !d.exists())
            .map(Path::to_path_buf)
            .collect();
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
        self.created_dirs.extend(missing.into_iter().rev());
        let path = dir.join(format!("{}.parquet.partial", self.stem));
        if self.partial.contains(&path) {
            // A trial's messages that come again after the trial was written: a chunk the
            // file holds twice (its messages out of order), not a file of someone else's.
            anyhow::bail!(
                "{dataset} of {} comes twice in the recording (a duplicated or out-of-order \
                 chunk?): zcoach mcap recover writes it afresh in order",
                trial.map_or_else(|| "the session".to_string(), |t| format!("trial {t}"))
            );
        }
        if path.with_extension("").exists() {
            anyhow::bail!(
                "{} exists already (export into an empty directory, or remove it)",
                path.with_extension("").display()
            );
        }
        let file = File::options()
            .write(true)
            .create_new(true)
            .open(&path)
            .with_context(|| format!("cannot create {}", path.display()))?;
        self.partial.push(path.clone());
        let props = WriterProperties::builder()
            .set_compression(Compression::ZSTD(ZstdLevel::default()))
            .build();
        let mut writer = ArrowWriter::try_new(file, table.schema(), Some(props))?;
        writer.write(&table)?;
        writer
            .close()
            .with_context(|| format!("writing {}", path.display()))?;
        self.rows += table.num_rows();
        Ok(())
    }
}

/// The participant id of the recording's metadata: it names a folder, so it must be an id
/// (letters, digits, '-', '_'), never a path.
fn participant(metadata: &BTreeMap<String, BTreeMap<String, String>>) -> Result<String> {
    let id = metadata
        .get("session")
        .and_then(|m| m.get("participant"))
        .cloned()
        .unwrap_or_else(|| "unknown".into());
    zcoach_schemas::text::pack::<{ zcoach_schemas::text::PARTICIPANT_LEN }>(&id)
        .map_err(|e| anyhow::anyhow!("the recording's participant id: {e}"))?;
    Ok(id)
}
