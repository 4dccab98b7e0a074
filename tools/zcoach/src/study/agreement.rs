//! The skill choices of a study beside the truth: per chooser (the coach live, each eq. 3
//! recomputed offline and its ablation, constant choices, the weakest channel) how often it
//! chose the learning model's best skill and the weakest channel (the Fig. 4 analogue).

use crate::metrics_cmd::SkillAgainstTruth;
use zcoach_schemas::codes::{ChannelCode, NO_CHANNEL};

/// How often a way of choosing the SkillSA skill matched the truth (the Fig. 4 analogue).
#[derive(Debug, serde::Serialize)]
pub struct Agreement {
    /// `coach (strong-sa)`, `coach (weak-sa)`: the coach's live choice, by stage-2 condition
    /// (`oracle (...)`, `random (...)` in a study with that chooser),
    /// over the participants it chose for; `eq. 3 by channel offline (...)`: the coach's default
    /// score recomputed from the recording for every participant, `eq. 3 by channel ablation`
    /// its ablation (the alone measures only); `eq. 3 paper offline (...)`: the paper's eq. 3
    /// recomputed with the report's skills file, `eq. 3 paper ablation`: the paper's ablation
    /// of it (tau_SA a constant); `always steer|throttle|brake`: a constant
    /// choice; `weakest channel`: a coach who knew the proficiencies. The eq. 3 rows count every
    /// participant with a truth, the last two those whose model has a best skill.
    pub(crate) chooser: String,
    pub(crate) n: usize,
    /// Chose the channel the learning model says SkillSA practice gains most.
    pub(crate) best: usize,
    /// Chose the weakest channel.
    pub(crate) weakest: usize,
}

/// One participant's skill choices beside the truth (the JSON report's `skill_choices`).
#[derive(Debug, Clone, serde::Serialize)]
pub(crate) struct ChoiceRow {
    pub(crate) file: String,
    /// The stage-2 condition (`strong-sa`, `weak-sa`).
    pub(crate) stage2: String,
    #[serde(flatten)]
    pub(crate) skill: SkillAgainstTruth,
}

pub(crate) fn truth_agreement(skills: &[(String, SkillAgainstTruth)]) -> Vec<Agreement> {
    // People have no truth to agree with.
    let skills: Vec<(String, SkillAgainstTruth)> =
        skills.iter().filter(|(_, s)| s.truth).cloned().collect();
    let skills = skills.as_slice();
    let mut rows: Vec<Agreement> = Vec::new();
    let mut add = |chooser: String, chosen: u8, s: &SkillAgainstTruth| {
        let i = match rows.iter().position(|a| a.chooser == chooser) {
            Some(i) => i,
            None => {
                rows.push(Agreement {
                    chooser,
                    n: 0,
                    best: 0,
                    weakest: 0,
                });
                rows.len() - 1
            }
        };
        let a = &mut rows[i];
        a.n += 1;
        a.best += usize::from(chosen == s.best);
        a.weakest += usize::from(chosen == s.weakest);
    };
    let mut sorted: Vec<&(String, SkillAgainstTruth)> = skills.iter().collect();
    sorted.sort_by(|a, b| a.0.cmp(&b.0));
    for (stage2, s) in sorted.iter().map(|x| (&x.0, &x.1)) {
        if let Some(chosen) = s.chosen {
            add(format!("{} ({stage2})", s.chooser), chosen, s);
        }
    }
    // Each score recomputed offline, by stage-2 condition, then its ablation over everyone.
    type Pick = fn(&SkillAgainstTruth) -> Option<u8>;
    let offline: [(&str, Pick, Pick); 2] = [
        ("eq. 3 by channel", |s| s.channel, |s| s.channel_ablation),
        ("eq. 3 paper", |s| s.zpd, |s| s.ablation),
    ];
    for (score, full, ablation) in offline {
        for (stage2, s) in sorted.iter().map(|x| (&x.0, &x.1)) {
            if let Some(chosen) = full(s) {
                add(format!("{score} offline ({stage2})"), chosen, s);
            }
        }
        for (_, s) in skills {
            if let Some(chosen) = ablation(s) {
                add(format!("{score} ablation"), chosen, s);
            }
        }
    }
    for (name, code) in [
        ("always steer", ChannelCode::Steer),
        ("always throttle", ChannelCode::Throttle),
        ("always brake", ChannelCode::Brake),
    ] {
        for (_, s) in skills.iter().filter(|(_, s)| s.best != NO_CHANNEL) {
            add(name.to_string(), code.code(), s);
        }
    }
    for (_, s) in skills.iter().filter(|(_, s)| s.best != NO_CHANNEL) {
        add("weakest channel".to_string(), s.weakest, s);
    }
    rows
}
