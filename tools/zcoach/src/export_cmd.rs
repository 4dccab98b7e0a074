//! `zcoach export parquet FILE... --out DIR`: recordings as Parquet datasets (one directory
//! per table, Hive-partitioned by participant and trial; see `zcoach_tables::parquet_export`).
//! A file that cannot be read is reported, leaves nothing behind, and the others are still
//! exported; the exit status is then non-zero.

use anyhow::{Result, bail};
use clap::{Args, Subcommand};
use std::path::PathBuf;

#[derive(Subcommand)]
pub enum ExportCommand {
    /// Parquet datasets for pandas, polars, DuckDB or DataFusion.
    Parquet(ParquetArgs),
}

#[derive(Args)]
pub struct ParquetArgs {
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Output directory (created; datasets `sim_state/`, `ticks/`, ... inside).
    #[arg(long)]
    out: PathBuf,
    #[arg(long)]
    json: bool,
}

pub fn run(command: ExportCommand) -> Result<()> {
    let ExportCommand::Parquet(args) = command;
    let bar = crate::progress::bar(args.files.len() as u64, "exporting");
    let mut failed = Vec::new();
    let mut done = Vec::new();
    for f in &args.files {
        match zcoach_tables::parquet_export::export(f, &args.out) {
            Ok(e) => done.push((f.display().to_string(), e)),
            Err(e) => {
                bar.suspend(|| eprintln!("error: {e:#}"));
                failed.push(f.display().to_string());
            }
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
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
        for (f, e) in &done {
            println!("{f}: {} rows in {} Parquet files", e.rows, e.files.len());
        }
        if !done.is_empty() {
            println!("datasets in {}", args.out.display());
        }
    }
    if !failed.is_empty() {
        bail!(
            "{} of {} files could not be exported: {}",
            failed.len(),
            args.files.len(),
            failed.join(", ")
        );
    }
    Ok(())
}
