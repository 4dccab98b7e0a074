//! `zcoach corners FILE... [--trial N] [--json|--csv]`: where each trial lost time against the
//! expert, corner by corner, and doing what (core's `corners`). The expert's reference lap and
//! the corners are rebuilt from the recording's world (its track and study seed); a trial is
//! read by lap distance from its first run that finished a lap, or its furthest run. A lap not
//! finished is compared on the corners it drove to their end.

mod rows;
mod table;

use anyhow::{Result, bail};
use clap::Args;
use serde::Serialize;
use std::path::{Path, PathBuf};
use zcoach_core::corners::{CornerMap, FinderParams, LapComparison, advice};
use zcoach_recording::Recording;
use zcoach_recording::trials::TrialLog;

pub use rows::of_file as rows_of_file;

#[derive(Args)]
pub struct CornersArgs {
    /// Session recordings (.mcap) to read (all on one circuit).
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Only this trial (numbered from 1, as the session summary prints them).
    #[arg(long)]
    trial: Option<u32>,
    /// Track to use instead of the one the recording names (for a path that moved).
    #[arg(long)]
    track: Option<PathBuf>,
    #[command(flatten)]
    format: crate::output::Format,
}

/// One trial against the expert.
#[derive(Serialize)]
pub struct TrialCorners {
    /// 0-based, as in every JSON and CSV of Z-COACH (the table prints it from 1).
    pub trial: u32,
    pub stage: u8,
    pub mode: String,
    pub practice: bool,
    /// The run read (practice trials restart at the line).
    pub run: u32,
    pub completed: bool,
    /// Lap distance covered (m).
    pub covered: f64,
    #[serde(flatten)]
    pub comparison: LapComparison,
    /// The sections' time deltas summed (s): on a finished lap, the lap delta.
    pub sum_of_sections: f64,
    /// The corners where most time was lost, in a coach's words.
    pub worst: Vec<String>,
}

/// One recording's corners.
#[derive(Serialize)]
pub struct FileCorners {
    pub file: String,
    pub participant: String,
    pub condition: String,
    pub track: String,
    pub expert_lap_time: Option<f64>,
    pub corners: CornerMap,
    pub trials: Vec<TrialCorners>,
}

/// The corners of one recording, every trial (or the one asked for).
pub fn file_corners(
    file: &Path,
    track: Option<&Path>,
    only: Option<u32>,
    same_track: &mut crate::recording::SameTrack,
) -> Result<FileCorners> {
    let rec = Recording::read(file)?;
    let world = crate::recording::world(&rec, file, track)?;
    same_track.check(file, &world.track)?;
    let expert = world.reference_lap()?;
    let log =
        TrialLog::of(&rec.commands, &rec.coach_events, &rec.sim_events).with_redone(&rec.redone);
    let params = FinderParams::default();
    let laps = zcoach_recording::laps::trial_laps(&rec, world.period, world.track.length());
    if let Some(n) = only
        && !laps.iter().any(|l| l.trial + 1 == n)
    {
        bail!(
            "{}: no trial {n} (the recording has trials 1 to {})",
            file.display(),
            laps.iter().map(|l| l.trial + 1).max().unwrap_or(0)
        );
    }
    let trials = laps
        .into_iter()
        .filter(|l| only.is_none_or(|n| l.trial + 1 == n))
        .map(|l| {
            let t = log.trials.get(&l.trial).cloned().unwrap_or_default();
            let comparison = LapComparison::of(&l.trace, expert, &world.corners, &params);
            TrialCorners {
                trial: l.trial,
                stage: t.stage,
                mode: if t.mode.is_empty() {
                    "unknown".into()
                } else {
                    t.mode
                },
                practice: t.practice,
                run: l.run,
                completed: l.trace.completed(),
                covered: l.trace.covered(),
                sum_of_sections: comparison.sum_of_sections(),
                worst: comparison
                    .worst(3)
                    .into_iter()
                    .map(advice::sentence)
                    .collect(),
                comparison,
            }
        })
        .collect();
    Ok(FileCorners {
        file: file.display().to_string(),
        participant: rec
            .meta("session", "participant")
            .unwrap_or("unknown")
            .into(),
        condition: rec.meta("session", "condition").unwrap_or("unknown").into(),
        track: world.track.id().to_string(),
        expert_lap_time: expert.lap_time(),
        corners: world.corners.clone(),
        trials,
    })
}

pub fn run(args: CornersArgs) -> Result<()> {
    if args.trial == Some(0) {
        bail!("--trial counts from 1, as the session summary prints trials");
    }
    let mut same_track = crate::recording::SameTrack::default();
    let processed = crate::each_file::each_file(&args.files, "reading", |f| {
        file_corners(f, args.track.as_deref(), args.trial, &mut same_track)
    });
    let done = &processed.done;
    if args.format.json {
        println!("{}", serde_json::to_string_pretty(done)?);
    } else if args.format.csv {
        crate::output::write_csv(done.iter().flat_map(rows::of_file))?;
    } else {
        for f in done {
            table::print(f);
        }
    }
    processed.outcome("read")
}
