//! `zcoach track ...`: load a circuit (the embedded default or an `.xodr` file) and describe it.

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use std::path::{Path, PathBuf};
use zcoach_core::track::Track;

#[derive(Args, Clone)]
pub struct TrackArg {
    /// OpenDRIVE file of the circuit (default: the embedded Z-Park circuit).
    #[arg(long, value_name = "FILE")]
    pub track: Option<PathBuf>,
}

#[derive(Subcommand)]
pub enum TrackCommand {
    /// Length, roads, lane width, tightest radius and elevation of a circuit.
    Info {
        #[command(flatten)]
        track: TrackArg,
        /// Machine-readable output.
        #[arg(long)]
        json: bool,
    },
}

/// Reads and builds the circuit; errors name the file and the element at fault.
pub fn load(arg: &TrackArg) -> Result<Track> {
    match &arg.track {
        None => Ok(Track::default_circuit()),
        Some(path) => load_file(path),
    }
}

fn load_file(path: &Path) -> Result<Track> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read track file {}", path.display()))?;
    Ok(Track::from_xodr(&path.display().to_string(), &text)?)
}

pub fn run(command: TrackCommand) -> Result<()> {
    match command {
        TrackCommand::Info { track, json } => {
            let t = load(&track)?;
            let info = t.summary();
            if json {
                println!("{}", serde_json::to_string_pretty(&info)?);
            } else {
                println!("source          {}", info.source);
                if !info.name.is_empty() {
                    println!("name            {}", info.name);
                }
                println!(
                    "lap length      {:.1} m (lane centre {:.1} m)",
                    info.length_m, info.centre_line_length_m
                );
                println!(
                    "roads           {} in the loop ({} driven in reverse, {} unused)",
                    info.roads.len(),
                    info.roads_reversed,
                    info.roads_unused
                );
                println!(
                    "lane width      {:.2}-{:.2} m",
                    info.lane_width_min_m, info.lane_width_max_m
                );
                println!("tightest radius {:.1} m (lane centre)", info.min_radius_m);
                println!(
                    "elevation       {:.1} to {:.1} m",
                    info.elevation_min_m, info.elevation_max_m
                );
                println!("samples         {}", info.samples);
            }
            Ok(())
        }
    }
}
