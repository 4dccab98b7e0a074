//! Keyboard input for real: `zcoach up --input keyboard` runs in a terminal (a pty), keys are
//! typed into it, and the recording shows them on the student channel; the terminal shows the
//! keys, a status line and lines that start at the left edge; `q` ends the session as a normal
//! stop (exit 0, the summary, the recording finalised). A person drives, so the driver's view is
//! started by default (`--view spawn`); here no `rerun` is on the PATH, and the session runs
//! on without it.

use nix::libc;
use std::io::{Read, Write};
use std::os::unix::process::CommandExt;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use zcoach_schemas::codes::InputSourceCode;
use zcoach_system_tests::*;

/// The bytes a terminal sends for a key.
fn key(name: &str) -> &'static [u8] {
    match name {
        "Up" => b"\x1b[A",
        "Down" => b"\x1b[B",
        "Right" => b"\x1b[C",
        "Left" => b"\x1b[D",
        "q" => b"q",
        other => panic!("no key {other}"),
    }
}

#[test]
fn keys_typed_in_the_terminal_drive_the_car_and_q_ends_the_session() {
    use std::sync::{Arc, Mutex};
    let dir = scratch("keyboard");
    let study = short_study(&dir, 30.0, 30.0, "self-practice");
    let session = unique_session("kbd");
    // A terminal of its own (a pseudo-terminal, no terminal program needed): `zcoach up` is
    // the session leader with the terminal as its controlling one, as in a shell.
    let size = nix::pty::Winsize {
        ws_row: 30,
        ws_col: 120,
        ws_xpixel: 0,
        ws_ypixel: 0,
    };
    let pty = nix::pty::openpty(Some(&size), None).expect("a pseudo-terminal");
    // No rerun viewer to spawn (the processes are found next to zcoach, not on the PATH).
    let empty = dir.join("empty-path");
    std::fs::create_dir_all(&empty).unwrap();
    let mut command = Command::new(bin("zcoach"));
    command
        .args(["up", "--input", "keyboard", "--study"])
        .arg(&study)
        .args(["--session", &session, "--participant", "P-01", "--out"])
        .arg(&dir)
        .env("PATH", &empty)
        .stdin(Stdio::from(pty.slave.try_clone().unwrap()))
        .stdout(Stdio::from(pty.slave.try_clone().unwrap()))
        .stderr(Stdio::from(pty.slave.try_clone().unwrap()));
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        command.pre_exec(|| {
            if libc::setsid() < 0 || libc::ioctl(0, libc::TIOCSCTTY as _, 0) < 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let mut child = command.spawn().expect("zcoach up starts");
    drop(pty.slave);
    let mut terminal = std::fs::File::from(pty.master);
    // What the session prints to its terminal, as the terminal receives it.
    let mut reader = terminal.try_clone().unwrap();
    let screen = Arc::new(Mutex::new(Vec::new()));
    let sink = screen.clone();
    std::thread::spawn(move || {
        let mut buf = [0u8; 4096];
        while let Ok(n @ 1..) = reader.read(&mut buf) {
            sink.lock().unwrap().extend_from_slice(&buf[..n]);
        }
    });
    let shown = || String::from_utf8_lossy(&screen.lock().unwrap()).into_owned();
    let deadline = Instant::now() + Duration::from_secs(120);
    // Running, and the status line showing the car (its speed): the ticks have started. On a
    // loaded machine the first status line with a speed can come a second after "running".
    while !(shown().contains("running") && shown().contains("km/h")) {
        assert!(
            Instant::now() < deadline,
            "the session did not start, or no status line with the speed: {}",
            shown()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(500));
    for name in ["Up", "Up", "Up", "Left", "Left"] {
        terminal.write_all(key(name)).unwrap();
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(Duration::from_millis(500));
    terminal.write_all(key("q")).unwrap();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("the session did not end on q");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    std::thread::sleep(Duration::from_millis(200));
    let log_text = shown();
    // Issue 21, item 15: q is a normal stop, with the summary.
    assert_eq!(status.code(), Some(0), "{log_text}");
    assert!(
        log_text.contains("the driver ended the session") && log_text.contains("session summary"),
        "{log_text}"
    );
    // The keys on the terminal, not only in input.log; a status line with the speed.
    assert!(log_text.contains("keys: arrows steer"), "{log_text}");
    assert!(log_text.contains("km/h"), "no status line: {log_text}");
    // Every line starts at the left edge: raw mode left output processing on.
    let bytes = screen.lock().unwrap().clone();
    let bare = bytes
        .windows(2)
        .filter(|w| w[1] == b'\n' && w[0] != b'\r')
        .count();
    assert_eq!(bare, 0, "line feeds without a carriage return: {log_text}");
    assert!(
        log_text.contains("real time"),
        "keyboard implies the real-time clock: {log_text}"
    );
    assert!(
        log_text.contains("a person drives: the driver's view opens"),
        "the viewer is started by default when a person drives: {log_text}"
    );
    assert!(
        log_text.contains("the viewer is not running") && log_text.contains("Rerun Viewer"),
        "without rerun the viewer is given up, the cause named: {log_text}"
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
