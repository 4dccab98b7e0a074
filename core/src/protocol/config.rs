//! The study configuration (a TOML file for the coach; parsed by the process, checked here).

use crate::blend::Mode;
use crate::drivers::learning::LearningModel;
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

/// How the SkillSA skill is chosen before coached practice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Chooser {
    /// The coach: eq. 3 from the skills file (the fallback without one), from what it sees.
    #[default]
    Coach,
    /// The oracle: the truth's best skill (the simulated student's, at the start of its last
    /// run before the choice). A study condition that reads the truth on purpose, so that a
    /// study separates "the choice is wrong" from "one-channel practice teaches less".
    Oracle,
    /// A channel drawn at random per participant (seeded by the study seed).
    Random,
}

impl Chooser {
    pub fn name(self) -> &'static str {
        match self {
            Chooser::Coach => "coach",
            Chooser::Oracle => "oracle",
            Chooser::Random => "random",
        }
    }

    fn is_coach(&self) -> bool {
        *self == Chooser::Coach
    }
}

/// The score the coach's eq. 3 ranks the skills by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Score {
    /// A score per channel (`protocol::channel_score`): what the assistance corrected on each
    /// channel and what each cost alone, in typical novices.
    #[default]
    Channel,
    /// The paper's: path DTW to the expert per CompILE segment, split by the segments' skill
    /// shares (`protocol::zpd`); without a skills file, the agent-disagreement fallback.
    Paper,
}

impl Score {
    pub fn name(self) -> &'static str {
        match self {
            Score::Channel => "channel",
            Score::Paper => "paper",
        }
    }

    fn is_channel(&self) -> bool {
        *self == Score::Channel
    }
}

/// How participants are allocated to the conditions of the study's `stage2` and `stage4` lists
/// (`[randomisation]` in the study file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, tag = "method", rename_all = "kebab-case")]
pub enum Randomisation {
    /// Each participant's own draw, independent of every other's (the paper's: "randomly
    /// assigned"). Arms may end up unequal in size.
    Simple,
    /// Permuted blocks: participants 1 to `block`, `block + 1` to `2 block`, ... (the number
    /// in the participant id, `P-07` is 7) each receive every condition equally often, in an
    /// order drawn per block. `block` is a multiple of the number of conditions.
    Blocked { block: u32 },
}

impl Randomisation {
    pub fn name(&self) -> String {
        match self {
            Randomisation::Simple => "simple".into(),
            Randomisation::Blocked { block } => format!("blocked (blocks of {block})"),
        }
    }

    fn is_simple(&self) -> bool {
        *self == Randomisation::Simple
    }
}

/// Largest allocation block.
pub const MAX_BLOCK: u32 = 1000;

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
    /// How the conditions are allocated (`[randomisation] method = "simple" | "blocked"`).
    #[serde(skip_serializing_if = "Randomisation::is_simple")]
    pub randomisation: Randomisation,
    /// Practice: a run is reset when the car has been slower than 0.5 m/s this long (s).
    pub stuck_time: f64,
    /// Practice: a run is reset when the car is this far beyond the lane edge (m).
    pub reset_off_track: f64,
    /// Put the car back on the track where it left it after this long off it (s); absent:
    /// never (the simulated protocol's default; a session with a person at the wheel puts it
    /// back after [`PERSON_RECOVERY_S`] unless the study file says otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recover_off_track: Option<f64>,
    /// How the simulated students learn (`[learning]`, `model = "none" | "practice" |
    /// "proximal"` with its parameters; see `drivers::learning`). Human participants learn
    /// as they do.
    pub learning: LearningModel,
    /// Who chooses the SkillSA skill (`coach = "coach" | "oracle" | "random"`).
    #[serde(skip_serializing_if = "Chooser::is_coach")]
    pub coach: Chooser,
    /// The score the coach ranks by (`score = "channel" | "paper"`).
    #[serde(skip_serializing_if = "Score::is_channel")]
    pub score: Score,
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
            randomisation: Randomisation::Simple,
            stuck_time: 10.0,
            reset_off_track: 15.0,
            recover_off_track: None,
            learning: LearningModel::default(),
            coach: Chooser::Coach,
            score: Score::Channel,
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

