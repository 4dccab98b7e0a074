//! `zcoach segments train`: learns skills from expert laps, writes the model and the skills
//! file, and reports how the segments sit on the track.

use anyhow::{Result, bail};
use serde::Serialize;
use std::path::PathBuf;
use zcoach_compile::skills::model_file::ModelFile;
use zcoach_compile::skills::readout::skills_file;

use super::TrainArgs;
use super::discovery::{inputs, settings, train_once};
use zcoach_core::protocol::SkillsFile;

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

pub(super) fn train(a: TrainArgs) -> Result<()> {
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

pub(super) fn print_skills(skills: &SkillsFile) {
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
