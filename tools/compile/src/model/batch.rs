//! A training batch (padded sequences with their lengths, targets and optional language
//! labels) and the noise a training pass draws (Gumbel noise for the boundaries, Gaussian
//! noise for the latents), kept apart from the pass so that a seed fixes a training run and the
//! gradient tests can hold the noise still.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal, StandardUniform};

use super::{Config, Encoding, Latent, Reconstruction};
use crate::distributions::gumbel_noise;
use crate::gemm::Real;

/// The encoder's inputs, `rows x steps` batch-major.
#[derive(Debug, Clone, PartialEq)]
pub enum Inputs<T> {
    Tokens(Vec<u32>),
    /// `rows x steps x width`.
    Features(Vec<T>),
}

/// What the decoder must reconstruct, `rows x steps` batch-major.
#[derive(Debug, Clone, PartialEq)]
pub enum Targets<T> {
    Tokens(Vec<u32>),
    /// `rows x steps x actions` and `rows x steps x states`.
    Continuous {
        actions: Vec<T>,
        states: Vec<T>,
    },
}

/// Padded sequences. Each sequence's last element (at `lengths[r] - 1`) is its end marker:
/// the last segment ends there and it is not reconstructed, as in the authors' code.
#[derive(Debug, Clone, PartialEq)]
pub struct Batch<T> {
    pub rows: usize,
    pub steps: usize,
    pub lengths: Vec<usize>,
    pub inputs: Inputs<T>,
    pub targets: Targets<T>,
    /// The language-feedback cluster of each step (`rows x steps`), for the language term.
    pub labels: Option<Vec<u32>>,
}

impl<T: Real> Batch<T> {
    /// The reference toy task's batch: the symbols are both the inputs and the targets.
    pub fn from_toy(toy: &crate::toy::ToyBatch) -> Self {
        Batch {
            rows: toy.batch,
            steps: toy.width,
            lengths: toy.lengths.clone(),
            inputs: Inputs::Tokens(toy.symbols.clone()),
            targets: Targets::Tokens(toy.symbols.clone()),
            labels: None,
        }
    }

    /// Checks the batch against the model's configuration; the message names what is wrong.
    pub fn check(&self, config: &Config) -> Result<(), String> {
        let (r, s) = (self.rows, self.steps);
        if self.lengths.len() != r {
            return Err(format!("{} lengths for {r} sequences", self.lengths.len()));
        }
        if let Some(bad) = self.lengths.iter().position(|&l| l < 2 || l > s) {
            return Err(format!(
                "sequence {bad} has length {} (at least 2, at most {s})",
                self.lengths[bad]
            ));
        }
        let expect = |what: &str, got: usize, want: usize| {
            if got == want {
                Ok(())
            } else {
                Err(format!("{what}: {got} values, expected {want}"))
            }
        };
        match (&self.inputs, config.encoding) {
            (Inputs::Tokens(t), Encoding::Tokens { vocabulary }) => {
                expect("input symbols", t.len(), r * s)?;
                if let Some(x) = t.iter().find(|&&x| x as usize >= vocabulary) {
                    return Err(format!("input symbol {x} outside 0..{vocabulary}"));
                }
            }
            (Inputs::Features(f), Encoding::Features { width }) => {
                expect("input features", f.len(), r * s * width)?;
                if let Some(k) = f.iter().position(|v| !v.to_f64().is_finite()) {
                    return Err(format!(
                        "input feature {} of step {} of sequence {} is not finite",
                        k % width,
                        k / width % s,
                        k / width / s
                    ));
                }
            }
            _ => return Err("inputs do not match the model's encoding".into()),
        }
        match (&self.targets, config.reconstruction) {
            (Targets::Tokens(t), Reconstruction::Tokens { classes }) => {
                expect("target symbols", t.len(), r * s)?;
                if let Some(x) = t.iter().find(|&&x| x as usize >= classes) {
                    return Err(format!("target symbol {x} outside 0..{classes}"));
                }
            }
            (
                Targets::Continuous { actions, states },
                Reconstruction::Continuous {
                    actions: a,
                    states: st,
                    ..
                },
            ) => {
                expect("target actions", actions.len(), r * s * a)?;
                expect("target states", states.len(), r * s * st)?;
                if actions
                    .iter()
                    .chain(states.iter())
                    .any(|v| !v.to_f64().is_finite())
                {
                    return Err("a target action or state is not finite".into());
                }
            }
            _ => return Err("targets do not match the model's reconstruction".into()),
        }
        match (&self.labels, config.language) {
            (None, None) => {}
            (Some(l), Some(lang)) => {
                expect("language labels", l.len(), r * s)?;
                if let Some(x) = l.iter().find(|&&x| x as usize >= lang.clusters) {
                    return Err(format!(
                        "language label {x} outside 0..{} clusters",
                        lang.clusters
                    ));
                }
            }
            (None, Some(_)) => return Err("the language term needs labels".into()),
            (Some(_), None) => return Err("labels given to a model without language".into()),
        }
        Ok(())
    }
}

