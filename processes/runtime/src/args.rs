//! Arguments every process takes, and the files they read the same way: the study config
//! (TOML) and the track (OpenDRIVE, or the embedded default circuit).

use anyhow::{Context, Result};
use clap::Args;
use std::path::{Path, PathBuf};
use zcoach_core::protocol::{SkillsFile, StudyConfig};
use zcoach_core::track::Track;

#[derive(Args, Debug, Clone)]
pub struct CommonArgs {
    /// Session name: the iceoryx2 namespace of this run (several sessions can run at once).
    #[arg(long, default_value = "default")]
    pub session: String,
    /// Study config (TOML); the paper's protocol when omitted.
    #[arg(long)]
    pub study: Option<PathBuf>,
    /// Participant id (letters, digits, '-', '_'; at most 16).
    #[arg(long, default_value = "P-01")]
    pub participant: String,
    /// OpenDRIVE track; the embedded Z-Park circuit when omitted.
    #[arg(long)]
    pub track: Option<PathBuf>,
    /// Control rate (Hz): commands per second and physics step 1/rate; 20 like the study,
    /// 60 selectable. Every process of a session must use the same.
    #[arg(long, default_value_t = 20.0)]
    pub rate: f64,
}

impl CommonArgs {
    pub fn study(&self) -> Result<StudyConfig> {
        match &self.study {
            Some(p) => load_study(p),
            None => Ok(StudyConfig::default()),
        }
    }

    pub fn track(&self) -> Result<Track> {
        match &self.track {
            Some(p) => load_track(p),
            None => Ok(Track::default_circuit()),
        }
    }

    /// Seconds per tick, checked.
    pub fn control_period(&self) -> Result<f64> {
        if !(self.rate.is_finite() && (1.0..=1000.0).contains(&self.rate)) {
            anyhow::bail!("--rate must be between 1 and 1000 Hz, got {}", self.rate);
        }
        // 1 / 20 rounds to the same double as the study's 0.05.
        Ok(1.0 / self.rate)
    }

    /// The car, commanded at this session's rate.
    pub fn car(&self) -> Result<zcoach_core::vehicle::VehicleParams> {
        Ok(zcoach_core::vehicle::VehicleParams {
            control_period: self.control_period()?,
            ..Default::default()
        })
    }

    pub fn participant_field(&self) -> Result<[u8; zcoach_schemas::text::PARTICIPANT_LEN]> {
        Ok(zcoach_schemas::text::pack(&self.participant)?)
    }
}

/// What the keyboard's keys do, in one line: the input process logs it, the supervisor shows
/// it on the driver's terminal.
pub const KEYBOARD_KEYS: &str = "arrows steer and drive, space releases the pedals, r resets, \
                                 q ends the session, Ctrl-C interrupts";

/// Reads and checks a study config; errors name the file, and the line or field.
pub fn load_study(path: &Path) -> Result<StudyConfig> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read study config {}", path.display()))?;
    let config: StudyConfig = toml::from_str(&text)
        .map_err(|e| anyhow::anyhow!("study config {}: {e}", path.display()))?;
    config
        .validate()
        .map_err(|e| anyhow::anyhow!("study config {}: {e}", path.display()))?;
    Ok(config)
}

/// A norms file for the coach (`zcoach study norms`), read and checked; its text and content.
pub fn load_norms(path: &Path) -> Result<(String, zcoach_core::protocol::norms::NormsFile)> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read norms file {}", path.display()))?;
    let norms = zcoach_core::protocol::norms::NormsFile::parse(&text)
        .map_err(|e| anyhow::anyhow!("norms file {}: {e}", path.display()))?;
    Ok((text, norms))
}

pub fn load_track(path: &Path) -> Result<Track> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read track {}", path.display()))?;
    Ok(Track::from_xodr(&path.display().to_string(), &text)?)
}

/// Reads a CompILE skills file (JSON) and refuses one learnt on another track than `track`.
pub fn load_skills(path: &Path, track: &Track) -> Result<SkillsFile> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read skills file {}", path.display()))?;
    let name = path.display().to_string();
    let skills = SkillsFile::parse(&name, &text)?;
    skills.check_track(&name, &track.id())?;
    Ok(skills)
}

/// The skills file the paper's score ranks by: the one given, else the one shipped for `track`
/// (Z-Park's or Thunderhill's, `zcoach_core::protocol::default_skills_for`), else none (the
/// fallback ranking).
pub fn skills_for(path: Option<&Path>, track: &Track) -> Result<Option<SkillsFile>> {
    match path {
        Some(p) => load_skills(p, track).map(Some),
        None => Ok(zcoach_core::protocol::default_skills_for(&track.id())),
    }
}
