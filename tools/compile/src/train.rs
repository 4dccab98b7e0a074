//! Training: one Adam step per batch, with the batch cut into fixed shards whose gradients
//! are computed on all cores and summed in shard order, so that a seed gives the same model
//! bytes whatever the number of threads.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::adam::Adam;
use crate::denormals::flushed;
use crate::gemm::Real;
use crate::model::{Batch, CompIle, Losses, Mode, Noise, Pass};

/// Sequences per shard: big enough for the matrix kernels, small enough to spread a batch of
/// 512 over a few cores.
pub const SHARD_ROWS: usize = 256;

/// A model with its optimiser and its noise generator.
#[derive(Debug, Clone)]
pub struct Trainer<T> {
    pub model: CompIle<T>,
    adam: Adam<T>,
    rng: ChaCha8Rng,
    threads: usize,
}

impl<T: Real> Trainer<T> {
    /// `seed` fixes the noise of every step (the model carries its own initialisation seed).
    pub fn new(model: CompIle<T>, learning_rate: f64, seed: u64) -> Self {
        Trainer {
            model,
            adam: Adam::new(learning_rate),
            rng: ChaCha8Rng::seed_from_u64(seed),
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        }
    }

    /// Limits the worker threads (the result does not depend on it).
    pub fn with_threads(mut self, threads: usize) -> Self {
        self.threads = threads.max(1);
        self
    }

    /// The loss and gradient of `batch` under `noise`, shard by shard over the threads.
    pub fn loss_and_gradient(&self, batch: &Batch<T>, noise: &Noise<T>) -> (Losses, CompIle<T>) {
        let rows = batch.rows;
        let shards: Vec<(usize, usize)> = (0..rows)
            .step_by(SHARD_ROWS)
            .map(|from| (from, (from + SHARD_ROWS).min(rows)))
            .collect();
        let model = &self.model;
        let one = |&(from, to): &(usize, usize)| {
            let part = batch.rows_between(from, to);
            let part_noise = noise.rows_between(rows, from, to);
            flushed(|| {
                let pass = model.forward(&part, Mode::Train(&part_noise));
                model.gradients(&part, &pass)
            })
        };
        let results: Vec<(Losses, CompIle<T>)> = if self.threads == 1 || shards.len() == 1 {
            shards.iter().map(one).collect()
        } else {
            let workers = self.threads.min(shards.len());
            let mut slots: Vec<Option<(Losses, CompIle<T>)>> = vec![None; shards.len()];
            std::thread::scope(|scope| {
                let handles: Vec<_> = (0..workers)
                    .map(|w| {
                        let shards = &shards;
                        scope.spawn(move || {
                            (w..shards.len())
                                .step_by(workers)
                                .map(|k| (k, one(&shards[k])))
                                .collect::<Vec<_>>()
                        })
                    })
                    .collect();
                for h in handles {
                    for (k, r) in h.join().expect("a training worker panicked") {
                        slots[k] = Some(r);
                    }
                }
            });
            slots.into_iter().map(|s| s.expect("every shard")).collect()
        };
        // Each shard's loss is its mean over its rows: weight by its share of the batch.
        let mut total = self.model.zeros_like();
        let mut losses = Losses {
            total: 0.0,
            reconstruction: 0.0,
            language: 0.0,
            kl_z: 0.0,
            kl_b: 0.0,
        };
        for ((from, to), (l, mut g)) in shards.iter().zip(results) {
            let share = (to - from) as f64 / rows as f64;
            let s = T::from_f64(share);
            for t in g.tensors_mut() {
                for v in t {
                    *v = *v * s;
                }
            }
            total.add_assign(&g);
            losses.total += share * l.total;
            losses.reconstruction += share * l.reconstruction;
            losses.language += share * l.language;
            losses.kl_z += share * l.kl_z;
            losses.kl_b += share * l.kl_b;
        }
        (losses, total)
    }

    /// An evaluation pass of the current model (argmax boundaries, mean latents).
    pub fn evaluate(&self, batch: &Batch<T>) -> Pass<T> {
        flushed(|| self.model.forward(batch, Mode::Eval))
    }

    /// One training step on `batch` (already checked against the model): fresh noise, the
    /// gradient, an Adam update. Returns the step's training losses.
    pub fn step(&mut self, batch: &Batch<T>) -> Losses {
        let noise = Noise::draw(&self.model.config, batch.rows, batch.steps, &mut self.rng);
        let (losses, grads) = self.loss_and_gradient(batch, &noise);
        let grads = grads.tensors();
        let mut params: Vec<(&mut [T], &[T])> = self
            .model
            .tensors_mut()
            .into_iter()
            .zip(grads.iter().copied())
            .collect();
        self.adam.update(&mut params);
        losses
    }
}
