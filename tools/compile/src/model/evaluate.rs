//! What an evaluation pass tells: where the segments end, and how well the segments'
//! predictions reconstruct the sequence (the authors' `get_reconstruction_accuracy` for
//! tokens; the mean squared error of the actions for trajectories).

use super::forward::{Pass, argmax};
use super::{Batch, CompIle, Reconstruction, Targets};
use crate::gemm::Real;

impl<T: Real> CompIle<T> {
    /// Each sequence's segment ends (exclusive), one per segment: the argmax of each
    /// segment's boundary, never before the previous end (as the authors clip it); the last is
    /// the end marker, so the segments cover the sequence without it.
    pub fn boundaries(&self, pass: &Pass<T>) -> Vec<Vec<usize>> {
        let s = pass.steps;
        (0..pass.rows)
            .map(|r| {
                let mut prev = 0;
                pass.segments
                    .iter()
                    .map(|sp| {
                        prev = prev.max(argmax(&sp.b[r * s..(r + 1) * s]));
                        prev
                    })
                    .collect()
            })
            .collect()
    }

    /// The fraction of each sequence's steps (end marker excluded) whose symbol is the argmax
    /// of its segment's prediction, averaged over sequences (tokens only).
    pub fn reconstruction_accuracy(&self, batch: &Batch<T>, pass: &Pass<T>) -> f64 {
        let (Targets::Tokens(targets), Reconstruction::Tokens { classes }) =
            (&batch.targets, self.config.reconstruction)
        else {
            panic!("reconstruction accuracy is for tokens")
        };
        let width = self.config.output_width();
        let ends = self.boundaries(pass);
        let mut total = 0.0;
        for (r, ends) in ends.iter().enumerate() {
            let (mut start, mut hits) = (0, 0usize);
            for (seg, &end) in ends.iter().enumerate() {
                let pred = &pass.segments[seg].prediction[r * width..r * width + classes];
                let symbol = argmax(pred) as u32;
                hits += (start..end)
                    .filter(|&t| targets[r * batch.steps + t] == symbol)
                    .count();
                start = end;
            }
            total += if start == 0 {
                0.0
            } else {
                hits as f64 / start as f64
            };
        }
        total / pass.rows as f64
    }

    /// The mean squared error of the actions, each step predicted by its segment, over all
    /// steps of all sequences (end markers excluded; trajectories only).
    pub fn action_mse(&self, batch: &Batch<T>, pass: &Pass<T>) -> f64 {
        let (Targets::Continuous { actions, .. }, Reconstruction::Continuous { actions: a, .. }) =
            (&batch.targets, self.config.reconstruction)
        else {
            panic!("action MSE is for trajectories")
        };
        let width = self.config.output_width();
        let (mut sum, mut n) = (0.0, 0usize);
        for (r, ends) in self.boundaries(pass).iter().enumerate() {
            let mut start = 0;
            for (seg, &end) in ends.iter().enumerate() {
                let pred = &pass.segments[seg].prediction[r * width..r * width + a];
                for t in start..end {
                    let at = (r * batch.steps + t) * a;
                    for k in 0..a {
                        let d = (pred[k] - actions[at + k]).to_f64();
                        sum += d * d;
                    }
                    n += a;
                }
                start = end;
            }
        }
        if n == 0 { 0.0 } else { sum / n as f64 }
    }
}
