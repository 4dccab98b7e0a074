//! The recorded session against core's headless runner with the same seed.

use super::PARTICIPANT;
use zcoach_core::protocol::StudyConfig;
use zcoach_core::vehicle::VehicleParams;
use zcoach_runtime::args::load_study;
use zcoach_runtime::convert::{agent_controls, applied_controls, student_controls, vehicle_state};
use zcoach_schemas::codes::{ChannelCode, CoachEventKind};
use zcoach_system_tests::*;

/// The same seed through core's headless runner: the same session tick for tick, Table II's inputs, the truth.
pub(crate) fn check_same_as_headless(rec: &Recording, study_path: &std::path::Path) {
    // The same seed through the headless runner: the same session, tick for tick.
    let config: StudyConfig = load_study(study_path).unwrap();
    let headless = super::run_headless(study_path, PARTICIPANT);
    assert_eq!(
        headless.ticks.len(),
        rec.states.len(),
        "same number of ticks"
    );
    for (h, i) in headless.ticks.iter().zip(0..) {
        let st = &rec.states[i];
        assert_eq!(
            (h.tick, h.trial, h.run, h.run_tick),
            (st.tick, st.trial, st.run, st.run_tick)
        );
        assert_eq!(h.state, vehicle_state(st), "tick {}: vehicle state", h.tick);
        assert_eq!((h.s, h.d), (st.s, st.d));
        assert_eq!(
            h.student,
            student_controls(&rec.students[i]),
            "tick {}: student",
            h.tick
        );
        assert_eq!(
            h.agent,
            agent_controls(&rec.agents[i]),
            "tick {}: agent",
            h.tick
        );
        assert_eq!(
            h.applied,
            applied_controls(&rec.applied[i]),
            "tick {}: applied",
            h.tick
        );
        assert_eq!(h.distance_to_expert, rec.agents[i].distance_to_expert);
        assert_eq!(h.forced_student, rec.applied[i].forced_student == 1);
    }
    let chosen = rec
        .coach_events
        .iter()
        .find(|e| e.kind == CoachEventKind::SkillChosen.code())
        .expect("a skill was chosen for SkillSA practice");
    let skill = headless.skill.expect("headless chose a skill").skill;
    assert_eq!(
        ChannelCode::from_code(chosen.skill).map(|c| c.name()),
        Some(skill.name())
    );

    // Table II's inputs per trial, as `zcoach study power` takes them from the headless
    // session, equal what `zcoach metrics` takes from the recorded `sim/state` messages.
    let period = VehicleParams::default().control_period;
    for (k, _) in headless.trials.iter().enumerate() {
        let from_session = headless.trial_samples(k, period);
        let states: Vec<_> = rec.states.iter().filter(|s| s.trial == k as u32).collect();
        assert_eq!(from_session.time.len(), states.len(), "trial {k}: ticks");
        let last = states.last().unwrap();
        assert_eq!(from_session.progress, last.progress, "trial {k}: progress");
        assert_eq!(
            from_session.lap_time,
            states
                .iter()
                .find(|s| s.lap_completed == 1)
                .map(|s| s.lap_time),
            "trial {k}: lap time"
        );
        assert_eq!(
            from_session.lane_invasions,
            states.iter().map(|s| s.lane_invasion as u32).sum::<u32>(),
            "trial {k}: lane invasions"
        );
        for (i, s) in states.iter().enumerate() {
            assert_eq!(from_session.time[i], s.run_tick as f64 * period);
            assert_eq!(
                (from_session.position[i].x, from_session.position[i].y),
                (s.x, s.y)
            );
            assert_eq!(
                (from_session.accel[i].x, from_session.accel[i].y),
                (s.ax, s.ay)
            );
        }
    }

    // The truth: one hidden profile per run, and at every trial's start the profile the
    // headless session's student had, bit for bit, with the model's rates and best skill.
    let runs: u32 = headless.trials.iter().map(|t| t.resets + 1).sum();
    assert_eq!(rec.truths.len(), runs as usize, "one input/truth per run");
    for (k, t) in headless.trials.iter().enumerate() {
        let truth = rec
            .truths
            .iter()
            .find(|m| m.trial == k as u32 && m.run == 0)
            .unwrap_or_else(|| panic!("no truth for trial {k}"));
        let p = t.profile_at_start;
        assert_eq!(
            (truth.steer, truth.throttle, truth.brake),
            (
                p.proficiency.steer,
                p.proficiency.throttle,
                p.proficiency.brake
            ),
            "trial {k}: the recorded proficiencies are the model's"
        );
        let rates = config.learning.rates(&p);
        assert_eq!(
            [truth.rate_steer, truth.rate_throttle, truth.rate_brake],
            rates
        );
        assert_eq!(truth.aggression, p.aggression);
        let best = config.learning.best_skill(&p, config.practice_duration);
        assert_eq!(
            ChannelCode::from_code(truth.best_skill).map(|c| c.name()),
            best.map(|c| c.name())
        );
        assert_eq!(truth.tick, t.first_tick);
    }
    // The default model learns: every channel ends the session better than it started.
    let (first, last) = (&rec.truths[0], rec.truths.last().unwrap());
    assert!(
        last.steer > first.steer && last.throttle > first.throttle && last.brake > first.brake,
        "{first:?} -> {last:?}"
    );
}
