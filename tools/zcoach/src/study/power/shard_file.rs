//! A shard's outcomes as a Parquet file (issue 24): one row per simulated participant with
//! its Table II changes, the truth at the skill choice and every chooser's choice, so that
//! `zcoach study power --merge` recomputes exactly what one run prints, and DuckDB, pandas or
//! Spark read the same rows. The file's key-value metadata `zcoach.power` says which power
//! study and which shard it is ([`ShardHeader`]).
//!
//! Written through a `.partial` name and a rename: a shard killed mid-write leaves no file
//! the merge would read.

use super::Outcome;
use crate::study::shard::write_atomically;
use anyhow::{Context, Result, anyhow, bail};
use arrow::array::{
    Array, ArrayRef, AsArray, BooleanArray, Float64Array, RecordBatch, StringArray, UInt32Array,
    UInt64Array,
};
use arrow::datatypes::{DataType, Field, Float64Type, Schema, UInt32Type, UInt64Type};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::file::metadata::KeyValue;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;
use zcoach_core::analysis::baseline::{STAGE1_MEASURES, TRUTH_MEASURES};
use zcoach_core::analysis::report::{METRICS, ParticipantChange};
use zcoach_core::control::Channel;
use zcoach_core::protocol::Stage2Mode;
use zcoach_core::session::{ESTIMATORS, Estimates};

/// The metadata key of a shard's header.
pub const METADATA_KEY: &str = "zcoach.power";
/// Version 2 added the baseline columns (`baseline_*`).
const FORMAT: &str = "zcoach-power-shard/2";

/// Every baseline measure a row may carry, in column order.
fn baseline_measures() -> impl Iterator<Item = &'static str> {
    TRUTH_MEASURES.into_iter().chain(STAGE1_MEASURES)
}

/// Which study and which shard a file holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardHeader {
    pub format: String,
    pub shard: usize,
    pub of: usize,
    /// Participants of the whole power study (all shards).
    pub items: usize,
    /// Everything the results depend on (study, models, seeds, sizes, circuit, skills).
    pub identity: serde_json::Value,
}

impl ShardHeader {
    pub fn new(
        shard: crate::study::shard::Shard,
        items: usize,
        identity: serde_json::Value,
    ) -> Self {
        Self {
            format: FORMAT.into(),
            shard: shard.index,
            of: shard.count,
            items,
            identity,
        }
    }
}

/// One participant of one study under one model: where it sits, and what it gave.
#[derive(Debug, Clone)]
pub struct Row {
    pub model: String,
    pub seed: u64,
    pub participant: u32,
    pub outcome: Outcome,
}

fn column_name(prefix: &str, name: &str) -> String {
    format!("{prefix}{}", name.replace([' ', '-'], "_"))
}

/// The rows as one Arrow table.
fn batch(rows: &[Row]) -> Result<RecordBatch> {
    let mut fields = Vec::new();
    let mut columns: Vec<ArrayRef> = Vec::new();
    let mut push = |name: String, dtype: DataType, nullable: bool, a: ArrayRef| {
        fields.push(Field::new(name, dtype, nullable));
        columns.push(a);
    };
    let text = |f: &dyn Fn(&Row) -> Option<String>| -> ArrayRef {
        Arc::new(rows.iter().map(f).collect::<StringArray>())
    };
    push(
        "model".into(),
        DataType::Utf8,
        false,
        text(&|r| Some(r.model.clone())),
    );
    push(
        "seed".into(),
        DataType::UInt64,
        false,
        Arc::new(rows.iter().map(|r| r.seed).collect::<UInt64Array>()),
    );
    push(
        "participant".into(),
        DataType::UInt32,
        false,
        Arc::new(rows.iter().map(|r| r.participant).collect::<UInt32Array>()),
    );
    push(
        "condition".into(),
        DataType::Utf8,
        false,
        text(&|r| Some(r.outcome.change.condition.clone())),
    );
    for m in METRICS {
        let values: Float64Array = rows
            .iter()
            .map(|r| r.outcome.change.change.get(m).copied())
            .collect();
        push(
            column_name("change_", m),
            DataType::Float64,
            true,
            Arc::new(values),
        );
    }
    for m in baseline_measures() {
        let values: Float64Array = rows
            .iter()
            .map(|r| r.outcome.baseline.get(m).copied())
            .collect();
        push(
            column_name("baseline_", m),
            DataType::Float64,
            true,
            Arc::new(values),
        );
    }
    fn est(r: &Row) -> Option<&(Stage2Mode, Estimates)> {
        r.outcome.estimates.as_ref()
    }
    push(
        "stage2".into(),
        DataType::Utf8,
        true,
        text(&|r| est(r).map(|(m, _)| m.name().to_string())),
    );
    push(
        "truth_weakest".into(),
        DataType::Utf8,
        true,
        text(&|r| est(r).map(|(_, e)| e.weakest.name().to_string())),
    );
    push(
        "truth_best".into(),
        DataType::Utf8,
        true,
        text(&|r| {
            est(r)
                .and_then(|(_, e)| e.best)
                .map(|c| c.name().to_string())
        }),
    );
    for name in ESTIMATORS {
        let chosen = |r: &Row| {
            let (_, e) = est(r)?;
            let (_, c) = e.choices.iter().find(|(n, _)| *n == name)?;
            c.map(|c| c.name().to_string())
        };
        push(
            column_name("choice_", name),
            DataType::Utf8,
            true,
            text(&chosen),
        );
    }
    for (name, pick) in [("coach_chose_best", 0), ("coach_chose_weakest", 1)] {
        let values: BooleanArray = rows
            .iter()
            .map(|r| r.outcome.agreed.map(|a| if pick == 0 { a.0 } else { a.1 }))
            .collect();
        push(name.into(), DataType::Boolean, true, Arc::new(values));
    }
    Ok(RecordBatch::try_new(
        Arc::new(Schema::new(fields)),
        columns,
    )?)
}

