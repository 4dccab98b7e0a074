//! zcoach-supervisor (`zcoach up`): starts the process set for one session, waits until every
//! process is ready, shows a live status line, restarts a process that dies (a bounded number
//! of times, where a restart can repair it), stops everything in order on Ctrl-C / SIGTERM,
//! and exits non-zero when a process failed for good.
//!
//! Start order: logger (so nothing is published unrecorded), then sim, SA and input; the coach
//! last, once all four are ready, because its first command starts the session. Stop order:
//! producers first, the logger last, so it drains and finalises everything that was sent.

mod children;
mod cli;
mod gates;
mod launch;
mod preflight;
mod questionnaire;
mod stop;
mod summary;
mod watch;

use zcoach_recording::trials::TrialLog;

use anyhow::{Context, Result, bail};
use children::{Line, Proc, describe, fatal_text, is_ready, optional};
use clap::Parser;
use core::time::Duration;
use indicatif::{ProgressBar, ProgressStyle};
use nix::sys::signal::Signal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::mpsc::{Receiver, channel};
use std::time::Instant;
use zcoach_runtime::{Bus, Publisher, Subscriber};
use zcoach_schemas::codes::{ProcessCode, SystemEventKind};
use zcoach_schemas::{CoachCommand, CoachEvent, SimEvent, SimState, SystemEvent};

use cli::Cli;

/// How the session ended.
enum Outcome {
    Complete,
    Interrupted(&'static str),
    /// The driver ended it (`q` at the keyboard: the input process's `DRIVER_END` line).
    EndedByDriver,
    /// The experimenter ended it (`zcoach session NAME end`).
    EndedByExperimenter,
    Failed(String),
}

/// The input process said the driver ended the session (`DRIVER_END` on its stdout).
static DRIVER_ENDED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

struct Supervisor {
    procs: Vec<Proc>,
    lines: Receiver<Line>,
    line_tx: std::sync::mpsc::Sender<Line>,
    bin_dir: PathBuf,
    bus: Bus,
    system: Publisher<SystemEvent>,
    sim_events: Subscriber<SimEvent>,
    coach_events: Subscriber<CoachEvent>,
    states: Subscriber<SimState>,
    commands: Subscriber<CoachCommand>,
    /// What the session did, for the last lines.
    /// Each trial as the coach ran it, for the summary at the end.
    trials: TrialLog,
    last_tick: u64,
    /// The newest state's speed (m/s) and run time (s), for the status line.
    car: Option<(f64, f64)>,
    period: f64,
    status: String,
    output: PathBuf,
    /// Every recording file of the session: the first, then one per logger restart.
    outputs: Vec<PathBuf>,
    max_restarts: u32,
    /// Words the processes have for the person at the terminal, not yet shown.
    words: Vec<String>,
    /// A session with gates: what the driver is told, on the terminal.
    gates: Option<gates::GateWatch>,
    /// The running trial's time limit (s) and first tick, for the time left.
    limit: Option<(f64, u64)>,
    /// The experimenter asked to end the session.
    end_asked: bool,
}

impl Supervisor {
    fn proc_mut(&mut self, code: ProcessCode) -> &mut Proc {
        self.procs
            .iter_mut()
            .find(|p| p.code == code)
            .expect("known process")
    }

    fn system_event(&mut self, kind: SystemEventKind, p: usize, value: i64) {
        let proc = &self.procs[p];
        let ev = SystemEvent {
            tick: self.last_tick,
            value,
            restarts: proc.restarts,
            kind: kind.code(),
            process: proc.code.code(),
            topic: 0,
            reserved: [0; 9],
        };
        if let Err(e) = self.system.send(&ev) {
            zcoach_runtime::elog!("zcoach-supervisor: cannot publish {}: {e:#}", kind.name());
        }
    }

    fn start(&mut self, code: ProcessCode) -> Result<()> {
        let (bin_dir, tx) = (self.bin_dir.clone(), self.line_tx.clone());
        self.proc_mut(code).spawn(&bin_dir, tx)?;
        let i = self
            .procs
            .iter()
            .position(|p| p.code == code)
            .expect("known");
        zcoach_runtime::elog!(
            "zcoach-supervisor: started {} (pid {})",
            code.name(),
            self.procs[i].pid
        );
        self.system_event(SystemEventKind::ProcessStarted, i, 0);
        Ok(())
    }

    /// Takes the children's stdout lines: readiness, and last words.
    fn take_lines(&mut self) {
        while let Ok(line) = self.lines.try_recv() {
            if is_ready(&line.text) {
                self.proc_mut(line.process).ready = true;
            } else if let Some(e) = fatal_text(&line.text) {
                self.proc_mut(line.process).fatal = Some(e.to_string());
            } else if let Some(words) = zcoach_runtime::ready::words_of(&line.text) {
                self.words.push(words.to_string());
            } else if line.process == ProcessCode::Input
                && line.text == zcoach_runtime::ready::DRIVER_END
            {
                DRIVER_ENDED.store(true, std::sync::atomic::Ordering::Relaxed);
            }
        }
    }

