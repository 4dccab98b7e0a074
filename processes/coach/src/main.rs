//! zcoach-coach: runs the study protocol. Publishes the command of each trial, waits for the
//! sim's trial-over event, reports trial results, and before coached practice chooses the
//! SkillSA skill from stages 1-3 by the study's score (`zcoach_core::protocol::SkillRanker`:
//! eq. 3 by channel, or the paper's). Ends the session with a `finished` command. The virtual
//! coach watches every tick and publishes what it says on `coach/feedback` (`voice`).
//!
//! The coach reads no truth: it decides from trajectories and commands. In an oracle or random
//! study (`coach = "oracle" | "random"`) the experimenter's side (`zcoach up`, from core's
//! headless session) prescribes the skill with `--prescribed-skill`, and the coach practises
//! it, keeping its own ranking beside it.

mod gate;
mod pairs;
mod tally;
mod voice;

use anyhow::{Context, Result};
use clap::Parser;
use core::time::Duration;
use std::collections::BTreeMap;
use std::collections::VecDeque;
use std::process::ExitCode;
use zcoach_core::control::Channel;
use zcoach_core::protocol::briefing::Instructions;
use zcoach_core::protocol::channel_score::TrialTicks;
use zcoach_core::protocol::{Chooser, Protocol, SkillChoice, SkillRanker, StageTicks, TrialPlan};
use zcoach_core::session::skill_ranker;
use zcoach_runtime::convert::{channel_code, coach_tick, condition_code, mode_code};
use zcoach_runtime::{Bus, CommonArgs, Flow, Publisher, Subscriber, Wake, ready, run_event_loop};
use zcoach_schemas::coach::FEEDBACK_TEXT_LEN;
use zcoach_schemas::codes::{
    ByCode, CoachEventKind, ConditionCode, ControlKind, EndReason, GateKind, NO_CHANNEL,
    SimEventKind,
};
use zcoach_schemas::{
    AgentCommand, CoachCommand, CoachEvent, ControlRequest, GateEvent, SimEvent, SimState,
    StudentInput,
};

#[derive(Parser, Debug)]
#[command(
    name = "zcoach-coach",
    about = "Z-COACH coach process (study protocol)"
)]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
    /// CompILE skills file (JSON) to rank the SkillSA skill by zpd (eq. 3); without it the
    /// embedded circuit's shipped file, and on other tracks the fallback ranking.
    #[arg(long)]
    skills: Option<std::path::PathBuf>,
    /// The SkillSA skill the study prescribes (an oracle or random study: `zcoach up` works it
    /// out); the coach's own ranking is still published beside it.
    #[arg(long, value_parser = ["steer", "throttle", "brake"])]
    prescribed_skill: Option<String>,
    /// A person drives in real time: each trial waits at a gate (briefing, start, countdown)
    /// and its result is said after it (`coach/gate`; starts on `session/control`).
    #[arg(long)]
    gates: bool,
    /// The instructions file (TOML) the gates' words come from; the shipped English one
    /// (config/instructions/en.toml) without it.
    #[arg(long, requires = "gates")]
    instructions: Option<std::path::PathBuf>,
    /// The channel score's reference cohort from a lab's own participants (a norms file of
    /// `zcoach study norms`), instead of the simulated novices.
    #[arg(long)]
    norms: Option<std::path::PathBuf>,
}

/// The gates of a session with a person at the wheel.
struct Gated {
    gate: gate::Gate,
    /// The announced trial's command, sent when its gate opens.
    pending: Option<CoachCommand>,
    requests: Subscriber<ControlRequest>,
    events: Publisher<GateEvent>,
}

impl Gated {
    fn say(&mut self, tick: u64, plan: Option<&TrialPlan>, said: gate::Said) -> Result<()> {
        let mut e: GateEvent = bytemuck::Zeroable::zeroed();
        e.tick = tick;
        e.wait_s = said.wait_s;
        e.kind = said.kind.code();
        e.by = said.by.code();
        e.count = said.count;
        if let Some(p) = plan {
            e.trial = p.trial;
            e.stage = p.stage.number();
        }
        if said.text.len() > zcoach_schemas::session::GATE_TEXT_LEN {
            zcoach_runtime::elog!(
                "zcoach-coach: a {} of {} bytes is cut to {} in the recording: shorten the \
                 instructions file's sentences",
                said.kind.name(),
                said.text.len(),
                zcoach_schemas::session::GATE_TEXT_LEN
            );
        }
        e.text = zcoach_schemas::text::pack_lossy(&said.text);
        self.events.send(&e)
    }
}

