//! The reference toy task of CompILE (Kipf et al., 2019; `generate_toy_data` of the authors'
//! code): each sequence is three runs of distinct symbols, `[a]*f1 + [b]*f2 + [c]*f3 + [EOS]`,
//! with `a, b, c` drawn without replacement from `1..=5`, each run length from `1..=4`, and
//! EOS = 0. A batch pads its sequences with 0 to the longest (as `pad_sequence` does) and keeps
//! the lengths (EOS included) and the true run lengths, the segmentation the model must find.

use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::model::{Batch, CompIle, Config};
use crate::train::Trainer;

/// Symbols a sequence draws from (`1..=SYMBOLS`); the model's vocabulary adds EOS/padding.
pub const SYMBOLS: u32 = 5;
/// Runs per sequence.
pub const SEGMENTS: usize = 3;
/// Longest run.
pub const MAX_RUN: usize = 4;
/// The end-of-sequence and padding symbol.
pub const EOS: u32 = 0;

#[derive(Debug, Clone, PartialEq)]
pub struct ToyBatch {
    /// `batch x width` symbols, row-major, padded with [`EOS`].
    pub symbols: Vec<u32>,
    pub batch: usize,
    pub width: usize,
    /// Each sequence's length, EOS included.
    pub lengths: Vec<usize>,
    /// Each sequence's run lengths.
    pub runs: Vec<[usize; SEGMENTS]>,
}

impl ToyBatch {
    /// A seeded batch of `batch` sequences.
    pub fn generate(batch: usize, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut seqs = Vec::with_capacity(batch);
        let mut runs = Vec::with_capacity(batch);
        for _ in 0..batch {
            let mut pool: Vec<u32> = (1..=SYMBOLS).collect();
            pool.shuffle(&mut rng);
            let mut seq = Vec::new();
            let mut r = [0; SEGMENTS];
            for (k, run) in r.iter_mut().enumerate() {
                *run = rng.random_range(1..=MAX_RUN);
                seq.extend(std::iter::repeat_n(pool[k], *run));
            }
            seq.push(EOS);
            seqs.push(seq);
            runs.push(r);
        }
        let width = seqs.iter().map(Vec::len).max().unwrap_or(0);
        let mut symbols = vec![EOS; batch * width];
        for (row, s) in seqs.iter().enumerate() {
            symbols[row * width..row * width + s.len()].copy_from_slice(s);
        }
        ToyBatch {
            symbols,
            batch,
            width,
            lengths: seqs.iter().map(Vec::len).collect(),
            runs,
        }
    }

    /// Sequence `row` without padding (EOS included).
    pub fn sequence(&self, row: usize) -> &[u32] {
        &self.symbols[row * self.width..row * self.width + self.lengths[row]]
    }
}

/// The reference training run's settings (`train.py`'s defaults) and the seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToyRun {
    pub iterations: usize,
    pub batch: usize,
    pub learning_rate: f64,
    /// Evaluate (and report) every this many iterations, as the reference's `--log-interval`.
    pub log_interval: usize,
    pub seed: u64,
}

impl Default for ToyRun {
    fn default() -> Self {
        ToyRun {
            iterations: 100,
            batch: 512,
            learning_rate: 1e-2,
            log_interval: 5,
            seed: 1,
        }
    }
}

/// What a logged iteration reports, as the reference prints it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToyLog {
    pub step: usize,
    /// The training pass's reconstruction NLL (before the update).
    pub nll_train: f64,
    /// Evaluation-mode reconstruction accuracy on the same batch after the update.
    pub rec_acc_eval: f64,
}

/// The end of a run: accuracy in evaluation mode on a fresh batch the model never saw, and the
/// share of its sequences whose three segments are exactly the true runs.
#[derive(Debug, Clone, PartialEq)]
pub struct ToyReport {
    pub held_out_accuracy: f64,
    pub exact_segmentations: f64,
    pub logs: Vec<ToyLog>,
    pub model: CompIle<f32>,
}

/// A batch seed for iteration `step` of a run seeded `seed` (`u64::MAX` is the held-out one).
fn batch_seed(seed: u64, step: u64) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ step
}

