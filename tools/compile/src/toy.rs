//! The reference toy task of CompILE (Kipf et al., 2019; `generate_toy_data` of the authors'
//! code): each sequence is three runs of distinct symbols, `[a]*f1 + [b]*f2 + [c]*f3 + [EOS]`,
//! with `a, b, c` drawn without replacement from `1..=5`, each run length from `1..=4`, and
//! EOS = 0. A batch pads its sequences with 0 to the longest (as `pad_sequence` does) and keeps
//! the lengths (EOS included) and the true run lengths, the segmentation the model must find.

use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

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
}
