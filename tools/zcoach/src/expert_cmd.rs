//! `zcoach expert sweep`: the expert's lap over a grid of speed-profile settings (how much of
//! the tyres' friction it uses in corners and under braking), so the defaults in
//! `core::expert::speed_profile` can be re-derived by a command rather than taken on trust.

use crate::track_cmd::{TrackArg, load};
use anyhow::{Result, bail};
use clap::{Args, Subcommand};
use serde::Serialize;
use std::sync::Arc;
use zcoach_core::drivers::pilot::Pilot;
use zcoach_core::expert::{RacePlan, RacingLineParams, SpeedProfileParams};
use zcoach_core::runner::{TrialConfig, run_trial};
use zcoach_core::vehicle::VehicleParams;

#[derive(Subcommand)]
pub enum ExpertCommand {
    /// Lap the expert for every combination of the given grip fractions.
    Sweep(SweepArgs),
}

#[derive(Args)]
pub struct SweepArgs {
    #[command(flatten)]
    track: TrackArg,
    /// Fractions of the friction used in corners (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "0.85")]
    grip: Vec<f64>,
    /// Fractions of the friction used for accelerating (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "0.4")]
    longitudinal: Vec<f64>,
    /// Fractions of the friction used for braking (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "0.4,0.5,0.6,0.7")]
    braking: Vec<f64>,
    /// Distances the racing line keeps from the lane edges (m, comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "1.6")]
    edge_margin: Vec<f64>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Row {
    edge_margin_m: f64,
    grip: f64,
    longitudinal: f64,
    braking: f64,
    predicted_s: f64,
    lap_time_s: Option<f64>,
    lane_invasions: u32,
    worst_offset_m: f64,
    half_width_m: f64,
}

pub fn run(cmd: ExpertCommand) -> Result<()> {
    let ExpertCommand::Sweep(args) = cmd;
    for v in args
        .grip
        .iter()
        .chain(&args.longitudinal)
        .chain(&args.braking)
    {
        if !(v.is_finite() && *v > 0.0 && *v <= 1.0) {
            bail!("grip fractions must be in (0, 1], got {v}");
        }
    }
    let track = load(&args.track)?;
    let car = VehicleParams::default();
    let mut rows = Vec::new();
    for &margin in &args.edge_margin {
        if !(margin.is_finite() && margin >= 0.0) {
            bail!("edge margins must be non-negative metres, got {margin}");
        }
    }
    let grid: Vec<(f64, f64, f64, f64)> = args
        .edge_margin
        .iter()
        .flat_map(|&m| args.grip.iter().map(move |&g| (m, g)))
        .flat_map(|(m, g)| args.longitudinal.iter().map(move |&a| (m, g, a)))
        .flat_map(|(m, g, a)| args.braking.iter().map(move |&b| (m, g, a, b)))
        .collect();
    for (margin, grip, longitudinal, braking) in grid {
        let line = RacingLineParams {
            edge_margin: margin,
            ..RacingLineParams::default()
        };
        let speed = SpeedProfileParams {
            grip_use: grip,
            longitudinal_grip_use: longitudinal,
            braking_grip_use: braking,
            ..SpeedProfileParams::default()
        };
        let plan = Arc::new(RacePlan::with_params(&track, &car, &line, &speed));
        let predicted_s = plan.predicted_lap_time();
        let mut expert = Pilot::expert(plan, car.clone());
        let r = run_trial(
            &track,
            &car,
            &mut expert,
            None,
            &TrialConfig::default(),
            |_| {},
        );
        let worst = r.trajectory.d.iter().fold(0.0f64, |m, d| m.max(d.abs()));
        rows.push(Row {
            edge_margin_m: margin,
            grip,
            longitudinal,
            braking,
            predicted_s,
            lap_time_s: r.summary.lap_time,
            lane_invasions: r.summary.lane_invasions,
            worst_offset_m: worst,
            half_width_m: track.half_width_at(0.0),
        });
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    println!("track: {}", track.source());
    println!("margin  grip  accel  brake  predicted  lap time   invasions  worst |d| (half width)");
    for r in rows {
        println!(
            "{:.1} m   {:.2}  {:.2}   {:.2}   {:>7.1} s  {:>9}  {:>9}  {:.2} m ({:.1} m)",
            r.edge_margin_m,
            r.grip,
            r.longitudinal,
            r.braking,
            r.predicted_s,
            r.lap_time_s
                .map(|t| format!("{t:.2} s"))
                .unwrap_or_else(|| "-".into()),
            r.lane_invasions,
            r.worst_offset_m,
            r.half_width_m
        );
    }
    Ok(())
}
