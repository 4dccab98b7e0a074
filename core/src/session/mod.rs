//! A whole study session in one process: the protocol, the simulated participant, the agent
//! and the blend, tick by tick in lockstep, in exactly the order the process set runs them
//! (sim state -> student -> agent -> blend -> end-of-tick decision -> step). The process set
//! records the same ticks for the same seed; `tests/` compares the two.
//!
//! The builders here ([`simulated_student`], [`expert_demonstrations`]) are the ones the
//! input and SA processes call, so both sides start from identical drivers.

mod estimators;
mod ranking;
mod run;

pub use estimators::{ESTIMATORS, Estimates, estimates};
pub use ranking::{REFERENCE_COHORT, channel_reference, skill_ranker};
pub use run::run_session;

use crate::agent::{Agent, AgentParams, Demonstration};
use crate::analysis::metrics::TrialSamples;
use crate::blend::Alphas;
use crate::control::{Channel, Controls};
use crate::drivers::learning::LearningStudent;
use crate::drivers::pilot::Pilot;
use crate::drivers::student::{Population, StudentProfile};
use crate::events::TickEvents;
use crate::expert::{RacePlan, demonstrations};
use crate::feedback::reference::ExpertReference;
use crate::feedback::virtual_coach::{CoachParams, VirtualCoach};
use crate::geom::Vec2;
use crate::protocol::{
    Chooser, Condition, EndReason, SkillChoice, SkillRanker, StudyConfig, TrialPlan,
};
use crate::streams::{Purpose, participant_stream, study_stream};
use crate::track::Track;
use crate::vehicle::{VehicleParams, VehicleState};
use std::sync::Arc;
/// The station every trial and practice run starts from.
pub const START_S: f64 = 0.0;

/// The simulated participant `participant` of a study: a novice drawn from the participant's
/// profile stream, whose faults fall by the participant's faults stream (its `seed`); neither
/// shares a bit with the condition's draw ([`crate::streams`]).
pub fn participant_profile(config: &StudyConfig, participant: &str) -> StudentProfile {
    let profile_seed = participant_stream(config.seed, participant, Purpose::StudentProfile);
    StudentProfile {
        seed: participant_stream(config.seed, participant, Purpose::StudentFaults),
        ..Population::new(profile_seed).next_novice()
    }
}

/// The simulated participant as a driver who learns by the study's learning model.
pub fn simulated_student(
    config: &StudyConfig,
    participant: &str,
    plan: Arc<RacePlan>,
    car: &VehicleParams,
) -> LearningStudent {
    let profile = participant_profile(config, participant);
    let pilot = Pilot::new(plan, car.clone(), profile.errors(), profile.seed);
    LearningStudent::new(pilot, profile, config.learning, car.control_period)
}

/// The seed of the demonstrations of the study seeded `study_seed` (its demonstrations
/// stream): lap `k` is `demonstrations::pilot(.., demonstration_seed(study_seed), k)`'s.
pub fn demonstration_seed(study_seed: u64) -> u64 {
    study_stream(study_seed, Purpose::ExpertDemonstrations)
}

/// The study's `n` expert demonstration laps driven by `car`, from the demonstrations stream
/// of the study seeded `study_seed`: every reader of a study's demonstrations (the agent, the
/// coaches' reference lap, the viewer's line, the metrics' expert paths) starts here, so all
/// see the same laps.
pub fn demonstration_laps(
    track: &Track,
    car: &VehicleParams,
    plan: Arc<RacePlan>,
    n: usize,
    study_seed: u64,
) -> Vec<crate::runner::TrialResult> {
    demonstrations::record(track, car, plan, n, demonstration_seed(study_seed))
}

/// The agent's expert demonstrations for the study seeded `study_seed` (from its
/// demonstrations stream), always recorded
/// at the study's 20 Hz whatever the session's control rate, so the agent's look-ahead in
/// recorded steps means the same distance.
pub fn expert_demonstrations(
    track: &Track,
    car: &VehicleParams,
    plan: Arc<RacePlan>,
    study_seed: u64,
) -> Vec<Demonstration> {
    let car = VehicleParams {
        control_period: crate::vehicle::CONTROL_PERIOD,
        ..car.clone()
    };
    demonstration_laps(
        track,
        &car,
        plan,
        demonstrations::DEMONSTRATIONS,
        study_seed,
    )
    .iter()
    .map(demonstrations::to_demonstration)
    .collect()
}

/// The expert lap the coaches keep in mind: the study's first demonstration, recorded at
/// 20 Hz like the agent's.
pub fn coach_reference_lap(
    track: &Track,
    car: &VehicleParams,
    plan: Arc<RacePlan>,
    config: &StudyConfig,
) -> crate::runner::Trajectory {
    let demo_car = VehicleParams {
        control_period: crate::vehicle::CONTROL_PERIOD,
        ..car.clone()
    };
    demonstration_laps(track, &demo_car, plan, 1, config.seed)
        .swap_remove(0)
        .trajectory
}