    /// After a death: the dead process's last lines may still be in its pipe.
    fn take_last_words(&mut self) {
        std::thread::sleep(Duration::from_millis(50));
        self.take_lines();
    }

    /// Waits until every process in `codes` printed its readiness line.
    fn wait_ready(&mut self, codes: &[ProcessCode], timeout: Duration) -> Result<()> {
        let deadline = Instant::now() + timeout;
        loop {
            self.take_lines();
            if codes
                .iter()
                .all(|c| self.procs.iter().any(|p| p.code == *c && p.ready))
            {
                return Ok(());
            }
            let mut ended = None;
            for p in self.procs.iter_mut().filter(|p| codes.contains(&p.code)) {
                if let Some(s) = p.poll()? {
                    ended = Some((p.code, s));
                    break;
                }
            }
            if let Some((code, s)) = ended {
                self.take_last_words();
                let p = self.proc_mut(code);
                bail!(
                    "{} ended before it was ready ({}):\n{}",
                    p.name(),
                    describe(&s),
                    p.log_tail(10)
                );
            }
            if Instant::now() > deadline {
                bail!("processes not ready after {timeout:?}");
            }
            if self
                .bus
                .termination_requested_after(Duration::from_millis(20))
            {
                bail!("interrupted while starting");
            }
        }
    }

    /// Waits for an optional process (the viewer) to be ready; one that ends first is given
    /// up with its last lines, and the session goes on without it.
    fn wait_optional(&mut self, code: ProcessCode, timeout: Duration, bar: &ProgressBar) {
        if let Err(e) = self.wait_ready(&[code], timeout) {
            self.give_up(code, &format!("{e:#}"), bar);
        }
    }

    /// Stops waiting for an optional process: it is not running and counts as done.
    fn give_up(&mut self, code: ProcessCode, why: &str, bar: &ProgressBar) {
        let p = self.proc_mut(code);
        p.signal(Signal::SIGKILL);
        let deadline = Instant::now() + Duration::from_secs(1);
        while p.running() && Instant::now() < deadline {
            let _ = p.poll();
            std::thread::sleep(Duration::from_millis(10));
        }
        p.given_up = true;
        say(
            bar,
            format!(
                "zcoach-supervisor: the {} is not running, the session goes on without it: {why}",
                code.name()
            ),
        );
    }

    /// After the session: an optional process that has not ended by itself within a few
    /// seconds (the viewer flushing its stream) is asked to stop, then killed.
    fn finish_optional(&mut self) {
        for p in self.procs.iter_mut().filter(|p| optional(p.code)) {
            for (signal, wait) in [
                (None, 10),
                (Some(Signal::SIGTERM), 5),
                (Some(Signal::SIGKILL), 1),
            ] {
                if !p.running() {
                    break;
                }
                if let Some(s) = signal {
                    p.signal(s);
                }
                let deadline = Instant::now() + Duration::from_secs(wait);
                while p.running() && Instant::now() < deadline {
                    let _ = p.poll();
                    std::thread::sleep(Duration::from_millis(20));
                }
            }
        }
    }

    /// The file to open first: the first recording file, finalised or not.
    fn first_file(&self) -> PathBuf {
        let first = &self.outputs[0];
        if first.exists() {
            first.clone()
        } else {
            launch::partial_of(first)
        }
    }

