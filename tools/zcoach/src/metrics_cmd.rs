//! `zcoach metrics FILE...`: Table II's per-trial metrics (success, progress, lap time, expert
//! distance, jerk, lane invasions) and each stage's consistency, from session recordings.
//! The expert demonstrations are rebuilt from the study config the recording carries (its
//! `study.toml` attachment: the seed) on the track its `run` metadata names. Definitions are
//! core's (`analysis::metrics`). A file that cannot be read is reported and the others are
//! still processed; the exit status is then non-zero.

use anyhow::{Result, bail};
use clap::Args;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use zcoach_core::agent::Demonstration;
use zcoach_core::analysis::metrics::{
    TrialMetrics, TrialSamples, consistency, resample, trial_metrics,
};
use zcoach_core::geom::Vec2;
use zcoach_core::protocol::{SkillChoice, SkillsFile, zpd, zpd_ablation};
use zcoach_core::vehicle::CONTROL_PERIOD;
use zcoach_schemas::codes::ModeCode;
use zcoach_schemas::{SimState, text};

#[derive(Args)]
pub struct MetricsArgs {
    /// Session recordings (.mcap) to read.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Resampling period before DTW (s); the paper used 1.
    #[arg(long, default_value_t = 1.0)]
    resample: f64,
    /// Track to use instead of the one the recording names (for a path that moved).
    #[arg(long)]
    track: Option<PathBuf>,
    #[command(flatten)]
    format: crate::output::Format,
}

#[derive(Serialize)]
pub struct TrialRow {
    pub participant: String,
    pub trial: u32,
    pub stage: u8,
    pub mode: String,
    #[serde(flatten)]
    pub metrics: TrialMetrics,
}

#[derive(Serialize)]
pub struct FileReport {
    pub file: String,
    /// The recording's participant id (`session` metadata).
    pub participant: String,
    /// The participant's condition (`session` metadata), e.g. `strong-sa/skill-sa`.
    pub condition: String,
    pub trials: Vec<TrialRow>,
    /// Stage number -> mean pairwise DTW (m), for the stages of two or more trials.
    pub consistency: BTreeMap<u8, f64>,
    /// The coach's SkillSA choice beside the simulated student's truth, when both exist.
    pub skill: Option<SkillAgainstTruth>,
    /// The simulated student's truth at the first trial, by baseline measure
    /// (`analysis::baseline::TRUTH_MEASURES`); `None` for a person.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub truth_at_start: Option<BTreeMap<&'static str, f64>>,
    /// The norms the coach read the channel score against (the recording's `run`
    /// metadata; the simulated novices when it names none).
    pub coach_norms: String,
}

/// The stage-2 and stage-4 parts of a recorded condition (`strong-sa/skill-sa` gives
/// `strong-sa`, `skill-sa`).
pub fn condition_parts(condition: &str) -> (&str, &str) {
    let stage2 = condition.split('/').next().unwrap_or("");
    let stage4 = condition.rsplit('/').next().unwrap_or("");
    (stage2, stage4)
}

/// The skill the coach chose for stage 4 (if it chose one: SkillSA practice) and what the
/// student's hidden profile says at the start of stage 4 (channel codes; `NO_CHANNEL` when the
/// model learns nothing).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SkillAgainstTruth {
    /// Who chose (`coach`, `oracle`, `random`: the study's `coach` setting).
    pub chooser: &'static str,
    pub chosen: Option<u8>,
    /// Whether the participant has a truth (a simulated student): then `best` and
    /// `weakest` are the learning model's best skill and the weakest channel at stage 4;
    /// for a person both are `NO_CHANNEL`.
    pub truth: bool,
    pub best: u8,
    pub weakest: u8,
    /// eq. 3 recomputed from the recording with the report's skills file, for every
    /// participant (not only those the coach chose for), and the paper's ablation of it (the
    /// tau_SA term a constant, 0).
    pub zpd: Option<u8>,
    pub ablation: Option<u8>,
    /// The coach's default score, eq. 3 by channel, recomputed from the recording (the ticks
    /// of stages 1-3 against the coach's reference cohort), and its ablation (alone measures
    /// only); when asked for.
    pub channel: Option<u8>,
    pub channel_ablation: Option<u8>,
}

