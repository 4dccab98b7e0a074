//! `zcoach student show`: a simulated participant's hidden profile, the truth the study's
//! analyses are checked against. From recordings (`input/truth`: the profile at the start of
//! every trial, as it was learnt), or from a study file and a participant id (the profile the
//! participant starts with, computed as the input process computes it).

use crate::output::Format;
use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use serde::Serialize;
use std::path::PathBuf;
use zcoach_core::protocol::StudyConfig;
use zcoach_core::session::participant_profile;
use zcoach_recording::Recording;
use zcoach_recording::trials::{TrialLog, channel_name};
use zcoach_schemas::codes::LearningModelCode;

#[derive(Subcommand)]
pub enum StudentCommand {
    /// A participant's hidden profile: per trial from recordings, or at the start from a study.
    Show(ShowArgs),
}

#[derive(Args)]
pub struct ShowArgs {
    /// Session recordings (the profile at the start of every trial).
    files: Vec<PathBuf>,
    /// Without recordings: this participant of the study (its profile before any trial).
    #[arg(long)]
    participant: Option<String>,
    /// The study file (default: the paper's protocol, seed 1).
    #[arg(long)]
    study: Option<PathBuf>,
    #[command(flatten)]
    format: Format,
}

/// One trial's start, as recorded.
#[derive(Serialize)]
struct TrialTruth {
    trial: u32,
    stage: u8,
    mode: String,
    proficiency: [f64; 3],
    rates_per_minute: [f64; 3],
    weakest: String,
    best_skill: String,
}

#[derive(Serialize)]
struct FileTruth {
    file: String,
    participant: String,
    /// None for a session a person drove.
    model: Option<&'static str>,
    aggression: Option<f64>,
    trials: Vec<TrialTruth>,
}

pub fn run(command: StudentCommand) -> Result<()> {
    match command {
        StudentCommand::Show(args) => show(args),
    }
}

fn show(args: ShowArgs) -> Result<()> {
    match (&args.participant, args.files.is_empty()) {
        (Some(_), false) => bail!("give recordings or --participant, not both"),
        (None, true) => bail!("give recordings, or --participant ID (with --study FILE)"),
        (Some(id), true) => from_study(id, &args),
        (None, false) => from_recordings(&args),
    }
}

fn from_study(id: &str, args: &ShowArgs) -> Result<()> {
    // The id the process set would accept (it names files and folders): `../x` is not one.
    zcoach_schemas::text::pack::<{ zcoach_schemas::text::PARTICIPANT_LEN }>(id)
        .map_err(|e| anyhow::anyhow!("--participant {id:?}: {e}"))?;
    let config = match &args.study {
        Some(path) => zcoach_runtime::args::load_study(path)?,
        None => StudyConfig::default(),
    };
    let profile = participant_profile(&config, id);
    let rates = config.learning.rates(&profile);
    let best = config
        .learning
        .best_skill(&profile, config.practice_duration);
    if args.format.json {
        #[derive(Serialize)]
        struct Out<'a> {
            participant: &'a str,
            model: &'static str,
            profile: zcoach_core::drivers::student::StudentProfile,
            rates_per_minute: [f64; 3],
            weakest: &'static str,
            best_skill: Option<&'static str>,
        }
        let out = Out {
            participant: id,
            model: config.learning.name(),
            profile,
            rates_per_minute: rates,
            weakest: profile.weakest().name(),
            best_skill: best.map(|c| c.name()),
        };
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let p = profile.proficiency;
    println!(
        "{id} (study seed {}, learning model {}), before any trial:",
        config.seed,
        config.learning.name()
    );
    println!("  channel    proficiency  rate / min");
    for (k, (name, v)) in [
        ("steer", p.steer),
        ("throttle", p.throttle),
        ("brake", p.brake),
    ]
    .into_iter()
    .enumerate()
    {
        println!("  {name:<10} {v:>11.3}  {:>10.4}", rates[k]);
    }
    println!(
        "  temperament {:+.2} (-1 timid, +1 over-aggressive); weakest {}; best to coach first {}",
        profile.aggression,
        profile.weakest().name(),
        best.map_or("none (the model learns nothing)", |c| c.name())
    );
    Ok(())
}

fn from_recordings(args: &ShowArgs) -> Result<()> {
    let mut all = Vec::new();
    for file in &args.files {
        let rec = Recording::read(file).with_context(|| format!("{}", file.display()))?;
        let log = TrialLog::of(&rec.commands, &rec.coach_events, &rec.sim_events);
        let trials = rec
            .truths
            .iter()
            .filter(|t| t.run == 0)
            .map(|t| {
                let trial = log.trials.get(&t.trial);
                TrialTruth {
                    trial: t.trial + 1,
                    stage: trial.map_or(0, |x| x.stage),
                    mode: trial.map_or_else(String::new, |x| x.mode.clone()),
                    proficiency: [t.steer, t.throttle, t.brake],
                    rates_per_minute: [t.rate_steer, t.rate_throttle, t.rate_brake],
                    weakest: channel_name(t.weakest),
                    best_skill: channel_name(t.best_skill),
                }
            })
            .collect();
        all.push(FileTruth {
            file: file.display().to_string(),
            participant: rec.meta("session", "participant").unwrap_or("").to_string(),
            model: rec
                .truths
                .first()
                .and_then(|t| LearningModelCode::from_code(t.model))
                .map(|m| m.name()),
            aggression: rec.truths.first().map(|t| t.aggression),
            trials,
        });
        let input = rec.meta("run", "input").unwrap_or("unknown").to_string();
        if rec.truths.is_empty() && !args.format.json {
            println!(
                "{}: no hidden profile recorded: the input was {input}, not a simulated student",
                file.display()
            );
        }
    }
    if args.format.json {
        println!("{}", serde_json::to_string_pretty(&all)?);
        return Ok(());
    }
    for f in all.iter().filter(|f| !f.trials.is_empty()) {
        println!(
            "{} ({}): learning model {}, temperament {:+.2}",
            f.participant,
            f.file,
            f.model.unwrap_or("unknown"),
            f.aggression.unwrap_or(0.0)
        );
        println!(
            "  trial stage mode                 steer throttle  brake   weakest  best to coach"
        );
        for t in &f.trials {
            println!(
                "  {:>5} {:>5} {:<20} {:>5.3} {:>8.3} {:>6.3}   {:<8} {}",
                t.trial,
                t.stage,
                t.mode,
                t.proficiency[0],
                t.proficiency[1],
                t.proficiency[2],
                t.weakest,
                t.best_skill
            );
        }
        if let Some(t) = f.trials.first() {
            println!(
                "  learning rates per minute: steer {:.4}, throttle {:.4}, brake {:.4}",
                t.rates_per_minute[0], t.rates_per_minute[1], t.rates_per_minute[2]
            );
        }
    }
    Ok(())
}