/// The noise of one training pass: per segment, Gumbel noise over the boundary positions
/// (`rows x steps`, for all but the last segment) and the latent's noise (`rows x latent`:
/// standard normal for Gaussian latents, Gumbel for concrete ones).
#[derive(Debug, Clone, PartialEq)]
pub struct Noise<T> {
    pub gumbel: Vec<Vec<T>>,
    pub latent: Vec<Vec<T>>,
}

impl<T: Real> Noise<T> {
    pub fn draw(config: &Config, rows: usize, steps: usize, rng: &mut impl Rng) -> Self {
        let gumbel = (0..config.segments.saturating_sub(1))
            .map(|_| {
                let u: Vec<f64> = (0..rows * steps)
                    .map(|_| StandardUniform.sample(rng))
                    .collect();
                gumbel_noise(&u).into_iter().map(T::from_f64).collect()
            })
            .collect();
        let latent = (0..config.segments)
            .map(|_| match config.latent_dist {
                Latent::Gaussian => (0..rows * config.latent)
                    .map(|_| T::from_f64(StandardNormal.sample(rng)))
                    .collect(),
                Latent::Concrete { .. } => {
                    let u: Vec<f64> = (0..rows * config.latent)
                        .map(|_| StandardUniform.sample(rng))
                        .collect();
                    gumbel_noise(&u).into_iter().map(T::from_f64).collect()
                }
            })
            .collect();
        Noise { gumbel, latent }
    }
}

/// Rows `from..to` of a batch-major buffer with `per_row` values a row.
fn row_slice<V: Clone>(v: &[V], from: usize, to: usize, per_row: usize) -> Vec<V> {
    v[from * per_row..to * per_row].to_vec()
}

impl<T: Real> Batch<T> {
    /// Sequences `from..to`, with the same padded width.
    pub fn rows_between(&self, from: usize, to: usize) -> Self {
        let s = self.steps;
        let per = |v: &[T], total: usize| {
            let width = total / (self.rows * s).max(1);
            row_slice(v, from, to, s * width)
        };
        Batch {
            rows: to - from,
            steps: s,
            lengths: self.lengths[from..to].to_vec(),
            inputs: match &self.inputs {
                Inputs::Tokens(t) => Inputs::Tokens(row_slice(t, from, to, s)),
                Inputs::Features(f) => Inputs::Features(per(f, f.len())),
            },
            targets: match &self.targets {
                Targets::Tokens(t) => Targets::Tokens(row_slice(t, from, to, s)),
                Targets::Continuous { actions, states } => Targets::Continuous {
                    actions: per(actions, actions.len()),
                    states: per(states, states.len()),
                },
            },
            labels: self.labels.as_ref().map(|l| row_slice(l, from, to, s)),
        }
    }
}

impl<T: Real> Noise<T> {
    /// The noise of sequences `from..to` of a batch `rows` long.
    pub fn rows_between(&self, rows: usize, from: usize, to: usize) -> Self {
        let part = |v: &Vec<T>| row_slice(v, from, to, v.len() / rows);
        Noise {
            gumbel: self.gumbel.iter().map(part).collect(),
            latent: self.latent.iter().map(part).collect(),
        }
    }
}
