//! Keyboard input for real: `zcoach up --input keyboard` runs in a terminal (tmux), keys are
//! typed into it, and the recording shows them on the student channel; `q` ends the session
//! like Ctrl-C, with the recording finalised.

use std::process::Command;
use std::time::{Duration, Instant};
use zcoach_schemas::codes::InputSourceCode;
use zcoach_system_tests::*;

fn tmux(socket: &str, args: &[&str]) -> std::process::Output {
    Command::new("tmux")
        .args(["-L", socket])
        .args(args)
        .output()
        .expect("tmux runs (installed by .ci/run)")
}

#[test]
fn keys_typed_in_the_terminal_drive_the_car_and_q_ends_the_session() {
    let dir = scratch("keyboard");
    let study = short_study(&dir, 30.0, 30.0, "self-practice");
    let session = unique_session("kbd");
    let socket = format!("zcoach-{session}");
    let exit_file = dir.join("exit");
    let command = format!(
        "{} up --input keyboard --study {} --session {session} --participant P-01 --out {} 2> {}; echo $? > {}",
        bin("zcoach").display(),
        study.display(),
        dir.display(),
        dir.join("supervisor.log").display(),
        exit_file.display()
    );
    let out = tmux(
        &socket,
        &["new-session", "-d", "-x", "120", "-y", "30", &command],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let log = dir.join("supervisor.log");
    let deadline = Instant::now() + Duration::from_secs(120);
    while !std::fs::read_to_string(&log)
        .unwrap_or_default()
        .contains("running")
    {
        assert!(Instant::now() < deadline, "the session did not start");
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(500));
    for key in ["Up", "Up", "Up", "Left", "Left"] {
        tmux(&socket, &["send-keys", key]);
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(Duration::from_millis(500));
    tmux(&socket, &["send-keys", "q"]);
    while !exit_file.exists() {
        assert!(Instant::now() < deadline, "the session did not end on q");
        std::thread::sleep(Duration::from_millis(50));
    }
    tmux(&socket, &["kill-server"]);
    let code = std::fs::read_to_string(&exit_file).unwrap();
    let log_text = std::fs::read_to_string(&log).unwrap_or_default();
    assert_eq!(code.trim(), "130", "{log_text}");
    assert!(
        log_text.contains("real time"),
        "keyboard implies the real-time clock: {log_text}"
    );
    let rec = Recording::read(&dir.join(format!("P-01-{session}.mcap"))).expect("finalised");
    assert!(
        rec.students
            .iter()
            .all(|s| s.source == InputSourceCode::Keyboard.code())
    );
    let max_throttle = rec.students.iter().map(|s| s.throttle).fold(0.0, f64::max);
    let max_steer = rec.students.iter().map(|s| s.steer).fold(0.0, f64::max);
    assert!(
        (max_throttle - 0.75).abs() < 1e-12,
        "three Up presses: {max_throttle}"
    );
    assert!(max_steer > 0.1, "two Left presses steer left: {max_steer}");
    let moving = rec.states.iter().any(|s| s.speed > 1.0);
    assert!(moving, "the car drove off");
}
