//! `zcoach dtw A.csv B.csv`: the DTW distance between two trajectories (CSV, one point per
//! line, two or more numeric columns; a header line is skipped), with core's symmetric2 step
//! pattern, optionally in a Sakoe-Chiba band. For scripts, and for checking core against
//! dtw-python (`scripts/check_dtw_python.py`).

use anyhow::{Result, bail};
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

fn read_points(path: &Path) -> Result<Vec<Vec2>> {
    Ok(crate::csv_input::read_rows(path, 2)?
        .into_iter()
        .map(|r| Vec2::new(r[0], r[1]))
        .collect())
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
