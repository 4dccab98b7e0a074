//! The participants of a power study (or of one shard of it), simulated in this process: each
//! seed's rankers and expert paths set up once, then every participant's session and what it
//! contributes (Table II's changes, the coach's agreement, every chooser's estimate).

use super::{Outcome, RESAMPLE};
use crate::metrics_cmd::{FileReport, SkillAgainstTruth, TrialLabel, expert_paths, measure};
use crate::study::change;
use crate::study::run::{Assignment, group_configs, group_of};
use crate::study::shard::Shard;
use anyhow::Result;
use std::collections::BTreeMap;
use std::sync::Arc;
use zcoach_core::drivers::learning::LearningModel;
use zcoach_core::expert::RacePlan;
use zcoach_core::geom::Vec2;
use zcoach_core::protocol::{Score, SkillRanker, SkillsFile, StudyConfig};
use zcoach_core::session::{
    SessionRecord, estimates, expert_demonstrations, run_session, skill_ranker,
};
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;
use zcoach_runtime::convert::channel_code;

/// One participant of the power study: (model, study, participant number from 1).
pub type Item = (usize, usize, usize);

/// The participants shard `shard` owns, counted model by model, study by study (contiguous
/// blocks, so that a shard sets up few seeds), and how many the whole study has.
pub fn shard_items(
    shard: Shard,
    models: usize,
    studies: usize,
    largest: usize,
) -> (Vec<Item>, usize) {
    let all: Vec<Item> = (0..models)
        .flat_map(|m| (0..studies).flat_map(move |k| (1..=largest).map(move |i| (m, k, i))))
        .collect();
    let total = all.len();
    let owned = all
        .into_iter()
        .enumerate()
        .filter(|(j, _)| shard.owns_block(*j, total))
        .map(|(_, item)| item)
        .collect();
    (owned, total)
}

/// What every participant of the study shares.
pub struct Simulation<'a> {
    pub track: &'a Track,
    pub base: &'a StudyConfig,
    pub models: &'a [(String, LearningModel)],
    /// Study k's seed.
    pub seeds: &'a [u64],
    pub assignment: Assignment,
    pub skills: Option<SkillsFile>,
    /// The score the study's coach ranks by.
    pub score: Score,
    pub jobs: usize,
}

/// A seed's rankers (the study's, and the channel score's for the benchmark when the study
/// ranks otherwise) and the expert paths its metrics compare with.
struct SeedSetup {
    ranker: SkillRanker,
    channel: Option<SkillRanker>,
    expert: Vec<Vec<Vec2>>,
}

impl Simulation<'_> {
    /// Every item's outcome, in the items' order, with a progress bar.
    pub fn run(&self, items: &[Item]) -> Result<Vec<Outcome>> {
        let car = VehicleParams::default();
        let setups = self.set_up(items, &car)?;
        let bar = crate::progress::bar(items.len() as u64, "participants");
        let started = std::time::Instant::now();
        let outcomes = crate::jobs::in_order(self.jobs, items, |&(m, k, i)| {
            let out = self.participant(&setups[&k], m, k, i, &car);
            bar.inc(1);
            out
        })?;
        bar.finish_and_clear();
        let studies: std::collections::BTreeSet<_> =
            items.iter().map(|&(m, k, _)| (m, k)).collect();
        eprintln!(
            "{} participants in {} studies in {:.0} s",
            items.len(),
            studies.len(),
            started.elapsed().as_secs_f64()
        );
        Ok(outcomes)
    }

    /// The seeds the items need, each set up once (the coach's reference lap is the seed's
    /// first demonstration).
    fn set_up(&self, items: &[Item], car: &VehicleParams) -> Result<BTreeMap<usize, SeedSetup>> {
        let mut needed: Vec<usize> = items.iter().map(|&(_, k, _)| k).collect();
        needed.sort_unstable();
        needed.dedup();
        let plan = Arc::new(RacePlan::compute(self.track, car));
        let setups = crate::jobs::in_order(self.jobs, &needed, |&k| {
            let study = StudyConfig {
                seed: self.seeds[k],
                score: self.score,
                ..self.base.clone()
            };
            let ranker = skill_ranker(self.track, car, &study, self.skills.clone());
            let channel = (self.score != Score::Channel).then(|| {
                let study = StudyConfig {
                    score: Score::Channel,
                    ..study.clone()
                };
                skill_ranker(self.track, car, &study, self.skills.clone())
            });
            // The expert paths the seed's metrics compare with (the recordings' own
            // demonstrations).
            let demos = expert_demonstrations(self.track, car, plan.clone(), self.seeds[k]);
            let expert = expert_paths(&demos, RESAMPLE);
            (
                k,
                SeedSetup {
                    ranker,
                    channel,
                    expert,
                },
            )
        })?;
        Ok(setups.into_iter().collect())
    }

    /// Participant `i` of study `k` under model `m`: the session and what it contributes.
    fn participant(
        &self,
        setup: &SeedSetup,
        m: usize,
        k: usize,
        i: usize,
        car: &VehicleParams,
    ) -> Outcome {
        let study = StudyConfig {
            seed: self.seeds[k],
            learning: self.models[m].1,
            ..self.base.clone()
        };
        let config = &group_configs(&study, self.assignment)[group_of(self.assignment, i)].1;
        let id = format!("P-{i:02}");
        // Power studies number their participants P-01, P-02, ...: every randomisation places them.
        let record = run_session(self.track, car, config, &id, &setup.ranker, |_| {})
            .expect("a numbered participant id");
        let mut out = outcome(&record, config, &id, &setup.expert);
        out.estimates = estimates(
            &record,
            config,
            &id,
            &setup.ranker,
            setup.channel.as_ref().unwrap_or(&setup.ranker),
            car.control_period,
        )
        .map(|e| (record.condition.stage2, e));
        out
    }
}

