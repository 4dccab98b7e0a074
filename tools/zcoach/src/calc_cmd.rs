//! `zcoach welch A.csv B.csv [--paired]` and `zcoach spectrum X.csv --dt S`: core's statistics and
//! steering spectrum on plain numbers, for scripts and for the CI checks against scipy and
//! numpy (`scripts/check_stats_python.py`).

use crate::csv_input::read_column;
use anyhow::{Result, bail};
use clap::Args;
use std::path::PathBuf;
use zcoach_core::analysis::spectrum::amplitude_spectrum;
use zcoach_core::analysis::stats::{mean_interval, paired_t, welch};

#[derive(Args)]
pub struct WelchArgs {
    /// One value per line (first column).
    a: PathBuf,
    /// The second sample, in the same form.
    b: PathBuf,
    /// Student's paired t-test instead (line k of A paired with line k of B; equal lengths).
    #[arg(long)]
    paired: bool,
    /// Level of the confidence intervals of the two means.
    #[arg(long, default_value_t = 0.95)]
    level: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn welch_run(args: WelchArgs) -> Result<()> {
    if !(args.level > 0.0 && args.level < 1.0) {
        bail!("--level must be in (0, 1), got {}", args.level);
    }
    let a = read_column(&args.a)?;
    let b = read_column(&args.b)?;
    if args.paired && a.len() != b.len() {
        bail!(
            "--paired needs as many values in {} ({}) as in {} ({})",
            args.a.display(),
            a.len(),
            args.b.display(),
            b.len()
        );
    }
    let (test, name) = if args.paired {
        (paired_t(&a, &b), "Paired t")
    } else {
        (welch(&a, &b), "Welch's t")
    };
    let (Some(w), Some(ia), Some(ib)) = (
        test,
        mean_interval(&a, args.level),
        mean_interval(&b, args.level),
    ) else {
        bail!("{name}-test needs at least two values per group and some variance");
    };
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "t": w.t, "df": w.df, "p": w.p,
                "a": {"n": a.len(), "mean": ia.mean, "low": ia.low, "high": ia.high},
                "b": {"n": b.len(), "mean": ib.mean, "low": ib.low, "high": ib.high},
            })
        );
    } else {
        println!(
            "{name} = {:.4}, df = {:.2}, two-sided p = {:.4}",
            w.t, w.df, w.p
        );
        for (name, n, i) in [("A", a.len(), ia), ("B", b.len(), ib)] {
            println!(
                "{name}: n = {n}, mean {:.4}, {:.0} % interval [{:.4}, {:.4}]",
                i.mean,
                args.level * 100.0,
                i.low,
                i.high
            );
        }
    }
    Ok(())
}

#[derive(Args)]
pub struct SpectrumArgs {
    /// One sample per line (first column), uniformly sampled.
    signal: PathBuf,
    /// Sample period (s): 0.05 for the study's 20 Hz ticks.
    #[arg(long, default_value_t = 0.05)]
    dt: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn spectrum_run(args: SpectrumArgs) -> Result<()> {
    if !(args.dt.is_finite() && args.dt > 0.0) {
        bail!("--dt must be a positive number of seconds, got {}", args.dt);
    }
    let x = read_column(&args.signal)?;
    let s = amplitude_spectrum(&x, args.dt);
    if args.json {
        println!(
            "{}",
            serde_json::json!({"frequency": s.frequency, "amplitude": s.amplitude})
        );
    } else {
        println!("frequency (Hz)  amplitude");
        for (f, a) in s.frequency.iter().zip(&s.amplitude) {
            println!("{f:>14.4}  {a:.6}");
        }
    }
    Ok(())
}
