//! The study protocol of the paper (NOTES.md section 1) as data and pure functions: the study
//! configuration, the condition a participant is assigned, the list of trials with their
//! modes, when a trial or a practice run ends, and how the SkillSA skill is chosen.
//!
//! The coach process and the headless session runner both walk this, so the same study
//! config, participant and seed give the same trials in either.

mod allocation;
pub mod briefing;
pub mod channel_score;
mod clock;
mod config;
mod default_skills;
pub mod norms;
pub mod questionnaire;
mod ranker;
mod skill;
mod zpd;

pub use allocation::{AllocationError, condition, sequence_number};
pub use clock::{EndReason, TickOutcome, TrialClock};
pub use config::{
    Chooser, ConfigError, MAX_BLOCK, PERSON_RECOVERY_S, Randomisation, Score, Stage2Mode,
    Stage4Mode, StageTrials, StudyConfig, shown,
};
pub use default_skills::{
    DEFAULT_SKILLS_JSON, THUNDERHILL_SKILLS_JSON, default_skills, default_skills_for,
};
pub use ranker::{SkillRanker, StageTicks};
pub use skill::{DisagreementTally, SkillChoice, chosen};
pub use zpd::{
    LapSegment, LapSegmentation, LatentSkill, SKILLS_FORMAT, SegmentReach, SkillSegment,
    SkillsError, SkillsFile, Trace, rank_channels, rank_skills, segment_gains, zpd, zpd_ablation,
};

use crate::blend::Mode;
use crate::control::Channel;
use serde::Serialize;

/// The five stages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub enum Stage {
    /// 1: unassisted baseline.
    Baseline = 1,
    /// 2: assisted (StrongSA or WeakSA): the student modelling trials.
    Assisted = 2,
    /// 3: unassisted.
    Unassisted = 3,
    /// 4: practice, self or SkillSA, with resets.
    Practice = 4,
    /// 5: unassisted evaluation.
    Evaluation = 5,
}

impl Stage {
    pub const ALL: [Stage; 5] = [
        Stage::Baseline,
        Stage::Assisted,
        Stage::Unassisted,
        Stage::Practice,
        Stage::Evaluation,
    ];

    pub fn number(self) -> u8 {
        self as u8
    }
}

/// A participant's condition: the stage-2 assistance and the stage-4 practice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Condition {
    pub stage2: Stage2Mode,
    pub stage4: Stage4Mode,
}

impl Condition {
    pub fn name(&self) -> String {
        format!("{}/{}", self.stage2.name(), self.stage4.name())
    }
}

/// One trial of the session.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrialPlan {
    /// 0-based over the session.
    pub trial: u32,
    pub stage: Stage,
    /// 0-based within the stage.
    pub stage_trial: u32,
    pub mode: Mode,
    /// Lap time limit, or the practice duration (s).
    pub time_limit: f64,
    /// Practice: the car is put back at the start after each run until the time is up.
    pub practice: bool,
}

/// A participant's session: condition and trials.
#[derive(Debug, Clone, PartialEq)]
pub struct Protocol {
    config: StudyConfig,
    condition: Condition,
}

impl Protocol {
    /// Assigns the condition from the config's stage-2 and stage-4 lists by the study's
    /// randomisation ([`condition`]), from the condition's own random stream; refuses a
    /// participant id blocked randomisation cannot place.
    pub fn new(config: &StudyConfig, participant: &str) -> Result<Self, AllocationError> {
        Ok(Self {
            config: config.clone(),
            condition: condition(config, participant)?,
        })
    }

    pub fn config(&self) -> &StudyConfig {
        &self.config
    }

    pub fn condition(&self) -> Condition {
        self.condition
    }

    fn stage_lengths(&self) -> [(Stage, u32); 5] {
        let t = &self.config.trials;
        [
            (Stage::Baseline, t.baseline),
            (Stage::Assisted, t.assisted),
            (Stage::Unassisted, t.unassisted),
            (Stage::Practice, t.practice),
            (Stage::Evaluation, t.evaluation),
        ]
    }

    pub fn trial_count(&self) -> u32 {
        self.stage_lengths().iter().map(|(_, n)| n).sum()
    }

