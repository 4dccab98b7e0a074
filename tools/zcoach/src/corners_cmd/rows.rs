//! One flat row per trial and corner: the CSV of `zcoach corners --csv` and the `corners`
//! Parquet dataset of `zcoach export parquet`, so that a study's corners are one query away.
//! Stations are lap distances (m), speeds km/h, times s; a `_vs_expert` is the trial's value
//! minus the expert's (braking and pick-up: negative is earlier; line: positive is wide).

use super::{FileCorners, TrialCorners};
use serde::Serialize;
use zcoach_core::corners::{CornerComparison, advice};

const KMH: f64 = 3.6;

#[derive(Debug, Clone, Serialize)]
pub struct CornerRow {
    pub file: String,
    pub participant: String,
    pub condition: String,
    /// 0-based.
    pub trial: u32,
    pub stage: u8,
    pub mode: String,
    pub corner: String,
    pub turn: String,
    pub start_m: f64,
    pub end_m: f64,
    pub braking_point_m: Option<f64>,
    pub braking_vs_expert_m: Option<f64>,
    pub peak_brake: f64,
    pub expert_peak_brake: f64,
    pub entry_kmh: f64,
    pub entry_vs_expert_kmh: f64,
    pub min_kmh: f64,
    pub min_vs_expert_kmh: f64,
    pub min_at_vs_expert_m: f64,
    pub pickup_vs_expert_m: Option<f64>,
    pub to_full_throttle_s: Option<f64>,
    pub expert_to_full_throttle_s: Option<f64>,
    pub exit_kmh: f64,
    pub exit_vs_expert_kmh: f64,
    pub line_turn_in_m: f64,
    pub line_apex_m: f64,
    pub line_exit_m: f64,
    pub time_lost_s: f64,
    /// The coach's sentence for the corner.
    pub advice: String,
}

impl CornerRow {
    pub fn of(f: &FileCorners, t: &TrialCorners, c: &CornerComparison) -> Self {
        let (d, e) = (&c.driver, &c.expert);
        let line = c.line_vs_expert();
        Self {
            file: f.file.clone(),
            participant: f.participant.clone(),
            condition: f.condition.clone(),
            trial: t.trial,
            stage: t.stage,
            mode: t.mode.clone(),
            corner: c.corner.name(),
            turn: c.corner.turn.name().into(),
            start_m: c.corner.start,
            end_m: c.corner.end,
            braking_point_m: d.braking_point,
            braking_vs_expert_m: c.braking_vs_expert(),
            peak_brake: d.peak_brake,
            expert_peak_brake: e.peak_brake,
            entry_kmh: d.entry_speed * KMH,
            entry_vs_expert_kmh: (d.entry_speed - e.entry_speed) * KMH,
            min_kmh: d.min_speed * KMH,
            min_vs_expert_kmh: (d.min_speed - e.min_speed) * KMH,
            min_at_vs_expert_m: d.min_speed_at - e.min_speed_at,
            pickup_vs_expert_m: c.pickup_vs_expert(),
            to_full_throttle_s: d.to_full_throttle,
            expert_to_full_throttle_s: e.to_full_throttle,
            exit_kmh: d.exit_speed * KMH,
            exit_vs_expert_kmh: (d.exit_speed - e.exit_speed) * KMH,
            line_turn_in_m: line[0],
            line_apex_m: line[1],
            line_exit_m: line[2],
            time_lost_s: c.time_lost(),
            advice: advice::sentence(c),
        }
    }
}

/// Every trial's corners of a recording.
pub fn of_file(f: &FileCorners) -> Vec<CornerRow> {
    f.trials
        .iter()
        .flat_map(|t| {
            t.comparison
                .corners
                .iter()
                .map(move |c| CornerRow::of(f, t, c))
        })
        .collect()
}
