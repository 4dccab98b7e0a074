//! The world a recording was made in (track, study config, control period, expert
//! demonstrations), rebuilt for the analyses; the recording itself is `zcoach-recording`'s.

use anyhow::{Context, Result};
use std::cell::RefCell;
use std::collections::HashMap;
use std::path::Path;
use std::rc::Rc;
use std::sync::Arc;
use zcoach_core::agent::Demonstration;
use zcoach_core::expert::{RacePlan, demonstrations};
use zcoach_core::protocol::StudyConfig;
use zcoach_core::track::Track;
use zcoach_core::vehicle::{CONTROL_PERIOD, VehicleParams};

use zcoach_recording::Recording;

/// The world a recording was made in.
pub struct World {
    pub track: Track,
    /// Seconds per tick.
    pub period: f64,
    pub demonstrations: Vec<Demonstration>,
    /// The demonstrations' applied steering, one value per 0.05 s tick.
    pub expert_steer: Vec<Vec<f64>>,
}

thread_local! {
    /// Worlds already built, by (track, seed, period): the recordings of one study share one,
    /// and the race plan and five demonstrations take longer than reading a recording.
    static WORLDS: RefCell<HashMap<(String, u64, u64), Rc<World>>> = RefCell::new(HashMap::new());
}

/// Rebuilds the world of `rec`: the study config (its `study.toml`), the track (the one its
/// `run` metadata names, or `track_override`), the control period and the expert
/// demonstrations. Built once per (track, seed, period) in a process.
pub fn world(rec: &Recording, file: &Path, track_override: Option<&Path>) -> Result<Rc<World>> {
    let config: StudyConfig = match &rec.attachment_text("study.toml") {
        Some(t) => toml::from_str(t)
            .map_err(|e| anyhow::anyhow!("{}: study.toml attachment: {e}", file.display()))?,
        None => StudyConfig::default(),
    };
    let named = rec.metadata.get("run").and_then(|m| m.get("track"));
    let track = match (track_override, named) {
        (Some(p), _) => Track::from_xodr(
            &p.display().to_string(),
            &std::fs::read_to_string(p)
                .with_context(|| format!("cannot read track {}", p.display()))?,
        )?,
        (None, Some(t)) if !t.starts_with("embedded") => {
            let text = std::fs::read_to_string(t).with_context(|| {
                format!(
                    "{}: the recording's track {t} cannot be read (give --track)",
                    file.display()
                )
            })?;
            Track::from_xodr(t, &text)?
        }
        _ => Track::default_circuit(),
    };
    let period = rec
        .metadata
        .get("run")
        .and_then(|m| m.get("rate_hz"))
        .and_then(|r| r.parse::<f64>().ok())
        .map(|hz| 1.0 / hz)
        .unwrap_or(CONTROL_PERIOD);
    let key = (track.source().to_string(), config.seed, period.to_bits());
    if let Some(w) = WORLDS.with(|c| c.borrow().get(&key).cloned()) {
        return Ok(w);
    }
    let car = VehicleParams::default();
    let plan = Arc::new(RacePlan::compute(&track, &car));
    let laps = demonstrations::record(
        &track,
        &car,
        plan,
        demonstrations::DEMONSTRATIONS,
        config.seed,
    );
    let world = Rc::new(World {
        track,
        period,
        demonstrations: laps.iter().map(demonstrations::to_demonstration).collect(),
        expert_steer: laps
            .iter()
            .map(|l| l.trajectory.applied.steer.clone())
            .collect(),
    });
    WORLDS.with(|c| c.borrow_mut().insert(key, world.clone()));
    Ok(world)
}

/// The track of the first recording of a command, and the check that every later one was made
/// on it (analyses that pool recordings need one circuit).
#[derive(Default)]
pub struct SameTrack(Option<zcoach_core::track::TrackId>);

impl SameTrack {
    pub fn check(&mut self, file: &Path, track: &Track) -> Result<()> {
        let id = track.id();
        match &self.0 {
            Some(first) if !first.matches(&id) => {
                anyhow::bail!(
                    "{}: recorded on {id}, the others on {first}",
                    file.display()
                )
            }
            Some(_) => Ok(()),
            None => {
                self.0 = Some(id);
                Ok(())
            }
        }
    }

    pub fn track(self) -> Option<zcoach_core::track::TrackId> {
        self.0
    }
}
