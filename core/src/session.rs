//! A whole study session in one process: the protocol, the simulated participant, the agent
//! and the blend, tick by tick in lockstep, in exactly the order the process set runs them
//! (sim state -> student -> agent -> blend -> end-of-tick decision -> step). The process set
//! records the same ticks for the same seed; `tests/` compares the two.
//!
//! The builders here ([`simulated_student`], [`expert_demonstrations`]) are the ones the
//! input and SA processes call, so both sides start from identical drivers.

use crate::agent::{Agent, AgentParams, Demonstration};
use crate::analysis::metrics::TrialSamples;
use crate::blend::{Alphas, Blend};
use crate::control::{Channel, Controls};
use crate::drivers::Driver;
use crate::drivers::learning::LearningStudent;
use crate::drivers::pilot::Pilot;
use crate::drivers::student::{Population, StudentProfile};
use crate::events::TickEvents;
use crate::expert::{RacePlan, demonstrations};
use crate::feedback::reference::ExpertReference;
use crate::feedback::virtual_coach::{CoachParams, VirtualCoach};
use crate::geom::Vec2;
use crate::protocol::{
    Chooser, Condition, DisagreementTally, EndReason, Protocol, SkillChoice, SkillsFile, Stage,
    StudyConfig, TickOutcome, Trace, TrialClock, TrialPlan, chosen, participant_seed, zpd,
};
use crate::sim::Sim;
use crate::track::Track;
use crate::vehicle::{VehicleParams, VehicleState};
use std::sync::Arc;

/// The station every trial and practice run starts from.
pub const START_S: f64 = 0.0;