/// Table II's changes and the skill agreement of one in-process session.
fn outcome(
    record: &SessionRecord,
    config: &StudyConfig,
    id: &str,
    expert: &[Vec<zcoach_core::geom::Vec2>],
) -> Outcome {
    let period = VehicleParams::default().control_period;
    let measured = record
        .trials
        .iter()
        .enumerate()
        .filter(|(_, t)| !t.plan.practice)
        .map(|(index, t)| {
            let label = TrialLabel {
                participant: id.to_string(),
                trial: t.plan.trial,
                stage: t.plan.stage.number(),
                mode: t.plan.mode.name().to_string(),
            };
            (label, record.trial_samples(index, period))
        })
        .collect();
    let (trials, consistency) = measure(measured, expert, RESAMPLE);
    let skill = skill_against_truth(record, config);
    let mut baseline = zcoach_core::analysis::baseline::truth_values(
        record.profile.proficiency.to_array(),
        record.profile.aggression,
        config.learning.rates(&record.profile),
    );
    baseline.extend(crate::study::baseline::stage1_of(&trials));
    let report = FileReport {
        file: String::new(),
        participant: id.to_string(),
        condition: record.condition.name(),
        trials,
        consistency,
        coach_norms: zcoach_core::protocol::norms::SIMULATED.to_string(),
        skill,
        truth_at_start: None,
    };
    let strong = record.condition.stage2 == zcoach_core::protocol::Stage2Mode::StrongSa;
    Outcome {
        change: change(&report),
        estimates: None,
        agreed: skill
            .filter(|s| strong && s.best != zcoach_schemas::codes::NO_CHANNEL)
            .and_then(|s| Some((s.chosen? == s.best, s.chosen? == s.weakest))),
        baseline,
    }
}

/// The coach's choice beside the truth at the start of stage 4, as the recording says it.
fn skill_against_truth(record: &SessionRecord, config: &StudyConfig) -> Option<SkillAgainstTruth> {
    let chosen = record.skill.map(|s| channel_code(s.skill));
    let stage4 = record
        .trials
        .iter()
        .find(|t| t.plan.stage == zcoach_core::protocol::Stage::Practice)?;
    let profile = &stage4.profile_at_start;
    Some(SkillAgainstTruth {
        chooser: config.coach.name(),
        chosen,
        truth: true,
        zpd: None,
        ablation: None,
        channel: None,
        channel_ablation: None,
        best: config
            .learning
            .best_skill(profile, config.practice_duration)
            .map_or(zcoach_schemas::codes::NO_CHANNEL, channel_code),
        weakest: channel_code(profile.weakest()),
    })
}