/// The circuit's corners as the study's coaches see them: found on the lane centre and widened
/// to where the study's expert lap ([`coach_reference_lap`]) brakes and is back at full throttle.
pub fn study_corners(
    track: &Track,
    car: &VehicleParams,
    config: &StudyConfig,
) -> crate::corners::CornerMap {
    let plan = Arc::new(RacePlan::compute(track, car));
    ranking::expert_lap_and_corners(track, car, plan, config).1
}

/// The virtual coach of a participant: it keeps the study's first expert demonstration lap in
/// mind ([`coach_reference_lap`]) and speaks at the session's control period, from the
/// participant's virtual-coach stream.
pub fn virtual_coach(
    track: &Track,
    car: &VehicleParams,
    lap: &crate::runner::Trajectory,
    config: &StudyConfig,
    participant: &str,
) -> VirtualCoach {
    let reference = ExpertReference::from_lap(lap, track.length());
    let params = CoachParams {
        period: car.control_period,
        ..CoachParams::default()
    };
    VirtualCoach::new(
        reference,
        params,
        participant_stream(config.seed, participant, Purpose::VirtualCoach),
    )
}

/// The corner coach of a session, against the same lap by distance; `None` where that lap did
/// not finish. Its lines are at most `max_len` bytes (the feedback message's text).
pub fn corner_coach(
    track: &Track,
    lap: &crate::runner::Trajectory,
    max_len: usize,
) -> Option<crate::feedback::corner_coach::CornerCoach> {
    let expert = crate::corners::LapTrace::from_trajectory(lap, track.length());
    crate::feedback::corner_coach::CornerCoach::new(track.centre(), expert, max_len)
}

/// A fresh agent over the demonstrations, commanding every `control_period` seconds.
pub fn agent(demos: Vec<Demonstration>, control_period: f64) -> Agent {
    Agent::new(
        demos,
        AgentParams {
            control_period,
            ..AgentParams::default()
        },
    )
}

/// One tick of the session, as the process set publishes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickRecord {
    pub tick: u64,
    pub trial: u32,
    pub run: u32,
    pub run_tick: u64,
    pub state: VehicleState,
    pub s: f64,
    pub d: f64,
    pub student: Controls,
    pub agent: Controls,
    pub distance_to_expert: f64,
    pub applied: Controls,
    pub alphas: Alphas,
    pub forced_student: bool,
    /// What the sim detected on reaching `state` (lap, lane invasion, off track).
    pub events: TickEvents,
    /// Lap fraction covered in this run, 1 at the tick a lap completes (as `sim/state`).
    pub progress: f64,
}

/// How a trial ended.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialOutcome {
    pub plan: TrialPlan,
    pub reason: EndReason,
    pub first_tick: u64,
    pub last_tick: u64,
    pub resets: u32,
    pub lap_time: Option<f64>,
    /// The student's hidden profile when the trial started (the truth of a simulated study).
    pub profile_at_start: StudentProfile,
}

/// The whole session.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionRecord {
    pub condition: Condition,
    pub profile: StudentProfile,
    pub skill: Option<SkillChoice>,
    /// The skill was ranked by eq. 3 (the channel score, or the paper's from a skills file),
    /// not by the fallback tally.
    pub skill_from_file: bool,
    pub trials: Vec<TrialOutcome>,
    pub ticks: Vec<TickRecord>,
}

impl SessionRecord {
    /// The ticks of trial `index` (its place in `trials`).
    pub fn trial_ticks(&self, index: usize) -> &[TickRecord] {
        let t = &self.trials[index];
        let first = self.ticks.partition_point(|r| r.tick < t.first_tick);
        let end = self.ticks.partition_point(|r| r.tick <= t.last_tick);
        &self.ticks[first..end]
    }

    /// What Table II's metrics are computed from for trial `index`, exactly as `zcoach
    /// metrics` takes it from the trial's `sim/state` messages.
    pub fn trial_samples(&self, index: usize, period: f64) -> TrialSamples {
        let ticks = self.trial_ticks(index);
        TrialSamples {
            time: ticks.iter().map(|t| t.run_tick as f64 * period).collect(),
            position: ticks
                .iter()
                .map(|t| Vec2::new(t.state.x, t.state.y))
                .collect(),
            accel: ticks
                .iter()
                .map(|t| Vec2::new(t.state.ax, t.state.ay))
                .collect(),
            progress: ticks.last().map_or(0.0, |t| t.progress),
            lap_time: ticks.iter().find_map(|t| t.events.lap_completed),
            lane_invasions: ticks.iter().filter(|t| t.events.lane_invasion).count() as u32,
        }
    }
}

/// The skill an oracle or random study prescribes to the coach (`None`: the coach chooses).
/// The oracle's is the headless session's, whose student is the one the process set runs
/// (the same ticks, tested): the truth is read here, by the simulator's side, so that the
/// coach process is told a skill and never reads the truth itself.
pub fn prescribed_skill(
    track: &Track,
    car: &VehicleParams,
    config: &StudyConfig,
    participant: &str,
    ranker: &SkillRanker,
) -> Option<Channel> {
    match config.coach {
        Chooser::Coach => None,
        Chooser::Oracle | Chooser::Random => {
            run_session(track, car, config, participant, ranker, |_| {})
                .ok()?
                .skill
                .map(|s| s.skill)
        }
    }
}
