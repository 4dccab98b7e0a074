//! `zcoach`: the Z-COACH command line. A thin shell: it reads files, calls `zcoach-core`, and
//! prints tables or JSON.

mod drive;
mod progress;
mod track_cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "zcoach",
    version,
    about = "Z-COACH: shared-autonomy race-driving coaching"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Inspect a circuit.
    Track {
        #[command(subcommand)]
        command: track_cmd::TrackCommand,
    },
    /// Drive one headless trial and print lap time, progress and lane invasions.
    Drive(drive::DriveArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Track { command } => track_cmd::run(command),
        Command::Drive(args) => drive::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
