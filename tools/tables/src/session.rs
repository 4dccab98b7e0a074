//! A whole recording as one table per topic, the per-tick topics joined on tick, and the
//! session cut into its trials by the coach's events.

use crate::reader::TableReader;
use anyhow::{Context, Result, bail};
use arrow::array::{Array, AsArray, RecordBatch, UInt32Array};
use arrow::compute::{concat_batches, filter_record_batch, take};
use arrow::datatypes::{Field, Schema, UInt64Type};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;
use std::sync::Arc;
use zcoach_schemas::topics;

/// Every topic of a recording as one table.
pub struct Tables {
    pub tables: BTreeMap<String, RecordBatch>,
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    pub attachments: BTreeMap<String, Vec<u8>>,
}

impl Tables {
    /// Reads a recording (streamed, then each topic's batches concatenated).
    pub fn read(path: &Path) -> Result<Self> {
        let mut reader = TableReader::open(path)?;
        let mut parts: BTreeMap<String, Vec<RecordBatch>> = BTreeMap::new();
        for b in reader.by_ref() {
            let b = b?;
            parts.entry(b.topic).or_default().push(b.batch);
        }
        let mut tables = BTreeMap::new();
        for (topic, schema) in reader.schemas() {
            let batches = parts.remove(topic).unwrap_or_default();
            tables.insert(topic.to_string(), concat_batches(schema, &batches)?);
        }
        Ok(Tables {
            tables,
            metadata: reader.metadata().clone(),
            attachments: reader.attachments().clone(),
        })
    }

    pub fn get(&self, topic: &str) -> Result<&RecordBatch> {
        self.tables
            .get(topic)
            .with_context(|| format!("the recording has no {topic} messages"))
    }

    /// The participant the session metadata names.
    pub fn participant(&self) -> Option<&str> {
        self.metadata
            .get("session")
            .and_then(|m| m.get("participant"))
            .map(String::as_str)
    }

    /// The four per-tick topics joined on tick ([`join_on_tick`]).
    pub fn ticks(&self) -> Result<RecordBatch> {
        let parts: Vec<(&str, &RecordBatch)> = topics::PER_TICK
            .iter()
            .filter_map(|t| self.tables.get(*t).map(|b| (*t, b)))
            .collect();
        join_on_tick(&parts)
    }

    /// The trials the coach started and ended ([`trial_spans`]).
    pub fn trials(&self) -> Result<Vec<TrialSpan>> {
        trial_spans(self.get(topics::COACH_EVENT)?)
    }
}

/// The prefix of a topic's columns in the joined table: none for `sim/state`, the topic's
/// last part otherwise (`student_steer`, `agent_steer`, `applied_steer`).
pub fn join_prefix(topic: &str) -> String {
    if topic == topics::SIM_STATE {
        String::new()
    } else {
        format!("{}_", topic.rsplit('/').next().unwrap_or(topic))
    }
}

/// Joins tables on their `tick` column: one row per row of the first table (left join), the
/// others' columns prefixed by [`join_prefix`] (their own `tick`, `trial` and log time left
/// out), null where a table has no row for the tick.
pub fn join_on_tick(parts: &[(&str, &RecordBatch)]) -> Result<RecordBatch> {
    let Some(((_, base), others)) = parts.split_first() else {
        bail!("nothing to join");
    };
    let ticks = tick_column(base)?;
    let mut fields: Vec<Arc<Field>> = base.schema().fields().iter().cloned().collect();
    let mut columns = base.columns().to_vec();
    for (topic, table) in others {
        let theirs = tick_column(table)?;
        let rows: HashMap<u64, u32> = theirs
            .iter()
            .enumerate()
            .map(|(i, t)| (*t, i as u32))
            .collect();
        let index = UInt32Array::from_iter(ticks.iter().map(|t| rows.get(t).copied()));
        let prefix = join_prefix(topic);
        for (f, c) in table.schema().fields().iter().zip(table.columns()) {
            if matches!(
                f.name().as_str(),
                "tick" | "trial" | crate::layout::LOG_TIME
            ) {
                continue;
            }
            fields.push(Arc::new(Field::new(
                format!("{prefix}{}", f.name()),
                f.data_type().clone(),
                true,
            )));
            columns.push(take(c.as_ref(), &index, None)?);
        }
    }
    Ok(RecordBatch::try_new(
        Arc::new(Schema::new(fields)),
        columns,
    )?)
}

fn tick_column(b: &RecordBatch) -> Result<Vec<u64>> {
    let c = b
        .column_by_name("tick")
        .context("a table without a tick column cannot be joined on tick")?;
    let c = c
        .as_primitive_opt::<UInt64Type>()
        .context("the tick column is not uint64")?;
    Ok(c.values().to_vec())
}

/// One trial of a session: from its `trial-start` event's tick to its `trial-end` event's (or
/// to the end of the recording when the session stopped during the trial).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TrialSpan {
    pub trial: u32,
    pub first_tick: u64,
    pub last_tick: Option<u64>,
}

/// The trials in `coach/event`, in order. A trial the experimenter redid started twice: its
/// last start is the attempt that counts, and replaces the earlier span.
pub fn trial_spans(coach_events: &RecordBatch) -> Result<Vec<TrialSpan>> {
    let col = |name: &str| {
        coach_events
            .column_by_name(name)
            .with_context(|| format!("coach/event has no {name} column"))
    };
    let kind = col("kind_name")?.as_string::<i32>().clone();
    let tick = col("tick")?
        .as_primitive_opt::<UInt64Type>()
        .context("coach/event tick is not uint64")?
        .clone();
    let trial = col("trial")?
        .as_primitive_opt::<arrow::datatypes::UInt32Type>()
        .context("coach/event trial is not uint32")?
        .clone();
    let mut spans: Vec<TrialSpan> = Vec::new();
    for i in 0..coach_events.num_rows() {
        match kind.is_valid(i).then(|| kind.value(i)) {
            Some("trial-start") => {
                spans.retain(|s| s.trial != trial.value(i));
                spans.push(TrialSpan {
                    trial: trial.value(i),
                    first_tick: tick.value(i),
                    last_tick: None,
                })
            }
            Some("trial-end") => {
                if let Some(s) = spans.iter_mut().rev().find(|s| s.trial == trial.value(i)) {
                    s.last_tick = Some(tick.value(i));
                }
            }
            _ => {}
        }
    }
    Ok(spans)
}

/// The rows of `table` (with a `tick` column) inside a trial.
pub fn rows_of_trial(table: &RecordBatch, span: &TrialSpan) -> Result<RecordBatch> {
    let ticks = tick_column(table)?;
    let keep = arrow::array::BooleanArray::from_iter(
        ticks
            .iter()
            .map(|&t| Some(t >= span.first_tick && span.last_tick.is_none_or(|l| t <= l))),
    );
    Ok(filter_record_batch(table, &keep)?)
}
