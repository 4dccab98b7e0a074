//! zcoach-viewer: the session as it runs, in rerun. Subscribes to `sim/state`, the three
//! commands of each tick, the coach's commands, events and words, the sim's and the process
//! set's events; publishes nothing. One thread drains the bus (it never waits on rerun, see
//! `mailbox`); each view has a thread that logs to its sink: a viewer it spawns (`spawn`, the
//! `rerun` binary on the PATH), one it connects to (`rerun+http://...`), or an `.rrd` file
//! (every frame kept; a live viewer gets only the newest frame when it falls behind, and the
//! skipped ones are counted). Two views: the driver's (`--view`) and the experimenter's
//! (`--experimenter-view`), each a recording with its own layout. Ends with the session (the
//! coach's last command) or on SIGTERM, after flushing the sinks.

mod lag;
mod mailbox;
mod spawn;

use anyhow::{Context, Result, bail};
use clap::Parser;
use core::time::Duration;
use lag::LagMeter;
use mailbox::{Item, Mailbox};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;
use zcoach_core::corners::{CornerMap, CornerWatch, FinderParams, LapTrace};
use zcoach_core::expert::RacePlan;
use zcoach_core::expert::splits::ExpertSplits;
use zcoach_core::geom::Vec2;
use zcoach_recording::trials::TrialLog;
use zcoach_rerun::events::{self, Level};
use zcoach_rerun::live::{Layout, LiveFrame, LiveView};
use zcoach_runtime::timing::{TickTime, cpu_seconds, monotonic_ns};
use zcoach_runtime::view_sink::ViewSink;
use zcoach_runtime::{Bus, CommonArgs, Flow, Subscriber, ready, run_event_loop};
use zcoach_schemas::codes::CoachEventKind;
use zcoach_schemas::{
    AgentCommand, AppliedCommand, CoachCommand, CoachEvent, CoachFeedback, GateEvent, SimEvent,
    SimState, StudentInput, SystemEvent, text,
};

#[derive(Parser, Debug)]
#[command(name = "zcoach-viewer", about = "Z-COACH live viewer process (rerun)")]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
    /// Where the driver's view goes: `spawn`, a `rerun+http://HOST:PORT/proxy` URL, or
    /// FILE.rrd. The default (`spawn`) when neither view is named.
    #[arg(long)]
    view: Option<String>,
    /// Where the experimenter's view goes (the same forms): a second layout, for a second
    /// screen or a second machine.
    #[arg(long)]
    experimenter_view: Option<String>,
    /// Successor of a viewer that died (the supervisor's restart): says so in the log; the
    /// topics' history gives it the last ticks.
    #[arg(long)]
    resume: bool,
    /// Drain the bus every this many milliseconds instead of waking on every sample (the
    /// supervisor's choice in real time; lockstep ticks come too fast to poll).
    #[arg(long)]
    poll_ms: Option<u64>,
    /// Write what was sent and skipped per view, and the process's CPU time, as JSON here.
    #[arg(long)]
    stats: Option<PathBuf>,
    /// Add each frame's log-call time on the monotonic clock to the stats (the lag from the
    /// sim's publish, in `zcoach-bench live`).
    #[arg(long, requires = "stats")]
    tick_times: bool,
    /// When the expert's line is drawn: in every trial (the paper: "throughout the study,
    /// subjects were presented with a visual guide showing the optimal path of an expert
    /// driver"), or in assisted trials only.
    #[arg(long, value_enum, default_value = "always")]
    expert_line: ExpertLine,
    /// The port of the viewer `spawn` starts (one viewer, with both views when both spawn).
    #[arg(long, default_value_t = 9876)]
    spawn_port: u16,
    /// A session with gates (a person at the wheel): the driver's dashboard shows each
    /// trial's briefing, countdown and result (`coach/gate`).
    #[arg(long)]
    gates: bool,
    /// The instructions file whose words the driver's labels use (with --gates).
    #[arg(long, requires = "gates")]
    instructions: Option<PathBuf>,
}

/// When the expert's line is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ExpertLine {
    Always,
    Assisted,
}

/// What one view did, for `--stats`.
#[derive(serde::Serialize)]
struct ViewStats {
    layout: String,
    frames_sent: u64,
    frames_skipped: u64,
    /// With --tick-times: `[tick, ns]` of each frame's log call (monotonic clock).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    logged_ns: Vec<TickTime>,
}

