//! zcoach-logger: subscribes to every topic and writes one MCAP per session.
//!
//! - Messages are the 4-byte CDR header plus the sample's bytes (the payloads are laid out as
//!   their own XCDR1 encoding), on channels with `cdr` message and `ros2msg` schema encoding.
//! - Chunked, zstd-compressed; the current chunk is closed and flushed to the file every
//!   [`FLUSH_TICKS`] sim ticks or `--flush-ms` (1 s), whichever comes first.
//! - A logger killed outright leaves a `.partial` file that `zcoach mcap recover` rebuilds up
//!   to its last flush. Nothing after that is lost either: the logger subscribes with a buffer
//!   of [`LIVE_BUFFER`] samples, so once it is dead the publishers block after at most that
//!   many more samples (they retry until delivered); the supervisor starts a successor with
//!   `--resume` and only then removes the dead logger's ports (the successor's node is made
//!   with iceoryx2's clean-up of dead nodes on creation and on service open turned off, which
//!   would otherwise unblock the publishers before it is subscribed). The successor subscribes with
//!   the full buffer and receives the topics' history of 1024 samples, which reaches back
//!   past the last flush (at most FLUSH_TICKS + LIVE_BUFFER + one batch of samples before the
//!   newest). The two files overlap a little; together they hold every message.
//! - The file is written as `NAME.partial` and renamed to `NAME` only once the summary and
//!   index are written (end of session, SIGINT or SIGTERM): a file with the final name is
//!   always complete.
//! - Per-tick topics are checked for contiguous ticks; a gap is reported on stderr and written
//!   as a `system/event` (`tick-gap`).
//! - Log time is the sim tick times the control period, so times in the file are sim time.
//! - A recording that cannot be written (a full disk, the final name taken) ends the logger
//!   with exit status [`ready::EXIT_STORAGE`] and its error on stdout for the supervisor,
//!   which then stops the session in order instead of restarting the logger into the same
//!   failure; what reached the disk stays in the `.partial` file.

mod recorder;

/// Close the chunk after this many `sim/state` ticks.
const FLUSH_TICKS: u64 = 256;
/// Subscriber buffer of a live logger (samples per topic); see the module docs.
const LIVE_BUFFER: usize = 256;

use anyhow::Result;
use clap::Parser;
use core::time::Duration;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;
use zcoach_runtime::{Bus, CommonArgs, Flow, Subscriber, Wake, ready, run_event_loop};
use zcoach_schemas::{
    AgentCommand, AppliedCommand, CoachCommand, CoachEvent, CoachFeedback, ControlRequest,
    GateEvent, Message, SimEvent, SimState, StudentInput, StudentTruth, SystemEvent,
};

#[derive(Parser, Debug)]
#[command(name = "zcoach-logger", about = "Z-COACH logger process (MCAP)")]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
    /// The MCAP file to write (refused if it exists).
    #[arg(long)]
    output: PathBuf,
    /// Close and flush the current chunk at least this often (ms).
    #[arg(long, default_value_t = 1000)]
    flush_ms: u64,
    /// Free-form description of the input source, for the metadata.
    #[arg(long, default_value = "simulated")]
    input: String,
    /// Successor of a logger that died: subscribe with the full buffer to receive the history.
    #[arg(long)]
    resume: bool,
    /// "lockstep" or "realtime", for the metadata.
    #[arg(long, default_value = "lockstep")]
    clock: String,
    /// A session with gates (a person at the wheel): record `session/control` and
    /// `coach/gate` too.
    #[arg(long)]
    gates: bool,
    /// The coach's norms file (a lab's own cohort): attached as `norms.json`, named in the
    /// `run` metadata.
    #[arg(long)]
    norms: Option<PathBuf>,
}

fn run(cli: Cli) -> Result<()> {
    let config = cli.common.study()?;
    let study_text = match &cli.common.study {
        Some(p) => std::fs::read_to_string(p)?,
        None => toml::to_string(&config)?,
    };
    let mut rec =
        recorder::Recorder::create(&cli.output, cli.common.control_period()?, !cli.resume)?;
    match record(&cli, &mut rec, &study_text) {
        Ok(end) => {
            let report = rec.finish()?;
            zcoach_runtime::elog!("zcoach-logger: {report} (ended by {end:?})");
            Ok(())
        }
        Err(e) => {
            // A logger that fails before the first tick (its topics cannot be opened, say)
            // leaves no file the next start would refuse; one with ticks keeps its partial.
            rec.abandon_if_empty();
            Err(e)
        }
    }
}