struct Coach {
    protocol: Protocol,
    participant: [u8; 16],
    condition: ConditionCode,
    commands: Publisher<CoachCommand>,
    events: Publisher<CoachEvent>,
    ranker: SkillRanker,
    /// Stage 1-3 ticks by trial, for the choice.
    seen: BTreeMap<u32, TrialTicks>,
    skill: Option<SkillChoice>,
    current: Option<TrialPlan>,
    /// The running trial's states, for what its end reports.
    tally: tally::TrialTally,
    lap_time: f64,
    /// The skill the study prescribes, instead of the coach's own choice.
    prescribed: Option<Channel>,
    /// With a person at the wheel in real time: the gates.
    gated: Option<Gated>,
}

impl Coach {
    fn event(
        &mut self,
        tick: u64,
        kind: CoachEventKind,
        f: impl FnOnce(&mut CoachEvent),
    ) -> Result<()> {
        let mut e: CoachEvent = bytemuck::Zeroable::zeroed();
        e.tick = tick;
        e.kind = kind.code();
        e.skill = NO_CHANNEL;
        if let Some(p) = &self.current {
            e.trial = p.trial;
            e.stage = p.stage.number();
        }
        f(&mut e);
        self.events.send(&e)
    }

    /// Publishes trial `trial` starting at `tick`, or the end of the session.
    fn start(&mut self, trial: u32, tick: u64) -> Result<bool> {
        if self.protocol.needs_skill(trial) && self.skill.is_none() {
            let own = self.ranker.choose(&StageTicks::of(
                &self.protocol,
                self.seen.iter().map(|(trial, ticks)| (*trial, ticks)),
            ));
            let choice = match self.prescribed {
                Some(skill) => SkillChoice { skill, ..own },
                None => own,
            };
            let from_skills = self.ranker.uses_eq3() as u8;
            self.skill = Some(choice);
            let code = channel_code(choice.skill);
            self.event(tick, CoachEventKind::ZpdScores, |e| {
                e.zpd_steer = choice.scores[0];
                e.zpd_throttle = choice.scores[1];
                e.zpd_brake = choice.scores[2];
                e.from_skills = from_skills;
                e.skill = code;
            })?;
            self.event(tick, CoachEventKind::SkillChosen, |e| e.skill = code)?;
        }
        let Some(plan) = self.protocol.trial(trial, self.skill.map(|s| s.skill)) else {
            self.event(tick, CoachEventKind::SessionEnd, |_| {})?;
            let mut c: CoachCommand = bytemuck::Zeroable::zeroed();
            c.tick = tick;
            c.trial = trial;
            c.finished = 1;
            c.skill = NO_CHANNEL;
            c.condition = self.condition.code();
            c.participant = self.participant;
            self.commands.send(&c)?;
            return Ok(false);
        };
        let alphas = plan.mode.alphas();
        let (mode, skill) = mode_code(plan.mode);
        let command = CoachCommand {
            tick,
            time_limit: plan.time_limit,
            alpha_steer: alphas.steer,
            alpha_throttle: alphas.throttle,
            alpha_brake: alphas.brake,
            trial,
            stage_trial: plan.stage_trial,
            stage: plan.stage.number(),
            mode: mode.code(),
            skill,
            condition: self.condition.code(),
            practice: plan.practice as u8,
            finished: 0,
            reserved: [0; 2],
            participant: self.participant,
        };
        self.current = Some(plan);
        self.lap_time = 0.0;
        self.tally = tally::TrialTally::default();
        if let Some(g) = self.gated.as_mut() {
            let said = g.gate.announce(&plan, std::time::Instant::now());
            g.pending = Some(command);
            g.say(tick, Some(&plan), said)?;
            return Ok(true);
        }
        self.go(command)
    }

    /// Sends a trial's command: the trial starts.
    fn go(&mut self, command: CoachCommand) -> Result<bool> {
        self.commands.send(&command)?;
        self.event(command.tick, CoachEventKind::TrialStart, |e| {
            e.skill = command.skill
        })?;
        Ok(true)
    }

