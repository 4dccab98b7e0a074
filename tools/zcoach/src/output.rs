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

/// The name a file is written under until it is complete: `NAME.partial`.
pub fn partial_name(path: &std::path::Path) -> std::path::PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".partial");
    s.into()
}

/// Writes a whole file that must not exist yet: under its `.partial` name, renamed once
/// written, so that an interrupted write never leaves a file that looks complete.
pub fn write_new_file(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    use anyhow::Context;
    if path.exists() {
        anyhow::bail!(
            "{} exists already: refusing to overwrite it",
            path.display()
        );
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let partial = partial_name(path);
    std::fs::write(&partial, bytes)
        .with_context(|| format!("cannot write {}", partial.display()))?;
    std::fs::rename(&partial, path)
        .with_context(|| format!("cannot rename {} to {}", partial.display(), path.display()))
}
