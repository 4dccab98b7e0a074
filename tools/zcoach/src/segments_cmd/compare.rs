//! `zcoach segments compare`: trains with and without the language term on the same seeds
//! and compares them (paired t-tests).

use anyhow::{Result, bail};
use serde::Serialize;
use std::collections::BTreeMap;

use super::CompareArgs;
use super::discovery::{inputs, train_once};
use zcoach_core::analysis::stats::{TTest, mean_sd, paired_t};

#[derive(Serialize)]
struct CompareRow {
    seed: u64,
    language: bool,
    reconstruction_mse: f64,
    compression_ratio: f64,
    boundaries_near_changes: f64,
    iterations: usize,
    seconds: f64,
}

pub(super) fn compare(a: CompareArgs) -> Result<()> {
    let inputs = inputs(&a.discovery)?;
    if inputs.feedback.is_none() {
        bail!("compare needs --feedback (the language term's labels)");
    }
    let mut rows = Vec::new();
    for &seed in &a.seeds {
        for language in [false, true] {
            let t = train_once(&inputs, &a.discovery, seed, language, "training")?;
            rows.push(CompareRow {
                seed,
                language,
                reconstruction_mse: t.mse,
                compression_ratio: t.compression,
                boundaries_near_changes: t.alignment.0,
                iterations: t.discovery.iterations,
                seconds: t.seconds,
            });
        }
    }
    // Per seed in `--seeds` order, so that the two conditions pair by index.
    let values = |language: bool, f: fn(&CompareRow) -> f64| -> Vec<f64> {
        rows.iter()
            .filter(|r| r.language == language)
            .map(f)
            .collect()
    };
    let mse = |r: &CompareRow| r.reconstruction_mse;
    let compression = |r: &CompareRow| r.compression_ratio;
    let paired = [
        (
            "reconstruction_mse",
            Paired::of(&values(true, mse), &values(false, mse)),
        ),
        (
            "compression_ratio",
            Paired::of(&values(true, compression), &values(false, compression)),
        ),
    ];
    if a.json {
        let paired: BTreeMap<&str, &Paired> = paired.iter().map(|(n, p)| (*n, p)).collect();
        println!("{}", serde_json::json!({"runs": rows, "paired": paired}));
        return Ok(());
    }
    println!("seed  language  MSE     compression  near changes  iterations  seconds");
    for r in &rows {
        println!(
            "{:>4}  {:<8}  {:.4}  {:>11.3}  {:>11.0}%  {:>10}  {:>7.1}",
            r.seed,
            if r.language { "with" } else { "without" },
            r.reconstruction_mse,
            r.compression_ratio,
            100.0 * r.boundaries_near_changes,
            r.iterations,
            r.seconds
        );
    }
    for language in [false, true] {
        println!(
            "mean {:<8}  MSE {}, compression {} ({} seeds)",
            if language { "with" } else { "without" },
            mean_pm(&values(language, mse), 4),
            mean_pm(&values(language, compression), 3),
            a.seeds.len()
        );
    }
    for (name, p) in paired {
        match p.test {
            Some(t) => println!(
                "paired over the seeds, with - without: {name} {:+.4}, t = {:.3}, df = {}, p = {:.4}",
                p.mean_difference, t.t, t.df, t.p
            ),
            None => println!(
                "paired over the seeds, with - without: {name} {:+.4} (no t-test: fewer than two seeds or no spread)",
                p.mean_difference
            ),
        }
    }
    Ok(())
}

/// `mean +- sd` over the seeds (the mean alone for one seed).
fn mean_pm(x: &[f64], decimals: usize) -> String {
    match mean_sd(x) {
        Some((m, sd)) => format!("{m:.decimals$} +- {sd:.decimals$}"),
        None => x
            .first()
            .map_or_else(String::new, |m| format!("{m:.decimals$}")),
    }
}

/// With minus without on the same seeds: the mean difference and Student's paired t-test.
#[derive(Serialize)]
struct Paired {
    mean_difference: f64,
    test: Option<TTest>,
}

impl Paired {
    fn of(with: &[f64], without: &[f64]) -> Paired {
        let n = with.len().max(1) as f64;
        Paired {
            mean_difference: with.iter().zip(without).map(|(a, b)| a - b).sum::<f64>() / n,
            test: paired_t(with, without),
        }
    }
}
