//! zcoach-viewer: the session as it runs, in rerun. Subscribes to `sim/state`, the three
//! commands of each tick, the coach's commands and words; publishes nothing. One thread drains
//! the bus (it never waits on rerun, see `mailbox`), another logs to the sink: a viewer it
//! spawns (`spawn`, the `rerun` binary on the PATH), one it connects to (`rerun+http://...`),
//! or an `.rrd` file (every frame kept; a live viewer gets only the newest frame when it falls
//! behind, and the skipped ones are counted). Ends with the session (the coach's last command)
//! or on SIGTERM, after flushing the sink.

mod mailbox;

use anyhow::{Context, Result, bail};
use clap::Parser;
use core::time::Duration;
use mailbox::{Item, Mailbox};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use zcoach_core::expert::splits::ExpertSplits;
use zcoach_core::expert::{RacePlan, demonstrations};
use zcoach_core::geom::Vec2;
use zcoach_rerun::live::{LiveFrame, LiveView};
use zcoach_runtime::{Bus, CommonArgs, Flow, Subscriber, ready, run_event_loop};
use zcoach_schemas::codes::ModeCode;
use zcoach_schemas::{
    AgentCommand, AppliedCommand, CoachCommand, CoachFeedback, SimState, StudentInput, text,
};

#[derive(Parser, Debug)]
#[command(name = "zcoach-viewer", about = "Z-COACH live viewer process (rerun)")]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
    /// Where the view goes: `spawn`, a `rerun+http://HOST:PORT/proxy` URL, or FILE.rrd.
    #[arg(long, default_value = "spawn")]
    view: String,
    /// Successor of a viewer that died (the supervisor's restart): says so in the log; the
    /// topics' history gives it the last ticks.
    #[arg(long)]
    resume: bool,
}

