//! zcoach-sim: owns the clock. Publishes `sim/state` for tick k, waits for `sa/applied` of
//! tick k (lockstep) or for the next period (real time, holding a late command), steps core's
//! `Sim`, and reports lap, lane-invasion, off-track, reset and trial-over events. Trials start
//! on the coach's command and end by core's `TrialClock`.

use anyhow::Result;
use clap::Parser;
use core::time::Duration;
use std::collections::VecDeque;
use std::process::ExitCode;
use std::time::Instant;
use zcoach_core::control::Controls;
use zcoach_core::protocol::{StudyConfig, TickOutcome, TrialClock};
use zcoach_core::session::START_S;
use zcoach_core::sim::Sim;
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;
use zcoach_runtime::convert::{applied_controls, end_reason_code, put_vehicle_state};
use zcoach_runtime::timing::{LatencySummary, TickTime, monotonic_ns};
use zcoach_runtime::{Bus, CommonArgs, Flow, Publisher, Subscriber, Wake, ready, run_event_loop};
use zcoach_schemas::codes::{
    EndReason as WireReason, GateKind, ProcessCode, SimEventKind, SystemEventKind,
};
use zcoach_schemas::{AppliedCommand, CoachCommand, GateEvent, SimEvent, SimState, SystemEvent};

#[derive(Parser, Debug)]
#[command(name = "zcoach-sim", about = "Z-COACH simulator process")]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
    /// Tick at a fixed rate instead of lockstep; a late command is held and counted.
    #[arg(long)]
    realtime: bool,
    /// Write loop timing (per-tick state -> command latency, wall time per trial) as JSON here.
    #[arg(long)]
    stats: Option<std::path::PathBuf>,
    /// Add each state's publish time on the monotonic clock to the stats (for the viewer's
    /// lag in `zcoach-bench live`).
    #[arg(long, requires = "stats")]
    tick_times: bool,
    /// Put a car off the track back on it after this many seconds, where the study file does
    /// not say (the supervisor's choice when a person drives).
    #[arg(long)]
    recover_off_track: Option<f64>,
    /// A session with gates: the coach's pause holds the clock until its resume, and its
    /// redo ends the trial under way (`coach/gate`).
    #[arg(long)]
    gates: bool,
}

/// Wall time of one trial.
#[derive(serde::Serialize)]
struct TrialTiming {
    trial: u32,
    ticks: u64,
    wall_s: f64,
}

/// What `--stats` writes.
#[derive(serde::Serialize)]
struct Stats {
    clock: &'static str,
    /// Seconds of simulated time per tick: a tick number times this is the session's time.
    control_period_s: f64,
    ticks: u64,
    late_commands: u64,
    /// Real time: times the loop could not run for more than two periods, and the longest.
    stalls: u64,
    longest_stall_ms: f64,
    /// From publishing `sim/state` of a tick to receiving `sa/applied` for it: the three hops
    /// state -> input -> SA -> sim, with the student model, agent and blend in between.
    loop_latency: Option<LatencySummary>,
    /// Real time: how far each tick fell from one period after the one before (|interval -
    /// period|), over the ticks of a trial.
    tick_jitter: Option<LatencySummary>,
    trials: Vec<TrialTiming>,
    /// With --tick-times: `[tick, ns]` of each `sim/state` publish (monotonic clock), and
    /// every loop latency and tick jitter sample (ns), for pooling over repeated runs.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    state_published_ns: Vec<TickTime>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    latency_samples_ns: Vec<u64>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    jitter_samples_ns: Vec<u64>,
}

/// The trial being driven.
struct Running<'t> {
    command: CoachCommand,
    sim: Sim<'t>,
    clock: TrialClock,
    run: u32,
    /// The tick whose command is awaited.
    awaiting: u64,
    off_track: bool,
    /// The last command applied, held when the next one is late (real time).
    held: AppliedCommand,
}

struct SimProcess<'t> {
    track: &'t Track,
    /// Seconds off the track before the car is put back (`None`: never).
    recovery: Option<f64>,
    car: VehicleParams,
    config: StudyConfig,
    states: Publisher<SimState>,
    events: Publisher<SimEvent>,
    /// The next tick to publish.
    tick: u64,
    next_trial: u32,
    commands: VecDeque<CoachCommand>,
    running: Option<Running<'t>>,
    late: u64,
    stalls: u64,
    longest_stall_ms: f64,
    /// The next state is reached with a held command.
    holding: bool,
    /// When the awaited state was published.
    published_at: Instant,
    latencies_ns: Vec<u64>,
    jitter_ns: Vec<u64>,
    /// `Some` with --tick-times.
    publish_times: Option<Vec<TickTime>>,
    trial_started: Instant,
    trial_first_tick: u64,
    trials: Vec<TrialTiming>,
}

