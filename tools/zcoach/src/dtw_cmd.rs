//! `zcoach dtw A.csv B.csv`: the DTW distance between two trajectories (CSV, one point per
//! line, two or more numeric columns; a header line is skipped), with core's symmetric2 step
//! pattern, optionally in a Sakoe-Chiba band. For scripts, and for checking core against
//! dtw-python (`scripts/check_dtw_python.py`).

use anyhow::{Context, Result, bail};
use clap::Args;
use std::path::{Path, PathBuf};
use zcoach_core::analysis::dtw::dtw;
use zcoach_core::geom::Vec2;

#[derive(Args)]
pub struct DtwArgs {
    a: PathBuf,
    b: PathBuf,
    /// Sakoe-Chiba band half-width (|i - j| <= W).
    #[arg(long)]
    band: Option<usize>,
    #[arg(long)]
    json: bool,
}

/// The first two numeric columns of a CSV file as points; errors name the file and line.
fn read_points(path: &Path) -> Result<Vec<Vec2>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut points = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if line.trim().is_empty() {
            continue;
        }
        let parsed: Result<Vec<f64>, _> = fields.iter().take(2).map(|f| f.parse::<f64>()).collect();
        match parsed {
            Ok(v) if v.len() == 2 && v.iter().all(|x| x.is_finite()) => {
                points.push(Vec2::new(v[0], v[1]))
            }
            _ if n == 0 => continue, // a header
            _ => bail!(
                "{}: line {}: expected two numbers separated by a comma, got \"{line}\"",
                path.display(),
                n + 1
            ),
        }
    }
    if points.is_empty() {
        bail!("{}: no points", path.display());
    }
    Ok(points)
}

pub fn run(args: DtwArgs) -> Result<()> {
    let a = read_points(&args.a)?;
    let b = read_points(&args.b)?;
    let Some(r) = dtw(&a, &b, args.band) else {
        bail!(
            "no warping path within a band of {} for {} and {} points (needs at least {})",
            args.band.unwrap_or(0),
            a.len(),
            b.len(),
            a.len().abs_diff(b.len())
        );
    };
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "n": a.len(),
                "m": b.len(),
                "band": args.band,
                "distance": r.distance,
                "normalized": r.normalized,
            })
        );
    } else {
        println!(
            "DTW (symmetric2) {} x {} points: distance {:.6}, normalised {:.6}",
            a.len(),
            b.len(),
            r.distance,
            r.normalized
        );
    }
    Ok(())
}
