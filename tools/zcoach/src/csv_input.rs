//! Numbers from a small CSV file (one row per line, comma-separated, a header line allowed),
//! for the calculation commands. Errors name the file and the line.

use anyhow::{Context, Result, bail};
use std::path::Path;

/// The first `columns` numeric columns of every row.
pub fn read_rows(path: &Path, columns: usize) -> Result<Vec<Vec<f64>>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut rows = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let parsed: Result<Vec<f64>, _> = line
            .split(',')
            .map(str::trim)
            .take(columns)
            .map(str::parse::<f64>)
            .collect();
        match parsed {
            Ok(v) if v.len() == columns && v.iter().all(|x| x.is_finite()) => rows.push(v),
            _ if n == 0 => continue, // a header
            _ => bail!(
                "{}: line {}: expected {columns} number(s) separated by commas, got \"{line}\"",
                path.display(),
                n + 1
            ),
        }
    }
    if rows.is_empty() {
        bail!("{}: no rows", path.display());
    }
    Ok(rows)
}

/// The first column.
pub fn read_column(path: &Path) -> Result<Vec<f64>> {
    Ok(read_rows(path, 1)?.into_iter().map(|r| r[0]).collect())
}