    /// Every file of the session's recording as it is now: finalised, or left `.partial`.
    fn files(&self) -> String {
        let mut out = Vec::new();
        for f in &self.outputs {
            let partial = launch::partial_of(f);
            if f.exists() {
                out.push(format!("{} (complete)", f.display()));
            } else if partial.exists() {
                out.push(format!(
                    "{} (cut short: `zcoach mcap recover {}`)",
                    partial.display(),
                    partial.display()
                ));
            }
        }
        if out.is_empty() {
            return "no recording was written (the session never ran its first tick)".to_string();
        }
        out.join(", ")
    }
}

/// A line above the status line (or plain, when stderr is not a terminal).
fn say(bar: &ProgressBar, line: String) {
    if bar.is_hidden() {
        zcoach_runtime::elog!("{line}");
    } else {
        bar.println(line);
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    let plan = preflight::Plan::check(&cli)?;
    let output = plan.output.clone();
    // One session of a name at a time on this machine (the name keys its iceoryx2 domain);
    // held until this process exits.
    let _lock = zcoach_runtime::session::SessionLock::acquire(&cli.common.session)?;
    launch::refuse_leftovers(&output)?;
    let log_dir = cli.out.join("logs").join(&cli.common.session);
    std::fs::create_dir_all(&log_dir)
        .with_context(|| format!("cannot create {}", log_dir.display()))?;
    let bus = preflight::join_bus(&cli.common.session)?;
    let clock = if plan.realtime {
        "realtime"
    } else {
        "lockstep"
    };
    let set = launch::process_set(&cli, &plan, &log_dir);
    let viewing = set.iter().any(|p| p.code == ProcessCode::Viewer);
    let (line_tx, lines) = channel();
    let mut sup = Supervisor {
        procs: set,
        lines,
        line_tx,
        bin_dir: plan.bin_dir.clone(),
        system: bus.publisher()?,
        sim_events: bus.subscriber()?,
        coach_events: bus.subscriber()?,
        states: bus.subscriber()?,
        commands: bus.subscriber()?,
        trials: TrialLog::default(),
        bus,
        last_tick: 0,
        car: None,
        period: cli.common.control_period()?,
        status: "starting".into(),
        output: output.clone(),
        outputs: vec![output.clone()],
        max_restarts: cli.max_restarts,
        words: Vec::new(),
        gates: None,
        limit: None,
        end_asked: false,
    };
    if plan.gates {
        let config = cli.common.study()?;
        let trials =
            zcoach_core::protocol::Protocol::new(&config, &cli.common.participant)?.trial_count();
        sup.gates = Some(gates::GateWatch::new(
            sup.bus.subscriber()?,
            sup.bus.subscriber()?,
            &cli.common.session,
            trials,
        ));
    }
    if plan.keyboard {
        // It reads the terminal, so it stays in the terminal's foreground process group.
        sup.proc_mut(ProcessCode::Input).own_group = false;
    }
    // On a terminal a status line (the keyboard's input keeps the terminal's output
    // processing on in raw mode, so it draws there too).
    let bar = if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        ProgressBar::new_spinner()
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} {elapsed} {msg}").expect("valid template"),
    );
    if plan.keyboard {
        say(
            &bar,
            format!(
                "zcoach-supervisor: keys: {}",
                zcoach_runtime::args::KEYBOARD_KEYS
            ),
        );
    }
    let timeout = Duration::from_secs(cli.ready_timeout);
    let started = (|| -> Result<()> {
        sup.start(ProcessCode::Logger)?;
        sup.wait_ready(&[ProcessCode::Logger], timeout)?;
        for code in [ProcessCode::Sim, ProcessCode::Sa, ProcessCode::Input] {
            sup.start(code)?;
        }
        if viewing {
            sup.start(ProcessCode::Viewer)?;
        }
        sup.wait_ready(
            &[ProcessCode::Sim, ProcessCode::Sa, ProcessCode::Input],
            timeout,
        )?;
        if viewing {
            sup.wait_optional(ProcessCode::Viewer, timeout, &bar);
        }
        // The coach works out its reference (the expert's lap and the reference cohort's
        // norms, a few seconds) before it is ready: the session is running once it is.
        sup.start(ProcessCode::Coach)?;
        sup.wait_ready(&[ProcessCode::Coach], timeout)
    })();
    let outcome = match started {
        Ok(()) => {
            zcoach_runtime::elog!(
                "zcoach-supervisor: session {} running ({clock}), recording {}",
                cli.common.session,
                output.display()
            );
            // Whatever goes wrong while watching still ends in the ordered stop below.
            sup.watch(&bar)
                .unwrap_or_else(|e| Outcome::Failed(format!("{e:#}")))
        }
        Err(e) => Outcome::Failed(format!("{e:#}")),
    };
    bar.finish_and_clear();
    let completed = matches!(outcome, Outcome::Complete);
    let code = match outcome {
        Outcome::Complete => ExitCode::SUCCESS,
        Outcome::EndedByDriver => {
            sup.shutdown();
            zcoach_runtime::elog!("zcoach-supervisor: the driver ended the session");
            ExitCode::SUCCESS
        }
        Outcome::EndedByExperimenter => {
            sup.shutdown();
            zcoach_runtime::elog!(
                "zcoach-supervisor: the experimenter ended the session (zcoach session ... end)"
            );
            ExitCode::SUCCESS
        }
        Outcome::Interrupted(why) => {
            sup.shutdown();
            zcoach_runtime::elog!("zcoach-supervisor: stopped on {why}");
            ExitCode::from(130)
        }
        Outcome::Failed(why) => {
            sup.shutdown();
            zcoach_runtime::elog!("zcoach-supervisor: error: {why}");
            ExitCode::FAILURE
        }
    };
    // The coach's last events (the last trial's end) may have come after the last look.
    sup.update_status();
    let first = sup.first_file().display().to_string();
    zcoach_runtime::elog!("{}", summary::render(&sup.trials, &sup.files(), &first));
    if let Some(path) = &cli.norms {
        // Checked before the session started.
        if let Ok((_, norms)) = zcoach_runtime::args::load_norms(path) {
            zcoach_runtime::elog!("  the coach's norms: {}", norms.describe());
        }
    }
    if code == ExitCode::SUCCESS && completed {
        zcoach_runtime::elog!("zcoach-supervisor: session complete: {}", sup.files());
    } else {
        zcoach_runtime::elog!("zcoach-supervisor: recording: {}", sup.files());
    }
    // Post-study: after a session that ran to its end (one the driver ended early with `q`
    // is not asked; `zcoach questionnaire` asks it later if the lab wants it).
    if completed && code == ExitCode::SUCCESS && questionnaire::wanted(&cli, plan.gates) {
        questionnaire::ask(&plan.bin_dir, &sup.first_file(), cli.form.as_deref());
    }
    Ok(code)
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            zcoach_runtime::elog!("zcoach-supervisor: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
