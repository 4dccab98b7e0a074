//! `zcoach segments ...`: CompILE skill discovery. `toy` runs the reference toy task with the
//! authors' settings (and reports what their `train.py` prints, plus the time per iteration);
//! `train` learns skills from expert laps; `show` prints a skills file.

use anyhow::Result;
use clap::{Args, Subcommand};
use std::time::Instant;
use zcoach_compile::toy::{ToyRun, train_toy};

#[derive(Subcommand)]
pub enum SegmentsCommand {
    /// The reference toy task (three runs of symbols): trains with the authors' defaults and
    /// reports training NLL and evaluation accuracy every 5 iterations, then the accuracy on a
    /// held-out batch and the time per iteration.
    Toy(ToyArgs),
}

#[derive(Args)]
pub struct ToyArgs {
    #[arg(long, default_value_t = 100)]
    iterations: usize,
    #[arg(long, default_value_t = 512)]
    batch: usize,
    #[arg(long, default_value_t = 1e-2)]
    learning_rate: f64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads (default: all cores); the result does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    #[arg(long)]
    json: bool,
}

pub fn run(command: SegmentsCommand) -> Result<()> {
    match command {
        SegmentsCommand::Toy(args) => toy(args),
    }
}

fn toy(args: ToyArgs) -> Result<()> {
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
