//! The headless session: every trial of a participant's protocol in lockstep, in the order the
//! process set runs them.

use super::{
    START_S, SessionRecord, TickRecord, TrialOutcome, agent, expert_demonstrations,
    simulated_student,
};
use crate::blend::Blend;
use crate::drivers::Driver;
use crate::expert::RacePlan;
use crate::protocol::channel_score::TrialTicks;
use crate::protocol::{
    AllocationError, Protocol, SkillChoice, SkillRanker, StageTicks, StudyConfig, TickOutcome,
    TrialClock, chosen,
};
use crate::sim::Sim;
use crate::streams::{Purpose, participant_stream};
use crate::track::Track;
use crate::vehicle::VehicleParams;
use std::sync::Arc;

/// Runs every trial of `participant`'s protocol with the simulated student; `ranker` ranks
/// the SkillSA skill as the coach process does. Refuses a participant the study's
/// randomisation cannot place (blocked randomisation needs a numbered id).
pub fn run_session(
    track: &Track,
    car: &VehicleParams,
    config: &StudyConfig,
    participant: &str,
    ranker: &SkillRanker,
    mut on_tick: impl FnMut(u64),
) -> Result<SessionRecord, AllocationError> {
    let plan = Arc::new(RacePlan::compute(track, car));
    let protocol = Protocol::new(config, participant)?;
    let mut student = simulated_student(config, participant, plan.clone(), car);
    let profile = *student.profile();
    let mut agent = agent(
        expert_demonstrations(track, car, plan, config.seed),
        car.control_period,
    );
    let mut skill: Option<SkillChoice> = None;
    let mut seen: Vec<(u32, TrialTicks)> = Vec::new();
    let mut record = SessionRecord {
        condition: protocol.condition(),
        profile,
        skill: None,
        skill_from_file: ranker.uses_eq3(),
        trials: Vec::new(),
        ticks: Vec::new(),
    };
    let mut tick = 0u64;
    for trial in 0..protocol.trial_count() {
        if protocol.needs_skill(trial) && skill.is_none() {
            let coach = ranker.choose(&StageTicks::of(
                &protocol,
                seen.iter().map(|(trial, ticks)| (*trial, ticks)),
            ));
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
                participant_stream(config.seed, participant, Purpose::RandomSkill),
            ));
        }
        let mut ticks = TrialTicks::default();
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
        let mut sim = Sim::new(track, car.clone(), START_S).with_recovery(config.recover_off_track);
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
                let last = record.ticks.last().expect("just pushed");
                ticks.push(last.coach_tick(car.control_period));
            }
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
                    sim = Sim::new(track, car.clone(), START_S)
                        .with_recovery(config.recover_off_track);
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
        if protocol.informs_skill(trial) {
            seen.push((trial, ticks));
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
    Ok(record)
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
        let ranker = SkillRanker::paper(None, None);
        let run = || run_session(&track, &car, &config, "P-01", &ranker, |_| {}).unwrap();
        let r = run();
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
        assert_eq!(run(), r);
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
        let r = run_session(
            &track,
            &car,
            &none,
            "P-02",
            &SkillRanker::paper(None, None),
            |_| {},
        )
        .unwrap();
        let first = r.trials[0].profile_at_start;
        assert!(r.trials.iter().all(|t| t.profile_at_start == first));
        assert_eq!(first, r.profile);
        let r = run_session(
            &track,
            &car,
            &short,
            "P-02",
            &SkillRanker::paper(None, None),
            |_| {},
        )
        .unwrap();
        let (a, b) = (
            r.trials[0].profile_at_start.proficiency,
            r.trials[4].profile_at_start.proficiency,
        );
        assert!(b.steer > a.steer && b.throttle > a.throttle && b.brake > a.brake);
    }
}
