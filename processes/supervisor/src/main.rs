//! zcoach-supervisor (`zcoach up`): starts the process set for one session, waits until every
//! process is ready, shows a live status line, restarts a process that dies (a bounded number
//! of times, where a restart can repair it), stops everything in order on Ctrl-C / SIGTERM,
//! and exits non-zero when a process failed for good.
//!
//! Start order: logger (so nothing is published unrecorded), then sim, SA and input; the coach
//! last, once all four are ready, because its first command starts the session. Stop order:
//! producers first, the logger last, so it drains and finalises everything that was sent.

mod children;
mod launch;
mod stop;
mod summary;
mod watch;

use zcoach_recording::trials::TrialLog;

use anyhow::{Context, Result, bail};
use children::{Line, Proc, describe, fatal_text, is_ready, optional};
use clap::Parser;
use core::time::Duration;
use indicatif::{ProgressBar, ProgressStyle};
use launch::{common_args, input_source_args};
use nix::sys::signal::Signal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::mpsc::{Receiver, channel};
use std::time::Instant;
use zcoach_runtime::view_sink::ViewSink;
use zcoach_runtime::{Bus, CommonArgs, Publisher, Subscriber};
use zcoach_schemas::codes::{ProcessCode, SystemEventKind};
use zcoach_schemas::{CoachCommand, CoachEvent, SimEvent, SimState, SystemEvent};

/// How often a real-time session's viewer drains the bus (ms).
const VIEWER_POLL_MS: u64 = 4;

#[derive(Parser, Debug)]
#[command(
    name = "zcoach-supervisor",
    about = "Z-COACH supervisor: runs one session's process set"
)]
pub struct Cli {
    #[command(flatten)]
    common: CommonArgs,
    /// Student input: `simulated` (core's novice for the participant), `expert` (the expert
    /// pilot, trial k driven as expert demonstration k: laps for `zcoach segments train`),
    /// `replay:FILE.mcap`
    /// (the student channel of a recording) or `gamepad:MAPPING.toml` (a game controller or a
    /// wheel with pedals; mappings in config/input/) or `keyboard`. A person at the controls
    /// implies the real-time clock.
    #[arg(long, default_value = "simulated")]
    input: String,
    /// Real-time clock (at --rate, 20 Hz by default) instead of lockstep.
    #[arg(long)]
    realtime: bool,
    /// Directory for the recording and the process logs.
    #[arg(long, default_value = "sessions")]
    out: PathBuf,
    /// CompILE skills file (JSON) for the coach's zpd ranking of the SkillSA skill; without it
    /// the one shipped with the embedded circuit, and on another track the documented fallback.
    #[arg(long)]
    skills: Option<PathBuf>,
    /// The driver's live view of the session in rerun: `spawn` (the `rerun` viewer on the
    /// PATH), a `rerun+http://HOST:PORT/proxy` URL, or FILE.rrd. The viewer process only
    /// listens; if it cannot start or dies too often, the session goes on without it. When a
    /// person drives (keyboard, gamepad) it is `spawn` unless --no-view.
    #[arg(long)]
    view: Option<String>,
    /// The experimenter's live view (the whole track, the trial, the event log, the zpd
    /// scores, the time series): the same forms as --view, shown by the same viewer process.
    #[arg(long)]
    experimenter_view: Option<String>,
    /// No driver's view by default when a person drives.
    #[arg(long, conflicts_with = "view")]
    no_view: bool,
    /// The sim and the viewer note each tick's publish and log times (monotonic clock) in
    /// their stats files in the log directory: what `zcoach-bench live` measures the viewer's
    /// lag with.
    #[arg(long)]
    tick_times: bool,
    /// When the live views draw the expert's line: `always` (every trial, as in the paper) or
    /// `assisted` (assisted trials only).
    #[arg(long, default_value = "always", value_parser = ["always", "assisted"])]
    expert_line: String,
    /// Restarts allowed per process before the session fails.
    #[arg(long, default_value_t = 3)]
    max_restarts: u32,
    /// Seconds to wait for every process to say it is ready.
    #[arg(long, default_value_t = 120)]
    ready_timeout: u64,
    /// Where the process binaries are (default: next to this one).
    #[arg(long)]
    bin_dir: Option<PathBuf>,
}

