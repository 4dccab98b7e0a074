//! The live viewer process (`zcoach up --view`): it only listens (the session's data are the
//! same with it as without), it keeps every frame in an .rrd, and the session runs on without
//! it when it cannot start, has nobody to talk to, or is killed.

use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};
use zcoach_recording::Recording;
use zcoach_system_tests::*;

fn study_file(dir: &Path) -> std::path::PathBuf {
    short_study(dir, 20.0, 10.0, "skill-sa")
}

fn viewer_log(dir: &Path, session: &str) -> String {
    std::fs::read_to_string(dir.join("logs").join(session).join("viewer.log")).unwrap_or_default()
}

fn run(dir: &Path, session: &str, extra: &[&str]) -> (Up, Recording) {
    let study = study_file(dir);
    let mut args = vec!["--study", study.to_str().unwrap()];
    args.extend_from_slice(extra);
    let mut up = Up::start(dir, session, "P-03", &args).unwrap();
    let status = up.wait(Duration::from_secs(300)).unwrap();
    assert!(status.success(), "{}", up.lines().join("\n"));
    let rec = Recording::read(&up.recording()).unwrap();
    (up, rec)
}

#[test]
fn view_files_get_every_tick_and_the_session_is_the_same_as_without_them() {
    let dir = scratch("viewer-file");
    let rrd = dir.join("live.rrd");
    let experimenter = dir.join("experimenter.rrd");
    let viewed = unique_session("viewed");
    let (up, with) = run(
        &dir,
        &viewed,
        &[
            "--view",
            rrd.to_str().unwrap(),
            "--experimenter-view",
            experimenter.to_str().unwrap(),
        ],
    );
    let (_, without) = run(&dir, &unique_session("plain"), &[]);
    // The viewer publishes nothing: every topic of the loop is the same.
    assert_eq!(with.states, without.states);
    assert_eq!(with.students, without.students);
    assert_eq!(with.agents, without.agents);
    assert_eq!(with.applied, without.applied);
    assert_eq!(with.feedback.len(), without.feedback.len());
    // Every tick reached both files, none skipped.
    let log = viewer_log(&dir, &viewed);
    for layout in ["Driver", "Experimenter"] {
        assert!(
            log.contains(&format!(
                "{layout} view: {} frames sent, 0 skipped",
                with.states.len()
            )),
            "{log}\n{}",
            up.lines().join("\n")
        );
    }
    let written = std::fs::read(&rrd).unwrap();
    assert!(written.len() > 100_000, "{} bytes", written.len());
    assert!(std::fs::metadata(&experimenter).unwrap().len() > 100_000);
    // A second session asked to write the same file is refused before it starts (issue 21,
    // item 9: a view that can never work), and the file stays as it was.
    let again = unique_session("again");
    let study = study_file(&dir);
    let mut up = Up::start(
        &dir,
        &again,
        "P-03",
        &[
            "--study",
            study.to_str().unwrap(),
            "--view",
            rrd.to_str().unwrap(),
        ],
    )
    .unwrap();
    let status = up.wait(Duration::from_secs(60)).unwrap();
    let lines = up.lines().join("\n");
    assert_eq!(status.code(), Some(1), "{lines}");
    assert!(
        lines.contains("--view") && lines.contains("exists already"),
        "{lines}"
    );
    assert!(
        !up.recording().exists() && !up.partial().exists(),
        "{lines}"
    );
    assert_eq!(std::fs::read(&rrd).unwrap(), written);
}

#[test]
fn without_rerun_on_the_path_or_with_nobody_at_the_url_the_session_runs_on() {
    let dir = scratch("viewer-missing");
    let study = study_file(&dir);
    let session = unique_session("norerun");
    let empty = dir.join("empty-path");
    std::fs::create_dir_all(&empty).unwrap();
    let out = Command::new(bin("zcoach"))
        .args(["up", "--participant", "P-03", "--session", &session])
        .arg("--study")
        .arg(&study)
        .arg("--out")
        .arg(&dir)
        .args(["--view", "spawn"])
        .env("PATH", &empty)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("the viewer is not running"), "{err}");
    assert!(err.contains("Rerun Viewer"), "the cause is named: {err}");
    assert!(Recording::read(&dir.join(format!("P-03-{session}.mcap"))).is_ok());

    let started = Instant::now();
    let session = unique_session("nobody");
    let (_, rec) = run(
        &dir,
        &session,
        &["--view", "rerun+http://127.0.0.1:9/proxy"],
    );
    assert!(!rec.states.is_empty());
    assert!(
        started.elapsed() < Duration::from_secs(60),
        "the end waited {:?} for the viewer",
        started.elapsed()
    );
    let log = viewer_log(&dir, &session);
    assert!(log.contains("did not take every frame"), "{log}");
}

#[test]
fn a_killed_viewer_is_restarted_into_a_new_file_and_the_session_goes_on() {
    let dir = scratch("viewer-kill");
    let study = short_study(&dir, 120.0, 60.0, "self-practice");
    let rrd = dir.join("live.rrd");
    let session = unique_session("kill-viewer");
    let mut up = Up::start(
        &dir,
        &session,
        "P-02",
        &[
            "--study",
            study.to_str().unwrap(),
            "--view",
            rrd.to_str().unwrap(),
        ],
    )
    .unwrap();
    up.wait_for_line("running", Duration::from_secs(120))
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let pid = up.pid_of("viewer").expect("viewer pid");
    kill(Pid::from_raw(pid), Signal::SIGKILL).unwrap();
    let status = up.wait(Duration::from_secs(300)).unwrap();
    let lines = up.lines().join("\n");
    assert!(status.success(), "{lines}");
    assert!(
        lines.contains(&format!("viewer (pid {pid}) died: signal 9")),
        "{lines}"
    );
    assert_ne!(up.pid_of("viewer"), Some(pid), "a new viewer was started");
    // The recording is whole; the first file is kept, the successor writes its own.
    let rec = Recording::read(&up.recording()).unwrap();
    assert!(!rec.states.is_empty());
    assert!(rrd.exists());
    assert!(dir.join("live-2.rrd").exists(), "{lines}");
}

#[test]
fn the_live_benchmark_runs_without_rerun_on_the_path_writing_a_file_per_session() {
    // No rerun: the viewer writes .rrd files; with two sessions per row each needs its own
    // (a viewer refuses to overwrite a file).
    let dir = scratch("bench-live");
    let empty = dir.join("empty-path");
    std::fs::create_dir_all(&empty).unwrap();
    let out = Command::new(bin("zcoach-bench"))
        .args(["live", "--seconds", "1", "--repeats", "2", "--rates", "20"])
        .arg("--out")
        .arg(&dir)
        .env("PATH", &empty)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("an .rrd file"), "{text}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("bench-live.json")).unwrap())
            .unwrap();
    let with = &report["runs"][1];
    assert_eq!(with["viewer"], true);
    assert_eq!(with["sessions"], 2);
    // Both sessions' viewers sent every tick (21 ticks of a 1 s trial at 20 Hz each).
    assert_eq!(with["frames_sent"], with["ticks"], "{with}");
    assert_eq!(with["frames_skipped"], 0);
}
