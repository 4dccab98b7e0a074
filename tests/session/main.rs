//! `zcoach up` with a simulated participant through a shortened protocol (all five stages),
//! then the recording checked against the design: channels, contiguous ticks, the blend at
//! every tick, the off-track rule, events against the state channel, metadata; and the same
//! seed through core's headless session runner giving the same trajectory, bit for bit
//! (`recording.rs`, `headless.rs`); the coach with a skills file and a small study (`coach.rs`);
//! replaying and determinism (`replay.rs`).

use std::time::Duration;
use zcoach_system_tests::*;

mod chooser;
mod coach;
mod headless;
mod recording;
mod replay;

/// A participant (of seed 7) whose novice leaves the expert path by more than 20 m and gets a
/// practice reset within these short trials, so the off-track rule and resets are exercised.
const PARTICIPANT: &str = "P-06";

/// Runs `participant` through `study` with `zcoach up`: the recording and what it printed.
fn run_up(
    dir: &std::path::Path,
    tag: &str,
    participant: &str,
    study: &std::path::Path,
) -> (Recording, Vec<String>) {
    let session = unique_session(tag);
    let mut up = Up::start(
        dir,
        &session,
        participant,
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
        up.lines(),
    )
}

/// The same participant and study through core's headless runner, the coach ranking by the
/// study's score (with the embedded circuit's shipped skills file) as the process set's does.
fn run_headless(study: &std::path::Path, participant: &str) -> zcoach_core::session::SessionRecord {
    let config: zcoach_core::protocol::StudyConfig =
        zcoach_runtime::args::load_study(study).unwrap();
    let track = zcoach_core::track::Track::default_circuit();
    let shipped = zcoach_core::protocol::default_skills_for(&track.id()).expect("shipped skills");
    let car = zcoach_core::vehicle::VehicleParams::default();
    let ranker = zcoach_core::session::skill_ranker(&track, &car, &config, Some(shipped));
    zcoach_core::session::run_session(&track, &car, &config, participant, &ranker, |_| {}).unwrap()
}

/// The recording, the study file, and what `zcoach up` printed.
fn run_short_session() -> (Recording, std::path::PathBuf, Vec<String>) {
    let dir = scratch("session");
    let study = short_study(&dir, 30.0, 30.0, "skill-sa");
    let (rec, lines) = run_up(&dir, "e2e", PARTICIPANT, &study);
    (rec, study, lines)
}

#[test]
fn a_session_records_everything_consistently_and_matches_the_headless_runner() {
    let (rec, study_path, lines) = run_short_session();
    recording::check_summary(&rec, &lines);
    recording::check_channels_and_blend(&rec);
    recording::check_events(&rec);
    recording::check_metadata(&rec, &study_path);
    headless::check_same_as_headless(&rec, &study_path);
}
