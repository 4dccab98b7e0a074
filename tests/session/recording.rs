//! The whole-session recording checked against the design.

use super::PARTICIPANT;
use std::collections::BTreeSet;
use zcoach_core::control::Channel;
use zcoach_runtime::convert::{agent_controls, applied_controls, student_controls};
use zcoach_schemas::codes::{ChannelCode, CoachEventKind, SimEventKind};
use zcoach_schemas::{text, topics};
use zcoach_system_tests::*;

/// The summary `zcoach up` prints against the recording.
pub(crate) fn check_summary(rec: &Recording, lines: &[String]) {
    // The last lines tell what happened: a row per trial with the stage, the mode and the
    // outcome as the coach recorded it, the skill chosen and why, and the file.
    let text = lines.join("\n");
    let summary = text
        .split("session summary")
        .nth(1)
        .expect("a session summary");
    for e in rec
        .coach_events
        .iter()
        .filter(|e| e.kind == CoachEventKind::TrialEnd.code())
    {
        let mode = rec
            .commands
            .iter()
            .find(|c| c.trial == e.trial && c.finished == 0)
            .map(|c| {
                zcoach_schemas::codes::ModeCode::from_code(c.mode)
                    .unwrap()
                    .name()
            })
            .unwrap();
        let row = summary
            .lines()
            .find(|l| l.split_whitespace().next() == Some(&(e.trial + 1).to_string()))
            .unwrap_or_else(|| panic!("no row for trial {}: {summary}", e.trial + 1));
        assert!(
            row.contains(mode) && row.contains(&format!(" {} ", e.stage)),
            "{row}"
        );
        let outcome = if e.completed == 1 {
            format!("lap {:.2} s", e.lap_time)
        } else {
            format!("{:.1} % of the lap", e.progress * 100.0)
        };
        assert!(row.contains(&outcome), "{row} lacks {outcome}");
        assert!(
            row.contains(&format!("{} lane invasion", e.lane_invasions)),
            "{row}"
        );
    }
    let chosen = rec
        .coach_events
        .iter()
        .find(|e| e.kind == CoachEventKind::SkillChosen.code())
        .expect("skill-sa practice: a skill was chosen");
    let skill = ChannelCode::from_code(chosen.skill).unwrap().name();
    assert!(
        summary.contains(&format!("skill for SkillSA: {skill} (zpd of eq. 3")),
        "{summary}"
    );
    assert!(
        summary.contains("zcoach rerun") && summary.contains(".mcap --spawn"),
        "{summary}"
    );
}

/// Every channel with its encodings, contiguous per-tick channels, the blend at every tick.
pub(crate) fn check_channels_and_blend(rec: &Recording) {
    // Every channel, with the ROS 2 encodings.
    for t in topics::ALL {
        let (schema, senc, menc) = rec.channels.get(t).unwrap_or_else(|| panic!("no {t}"));
        assert!(schema.starts_with("zcoach_msgs/msg/"), "{t}: {schema}");
        assert_eq!((senc.as_str(), menc.as_str()), ("ros2msg", "cdr"), "{t}");
    }

    // Per-tick channels: contiguous, and all over the same ticks.
    let span = contiguous(rec.states.iter().map(|m| m.tick)).expect("sim/state");
    assert_eq!(span.0, 0);
    assert_eq!(
        contiguous(rec.students.iter().map(|m| m.tick)).expect("input/student"),
        span
    );
    assert_eq!(
        contiguous(rec.agents.iter().map(|m| m.tick)).expect("sa/agent"),
        span
    );
    assert_eq!(
        contiguous(rec.applied.iter().map(|m| m.tick)).expect("sa/applied"),
        span
    );

    // The blend at every tick, with the alphas of the command in force; student only while
    // the off-track rule holds.
    let command_of = |trial: u32| {
        rec.commands
            .iter()
            .find(|c| c.trial == trial && c.finished == 0)
            .unwrap_or_else(|| panic!("no command for trial {trial}"))
    };
    let mut forced = 0;
    for i in 0..rec.states.len() {
        let (st, s, a, u) = (
            &rec.states[i],
            &rec.students[i],
            &rec.agents[i],
            &rec.applied[i],
        );
        assert_eq!((s.trial, a.trial, u.trial), (st.trial, st.trial, st.trial));
        let cmd = command_of(st.trial);
        assert_eq!(u.mode, cmd.mode);
        let alphas = [u.alpha_steer, u.alpha_throttle, u.alpha_brake];
        let off = a.distance_to_expert > 20.0;
        assert_eq!(
            u.forced_student == 1,
            off,
            "tick {}: off-track rule",
            st.tick
        );
        if off {
            forced += 1;
            assert_eq!(alphas, [0.0; 3]);
            assert_eq!(applied_controls(u), student_controls(s));
        } else {
            assert_eq!(
                alphas,
                [cmd.alpha_steer, cmd.alpha_throttle, cmd.alpha_brake]
            );
        }
        let (su, ag, ap) = (student_controls(s), agent_controls(a), applied_controls(u));
        for (k, c) in Channel::ALL.into_iter().enumerate() {
            let want = alphas[k] * ag.get(c) + (1.0 - alphas[k]) * su.get(c);
            assert!(
                (ap.get(c) - want).abs() <= 1e-12,
                "tick {}: {} applied {} != {want}",
                st.tick,
                c.name(),
                ap.get(c)
            );
        }
    }
    assert!(
        forced > 0,
        "the off-track rule never held: the test does not exercise it"
    );
}