    /// Whether trial `trial` needs the SkillSA skill (a coached practice trial).
    pub fn needs_skill(&self, trial: u32) -> bool {
        self.condition.stage4 == Stage4Mode::SkillSa
            && self.stage_of(trial).map(|(s, _)| s) == Some(Stage::Practice)
    }

    /// Trials the skill choice is made from: stages 1 to 3 (the paper's tau_student and
    /// tau_SA).
    pub fn informs_skill(&self, trial: u32) -> bool {
        matches!(
            self.stage_of(trial).map(|(s, _)| s),
            Some(Stage::Baseline | Stage::Assisted | Stage::Unassisted)
        )
    }

    /// The stage of trial `trial`.
    pub fn stage(&self, trial: u32) -> Option<Stage> {
        self.stage_of(trial).map(|(s, _)| s)
    }

    fn stage_of(&self, trial: u32) -> Option<(Stage, u32)> {
        let mut first = 0;
        for (stage, n) in self.stage_lengths() {
            if trial < first + n {
                return Some((stage, trial - first));
            }
            first += n;
        }
        None
    }

    /// Trial `trial`, or `None` past the end. `skill` is the practised channel for SkillSA
    /// practice (required there: a coached practice trial without one is a caller bug, and
    /// falls back to steering).
    pub fn trial(&self, trial: u32, skill: Option<Channel>) -> Option<TrialPlan> {
        let (stage, stage_trial) = self.stage_of(trial)?;
        let mode = match stage {
            Stage::Baseline | Stage::Unassisted | Stage::Evaluation => Mode::Baseline,
            Stage::Assisted => self.condition.stage2.mode(),
            Stage::Practice => match self.condition.stage4 {
                Stage4Mode::SelfPractice => Mode::SelfPractice,
                Stage4Mode::SkillSa => Mode::SkillSa(skill.unwrap_or(Channel::Steer)),
            },
        };
        let practice = stage == Stage::Practice;
        Some(TrialPlan {
            trial,
            stage,
            stage_trial,
            mode,
            time_limit: if practice {
                self.config.practice_duration
            } else {
                self.config.time_limit
            },
            practice,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_protocol_has_nine_trials_in_stage_order() {
        let p = Protocol::new(&StudyConfig::default(), "P-01").unwrap();
        assert_eq!(p.trial_count(), 2 + 2 + 1 + 1 + 3);
        let stages: Vec<u8> = (0..p.trial_count())
            .map(|i| p.trial(i, Some(Channel::Brake)).unwrap().stage.number())
            .collect();
        assert_eq!(stages, [1, 1, 2, 2, 3, 4, 5, 5, 5]);
        assert!(p.trial(p.trial_count(), None).is_none());
        let practice = p.trial(5, Some(Channel::Brake)).unwrap();
        assert!(practice.practice);
        assert_eq!(practice.time_limit, 300.0);
        assert_eq!(p.trial(0, None).unwrap().mode, Mode::Baseline);
        let assisted = p.trial(2, None).unwrap().mode;
        assert!(assisted == Mode::StrongSa || assisted == Mode::WeakSa);
    }

    #[test]
    fn conditions_are_seeded_per_participant_and_cover_the_choices() {
        let c = StudyConfig::default();
        assert_eq!(
            Protocol::new(&c, "P-01").unwrap().condition(),
            Protocol::new(&c, "P-01").unwrap().condition()
        );
        let seen: std::collections::HashSet<String> = (0..40)
            .map(|i| {
                Protocol::new(&c, &format!("P-{i:02}"))
                    .unwrap()
                    .condition()
                    .name()
            })
            .collect();
        assert_eq!(seen.len(), 4, "{seen:?}");
    }

    #[test]
    fn skill_trials_are_the_coached_practice_only() {
        let c = StudyConfig {
            stage4: vec![Stage4Mode::SkillSa],
            ..StudyConfig::default()
        };
        let p = Protocol::new(&c, "P-01").unwrap();
        let coached: Vec<u32> = (0..p.trial_count()).filter(|&t| p.needs_skill(t)).collect();
        assert_eq!(coached, [5]);
        assert_eq!(
            p.trial(5, Some(Channel::Throttle)).unwrap().mode,
            Mode::SkillSa(Channel::Throttle)
        );
        let informing: Vec<u32> = (0..p.trial_count())
            .filter(|&t| p.informs_skill(t))
            .collect();
        assert_eq!(informing, [0, 1, 2, 3, 4]);
    }
}
