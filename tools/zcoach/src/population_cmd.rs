//! `zcoach population calibrate`: the study's simulated participants before any practice, on
//! a circuit: who finishes a baseline lap and how fast against the expert, lane invasions,
//! which channel each is weakest on, and what handing one channel to the agent changes.

use crate::output::Format;
use crate::track_cmd::{TrackArg, load};
use anyhow::{Result, bail};
use clap::{Args, Subcommand};
use serde::Serialize;
use std::sync::Arc;
use zcoach_core::control::Channel;
use zcoach_core::drivers::calibration::{Calibration, CalibrationRow, Outcome, calibrate_one};
use zcoach_core::drivers::pilot::Pilot;
use zcoach_core::expert::RacePlan;
use zcoach_core::protocol::StudyConfig;
use zcoach_core::runner::{TrialConfig, run_trial};
use zcoach_core::session::{expert_demonstrations, participant_profile};
use zcoach_core::vehicle::VehicleParams;

#[derive(Subcommand)]
pub enum PopulationCommand {
    /// Baseline outcomes of the study's participants and of each channel given to the agent.
    Calibrate(CalibrateArgs),
}

#[derive(Args)]
pub struct CalibrateArgs {
    /// Participants P-01 ... P-N of the study.
    #[arg(long, default_value_t = 50)]
    participants: usize,
    /// The study file whose seed and trial time limit to use (default: the paper's, seed 1).
    #[arg(long)]
    study: Option<std::path::PathBuf>,
    /// The study seed, instead of the study file's (the population is seeded by it and each
    /// participant's id).
    #[arg(long)]
    seed: Option<u64>,
    #[command(flatten)]
    track: TrackArg,
    /// Trials driven at once.
    #[arg(long, default_value_t = 2)]
    jobs: usize,
    #[command(flatten)]
    format: Format,
}

#[derive(Serialize)]
struct Report<'a> {
    track: String,
    seed: u64,
    summary: &'a Calibration,
    participants: &'a [(String, CalibrationRow)],
}

pub fn run(command: PopulationCommand) -> Result<()> {
    match command {
        PopulationCommand::Calibrate(args) => calibrate(args),
    }
}

fn calibrate(args: CalibrateArgs) -> Result<()> {
    if args.participants == 0 || args.participants > 999 {
        bail!("--participants must be 1 to 999, got {}", args.participants);
    }
    if args.jobs == 0 {
        bail!("--jobs must be at least 1");
    }
    let track = load(&args.track)?;
    let car = VehicleParams::default();
    let mut config = match &args.study {
        Some(p) => zcoach_runtime::args::load_study(p)?,
        None => StudyConfig::default(),
    };
    if let Some(seed) = args.seed {
        config.seed = seed;
    }
    let plan = Arc::new(RacePlan::compute(&track, &car));
    let demos = expert_demonstrations(&track, &car, plan.clone(), config.seed);
    let trial = TrialConfig {
        time_limit: config.time_limit,
        ..TrialConfig::default()
    };
    let expert_lap = run_trial(
        &track,
        &car,
        &mut Pilot::expert(plan.clone(), car.clone()),
        None,
        &trial,
        |_| {},
    )
    .summary
    .lap_time
    .ok_or_else(|| anyhow::anyhow!("the expert does not finish a lap of {}", track.source()))?;
    let ids: Vec<String> = (1..=args.participants)
        .map(|i| format!("P-{i:02}"))
        .collect();
    let bar = crate::progress::bar(ids.len() as u64, "participants");
    let rows: Vec<(String, CalibrationRow)> = crate::jobs::in_order(args.jobs, &ids, |id| {
        let profile = participant_profile(&config, id);
        let row = calibrate_one(&track, &car, &plan, &demos, &profile, &trial);
        bar.inc(1);
        (id.clone(), row)
    })?;
    bar.finish_and_clear();
    let only: Vec<CalibrationRow> = rows.iter().map(|(_, r)| r.clone()).collect();
    let summary = Calibration::of(&only, expert_lap);
    if args.format.json {
        let report = Report {
            track: track.source().to_owned(),
            seed: config.seed,
            summary: &summary,
            participants: &rows,
        };
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    if args.format.csv {
        return crate::output::write_csv(rows.iter().map(|(id, r)| CsvRow::of(id, r)));
    }
    println!(
        "{}: study seed {}, trial time limit {} s",
        track.source(),
        config.seed,
        config.time_limit
    );
    print_table(&summary);
    Ok(())
}

/// One participant as a flat CSV row.
#[derive(Serialize)]
struct CsvRow<'a> {
    participant: &'a str,
    steer: f64,
    throttle: f64,
    brake: f64,
    aggression: f64,
    weakest: &'static str,
    baseline_lap_time: Option<f64>,
    baseline_progress: f64,
    baseline_lane_invasions: u32,
    agent_steer_progress: f64,
    agent_throttle_progress: f64,
    agent_brake_progress: f64,
}

impl<'a> CsvRow<'a> {
    fn of(id: &'a str, r: &CalibrationRow) -> Self {
        let p = r.profile.proficiency;
        CsvRow {
            participant: id,
            steer: p.steer,
            throttle: p.throttle,
            brake: p.brake,
            aggression: r.profile.aggression,
            weakest: r.weakest.name(),
            baseline_lap_time: r.baseline.lap_time,
            baseline_progress: r.baseline.progress,
            baseline_lane_invasions: r.baseline.lane_invasions,
            agent_steer_progress: r.agent_on[0].progress,
            agent_throttle_progress: r.agent_on[1].progress,
            agent_brake_progress: r.agent_on[2].progress,
        }
    }
}

fn print_table(c: &Calibration) {
    println!("expert lap {:.1} s", c.expert_lap_time);
    println!(
        "{:<22} {:>5} {:>9} {:>15} {:>9} {:>15}",
        "trial", "n", "finished", "lap / expert", "progress", "lane invasions"
    );
    let line = |name: &str, o: &Outcome| {
        println!(
            "{:<22} {:>5} {:>8.0}% {:>15} {:>9.2} {:>15.1}",
            name,
            o.participants,
            o.finished * 100.0,
            o.lap_time_ratio
                .map_or_else(|| "n/a".to_owned(), |r| format!("{r:.2}")),
            o.mean_progress,
            o.mean_lane_invasions
        );
    };
    line("baseline", &c.baseline);
    for (k, ch) in Channel::ALL.iter().enumerate() {
        line(&format!("agent on {} (0.8)", ch.name()), &c.agent_on[k]);
    }
    println!(
        "weakest channel: steer {:.0}%, throttle {:.0}%, brake {:.0}%",
        c.weakest_share[0] * 100.0,
        c.weakest_share[1] * 100.0,
        c.weakest_share[2] * 100.0
    );
}
