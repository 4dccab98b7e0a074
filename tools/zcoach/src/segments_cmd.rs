//! `zcoach segments ...`: CompILE skill discovery. `toy` runs the reference toy task with the
//! authors' settings (and reports what their `train.py` prints, plus the time per iteration);
//! `train` learns skills from expert laps and writes the model and the skills file; `compare`
//! trains with and without the language term over several seeds; `show` prints a skills file.

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;
use zcoach_compile::model::LengthPrior;
use zcoach_compile::skills::dataset::{Dataset, Lap};
use zcoach_compile::skills::discover::{Discovery, Settings, discover};
use zcoach_compile::skills::model_file::ModelFile;
use zcoach_compile::skills::readout::{
    Readout, boundary_alignment, compression_ratio, latent_clusters, read_out, reconstruction_mse,
    skills_file,
};

/// |curvature| above which the track is in a corner (1/m: a radius under 200 m), for the
/// boundary alignment report.
const CORNER_CURVATURE: f64 = 0.005;
use zcoach_compile::toy::{ToyRun, train_toy};
use zcoach_core::analysis::stats::{TTest, mean_sd, paired_t};
use zcoach_core::feedback::file::FeedbackFile;
use zcoach_core::feedback::labels::FeedbackMap;
use zcoach_core::geom::Vec2;
use zcoach_core::protocol::SkillsFile;
use zcoach_core::track::Track;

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
        SegmentsCommand::Toy(args) => toy(args),
        SegmentsCommand::Train(args) => train(args),
        SegmentsCommand::Compare(args) => compare(args),
        SegmentsCommand::Show(args) => show(args),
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

/// The inputs of a discovery run: laps and (optionally) feedback, checked.
struct Inputs {
    track: Track,
    laps: Vec<Lap>,
    feedback: Option<FeedbackFile>,
}

fn inputs(a: &DiscoveryArgs) -> Result<Inputs> {
    let (track, laps) = crate::expert_laps::read(&a.expert, a.track.as_deref())?;
    let feedback = match &a.feedback {
        None => None,
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read feedback file {}", p.display()))?;
            let f =
                FeedbackFile::parse(&p.display().to_string(), &text).map_err(anyhow::Error::msg)?;
            if !f.track.matches(&track.id()) {
                bail!(
                    "feedback file {}: given on {}, but the expert laps are on {}",
                    p.display(),
                    f.track,
                    track.id()
                );
            }
            Some(f)
        }
    };
    Ok(Inputs {
        track,
        laps,
        feedback,
    })
}

fn settings(a: &DiscoveryArgs, seed: u64) -> Result<Settings> {
    if a.segments < 2 || a.latents < 1 {
        bail!("--segments must be at least 2 and --latents at least 1");
    }
    if !(a.feedback_radius.is_finite() && a.feedback_radius >= 0.0) {
        bail!(
            "--feedback-radius must be a distance in metres, 0 or more (got {})",
            a.feedback_radius
        );
    }
    Ok(Settings {
        segments: a.segments,
        latents: a.latents,
        hidden: a.hidden,
        learning_rate: a.learning_rate,
        beta_s: a.beta_s,
        beta_b: a.beta_b,
        beta_z: a.beta_z,
        temp_b: a.temp_b,
        temp_z: a.temp_z,
        gaussian: matches!(a.latent_dist, LatentDist::Gaussian),
        length_prior: match a.length_prior {
            LengthPriorArg::First => LengthPrior::First,
            LengthPriorArg::Every => LengthPrior::Every,
        },
        prior_rate: a.prior_rate,
        language_weight: a.language_weight,
        max_iterations: a.max_iterations,
        patience: a.patience,
        seed,
        ..Settings::default()
    })
}

/// One trained model and what it says.
struct Trained {
    dataset: Dataset,
    discovery: Discovery,
    readout: Readout,
    clusters: Vec<Option<(u32, f64)>>,
    mse: f64,
    compression: f64,
    /// Boundaries near a change of braking or curvature, and the share random ones would get.
    alignment: (f64, f64),
    seconds: f64,
}