/// Subscribes and writes until the session's end.
fn record(
    cli: &Cli,
    rec: &mut recorder::Recorder,
    study_text: &str,
) -> Result<zcoach_runtime::LoopEnd> {
    let norms = cli
        .norms
        .as_deref()
        .map(zcoach_runtime::args::load_norms)
        .transpose()?;
    rec.write_start(
        &cli.common,
        &cli.input,
        &cli.clock,
        study_text,
        norms
            .as_ref()
            .map(|(text, n)| (text.as_str(), n.describe())),
    )?;
    let bus = Bus::with_cleanup(&cli.common.session, "logger", !cli.resume)?;
    let buffer = if cli.resume {
        zcoach_runtime::bus::BUFFER
    } else {
        LIVE_BUFFER
    };
    let state: Subscriber<SimState> = bus.subscriber_with_buffer(buffer)?;
    let sim_event: Subscriber<SimEvent> = bus.subscriber_with_buffer(buffer)?;
    let student: Subscriber<StudentInput> = bus.subscriber_with_buffer(buffer)?;
    let truth: Subscriber<StudentTruth> = bus.subscriber_with_buffer(buffer)?;
    let agent: Subscriber<AgentCommand> = bus.subscriber_with_buffer(buffer)?;
    let applied: Subscriber<AppliedCommand> = bus.subscriber_with_buffer(buffer)?;
    let command: Subscriber<CoachCommand> = bus.subscriber_with_buffer(buffer)?;
    let coach_event: Subscriber<CoachEvent> = bus.subscriber_with_buffer(buffer)?;
    let feedback: Subscriber<CoachFeedback> = bus.subscriber_with_buffer(buffer)?;
    let system: Subscriber<SystemEvent> = bus.subscriber_with_buffer(buffer)?;
    let gated: Option<(Subscriber<ControlRequest>, Subscriber<GateEvent>)> = if cli.gates {
        rec.add_gated()?;
        Some((
            bus.subscriber_with_buffer(buffer)?,
            bus.subscriber_with_buffer(buffer)?,
        ))
    } else {
        None
    };
    ready::announce("logger");
    let flush_every = Duration::from_millis(cli.flush_ms.max(1));
    let mut last_flush = Instant::now();
    let mut flushed_through = 0u64;
    let mut listeners = vec![
        state.listener(),
        sim_event.listener(),
        student.listener(),
        truth.listener(),
        agent.listener(),
        applied.listener(),
        command.listener(),
        coach_event.listener(),
        feedback.listener(),
        system.listener(),
    ];
    if let Some((requests, gates)) = &gated {
        listeners.extend([requests.listener(), gates.listener()]);
    }
    let drain_all = |rec: &mut recorder::Recorder| -> Result<bool> {
        let mut finished = false;
        fn take<M: Message>(rec: &mut recorder::Recorder, sub: &Subscriber<M>) -> Result<()> {
            while let Some(m) = sub.receive()? {
                rec.write(&m)?;
            }
            Ok(())
        }
        take(rec, &state)?;
        take(rec, &student)?;
        take(rec, &truth)?;
        take(rec, &agent)?;
        take(rec, &applied)?;
        take(rec, &sim_event)?;
        take(rec, &coach_event)?;
        take(rec, &feedback)?;
        take(rec, &system)?;
        if let Some((requests, gates)) = &gated {
            take(rec, requests)?;
            take(rec, gates)?;
        }
        while let Some(c) = command.receive()? {
            finished |= c.finished == 1;
            rec.write_command(&c)?;
        }
        Ok(finished)
    };
    let end = run_event_loop(&listeners, None, flush_every, |wake| {
        let finished = drain_all(rec)?;
        let ticks = rec.last_tick().saturating_sub(flushed_through);
        if ticks >= FLUSH_TICKS
            || (ticks > 0 && (wake == Wake::Idle || last_flush.elapsed() >= flush_every))
        {
            rec.flush()?;
            flushed_through = rec.last_tick();
            last_flush = Instant::now();
        }
        Ok(if finished { Flow::Stop } else { Flow::Continue })
    })?;
    // Whatever arrived between the last wake-up and the stop.
    drain_all(rec)?;
    Ok(end)
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let text = format!("{e:#}");
            // Stdout first: the supervisor reads it from a pipe, the log may be on a full disk.
            ready::report_fatal("logger", &text);
            zcoach_runtime::elog!("zcoach-logger: error: {text}");
            if e.downcast_ref::<recorder::StorageError>().is_some() {
                ExitCode::from(ready::EXIT_STORAGE)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
