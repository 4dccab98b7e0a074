//! `zcoach export parquet --study DIR... --out OUT`: a study's corpus for SQL (issue 24).
//! What `zcoach study report` reads from each recording, as Hive-partitioned Parquet:
//!
//! - `trials/participant=P/STEM.parquet`: one row per measured trial (practice excluded), with
//!   the participant's condition and Table II's per-trial metrics;
//! - `stages/participant=P/STEM.parquet`: per stage, the trajectory consistency (mean pairwise
//!   DTW), for the stages of two or more trials;
//! - `participants/participant=P/STEM.parquet`: one row: the condition, the SkillSA choice, the
//!   truth at the choice (best skill, weakest channel) and eq. 3 recomputed offline;
//! - `corners/participant=P/trial=T/STEM.parquet`: `zcoach corners`'s rows.
//!
//! The values are the report's own (the same function measures them), so that the documented
//! queries in `queries/` give Table II's means and the skill-choice agreement equal to
//! `study report`'s (checked in CI by `scripts/check_study_sql.py`). Shards of a study are
//! checked as `study report` checks them.

use crate::metrics_cmd::{FileReport, PaperSkills, condition_parts, report};
use anyhow::Result;
use arrow::array::{ArrayRef, BooleanArray, RecordBatch, StringArray};
use arrow::datatypes::{DataType, Field, Schema};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use zcoach_schemas::codes::ChannelCode;
use zcoach_tables::parquet_export::{Derived, Exported, export_derived};

/// The resampling period before DTW (s), `study report`'s default.
const RESAMPLE: f64 = 1.0;

/// One measured trial.
#[derive(serde::Serialize)]
struct TrialOut<'a> {
    trial: u32,
    stage: u8,
    mode: &'a str,
    condition: &'a str,
    stage2: &'a str,
    stage4: &'a str,
    success: bool,
    progress: f64,
    lap_time: Option<f64>,
    expert_distance: Option<f64>,
    jerk: f64,
    lane_invasions: u32,
}

#[derive(serde::Serialize)]
struct StageOut<'a> {
    stage: u8,
    condition: &'a str,
    stage2: &'a str,
    stage4: &'a str,
    consistency: f64,
}

/// A channel code as its name; no channel (or none recorded) as null.
fn channel(code: Option<u8>) -> Option<&'static str> {
    code.and_then(ChannelCode::from_code).map(ChannelCode::name)
}

/// The participants table's one row, with a fixed schema (a column of nulls keeps its type,
/// so every participant's file has the same columns).
fn participant_table(r: &FileReport) -> Result<RecordBatch> {
    let (stage2, stage4) = condition_parts(&r.condition);
    let s = r.skill.as_ref();
    let columns: [(&str, Option<&str>); 12] = [
        ("file", Some(r.file.as_str())),
        ("condition", Some(r.condition.as_str())),
        ("stage2", Some(stage2)),
        ("stage4", Some(stage4)),
        ("chooser", s.map(|s| s.chooser)),
        ("chosen", channel(s.and_then(|s| s.chosen))),
        ("best", channel(s.map(|s| s.best))),
        ("weakest", channel(s.map(|s| s.weakest))),
        ("zpd", channel(s.and_then(|s| s.zpd))),
        ("zpd_ablation", channel(s.and_then(|s| s.ablation))),
        ("channel", channel(s.and_then(|s| s.channel))),
        (
            "channel_ablation",
            channel(s.and_then(|s| s.channel_ablation)),
        ),
    ];
    let mut fields: Vec<Field> = columns
        .iter()
        .map(|(n, _)| Field::new(*n, DataType::Utf8, true))
        .collect();
    let mut arrays: Vec<ArrayRef> = columns
        .iter()
        .map(|(_, v)| Arc::new(StringArray::from(vec![*v])) as ArrayRef)
        .collect();
    // Whether the recording has a simulated student's truth at the choice (a person's
    // has none): the skill agreement counts only these.
    fields.push(Field::new("has_truth", DataType::Boolean, false));
    arrays.push(Arc::new(BooleanArray::from(vec![s.is_some()])));
    Ok(RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays)?)
}

/// The study tables of one recording's report.
fn study_tables(r: &FileReport) -> Result<Vec<Derived>> {
    let (stage2, stage4) = condition_parts(&r.condition);
    let trials: Vec<TrialOut> = r
        .trials
        .iter()
        .map(|t| TrialOut {
            trial: t.trial,
            stage: t.stage,
            mode: &t.mode,
            condition: &r.condition,
            stage2,
            stage4,
            success: t.metrics.success,
            progress: t.metrics.progress,
            lap_time: t.metrics.lap_time,
            expert_distance: t.metrics.expert_distance,
            jerk: t.metrics.jerk,
            lane_invasions: t.metrics.lane_invasions,
        })
        .collect();
    let stages: Vec<StageOut> = r
        .consistency
        .iter()
        .map(|(stage, c)| StageOut {
            stage: *stage,
            condition: &r.condition,
            stage2,
            stage4,
            consistency: *c,
        })
        .collect();
    let mut out = vec![Derived {
        dataset: "participants".into(),
        trial: None,
        table: participant_table(r)?,
    }];
    if !trials.is_empty() {
        out.push(Derived {
            dataset: "trials".into(),
            trial: None,
            table: zcoach_tables::rows::batch_of(&trials)?,
        });
    }
    if !stages.is_empty() {
        out.push(Derived {
            dataset: "stages".into(),
            trial: None,
            table: zcoach_tables::rows::batch_of(&stages)?,
        });
    }
    Ok(out)
}

/// Exports the study in `paths` (directories or recordings) into `out`: per recording, all
/// of its tables or none (a recording that cannot be read is reported and the others go on).
pub fn export(
    paths: &[PathBuf],
    out: &Path,
    track: Option<&Path>,
) -> Result<crate::each_file::Processed<(String, Exported)>> {
    let list = crate::study::report::files(paths)?;
    crate::study::shard::check_whole(paths, &list)?;
    Ok(crate::each_file::each_file(&list, "exporting", |f| {
        let r = report(f, RESAMPLE, track, PaperSkills::Shipped, true)?;
        let mut derived = study_tables(&r)?;
        match super::corner_tables(f, track) {
            Ok(c) => derived.extend(c),
            Err(e) => eprintln!("{}: exported without corners: {e:#}", f.display()),
        }
        let stem = f
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "recording".into());
        let e = export_derived(&stem, &r.participant, out, derived)?;
        Ok((f.display().to_string(), e))
    }))
}
