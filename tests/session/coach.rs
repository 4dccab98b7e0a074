//! The coach with a skills file (eq. 3 as the headless session ranks), and a small study's
//! Table II with a bad recording reported.

use super::PARTICIPANT;
use std::time::Duration;
use zcoach_core::protocol::StudyConfig;
use zcoach_core::session::{run_session, skill_ranker};
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;
use zcoach_runtime::args::load_study;
use zcoach_schemas::codes::{ChannelCode, CoachEventKind};
use zcoach_system_tests::*;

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
    // The paper's score, which the skills file is for (the channel score is the default).
    let text = std::fs::read_to_string(&study).unwrap();
    std::fs::write(&study, format!("score = \"paper\"\n{text}")).unwrap();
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
    let (track, car) = (Track::default_circuit(), VehicleParams::default());
    let ranker = skill_ranker(&track, &car, &config, Some(file));
    let headless = run_session(&track, &car, &config, PARTICIPANT, &ranker, |_| {}).unwrap();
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
    assert_eq!(row("eq. 3 paper offline (strong-sa)")["n"], 8);
    assert_eq!(row("eq. 3 paper ablation")["n"], 8);
    // The coach's own score, eq. 3 by channel, recomputed from the recordings alone: for
    // all eight, and for every participant the live coach chose for, the same choice.
    assert_eq!(row("eq. 3 by channel offline (strong-sa)")["n"], 8);
    assert_eq!(row("eq. 3 by channel ablation")["n"], 8);
    let choices = report["skill_choices"].as_array().unwrap();
    assert_eq!(choices.len(), 8, "{choices:?}");
    let live: Vec<_> = choices.iter().filter(|c| !c["chosen"].is_null()).collect();
    assert_eq!(live.len() as u64, nb, "{choices:?}");
    for c in live {
        assert_eq!(c["chosen"], c["channel"], "live against offline: {c}");
    }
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
