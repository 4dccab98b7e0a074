//! What `train` and `compare` share: the checked inputs of a discovery run, CompILE's
//! settings from the flags, and a model trained (with restarts) and read out.

use anyhow::{Context, Result, bail};
use std::time::Instant;
use zcoach_compile::model::LengthPrior;
use zcoach_compile::skills::dataset::{Dataset, Lap};
use zcoach_compile::skills::discover::{Discovery, Settings, discover};
use zcoach_compile::skills::readout::{
    Readout, boundary_alignment, compression_ratio, latent_clusters, read_out, reconstruction_mse,
};

/// |curvature| above which the track is in a corner (1/m: a radius under 200 m), for the
/// boundary alignment report.
const CORNER_CURVATURE: f64 = 0.005;
use super::{DiscoveryArgs, LatentDist, LengthPriorArg};
use zcoach_core::feedback::file::FeedbackFile;
use zcoach_core::feedback::labels::FeedbackMap;
use zcoach_core::geom::Vec2;
use zcoach_core::track::Track;

/// The inputs of a discovery run: laps and (optionally) feedback, checked.
pub(super) struct Inputs {
    pub(super) track: Track,
    pub(super) laps: Vec<Lap>,
    pub(super) feedback: Option<FeedbackFile>,
}

pub(super) fn inputs(a: &DiscoveryArgs) -> Result<Inputs> {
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

pub(super) fn settings(a: &DiscoveryArgs, seed: u64) -> Result<Settings> {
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
pub(super) struct Trained {
    pub(super) dataset: Dataset,
    pub(super) discovery: Discovery,
    pub(super) readout: Readout,
    pub(super) clusters: Vec<Option<(u32, f64)>>,
    pub(super) mse: f64,
    pub(super) compression: f64,
    /// Boundaries near a change of braking or curvature, and the share random ones would get.
    pub(super) alignment: (f64, f64),
    pub(super) seconds: f64,
}

/// Trains `--restarts` times (seeds `seed`, `seed + 1000`, ...) and keeps the model with the
/// lowest evaluation-mode loss: CompILE's segmentation depends on where training starts.
pub(super) fn train_once(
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

pub(super) fn train_one(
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