/// What `--stats` writes.
#[derive(serde::Serialize)]
struct Stats {
    views: Vec<ViewStats>,
    /// CPU time of the whole process (user and system) and its wall time, from the start.
    cpu_s: f64,
    wall_s: f64,
}

/// The option that names a layout's sink.
fn flag(layout: Layout) -> &'static str {
    match layout {
        Layout::Driver => "--view",
        Layout::Experimenter => "--experimenter-view",
    }
}

/// A restarted viewer writes `NAME-2.rrd`, `NAME-3.rrd`, ...: the file its predecessor was
/// writing when it died is kept as it is.
fn successor_file(path: &std::path::Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    (2..)
        .map(|n| path.with_file_name(format!("{stem}-{n}.rrd")))
        .find(|p| !p.exists())
        .expect("a free name")
}

fn open(
    sink: &ViewSink,
    layout: Layout,
    session: &str,
    spawner: &mut spawn::Spawner,
) -> Result<rerun::RecordingStream> {
    let app = layout.application();
    let builder = rerun::RecordingStreamBuilder::new(app).recording_id(format!("{app}:{session}"));
    Ok(match sink {
        ViewSink::Spawn => {
            let url = spawner.url()?;
            builder
                .connect_grpc_opts(url.clone())
                .with_context(|| format!("cannot connect to the viewer at {url}"))?
        }
        ViewSink::Connect(url) => builder
            .connect_grpc_opts(url.clone())
            .with_context(|| format!("cannot connect to {url}"))?,
        ViewSink::File(path) => {
            if path.exists() {
                bail!(
                    "{} exists already: refusing to overwrite it",
                    path.display()
                );
            }
            builder
                .save(path)
                .with_context(|| format!("cannot write {}", path.display()))?
        }
    })
}

/// What the logging threads are told besides the car's frames (never dropped).
#[derive(Debug, Clone)]
enum Note {
    /// A trial's command, its label and whether the expert's line is shown in it.
    Trial(CoachCommand, String, bool),
    Said(u64, String),
    Event(u64, Level, String),
    Zpd(u64, [f64; 3]),
    /// What happened at a trial's gate (a session with a person at the wheel); boxed, its
    /// text is large beside the other notes.
    Gate(Box<GateEvent>),
}

/// How long a live viewer is given to take the last frames at the end.
const FLUSH_TIMEOUT: Duration = Duration::from_secs(3);

/// One layout streamed to one sink, by a thread of its own.
struct Output {
    layout: Layout,
    mailbox: Arc<Mailbox<LiveFrame, Note>>,
    thread: std::thread::JoinHandle<Result<(u64, Vec<TickTime>)>>,
}

/// What every output draws from: the track, the expert's lap, the clock.
struct Scene {
    track: zcoach_core::track::Track,
    /// The corners and the expert's lap by distance, for the live corner numbers.
    corners: Option<CornerWatch>,
    expert: Vec<Vec2>,
    splits: ExpertSplits,
    period: f64,
    /// With gates: the session's number of trials, for "trial 3 of 8".
    trials: Option<u32>,
}