/// The events against the state channel.
pub(crate) fn check_events(rec: &Recording) {
    // Events against the state channel.
    let kinds = |k: SimEventKind| -> BTreeSet<u64> {
        rec.sim_events
            .iter()
            .filter(|e| e.kind == k.code())
            .map(|e| e.tick)
            .collect()
    };
    let invasions: BTreeSet<u64> = rec
        .states
        .iter()
        .filter(|s| s.lane_invasion == 1)
        .map(|s| s.tick)
        .collect();
    assert!(
        !invasions.is_empty(),
        "no lane invasion: the test does not exercise them"
    );
    assert_eq!(kinds(SimEventKind::LaneInvasion), invasions);
    let resets = kinds(SimEventKind::Reset);
    assert!(!resets.is_empty(), "no practice reset");
    for t in &resets {
        let s = &rec.states[*t as usize];
        assert_eq!(
            (s.stage, s.run_tick),
            (4, 0),
            "a reset puts the car at the start in practice"
        );
    }
    let laps: BTreeSet<u64> = rec
        .states
        .iter()
        .filter(|s| s.lap_completed == 1)
        .map(|s| s.tick)
        .collect();
    assert_eq!(kinds(SimEventKind::Lap), laps);
    for e in rec
        .sim_events
        .iter()
        .filter(|e| e.kind == SimEventKind::Lap.code())
    {
        assert_eq!(rec.states[e.tick as usize].lap_time, e.value);
    }
    for w in rec.states.windows(2) {
        // Invasion counts only rise by the flagged ticks within a run.
        if (w[0].trial, w[0].run) == (w[1].trial, w[1].run) {
            assert_eq!(
                w[1].lane_invasions,
                w[0].lane_invasions + w[1].lane_invasion as u32
            );
        }
    }
    let overs: Vec<_> = rec
        .sim_events
        .iter()
        .filter(|e| e.kind == SimEventKind::TrialOver.code())
        .collect();
    assert_eq!(overs.len(), 5, "one trial-over per trial");
    for c in rec.commands.iter().filter(|c| c.finished == 0) {
        let first = &rec.states[c.tick as usize];
        assert_eq!(
            (first.trial, first.run_tick),
            (c.trial, 0),
            "trial {} starts at its command's tick",
            c.trial
        );
    }
    let stages: Vec<u8> = rec
        .commands
        .iter()
        .filter(|c| c.finished == 0)
        .map(|c| c.stage)
        .collect();
    assert_eq!(stages, [1, 2, 3, 4, 5]);
    assert_eq!(rec.commands.last().map(|c| c.finished), Some(1));
    assert!(
        rec.coach_events
            .iter()
            .any(|e| e.kind == CoachEventKind::SessionEnd.code())
    );
}

/// The metadata and the study config attachment.
pub(crate) fn check_metadata(rec: &Recording, study_path: &std::path::Path) {
    // Metadata and the study config attachment.
    let session = &rec.metadata["session"];
    assert_eq!(session["participant"], PARTICIPANT);
    assert!(session["condition"].contains("skill-sa"), "{session:?}");
    assert!(rec.metadata["versions"].contains_key("zcoach"));
    let study_text = std::fs::read(study_path).unwrap();
    assert_eq!(rec.attachments["study.toml"], study_text);
    assert_eq!(
        rec.metadata["config"]["study.toml"].as_bytes(),
        study_text.as_slice()
    );
    assert_eq!(text::unpack(&rec.commands[0].participant), PARTICIPANT);
}
