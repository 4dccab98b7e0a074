//! Helpers for the cross-process tests: find the built binaries, run a session under the
//! supervisor, and read a recording back into typed messages.
//!
//! The binaries are the workspace's own (`cargo build --workspace --bins` builds them; the
//! README's test command does that before `cargo test`).

pub mod pty;

use anyhow::{Context, Result, bail};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The directory cargo put the binaries in (the test binary lives in its `deps/`).
pub fn bin_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/<profile>");
    dir.to_path_buf()
}

pub fn bin(name: &str) -> PathBuf {
    let p = bin_dir().join(name);
    assert!(
        p.exists(),
        "{} is missing: run `cargo build --workspace --bins` before the tests",
        p.display()
    );
    p
}

/// A session name no other test (or earlier run) uses.
pub fn unique_session(tag: &str) -> String {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    format!("{tag}-{}-{nanos:x}", std::process::id())
}

/// A fresh scratch directory under the target directory.
pub fn scratch(tag: &str) -> PathBuf {
    let d = bin_dir().join("e2e-scratch").join(unique_session(tag));
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

/// The short protocol the tests run: every stage, short trials, practice runs reset 3 m
/// beyond the lane edge.
pub fn short_study(dir: &Path, time_limit: f64, practice: f64, stage4: &str) -> PathBuf {
    let p = dir.join("study.toml");
    std::fs::write(
        &p,
        format!(
            "seed = 7\ntime_limit = {time_limit:?}\npractice_duration = {practice:?}\nreset_off_track = 3.0\nstage4 = [\"{stage4}\"]\n\n[trials]\nbaseline = 1\nassisted = 1\nunassisted = 1\npractice = 1\nevaluation = 1\n"
        ),
    )
    .expect("write study");
    p
}

/// A running `zcoach up`, with its stderr collected line by line.
pub struct Up {
    pub child: Child,
    pub stderr: Arc<Mutex<Vec<String>>>,
    pub out: PathBuf,
    pub session: String,
    pub participant: String,
}

impl Up {
    pub fn start(out: &Path, session: &str, participant: &str, extra: &[&str]) -> Result<Self> {
        Self::start_with_env(out, session, participant, extra, &[])
    }

    /// [`Up::start`] with variables added to the environment the process set inherits (the
    /// fault injections of the tests).
    pub fn start_with_env(
        out: &Path,
        session: &str,
        participant: &str,
        extra: &[&str],
        env: &[(&str, &str)],
    ) -> Result<Self> {
        let mut child = Command::new(bin("zcoach"))
            .envs(env.iter().copied())
            .arg("up")
            .args(["--session", session, "--participant", participant])
            .arg("--out")
            .arg(out)
            .args(extra)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .context("start zcoach up")?;
        let stderr = Arc::new(Mutex::new(Vec::new()));
        let sink = stderr.clone();
        let pipe = child.stderr.take().expect("piped");
        std::thread::spawn(move || {
            for line in BufReader::new(pipe).lines().map_while(Result::ok) {
                sink.lock().expect("lock").push(line);
            }
        });
        Ok(Self {
            child,
            stderr,
            out: out.to_path_buf(),
            session: session.to_string(),
            participant: participant.to_string(),
        })
    }

    pub fn recording(&self) -> PathBuf {
        self.out
            .join(format!("{}-{}.mcap", self.participant, self.session))
    }

    /// The name the logger writes under until the file is complete.
    pub fn partial(&self) -> PathBuf {
        let mut p = self.recording().into_os_string();
        p.push(".partial");
        PathBuf::from(p)
    }

    pub fn lines(&self) -> Vec<String> {
        self.stderr.lock().expect("lock").clone()
    }

    /// Waits for a stderr line containing `needle`.
    pub fn wait_for_line(&self, needle: &str, timeout: Duration) -> Result<String> {
        let deadline = Instant::now() + timeout;
        while Instant::now() < deadline {
            if let Some(l) = self.lines().into_iter().find(|l| l.contains(needle)) {
                return Ok(l);
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        bail!(
            "no line with {needle:?} after {timeout:?}; got:\n{}",
            self.lines().join("\n")
        )
    }

    /// The pid the supervisor reported for `process` (its latest start).
    pub fn pid_of(&self, process: &str) -> Option<i32> {
        let tag = format!("started {process} (pid ");
        self.lines().iter().rev().find_map(|l| {
            l.split(&tag)
                .nth(1)
                .and_then(|r| r.trim_end_matches(')').parse().ok())
        })
    }

    /// Every pid the supervisor ever started.
    pub fn all_pids(&self) -> Vec<i32> {
        self.lines()
            .iter()
            .filter_map(|l| {
                l.split("(pid ")
                    .nth(1)
                    .and_then(|r| r.trim_end_matches(')').parse().ok())
            })
            .collect()
    }

    pub fn wait(&mut self, timeout: Duration) -> Result<std::process::ExitStatus> {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(s) = self.child.try_wait()? {
                // Let the reader thread take the last lines.
                std::thread::sleep(Duration::from_millis(50));
                return Ok(s);
            }
            if Instant::now() > deadline {
                let _ = self.child.kill();
                bail!(
                    "zcoach up still running after {timeout:?}:\n{}",
                    self.lines().join("\n")
                );
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

/// Whether a process with this pid still exists (and is not a zombie).
pub fn alive(pid: i32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Ok(stat) => !stat.split(") ").nth(1).is_some_and(|r| r.starts_with('Z')),
        Err(_) => false,
    }
}

pub use zcoach_recording::Recording;

/// Ticks of a per-tick topic, checked contiguous; returns (first, last).
pub fn contiguous(ticks: impl IntoIterator<Item = u64>) -> Result<(u64, u64)> {
    let mut it = ticks.into_iter();
    let first = it.next().context("no messages")?;
    let mut last = first;
    for t in it {
        if t != last + 1 {
            bail!("tick {t} follows {last}");
        }
        last = t;
    }
    Ok((first, last))
}

/// The check every process binary's own CLI test makes: `--help` works and names the common
/// arguments, and a study config that cannot run is refused with its path and field. `extra`
/// are arguments the binary requires besides. Returns the scratch directory used.
pub fn help_and_bad_study(bin: &str, extra: &[&str]) -> PathBuf {
    let help = Command::new(bin)
        .arg("--help")
        .output()
        .expect("binary runs");
    assert!(help.status.success());
    assert!(String::from_utf8_lossy(&help.stdout).contains("--session"));
    let name = Path::new(bin)
        .file_name()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    let dir = std::env::temp_dir().join(format!("{name}-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "stage2 = []\n").unwrap();
    let out = Command::new(bin)
        .args(["--session", "cli-test"])
        .args(extra)
        .arg("--study")
        .arg(&bad)
        .output()
        .expect("binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{name} accepted a bad study config");
    assert!(
        stderr.contains("bad.toml") && stderr.contains("stage2"),
        "{stderr}"
    );
    dir
}

/// Whether this machine lets a test mount a small tmpfs in a namespace of its own
/// (`unshare -Urm`, part of every Linux base system; some kernels do not allow it).
pub fn can_mount_tmpfs() -> bool {
    Command::new("unshare")
        .args(["-Urm", "sh", "-c", "mount -t tmpfs -o size=64k none /mnt"])
        .output()
        .is_ok_and(|o| o.status.success())
}
