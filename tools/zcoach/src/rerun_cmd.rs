//! `zcoach rerun FILE... [--save OUT.rrd | --connect ADDR | --spawn]`: session recordings
//! and their analyses in the rerun viewer (entities and blueprint: `zcoach_rerun`). The track
//! and the expert line come from the first readable recording's world. A file that cannot be
//! read is reported and the others are still logged; the exit status is then non-zero. With
//! `--save` the .rrd is written under a `.partial` name and linked to its name when
//! complete; an existing file is never overwritten.

use anyhow::{Context, Result, bail};
use clap::Args;
use std::path::PathBuf;
use zcoach_core::analysis::spectrum::amplitude_spectrum;
use zcoach_core::protocol::SkillsFile;
use zcoach_core::vehicle::CONTROL_PERIOD;
use zcoach_recording::Recording;
use zcoach_rerun::{DistanceCharts, Scenery, SessionExtras, SessionLaps, SpectrumPlot, style};

#[derive(Args)]
#[command(group(clap::ArgGroup::new("sink").required(true).args(["save", "connect", "spawn"])))]
pub struct RerunArgs {
    /// Session recordings (.mcap) to show.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Write an .rrd file.
    #[arg(long)]
    save: Option<PathBuf>,
    /// Stream to a running viewer (e.g. rerun+http://127.0.0.1:9876/proxy).
    #[arg(long)]
    connect: Option<String>,
    /// Start a viewer (the `rerun` binary on PATH) and stream to it.
    #[arg(long)]
    spawn: bool,
    /// CompILE skills file: also colour each path by skill segment, and the expert's lap by
    /// its segments' skills.
    #[arg(long)]
    skills: Option<PathBuf>,
    /// Track to use instead of the one the recordings name.
    #[arg(long)]
    track: Option<PathBuf>,
}

pub fn run(args: RerunArgs) -> Result<()> {
    let skills = match &args.skills {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read skills file {}", p.display()))?;
            Some(SkillsFile::parse(&p.display().to_string(), &text)?)
        }
        None => None,
    };
    // The recording id comes from the files, so logging the same files again replaces the
    // recording in a running viewer instead of adding another one.
    let stems: Vec<String> = args
        .files
        .iter()
        .map(|f| {
            f.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default()
        })
        .collect();
    let builder = rerun::RecordingStreamBuilder::new("zcoach")
        .recording_id(format!("zcoach:{}", stems.join("+")));
    let file = args
        .save
        .as_deref()
        .map(crate::rrd_file::NewRrd::reserve)
        .transpose()?;
    let rec = match (&file, &args.connect) {
        (Some(f), _) => f.stream(builder)?,
        (None, Some(addr)) => builder
            .connect_grpc_opts(addr.clone())
            .with_context(|| format!("cannot connect to {addr}"))?,
        (None, None) => builder.spawn().context("cannot start the rerun viewer")?,
    };
    zcoach_rerun::send_blueprint(&rec)?;
    let mut scenery_logged = false;
    let mut plot = None;
    let mut expert_spectrum = None;
    let mut bounds = [0.0; 4];
    let processed = crate::each_file::each_file(&args.files, "logging", |file| {
        let recording = Recording::read(file)?;
        let world = crate::recording::world(&recording, file, args.track.as_deref())?;
        if !scenery_logged {
            let expert = world
                .demonstrations
                .first()
                .map(|d| d.points.clone())
                .unwrap_or_default();
            let scenery = Scenery::new(&world.track, &expert);
            scenery.log(&rec)?;
            bounds = scenery.bounds();
            expert_spectrum = world
                .expert_steer
                .first()
                .map(|s| amplitude_spectrum(s, CONTROL_PERIOD));
            match &world.expert_lap {
                Some(expert) => {
                    let charts = DistanceCharts {
                        corners: &world.corners,
                        expert,
                    };
                    charts.log_static(&rec)?;
                }
                None => zcoach_rerun::zpd::log_note(
                    &rec,
                    "distance/note",
                    &format!(
                        "no expert reference lap on {}: no overlay by distance",
                        world.track.id()
                    ),
                    zcoach_rerun::zpd::When::Static,
                )?,
            }
            zcoach_rerun::by_distance::log_corners_on_map(
                &rec,
                "map/corners",
                &world.track,
                &world.corners,
            )?;
            if let (Some(s), Some(p)) = (&skills, &args.skills) {
                s.check_track(&p.display().to_string(), &world.track.id())?;
                zcoach_rerun::log_expert_skills(&rec, s)?;
            }
            scenery_logged = true;
        }
        // Each trial's applied steering (a trial's commands are contiguous).
        let spectra = recording
            .applied
            .chunk_by(|a, b| a.trial == b.trial)
            .map(|run| {
                let steer: Vec<f64> = run.iter().map(|a| a.steer).collect();
                (run[0].trial, amplitude_spectrum(&steer, world.period))
            })
            .collect();
        let charts = world.expert_lap.as_ref().map(|expert| DistanceCharts {
            corners: &world.corners,
            expert,
        });
        let laps = charts.as_ref().map(|charts| SessionLaps {
            charts,
            trials: zcoach_recording::laps::trial_laps(
                &recording,
                world.period,
                world.track.length(),
            )
            .into_iter()
            .map(|l| (l.trial, l.first_tick, l.trace))
            .collect(),
        });
        let extras = SessionExtras {
            period: world.period,
            spectra,
            skills: skills.as_ref(),
            bounds,
            laps,
        };
        if plot.is_none() {
            let all = expert_spectrum
                .iter()
                .chain(extras.spectra.iter().map(|(_, s)| s));
            let p = SpectrumPlot::for_spectra(all);
            p.log_axes(&rec)?;
            if let Some(s) = &expert_spectrum {
                p.log(&rec, "spectra/expert", s, style::EXPERT, "expert")?;
                p.frame().log_legend_entry(
                    &rec,
                    "spectra/expert/legend",
                    0,
                    style::EXPERT,
                    "expert",
                )?;
            }
            plot = Some(p);
        }
        zcoach_rerun::log_session(&rec, &recording, &extras, plot)
    });
    let flushed = rec.flush_blocking();
    drop(rec);
    if let Err(e) = flushed {
        // Nothing half-written is left (a full disk stops rerun's file writer).
        let why = file.as_ref().map(|f| f.why_not()).unwrap_or_default();
        if let Some(f) = file {
            f.discard();
        }
        bail!("sending the recording to rerun: {e}{why}");
    }
    if let (Some(f), Some(done)) = (file, &args.save) {
        if processed.none_done() {
            f.discard();
        } else {
            f.commit()?;
            println!("wrote {}", done.display());
        }
    }
    processed.outcome("logged")
}