/// Trains `--restarts` times (seeds `seed`, `seed + 1000`, ...) and keeps the model with the
/// lowest evaluation-mode loss: CompILE's segmentation depends on where training starts.
fn train_once(
    inputs: &Inputs,
    a: &DiscoveryArgs,
    seed: u64,
    language: bool,
    bar_message: &'static str,
) -> Result<Trained> {
    let mut best: Option<(f64, Trained)> = None;
    let mut seconds = 0.0;
    for r in 0..a.restarts.max(1) as u64 {
        let t = train_one(
            inputs,
            a,
            seed.wrapping_add(1000 * r),
            language,
            bar_message,
        )?;
        seconds += t.seconds;
        let loss = t
            .discovery
            .model
            .losses(&t.dataset.batch, &t.readout.pass)
            .total;
        if best.as_ref().is_none_or(|b| loss < b.0) {
            best = Some((loss, t));
        }
    }
    let mut kept = best.expect("at least one run").1;
    // The time of all the runs, not only the kept one's.
    kept.seconds = seconds;
    Ok(kept)
}

fn train_one(
    inputs: &Inputs,
    a: &DiscoveryArgs,
    seed: u64,
    language: bool,
    bar_message: &'static str,
) -> Result<Trained> {
    let settings = settings(a, seed)?;
    let feedback = inputs.feedback.as_ref().filter(|_| language);
    let map = feedback.and_then(|f| {
        FeedbackMap::new(
            f.utterances
                .iter()
                .map(|u| (Vec2::new(u.x, u.y), u.cluster))
                .collect(),
        )
        .map(|m| m.with_radius(a.feedback_radius))
    });
    let dataset =
        Dataset::new(inputs.laps.clone(), a.resample, map.as_ref()).map_err(anyhow::Error::msg)?;
    let config = settings.config(&dataset, feedback.map(|f| f.clusters.len()));
    let bar = crate::progress::bar(settings.max_iterations as u64, bar_message);
    let start = Instant::now();
    let discovery = discover(&dataset, config, &settings, |it, l| {
        bar.set_position(it as u64 + 1);
        if it % 50 == 0 {
            bar.set_message(format!("loss {:.3}", l.total));
        }
        if a.log_every.is_some_and(|n| it % n.max(1) == 0) {
            bar.suspend(|| {
                eprintln!(
                    "iteration {it}: loss {:.4}, reconstruction {:.4}, language {:.4}, kl_z \
                     {:.4}, kl_b {:.4}",
                    l.total, l.reconstruction, l.language, l.kl_z, l.kl_b
                )
            });
        }
    })
    .map_err(anyhow::Error::msg)?;
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let readout = read_out(&discovery.model, &dataset, settings.latents, seed);
    Ok(Trained {
        mse: reconstruction_mse(&discovery.model, &dataset, &readout),
        compression: compression_ratio(&readout.laps),
        alignment: boundary_alignment(&dataset, &readout.laps, CORNER_CURVATURE, 1),
        clusters: latent_clusters(&discovery.model, &readout.skills),
        dataset,
        discovery,
        readout,
        seconds,
    })
}

#[derive(Serialize)]
struct TrainReport {
    skills: String,
    model: String,
    laps: usize,
    steps_per_lap: Vec<usize>,
    language: bool,
    iterations: usize,
    plateau: bool,
    seconds: f64,
    reconstruction_mse: f64,
    compression_ratio: f64,
    /// Share of segment boundaries within one step of a change of braking or curvature.
    boundaries_near_changes: f64,
    /// The same share for boundaries placed at random.
    random_near_changes: f64,
    loss: f64,
}

