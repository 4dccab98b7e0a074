//! The CompILE model (Kipf et al., ICML 2019) with Z-COACH's language term (the paper's eq. 2):
//! its configuration and parameters. The forward pass is in [`forward`], the loss and its
//! gradient in [`objective`], the evaluation-mode read-outs (boundaries, accuracy, MSE) in
//! [`evaluate`]. The structure follows the authors' `modules.py`: an embedding, one LSTM cell
//! run once per segment under a mask, a boundary head and a latent head on its outputs, and an
//! MLP decoder from each segment's latent.

pub mod batch;
pub mod evaluate;
pub mod forward;
pub mod objective;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, Uniform};

use crate::gemm::Real;
use crate::layers::{Embedding, Linear};
use crate::lstm::Lstm;

pub use batch::{Batch, Inputs, Noise, Targets};
pub use forward::{Mode, Pass};
pub use objective::Losses;

/// What the encoder reads at each step.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Encoding {
    /// Symbols `0..vocabulary`, embedded (the toy task; 0 is EOS and padding).
    Tokens { vocabulary: usize },
    /// A feature vector per step (state and action), through a dense layer.
    Features { width: usize },
}

/// What the decoder reconstructs from a segment's latent, at every step of the segment.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Reconstruction {
    /// The step's symbol, by softmax cross-entropy.
    Tokens { classes: usize },
    /// The step's actions by squared error, and its state by squared error weighted
    /// `beta_s` (the motor-teaching follow-up's state term).
    Continuous {
        actions: usize,
        states: usize,
        beta_s: f64,
    },
}

impl Reconstruction {
    fn width(&self) -> usize {
        match *self {
            Reconstruction::Tokens { classes } => classes,
            Reconstruction::Continuous {
                actions, states, ..
            } => actions + states,
        }
    }
}

/// The paper's addition: the decoder also predicts each step's language-feedback cluster
/// psi(s), by cross-entropy weighted `weight`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Language {
    pub clusters: usize,
    pub weight: f64,
}

/// The latents' distribution, as the authors' `--latent-dist`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Latent {
    /// Gaussian, against N(0, I); evaluation takes the mean.
    Gaussian,
    /// Concrete (Gumbel-softmax) over `latent` discrete skills at temperature `temp`, against
    /// the uniform prior; evaluation takes the argmax. `p_{z,i}` is the softmax of the logits.
    Concrete { temp: f64 },
}

/// The Poisson prior on segment lengths. The reference puts it on the first boundary only
/// (scaled by M), which leaves the later boundaries free: on long laps they bunch up and one
/// segment takes the rest of the lap. `Every` holds boundary i (0-based) to where i + 1
/// Poisson(rate) lengths end, a Poisson((i + 1) rate) over positions, for every boundary that is
/// sampled (all segments but the last), scaled by M / (M - 1) so that the term weighs as much
/// as the reference's when every boundary fits its prior alike.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum LengthPrior {
    #[default]
    First,
    Every,
}

/// One boundary held by the length prior: the segment whose boundary it is, the Poisson rate
/// of its position and the weight of its KL in the loss (before beta_b).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryPrior {
    pub segment: usize,
    pub rate: f64,
    pub weight: f64,
}

/// Everything that fixes the model's shape and loss.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Config {
    pub encoding: Encoding,
    pub reconstruction: Reconstruction,
    pub language: Option<Language>,
    pub hidden: usize,
    /// Latent dimension (the number of skills for concrete latents).
    pub latent: usize,
    pub latent_dist: Latent,
    /// Segments per sequence, M.
    pub segments: usize,
    /// Gumbel-softmax temperature of the boundaries.
    pub temp_b: f64,
    pub beta_b: f64,
    pub beta_z: f64,
    /// Poisson rate of the segment-length prior.
    pub prior_rate: f64,
    /// Which boundaries the length prior holds (older model files: the first, as the reference).
    #[serde(default)]
    pub length_prior: LengthPrior,
    /// Keep boundaries out of the padding after a sequence's end. The authors' code leaves
    /// this as a TODO (boundaries may land in padding); the toy settings follow them.
    pub mask_padding: bool,
}

impl Config {
    /// The reference toy task's settings (`train.py`'s defaults): 5 symbols plus EOS,
    /// hidden 64, latent 32, 3 segments, temperature 1, beta_b = beta_z = 0.1, rate 3.
    pub fn toy() -> Self {
        let vocabulary = crate::toy::SYMBOLS as usize + 1;
        Config {
            encoding: Encoding::Tokens { vocabulary },
            reconstruction: Reconstruction::Tokens {
                classes: vocabulary,
            },
            language: None,
            hidden: 64,
            latent: 32,
            latent_dist: Latent::Gaussian,
            segments: crate::toy::SEGMENTS,
            temp_b: 1.0,
            beta_b: 0.1,
            beta_z: 0.1,
            prior_rate: 3.0,
            length_prior: LengthPrior::First,
            mask_padding: false,
        }
    }

    /// The boundaries the length prior holds, each with its prior and weight.
    pub fn boundary_priors(&self) -> Vec<BoundaryPrior> {
        let m = self.segments;
        if m < 2 {
            return Vec::new();
        }
        match self.length_prior {
            LengthPrior::First => vec![BoundaryPrior {
                segment: 0,
                rate: self.prior_rate,
                weight: m as f64,
            }],
            LengthPrior::Every => (0..m - 1)
                .map(|i| BoundaryPrior {
                    segment: i,
                    rate: (i + 1) as f64 * self.prior_rate,
                    weight: m as f64 / (m - 1) as f64,
                })
                .collect(),
        }
    }

