//! The output formats of the analysis commands: a table for people (the default), `--json`
//! for programs, `--csv` (one flat row per record, a header line) for spreadsheets and data
//! frames.

use anyhow::Result;
use clap::Args;
use serde::Serialize;

#[derive(Args, Clone, Copy, Debug)]
#[group(multiple = false)]
pub struct Format {
    /// Machine-readable JSON.
    #[arg(long)]
    pub json: bool,
    /// CSV with a header line, one row per record.
    #[arg(long)]
    pub csv: bool,
}

/// Writes `rows` as CSV to stdout.
pub fn write_csv<T: Serialize>(rows: impl IntoIterator<Item = T>) -> Result<()> {
    let mut w = ::csv::Writer::from_writer(std::io::stdout().lock());
    for r in rows {
        w.serialize(r)?;
    }
    w.flush()?;
    Ok(())
}