impl<'t> SimProcess<'t> {
    fn event(
        &mut self,
        tick: u64,
        trial: u32,
        run: u32,
        kind: SimEventKind,
        reason: WireReason,
        value: f64,
    ) -> Result<()> {
        self.events.send(&SimEvent {
            tick,
            value,
            trial,
            run,
            kind: kind.code(),
            reason: reason.code(),
            reserved: [0; 6],
        })
    }

    /// Publishes the state of the running trial at `self.tick`, with its events.
    fn publish_state(&mut self) -> Result<()> {
        let tick = self.tick;
        let r = self.running.as_mut().expect("a running trial");
        let ev = r.sim.events();
        let (s, d) = r.sim.track_position();
        let laps = r.sim.laps();
        let mut m: SimState = bytemuck::Zeroable::zeroed();
        m.tick = tick;
        m.run_tick = r.sim.tick();
        put_vehicle_state(&mut m, r.sim.state());
        m.s = s;
        m.d = d;
        m.progress = r.sim.progress();
        m.off_track = ev.off_track;
        m.lap_time = ev.lap_completed.unwrap_or(0.0);
        m.trial = r.command.trial;
        m.run = r.run;
        m.lane_invasions = laps.invasions();
        m.laps = laps.laps();
        m.stage = r.command.stage;
        m.lane_invasion = ev.lane_invasion as u8;
        m.lap_completed = ev.lap_completed.is_some() as u8;
        m.held = std::mem::take(&mut self.holding) as u8;
        let was_off = r.off_track;
        r.off_track = ev.off_track > 0.0;
        let now_off = r.off_track;
        r.awaiting = tick;
        let (trial, run) = (m.trial, m.run);
        self.published_at = Instant::now();
        if let Some(times) = &mut self.publish_times {
            times.push([m.tick, monotonic_ns()]);
        }
        self.states.send(&m)?;
        if ev.lane_invasion {
            self.event(
                tick,
                trial,
                run,
                SimEventKind::LaneInvasion,
                WireReason::None,
                0.0,
            )?;
        }
        if let Some(off_for) = ev.recovered {
            self.event(
                tick,
                trial,
                run,
                SimEventKind::Recovered,
                WireReason::None,
                off_for,
            )?;
        }
        if now_off && !was_off {
            self.event(
                tick,
                trial,
                run,
                SimEventKind::OffTrackStart,
                WireReason::None,
                ev.off_track,
            )?;
        }
        if was_off && !now_off {
            self.event(
                tick,
                trial,
                run,
                SimEventKind::OffTrackEnd,
                WireReason::None,
                0.0,
            )?;
        }
        if let Some(t) = ev.lap_completed {
            self.event(
                tick,
                trial,
                run,
                SimEventKind::Lap,
                WireReason::LapComplete,
                t,
            )?;
        }
        Ok(())
    }

    /// Starts the next trial if its command is here. Returns false when the session is over.
    fn maybe_start(&mut self) -> Result<bool> {
        while let Some(cmd) = self.commands.pop_front() {
            if cmd.finished == 1 {
                return Ok(false);
            }
            if cmd.trial != self.next_trial {
                continue; // a repeat from history, or one already run
            }
            self.running = Some(Running {
                command: cmd,
                sim: Sim::new(self.track, self.car.clone(), START_S).with_recovery(self.recovery),
                clock: TrialClock::new(
                    cmd.time_limit,
                    cmd.practice == 1,
                    self.config.stuck_time,
                    self.config.reset_off_track,
                )
                .with_period(self.car.control_period),
                run: 0,
                awaiting: self.tick,
                off_track: false,
                held: bytemuck::Zeroable::zeroed(),
            });
            self.trial_started = Instant::now();
            self.trial_first_tick = self.tick;
            self.publish_state()?;
            break;
        }
        Ok(true)
    }