/// Logs what comes through `mailbox` to `rec` until the session's end, then flushes: frames
/// sent, and with `tick_times` each frame's log-call time.
fn stream(
    rec: &rerun::RecordingStream,
    layout: Layout,
    scene: &Scene,
    mailbox: &Mailbox<LiveFrame, Note>,
    keep_all: bool,
    (tick_times, mut lag): (bool, Option<LagMeter>),
) -> Result<(u64, Vec<TickTime>)> {
    let s = scene;
    let name = match layout {
        Layout::Driver => "driver's view",
        Layout::Experimenter => "experimenter's view",
    };
    let mut view = LiveView::start(
        rec,
        layout,
        &s.track,
        &s.expert,
        s.splits.clone(),
        s.period,
        s.corners.clone(),
    )?;
    let mut sent = 0u64;
    let mut logged = Vec::new();
    loop {
        match mailbox.take() {
            Item::Frame(f) => {
                if tick_times {
                    logged.push([f.state.tick, monotonic_ns()]);
                }
                view.frame(&f)?;
                sent += 1;
                let tick = f.state.tick;
                if let Some(said) = lag
                    .as_mut()
                    .and_then(|m| m.observe(tick, Instant::now(), name))
                {
                    zcoach_runtime::elog!("zcoach-viewer: {said}");
                    view.event(tick, Level::Warn, &said)?;
                }
            }
            Item::Note(Note::Trial(c, label, assisted)) => view.trial(&c, &label, assisted)?,
            Item::Note(Note::Said(tick, t)) => {
                view.coach(tick, &t)?;
                view.event(tick, Level::Info, &zcoach_rerun::events::said(&t))?;
            }
            Item::Note(Note::Event(tick, level, t)) => view.event(tick, level, &t)?,
            Item::Note(Note::Zpd(tick, z)) => view.zpd(tick, z)?,
            Item::Note(Note::Gate(e)) => view.gate(&e, s.trials)?,
            Item::End => break,
        }
    }
    // A file is flushed whatever it takes; a viewer that does not take the data
    // (a URL nobody listens on) gets a few seconds, then the rest is dropped.
    let flushed = if keep_all {
        rec.flush_blocking()
    } else {
        rec.flush_with_timeout(FLUSH_TIMEOUT)
    };
    if let Err(e) = flushed {
        zcoach_runtime::elog!("zcoach-viewer: the viewer did not take every frame: {e}");
        // Dropping the last handle would flush again, without a time limit: a leaked handle
        // keeps the stream from being dropped; the process is ending, its memory goes with it.
        std::mem::forget(rec.clone());
    }
    Ok((sent, logged))
}

fn start_output(
    layout: Layout,
    view: &str,
    resume: bool,
    session: &str,
    scene: Arc<Scene>,
    (tick_times, realtime): (bool, bool),
    spawner: &mut spawn::Spawner,
) -> Result<Output> {
    let sink = match ViewSink::parse(flag(layout), view)? {
        ViewSink::File(p) if resume && p.exists() => ViewSink::File(successor_file(&p)),
        other => other,
    };
    let rec = open(&sink, layout, session, spawner)?;
    let keep_all = matches!(sink, ViewSink::File(_));
    let mailbox: Arc<Mailbox<LiveFrame, Note>> = Arc::new(Mailbox::new(keep_all));
    let thread = {
        let mailbox = mailbox.clone();
        std::thread::Builder::new()
            .name(format!("rerun-{layout:?}").to_lowercase())
            .spawn(move || {
                // A live sink in real time is watched for falling behind the session.
                let lag = (realtime && !keep_all).then(|| LagMeter::new(scene.period));
                let streamed = stream(&rec, layout, &scene, &mailbox, keep_all, (tick_times, lag));
                if streamed.is_err() {
                    // Nothing takes from the mailbox any more: it must not keep filling; and
                    // the broken stream is not flushed again on its way out.
                    mailbox.close();
                    std::mem::forget(rec);
                }
                streamed
            })
            .context("cannot start a logging thread")?
    };
    Ok(Output {
        layout,
        mailbox,
        thread,
    })
}