/// Writes a shard's rows with its header to `path` (atomically).
pub fn write(path: &Path, header: &ShardHeader, rows: &[Row]) -> Result<()> {
    let table = batch(rows)?;
    let mut bytes = Vec::new();
    let mut w = ArrowWriter::try_new(&mut bytes, table.schema(), None)?;
    w.write(&table)?;
    w.append_key_value_metadata(KeyValue::new(
        METADATA_KEY.to_string(),
        serde_json::to_string(header)?,
    ));
    w.close()?;
    write_atomically(path, &bytes)
}

/// A shard file's header and rows.
pub fn read(path: &Path) -> Result<(ShardHeader, Vec<Row>)> {
    let open = || -> Result<_> {
        let f = std::fs::File::open(path)?;
        Ok(ParquetRecordBatchReaderBuilder::try_new(f)?)
    };
    let builder = open().with_context(|| format!("{}: not a Parquet file", path.display()))?;
    let header: ShardHeader = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .and_then(|kv| kv.iter().find(|k| k.key == METADATA_KEY))
        .and_then(|k| k.value.as_deref())
        .ok_or_else(|| anyhow!("{}: no {METADATA_KEY} header", path.display()))
        .and_then(|v| Ok(serde_json::from_str(v)?))
        .with_context(|| format!("{}: not a power study shard", path.display()))?;
    if header.format != FORMAT {
        bail!(
            "{}: format {:?}, expected {FORMAT}",
            path.display(),
            header.format
        );
    }
    let mut rows = Vec::new();
    for b in builder.build()? {
        let b = b.with_context(|| format!("cannot read {}", path.display()))?;
        rows.extend(rows_of(&b).with_context(|| format!("{}", path.display()))?);
    }
    Ok((header, rows))
}

/// A table's columns by name, typed, with an error naming the one that is not there.
struct Columns<'a>(&'a RecordBatch);

impl<'a> Columns<'a> {
    fn get(&self, name: &str) -> Result<&'a ArrayRef> {
        self.0
            .column_by_name(name)
            .ok_or_else(|| anyhow!("no column {name}"))
    }
    fn text(&self, name: &str) -> Result<&'a StringArray> {
        self.get(name)?
            .as_string_opt::<i32>()
            .ok_or_else(|| anyhow!("column {name} is not text"))
    }
    fn f64(&self, name: &str) -> Result<&'a Float64Array> {
        self.get(name)?
            .as_primitive_opt::<Float64Type>()
            .ok_or_else(|| anyhow!("column {name} is not Float64"))
    }
    fn flag(&self, name: &str) -> Result<&'a BooleanArray> {
        self.get(name)?
            .as_boolean_opt()
            .ok_or_else(|| anyhow!("column {name} is not Boolean"))
    }
}

fn opt_text(a: &StringArray, i: usize) -> Option<&str> {
    a.is_valid(i).then(|| a.value(i))
}

fn channel(s: Option<&str>, column: &str) -> Result<Option<Channel>> {
    s.map(|s| {
        s.parse::<Channel>()
            .map_err(|_| anyhow!("column {column}: {s:?} is not a channel"))
    })
    .transpose()
}

