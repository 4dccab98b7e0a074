//! A session recording read for analysis: its states, applied commands, coach commands,
//! metadata and study config, and the world it was recorded in (track, expert
//! demonstrations, control period). The whole file is read at once; streaming into Arrow
//! tables is issue 4's next step.

use anyhow::{Context, Result, bail};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;
use zcoach_core::agent::Demonstration;
use zcoach_core::expert::{RacePlan, demonstrations};
use zcoach_core::protocol::StudyConfig;
use zcoach_core::track::Track;
use zcoach_core::vehicle::{CONTROL_PERIOD, VehicleParams};
use zcoach_schemas::{AppliedCommand, CoachCommand, SimState, cdr, topics};

pub struct Recorded {
    pub applied: Vec<AppliedCommand>,
    pub states: Vec<SimState>,
    pub commands: Vec<CoachCommand>,
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    pub study: Option<String>,
}

pub fn read(file: &Path) -> Result<Recorded> {
    let bytes = std::fs::read(file).with_context(|| format!("cannot read {}", file.display()))?;
    let summary = mcap::Summary::read(&bytes)
        .map_err(|e| anyhow::anyhow!("{}: not a readable MCAP file ({e})", file.display()))?
        .with_context(|| {
            format!(
                "{}: no summary (not finalised): repair it with `zcoach mcap recover`",
                file.display()
            )
        })?;
    let mut r = Recorded {
        applied: Vec::new(),
        states: Vec::new(),
        commands: Vec::new(),
        metadata: BTreeMap::new(),
        study: None,
    };
    for idx in &summary.metadata_indexes {
        let md = mcap::read::metadata(&bytes, idx)?;
        r.metadata.insert(md.name, md.metadata);
    }
    for idx in &summary.attachment_indexes {
        let a = mcap::read::attachment(&bytes, idx)?;
        if a.name == "study.toml" {
            r.study = Some(String::from_utf8_lossy(&a.data).into_owned());
        }
    }
    for m in mcap::MessageStream::new(&bytes)? {
        let m = m.with_context(|| format!("{}: reading messages", file.display()))?;
        let schema = m
            .channel
            .schema
            .as_ref()
            .map(|s| s.name.as_str())
            .unwrap_or("");
        match m.channel.topic.as_str() {
            topics::SIM_STATE => {
                if schema != "zcoach_msgs/msg/SimState" {
                    bail!(
                        "{}: sim/state has schema \"{schema}\", not zcoach_msgs/msg/SimState",
                        file.display()
                    );
                }
                r.states
                    .push(cdr::decode(&m.data).with_context(|| file.display().to_string())?)
            }
            topics::SA_APPLIED => r
                .applied
                .push(cdr::decode(&m.data).with_context(|| file.display().to_string())?),
            topics::COACH_COMMAND => r
                .commands
                .push(cdr::decode(&m.data).with_context(|| file.display().to_string())?),
            _ => {}
        }
    }
    if r.states.is_empty() {
        bail!(
            "{}: no sim/state messages: not a Z-COACH session recording",
            file.display()
        );
    }
    Ok(r)
}

/// The world a recording was made in.
pub struct World {
    /// Seconds per tick.
    pub period: f64,
    pub demonstrations: Vec<Demonstration>,
    /// The demonstrations' applied steering, one value per 0.05 s tick.
    pub expert_steer: Vec<Vec<f64>>,
}

impl Recorded {
    /// Rebuilds the track (the recording's, or `track_override`), the study config and the
    /// expert demonstrations.
    pub fn world(&self, file: &Path, track_override: Option<&Path>) -> Result<World> {
        let config: StudyConfig = match &self.study {
            Some(t) => toml::from_str(t)
                .map_err(|e| anyhow::anyhow!("{}: study.toml attachment: {e}", file.display()))?,
            None => StudyConfig::default(),
        };
        let named = self.metadata.get("run").and_then(|m| m.get("track"));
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
        let period = self
            .metadata
            .get("run")
            .and_then(|m| m.get("rate_hz"))
            .and_then(|r| r.parse::<f64>().ok())
            .map(|hz| 1.0 / hz)
            .unwrap_or(CONTROL_PERIOD);
        let car = VehicleParams::default();
        let plan = Arc::new(RacePlan::compute(&track, &car));
        let laps = demonstrations::record(
            &track,
            &car,
            plan,
            demonstrations::DEMONSTRATIONS,
            config.seed,
        );
        Ok(World {
            period,
            demonstrations: laps.iter().map(demonstrations::to_demonstration).collect(),
            expert_steer: laps
                .iter()
                .map(|l| l.trajectory.applied.steer.clone())
                .collect(),
        })
    }

    /// A metadata value.
    pub fn meta(&self, record: &str, key: &str) -> Option<&str> {
        self.metadata
            .get(record)
            .and_then(|m| m.get(key))
            .map(String::as_str)
    }
}