/// The coach's choice and the choices recomputed offline, with the truth at stage 4 where
/// the participant is a simulated student (a person has no `input/truth`); `None` for a
/// session that never reached stage 4.
fn skill_against_truth(
    rec: &zcoach_recording::Recording,
    skills: Option<&SkillsFile>,
    channel: Option<&crate::recording::World>,
    participant: &str,
) -> Option<SkillAgainstTruth> {
    let chosen = rec
        .coach_events
        .iter()
        .find(|e| e.kind == zcoach_schemas::codes::CoachEventKind::SkillChosen.code())
        .map(|e| e.skill);
    let stage4 = rec
        .commands
        .iter()
        .find(|c| c.stage == 4 && c.finished == 0)?;
    let truth = rec
        .truths
        .iter()
        .find(|t| t.trial == stage4.trial && t.run == 0);
    // eq. 3 and its ablation only when asked for (a skills file), from the stage 1-3 paths.
    let code = |c: SkillChoice| zcoach_runtime::convert::channel_code(c.skill);
    let (zpd_choice, ablation) = skills
        .and_then(|s| {
            let (assisted, unassisted) = crate::zpd_cmd::stage_traces(rec);
            (!assisted.is_empty() && !unassisted.is_empty()).then(|| {
                (
                    code(zpd(s, &assisted, &unassisted)),
                    code(zpd_ablation(s, &unassisted, 0.0)),
                )
            })
        })
        .unzip();
    // The study's chooser, from the study file the recording carries (the coach's by default).
    let config = rec
        .attachments
        .get("study.toml")
        .and_then(|b| std::str::from_utf8(b).ok())
        .and_then(|t| toml::from_str::<zcoach_core::protocol::StudyConfig>(t).ok());
    let chooser = config.as_ref().map_or("coach", |c| c.coach.name());
    let (channel, channel_ablation) = channel
        .and_then(|world| {
            let config = config.clone().unwrap_or_default();
            crate::coach_replay::channel_choices(rec, world, &config, participant)
        })
        .unzip();
    Some(SkillAgainstTruth {
        chooser,
        chosen,
        truth: truth.is_some(),
        best: truth.map_or(zcoach_schemas::codes::NO_CHANNEL, |t| t.best_skill),
        weakest: truth.map_or(zcoach_schemas::codes::NO_CHANNEL, |t| t.weakest),
        zpd: zpd_choice,
        ablation,
        channel,
        channel_ablation,
    })
}

/// Which skills file the paper's eq. 3 is recomputed with.
#[derive(Clone, Copy)]
pub enum PaperSkills<'a> {
    /// Not recomputed.
    Not,
    /// This file, for recordings on the circuit it was learnt on.
    Given(&'a SkillsFile),
    /// The recording's circuit's shipped file, where there is one.
    Shipped,
}

/// The metrics of one recording, resampled every `resample` seconds.
/// With `skills` the paper's eq. 3 and its ablation are recomputed for the skill-against-truth
/// comparison; with `channel`, eq. 3 by channel and its ablation (the first recording of a
/// study simulates the coach's reference cohort).
pub fn report(
    file: &Path,
    resample_period: f64,
    track: Option<&Path>,
    skills: PaperSkills,
    channel: bool,
) -> Result<FileReport> {
    let rec = zcoach_recording::Recording::read(file)?;
    let world = crate::recording::world(&rec, file, track)?;
    let shipped;
    let skills = match skills {
        PaperSkills::Not => None,
        PaperSkills::Given(s) => {
            Some(s).filter(|s| s.check_track("skills", &world.track.id()).is_ok())
        }
        PaperSkills::Shipped => {
            shipped = zcoach_core::protocol::default_skills_for(&world.track.id());
            shipped.as_ref()
        }
    };
    let period = world.period;
    let expert = expert_paths(&world.demonstrations, resample_period);
    let participant = rec
        .meta("session", "participant")
        .unwrap_or_default()
        .to_string();
    let mut by_trial: BTreeMap<u32, Vec<SimState>> = BTreeMap::new();
    for s in rec.states.iter().copied() {
        by_trial.entry(s.trial).or_default().push(s);
    }
    let mut measured = Vec::new();
    for (trial, states) in by_trial {
        let cmd = rec
            .commands
            .iter()
            .find(|c| c.trial == trial && c.finished == 0);
        // Practice runs restart at the start line: they are not laps to measure.
        if cmd.is_some_and(|c| c.practice == 1) {
            continue;
        }
        let samples = TrialSamples {
            time: states.iter().map(|s| s.run_tick as f64 * period).collect(),
            position: states.iter().map(|s| Vec2::new(s.x, s.y)).collect(),
            accel: states.iter().map(|s| Vec2::new(s.ax, s.ay)).collect(),
            progress: states.last().map_or(0.0, |s| s.progress),
            lap_time: states
                .iter()
                .find(|s| s.lap_completed == 1)
                .map(|s| s.lap_time),
            lane_invasions: states.iter().map(|s| s.lane_invasion as u32).sum(),
        };
        let label = TrialLabel {
            participant: cmd
                .map(|c| text::unpack(&c.participant))
                .unwrap_or_else(|| participant.clone()),
            trial,
            stage: states[0].stage,
            mode: cmd
                .and_then(|c| ModeCode::from_code(c.mode))
                .map(|m| m.name().to_string())
                .unwrap_or_else(|| "unknown".into()),
        };
        measured.push((label, samples));
    }
    let (trials, consistency) = measure(measured, &expert, resample_period);
    Ok(FileReport {
        file: file.display().to_string(),
        participant: participant.clone(),
        condition: rec
            .meta("session", "condition")
            .unwrap_or("unknown")
            .to_string(),
        trials,
        consistency,
        coach_norms: rec
            .meta("run", "coach_norms")
            .unwrap_or(zcoach_core::protocol::norms::SIMULATED)
            .to_string(),
        skill: skill_against_truth(
            &rec,
            skills,
            channel.then_some(world.as_ref()),
            &participant,
        ),
        truth_at_start: rec.truths.iter().min_by_key(|t| t.tick).map(|t| {
            zcoach_core::analysis::baseline::truth_values(
                [t.steer, t.throttle, t.brake],
                t.aggression,
                [t.rate_steer, t.rate_throttle, t.rate_brake],
            )
        }),
    })
}

