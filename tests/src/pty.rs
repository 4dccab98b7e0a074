//! A session in a terminal of its own, driven by a scripted person: `zcoach up` in a
//! pseudo-terminal (no terminal program needed), the bytes a terminal sends for keys (kitty's
//! keyboard protocol included), and the experimenter's commands from a second terminal.

use crate::{bin, scratch, short_study, unique_session};
use nix::libc;
use std::io::{Read, Write};
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use zcoach_recording::Recording;

/// The bytes a terminal sends for a key.
pub fn key(name: &str) -> &'static [u8] {
    match name {
        "Up" => b"\x1b[A",
        "Down" => b"\x1b[B",
        "Right" => b"\x1b[C",
        "Left" => b"\x1b[D",
        "q" => b"q",
        other => panic!("no key {other}"),
    }
}

/// `zcoach up --input keyboard` in a terminal of its own (a pseudo-terminal, no terminal
/// program needed): `zcoach up` is the session leader with the terminal as its controlling
/// one, as in a shell. `kitty`: the terminal answers the keyboard protocol's query as kitty
/// does (and so reports key releases); otherwise it answers as xterm does, without.
pub struct PtySession {
    pub participant: String,
    child: std::process::Child,
    terminal: std::fs::File,
    pub screen: std::sync::Arc<std::sync::Mutex<Vec<u8>>>,
    pub dir: std::path::PathBuf,
    pub session: String,
}

impl PtySession {
    pub fn start(tag: &str, kitty: bool) -> Self {
        Self::start_study(tag, kitty, (30.0, 30.0, "self-practice"), &[])
    }

    /// With a study of `(time limit, practice, stage 4)` and more arguments for `zcoach up`.
    pub fn start_study(tag: &str, kitty: bool, study: (f64, f64, &str), extra: &[&str]) -> Self {
        let dir = scratch(tag);
        let study = short_study(&dir, study.0, study.1, study.2);
        Self::start_in(&dir, &study, "P-01", tag, kitty, extra)
    }

    /// Participant `participant`'s session of the study file `study`, recorded into `dir`.
    pub fn start_in(
        dir: &Path,
        study: &Path,
        participant: &str,
        tag: &str,
        kitty: bool,
        extra: &[&str],
    ) -> Self {
        let session = unique_session(tag);
        let mut args: Vec<String> = ["up", "--input", "keyboard", "--study"]
            .iter()
            .map(|a| a.to_string())
            .collect();
        args.push(study.display().to_string());
        args.extend(
            ["--session", &session, "--participant", participant, "--out"].map(String::from),
        );
        args.push(dir.display().to_string());
        args.extend(
            extra
                .iter()
                .map(|a| a.replace("{dir}", &dir.display().to_string())),
        );
        Self::run(dir, &args, participant, &session, kitty)
    }

