//! Ranking the SkillSA skill from stages 1-3, by the score the study names: the coach process
//! and the headless session both call [`SkillRanker::choose`], so they choose alike.

use super::channel_score::{ChannelReference, TrialTicks, zpd_by_channel};
use super::config::Score;
use super::skill::{DisagreementTally, SkillChoice};
use super::zpd::{SkillsFile, Trace, zpd};
use super::{Protocol, Stage};
use crate::control::Controls;
use crate::corners::LapTrace;

/// What the coach ranks with: the score, the circuit's skills file (the paper's score), and
/// the expert's lap with the reference cohort's norms (the channel score; built only for it).
#[derive(Debug, Clone)]
pub struct SkillRanker {
    score: Score,
    skills: Option<SkillsFile>,
    reference: Option<ChannelReference>,
}

/// The trials that inform the choice, as the coach saw them.
#[derive(Debug, Clone, Default)]
pub struct StageTicks {
    /// Stage 2 (StrongSA or WeakSA), and its alphas (steer, throttle, brake).
    pub assisted: Vec<TrialTicks>,
    pub assisted_alphas: [f64; 3],
    /// Stages 1 and 3 (unassisted).
    pub unassisted: Vec<TrialTicks>,
}

impl StageTicks {
    /// The trials of `trials` (by trial number) that inform the choice, sorted by stage.
    pub fn of<'a>(
        protocol: &Protocol,
        trials: impl IntoIterator<Item = (u32, &'a TrialTicks)>,
    ) -> Self {
        let mut out = StageTicks::default();
        for (trial, ticks) in trials {
            match protocol.stage(trial) {
                Some(Stage::Assisted) => {
                    if let Some(plan) = protocol.trial(trial, None) {
                        let a = plan.mode.alphas();
                        out.assisted_alphas = [a.steer, a.throttle, a.brake];
                    }
                    out.assisted.push(ticks.clone());
                }
                Some(Stage::Baseline | Stage::Unassisted) => out.unassisted.push(ticks.clone()),
                _ => {}
            }
        }
        out
    }

    /// The fallback's tally over every unassisted tick: the student's command against the
    /// expert's at the same place of the lap (`expert`: the coach's reference lap), or, without
    /// a lap, against the agent's at the same tick. The agent is no yardstick for a slow
    /// driver: behind the expert's speed it is at full throttle (92 % of the ticks on
    /// Thunderhill, issue 23), so the throttle always looked the weakest.
    pub fn tally(&self, expert: Option<&LapTrace>) -> DisagreementTally {
        let mut tally = DisagreementTally::default();
        for t in self.unassisted.iter().flat_map(|t| &t.ticks) {
            let reference = match expert {
                None => Some(t.agent),
                Some(lap) => lap.at(t.progress * lap.lap_length()).map(|e| Controls {
                    steer: e.steer,
                    throttle: e.throttle,
                    brake: e.brake,
                }),
            };
            if let Some(r) = reference {
                tally.add(t.student, r);
            }
        }
        tally
    }
}

impl SkillRanker {
    /// The channel score against `reference` (the skills file is kept for the paper's score
    /// beside it in reports).
    pub fn channel(reference: ChannelReference, skills: Option<SkillsFile>) -> Self {
        Self {
            score: Score::Channel,
            skills,
            reference: Some(reference),
        }
    }

    /// The channel score read against `norms` (a lab's own cohort) instead of the reference's
    /// simulated novices; the paper's score has no norms and is unchanged.
    pub fn with_norms(mut self, norms: super::channel_score::ChannelNorms) -> Self {
        if let Some(r) = self.reference.as_mut() {
            r.norms = norms;
        }
        self
    }

    /// The paper's score from `skills`; without a file, the fallback tally against the
    /// expert's lap of `reference` (its norms are not used), or against the agent without one.
    pub fn paper(skills: Option<SkillsFile>, reference: Option<ChannelReference>) -> Self {
        Self {
            score: Score::Paper,
            skills,
            reference,
        }
    }

    pub fn score(&self) -> Score {
        self.score
    }

    pub fn skills(&self) -> Option<&SkillsFile> {
        self.skills.as_ref()
    }

    pub fn reference(&self) -> Option<&ChannelReference> {
        self.reference.as_ref()
    }

    /// Whether the choice comes from eq. 3 (the channel score, or the paper's with a skills
    /// file), not from the fallback tally.
    pub fn uses_eq3(&self) -> bool {
        match self.score {
            Score::Channel => self.reference.is_some(),
            Score::Paper => self.skills.is_some(),
        }
    }

    /// The SkillSA skill: eq. 3 by the study's score; the paper's score without a skills file
    /// falls back to the agent-disagreement tally.
    pub fn choose(&self, seen: &StageTicks) -> SkillChoice {
        let paths = |t: &[TrialTicks]| t.iter().map(TrialTicks::trace).collect::<Vec<Trace>>();
        match (self.score, &self.reference, &self.skills) {
            (Score::Channel, Some(reference), _) => zpd_by_channel(
                reference,
                seen.assisted_alphas,
                &seen.assisted,
                &seen.unassisted,
            ),
            (_, _, Some(file)) => zpd(file, &paths(&seen.assisted), &paths(&seen.unassisted)),
            _ => seen
                .tally(self.reference.as_ref().map(|r| &r.expert))
                .choose(),
        }
    }
}