/// The expert demonstrations' paths, resampled as the trials' are before DTW.
pub fn expert_paths(demonstrations: &[Demonstration], resample_period: f64) -> Vec<Vec<Vec2>> {
    demonstrations
        .iter()
        .map(|d| {
            let t: Vec<f64> = (0..d.points.len())
                .map(|i| i as f64 * CONTROL_PERIOD)
                .collect();
            resample(&t, &d.points, resample_period)
        })
        .collect()
}

/// Which trial a set of samples is.
pub struct TrialLabel {
    pub participant: String,
    pub trial: u32,
    pub stage: u8,
    pub mode: String,
}

/// Table II's metrics of each trial (practice runs left out by the caller) and each stage's
/// consistency, from the trials' samples: one definition for recordings and in-process
/// sessions.
pub fn measure(
    trials: Vec<(TrialLabel, TrialSamples)>,
    expert: &[Vec<Vec2>],
    resample_period: f64,
) -> (Vec<TrialRow>, BTreeMap<u8, f64>) {
    let mut rows = Vec::new();
    let mut stage_paths: BTreeMap<u8, Vec<Vec<Vec2>>> = BTreeMap::new();
    for (label, samples) in trials {
        stage_paths.entry(label.stage).or_default().push(resample(
            &samples.time,
            &samples.position,
            resample_period,
        ));
        rows.push(TrialRow {
            participant: label.participant,
            trial: label.trial,
            stage: label.stage,
            mode: label.mode,
            metrics: trial_metrics(&samples, expert, resample_period),
        });
    }
    let consistency = stage_paths
        .iter()
        .filter_map(|(stage, paths)| Some((*stage, consistency(paths)?)))
        .collect();
    (rows, consistency)
}

/// One trial as a CSV row, with its stage's consistency.
#[derive(Serialize)]
struct CsvRow<'a> {
    file: &'a str,
    participant: &'a str,
    condition: &'a str,
    trial: u32,
    stage: u8,
    mode: &'a str,
    success: bool,
    progress: f64,
    lap_time: Option<f64>,
    expert_distance: Option<f64>,
    jerk: f64,
    lane_invasions: u32,
    stage_consistency: Option<f64>,
}

pub fn run(args: MetricsArgs) -> Result<()> {
    if !(args.resample.is_finite() && args.resample > 0.0) {
        bail!(
            "--resample must be a positive number of seconds, got {}",
            args.resample
        );
    }
    let processed = crate::each_file::each_file(&args.files, "measuring", |f| {
        report(
            f,
            args.resample,
            args.track.as_deref(),
            PaperSkills::Not,
            false,
        )
    });
    let reports = &processed.done;
    if args.format.json {
        println!("{}", serde_json::to_string_pretty(&reports)?);
    } else if args.format.csv {
        crate::output::write_csv(reports.iter().flat_map(|r| {
            r.trials.iter().map(move |t| CsvRow {
                file: &r.file,
                participant: &t.participant,
                condition: &r.condition,
                trial: t.trial,
                stage: t.stage,
                mode: &t.mode,
                success: t.metrics.success,
                progress: t.metrics.progress,
                lap_time: t.metrics.lap_time,
                expert_distance: t.metrics.expert_distance,
                jerk: t.metrics.jerk,
                lane_invasions: t.metrics.lane_invasions,
                stage_consistency: r.consistency.get(&t.stage).copied(),
            })
        }))?;
    } else {
        for r in reports {
            println!("{}", r.file);
            println!(
                "  trial stage mode           success progress  lap time  expert dist  jerk    invasions"
            );
            for t in &r.trials {
                let m = &t.metrics;
                println!(
                    "  {:>5} {:>5} {:<14} {:<7} {:>7.1}%  {:>8}  {:>9.2} m  {:>6.2}  {:>9}",
                    // Counted from 1, as the session summary, `student show` and the views
                    // do; JSON and CSV keep the recorded index (from 0) in `trial`.
                    t.trial + 1,
                    t.stage,
                    t.mode,
                    if m.success { "yes" } else { "no" },
                    m.progress * 100.0,
                    m.lap_time
                        .map(|v| format!("{v:.2} s"))
                        .unwrap_or_else(|| "-".into()),
                    m.expert_distance.unwrap_or(f64::NAN),
                    m.jerk,
                    m.lane_invasions
                );
            }
            let mut stages: Vec<u8> = r.trials.iter().map(|t| t.stage).collect();
            stages.dedup();
            let c: Vec<String> = stages
                .iter()
                .map(|s| match r.consistency.get(s) {
                    Some(v) => format!("stage {s}: {v:.2} m"),
                    None => format!("stage {s}: n/a (one trial)"),
                })
                .collect();
            println!("  consistency (mean pairwise DTW): {}", c.join(", "));
        }
    }
    processed.outcome("measured")
}