    /// The gates' requests and clock: a start begins the countdown, the go sends the command.
    fn run_gates(&mut self) -> Result<()> {
        let Some(g) = self.gated.as_mut() else {
            return Ok(());
        };
        let now = std::time::Instant::now();
        let mut requests = Vec::new();
        g.requests.drain(|r| requests.push(r))?;
        let plan = self.current;
        // The announced trial's first tick; a pause or a note during a trial: the newest.
        let tick = g.pending.map_or(self.tally.last_tick(), |c| c.tick);
        for r in requests {
            let (Some(kind), Some(by)) = (ControlKind::from_code(r.kind), ByCode::from_code(r.by))
            else {
                zcoach_runtime::elog!("zcoach-coach: a request of unknown kind {} ignored", r.kind);
                continue;
            };
            let text = zcoach_schemas::text::unpack(&r.text);
            for said in g.gate.request(kind, by, &text, now) {
                g.say(tick, plan.as_ref(), said)?;
            }
        }
        let (said, open) = g.gate.poll(now);
        if let Some(said) = said {
            g.say(tick, plan.as_ref(), said)?;
        }
        if open && let Some(command) = g.pending.take() {
            self.go(command)?;
        }
        Ok(())
    }

    /// With gates: what the driver is told of the trial just over.
    fn say_result(
        &mut self,
        tick: u64,
        plan: &TrialPlan,
        lap_time: f64,
        completed: bool,
        corner: Option<String>,
    ) -> Result<()> {
        let last = plan.trial + 1 >= self.protocol.trial_count();
        let Some(g) = self.gated.as_mut() else {
            return Ok(());
        };
        let result = zcoach_core::protocol::briefing::TrialResult {
            practice: plan.practice,
            lap_time: completed.then_some(lap_time),
            progress: self.tally.progress(plan.practice).unwrap_or(0.0),
            lane_invasions: self.tally.lane_invasions().unwrap_or(0),
            corner,
        };
        let mut lines = g.gate.words().after(&result);
        if last {
            lines.push(g.gate.words().thanks.clone());
        }
        let said = gate::Said {
            kind: GateKind::Result,
            by: ByCode::Coach,
            wait_s: 0.0,
            count: 0,
            text: lines.join("\n"),
        };
        g.say(tick, Some(plan), said)
    }
}

