//! The child processes: how each is started, which may be restarted, and reading their
//! readiness lines.

use anyhow::{Context, Result};
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader};
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc::Sender;
use zcoach_runtime::ready::READY_PREFIX;
use zcoach_schemas::codes::ProcessCode;

/// A line a child printed on stdout.
pub struct Line {
    pub process: ProcessCode,
    pub text: String,
}

/// One process of the set.
pub struct Proc {
    pub code: ProcessCode,
    /// Arguments after the binary name (the logger's change on restart).
    pub args: Vec<String>,
    pub child: Option<Child>,
    pub pid: u32,
    pub restarts: u32,
    pub ready: bool,
    /// Exited with status 0.
    pub done: bool,
    pub log: PathBuf,
    /// The last `FATAL` line it printed on stdout (its cause of death, when it knew one).
    pub fatal: Option<String>,
    /// An optional process the supervisor stopped restarting.
    pub given_up: bool,
    /// Run in a process group of its own (all but a keyboard input process, which must stay in
    /// the terminal's foreground group to read it).
    pub own_group: bool,
}

/// Whether a death mid-session can be repaired by starting the process again. The sim and the
/// coach own the session's clock and protocol: restarting them would restart the study, so
/// their death fails the session. The SA and input processes carry nothing a restart loses
/// beyond controller memory (they resume from the topics' history); a restarted logger starts
/// a new file.
pub fn restartable(code: ProcessCode) -> bool {
    matches!(
        code,
        ProcessCode::Sa | ProcessCode::Input | ProcessCode::Logger | ProcessCode::Viewer
    )
}

/// A process the session does not need (the live viewer): started and restarted like the
/// others, but one that cannot start or keeps dying is given up, not a failed session, and
/// the session's end does not wait for it.
pub fn optional(code: ProcessCode) -> bool {
    code == ProcessCode::Viewer
}

pub fn binary_name(code: ProcessCode) -> String {
    format!("zcoach-{}", code.name())
}

impl Proc {
    pub fn new(code: ProcessCode, args: Vec<String>, log_dir: &Path) -> Self {
        Self {
            code,
            args,
            child: None,
            pid: 0,
            restarts: 0,
            ready: false,
            done: false,
            log: log_dir.join(format!("{}.log", code.name())),
            fatal: None,
            given_up: false,
            own_group: true,
        }
    }

    pub fn name(&self) -> &'static str {
        self.code.name()
    }

    /// Starts the process: own process group (the terminal's Ctrl-C goes to the supervisor,
    /// which stops the set in order; a keyboard reader turns Ctrl-C into a SIGINT to it), SIGTERM if the supervisor dies, stderr appended to its
    /// log file, stdout read line by line into `lines`.
    pub fn spawn(&mut self, bin_dir: &Path, lines: Sender<Line>) -> Result<()> {
        let bin = bin_dir.join(binary_name(self.code));
        let log: File = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.log)
            .with_context(|| format!("cannot open {}", self.log.display()))?;
        let mut cmd = Command::new(&bin);
        cmd.args(&self.args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(log);
        if self.own_group {
            cmd.process_group(0);
        }
        // SAFETY: only async-signal-safe work between fork and exec (one prctl call).
        unsafe {
            cmd.pre_exec(|| {
                nix::sys::prctl::set_pdeathsig(nix::sys::signal::Signal::SIGTERM)
                    .map_err(std::io::Error::from)
            });
        }
        let mut child = cmd
            .spawn()
            .with_context(|| format!("cannot start {}", bin.display()))?;
        self.pid = child.id();
        self.ready = false;
        self.done = false;
        let stdout = child.stdout.take().expect("piped stdout");
        let code = self.code;
        std::thread::spawn(move || {
            for text in BufReader::new(stdout).lines().map_while(Result::ok) {
                if lines
                    .send(Line {
                        process: code,
                        text,
                    })
                    .is_err()
                {
                    break;
                }
            }
        });
        self.child = Some(child);
        Ok(())
    }

    /// The exit status if the process ended since the last call.
    pub fn poll(&mut self) -> Result<Option<ExitStatus>> {
        let Some(child) = self.child.as_mut() else {
            return Ok(None);
        };
        let status = child.try_wait()?;
        if let Some(s) = status {
            self.child = None;
            self.done = s.success();
        }
        Ok(status)
    }

    pub fn running(&self) -> bool {
        self.child.is_some()
    }

    pub fn signal(&self, sig: nix::sys::signal::Signal) {
        if self.child.is_some() {
            let _ = nix::sys::signal::kill(nix::unistd::Pid::from_raw(self.pid as i32), sig);
        }
    }

    /// The last lines of the log, for error messages, and the process's last words on stdout
    /// when the log does not hold them (it may be on a disk that is full).
    pub fn log_tail(&self, lines: usize) -> String {
        let text = std::fs::read_to_string(&self.log).unwrap_or_default();
        let all: Vec<&str> = text.lines().collect();
        let mut tail = all[all.len().saturating_sub(lines)..].join("\n");
        if let Some(fatal) = &self.fatal
            && !text.contains(fatal.as_str())
        {
            if !tail.is_empty() {
                tail.push('\n');
            }
            tail.push_str(&format!("(on stdout) {fatal}"));
        }
        if tail.is_empty() {
            tail = format!("({} is empty or unreadable)", self.log.display());
        }
        tail
    }
}

/// The exit status as one number: the code, or minus the signal.
pub fn status_value(s: &ExitStatus) -> i64 {
    match (s.code(), s.signal()) {
        (Some(c), _) => c as i64,
        (None, Some(sig)) => -(sig as i64),
        _ => i64::MIN,
    }
}

pub fn describe(s: &ExitStatus) -> String {
    match (s.code(), s.signal()) {
        (Some(c), _) => format!("exit status {c}"),
        (None, Some(sig)) => format!("signal {sig}"),
        _ => "unknown status".into(),
    }
}

/// The error of a `FATAL <process>: <error>` line.
pub fn fatal_text(line: &str) -> Option<&str> {
    let rest = line
        .strip_prefix(zcoach_runtime::ready::FATAL_PREFIX)?
        .trim_start();
    Some(rest.split_once(": ").map_or(rest, |(_, e)| e))
}

/// Is `line` the readiness line?
pub fn is_ready(line: &str) -> bool {
    line.starts_with(READY_PREFIX)
}