/// The simulated participant `participant` of a study: a novice drawn from the population
/// seeded by the study seed and the participant id.
pub fn participant_profile(config: &StudyConfig, participant: &str) -> StudentProfile {
    Population::new(participant_seed(config.seed, participant)).next_novice()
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

/// The agent's expert demonstrations for a study (seeded by the study seed), always recorded
/// at the study's 20 Hz whatever the session's control rate, so the agent's look-ahead in
/// recorded steps means the same distance.
pub fn expert_demonstrations(
    track: &Track,
    car: &VehicleParams,
    plan: Arc<RacePlan>,
    seed: u64,
) -> Vec<Demonstration> {
    let car = VehicleParams {
        control_period: crate::vehicle::CONTROL_PERIOD,
        ..car.clone()
    };
    demonstrations::record(track, &car, plan, demonstrations::DEMONSTRATIONS, seed)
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
    demonstrations::record(track, &demo_car, plan, 1, config.seed)
        .swap_remove(0)
        .trajectory
}

/// The virtual coach of a participant: it keeps the study's first expert demonstration lap in
/// mind ([`coach_reference_lap`]) and speaks at the session's control period, seeded by the
/// study seed and the participant id.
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
        participant_seed(config.seed, participant) ^ 0xC0AC_4FEE_DBAC_0001,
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
    /// The skill was ranked by zpd from a skills file (otherwise by the fallback).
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

/// The SkillSA skill before coached practice: zpd (eq. 3) from the skills file when there is
/// one, else the fallback tally. The coach process calls this too.
pub fn choose_skill(
    skills: Option<&SkillsFile>,
    tally: &DisagreementTally,
    assisted: &[Trace],
    unassisted: &[Trace],
) -> SkillChoice {
    match skills {
        Some(f) => zpd(f, assisted, unassisted),
        None => tally.choose(),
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
    skills: Option<&SkillsFile>,
) -> Option<Channel> {
    match config.coach {
        Chooser::Coach => None,
        Chooser::Oracle | Chooser::Random => {
            run_session(track, car, config, participant, skills, |_| {})
                .skill
                .map(|s| s.skill)
        }
    }
}

/// Runs every trial of `participant`'s protocol with the simulated student; `skills` ranks
/// the SkillSA skill by zpd as the coach does with `--skills`.
pub fn run_session(
    track: &Track,
    car: &VehicleParams,
    config: &StudyConfig,
    participant: &str,
    skills: Option<&SkillsFile>,
    mut on_tick: impl FnMut(u64),
) -> SessionRecord {
    let plan = Arc::new(RacePlan::compute(track, car));
    let protocol = Protocol::new(config, participant);
    let mut student = simulated_student(config, participant, plan.clone(), car);
    let profile = *student.profile();
    let mut agent = agent(
        expert_demonstrations(track, car, plan, config.seed),
        car.control_period,
    );
    let mut tally = DisagreementTally::default();
    let mut skill: Option<SkillChoice> = None;
    let (mut assisted, mut unassisted): (Vec<Trace>, Vec<Trace>) = (Vec::new(), Vec::new());
    let mut record = SessionRecord {
        condition: protocol.condition(),
        profile,
        skill: None,
        skill_from_file: skills.is_some(),
        trials: Vec::new(),
        ticks: Vec::new(),
    };
    let mut tick = 0u64;
    for trial in 0..protocol.trial_count() {
        if protocol.needs_skill(trial) && skill.is_none() {
            let coach = choose_skill(skills, &tally, &assisted, &unassisted);
            // The truth as the coach process would last have heard it: the profile at the
            // start of the last run (`input/truth`).
            let truth = record.trials.last().and_then(|t| {
                config
                    .learning
                    .best_skill(&t.profile_at_start, config.practice_duration)
            });
            skill = Some(chosen(
                config.coach,
                coach,
                truth,
                participant_seed(config.seed, participant),
            ));
        }
        let mut trace = Trace::default();
        let plan = protocol
            .trial(trial, skill.map(|s| s.skill))
            .expect("trial inside the protocol");
        let blend = Blend::new(plan.mode);
        let mut clock = TrialClock::new(
            plan.time_limit,
            plan.practice,
            config.stuck_time,
            config.reset_off_track,
        )
        .with_period(car.control_period);
        let first_tick = tick;
        let profile_at_start = *student.profile();
        let mut run = 0u32;
        let mut lap_time = None;
        let mut sim = Sim::new(track, car.clone(), START_S);
        student.reset();
        agent.reset();
        let reason = loop {
            let obs = sim.observation();
            let u_student = student.act(&obs);
            let out = agent.act(&obs);
            let blended = blend.apply(u_student, out.controls, out.distance_to_expert);
            let (s, d) = sim.track_position();
            let events = sim.events();
            record.ticks.push(TickRecord {
                tick,
                trial,
                run,
                run_tick: sim.tick(),
                state: *sim.state(),
                s,
                d,
                student: u_student,
                agent: out.controls,
                distance_to_expert: out.distance_to_expert,
                applied: blended.applied,
                alphas: blended.alphas,
                forced_student: blended.forced_student,
                events,
                progress: sim.progress(),
            });
            if protocol.informs_skill(trial) {
                tally.add(u_student, out.controls);
            }
            trace.push(s, Vec2::new(sim.state().x, sim.state().y));
            student.observe(blended.alphas, events.off_track);
            if let Some(t) = events.lap_completed {
                lap_time = Some(t);
            }
            let outcome = clock.after_tick(&events, sim.state().speed(), false);
            on_tick(tick);
            tick += 1;
            match outcome {
                TickOutcome::Continue => {
                    sim.step(blended.applied);
                }
                TickOutcome::Reset(_) => {
                    sim = Sim::new(track, car.clone(), START_S);
                    student.end_run();
                    student.reset();
                    agent.reset();
                    run += 1;
                }
                TickOutcome::Over(reason) => {
                    student.end_run();
                    break reason;
                }
            }
        };
        match protocol.stage(trial) {
            Some(Stage::Assisted) => assisted.push(trace),
            Some(Stage::Baseline | Stage::Unassisted) => unassisted.push(trace),
            _ => {}
        }
        record.trials.push(TrialOutcome {
            plan,
            reason,
            first_tick,
            last_tick: tick - 1,
            resets: run,
            lap_time,
            profile_at_start,
        });
    }
    record.skill = skill;
    record
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blend::Mode;
    use crate::control::Channel;
    use crate::protocol::{Stage4Mode, StageTrials};

    /// One trial per stage, of `time_limit` seconds, and a practice of `practice` seconds.
    fn one_trial_per_stage(time_limit: f64, practice: f64) -> StudyConfig {
        StudyConfig {
            time_limit,
            practice_duration: practice,
            trials: StageTrials {
                baseline: 1,
                assisted: 1,
                unassisted: 1,
                practice: 1,
                evaluation: 1,
            },
            ..StudyConfig::default()
        }
    }

    #[test]
    fn a_short_session_runs_every_stage_with_contiguous_ticks() {
        let track = Track::default_circuit();
        let car = VehicleParams::default();
        let config = StudyConfig {
            stage4: vec![Stage4Mode::SkillSa],
            ..one_trial_per_stage(4.0, 6.0)
        };
        let r = run_session(&track, &car, &config, "P-01", None, |_| {});
        assert_eq!(r.trials.len(), 5);
        assert!(r.ticks.windows(2).all(|w| w[1].tick == w[0].tick + 1));
        // 4 s trials: 81 states (t = 0 .. 4.0) each.
        assert_eq!(r.trials[0].last_tick - r.trials[0].first_tick + 1, 81);
        assert!(r.skill.is_some());
        assert!(matches!(r.trials[3].plan.mode, Mode::SkillSa(_)));
        for t in &r.ticks {
            for c in Channel::ALL {
                let a = t.alphas.get(c);
                let want = a * t.agent.get(c) + (1.0 - a) * t.student.get(c);
                assert!((t.applied.get(c) - want).abs() < 1e-12);
            }
        }
        let again = run_session(&track, &car, &config, "P-01", None, |_| {});
        assert_eq!(again, r);
    }

    #[test]
    fn under_the_null_model_nobody_learns_and_under_the_default_everybody_does() {
        use crate::drivers::learning::LearningModel;
        let track = Track::default_circuit();
        let car = VehicleParams::default();
        let short = one_trial_per_stage(20.0, 20.0);
        let none = StudyConfig {
            learning: LearningModel::None {},
            ..short.clone()
        };
        let r = run_session(&track, &car, &none, "P-02", None, |_| {});
        let first = r.trials[0].profile_at_start;
        assert!(r.trials.iter().all(|t| t.profile_at_start == first));
        assert_eq!(first, r.profile);
        let r = run_session(&track, &car, &short, "P-02", None, |_| {});
        let (a, b) = (
            r.trials[0].profile_at_start.proficiency,
            r.trials[4].profile_at_start.proficiency,
        );
        assert!(b.steer > a.steer && b.throttle > a.throttle && b.brake > a.brake);
    }
}
