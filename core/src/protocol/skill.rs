//! The skill choice as a value, who makes it (`chosen`), and the paper's score's fallback.
//!
//! The paper ranks skills by zpd (eq. 3), which with the paper's score needs the expert's
//! skill segmentation. Without it the coach falls back to *disagreement*: over the unassisted
//! trials that inform the choice (stages 1 and 3), the mean absolute difference between the
//! student's command and the expert's at the same place of the lap (the agent's at the same
//! tick where no expert lap is known; `StageTicks::tally`) per channel, steering divided by
//! its range of 2 so every channel is a fraction of its travel. The channel where the student
//! departs most is practised; the scores are published as such (`from_skills = 0`).

use super::config::Chooser;
use crate::control::{Channel, Controls};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Uniform};

/// Running sums of |student - reference| per channel.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DisagreementTally {
    sums: [f64; 3],
    ticks: u64,
}

/// Scores per channel (higher: more to gain) and the argmax.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkillChoice {
    pub scores: [f64; 3],
    pub skill: Channel,
}

impl DisagreementTally {
    pub fn add(&mut self, student: Controls, reference: Controls) {
        self.sums[0] += (student.steer - reference.steer).abs() / 2.0;
        self.sums[1] += (student.throttle - reference.throttle).abs();
        self.sums[2] += (student.brake - reference.brake).abs();
        self.ticks += 1;
    }

    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// The choice; with no ticks at all, steering (the first channel) with zero scores.
    pub fn choose(&self) -> SkillChoice {
        let n = self.ticks.max(1) as f64;
        SkillChoice::from_scores(self.sums.map(|s| s / n))
    }
}

impl SkillChoice {
    /// The scores with their argmax (ties go to the first channel).
    pub fn from_scores(scores: [f64; 3]) -> Self {
        let mut best = 0;
        for i in 1..3 {
            if scores[i] > scores[best] {
                best = i;
            }
        }
        SkillChoice {
            scores,
            skill: Channel::ALL[best],
        }
    }
}

/// The skill practised under `chooser`: the coach's own choice, the truth's best skill (the
/// oracle; where the truth has none, nothing is learnt and the coach's choice stands), or a
/// channel drawn for the participant from `seed` (its random-skill stream,
/// [`crate::streams::Purpose::RandomSkill`]). The coach's scores
/// are kept either way: what it would have chosen stays on record beside what was practised.
pub fn chosen(
    chooser: Chooser,
    coach: SkillChoice,
    truth_best: Option<Channel>,
    seed: u64,
) -> SkillChoice {
    let skill = match chooser {
        Chooser::Coach => coach.skill,
        Chooser::Oracle => truth_best.unwrap_or(coach.skill),
        Chooser::Random => {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            Channel::ALL[Uniform::new(0, 3).expect("valid range").sample(&mut rng)]
        }
    };
    SkillChoice { skill, ..coach }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_channel_furthest_from_the_agent_wins() {
        let mut t = DisagreementTally::default();
        let agent = Controls {
            steer: 0.0,
            throttle: 0.5,
            brake: 0.0,
        };
        // Steering off by 0.6 of 2 (0.3 of travel), brake off by 0.4 of 1.
        t.add(
            Controls {
                steer: 0.6,
                throttle: 0.5,
                brake: 0.4,
            },
            agent,
        );
        let c = t.choose();
        assert_eq!(c.skill, Channel::Brake);
        assert!((c.scores[0] - 0.3).abs() < 1e-12);
        assert_eq!(DisagreementTally::default().choose().skill, Channel::Steer);
    }

    #[test]
    fn the_oracle_takes_the_truth_and_random_draws_every_channel_by_seed() {
        let coach = SkillChoice::from_scores([0.3, 0.1, 0.2]);
        let truth = Some(Channel::Brake);
        assert_eq!(
            chosen(Chooser::Coach, coach, truth, 1).skill,
            Channel::Steer
        );
        let oracle = chosen(Chooser::Oracle, coach, truth, 1);
        assert_eq!(
            (oracle.skill, oracle.scores),
            (Channel::Brake, coach.scores)
        );
        assert_eq!(
            chosen(Chooser::Oracle, coach, None, 1).skill,
            Channel::Steer
        );
        let draws: Vec<Channel> = (0..60)
            .map(|seed| chosen(Chooser::Random, coach, truth, seed).skill)
            .collect();
        for c in Channel::ALL {
            let n = draws.iter().filter(|d| **d == c).count();
            assert!((10..=30).contains(&n), "{c:?} drawn {n} of 60");
        }
        assert_eq!(
            draws,
            (0..60)
                .map(|s| chosen(Chooser::Random, coach, truth, s).skill)
                .collect::<Vec<_>>()
        );
    }
}
