//! zcoach-input: the student's commands, one `input/student` per `sim/state`, from a
//! selectable source. The simulated student is core's pilot with the participant's seeded
//! human errors; it sees exactly the observation an in-process driver would.

mod evdev;
mod evemu;
mod gamepad;
mod keyboard;
mod kitty;
mod lessons;
mod sources;

use anyhow::{Result, bail};
use clap::{Parser, ValueEnum};
use core::time::Duration;
use lessons::Lessons;
use sources::Source;
use std::path::PathBuf;
use std::process::ExitCode;
use zcoach_runtime::convert::student_truth;
use zcoach_runtime::resume::states_to_skip;
use zcoach_runtime::{Bus, CommonArgs, Flow, Publisher, Subscriber, Wake, ready, run_event_loop};
use zcoach_schemas::codes::{ByCode, ControlKind};
use zcoach_schemas::{
    AppliedCommand, CoachCommand, ControlRequest, SimState, StudentInput, StudentTruth,
};

/// Where the commands come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SourceKind {
    /// Core's simulated novice for this participant (seeded).
    Simulated,
    /// The expert pilot: trial k is driven as expert demonstration k (the seeded human-like
    /// variation of core's `expert::demonstrations`), to record expert laps.
    Expert,
    /// The student channel of an earlier recording (`--replay FILE`).
    Replay,
    /// A game controller or a wheel with pedals (`--mapping FILE.toml`, e.g. config/input/g29.toml).
    Gamepad,
    /// The terminal's keyboard (arrows, space, r, q).
    Keyboard,
}

#[derive(Parser, Debug)]
#[command(name = "zcoach-input", about = "Z-COACH student input process")]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
    /// Successor of a process that died (the supervisor's restart): answer only the newest
    /// state of the history it receives.
    #[arg(long)]
    resume: bool,
    #[arg(long, value_enum, default_value = "simulated")]
    source: SourceKind,
    /// The recording whose student channel `--source replay` plays back.
    #[arg(long)]
    replay: Option<PathBuf>,
    /// The axis mapping of `--source gamepad`.
    #[arg(long)]
    mapping: Option<PathBuf>,
    /// The device of `--source gamepad`: an event device (`/dev/input/eventN`) or a stream
    /// captured by `evemu-record`, replayed in real time; without it, the connected device
    /// the mapping names.
    #[arg(long, requires = "mapping")]
    device: Option<PathBuf>,
    /// Print the events of every connected controller (to write a mapping), then exit on Ctrl-C.
    #[arg(long)]
    probe: bool,
    /// A session with gates: the driver's start (Enter, or the mapping's start button) is
    /// sent on `session/control`.
    #[arg(long)]
    gates: bool,
}

/// `--probe`: every axis and button event, with the evdev code a mapping file names.
fn probe() -> Result<()> {
    let mut devices = gamepad::connected()?;
    let names: Vec<String> = devices
        .iter()
        .map(|d| format!("{} ({})", d.name, d.path.display()))
        .collect();
    println!("connected: {}", names.join(", "));
    loop {
        for d in devices.iter_mut() {
            let name = d.name.clone();
            d.poll(|e| match e {
                evdev::Event::Axis { code, value } => {
                    println!("{name}: axis kind 3 code {code:#x} = {value:+.3}")
                }
                evdev::Event::Pressed { code } => {
                    println!("{name}: button kind 1 code {code:#x} pressed")
                }
            })?;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn run(cli: Cli) -> Result<()> {
    if cli.probe {
        return probe();
    }
    let config = cli.common.study()?;
    let track = cli.common.track()?;
    let mut source: Box<dyn Source> = match (cli.source, &cli.replay) {
        (SourceKind::Simulated, _) => Box::new(sources::Simulated::new(
            &config,
            &cli.common.participant,
            &track,
            &cli.common.car()?,
        )),
        (SourceKind::Expert, _) => {
            Box::new(sources::Expert::new(&config, &track, &cli.common.car()?))
        }
        (SourceKind::Replay, Some(path)) => Box::new(sources::Replay::open(path)?),
        (SourceKind::Replay, None) => bail!("--source replay needs --replay FILE.mcap"),
        (SourceKind::Gamepad, _) => match &cli.mapping {
            Some(path) => Box::new(gamepad::Gamepad::open(path, cli.device.as_deref())?),
            None => bail!("--source gamepad needs --mapping FILE.toml (see config/input/)"),
        },
        (SourceKind::Keyboard, _) => {
            Box::new(keyboard::Keyboard::open(cli.common.control_period()?)?)
        }
    };
    let bus = Bus::new(&cli.common.session, "input")?;
    let states: Subscriber<SimState> = bus.subscriber()?;
    let commands: Subscriber<CoachCommand> = bus.subscriber()?;
    // The alphas applied to each tick: what the simulated student learns from.
    let applied: Subscriber<AppliedCommand> = bus.subscriber()?;
    let mut lessons = Lessons::default();
    let mut out: Publisher<StudentInput> = bus.publisher()?;
    let mut truth: Publisher<StudentTruth> = bus.publisher()?;
    let mut control: Option<Publisher<ControlRequest>> = if cli.gates {
        Some(bus.publisher()?)
    } else {
        None
    };
    let mut requests_sent = 0u64;
    ready::announce("input");
    let mut current: Option<(u32, u32)> = None;
    let mut first = true;
    // Reused across wake-ups: no allocation per tick.
    let mut batch: Vec<SimState> = Vec::with_capacity(64);
    let code = source.code().code();
    run_event_loop(
        &[states.listener(), commands.listener()],
        None,
        Duration::from_millis(50),
        |wake| {
            let mut finished = false;
            commands.drain(|c| finished |= c.finished == 1)?;
            batch.clear();
            states.drain(|s| batch.push(s))?;
            // A restarted input answers only the newest state of the replayed history.
            batch.drain(..states_to_skip(batch.len(), first, cli.resume));
            first = batch.is_empty() && first;
            // Every tick applied before these states was published before them: learn from
            // it before a new run starts.
            applied.drain(|a| lessons.applied(&a, source.as_mut()))?;
            for s in batch.iter().copied() {
                lessons.state(&s);
                if current != Some((s.trial, s.run)) {
                    source.new_run();
                    current = Some((s.trial, s.run));
                    if let Some(student) = source.learner() {
                        truth.send(&student_truth(&s, student, config.practice_duration))?;
                    }
                }
                let u = source.command(&s);
                let reset_request = source.reset_request() as u8;
                out.send(&StudentInput {
                    tick: s.tick,
                    steer: u.steer,
                    throttle: u.throttle,
                    brake: u.brake,
                    trial: s.trial,
                    source: code,
                    reset_request,
                    reserved: [0; 2],
                })?;
            }
            if let Some(control) = control.as_mut() {
                if source.start_request() {
                    requests_sent += 1;
                    control.send(&ControlRequest {
                        tick: requests_sent,
                        kind: ControlKind::Start.code(),
                        by: ByCode::Driver.code(),
                        reserved: [0; 6],
                        text: [0; zcoach_schemas::session::NOTE_LEN],
                    })?;
                }
                if wake == Wake::Idle {
                    control.update_connections()?;
                }
            }
            if wake == Wake::Idle {
                out.update_connections()?;
                truth.update_connections()?;
            }
            Ok(if finished { Flow::Stop } else { Flow::Continue })
        },
    )?;
    let report = source.report();
    if !report.is_empty() {
        zcoach_runtime::elog!("zcoach-input: {report}");
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            zcoach_runtime::elog!("zcoach-input: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