    /// `zcoach ARGS` in the terminal (a session, or a command that runs sessions).
    pub fn run(dir: &Path, args: &[String], participant: &str, session: &str, kitty: bool) -> Self {
        use std::sync::{Arc, Mutex};
        let dir = dir.to_path_buf();
        let session = session.to_string();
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
            .args(args)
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
        let child = command.spawn().expect("zcoach up starts");
        drop(pty.slave);
        let terminal = std::fs::File::from(pty.master);
        // What the session prints to its terminal, as the terminal receives it; the
        // terminal's answers to the keyboard protocol's query.
        let mut reader = terminal.try_clone().unwrap();
        let mut answer = terminal.try_clone().unwrap();
        let screen = Arc::new(Mutex::new(Vec::new()));
        let sink = screen.clone();
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            let mut asked = 0;
            while let Ok(n @ 1..) = reader.read(&mut buf) {
                let mut shown = sink.lock().unwrap();
                shown.extend_from_slice(&buf[..n]);
                let queries = shown.windows(4).filter(|w| w == b"\x1b[?u").count();
                while asked < queries {
                    asked += 1;
                    let reply: &[u8] = if kitty {
                        b"\x1b[?0u\x1b[?62;22c"
                    } else {
                        b"\x1b[?64;1;2;6;22c"
                    };
                    let _ = answer.write_all(reply);
                }
            }
        });
        Self {
            participant: participant.to_string(),
            child,
            terminal,
            screen,
            dir,
            session,
        }
    }

    pub fn shown(&self) -> String {
        String::from_utf8_lossy(&self.screen.lock().unwrap()).into_owned()
    }

    /// Waits until the terminal shows `needle` at least `times` times.
    pub fn wait_for(&self, needle: &str, times: usize) {
        let deadline = Instant::now() + Duration::from_secs(120);
        while self.shown().matches(needle).count() < times {
            assert!(
                Instant::now() < deadline,
                "no {needle:?} ({times} times) on the terminal: {}",
                self.shown()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// Trial `n`'s gate is shown; the driver reads it, presses Enter, and the countdown runs
    /// to the go.
    pub fn open_gate(&mut self, n: usize) {
        self.wait_for(&format!("── trial {n} of"), 1);
        std::thread::sleep(Duration::from_millis(300));
        self.send(b"\r");
        self.wait_for("Go!", n);
    }

    /// Running, the first trial's gate opened, and the status line showing the car (its
    /// speed): the ticks have started. On a loaded machine the first status line with a
    /// speed can come a second after the go.
    pub fn wait_running(&mut self) {
        self.wait_for("running", 1);
        self.open_gate(1);
        self.wait_for("km/h", 1);
        std::thread::sleep(Duration::from_millis(500));
    }

    pub fn send(&mut self, bytes: &[u8]) {
        self.terminal.write_all(bytes).unwrap();
    }

    /// `q`, then the session's end; its exit status and what the terminal showed.
    pub fn quit(mut self) -> (std::process::ExitStatus, String, Vec<u8>, Recording) {
        self.send(b"q");
        self.end()
    }

    /// The session's end (by itself or after `q`): its exit status, what the terminal
    /// showed, and the recording.
    pub fn end(mut self) -> (std::process::ExitStatus, String, Vec<u8>, Recording) {
        let deadline = Instant::now() + Duration::from_secs(120);
        let status = loop {
            if let Some(s) = self.child.try_wait().unwrap() {
                break s;
            }
            if Instant::now() > deadline {
                let _ = self.child.kill();
                panic!("the session did not end on q");
            }
            std::thread::sleep(Duration::from_millis(50));
        };
        std::thread::sleep(Duration::from_millis(200));
        let path = self
            .dir
            .join(format!("{}-{}.mcap", self.participant, self.session));
        let rec = Recording::read(&path).expect("finalised");
        let bytes = self.screen.lock().unwrap().clone();
        (status, self.shown(), bytes, rec)
    }
}

/// Kitty's bytes for an arrow (`A` up, `B` down, `C` right, `D` left) pressed, repeated or
/// released (the keyboard protocol with event types).
pub fn kitty_arrow(arrow: char, event: u8) -> Vec<u8> {
    format!("\x1b[1;1:{event}{arrow}").into_bytes()
}

/// Holds `arrow` for `held`, with the terminal's auto-repeat every 33 ms, then lets go.
pub fn hold(pty: &mut PtySession, arrow: char, held: Duration) {
    let start = Instant::now();
    pty.send(&kitty_arrow(arrow, 1));
    std::thread::sleep(Duration::from_millis(250));
    while start.elapsed() < held {
        pty.send(&kitty_arrow(arrow, 2));
        std::thread::sleep(Duration::from_millis(33));
    }
    pty.send(&kitty_arrow(arrow, 3));
}

/// The experimenter's `zcoach session NAME ...` in a second terminal.
pub fn experimenter(session: &str, args: &[&str]) -> String {
    let out = Command::new(bin("zcoach"))
        .args(["session", session])
        .args(args)
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "zcoach session {args:?}: {text}");
    text
}
