//! `zcoach segments toy`: the reference toy task with the authors' settings, what their
//! `train.py` prints and the time per iteration.

use anyhow::Result;
use std::time::Instant;

use super::ToyArgs;
use zcoach_compile::toy::{ToyRun, train_toy};

pub(super) fn toy(args: ToyArgs) -> Result<()> {
    anyhow::ensure!(args.iterations > 0, "--iterations must be at least 1");
    anyhow::ensure!(args.batch > 0, "--batch must be at least 1");
    let run = ToyRun {
        iterations: args.iterations,
        batch: args.batch,
        learning_rate: args.learning_rate,
        seed: args.seed,
        ..ToyRun::default()
    };
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let json = args.json;
    let start = Instant::now();
    let report = train_toy(run, threads, |log| {
        if !json {
            println!(
                "step: {}, nll_train: {:.6}, rec_acc_eval: {:.3}",
                log.step, log.nll_train, log.rec_acc_eval
            );
        }
    });
    let seconds = start.elapsed().as_secs_f64();
    let per_iteration = seconds / run.iterations as f64;
    if json {
        println!(
            "{}",
            serde_json::json!({
                "iterations": run.iterations,
                "batch": run.batch,
                "seed": run.seed,
                "threads": threads,
                "held_out_accuracy": report.held_out_accuracy,
                "exact_segmentations": report.exact_segmentations,
                "seconds": seconds,
                "seconds_per_iteration": per_iteration,
                "log": report.logs.iter().map(|l| serde_json::json!({
                    "step": l.step, "nll_train": l.nll_train, "rec_acc_eval": l.rec_acc_eval,
                })).collect::<Vec<_>>(),
            })
        );
    } else {
        println!(
            "held-out batch (evaluation mode): reconstruction accuracy {:.4}, segments exactly \
             right {:.1}%",
            report.held_out_accuracy,
            100.0 * report.exact_segmentations
        );
        println!(
            "{} iterations in {:.2} s: {:.1} ms per iteration ({threads} threads)",
            run.iterations,
            seconds,
            per_iteration * 1e3
        );
    }
    Ok(())
}
