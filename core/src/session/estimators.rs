//! The estimator benchmark (issue 23): every way of choosing the SkillSA skill, applied to the
//! same participant's stages 1-3, beside the truth at the moment of the choice. What each one
//! reads is its own business; only the oracle reads the truth (it is the benchmark's ceiling).

use super::{SessionRecord, TickRecord};
use crate::control::Channel;
use crate::protocol::channel_score::{TrialTicks, zpd_by_channel, zpd_by_channel_ablation};
use crate::protocol::{
    Chooser, Protocol, SkillChoice, SkillRanker, Stage, StageTicks, StudyConfig, Trace, chosen,
    zpd, zpd_ablation,
};
use crate::streams::{Purpose, participant_stream};
use std::collections::BTreeMap;

/// The choosers compared, in the table's order.
pub const ESTIMATORS: [&str; 11] = [
    "coach",
    "eq3-channel",
    "eq3-channel-ablation",
    "eq3-paper",
    "eq3-paper-ablation",
    "fallback",
    "always-steer",
    "always-throttle",
    "always-brake",
    "random",
    "oracle",
];

/// One participant's truth at the choice and each estimator's choice (`None`: the estimator
/// cannot choose here, e.g. the paper's score without a skills file, the oracle where the
/// truth has no best skill).
#[derive(Debug, Clone, PartialEq)]
pub struct Estimates {
    pub weakest: Channel,
    pub best: Option<Channel>,
    pub choices: Vec<(&'static str, Option<Channel>)>,
}

impl SessionRecord {
    /// Stages 1-3 as the coach saw them (`period`: seconds per tick).
    pub fn stage_ticks(&self, protocol: &Protocol, period: f64) -> StageTicks {
        let mut by_trial: BTreeMap<u32, TrialTicks> = BTreeMap::new();
        for t in self
            .ticks
            .iter()
            .filter(|t| protocol.informs_skill(t.trial))
        {
            by_trial
                .entry(t.trial)
                .or_default()
                .push(TickRecord::coach_tick(t, period));
        }
        StageTicks::of(protocol, by_trial.iter().map(|(k, v)| (*k, v)))
    }
}

/// Every estimator's choice for `participant`'s session. `ranker` is the study's (its skills
/// file serves the paper's score); `channel` is the channel score's (the study's own ranker
/// when the study ranks by channel).
pub fn estimates(
    record: &SessionRecord,
    config: &StudyConfig,
    participant: &str,
    ranker: &SkillRanker,
    channel: &SkillRanker,
    period: f64,
) -> Option<Estimates> {
    let protocol = Protocol::new(config, participant).ok()?;
    // The truth as the oracle reads it: the profile when the last trial before practice began.
    let practice = record
        .trials
        .iter()
        .position(|t| t.plan.stage == Stage::Practice)?;
    let profile = &record.trials[practice.checked_sub(1)?].profile_at_start;
    let best = config
        .learning
        .best_skill(profile, config.practice_duration);
    let seen = record.stage_ticks(&protocol, period);
    let paths = |t: &[TrialTicks]| t.iter().map(TrialTicks::trace).collect::<Vec<Trace>>();
    let skill = |c: SkillChoice| Some(c.skill);
    // The channel score's norms are the channel ranker's (a paper-score ranker's reference is
    // the expert's lap alone, without norms); the fallback needs only the expert's lap.
    let reference = channel.reference();
    let expert = ranker.reference().or(reference).map(|r| &r.expert);
    let coach = ranker.choose(&seen);
    let mut choices: Vec<(&'static str, Option<Channel>)> = vec![
        ("coach", skill(coach)),
        (
            "eq3-channel",
            reference.and_then(|r| {
                skill(zpd_by_channel(
                    r,
                    seen.assisted_alphas,
                    &seen.assisted,
                    &seen.unassisted,
                ))
            }),
        ),
        (
            "eq3-channel-ablation",
            reference.and_then(|r| skill(zpd_by_channel_ablation(r, &seen.unassisted))),
        ),
        (
            "eq3-paper",
            ranker
                .skills()
                .and_then(|f| skill(zpd(f, &paths(&seen.assisted), &paths(&seen.unassisted)))),
        ),
        (
            "eq3-paper-ablation",
            ranker
                .skills()
                .and_then(|f| skill(zpd_ablation(f, &paths(&seen.unassisted), 0.0))),
        ),
        ("fallback", skill(seen.tally(expert).choose())),
    ];
    for c in Channel::ALL {
        let name = match c {
            Channel::Steer => "always-steer",
            Channel::Throttle => "always-throttle",
            Channel::Brake => "always-brake",
        };
        choices.push((name, Some(c)));
    }
    let seed = participant_stream(config.seed, participant, Purpose::RandomSkill);
    choices.push(("random", skill(chosen(Chooser::Random, coach, best, seed))));
    choices.push(("oracle", best));
    Some(Estimates {
        weakest: profile.weakest(),
        best,
        choices,
    })
}
