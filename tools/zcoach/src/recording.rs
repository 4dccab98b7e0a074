//! The world a recording was made in (track, study config, control period, expert
//! demonstrations), rebuilt for the analyses; the recording itself is `zcoach-recording`'s.

use anyhow::{Context, Result};
use std::cell::RefCell;
use std::collections::HashMap;
use std::path::Path;
use std::rc::Rc;
use std::sync::Arc;
use zcoach_core::agent::Demonstration;
use zcoach_core::corners::{CornerMap, FinderParams, LapTrace};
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
    /// The reference lap the corners and the time delta are measured against: the first
    /// demonstration (the lap the live viewer's delta uses), by distance; `None` when the
    /// expert did not finish a lap on this track.
    pub expert_lap: Option<LapTrace>,
    /// The track's corners, fitted to that lap (geometry only without one).
    pub corners: CornerMap,
}

impl World {
    /// The reference lap, or an error naming the track when there is none.
    pub fn reference_lap(&self) -> Result<&LapTrace> {
        self.expert_lap.as_ref().ok_or_else(|| {
            anyhow::anyhow!(
                "no expert reference on {}: the expert's lap did not finish there",
                self.track.id()
            )
        })
    }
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
    if let (Some(p), Some(t)) = (track_override, named) {
        check_same_track(file, p, t)?;
    }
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
    let laps = zcoach_core::session::demonstration_laps(
        &track,
        &car,
        plan,
        demonstrations::DEMONSTRATIONS,
        config.seed,
    );
    let reference = LapTrace::from_trajectory(&laps[0].trajectory, track.length());
    let expert_lap = reference.completed().then_some(reference);
    let corners = CornerMap::find(
        track.centre(),
        expert_lap.as_ref(),
        &FinderParams::default(),
    );
    let world = Rc::new(World {
        track,
        period,
        expert_lap,
        corners,
        demonstrations: laps.iter().map(demonstrations::to_demonstration).collect(),
        expert_steer: laps
            .iter()
            .map(|l| l.trajectory.applied.steer.clone())
            .collect(),
    });
    WORLDS.with(|c| c.borrow_mut().insert(key, world.clone()));
    Ok(world)
}

/// `--track` replaces the recording's path to its track (a file that moved), never the
/// circuit: the file names must agree (`embedded Z-Park` is `zpark`).
fn check_same_track(file: &Path, given: &Path, named: &str) -> Result<()> {
    let stem = |p: &Path| {
        p.file_stem()
            .map(|s| s.to_string_lossy().to_lowercase())
            .unwrap_or_default()
    };
    let recorded = if named.starts_with("embedded") {
        "zpark".to_string()
    } else {
        stem(Path::new(named))
    };
    if stem(given) != recorded {
        anyhow::bail!(
            "{}: recorded on {named}, not on {} (--track gives the same circuit's file where \
             it moved, not another circuit)",
            file.display(),
            given.display()
        );
    }
    Ok(())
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
