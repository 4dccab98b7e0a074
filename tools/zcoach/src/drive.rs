//! `zcoach drive`: one headless trial with the expert or a simulated student, optionally
//! assisted by the agent in any shared-autonomy mode.

use crate::progress;
use crate::track_cmd::{TrackArg, load};
use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use serde::Serialize;
use std::sync::Arc;
use zcoach_core::agent::{Agent, AgentParams};
use zcoach_core::blend::{Blend, Mode};
use zcoach_core::drivers::pilot::Pilot;
use zcoach_core::drivers::student::{Population, StudentProfile};
use zcoach_core::expert::{RacePlan, demonstrations};
use zcoach_core::runner::{Assist, TIME_LIMIT, TrialConfig, TrialSummary, run_trial};
use zcoach_core::vehicle::{CONTROL_PERIOD, VehicleParams};

#[derive(Clone, Copy, ValueEnum)]
pub enum DriverKind {
    /// The expert pilot (no human errors).
    Expert,
    /// A simulated novice drawn from the seeded population.
    Student,
}

#[derive(Args)]
pub struct DriveArgs {
    /// Who drives: the expert (no errors) or a simulated student.
    #[arg(long, value_enum, default_value = "expert")]
    driver: DriverKind,
    /// Seed of the student population (and of the expert demonstrations the agent uses).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Shared-autonomy mode: baseline, strong-sa, weak-sa, skill-sa-steer|throttle|brake,
    /// self-practice, or custom:STEER,THROTTLE,BRAKE.
    #[arg(long, default_value = "baseline")]
    mode: String,
    #[command(flatten)]
    track: TrackArg,
    /// Time limit of the trial (s).
    #[arg(long, default_value_t = TIME_LIMIT)]
    time_limit: f64,
    /// Machine-readable output.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct DriveReport<'a> {
    track: &'a str,
    driver: &'static str,
    mode: String,
    seed: u64,
    student: Option<StudentProfile>,
    summary: &'a TrialSummary,
}

pub fn run(args: DriveArgs) -> Result<()> {
    let mode: Mode = args.mode.parse().map_err(anyhow::Error::msg)?;
    if !(args.time_limit > 0.0 && args.time_limit.is_finite()) {
        bail!(
            "--time-limit must be a positive number of seconds, got {}",
            args.time_limit
        );
    }
    let track = load(&args.track)?;
    let car = VehicleParams::default();
    let spin = progress::spinner("racing line");
    let plan = Arc::new(RacePlan::compute(&track, &car));
    spin.finish_and_clear();
    let (mut pilot, student, driver) = match args.driver {
        DriverKind::Expert => (Pilot::expert(plan.clone(), car.clone()), None, "expert"),
        DriverKind::Student => {
            let profile = Population::novices(args.seed, 1)[0];
            (
                Pilot::new(plan.clone(), car.clone(), profile.errors(), profile.seed),
                Some(profile),
                "student",
            )
        }
    };
    let mut agent = if mode.is_assisted() {
        let spin = progress::spinner("demonstrations");
        let demos = demonstrations::record(
            &track,
            &car,
            plan.clone(),
            demonstrations::DEMONSTRATIONS,
            args.seed,
        )
        .iter()
        .map(demonstrations::to_demonstration)
        .collect();
        spin.finish_and_clear();
        Some(Agent::new(demos, AgentParams::default()))
    } else {
        None
    };
    let assist = agent.as_mut().map(|agent| Assist {
        agent,
        blend: Blend::new(mode),
    });
    let config = TrialConfig {
        time_limit: args.time_limit,
        ..TrialConfig::default()
    };
    let bar = progress::bar((args.time_limit / CONTROL_PERIOD) as u64, "driving");
    let result = run_trial(&track, &car, &mut pilot, assist, &config, |tick| {
        bar.set_position(tick)
    });
    bar.finish_and_clear();
    let s = &result.summary;
    if args.json {
        let report = DriveReport {
            track: track.source(),
            driver,
            mode: mode.name(),
            seed: args.seed,
            student,
            summary: s,
        };
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("track           {}", track.source());
        println!(
            "driver          {driver} (mode {}, seed {})",
            mode.name(),
            args.seed
        );
        if let Some(p) = student {
            println!(
                "proficiency     steer {:.2}, throttle {:.2}, brake {:.2}, aggression {:+.2}",
                p.proficiency.steer, p.proficiency.throttle, p.proficiency.brake, p.aggression
            );
        }
        match s.lap_time {
            Some(t) => println!("lap time        {t:.2} s"),
            None => println!(
                "lap time        - (not completed in {:.0} s)",
                config.time_limit
            ),
        }
        println!("progress        {:.1} %", 100.0 * s.progress);
        println!("lane invasions  {}", s.lane_invasions);
        println!(
            "off track       {:.1} m driven outside the lane",
            s.off_track_distance
        );
        println!(
            "speed           mean {:.1} km/h, max {:.1} km/h",
            s.mean_speed * 3.6,
            s.max_speed * 3.6
        );
        if mode.is_assisted() {
            println!(
                "off-track rule  {} ticks of student-only control",
                s.forced_student_ticks
            );
        }
    }
    Ok(())
}