fn train(a: TrainArgs) -> Result<()> {
    let model_path = a.model.clone().unwrap_or_else(|| {
        let mut s = a.out.as_os_str().to_owned();
        s.push(".model.json");
        PathBuf::from(s)
    });
    for p in [&a.out, &model_path] {
        if p.exists() {
            bail!("{} exists already: refusing to overwrite it", p.display());
        }
    }
    let inputs = inputs(&a.discovery)?;
    let language = inputs.feedback.is_some() && !a.no_language;
    let t = train_once(&inputs, &a.discovery, a.seed, language, "training")?;
    let descriptions: Option<Vec<String>> = inputs
        .feedback
        .as_ref()
        .filter(|_| language)
        .map(|f| f.clusters.iter().map(|c| c.description.clone()).collect());
    let track = inputs.track.id();
    let skills = skills_file(
        &t.dataset,
        &t.readout,
        &t.clusters,
        descriptions.as_deref(),
        &track,
    );
    let settings = settings(&a.discovery, a.seed)?;
    let model = ModelFile::new(
        &t.discovery.model,
        track.clone(),
        a.discovery.resample,
        t.dataset.normalisation.clone(),
        descriptions,
        settings,
    );
    crate::output::write_new_file(&model_path, serde_json::to_string(&model)?.as_bytes())?;
    crate::output::write_new_file(&a.out, serde_json::to_string_pretty(&skills)?.as_bytes())?;
    let report = TrainReport {
        skills: a.out.display().to_string(),
        model: model_path.display().to_string(),
        laps: t.dataset.laps.len(),
        steps_per_lap: t.dataset.kept.iter().map(Vec::len).collect(),
        language,
        iterations: t.discovery.iterations,
        plateau: t.discovery.plateau,
        seconds: t.seconds,
        reconstruction_mse: t.mse,
        compression_ratio: t.compression,
        boundaries_near_changes: t.alignment.0,
        random_near_changes: t.alignment.1,
        loss: t.discovery.last.total,
    };
    if a.json {
        println!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    println!(
        "{} expert laps on {}, {} steps each at {} Hz; {} segments, {} latent skills{}",
        report.laps,
        track,
        t.dataset
            .kept
            .iter()
            .map(|k| k.len().to_string())
            .collect::<Vec<_>>()
            .join("/"),
        a.discovery.resample,
        a.discovery.segments,
        a.discovery.latents,
        if language {
            ", with the language term"
        } else {
            ""
        }
    );
    println!(
        "trained {} iterations in {:.1} s ({}); reconstruction MSE {:.4}, compression ratio {:.3}",
        report.iterations,
        report.seconds,
        if report.plateau {
            "plateau"
        } else {
            "iteration limit"
        },
        report.reconstruction_mse,
        report.compression_ratio
    );
    println!(
        "{:.0} % of the boundaries within one step of a change of braking or curvature (random \
         boundaries: {:.0} %)",
        100.0 * report.boundaries_near_changes,
        100.0 * report.random_near_changes
    );
    print_skills(&skills);
    println!("wrote {} and {}", a.out.display(), model_path.display());
    Ok(())
}

fn print_skills(skills: &SkillsFile) {
    println!("latent skills (channel shares steer/throttle/brake):");
    for z in &skills.latents {
        println!(
            "  {:<28} {:.2}/{:.2}/{:.2}{}",
            z.name,
            z.channel_p[0],
            z.channel_p[1],
            z.channel_p[2],
            z.cluster_p
                .map(|p| format!("  (cluster p {p:.2})"))
                .unwrap_or_default()
        );
    }
    for lap in &skills.laps {
        println!(
            "{} trial {} ({:.2} s):",
            lap.source, lap.trial, lap.lap_time
        );
        for s in &lap.segments {
            println!(
                "  steps {:>3}..{:<3}  s {:>7.1} .. {:<7.1}  z{}  p {:.2}",
                s.start_index, s.end_index, s.start_s, s.end_s, s.latent, s.p_z[s.latent]
            );
        }
    }
}

#[derive(Serialize)]
struct CompareRow {
    seed: u64,
    language: bool,
    reconstruction_mse: f64,
    compression_ratio: f64,
    boundaries_near_changes: f64,
    iterations: usize,
    seconds: f64,
}

fn compare(a: CompareArgs) -> Result<()> {
    let inputs = inputs(&a.discovery)?;
    if inputs.feedback.is_none() {
        bail!("compare needs --feedback (the language term's labels)");
    }
    let mut rows = Vec::new();
    for &seed in &a.seeds {
        for language in [false, true] {
            let t = train_once(&inputs, &a.discovery, seed, language, "training")?;
            rows.push(CompareRow {
                seed,
                language,
                reconstruction_mse: t.mse,
                compression_ratio: t.compression,
                boundaries_near_changes: t.alignment.0,
                iterations: t.discovery.iterations,
                seconds: t.seconds,
            });
        }
    }
    // Per seed in `--seeds` order, so that the two conditions pair by index.
    let values = |language: bool, f: fn(&CompareRow) -> f64| -> Vec<f64> {
        rows.iter()
            .filter(|r| r.language == language)
            .map(f)
            .collect()
    };
    let mse = |r: &CompareRow| r.reconstruction_mse;
    let compression = |r: &CompareRow| r.compression_ratio;
    let paired = [
        (
            "reconstruction_mse",
            Paired::of(&values(true, mse), &values(false, mse)),
        ),
        (
            "compression_ratio",
            Paired::of(&values(true, compression), &values(false, compression)),
        ),
    ];
    if a.json {
        let paired: BTreeMap<&str, &Paired> = paired.iter().map(|(n, p)| (*n, p)).collect();
        println!("{}", serde_json::json!({"runs": rows, "paired": paired}));
        return Ok(());
    }
    println!("seed  language  MSE     compression  near changes  iterations  seconds");
    for r in &rows {
        println!(
            "{:>4}  {:<8}  {:.4}  {:>11.3}  {:>11.0}%  {:>10}  {:>7.1}",
            r.seed,
            if r.language { "with" } else { "without" },
            r.reconstruction_mse,
            r.compression_ratio,
            100.0 * r.boundaries_near_changes,
            r.iterations,
            r.seconds
        );
    }
    for language in [false, true] {
        println!(
            "mean {:<8}  MSE {}, compression {} ({} seeds)",
            if language { "with" } else { "without" },
            mean_pm(&values(language, mse), 4),
            mean_pm(&values(language, compression), 3),
            a.seeds.len()
        );
    }
    for (name, p) in paired {
        match p.test {
            Some(t) => println!(
                "paired over the seeds, with - without: {name} {:+.4}, t = {:.3}, df = {}, p = {:.4}",
                p.mean_difference, t.t, t.df, t.p
            ),
            None => println!(
                "paired over the seeds, with - without: {name} {:+.4} (no t-test: fewer than two seeds or no spread)",
                p.mean_difference
            ),
        }
    }
    Ok(())
}

/// `mean +- sd` over the seeds (the mean alone for one seed).
fn mean_pm(x: &[f64], decimals: usize) -> String {
    match mean_sd(x) {
        Some((m, sd)) => format!("{m:.decimals$} +- {sd:.decimals$}"),
        None => x
            .first()
            .map_or_else(String::new, |m| format!("{m:.decimals$}")),
    }
}

/// With minus without on the same seeds: the mean difference and Student's paired t-test.
#[derive(Serialize)]
struct Paired {
    mean_difference: f64,
    test: Option<TTest>,
}

impl Paired {
    fn of(with: &[f64], without: &[f64]) -> Paired {
        let n = with.len().max(1) as f64;
        Paired {
            mean_difference: with.iter().zip(without).map(|(a, b)| a - b).sum::<f64>() / n,
            test: paired_t(with, without),
        }
    }
}

fn show(a: ShowArgs) -> Result<()> {
    let text = std::fs::read_to_string(&a.file)
        .with_context(|| format!("cannot read {}", a.file.display()))?;
    let skills = SkillsFile::parse(&a.file.display().to_string(), &text)?;
    if a.json {
        println!("{}", serde_json::to_string(&skills)?);
        return Ok(());
    }
    if let Some(t) = &skills.track {
        println!("learnt on {t}");
    }
    print_skills(&skills);
    println!("zpd segments (fastest lap):");
    for s in &skills.segments {
        println!(
            "  s {:>7.1} .. {:<7.1}  p steer/throttle/brake {:.2}/{:.2}/{:.2}  {}",
            s.start_s,
            s.end_s,
            s.p_steer,
            s.p_throttle,
            s.p_brake,
            s.skill.as_deref().unwrap_or("")
        );
    }
    Ok(())
}
