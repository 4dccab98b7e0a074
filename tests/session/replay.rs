//! Replaying a recording's student channel, and the same study run twice: the same session.

use std::time::Duration;
use zcoach_runtime::convert::student_controls;
use zcoach_system_tests::*;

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
