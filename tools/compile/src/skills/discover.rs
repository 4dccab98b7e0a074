//! Training CompILE on expert laps, to the plateau: state+action mode with continuous actions
//! (squared error) and the state term, concrete latents (K discrete skills), M segments, the
//! language term when the dataset has labels. All laps form one batch (a study has five);
//! training stops when the smoothed loss has not improved by `min_improvement` for `patience`
//! iterations, or at `max_iterations`.

use serde::{Deserialize, Serialize};

use super::dataset::{ACTIONS, Dataset, INPUT_WIDTH, STATE};
use crate::model::{
    CompIle, Config, Encoding, Language, Latent, LengthPrior, Losses, Reconstruction,
};
use crate::train::Trainer;

/// The latent dimension with Gaussian latents (the skills are then clusters of latents).
pub const GAUSSIAN_LATENT_DIM: usize = 16;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    pub segments: usize,
    pub latents: usize,
    pub hidden: usize,
    pub learning_rate: f64,
    pub beta_b: f64,
    pub beta_z: f64,
    pub beta_s: f64,
    /// Poisson rate of segment lengths (steps); `None`: steps per lap over segments.
    pub prior_rate: Option<f64>,
    pub temp_b: f64,
    /// Temperature of concrete latents: at 1 they saturate to one-hot within a few hundred
    /// iterations on these laps and the skills stop moving; 3 keeps them soft long enough.
    pub temp_z: f64,
    /// Gaussian latents (the skills are then the k-means clusters of the segments' latent
    /// means) instead of concrete ones.
    pub gaussian: bool,
    /// Which boundaries the Poisson length prior holds.
    #[serde(default)]
    pub length_prior: LengthPrior,
    /// Weight of the language term (used when the dataset has labels).
    pub language_weight: f64,
    pub max_iterations: usize,
    pub patience: usize,
    /// Relative improvement of the smoothed loss that counts as progress.
    pub min_improvement: f64,
    pub seed: u64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            segments: 8,
            latents: 8,
            hidden: 64,
            learning_rate: 1e-3,
            beta_b: 0.1,
            beta_z: 0.1,
            beta_s: 0.1,
            prior_rate: None,
            temp_b: 5.0,
            temp_z: 3.0,
            gaussian: false,
            length_prior: LengthPrior::First,
            language_weight: 1.0,
            max_iterations: 4000,
            patience: 400,
            min_improvement: 0.005,
            seed: 1,
        }
    }
}

impl Settings {
    /// The model configuration for a dataset (`clusters`: the feedback's, for the language
    /// term).
    pub fn config(&self, dataset: &Dataset, clusters: Option<usize>) -> Config {
        let b = &dataset.batch;
        let mean_steps = b.lengths.iter().sum::<usize>() as f64 / b.rows as f64;
        Config {
            encoding: Encoding::Features { width: INPUT_WIDTH },
            reconstruction: Reconstruction::Continuous {
                actions: ACTIONS.len(),
                states: STATE.len(),
                beta_s: self.beta_s,
            },
            language: clusters.filter(|_| b.labels.is_some()).map(|c| Language {
                clusters: c,
                weight: self.language_weight,
            }),
            hidden: self.hidden,
            latent: if self.gaussian {
                GAUSSIAN_LATENT_DIM
            } else {
                self.latents
            },
            latent_dist: if self.gaussian {
                Latent::Gaussian
            } else {
                Latent::Concrete { temp: self.temp_z }
            },
            segments: self.segments,
            temp_b: self.temp_b,
            beta_b: self.beta_b,
            beta_z: self.beta_z,
            prior_rate: self
                .prior_rate
                .unwrap_or((mean_steps / self.segments as f64).max(1.0)),
            length_prior: self.length_prior,
            mask_padding: true,
        }
    }
}

/// A trained model and how training went.
#[derive(Debug, Clone)]
pub struct Discovery {
    pub model: CompIle<f32>,
    pub iterations: usize,
    /// Whether it stopped at the plateau (not at the iteration limit).
    pub plateau: bool,
    pub last: Losses,
}

/// Trains on `dataset`, calling `progress(iteration, losses)` after every step.
pub fn discover(
    dataset: &Dataset,
    config: Config,
    settings: &Settings,
    mut progress: impl FnMut(usize, &Losses),
) -> Result<Discovery, String> {
    dataset.batch.check(&config)?;
    let model = CompIle::<f32>::new(config, settings.seed);
    let mut trainer = Trainer::new(model, settings.learning_rate, settings.seed ^ 0x5eed);
    let mut smoothed: Option<f64> = None;
    let (mut best, mut best_at) = (f64::INFINITY, 0);
    let mut last = None;
    for it in 0..settings.max_iterations {
        let l = trainer.step(&dataset.batch);
        if !l.total.is_finite() {
            return Err(format!("the loss diverged at iteration {it} ({})", l.total));
        }
        let s = smoothed.map_or(l.total, |s| 0.95 * s + 0.05 * l.total);
        smoothed = Some(s);
        if !best.is_finite() || s < best - settings.min_improvement * best.abs().max(1e-9) {
            best = s;
            best_at = it;
        }
        progress(it, &l);
        last = Some(l);
        if it >= best_at + settings.patience {
            return Ok(Discovery {
                model: trainer.model,
                iterations: it + 1,
                plateau: true,
                last: l,
            });
        }
    }
    Ok(Discovery {
        model: trainer.model,
        iterations: settings.max_iterations,
        plateau: false,
        last: last.ok_or("no iterations")?,
    })
}
