//! `zcoach up` with a simulated participant through a shortened protocol (all five stages),
//! then the recording checked against the design: channels, contiguous ticks, the blend at
//! every tick, the off-track rule, events against the state channel, metadata; and the same
//! seed through core's headless session runner giving the same trajectory, bit for bit.

use std::collections::BTreeSet;
use std::time::Duration;
use zcoach_core::control::Channel;
use zcoach_core::protocol::{StudyConfig, default_skills_for};
use zcoach_core::session::run_session;
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;
use zcoach_runtime::args::load_study;
use zcoach_runtime::convert::{agent_controls, applied_controls, student_controls, vehicle_state};
use zcoach_schemas::codes::{ChannelCode, CoachEventKind, SimEventKind};
use zcoach_schemas::{text, topics};
use zcoach_system_tests::*;

/// A participant (of seed 7) whose novice leaves the expert path by more than 20 m and gets a
/// practice reset within these short trials, so the off-track rule and resets are exercised.
const PARTICIPANT: &str = "P-04";

/// The recording, the study file, and what `zcoach up` printed.
fn run_short_session() -> (Recording, std::path::PathBuf, Vec<String>) {
    let dir = scratch("session");
    let study = short_study(&dir, 30.0, 30.0, "skill-sa");
    let session = unique_session("e2e");
    let mut up = Up::start(
        &dir,
        &session,
        PARTICIPANT,
        &["--study", study.to_str().unwrap()],
    )
    .expect("start");
    let status = up.wait(Duration::from_secs(300)).expect("session ends");
    assert!(
        status.success(),
        "zcoach up failed:\n{}",
        up.lines().join("\n")
    );
    let file = up.recording();
    assert!(file.exists(), "no recording at {}", file.display());
    assert!(!up.partial().exists(), "a .partial file was left");
    (
        Recording::read(&file).expect("readable recording"),
        study,
        up.lines(),
    )
}

#[test]
fn a_session_records_everything_consistently_and_matches_the_headless_runner() {
    let (rec, study_path, lines) = run_short_session();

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

    // Metadata and the study config attachment.
    let session = &rec.metadata["session"];
    assert_eq!(session["participant"], PARTICIPANT);
    assert!(session["condition"].contains("skill-sa"), "{session:?}");
    assert!(rec.metadata["versions"].contains_key("zcoach"));
    let study_text = std::fs::read(&study_path).unwrap();
    assert_eq!(rec.attachments["study.toml"], study_text);
    assert_eq!(
        rec.metadata["config"]["study.toml"].as_bytes(),
        study_text.as_slice()
    );
    assert_eq!(text::unpack(&rec.commands[0].participant), PARTICIPANT);

    // The same seed through the headless runner: the same session, tick for tick.
    let config: StudyConfig = load_study(&study_path).unwrap();
    // The coach of the embedded circuit ranks by its shipped skills file (eq. 3).
    let shipped = default_skills_for(&Track::default_circuit().id()).expect("shipped skills");
    let headless = run_session(
        &Track::default_circuit(),
        &VehicleParams::default(),
        &config,
        PARTICIPANT,
        Some(&shipped),
        |_| {},
    );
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

#[test]
fn replaying_the_sample_recordings_student_channel_reproduces_the_session() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let sample_file = root.join("recordings/sample/P-05-sample.mcap");
    let study = root.join("recordings/sample/study.toml");
    let dir = scratch("replay");
    let session = unique_session("replay");
    let input = format!("replay:{}", sample_file.display());
    let mut up = Up::start(
        &dir,
        &session,
        "P-05",
        &["--study", study.to_str().unwrap(), "--input", &input],
    )
    .unwrap();
    assert!(
        up.wait(Duration::from_secs(300)).unwrap().success(),
        "{}",
        up.lines().join("\n")
    );
    let replayed = Recording::read(&up.recording()).unwrap();
    let sample = Recording::read(&sample_file).unwrap();
    assert_eq!(replayed.states.len(), sample.states.len());
    assert_eq!(
        replayed.states, sample.states,
        "the same trajectory, bit for bit"
    );
    assert_eq!(replayed.applied, sample.applied);
    for (r, s) in replayed.students.iter().zip(&sample.students) {
        assert_eq!(student_controls(r), student_controls(s));
        assert_eq!(
            r.source,
            zcoach_schemas::codes::InputSourceCode::Replay.code()
        );
    }
    assert_eq!(replayed.metadata["run"]["input"], input);
}