fn run(cli: Cli) -> Result<()> {
    let config = cli.common.study()?;
    let participant = cli.common.participant_field()?;
    let protocol = Protocol::new(&config, &cli.common.participant)?;
    let track = cli.common.track()?;
    let skills = zcoach_runtime::args::skills_for(cli.skills.as_deref(), &track)?;
    let bus = Bus::new(&cli.common.session, "coach")?;
    let sim_events: Subscriber<SimEvent> = bus.subscriber()?;
    let states: Subscriber<SimState> = bus.subscriber()?;
    let students: Subscriber<StudentInput> = bus.subscriber()?;
    let agents: Subscriber<AgentCommand> = bus.subscriber()?;
    let prescribed = match cli.prescribed_skill.as_deref() {
        Some("steer") => Some(Channel::Steer),
        Some("throttle") => Some(Channel::Throttle),
        Some("brake") => Some(Channel::Brake),
        _ => None,
    };
    if config.coach != Chooser::Coach && prescribed.is_none() {
        anyhow::bail!(
            "the study's chooser is {}: the skill comes from --prescribed-skill (zcoach up \
             works it out)",
            config.coach.name()
        );
    }
    let car = cli.common.car()?;
    let mut ranker = skill_ranker(&track, &car, &config, skills);
    if let Some(path) = &cli.norms {
        let (_, norms) = zcoach_runtime::args::load_norms(path)?;
        zcoach_runtime::elog!("zcoach-coach: norms: {}", norms.describe());
        ranker = ranker.with_norms(norms.norms());
    }
    let gated = if cli.gates {
        let words = match &cli.instructions {
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("cannot read {}", path.display()))?;
                Instructions::parse(&text)
                    .map_err(|e| anyhow::anyhow!("instructions {}: {e}", path.display()))?
            }
            None => Instructions::default(),
        };
        Some(Gated {
            gate: gate::Gate::new(words),
            pending: None,
            requests: bus.subscriber()?,
            events: bus.publisher()?,
        })
    } else {
        None
    };
    let mut coach = Coach {
        condition: condition_code(protocol.condition()),
        protocol,
        participant,
        commands: bus.publisher()?,
        events: bus.publisher()?,
        ranker,
        seen: BTreeMap::new(),
        skill: None,
        current: None,
        tally: tally::TrialTally::default(),
        lap_time: 0.0,
        prescribed,
        gated,
    };
    ready::announce("coach");
    if !coach.start(0, 0)? {
        return Ok(());
    }
    let plan = std::sync::Arc::new(zcoach_core::expert::RacePlan::compute(&track, &car));
    let lap = zcoach_core::session::coach_reference_lap(&track, &car, plan, &config);
    let mut voice = voice::Voice::new(
        zcoach_core::session::virtual_coach(&track, &car, &lap, &config, &cli.common.participant),
        zcoach_core::session::corner_coach(&track, &lap, FEEDBACK_TEXT_LEN),
        car.control_period,
        bus.publisher()?,
    );
    let mut pairs = pairs::Pairs::default();
    // The state and the two commands of each tick of stages 1-3, for the choice.
    let mut telemetry: pairs::Join<SimState, (StudentInput, AgentCommand)> = Default::default();
    // Trial-over events wait here until every tick of their trial has been paired.
    let mut pending: VecDeque<SimEvent> = VecDeque::new();
    let listeners = [
        sim_events.listener(),
        states.listener(),
        students.listener(),
        agents.listener(),
    ];
    run_event_loop(&listeners, None, Duration::from_millis(50), |wake| {
        if wake == Wake::Idle {
            // Hands the history to a restarted subscriber (SA, logger).
            coach.commands.update_connections()?;
            coach.events.update_connections()?;
            if let Some(g) = coach.gated.as_mut() {
                g.events.update_connections()?;
            }
            voice.update_connections()?;
        }
        // Events first: every state the sim published before an event is already queued
        // when the event is read, so the drains below see the whole trial. The student
        // commands come from another process and may still be on their way: see `pairs`.
        sim_events.drain(|e| pending.push_back(e))?;
        states.drain(|s| {
            if coach.protocol.informs_skill(s.trial) {
                telemetry.push_left(s);
            }
            if coach.current.is_some_and(|p| p.trial == s.trial) {
                coach.tally.state(&s);
            }
            voice.state(s);
        })?;
        students.drain(|s| pairs.push_left(s))?;
        agents.drain(|a| pairs.push_right(a))?;
        for (s, a) in pairs.take() {
            voice.student(&s);
            if coach.protocol.informs_skill(s.trial) {
                telemetry.push_right((s, a));
            }
        }
        for (state, (s, a)) in telemetry.take() {
            let tick = coach_tick(&state, &s, &a, car.control_period);
            coach.seen.entry(state.trial).or_default().push(tick);
        }
        voice.flush()?;
        coach.run_gates()?;
        while let Some(e) = pending.front().copied() {
            let seen_through =
                !coach.protocol.informs_skill(e.trial) || telemetry.complete_through(e.tick);
            if SimEventKind::from_code(e.kind) == Some(SimEventKind::TrialOver)
                && !(pairs.complete_through(e.tick) && seen_through)
            {
                break;
            }
            pending.pop_front();
            match SimEventKind::from_code(e.kind) {
                Some(SimEventKind::Lap) => coach.lap_time = e.value,
                Some(SimEventKind::TrialOver) => {
                    let Some(plan) = coach.current else { continue };
                    if e.trial != plan.trial {
                        continue;
                    }
                    if EndReason::from_code(e.reason) == Some(EndReason::Redone) {
                        // The experimenter's redo: the attempt is set aside (the recording
                        // keeps it, the analyses read the redo) and the trial is announced
                        // again under its number.
                        coach.seen.remove(&plan.trial);
                        if let Some(g) = coach.gated.as_mut() {
                            g.gate.trial_over();
                        }
                        coach.start(plan.trial, e.tick + 1)?;
                        continue;
                    }
                    let tally = coach.tally;
                    let lap_time = coach.lap_time;
                    let completed = !plan.practice && lap_time > 0.0;
                    coach.event(e.tick, CoachEventKind::TrialEnd, |ev| {
                        ev.lap_time = lap_time;
                        ev.completed = completed as u8;
                        if let Some(p) = tally.progress(plan.practice) {
                            ev.progress = p;
                        }
                        if let Some(n) = tally.lane_invasions() {
                            ev.lane_invasions = n;
                        }
                    })?;
                    coach.say_result(
                        e.tick,
                        &plan,
                        lap_time,
                        completed,
                        voice.most_time_in(plan.trial),
                    )?;
                    if let Some(g) = coach.gated.as_mut() {
                        g.gate.trial_over();
                    }
                    if !coach.start(plan.trial + 1, e.tick + 1)? {
                        return Ok(Flow::Stop);
                    }
                }
                _ => {}
            }
        }
        Ok(Flow::Continue)
    })?;
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            zcoach_runtime::elog!("zcoach-coach: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