/// How the session ended.
enum Outcome {
    Complete,
    Interrupted(&'static str),
    /// The driver ended it (`q` at the keyboard: the input process's `DRIVER_END` line).
    EndedByDriver,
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
    // Everything that can be checked is checked before anything starts.
    zcoach_runtime::session::check_name(&cli.common.session)?;
    cli.common.study()?;
    let track = cli.common.track()?;
    cli.common.participant_field()?;
    cli.common.control_period()?;
    let input_source = input_source_args(&cli.input)?;
    if let Some(path) = &cli.skills {
        zcoach_runtime::args::load_skills(path, &track)?;
    }
    for (flag, view) in [
        ("--view", &cli.view),
        ("--experimenter-view", &cli.experimenter_view),
    ] {
        if let Some(view) = view {
            ViewSink::parse(flag, view)?.check_before_start(flag)?;
        }
    }
    let human = cli.input == "keyboard" || cli.input.starts_with("gamepad:");
    let keyboard = cli.input == "keyboard";
    let realtime = cli.realtime || human;
    if human && !cli.realtime {
        zcoach_runtime::elog!(
            "zcoach-supervisor: {} input drives in real time ({} Hz)",
            cli.input,
            cli.common.rate
        );
    }
    let bin_dir = match &cli.bin_dir {
        Some(d) => d.clone(),
        None => std::env::current_exe()?
            .parent()
            .context("binary directory")?
            .to_path_buf(),
    };
    for code in [
        ProcessCode::Sim,
        ProcessCode::Input,
        ProcessCode::Sa,
        ProcessCode::Coach,
        ProcessCode::Logger,
    ] {
        let bin = bin_dir.join(children::binary_name(code));
        if !bin.exists() {
            bail!(
                "{} not found (build the workspace binaries: cargo build --workspace --bins)",
                bin.display()
            );
        }
    }
    let output = cli.out.join(format!(
        "{}-{}.mcap",
        cli.common.participant, cli.common.session
    ));
    if output.exists() {
        bail!(
            "{} exists already: choose another --session or --out",
            output.display()
        );
    }
    // One session of a name at a time on this machine (the name keys its iceoryx2 domain);
    // held until this process exits.
    let _lock = zcoach_runtime::session::SessionLock::acquire(&cli.common.session)?;
    launch::refuse_leftovers(&output)?;
    let log_dir = cli.out.join("logs").join(&cli.common.session);
    std::fs::create_dir_all(&log_dir)
        .with_context(|| format!("cannot create {}", log_dir.display()))?;

    // Nothing of this session runs (the lock is ours): what an interrupted start left in its
    // domain goes, so that a half-made topic cannot fail this start.
    if let Some(n) = zcoach_runtime::bus::reset_idle_domain(&cli.common.session)?
        && n > 0
    {
        zcoach_runtime::elog!(
            "zcoach-supervisor: removed {n} files an earlier run of this session left in its \
             iceoryx2 domain"
        );
    }
    // Joined without iceoryx2's clean-up on creation, so that the clean-up of what a killed
    // set of this session left is the one here, and reported.
    let bus = Bus::with_cleanup(&cli.common.session, "supervisor", false)?;
    let (alive, _) = bus.node_counts();
    if alive > 1 {
        bail!(
            "session {:?} has {} processes still running: another `zcoach up` of this session \
             (started with another TMPDIR, so its lock is elsewhere) or what a killed supervisor \
             left: stop them or choose another --session",
            cli.common.session,
            alive - 1
        );
    }
    let (cleaned, failed) = bus.clean_dead_nodes();
    if cleaned + failed > 0 {
        zcoach_runtime::elog!(
            "zcoach-supervisor: removed stale resources of {cleaned} dead processes ({failed} could not be removed)"
        );
    }
    let common = common_args(&cli.common);
    let clock = if realtime { "realtime" } else { "lockstep" };
    let mut sim_args = common.clone();
    sim_args.extend([
        "--stats".to_string(),
        log_dir.join("sim-stats.json").display().to_string(),
    ]);
    if realtime {
        sim_args.push("--realtime".to_string());
    }
    if cli.tick_times {
        sim_args.push("--tick-times".to_string());
    }
    let mut logger_args = common.clone();
    logger_args.extend([
        "--output".to_string(),
        output.display().to_string(),
        "--input".to_string(),
        cli.input.clone(),
        "--clock".to_string(),
        clock.to_string(),
    ]);
    let mut input_args = common.clone();
    input_args.extend(input_source);
    let mut coach_args = common.clone();
    if let Some(path) = &cli.skills {
        coach_args.extend(["--skills".to_string(), path.display().to_string()]);
    }
    let (line_tx, lines) = channel();
    let mut sup = Supervisor {
        procs: vec![
            Proc::new(ProcessCode::Logger, logger_args, &log_dir),
            Proc::new(ProcessCode::Sim, sim_args, &log_dir),
            Proc::new(ProcessCode::Sa, common.clone(), &log_dir),
            Proc::new(ProcessCode::Input, input_args, &log_dir),
            Proc::new(ProcessCode::Coach, coach_args, &log_dir),
        ],
        lines,
        line_tx,
        bin_dir,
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
    };
    // A person at the controls sees the car: the driver's view opens unless told otherwise.
    let driver_view = match (&cli.view, human && !cli.no_view) {
        (Some(v), _) => Some(v.clone()),
        (None, true) => {
            zcoach_runtime::elog!(
                "zcoach-supervisor: a person drives: the driver's view opens in rerun \
                 (--view spawn; --no-view to go without)"
            );
            Some("spawn".to_string())
        }
        (None, false) => None,
    };
    let viewing = driver_view.is_some() || cli.experimenter_view.is_some();
    if viewing {
        let mut viewer_args = common.clone();
        viewer_args.extend([
            "--stats".to_string(),
            log_dir.join("viewer-stats.json").display().to_string(),
        ]);
        if cli.tick_times {
            viewer_args.push("--tick-times".to_string());
        }
        viewer_args.extend(["--expert-line".to_string(), cli.expert_line.clone()]);
        if realtime {
            // A quarter of a 60 Hz frame: the lag it adds stays well inside a frame.
            viewer_args.extend(["--poll-ms".to_string(), VIEWER_POLL_MS.to_string()]);
        }
        if let Some(view) = &driver_view {
            viewer_args.extend(["--view".to_string(), view.clone()]);
        }
        if let Some(view) = &cli.experimenter_view {
            viewer_args.extend(["--experimenter-view".to_string(), view.clone()]);
        }
        sup.procs
            .push(Proc::new(ProcessCode::Viewer, viewer_args, &log_dir));
    }
    if keyboard {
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
    if keyboard {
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
        sup.start(ProcessCode::Coach)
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
    if code == ExitCode::SUCCESS && completed {
        zcoach_runtime::elog!("zcoach-supervisor: session complete: {}", sup.files());
    } else {
        zcoach_runtime::elog!("zcoach-supervisor: recording: {}", sup.files());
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
