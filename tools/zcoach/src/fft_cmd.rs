//! `zcoach fft FILE...`: the steering spectrum of the paper's FFT analysis. Per trial
//! (practice excluded) the one-sided amplitude spectrum of the applied steering command
//! (core `analysis::spectrum`), put on a common frequency grid by linear interpolation; the
//! mean spectrum of each (condition, stage) group over all files; and its RMSE to the mean
//! spectrum of the expert demonstrations. Novices' low-frequency "swinging" shows as
//! amplitude below about 0.5 Hz.

use anyhow::{Result, bail};
use clap::Args;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use zcoach_core::analysis::spectrum::{Spectrum, amplitude_spectrum, rmse};
use zcoach_core::vehicle::CONTROL_PERIOD;
use zcoach_recording::Recording;

#[derive(Args)]
pub struct FftArgs {
    /// Session recordings (.mcap) to read.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Highest frequency of the common grid (Hz).
    #[arg(long, default_value_t = 2.0)]
    max_hz: f64,
    /// Grid step (Hz).
    #[arg(long, default_value_t = 0.05)]
    step_hz: f64,
    #[command(flatten)]
    format: crate::output::Format,
}

#[derive(Serialize)]
struct Group {
    condition: String,
    stage: u8,
    trials: usize,
    amplitude: Vec<f64>,
    rmse_to_expert: f64,
}

/// Stage 1 against stage 5 for one stage-4 condition: did practice bring the steering
/// spectrum closer to the expert's (the paper's Fig. 3), measured from where the group began,
/// so that groups that differed before practice are not mistaken for an effect.
#[derive(Serialize)]
struct Change {
    /// The stage-4 condition (`self-practice`, `skill-sa`).
    practice: String,
    participants_trials: [usize; 2],
    rmse_stage1: f64,
    rmse_stage5: f64,
    /// Stage 5 minus stage 1 (negative: closer to the expert).
    change: f64,
}

#[derive(Serialize)]
struct Report {
    frequency: Vec<f64>,
    expert: Vec<f64>,
    groups: Vec<Group>,
    changes: Vec<Change>,
}

/// A spectrum's amplitude at `f` by linear interpolation (0 beyond its last bin).
fn at(s: &Spectrum, f: f64) -> f64 {
    let k = s.frequency.partition_point(|&x| x <= f);
    if k == 0 || k >= s.frequency.len() {
        return if k == 0 {
            s.amplitude.first().copied().unwrap_or(0.0)
        } else {
            0.0
        };
    }
    let (f0, f1) = (s.frequency[k - 1], s.frequency[k]);
    let w = (f - f0) / (f1 - f0);
    s.amplitude[k - 1] * (1.0 - w) + s.amplitude[k] * w
}

fn mean(rows: &[Vec<f64>]) -> Vec<f64> {
    let n = rows.len().max(1) as f64;
    let m = rows.first().map_or(0, Vec::len);
    (0..m)
        .map(|i| rows.iter().map(|r| r[i]).sum::<f64>() / n)
        .collect()
}

