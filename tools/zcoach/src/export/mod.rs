//! `zcoach export parquet FILE... --out DIR`: recordings as Parquet datasets (one directory
//! per table, Hive-partitioned by participant and trial; see `zcoach_tables::parquet_export`).
//! A file that cannot be read is reported, leaves nothing behind, and the others are still
//! exported; the exit status is then non-zero. Beside the topics, the `corners` dataset holds
//! `zcoach corners`'s rows (one per trial and corner driven, by participant and trial) for
//! recordings whose expert reference can be rebuilt (a recording without one is exported
//! without it, said on stderr).

use crate::each_file::Processed;
use anyhow::Result;
use clap::{Args, Subcommand};
use std::path::PathBuf;
use zcoach_tables::parquet_export::{Derived, Exported};

mod study;

#[derive(Subcommand)]
pub enum ExportCommand {
    /// Parquet datasets for pandas, polars, DuckDB or DataFusion.
    Parquet(ParquetArgs),
}

#[derive(Args)]
pub struct ParquetArgs {
    /// Session recordings (.mcap) to export; with --study, study directories (of `zcoach
    /// study run`, or its shards' directories) or their recordings.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Export the study's corpus (per trial metrics, per stage consistency, per participant
    /// choices and truth, per corner rows) instead of the recordings' topics.
    #[arg(long)]
    study: bool,
    /// Output directory (created; datasets `sim_state/`, `ticks/`, ... inside).
    #[arg(long)]
    out: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Track to use instead of the one the recording names (for the corners).
    #[arg(long)]
    track: Option<PathBuf>,
}

/// The `corners` dataset's tables of a recording, a table per trial.
fn corner_tables(f: &std::path::Path, track: Option<&std::path::Path>) -> Result<Vec<Derived>> {
    let mut same = crate::recording::SameTrack::default();
    let corners = crate::corners_cmd::file_corners(f, track, None, &mut same)?;
    let rows = crate::corners_cmd::rows_of_file(&corners);
    let mut by_trial: std::collections::BTreeMap<u32, Vec<_>> = Default::default();
    for r in rows {
        by_trial.entry(r.trial).or_default().push(r);
    }
    by_trial
        .into_iter()
        .map(|(trial, rows)| {
            let mut table = zcoach_tables::rows::batch_of(&rows)?;
            // The partition folders carry the participant (and the trial).
            if let Ok(i) = table.schema().index_of("participant") {
                table.remove_column(i);
            }
            Ok(Derived {
                dataset: "corners".into(),
                trial: Some(trial),
                table,
            })
        })
        .collect()
}

pub fn run(command: ExportCommand) -> Result<()> {
    let ExportCommand::Parquet(args) = command;
    let processed = if args.study {
        study::export(&args.files, &args.out, args.track.as_deref())?
    } else {
        topics(&args)
    };
    let done = &processed.done;
    if args.json {
        let rows: Vec<_> = done
            .iter()
            .map(|(f, e)| {
                serde_json::json!({
                    "file": f, "rows": e.rows, "bytes_read": e.bytes_read,
                    "files": e.files.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
                })
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        for (f, e) in done {
            println!("{f}: {} rows in {} Parquet files", e.rows, e.files.len());
        }
        if !done.is_empty() {
            println!("datasets in {}", args.out.display());
        }
    }
    processed.outcome("exported")
}

/// Each recording's topics, with its corners beside them.
fn topics(args: &ParquetArgs) -> Processed<(String, Exported)> {
    crate::each_file::each_file(&args.files, "exporting", |f| {
        let derived = match corner_tables(f, args.track.as_deref()) {
            Ok(d) => d,
            Err(e) => {
                eprintln!("{}: exported without corners: {e:#}", f.display());
                Vec::new()
            }
        };
        let e = zcoach_tables::parquet_export::export_with(f, &args.out, derived)?;
        Ok((f.display().to_string(), e))
    })
}
