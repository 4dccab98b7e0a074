//! `zcoach segments ...`: CompILE skill discovery. `toy` runs the reference toy task with the
//! authors' settings (and reports what their `train.py` prints, plus the time per iteration);
//! `train` learns skills from expert laps and writes the model and the skills file; `compare`
//! trains with and without the language term over several seeds; `show` prints a skills file.

mod compare;
mod discovery;
mod show;
mod toy;
mod train;

use anyhow::Result;
use clap::{Args, Subcommand};
use std::path::PathBuf;

#[derive(Subcommand)]
pub enum SegmentsCommand {
    /// The reference toy task (three runs of symbols): trains with the authors' defaults and
    /// reports training NLL and evaluation accuracy every 5 iterations, then the accuracy on a
    /// held-out batch and the time per iteration.
    Toy(ToyArgs),
    /// Learn skills from expert laps (recordings, e.g. from `zcoach up --input expert`),
    /// optionally guided by clustered feedback; write the model and the skills file.
    Train(TrainArgs),
    /// Train with and without the language term on the same seeds: MSE and compression ratio.
    Compare(CompareArgs),
    /// Print a skills file: every lap's segments and the latent skills.
    Show(ShowArgs),
}

#[derive(Args, Clone)]
pub struct DiscoveryArgs {
    /// Recordings holding expert laps.
    #[arg(long, required = true, num_args = 1..)]
    expert: Vec<PathBuf>,
    /// Clustered feedback (`zcoach feedback cluster`): adds the language term.
    #[arg(long)]
    feedback: Option<PathBuf>,
    /// Segments per lap, M.
    #[arg(long, default_value_t = 8)]
    segments: usize,
    /// Latent skills, K.
    #[arg(long, default_value_t = 8)]
    latents: usize,
    /// Resampling rate of the laps (Hz; the paper: 1).
    #[arg(long, default_value_t = 1.0)]
    resample: f64,
    /// Hidden units of the model's LSTMs and layers.
    #[arg(long, default_value_t = 64)]
    hidden: usize,
    /// Adam's learning rate.
    #[arg(long, default_value_t = 1e-3)]
    learning_rate: f64,
    /// Weight of the language term.
    #[arg(long, default_value_t = 1.0)]
    language_weight: f64,
    /// psi(s) = the commonest feedback cluster said within this many metres of s (0: the
    /// cluster of the nearest feedback, as the paper).
    #[arg(long, default_value_t = 0.0)]
    feedback_radius: f64,
    /// Weight of the state reconstruction.
    #[arg(long, default_value_t = 0.1)]
    beta_s: f64,
    /// Weight of the boundaries' KL against the Poisson length prior.
    #[arg(long, default_value_t = 0.1)]
    beta_b: f64,
    /// Weight of the latents' KL.
    #[arg(long, default_value_t = 0.1)]
    beta_z: f64,
    /// Gumbel-softmax temperature of the boundaries (soft boundaries keep their gradient on
    /// laps of a hundred steps, where 1 saturates them early).
    #[arg(long, default_value_t = 5.0)]
    temp_b: f64,
    /// Gumbel-softmax temperature of concrete latents (at 1 they saturate early on laps and
    /// the skills stop moving).
    #[arg(long, default_value_t = 3.0)]
    temp_z: f64,
    /// Latent distribution: concrete (K discrete skills) or gaussian (skills = k-means
    /// clusters of the segments' latent means).
    #[arg(long, value_enum, default_value = "concrete")]
    latent_dist: LatentDist,
    /// Which boundaries the Poisson length prior holds: the first (the reference), or every
    /// one (long laps, where the later boundaries otherwise bunch up).
    #[arg(long, value_enum, default_value = "first")]
    length_prior: LengthPriorArg,
    /// Poisson rate of segment lengths in steps (default: steps per lap over segments).
    #[arg(long)]
    prior_rate: Option<f64>,
    /// Most training iterations.
    #[arg(long, default_value_t = 4000)]
    max_iterations: usize,
    /// Stop when the smoothed loss has not improved by 0.5 % for this many iterations.
    #[arg(long, default_value_t = 400)]
    patience: usize,
    /// The OpenDRIVE track the recordings were made on, if not the one they name.
    #[arg(long)]
    track: Option<PathBuf>,
    /// Print the losses every N iterations (to stderr).
    #[arg(long)]
    log_every: Option<usize>,
    /// Train this many times from different seeds and keep the model with the lowest
    /// evaluation loss.
    #[arg(long, default_value_t = 1)]
    restarts: usize,
}

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum LatentDist {
    Concrete,
    Gaussian,
}

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum LengthPriorArg {
    /// The first boundary only, scaled by M (the reference).
    First,
    /// Boundary i at a Poisson((i + 1) rate) position, every boundary.
    Every,
}

#[derive(Args)]
pub struct TrainArgs {
    #[command(flatten)]
    discovery: DiscoveryArgs,
    /// Train without the language term even with --feedback (labels unused).
    #[arg(long)]
    no_language: bool,
    /// Seed of the model's initialisation and sampling.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The skills file to write.
    #[arg(long)]
    out: PathBuf,
    /// The model file to write (default: the skills file's name with `.model.json`).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
pub struct CompareArgs {
    #[command(flatten)]
    discovery: DiscoveryArgs,
    /// Seeds, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2,3")]
    seeds: Vec<u64>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
pub struct ShowArgs {
    /// A skills file (JSON) written by `zcoach segments train`.
    file: PathBuf,
    /// The circuit's OpenDRIVE file, for a file learnt on a circuit other than the embedded one:
    /// the segment boundaries are then measured against the circuit's corners.
    #[arg(long)]
    track: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
pub struct ToyArgs {
    /// Training iterations.
    #[arg(long, default_value_t = 100)]
    iterations: usize,
    /// Sequences per batch.
    #[arg(long, default_value_t = 512)]
    batch: usize,
    /// Adam's learning rate.
    #[arg(long, default_value_t = 1e-2)]
    learning_rate: f64,
    /// Seed of the model's initialisation and sampling.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads (default: all cores); the result does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn run(command: SegmentsCommand) -> Result<()> {
    match command {
        SegmentsCommand::Toy(args) => toy::toy(args),
        SegmentsCommand::Train(args) => train::train(args),
        SegmentsCommand::Compare(args) => compare::compare(args),
        SegmentsCommand::Show(args) => show::show(args),
    }
}