fn run(cli: Cli) -> Result<()> {
    let (started, cpu_at_start) = (std::time::Instant::now(), cpu_seconds());
    let track = cli.common.track()?;
    let car = cli.common.car()?;
    let config = cli.common.study()?;
    let plan = Arc::new(RacePlan::compute(&track, &car));
    // One expert lap, driven at the session's rate: its line is drawn, and the time delta is
    // measured against it.
    let lap = zcoach_core::session::demonstration_laps(&track, &car, plan, 1, config.seed)
        .swap_remove(0)
        .trajectory;
    let expert: Vec<Vec2> = lap
        .x
        .iter()
        .zip(&lap.y)
        .map(|(&x, &y)| Vec2::new(x, y))
        .collect();
    let reference = LapTrace::from_trajectory(&lap, track.length());
    let corners = reference.completed().then(|| {
        let params = FinderParams::default();
        CornerWatch::new(
            CornerMap::find(track.centre(), Some(&reference), &params),
            reference,
            params,
        )
    });
    // With gates: the session's trials and the instructions' words for the driver's labels.
    let gated = if cli.gates {
        let protocol = zcoach_core::protocol::Protocol::new(&config, &cli.common.participant)?;
        let words = match &cli.instructions {
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("cannot read {}", path.display()))?;
                zcoach_core::protocol::briefing::Instructions::parse(&text)
                    .map_err(|e| anyhow::anyhow!("instructions {}: {e}", path.display()))?
            }
            None => zcoach_core::protocol::briefing::Instructions::default(),
        };
        Some((protocol.trial_count(), words))
    } else {
        None
    };
    let scene = Arc::new(Scene {
        corners,
        splits: ExpertSplits::from_lap(&lap),
        track,
        expert,
        period: car.control_period,
        trials: gated.as_ref().map(|(n, _)| *n),
    });
    let mut wanted = Vec::new();
    if let Some(v) = &cli.view {
        wanted.push((Layout::Driver, v.as_str()));
    }
    if let Some(v) = &cli.experimenter_view {
        wanted.push((Layout::Experimenter, v.as_str()));
    }
    if wanted.is_empty() {
        wanted.push((Layout::Driver, "spawn"));
    }
    let mut spawner = spawn::Spawner::new(cli.spawn_port);
    let outputs = wanted
        .into_iter()
        .map(|(layout, view)| {
            start_output(
                layout,
                view,
                cli.resume,
                &cli.common.session,
                scene.clone(),
                (cli.tick_times, cli.poll_ms.is_some()),
                &mut spawner,
            )
        })
        .collect::<Result<Vec<_>>>()?;
    let put = |item: Item<LiveFrame, Note>| {
        for o in &outputs {
            o.mailbox.put(item.clone());
        }
    };
    let bus = Bus::new(&cli.common.session, "viewer")?;
    let states: Subscriber<SimState> = bus.subscriber()?;
    let students: Subscriber<StudentInput> = bus.subscriber()?;
    let agents: Subscriber<AgentCommand> = bus.subscriber()?;
    let applied: Subscriber<AppliedCommand> = bus.subscriber()?;
    let commands: Subscriber<CoachCommand> = bus.subscriber()?;
    let feedback: Subscriber<CoachFeedback> = bus.subscriber()?;
    let coach_events: Subscriber<CoachEvent> = bus.subscriber()?;
    let sim_events: Subscriber<SimEvent> = bus.subscriber()?;
    let system_events: Subscriber<SystemEvent> = bus.subscriber()?;
    let gate_events: Option<Subscriber<GateEvent>> = match gated {
        Some(_) => Some(bus.subscriber()?),
        None => None,
    };
    ready::announce("viewer");
    if cli.resume {
        put(Item::Note(Note::Event(
            0,
            Level::Warn,
            "the viewer was restarted: ticks before its restart are missing".into(),
        )));
    }
    // A tick's state and commands arrive on four topics; a frame goes out with its applied
    // command (the last of them), or alone when a newer state shows it will not come.
    let mut pending: BTreeMap<u64, LiveFrame> = BTreeMap::new();
    let mut last_s = None;
    // The session's trials as the messages tell them (the reading the supervisor's summary
    // and the offline view use): their labels, whether assisted, how they ended.
    let mut trials = TrialLog::default();
    // Lockstep: woken by every sample. Real time (--poll-ms): woken by the clock and the
    // coach's commands only, out of step with the tick's chain state -> input -> SA -> sim,
    // so that the viewer does not take a core from the processes of the tick it shows.
    let every_topic = [
        states.listener(),
        students.listener(),
        agents.listener(),
        applied.listener(),
        commands.listener(),
        feedback.listener(),
        coach_events.listener(),
        sim_events.listener(),
        system_events.listener(),
    ];
    let (listeners, poll) = match cli.poll_ms {
        Some(ms) => (&every_topic[4..5], Some(Duration::from_millis(ms.max(1)))),
        None => (&every_topic[..], None),
    };
    run_event_loop(listeners, poll, Duration::from_millis(50), |_| {
        let mut finished = false;
        commands.drain(|c| {
            finished |= c.finished == 1;
            trials.command(&c);
            if let (0, Some(t)) = (c.finished, trials.trials.get(&c.trial)) {
                // A person at the wheel reads plain words: which trial, how the car helps.
                let label = match (&gated, zcoach_runtime::convert::mode_of(&c)) {
                    (Some((n, words)), Some(mode)) => {
                        format!("trial {} of {n} · {}", c.trial + 1, words.assistance(mode))
                    }
                    _ => trials.label(c.trial),
                };
                let line = cli.expert_line == ExpertLine::Always || t.assisted();
                put(Item::Note(Note::Trial(c, label, line)));
                let line = events::trial_start(&trials, c.trial);
                put(Item::Note(Note::Event(c.tick, Level::Info, line)));
            }
        })?;
        states.drain(|s| {
            last_s = Some(s.s);
            pending.insert(
                s.tick,
                LiveFrame {
                    state: s,
                    student: None,
                    agent: None,
                    applied: None,
                },
            );
        })?;
        students.drain(|u| {
            if let Some(f) = pending.get_mut(&u.tick) {
                f.student = Some(u);
            }
        })?;
        agents.drain(|u| {
            if let Some(f) = pending.get_mut(&u.tick) {
                f.agent = Some(u);
            }
        })?;
        applied.drain(|u| {
            if let Some(f) = pending.get_mut(&u.tick) {
                f.applied = Some(u);
            }
        })?;
        feedback.drain(|f| put(Item::Note(Note::Said(f.tick, text::unpack(&f.text)))))?;
        // The sim's trial-over comes before the coach's trial end: drained first, so that
        // the end's line has its reason.
        sim_events.drain(|e| {
            trials.sim_event(&e);
            if let Some((level, line)) = events::sim_event(&e, last_s) {
                put(Item::Note(Note::Event(e.tick, level, line)));
            }
        })?;
        coach_events.drain(|e| {
            trials.event(&e);
            if CoachEventKind::from_code(e.kind) == Some(CoachEventKind::ZpdScores) {
                let z = [e.zpd_steer, e.zpd_throttle, e.zpd_brake];
                put(Item::Note(Note::Zpd(e.tick, z)));
            }
            // A trial's start is told by its command, which may come after this event.
            if CoachEventKind::from_code(e.kind) != Some(CoachEventKind::TrialStart) {
                let (level, line) = events::coach_event(&e, &trials);
                put(Item::Note(Note::Event(e.tick, level, line)));
            }
        })?;
        system_events.drain(|e| {
            let (level, line) = events::system_event(&e);
            put(Item::Note(Note::Event(e.tick, level, line)));
        })?;
        if let Some(g) = &gate_events {
            g.drain(|e| put(Item::Note(Note::Gate(Box::new(e)))))?;
        }
        // Ticks come in order: every pending frame but the newest is complete, and the
        // newest once its applied command is in (or the session is over).
        let newest = pending.keys().next_back().copied().unwrap_or(0);
        while let Some(entry) = pending.first_entry() {
            if *entry.key() < newest || entry.get().applied.is_some() || finished {
                put(Item::Frame(entry.remove()));
            } else {
                break;
            }
        }
        Ok(if finished { Flow::Stop } else { Flow::Continue })
    })?;
    put(Item::End);
    let mut views = Vec::new();
    let mut failed = Vec::new();
    for o in outputs {
        let streamed = o
            .thread
            .join()
            .map_err(|_| anyhow::anyhow!("the logging thread panicked"))
            .and_then(|r| r);
        let (sent, logged) = match streamed {
            Ok(r) => r,
            Err(e) => {
                zcoach_runtime::elog!(
                    "zcoach-viewer: the {:?} view failed: {e:#}; {} messages after it were not sent",
                    o.layout,
                    o.mailbox.dropped()
                );
                failed.push(format!("{:?}", o.layout));
                (0, Vec::new())
            }
        };
        zcoach_runtime::elog!(
            "zcoach-viewer: {:?} view: {sent} frames sent, {} skipped (the viewer fell behind)",
            o.layout,
            o.mailbox.skipped()
        );
        views.push(ViewStats {
            layout: format!("{:?}", o.layout).to_lowercase(),
            frames_sent: sent,
            frames_skipped: o.mailbox.skipped(),
            logged_ns: logged,
        });
    }
    if let Some(path) = &cli.stats {
        let stats = Stats {
            views,
            cpu_s: cpu_seconds() - cpu_at_start,
            wall_s: started.elapsed().as_secs_f64(),
        };
        std::fs::write(path, serde_json::to_string_pretty(&stats)?)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    if !failed.is_empty() {
        bail!("the {} view failed (see above)", failed.join(" and "));
    }
    Ok(())
}

/// How much lower than the loop's processes the viewer is scheduled (nice levels); a rerun
/// viewer it spawns (`--view spawn`) inherits it.
const NICE: i32 = 10;

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Before any thread starts, so that every thread of the viewer inherits it.
    if let Err(e) = zcoach_runtime::priority::lower_priority(NICE) {
        zcoach_runtime::elog!(
            "zcoach-viewer: cannot lower its priority ({e}); it runs at the loop's"
        );
    }
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            zcoach_runtime::elog!("zcoach-viewer: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
