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

/// A stand-in for the `rerun` binary: it notes each start in `$FAKE_RERUN_LOG`, takes half a
/// second to listen (as the real viewer does), and says when its port is taken.
const FAKE_RERUN: &str = r#"#!/usr/bin/env python3
import os, socket, sys, time
if "--version" in sys.argv:
    print("rerun-cli 0.36.3"); sys.exit(0)
port = int(next(a for a in sys.argv if a.startswith("--port=")).split("=")[1])
# Let go of the viewer's stderr, which the test reads to its end.
os.close(1); os.close(2)
with open(os.environ["FAKE_RERUN_LOG"], "a") as log:
    log.write("started\n")
time.sleep(0.5)
s = socket.socket()
try:
    s.bind(("127.0.0.1", port))
except OSError:
    with open(os.environ["FAKE_RERUN_LOG"], "a") as log:
        log.write("Address already in use\n")
    sys.exit(1)
s.listen(8)
time.sleep(20)
"#;

#[test]
fn two_views_that_spawn_share_one_viewer() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("viewer-spawn-twice");
    let fake = dir.join("fake-bin");
    std::fs::create_dir_all(&fake).unwrap();
    let rerun = fake.join("rerun");
    std::fs::write(&rerun, FAKE_RERUN).unwrap();
    std::fs::set_permissions(&rerun, std::fs::Permissions::from_mode(0o755)).unwrap();
    let log = dir.join("rerun-starts.log");
    // A free port, so that no other test's viewer answers.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
        .to_string();
    let path = format!(
        "{}:{}",
        fake.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let session = unique_session("spawn2");
    let mut viewer = Command::new(bin("zcoach-viewer"))
        .args([
            "--session",
            &session,
            "--view",
            "spawn",
            "--experimenter-view",
            "spawn",
        ])
        .args(["--spawn-port", &port])
        .env("PATH", path)
        .env("FAKE_RERUN_LOG", &log)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Both views are open once the viewer says it is ready (or reports its end).
    let deadline = Instant::now() + Duration::from_secs(120);
    let mut err = viewer.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut text = String::new();
        let _ = std::io::Read::read_to_string(&mut err, &mut text);
        let _ = tx.send(text);
    });
    while !std::fs::read_to_string(&log).is_ok_and(|l| l.contains("started")) {
        assert!(Instant::now() < deadline, "no viewer was started");
        std::thread::sleep(Duration::from_millis(50));
    }
    // Long enough for a second start to bind or fail.
    std::thread::sleep(Duration::from_secs(3));
    let _ = kill(Pid::from_raw(viewer.id() as i32), Signal::SIGTERM);
    let _ = viewer.wait();
    let stderr = rx.recv_timeout(Duration::from_secs(30)).unwrap_or_default();
    let starts = std::fs::read_to_string(&log).unwrap();
    assert_eq!(
        starts.lines().filter(|l| *l == "started").count(),
        1,
        "one viewer for both views: {starts}\n{stderr}"
    );
    assert!(!starts.contains("Address already in use"), "{starts}");
    assert!(
        stderr.contains("started rerun"),
        "the start is said: {stderr}"
    );
}