fn rows_of(b: &RecordBatch) -> Result<Vec<Row>> {
    let c = Columns(b);
    let model = c.text("model")?;
    let seed = c
        .get("seed")?
        .as_primitive_opt::<UInt64Type>()
        .ok_or_else(|| anyhow!("column seed is not UInt64"))?;
    let participant = c
        .get("participant")?
        .as_primitive_opt::<UInt32Type>()
        .ok_or_else(|| anyhow!("column participant is not UInt32"))?;
    let condition = c.text("condition")?;
    let metrics = METRICS
        .iter()
        .map(|m| Ok((*m, c.f64(&column_name("change_", m))?)))
        .collect::<Result<Vec<_>>>()?;
    let baseline = baseline_measures()
        .map(|m| Ok((m, c.f64(&column_name("baseline_", m))?)))
        .collect::<Result<Vec<_>>>()?;
    let stage2 = c.text("stage2")?;
    let weakest = c.text("truth_weakest")?;
    let best = c.text("truth_best")?;
    let choices = ESTIMATORS
        .iter()
        .map(|n| {
            let name = column_name("choice_", n);
            Ok((*n, c.text(&name)?, name))
        })
        .collect::<Result<Vec<_>>>()?;
    let (chose_best, chose_weakest) = (c.flag("coach_chose_best")?, c.flag("coach_chose_weakest")?);
    let mut out = Vec::with_capacity(b.num_rows());
    for i in 0..b.num_rows() {
        let change: BTreeMap<&'static str, f64> = metrics
            .iter()
            .filter(|(_, a)| a.is_valid(i))
            .map(|(m, a)| (*m, a.value(i)))
            .collect();
        let estimates = match opt_text(stage2, i) {
            None => None,
            Some(s) => {
                let Some(mode) = [Stage2Mode::StrongSa, Stage2Mode::WeakSa]
                    .into_iter()
                    .find(|m| m.name() == s)
                else {
                    bail!("row {i}: stage2 {s:?} is not strong-sa or weak-sa");
                };
                let weakest = channel(opt_text(weakest, i), "truth_weakest")?
                    .ok_or_else(|| anyhow!("row {i}: stage2 without truth_weakest"))?;
                let choices = choices
                    .iter()
                    .map(|(n, a, col)| Ok((*n, channel(opt_text(a, i), col)?)))
                    .collect::<Result<Vec<_>>>()?;
                Some((
                    mode,
                    Estimates {
                        weakest,
                        best: channel(opt_text(best, i), "truth_best")?,
                        choices,
                    },
                ))
            }
        };
        let agreed = match (chose_best.is_valid(i), chose_weakest.is_valid(i)) {
            (true, true) => Some((chose_best.value(i), chose_weakest.value(i))),
            (false, false) => None,
            _ => bail!("row {i}: coach_chose_best and coach_chose_weakest not both set"),
        };
        out.push(Row {
            model: model.value(i).to_string(),
            seed: seed.value(i),
            participant: participant.value(i),
            outcome: Outcome {
                change: ParticipantChange {
                    condition: condition.value(i).to_string(),
                    change,
                },
                estimates,
                agreed,
                baseline: baseline
                    .iter()
                    .filter(|(_, a)| a.is_valid(i))
                    .map(|(m, a)| (*m, a.value(i)))
                    .collect(),
            },
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(i: u32, estimates: bool) -> Row {
        let mut change = BTreeMap::new();
        change.insert("lap time", -1.25 + f64::from(i) * 1e-13);
        change.insert("consistency", 0.1);
        Row {
            model: "proximal".into(),
            seed: 2300 + u64::from(i),
            participant: i,
            outcome: Outcome {
                change: ParticipantChange {
                    condition: "StrongSA-SkillSA".into(),
                    change,
                },
                estimates: estimates.then(|| {
                    (
                        Stage2Mode::WeakSa,
                        Estimates {
                            weakest: Channel::Brake,
                            best: None,
                            choices: ESTIMATORS
                                .iter()
                                .map(|n| (*n, (*n != "oracle").then_some(Channel::Throttle)))
                                .collect(),
                        },
                    )
                }),
                agreed: estimates.then_some((false, true)),
                baseline: BTreeMap::from([
                    ("steering proficiency", 0.25),
                    ("stage-1 lap time", 150.5),
                ]),
            },
        }
    }

    #[test]
    fn rows_come_back_as_written_with_their_header() {
        let dir = std::env::temp_dir().join(format!("zcoach-shard-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("power-shard-1-of-2.parquet");
        let header = ShardHeader::new("1/2".parse().unwrap(), 4, serde_json::json!({"seed": 2300}));
        let rows = [row(1, true), row(3, false)];
        write(&path, &header, &rows).unwrap();
        let (h, back) = read(&path).unwrap();
        assert_eq!(h, header);
        assert_eq!(back.len(), 2);
        for (a, b) in rows.iter().zip(&back) {
            assert_eq!(
                (&a.model, a.seed, a.participant),
                (&b.model, b.seed, b.participant)
            );
            assert_eq!(a.outcome.change, b.outcome.change);
            assert_eq!(a.outcome.estimates, b.outcome.estimates);
            assert_eq!(a.outcome.agreed, b.outcome.agreed);
            assert_eq!(a.outcome.baseline, b.outcome.baseline);
        }
        // A file without the header is refused, naming it.
        std::fs::write(&path, b"not parquet").unwrap();
        let e = read(&path).unwrap_err();
        assert!(
            format!("{e:#}").contains("power-shard-1-of-2.parquet"),
            "{e:#}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
