//! `zcoach mcap info|cat|tables|recover`: what a recording holds (as messages or as Arrow
//! tables), and a readable file rebuilt from one cut short (a crashed or killed logger).

mod cat;
mod info;
mod recover;
mod tables;

use anyhow::{Context, Result};
use clap::Subcommand;
use std::path::{Path, PathBuf};

#[derive(Subcommand)]
pub enum McapCommand {
    /// Channels, message counts, time range, metadata and attachments of a recording.
    Info {
        /// The recording (.mcap).
        file: PathBuf,
        /// Machine-readable output.
        #[arg(long)]
        json: bool,
    },
    /// Print every message decoded, one JSON object per line.
    Cat {
        /// The recording (.mcap).
        file: PathBuf,
        /// Only this topic (e.g. sim/state).
        #[arg(long)]
        topic: Option<String>,
        /// At most this many messages.
        #[arg(long)]
        limit: Option<usize>,
    },
    /// Stream recordings into their Arrow tables: rows and columns per topic, read rate.
    Tables {
        /// Recordings (.mcap) to read.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Rebuild a complete, indexed file from one cut short: every whole chunk is kept.
    Recover {
        /// The recording (.mcap) to repair; it is only read.
        file: PathBuf,
        /// Output file (default: the input without `.partial`, or `NAME.recovered.mcap`).
        #[arg(long, short)]
        output: Option<PathBuf>,
    },
}

pub fn run(cmd: McapCommand) -> Result<()> {
    match cmd {
        McapCommand::Info { file, json } => info::run(&file, json),
        McapCommand::Cat { file, topic, limit } => cat::run(&file, topic.as_deref(), limit),
        McapCommand::Recover { file, output } => recover::run(&file, output),
        McapCommand::Tables { files, json } => tables::run(&files, json),
    }
}

/// The whole file (recordings of a session are tens of MB at most; `mcap tables` streams).
fn read(file: &Path) -> Result<Vec<u8>> {
    let bytes = std::fs::read(file).with_context(|| format!("cannot read {}", file.display()))?;
    if bytes.len() < 8 || &bytes[..8] != mcap::MAGIC {
        anyhow::bail!(
            "{}: not an MCAP file (no MCAP magic at the start)",
            file.display()
        );
    }
    Ok(bytes)
}
