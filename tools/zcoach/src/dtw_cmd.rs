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
    /// The first series: a CSV file of x,y points (or one value per line).
    a: PathBuf,
    /// The second series, in the same form.
    b: PathBuf,
    /// Sakoe-Chiba band half-width (|i - j| <= W).
    #[arg(long)]
    band: Option<usize>,
    /// Run the DTW this many times and report the fastest run's time (for benchmarks against
    /// other implementations on the same files, `scripts/bench_dtw_python.py`).
    #[arg(long, default_value_t = 1)]
    repeat: usize,
    /// Print JSON instead of a table.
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
    let mut best = f64::INFINITY;
    let mut result = None;
    for _ in 0..args.repeat.max(1) {
        let start = std::time::Instant::now();
        result = dtw(&a, &b, args.band);
        best = best.min(start.elapsed().as_secs_f64());
    }
    let Some(r) = result else {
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
                "seconds": best,
                "repeat": args.repeat.max(1),
            })
        );
    } else {
        println!(
            "DTW (symmetric2) {} x {} points: distance {:.6}, normalised {:.6} ({:.2} ms{})",
            a.len(),
            b.len(),
            r.distance,
            r.normalized,
            best * 1e3,
            if args.repeat > 1 { ", fastest run" } else { "" }
        );
    }
    Ok(())
}