/// A skills file cut from the expert's racing line: 300 m segments with skill probabilities
/// that rotate, as the CompILE tool would write one.
fn skills_file(dir: &std::path::Path) -> std::path::PathBuf {
    use zcoach_core::expert::RacePlan;
    use zcoach_core::protocol::{SkillSegment, SkillsFile};
    let track = Track::default_circuit();
    let plan = RacePlan::compute(&track, &VehicleParams::default());
    let seg_len = 300.0;
    let n = (track.length() / seg_len).ceil() as usize;
    let probs = [[0.6, 0.2, 0.2], [0.2, 0.6, 0.2], [0.2, 0.2, 0.6]];
    let mut segments: Vec<SkillSegment> = (0..n)
        .map(|i| SkillSegment {
            start_s: i as f64 * seg_len,
            end_s: ((i + 1) as f64 * seg_len).min(track.length()),
            p_steer: probs[i % 3][0],
            p_throttle: probs[i % 3][1],
            p_brake: probs[i % 3][2],
            expert: Vec::new(),
            skill: None,
        })
        .collect();
    let mut hint = None;
    for p in plan.path().points() {
        let proj = track.project(*p, hint);
        hint = Some(proj.segment);
        let i = ((proj.s / seg_len) as usize).min(n - 1);
        segments[i].expert.push([p.x, p.y]);
    }
    let file = SkillsFile::new(segments);
    let path = dir.join("skills.json");
    std::fs::write(&path, serde_json::to_string(&file).unwrap()).unwrap();
    path
}

#[test]
fn with_a_skills_file_the_coach_ranks_skills_by_zpd_as_the_headless_session_does() {
    let dir = scratch("skills");
    let study = short_study(&dir, 30.0, 10.0, "skill-sa");
    let skills = skills_file(&dir);
    let session = unique_session("skills");
    let mut up = Up::start(
        &dir,
        &session,
        PARTICIPANT,
        &[
            "--study",
            study.to_str().unwrap(),
            "--skills",
            skills.to_str().unwrap(),
        ],
    )
    .unwrap();
    assert!(
        up.wait(Duration::from_secs(300)).unwrap().success(),
        "{}",
        up.lines().join("\n")
    );
    let rec = Recording::read(&up.recording()).unwrap();
    let scores = rec
        .coach_events
        .iter()
        .find(|e| e.kind == CoachEventKind::ZpdScores.code())
        .expect("zpd scores published");
    assert_eq!(scores.from_skills, 1);
    let text = std::fs::read_to_string(&skills).unwrap();
    let file = zcoach_core::protocol::SkillsFile::parse("skills.json", &text).unwrap();
    let config: StudyConfig = load_study(&study).unwrap();
    let headless = run_session(
        &Track::default_circuit(),
        &VehicleParams::default(),
        &config,
        PARTICIPANT,
        Some(&file),
        |_| {},
    );
    let choice = headless.skill.expect("a skill");
    assert_eq!(
        [scores.zpd_steer, scores.zpd_throttle, scores.zpd_brake],
        choice.scores
    );
    assert!(
        choice.scores.iter().any(|s| *s != 0.0),
        "zpd saw no segment: {:?}",
        choice.scores
    );
    // Offline, from the recording: the same zpd as the coach computed live.
    let out = std::process::Command::new(bin("zcoach"))
        .args(["zpd", "--json", "--skills"])
        .arg(&skills)
        .arg(up.recording())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let offline: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let z = &offline[0]["zpd"]["scores"];
    assert_eq!(
        [
            z["steer"].as_f64().unwrap(),
            z["throttle"].as_f64().unwrap(),
            z["brake"].as_f64().unwrap()
        ],
        choice.scores,
        "zcoach zpd on the recording equals the coach's live scores"
    );
    assert_eq!(offline[0]["zpd"]["chosen"], choice.skill.name());
    // The ranking over the segmentation's own skills: the unlabelled segments, largest first.
    let over_skills = offline[0]["skills"].as_array().unwrap();
    assert_eq!(over_skills.len(), segments_in(&skills));
    let gains: Vec<f64> = over_skills
        .iter()
        .map(|s| s["zpd"].as_f64().unwrap())
        .collect();
    assert!(gains.windows(2).all(|w| w[0] >= w[1]), "{gains:?}");
    assert_eq!(
        offline[0]["ablation"]["ranking"].as_array().unwrap().len(),
        3
    );
    // The same as CSV: one row per skill with its score and rank; the chosen one ranks first.
    let csv = std::process::Command::new(bin("zcoach"))
        .args(["zpd", "--csv", "--skills"])
        .arg(&skills)
        .arg(up.recording())
        .output()
        .unwrap();
    let text = String::from_utf8(csv.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "file,participant,skill,zpd,rank,chosen,ablation_zpd,ablation_rank"
    );
    assert_eq!(lines.len(), 4, "{text}");
    let first: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(
        (first[2], first[4], first[5]),
        (choice.skill.name(), "1", "true")
    );
    assert_eq!(
        first[3].parse::<f64>().unwrap(),
        z[choice.skill.name()].as_f64().unwrap()
    );
    let practice = rec.commands.iter().find(|c| c.stage == 4).unwrap();
    assert_eq!(
        ChannelCode::from_code(practice.skill).map(|c| c.name()),
        Some(choice.skill.name()),
        "coached practice leaves the zpd argmax to the student"
    );
}