pub fn run(args: FftArgs) -> Result<()> {
    if !(args.step_hz > 0.0 && args.max_hz > args.step_hz) {
        bail!("need 0 < --step-hz < --max-hz");
    }
    let grid: Vec<f64> = (0..=((args.max_hz / args.step_hz).round() as usize))
        .map(|i| i as f64 * args.step_hz)
        .collect();
    let on_grid = |s: &Spectrum| grid.iter().map(|&f| at(s, f)).collect::<Vec<f64>>();
    let mut groups: BTreeMap<(String, u8), Vec<Vec<f64>>> = BTreeMap::new();
    let mut by_practice: BTreeMap<(String, u8), Vec<Vec<f64>>> = BTreeMap::new();
    let mut expert_rows = Vec::new();
    let processed = crate::each_file::each_file(&args.files, "spectra", |file| {
        let rec = Recording::read(file)?;
        let world = crate::recording::world(&rec, file, None)?;
        if expert_rows.is_empty() {
            for steer in &world.expert_steer {
                expert_rows.push(on_grid(&amplitude_spectrum(steer, CONTROL_PERIOD)));
            }
        }
        let condition = rec
            .meta("session", "condition")
            .unwrap_or("unknown")
            .to_string();
        let mut by_trial: BTreeMap<u32, Vec<f64>> = BTreeMap::new();
        for a in &rec.applied {
            by_trial.entry(a.trial).or_default().push(a.steer);
        }
        for (trial, steer) in by_trial {
            let Some(cmd) = rec
                .commands
                .iter()
                .find(|c| c.trial == trial && c.finished == 0)
            else {
                continue;
            };
            if cmd.practice == 1 {
                continue;
            }
            let s = on_grid(&amplitude_spectrum(&steer, world.period));
            if matches!(cmd.stage, 1 | 5) {
                let practice = crate::metrics_cmd::condition_parts(&condition)
                    .1
                    .to_string();
                by_practice
                    .entry((practice, cmd.stage))
                    .or_default()
                    .push(s.clone());
            }
            groups
                .entry((condition.clone(), cmd.stage))
                .or_default()
                .push(s);
        }
        Ok(())
    });
    let expert = mean(&expert_rows);
    let changes = by_practice
        .iter()
        .filter(|((_, stage), _)| *stage == 1)
        .filter_map(|((practice, _), first)| {
            let last = by_practice.get(&(practice.clone(), 5))?;
            let rmse_stage1 = rmse(&mean(first), &expert)?;
            let rmse_stage5 = rmse(&mean(last), &expert)?;
            Some(Change {
                practice: practice.clone(),
                participants_trials: [first.len(), last.len()],
                rmse_stage1,
                rmse_stage5,
                change: rmse_stage5 - rmse_stage1,
            })
        })
        .collect();
    let report = Report {
        changes,
        groups: groups
            .into_iter()
            .map(|((condition, stage), rows)| {
                let amplitude = mean(&rows);
                Group {
                    rmse_to_expert: rmse(&amplitude, &expert).unwrap_or(f64::NAN),
                    condition,
                    stage,
                    trials: rows.len(),
                    amplitude,
                }
            })
            .collect(),
        frequency: grid,
        expert,
    };
    if args.format.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else if args.format.csv {
        // Long form: one row per (condition, stage, frequency).
        #[derive(Serialize)]
        struct CsvRow<'a> {
            condition: &'a str,
            stage: u8,
            trials: usize,
            frequency: f64,
            amplitude: f64,
            expert_amplitude: f64,
            rmse_to_expert: f64,
        }
        crate::output::write_csv(report.groups.iter().flat_map(|g| {
            let (f, e) = (&report.frequency, &report.expert);
            g.amplitude.iter().enumerate().map(move |(i, a)| CsvRow {
                condition: &g.condition,
                stage: g.stage,
                trials: g.trials,
                frequency: f[i],
                amplitude: *a,
                expert_amplitude: e[i],
                rmse_to_expert: g.rmse_to_expert,
            })
        }))?;
    } else {
        println!(
            "steering amplitude spectrum, 0-{} Hz; RMSE to the expert's",
            args.max_hz
        );
        println!("  condition                  stage  trials  RMSE     peak (Hz)");
        for g in &report.groups {
            let peak = g
                .amplitude
                .iter()
                .enumerate()
                .skip(1)
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map_or(0.0, |(i, _)| report.frequency[i]);
            println!(
                "  {:<26} {:>5}  {:>6}  {:.5}  {:.2}",
                g.condition, g.stage, g.trials, g.rmse_to_expert, peak
            );
        }
        if !report.changes.is_empty() {
            println!("RMSE to the expert's spectrum, stage 1 to stage 5, per stage-4 condition");
            println!("  practice         trials (1 / 5)  stage 1   stage 5   change");
            for c in &report.changes {
                println!(
                    "  {:<16} {:>6} / {:<6}  {:.5}   {:.5}   {:+.5}",
                    c.practice,
                    c.participants_trials[0],
                    c.participants_trials[1],
                    c.rmse_stage1,
                    c.rmse_stage5,
                    c.change
                );
            }
        }
    }
    processed.outcome("read")
}
