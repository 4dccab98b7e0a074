//! The study configuration (a TOML file for the coach; parsed by the process, checked here).

use crate::blend::Mode;
use serde::{Deserialize, Serialize};

/// Stage-2 assistance a participant can be assigned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Stage2Mode {
    StrongSa,
    WeakSa,
}

impl Stage2Mode {
    pub fn mode(self) -> Mode {
        match self {
            Stage2Mode::StrongSa => Mode::StrongSa,
            Stage2Mode::WeakSa => Mode::WeakSa,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Stage2Mode::StrongSa => "strong-sa",
            Stage2Mode::WeakSa => "weak-sa",
        }
    }
}

/// Stage-4 practice a participant can be assigned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Stage4Mode {
    SelfPractice,
    SkillSa,
}

impl Stage4Mode {
    pub fn name(self) -> &'static str {
        match self {
            Stage4Mode::SelfPractice => "self-practice",
            Stage4Mode::SkillSa => "skill-sa",
        }
    }
}

/// Trials per stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StageTrials {
    pub baseline: u32,
    pub assisted: u32,
    pub unassisted: u32,
    /// Practice sessions in stage 4 (the paper: one of 5 minutes).
    pub practice: u32,
    pub evaluation: u32,
}

impl Default for StageTrials {
    fn default() -> Self {
        Self {
            baseline: 2,
            assisted: 2,
            unassisted: 1,
            practice: 1,
            evaluation: 3,
        }
    }
}

/// Everything the coach needs to run a study. Defaults are the paper's protocol.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StudyConfig {
    /// Seed of the condition draw, the simulated students and the expert demonstrations.
    pub seed: u64,
    /// Lap time limit per trial (s).
    pub time_limit: f64,
    /// Length of the stage-4 practice (s).
    pub practice_duration: f64,
    pub trials: StageTrials,
    /// Stage-2 modes drawn from per participant (the paper: both for the first 20, StrongSA
    /// only for the other 30).
    pub stage2: Vec<Stage2Mode>,
    /// Stage-4 practice drawn from per participant.
    pub stage4: Vec<Stage4Mode>,
    /// Practice: a run is reset when the car has been slower than 0.5 m/s this long (s).
    pub stuck_time: f64,
    /// Practice: a run is reset when the car is this far beyond the lane edge (m).
    pub reset_off_track: f64,
}

impl Default for StudyConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            time_limit: crate::runner::TIME_LIMIT,
            practice_duration: 300.0,
            trials: StageTrials::default(),
            stage2: vec![Stage2Mode::StrongSa, Stage2Mode::WeakSa],
            stage4: vec![Stage4Mode::SelfPractice, Stage4Mode::SkillSa],
            stuck_time: 10.0,
            reset_off_track: 15.0,
        }
    }
}

/// A study config that cannot run, naming the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("study config field `{field}`: {problem}")]
pub struct ConfigError {
    pub field: &'static str,
    pub problem: String,
}

impl StudyConfig {
    /// Checks the values serde cannot: positive durations, non-empty choices, some trials.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let positive = |field: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ConfigError {
                    field,
                    problem: format!("must be a positive number of seconds or metres, got {v}"),
                })
            }
        };
        positive("time_limit", self.time_limit)?;
        positive("practice_duration", self.practice_duration)?;
        positive("stuck_time", self.stuck_time)?;
        positive("reset_off_track", self.reset_off_track)?;
        if self.stage2.is_empty() {
            return Err(ConfigError {
                field: "stage2",
                problem: "needs at least one of \"strong-sa\", \"weak-sa\"".into(),
            });
        }
        if self.stage4.is_empty() {
            return Err(ConfigError {
                field: "stage4",
                problem: "needs at least one of \"self-practice\", \"skill-sa\"".into(),
            });
        }
        let t = &self.trials;
        if t.baseline + t.assisted + t.unassisted + t.practice + t.evaluation == 0 {
            return Err(ConfigError {
                field: "trials",
                problem: "the protocol has no trials".into(),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_field() {
        assert!(StudyConfig::default().validate().is_ok());
        let c = StudyConfig {
            time_limit: -1.0,
            ..StudyConfig::default()
        };
        assert_eq!(c.validate().unwrap_err().field, "time_limit");
        let c = StudyConfig {
            stage4: vec![],
            ..StudyConfig::default()
        };
        assert_eq!(c.validate().unwrap_err().field, "stage4");
        let c = StudyConfig {
            trials: StageTrials {
                baseline: 0,
                assisted: 0,
                unassisted: 0,
                practice: 0,
                evaluation: 0,
            },
            ..StudyConfig::default()
        };
        assert_eq!(c.validate().unwrap_err().field, "trials");
    }
}