#[test]
fn a_small_study_gives_table_two_and_reports_a_bad_recording() {
    let dir = scratch("study");
    let study = dir.join("study.toml");
    std::fs::write(
        &study,
        "seed = 5\ntime_limit = 8.0\npractice_duration = 4.0\nstage2 = [\"strong-sa\"]\nstage4 = [\"self-practice\", \"skill-sa\"]\n[trials]\nbaseline = 1\nassisted = 1\nunassisted = 1\npractice = 1\nevaluation = 1\n",
    )
    .unwrap();
    for i in 1..=8 {
        let mut up = Up::start(
            &dir,
            &unique_session("study"),
            &format!("P-0{i}"),
            &["--study", study.to_str().unwrap()],
        )
        .unwrap();
        assert!(up.wait(Duration::from_secs(120)).unwrap().success());
    }
    std::fs::write(dir.join("broken.mcap"), b"\x89MCAP0\r\n").unwrap();
    let out = std::process::Command::new(bin("zcoach"))
        .args(["study", "report", "--json"])
        .arg(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "the broken recording makes the exit non-zero"
    );
    assert!(stderr.contains("broken.mcap"), "{stderr}");
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = report["table"].as_array().unwrap();
    assert_eq!(rows.len(), 7, "the seven metrics of Table II");
    let jerk = rows.iter().find(|r| r["metric"] == "jerk").unwrap();
    let (na, nb) = (
        jerk["a"]["n"].as_u64().unwrap(),
        jerk["b"]["n"].as_u64().unwrap(),
    );
    // The Fig. 4 analogue: the coach's choice counts the SkillSA participants (the only ones
    // it chose for); the constant ablation and the weakest channel count all eight, and
    // exactly one constant is every participant's best skill.
    let agreement = report["skill_agreement"].as_array().unwrap();
    let row = |name: &str| {
        agreement
            .iter()
            .find(|a| a["chooser"] == name)
            .unwrap_or_else(|| panic!("no row {name}: {agreement:?}"))
    };
    assert_eq!(row("coach (strong-sa)")["n"].as_u64(), Some(nb));
    // eq. 3 recomputed from every recording with the embedded circuit's skills file, and the
    // paper's ablation of it, for all eight.
    assert_eq!(row("eq. 3 offline (strong-sa)")["n"], 8);
    assert_eq!(row("eq. 3 ablation")["n"], 8);
    let constants = ["always steer", "always throttle", "always brake"];
    for name in constants.into_iter().chain(["weakest channel"]) {
        assert_eq!(row(name)["n"], 8, "{name}");
    }
    let best: u64 = constants
        .iter()
        .map(|c| row(c)["best"].as_u64().unwrap())
        .sum();
    assert_eq!(best, 8, "{agreement:?}");
    assert_eq!(na + nb, 8, "every good recording counted once");
    assert!(na >= 2 && nb >= 2, "both conditions drawn: {na} / {nb}");
    let p = jerk["p"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&p));
    assert!(jerk["p_bonferroni"].as_f64().unwrap() >= p);
}

/// The number of segments in a skills file.
fn segments_in(path: &std::path::Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    zcoach_core::protocol::SkillsFile::parse("skills", &text)
        .unwrap()
        .segments
        .len()
}

/// Same study, participant, session name and seed, run twice in lockstep: the same bytes
/// (issue 13, item 5). Arrival timing, process ids and wall-clock times leave no trace.
#[test]
fn two_lockstep_runs_of_the_same_study_make_the_same_bytes() {
    let session = unique_session("twice");
    let mut files = Vec::new();
    for run in ["first", "second"] {
        let dir = scratch(run);
        let study = dir.join("study.toml");
        // The same study text in both runs (short_study writes the same file in each dir).
        short_study(&dir, 20.0, 10.0, "skill-sa");
        let mut up = Up::start(
            &dir,
            &session,
            "P-08",
            &["--study", study.to_str().unwrap()],
        )
        .expect("start");
        assert!(
            up.wait(Duration::from_secs(300)).unwrap().success(),
            "{}",
            up.lines().join("\n")
        );
        files.push(std::fs::read(up.recording()).unwrap());
    }
    let rec = Recording::from_bytes(&files[0]).unwrap();
    let backwards = rec.log_times.windows(2).filter(|w| w[1].1 < w[0].1).count();
    assert_eq!(backwards, 0, "log time went backwards {backwards} times");
    assert!(rec.states.len() > 1000, "{} states", rec.states.len());
    assert!(
        files[0] == files[1],
        "two lockstep runs differ: {} and {} bytes, first difference at byte {:?}",
        files[0].len(),
        files[1].len(),
        files[0].iter().zip(&files[1]).position(|(a, b)| a != b)
    );
}
