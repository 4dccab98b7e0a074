//! The coach's ranker for a study: the channel score's reference (the expert's lap, its corners,
//! and the norms of a reference cohort of simulated novices) and the score the study names.

use super::{TickRecord, agent, coach_reference_lap, expert_demonstrations};
use crate::blend::{Blend, Mode};
use crate::corners::{CornerMap, FinderParams, LapTrace};
use crate::drivers::pilot::Pilot;
use crate::drivers::student::Population;
use crate::expert::RacePlan;
use crate::protocol::channel_score::{
    ChannelNorms, ChannelReference, CoachTick, TrialTicks, alone_measures, assisted_measures,
};
use crate::protocol::{Score, SkillRanker, SkillsFile, StudyConfig};
use crate::runner::{Assist, TrialConfig, run_trial};
use crate::streams::{Purpose, study_stream};
use crate::track::Track;
use crate::vehicle::VehicleParams;
use std::sync::Arc;

/// The reference cohort the channel score's norms come from (`protocol::channel_score`):
/// novices drawn from the study's coach-cohort stream (no participant is drawn from it), each
/// driving one unassisted and one StrongSA trial. What "a typical novice" means to the coach.
pub const REFERENCE_COHORT: usize = 40;

/// What the coach's channel score compares with: the study's expert lap
/// ([`coach_reference_lap`]), its corners, and the reference cohort's norms.
pub fn channel_reference(
    track: &Track,
    car: &VehicleParams,
    plan: Arc<RacePlan>,
    config: &StudyConfig,
) -> ChannelReference {
    let mut reference = expert_reference(track, car, plan.clone(), config);
    let demos = expert_demonstrations(track, car, plan.clone(), config.seed);
    let trial = TrialConfig {
        time_limit: config.time_limit,
        ..TrialConfig::default()
    };
    let (mut with, mut alone) = (Vec::new(), Vec::new());
    let cohort_seed = study_stream(config.seed, Purpose::CoachCohort);
    for profile in Population::novices(cohort_seed, REFERENCE_COHORT) {
        let pilot = || Pilot::new(plan.clone(), car.clone(), profile.errors(), profile.seed);
        let r = run_trial(track, car, &mut pilot(), None, &trial, |_| {});
        let lap = LapTrace::from_trajectory(&r.trajectory, track.length());
        alone.push(alone_measures(&lap, &reference));
        let mut agent = agent(demos.clone(), car.control_period);
        let assist = Assist {
            agent: &mut agent,
            blend: Blend::new(Mode::StrongSa),
        };
        let r = run_trial(track, car, &mut pilot(), Some(assist), &trial, |_| {});
        with.push(assisted_measures(&TrialTicks::from_trajectory(
            &r.trajectory,
        )));
    }
    reference.norms = ChannelNorms::of(&with, &alone);
    reference
}

/// The study's expert lap ([`coach_reference_lap`]) and its corners, without norms (what the
/// paper's score's fallback compares with).
fn expert_reference(
    track: &Track,
    car: &VehicleParams,
    plan: Arc<RacePlan>,
    config: &StudyConfig,
) -> ChannelReference {
    let (expert, corners) = expert_lap_and_corners(track, car, plan, config);
    ChannelReference {
        expert,
        corners,
        norms: ChannelNorms::of(&[], &[]),
    }
}

/// The coach's reference lap ([`coach_reference_lap`]) as a trace by distance, and the
/// corners found on it: what every score compares a student's corner with.
pub(crate) fn expert_lap_and_corners(
    track: &Track,
    car: &VehicleParams,
    plan: Arc<RacePlan>,
    config: &StudyConfig,
) -> (LapTrace, CornerMap) {
    let lap = coach_reference_lap(track, car, plan, config);
    let expert = LapTrace::from_trajectory(&lap, track.length());
    let corners = CornerMap::find(track.centre(), Some(&expert), &FinderParams::default());
    (expert, corners)
}

/// The coach's ranker for a study: its score, the circuit's skills file, and the channel
/// score's reference. The coach process builds the same one.
pub fn skill_ranker(
    track: &Track,
    car: &VehicleParams,
    config: &StudyConfig,
    skills: Option<SkillsFile>,
) -> SkillRanker {
    let plan = Arc::new(RacePlan::compute(track, car));
    match config.score {
        Score::Channel => SkillRanker::channel(channel_reference(track, car, plan, config), skills),
        Score::Paper => {
            SkillRanker::paper(skills, Some(expert_reference(track, car, plan, config)))
        }
    }
}

impl TickRecord {
    /// The tick as the coach process sees it (`period`: seconds per tick).
    pub fn coach_tick(&self, period: f64) -> CoachTick {
        CoachTick {
            run: self.run,
            progress: self.progress,
            run_time: self.run_tick as f64 * period,
            s: self.s,
            x: self.state.x,
            y: self.state.y,
            speed: self.state.speed(),
            d: self.d,
            student: self.student,
            agent: self.agent,
            forced_student: self.forced_student,
        }
    }
}