/// Most trials of one stage: a session is one participant's afternoon, not a benchmark.
pub const MAX_TRIALS_PER_STAGE: u32 = 100;
/// Longest trial time limit (s): an hour (the paper: 180 s).
pub const MAX_TIME_LIMIT: f64 = 3600.0;
/// Longest practice (s): four hours (the paper: 300 s).
pub const MAX_PRACTICE: f64 = 4.0 * 3600.0;
/// Farthest off-track reset distance (m).
pub const MAX_RESET_OFF_TRACK: f64 = 1000.0;
/// Seconds off the track after which a person's car is put back where it left the track,
/// unless the study file sets `recover_off_track`.
pub const PERSON_RECOVERY_S: f64 = 3.0;

impl StudyConfig {
    /// Checks the values serde cannot: positive durations within bounds, non-empty choices,
    /// some trials but not absurdly many.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let within = |field: &'static str, v: f64, max: f64, unit: &str| {
            if v.is_finite() && v > 0.0 && v <= max {
                Ok(())
            } else {
                Err(ConfigError {
                    field,
                    problem: format!(
                        "must be a positive number of {unit} up to {max}, got {}",
                        shown(v)
                    ),
                })
            }
        };
        within("time_limit", self.time_limit, MAX_TIME_LIMIT, "seconds")?;
        within(
            "practice_duration",
            self.practice_duration,
            MAX_PRACTICE,
            "seconds",
        )?;
        within("stuck_time", self.stuck_time, MAX_TIME_LIMIT, "seconds")?;
        within(
            "reset_off_track",
            self.reset_off_track,
            MAX_RESET_OFF_TRACK,
            "metres",
        )?;
        if let Some(after) = self.recover_off_track {
            within("recover_off_track", after, MAX_TIME_LIMIT, "seconds")?;
        }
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
        if let Randomisation::Blocked { block } = self.randomisation {
            let conditions = (self.stage2.len() * self.stage4.len()) as u32;
            if block == 0 || block > MAX_BLOCK || block % conditions != 0 {
                return Err(ConfigError {
                    field: "randomisation.block",
                    problem: format!(
                        "must be a multiple of the {conditions} conditions (stage2 times stage4) \
                         up to {MAX_BLOCK}, got {block}"
                    ),
                });
            }
        }
        let t = &self.trials;
        for (field, n) in [
            ("trials.baseline", t.baseline),
            ("trials.assisted", t.assisted),
            ("trials.unassisted", t.unassisted),
            ("trials.practice", t.practice),
            ("trials.evaluation", t.evaluation),
        ] {
            if n > MAX_TRIALS_PER_STAGE {
                return Err(ConfigError {
                    field,
                    problem: format!("at most {MAX_TRIALS_PER_STAGE} trials per stage, got {n}"),
                });
            }
        }
        self.learning
            .validate()
            .map_err(|(field, problem)| ConfigError { field, problem })?;
        if t.baseline + t.assisted + t.unassisted + t.practice + t.evaluation == 0 {
            return Err(ConfigError {
                field: "trials",
                problem: "the protocol has no trials".into(),
            });
        }
        Ok(())
    }
}

/// A number as a person reads it in an error: 1e308 as `1e308`, not its 309 digits.
pub fn shown(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_and_tiny_numbers_are_shown_short_in_errors() {
        let c = StudyConfig {
            time_limit: 1e308,
            ..StudyConfig::default()
        };
        let e = c.validate().unwrap_err().to_string();
        assert!(e.ends_with("got 1e308"), "{e}");
        assert!(e.len() < 100, "{e}");
        assert_eq!(shown(180.0), "180");
        assert_eq!(shown(-0.5), "-0.5");
        assert_eq!(shown(1e-300), "1e-300");
        assert_eq!(shown(f64::NAN), "NaN");
    }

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

    #[test]
    fn absurd_and_overflowing_values_are_refused_by_field() {
        // 2^32 - 1 in two stages used to wrap the sum to "the protocol has no trials".
        let mut c = StudyConfig::default();
        c.trials.baseline = u32::MAX;
        c.trials.assisted = 1;
        let e = c.validate().unwrap_err();
        assert_eq!(e.field, "trials.baseline", "{e}");
        assert!(e.problem.contains("at most 100"), "{e}");
        let mut c = StudyConfig::default();
        c.trials.evaluation = 1_000_000;
        assert_eq!(c.validate().unwrap_err().field, "trials.evaluation");
        let c = StudyConfig {
            time_limit: 1e300,
            ..StudyConfig::default()
        };
        let e = c.validate().unwrap_err();
        assert_eq!(e.field, "time_limit");
        assert!(e.problem.contains("up to 3600"), "{e}");
        let c = StudyConfig {
            reset_off_track: f64::INFINITY,
            ..StudyConfig::default()
        };
        assert_eq!(c.validate().unwrap_err().field, "reset_off_track");
    }
}