    /// The experimenter's redo of `trial`: if it is the one running, it ends now (its last
    /// state is the one published) with a trial-over of reason `redone`, and the coach
    /// announces it again under the same number. Returns whether it ended.
    fn redo(&mut self, trial: u32) -> Result<bool> {
        let Some(r) = self.running.as_ref().filter(|r| r.command.trial == trial) else {
            return Ok(false);
        };
        let (run, time, last) = (r.run, r.sim.time(), self.tick);
        self.running = None;
        self.tick += 1;
        self.event(
            last,
            trial,
            run,
            SimEventKind::TrialOver,
            WireReason::Redone,
            time,
        )?;
        Ok(true)
    }

    /// Applies the command for the awaited tick (or, `late`, the held one) and moves on.
    fn advance(&mut self, applied: AppliedCommand, late: bool) -> Result<()> {
        let r = self.running.as_mut().expect("a running trial");
        r.held = applied;
        let ev = r.sim.events();
        let speed = r.sim.state().speed();
        let outcome = r.clock.after_tick(&ev, speed, applied.reset_request == 1);
        let (trial, run, last) = (r.command.trial, r.run, self.tick);
        self.tick += 1;
        match outcome {
            TickOutcome::Continue => {
                if late {
                    self.late += 1;
                    self.holding = true;
                }
                let c: Controls = applied_controls(&applied);
                r.sim.step(c);
                self.publish_state()
            }
            TickOutcome::Reset(reason) => {
                r.sim =
                    Sim::new(self.track, self.car.clone(), START_S).with_recovery(self.recovery);
                r.run += 1;
                r.off_track = false;
                let run = r.run;
                self.event(
                    self.tick,
                    trial,
                    run,
                    SimEventKind::Reset,
                    end_reason_code(reason),
                    0.0,
                )?;
                self.publish_state()
            }
            TickOutcome::Over(reason) => {
                let time = r.sim.time();
                self.running = None;
                self.trials.push(TrialTiming {
                    trial,
                    ticks: self.tick - self.trial_first_tick,
                    wall_s: self.trial_started.elapsed().as_secs_f64(),
                });
                self.next_trial += 1;
                self.event(
                    last,
                    trial,
                    run,
                    SimEventKind::TrialOver,
                    end_reason_code(reason),
                    time,
                )
            }
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    let car = cli.common.car()?;
    let config = cli.common.study()?;
    let track = cli.common.track()?;
    let bus = Bus::new(&cli.common.session, "sim")?;
    let applied_sub: Subscriber<AppliedCommand> = bus.subscriber()?;
    let command_sub: Subscriber<CoachCommand> = bus.subscriber()?;
    let recovery = config.recover_off_track.or(cli.recover_off_track);
    if let Some(after) = recovery.filter(|a| !(a.is_finite() && *a > 0.0)) {
        anyhow::bail!("--recover-off-track {after}: give a positive number of seconds");
    }
    let mut p = SimProcess {
        track: &track,
        recovery,
        car,
        config,
        states: bus.publisher()?,
        events: bus.publisher()?,
        tick: 0,
        next_trial: 0,
        commands: VecDeque::new(),
        running: None,
        late: 0,
        stalls: 0,
        longest_stall_ms: 0.0,
        holding: false,
        published_at: Instant::now(),
        latencies_ns: Vec::with_capacity(1 << 16),
        jitter_ns: Vec::with_capacity(1 << 16),
        publish_times: cli.tick_times.then(|| Vec::with_capacity(1 << 16)),
        trial_started: Instant::now(),
        trial_first_tick: 0,
        trials: Vec::new(),
    };
    ready::announce("sim");
    let interval = cli
        .realtime
        .then(|| Duration::from_secs_f64(1.0 / cli.common.rate));
    let listeners = [applied_sub.listener(), command_sub.listener()];
    let mut pending: Option<AppliedCommand> = None;
    // Real time: the loop may be held by a process it must not lose messages to (a logger
    // whose buffer is full blocks the publishers: the recording stays whole). Such a stall is
    // recorded, so that a trial a person drove through a frozen car can be told apart.
    let mut system: Publisher<SystemEvent> = bus.publisher()?;
    let mut last_interval: Option<Instant> = None;
    // With gates: the experimenter's pause holds the clock (no tick runs) until the resume;
    // a redo ends the trial under way at once.
    let gate_sub: Option<Subscriber<GateEvent>> = if cli.gates {
        Some(bus.subscriber()?)
    } else {
        None
    };
    let mut paused = false;
    let end = run_event_loop(&listeners, interval, Duration::from_millis(50), |wake| {
        command_sub.drain(|c| p.commands.push_back(c))?;
        if let Some(g) = &gate_sub {
            let mut redo = None;
            g.drain(|e| match GateKind::from_code(e.kind) {
                Some(GateKind::Paused) => paused = true,
                Some(GateKind::Resumed) => paused = false,
                Some(GateKind::Redone) => redo = Some(e.trial),
                _ => {}
            })?;
            if let Some(trial) = redo
                && p.redo(trial)?
            {
                paused = false;
                // The command awaited for the attempt's last tick is not the redo's.
                pending = None;
            }
        }
        if wake == Wake::Idle {
            p.states.update_connections()?;
            p.events.update_connections()?;
            system.update_connections()?;
        }
        if p.running.is_none() {
            // Between trials the clock waits for the coach: no stall to measure.
            last_interval = None;
            if !p.maybe_start()? {
                return Ok(Flow::Stop);
            }
            return Ok(Flow::Continue);
        }
        let awaiting = p.running.as_ref().map(|r| r.awaiting).unwrap_or(u64::MAX);
        let published_at = p.published_at;
        applied_sub.drain(|a| {
            if a.tick == awaiting && pending.is_none() {
                pending = Some(a);
                p.latencies_ns
                    .push(published_at.elapsed().as_nanos() as u64);
            }
        })?;
        if paused {
            // Held: the awaited command waits, and the pause is no stall.
            last_interval = None;
        } else if cli.realtime {
            if wake == Wake::Interval {
                let now = Instant::now();
                if let (Some(before), Some(period)) = (last_interval, interval) {
                    let gap = now.duration_since(before);
                    p.jitter_ns.push(gap.abs_diff(period).as_nanos() as u64);
                    if gap > 2 * period {
                        let ms = gap.as_secs_f64() * 1e3;
                        p.stalls += 1;
                        p.longest_stall_ms = p.longest_stall_ms.max(ms);
                        zcoach_runtime::elog!(
                            "zcoach-sim: the loop stalled {ms:.0} ms before tick {}",
                            p.tick
                        );
                        system.send(&SystemEvent {
                            tick: p.tick,
                            value: ms.round() as i64,
                            restarts: 0,
                            kind: SystemEventKind::LoopStall.code(),
                            process: ProcessCode::Sim.code(),
                            topic: 0,
                            reserved: [0; 9],
                        })?;
                    }
                }
                last_interval = Some(now);
                let (a, late) = match pending.take() {
                    Some(a) => (a, false),
                    None => {
                        let mut held = p.running.as_ref().expect("running").held;
                        held.reset_request = 0;
                        (held, true)
                    }
                };
                p.advance(a, late)?;
            }
        } else if let Some(a) = pending.take() {
            p.advance(a, false)?;
        }
        if p.running.is_none() && !p.maybe_start()? {
            return Ok(Flow::Stop);
        }
        Ok(Flow::Continue)
    })?;
    zcoach_runtime::elog!(
        "zcoach-sim: {} ticks, {} late commands held, ended by {:?}",
        p.tick,
        p.late,
        end
    );
    if let Some(path) = &cli.stats {
        let samples = |v: &Vec<u64>| {
            if cli.tick_times {
                v.clone()
            } else {
                Vec::new()
            }
        };
        let (latency_samples_ns, jitter_samples_ns) =
            (samples(&p.latencies_ns), samples(&p.jitter_ns));
        let stats = Stats {
            latency_samples_ns,
            jitter_samples_ns,
            clock: if cli.realtime { "realtime" } else { "lockstep" },
            control_period_s: p.car.control_period,
            ticks: p.tick,
            late_commands: p.late,
            stalls: p.stalls,
            longest_stall_ms: p.longest_stall_ms,
            loop_latency: LatencySummary::of(&mut p.latencies_ns),
            tick_jitter: LatencySummary::of(&mut p.jitter_ns),
            trials: std::mem::take(&mut p.trials),
            state_published_ns: p.publish_times.take().unwrap_or_default(),
        };
        std::fs::write(path, serde_json::to_string_pretty(&stats)?)
            .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            zcoach_runtime::elog!("zcoach-sim: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