    /// The latent head's output width: mean and log-variance, or one logit per skill.
    pub fn latent_logits(&self) -> usize {
        match self.latent_dist {
            Latent::Gaussian => 2 * self.latent,
            Latent::Concrete { .. } => self.latent,
        }
    }

    /// The decoder's output width: the reconstruction, then the language clusters.
    pub fn output_width(&self) -> usize {
        self.reconstruction.width() + self.language.map_or(0, |l| l.clusters)
    }
}

/// The step's input layer.
#[derive(Debug, Clone, PartialEq)]
pub enum Embed<T> {
    Tokens(Embedding<T>),
    Features(Linear<T>),
}

/// The model's parameters. A gradient has the same shape and is the same type.
#[derive(Debug, Clone, PartialEq)]
pub struct CompIle<T> {
    pub config: Config,
    pub embed: Embed<T>,
    pub lstm: Lstm<T>,
    pub head_b1: Linear<T>,
    pub head_b2: Linear<T>,
    pub head_z1: Linear<T>,
    pub head_z2: Linear<T>,
    pub decode1: Linear<T>,
    pub decode2: Linear<T>,
}

/// A dense layer initialised as PyTorch's `nn.Linear` is: weights and biases uniform in
/// `+-1/sqrt(input)`.
fn linear<T: Real>(input: usize, output: usize, rng: &mut ChaCha8Rng) -> Linear<T> {
    let bound = 1.0 / (input as f64).sqrt();
    let u = Uniform::new_inclusive(-bound, bound).expect("a finite bound");
    let mut l = Linear::new(input, output, || T::from_f64(u.sample(rng)));
    for b in &mut l.b {
        *b = T::from_f64(u.sample(rng));
    }
    l
}

impl<T: Real> CompIle<T> {
    /// A model initialised from `seed` the way PyTorch initialises the authors' layers
    /// (embedding N(0, 1), LSTM cell uniform in `+-1/sqrt(hidden)`, dense layers as
    /// [`linear`]).
    pub fn new(config: Config, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let h = config.hidden;
        let embed = match config.encoding {
            Encoding::Tokens { vocabulary } => {
                let normal = Normal::new(0.0, 1.0).expect("unit variance");
                Embed::Tokens(Embedding::new(vocabulary, h, || {
                    T::from_f64(normal.sample(&mut rng))
                }))
            }
            Encoding::Features { width } => Embed::Features(linear(width, h, &mut rng)),
        };
        let bound = 1.0 / (h as f64).sqrt();
        let u = Uniform::new_inclusive(-bound, bound).expect("a finite bound");
        let lstm = Lstm::new(h, h, || T::from_f64(u.sample(&mut rng)));
        CompIle {
            config,
            embed,
            lstm,
            head_b1: linear(h, h, &mut rng),
            head_b2: linear(h, 1, &mut rng),
            head_z1: linear(h, h, &mut rng),
            head_z2: linear(h, config.latent_logits(), &mut rng),
            decode1: linear(config.latent, h, &mut rng),
            decode2: linear(h, config.output_width(), &mut rng),
        }
    }

    /// A model of the same shape with every parameter zero (a gradient accumulator).
    pub fn zeros_like(&self) -> Self {
        let mut z = self.clone();
        for t in z.tensors_mut() {
            t.fill(T::ZERO);
        }
        z
    }

    /// Every parameter tensor, in a fixed order.
    pub fn tensors(&self) -> Vec<&[T]> {
        let mut v: Vec<&[T]> = match &self.embed {
            Embed::Tokens(e) => vec![&e.table],
            Embed::Features(l) => vec![&l.w, &l.b],
        };
        v.extend([&self.lstm.w_x[..], &self.lstm.w_h, &self.lstm.b]);
        for l in self.dense() {
            v.extend([&l.w[..], &l.b]);
        }
        v
    }

    /// [`tensors`](Self::tensors), mutable, in the same order.
    pub fn tensors_mut(&mut self) -> Vec<&mut [T]> {
        let mut v: Vec<&mut [T]> = match &mut self.embed {
            Embed::Tokens(e) => vec![&mut e.table],
            Embed::Features(l) => vec![&mut l.w, &mut l.b],
        };
        v.extend([&mut self.lstm.w_x[..], &mut self.lstm.w_h, &mut self.lstm.b]);
        for l in [
            &mut self.head_b1,
            &mut self.head_b2,
            &mut self.head_z1,
            &mut self.head_z2,
            &mut self.decode1,
            &mut self.decode2,
        ] {
            v.extend([&mut l.w[..], &mut l.b]);
        }
        v
    }

    fn dense(&self) -> [&Linear<T>; 6] {
        [
            &self.head_b1,
            &self.head_b2,
            &self.head_z1,
            &self.head_z2,
            &self.decode1,
            &self.decode2,
        ]
    }

    /// Adds `other` (same shape) into `self`, tensor by tensor.
    pub fn add_assign(&mut self, other: &Self) {
        for (a, b) in self.tensors_mut().into_iter().zip(other.tensors()) {
            for (x, y) in a.iter_mut().zip(b) {
                *x += *y;
            }
        }
    }

    /// The number of parameters.
    pub fn parameter_count(&self) -> usize {
        self.tensors().iter().map(|t| t.len()).sum()
    }
}

#[cfg(test)]
mod tests;