/// Trains CompILE on the toy task as the reference's `train.py` does (a fresh batch each
/// iteration, f32), calling `log` every `log_interval` iterations.
pub fn train_toy(run: ToyRun, threads: usize, mut log: impl FnMut(&ToyLog)) -> ToyReport {
    let config = Config::toy();
    let model = CompIle::<f32>::new(config, run.seed);
    let mut trainer =
        Trainer::new(model, run.learning_rate, run.seed.wrapping_add(1)).with_threads(threads);
    let mut logs = Vec::new();
    for step in 0..run.iterations {
        let toy = ToyBatch::generate(run.batch, batch_seed(run.seed, step as u64));
        let batch = Batch::from_toy(&toy);
        let losses = trainer.step(&batch);
        if step % run.log_interval.max(1) == 0 {
            let pass = trainer.evaluate(&batch);
            let entry = ToyLog {
                step,
                nll_train: losses.reconstruction,
                rec_acc_eval: trainer.model.reconstruction_accuracy(&batch, &pass),
            };
            log(&entry);
            logs.push(entry);
        }
    }
    let toy = ToyBatch::generate(run.batch, batch_seed(run.seed, u64::MAX));
    let batch = Batch::from_toy(&toy);
    let pass = trainer.evaluate(&batch);
    let held_out_accuracy = trainer.model.reconstruction_accuracy(&batch, &pass);
    let exact = trainer
        .model
        .boundaries(&pass)
        .iter()
        .zip(&toy.runs)
        .filter(|(ends, runs)| {
            ends[0] == runs[0]
                && ends[1] == runs[0] + runs[1]
                && ends[2] == runs.iter().sum::<usize>()
        })
        .count();
    ToyReport {
        held_out_accuracy,
        exact_segmentations: exact as f64 / toy.batch as f64,
        logs,
        model: trainer.model,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sequences_are_three_runs_of_distinct_symbols_then_eos() {
        let b = ToyBatch::generate(512, 1);
        assert_eq!(b.width, b.lengths.iter().copied().max().unwrap());
        assert!(b.width <= SEGMENTS * MAX_RUN + 1);
        let mut seen_runs = std::collections::BTreeSet::new();
        for row in 0..b.batch {
            let s = b.sequence(row);
            assert_eq!(*s.last().unwrap(), EOS);
            let body = &s[..s.len() - 1];
            // Split into runs of equal symbols: exactly the recorded ones, all distinct.
            let mut runs: Vec<(u32, usize)> = Vec::new();
            for &x in body {
                match runs.last_mut() {
                    Some((y, n)) if *y == x => *n += 1,
                    _ => runs.push((x, 1)),
                }
            }
            assert_eq!(runs.iter().map(|r| r.1).collect::<Vec<_>>(), b.runs[row]);
            let mut symbols: Vec<u32> = runs.iter().map(|r| r.0).collect();
            assert!(symbols.iter().all(|x| (1..=SYMBOLS).contains(x)));
            symbols.sort();
            symbols.dedup();
            assert_eq!(symbols.len(), SEGMENTS);
            // Padding is EOS.
            assert!(
                b.symbols[row * b.width + s.len()..(row + 1) * b.width]
                    .iter()
                    .all(|&x| x == EOS)
            );
            seen_runs.extend(b.runs[row]);
        }
        assert_eq!(
            seen_runs,
            (1..=MAX_RUN).collect(),
            "every run length occurs"
        );
        // Seeded: the same seed gives the same batch, another seed another.
        assert_eq!(ToyBatch::generate(512, 1), b);
        assert_ne!(ToyBatch::generate(512, 2), b);
    }

    #[test]
    fn compile_learns_the_toy_task_as_the_reference_does() {
        // The reference's settings: 100 iterations of 512 fresh sequences, lr 1e-2.
        let report = train_toy(ToyRun::default(), 2, |_| {});
        assert!(
            report.held_out_accuracy >= 0.99,
            "evaluation accuracy {} on a held-out batch",
            report.held_out_accuracy
        );
        assert!(report.logs.len() == 20 && report.logs[0].rec_acc_eval < 0.9);
        assert!(
            report.exact_segmentations > 0.9,
            "segments found exactly: {}",
            report.exact_segmentations
        );
    }
}
