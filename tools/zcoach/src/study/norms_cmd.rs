//! `zcoach study norms DIR --out NORMS.json`: the coach's reference cohort from a lab's own
//! participants. The channel score reads each of a participant's measures as a percentile of a
//! cohort; by default that cohort is simulated novices, which says little about people. This
//! takes every person's session in DIR (stages 1-3, as the coach saw them: the stage-2 trials
//! assisted, the stages 1 and 3 laps alone) and writes their measures, a row each, as a norms
//! file `zcoach up --norms` gives the coach. Simulated participants are left out unless
//! `--include-simulated` (a pilot with simulated students, say).

use anyhow::{Context, Result, bail};
use clap::Args;
use std::path::PathBuf;
use zcoach_core::protocol::channel_score::raw_measures;
use zcoach_core::protocol::norms::{FORMAT, NormsFile};
use zcoach_core::protocol::{Protocol, StudyConfig};

#[derive(Args)]
pub struct NormsArgs {
    /// A study directory, or session recordings (.mcap).
    #[arg(required = true)]
    paths: Vec<PathBuf>,
    /// The norms file to write (new: an existing one is refused).
    #[arg(long)]
    out: PathBuf,
    /// Take simulated participants' sessions too.
    #[arg(long)]
    include_simulated: bool,
}

pub fn run(args: NormsArgs) -> Result<()> {
    if args.out.exists() {
        bail!(
            "{} exists already: refusing to overwrite it",
            args.out.display()
        );
    }
    let list = super::report::files(&args.paths)?;
    let mut norms = NormsFile {
        format: FORMAT.into(),
        source: String::new(),
        circuit: String::new(),
        sessions: Vec::new(),
        assisted: Vec::new(),
        alone: Vec::new(),
    };
    let mut simulated = 0;
    for file in &list {
        let rec = zcoach_recording::Recording::read(file)?;
        if !rec.truths.is_empty() && !args.include_simulated {
            simulated += 1;
            continue;
        }
        let world = crate::recording::world(&rec, file, None)?;
        let circuit = world.track.id().to_string();
        if norms.circuit.is_empty() {
            norms.circuit = circuit.clone();
        } else if norms.circuit != circuit {
            bail!(
                "{}: recorded on {circuit}, the others on {}: norms are of one circuit",
                file.display(),
                norms.circuit
            );
        }
        let config: StudyConfig = match rec.attachment_text("study.toml") {
            Some(t) => toml::from_str(&t)
                .map_err(|e| anyhow::anyhow!("{}: study.toml attachment: {e}", file.display()))?,
            None => StudyConfig::default(),
        };
        let participant = rec
            .meta("session", "participant")
            .with_context(|| format!("{}: no participant in its metadata", file.display()))?
            .to_string();
        let protocol = Protocol::new(&config, &participant)
            .with_context(|| format!("{}: participant {participant}", file.display()))?;
        let seen = crate::coach_replay::stage_ticks(&rec, &protocol, world.period);
        let reference = crate::coach_replay::reference(&world, &config);
        let (assisted, alone) = raw_measures(&reference, &seen.assisted, &seen.unassisted);
        if assisted.is_none() && alone.is_none() {
            eprintln!("{}: no trials of stages 1-3: left out", file.display());
            continue;
        }
        norms.assisted.extend(assisted);
        norms.alone.extend(alone);
        norms.sessions.push(
            file.file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        );
    }
    if norms.sessions.is_empty() {
        bail!(
            "no people's sessions with stages 1-3 among {} recordings ({simulated} simulated; \
             --include-simulated takes them)",
            list.len()
        );
    }
    let who = if args.include_simulated {
        "participants"
    } else {
        "people"
    };
    norms.source = format!(
        "{} {who} of {}",
        norms.sessions.len(),
        args.paths
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    NormsFile::parse(&serde_json::to_string(&norms)?)
        .map_err(|e| anyhow::anyhow!("the norms made are not usable: {e}"))?;
    let partial = crate::output::partial_name(&args.out);
    std::fs::write(&partial, serde_json::to_string_pretty(&norms)?)
        .with_context(|| format!("cannot write {}", partial.display()))?;
    std::fs::hard_link(&partial, &args.out)
        .with_context(|| format!("cannot link {}", args.out.display()))?;
    std::fs::remove_file(&partial)?;
    println!(
        "norms: {} ({}); simulated sessions left out: {simulated}. Give it to the coach with \
         `zcoach up --norms {}`",
        args.out.display(),
        norms.describe(),
        args.out.display()
    );
    Ok(())
}
