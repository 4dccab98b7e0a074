//! `zcoach export parquet FILE... --out DIR`: recordings as Parquet datasets (one directory
//! per table, Hive-partitioned by participant and trial; see `zcoach_tables::parquet_export`).
//! A file that cannot be read is reported, leaves nothing behind, and the others are still
//! exported; the exit status is then non-zero.

use anyhow::Result;
use clap::{Args, Subcommand};
use std::path::PathBuf;

#[derive(Subcommand)]
pub enum ExportCommand {
    /// Parquet datasets for pandas, polars, DuckDB or DataFusion.
    Parquet(ParquetArgs),
}

#[derive(Args)]
pub struct ParquetArgs {
    /// Session recordings (.mcap) to export.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Output directory (created; datasets `sim_state/`, `ticks/`, ... inside).
    #[arg(long)]
    out: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn run(command: ExportCommand) -> Result<()> {
    let ExportCommand::Parquet(args) = command;
    let processed = crate::each_file::each_file(&args.files, "exporting", |f| {
        let e = zcoach_tables::parquet_export::export(f, &args.out)?;
        Ok((f.display().to_string(), e))
    });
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