/// The sink a `--view` names.
enum Sink {
    Spawn,
    Connect(String),
    File(PathBuf),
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

fn sink(view: &str) -> Result<Sink> {
    if view == "spawn" {
        Ok(Sink::Spawn)
    } else if view.starts_with("rerun+http://") || view.starts_with("rerun+https://") {
        Ok(Sink::Connect(view.to_string()))
    } else if view.ends_with(".rrd") {
        Ok(Sink::File(PathBuf::from(view)))
    } else {
        bail!("--view {view:?}: give spawn, a rerun+http:// URL or a FILE.rrd")
    }
}

fn open(sink: &Sink, session: &str) -> Result<rerun::RecordingStream> {
    let builder = rerun::RecordingStreamBuilder::new("zcoach-live")
        .recording_id(format!("zcoach-live:{session}"));
    Ok(match sink {
        Sink::Spawn => builder.spawn().context(
            "cannot start the rerun viewer (is `rerun` on the PATH? pip install rerun-sdk)",
        )?,
        Sink::Connect(url) => builder
            .connect_grpc_opts(url.clone())
            .with_context(|| format!("cannot connect to {url}"))?,
        Sink::File(path) => {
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

/// A line of the coach's log at a tick; `Some(assisted)` when it starts a trial.
type Text = (u64, Option<bool>, String);

/// How long a live viewer is given to take the last frames at the end.
const FLUSH_TIMEOUT: Duration = Duration::from_secs(3);

fn run(cli: Cli) -> Result<()> {
    let sink = match sink(&cli.view)? {
        Sink::File(p) if cli.resume && p.exists() => Sink::File(successor_file(&p)),
        other => other,
    };
    let track = cli.common.track()?;
    let car = cli.common.car()?;
    let config = cli.common.study()?;
    let period = car.control_period;
    let plan = Arc::new(RacePlan::compute(&track, &car));
    // One expert lap, driven at the session's rate: its line is drawn, and the time delta is
    // measured against it.
    let lap = demonstrations::record(&track, &car, plan, 1, config.seed)
        .swap_remove(0)
        .trajectory;
    let expert: Vec<Vec2> = lap
        .x
        .iter()
        .zip(&lap.y)
        .map(|(&x, &y)| Vec2::new(x, y))
        .collect();
    let splits = ExpertSplits::from_lap(&lap);
    let rec = open(&sink, &cli.common.session)?;
    let keep_all = matches!(sink, Sink::File(_));
    let mailbox: Arc<Mailbox<LiveFrame, Text>> = Arc::new(Mailbox::new(keep_all));
    let logger = {
        let mailbox = mailbox.clone();
        std::thread::Builder::new()
            .name("rerun".into())
            .spawn(move || -> Result<u64> {
                let view = LiveView::start(&rec, &track, &expert, splits, period)?;
                let mut sent = 0u64;
                loop {
                    match mailbox.take() {
                        Item::Frame(f) => {
                            view.frame(&f)?;
                            sent += 1;
                        }
                        Item::Text((tick, Some(assisted), t)) => view.trial(tick, assisted, &t)?,
                        Item::Text((tick, None, t)) => view.text(tick, &t)?,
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
                    zcoach_runtime::elog!(
                        "zcoach-viewer: the viewer did not take every frame: {e}"
                    );
                    // Dropping the stream would flush again, without a time limit: the
                    // process is ending, so its memory goes with it.
                    std::mem::forget(rec);
                }
                Ok(sent)
            })
            .context("cannot start the logging thread")?
    };
    let bus = Bus::new(&cli.common.session, "viewer")?;
    let states: Subscriber<SimState> = bus.subscriber()?;
    let students: Subscriber<StudentInput> = bus.subscriber()?;
    let agents: Subscriber<AgentCommand> = bus.subscriber()?;
    let applied: Subscriber<AppliedCommand> = bus.subscriber()?;
    let commands: Subscriber<CoachCommand> = bus.subscriber()?;
    let feedback: Subscriber<CoachFeedback> = bus.subscriber()?;
    ready::announce("viewer");
    if cli.resume {
        mailbox.put(Item::Text((
            0,
            None,
            "the viewer was restarted: ticks before its restart are missing".into(),
        )));
    }
    // A tick's state and commands arrive on four topics; a frame goes out with its applied
    // command (the last of them), or alone when a newer state shows it will not come.
    let mut pending: BTreeMap<u64, LiveFrame> = BTreeMap::new();
    run_event_loop(
        &[
            states.listener(),
            students.listener(),
            agents.listener(),
            applied.listener(),
            commands.listener(),
            feedback.listener(),
        ],
        None,
        Duration::from_millis(50),
        |_| {
            let mut finished = false;
            commands.drain(|c| {
                finished |= c.finished == 1;
                if c.finished == 0 {
                    let mode = ModeCode::from_code(c.mode).map_or("unknown", |m| m.name());
                    let assisted =
                        c.alpha_steer > 0.0 || c.alpha_throttle > 0.0 || c.alpha_brake > 0.0;
                    mailbox.put(Item::Text((
                        c.tick,
                        Some(assisted),
                        format!("trial {} (stage {}): {mode}", c.trial + 1, c.stage),
                    )));
                }
            })?;
            states.drain(|s| {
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
            feedback.drain(|f| mailbox.put(Item::Text((f.tick, None, text::unpack(&f.text)))))?;
            // Ticks come in order: every pending frame but the newest is complete, and the
            // newest once its applied command is in (or the session is over).
            let newest = pending.keys().next_back().copied().unwrap_or(0);
            while let Some(entry) = pending.first_entry() {
                if *entry.key() < newest || entry.get().applied.is_some() || finished {
                    mailbox.put(Item::Frame(entry.remove()));
                } else {
                    break;
                }
            }
            Ok(if finished { Flow::Stop } else { Flow::Continue })
        },
    )?;
    mailbox.put(Item::End);
    let sent = logger
        .join()
        .map_err(|_| anyhow::anyhow!("the logging thread panicked"))??;
    zcoach_runtime::elog!(
        "zcoach-viewer: {sent} frames sent, {} skipped (the viewer fell behind)",
        mailbox.skipped()
    );
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            zcoach_runtime::elog!("zcoach-viewer: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
