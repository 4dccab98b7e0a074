//! The session's event log in words, each line with its level: the coach's protocol
//! (trial starts with mode and alphas, ends with result and reason, zpd scores, the chosen
//! skill, the session end), what the coach said, the sim's lane invasions, off-track spells,
//! resets and laps, and what happened to the process set. Pure: the rerun logging only
//! copies these lines.

use zcoach_recording::Recording;
use zcoach_recording::trials::{TrialLog, channel_name, zpd_source};
use zcoach_schemas::codes::{CoachEventKind, ProcessCode, SimEventKind, SystemEventKind};
use zcoach_schemas::text::unpack;
use zcoach_schemas::{CoachEvent, SimEvent, SystemEvent};

/// A log line's level (rerun's TextLogLevel names).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    Error,
    Warn,
    Info,
    Debug,
}

impl Level {
    pub fn name(self) -> &'static str {
        match self {
            Level::Error => "ERROR",
            Level::Warn => "WARN",
            Level::Info => "INFO",
            Level::Debug => "DEBUG",
        }
    }
}

/// One line of the event log.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    pub tick: u64,
    pub level: Level,
    pub text: String,
}

fn process_name(code: u8) -> String {
    ProcessCode::from_code(code)
        .map(|p| p.name().to_string())
        .unwrap_or_else(|| format!("process {code}"))
}

/// A trial's start with its mode and alphas, once its command is in `trials`.
pub fn trial_start(trials: &TrialLog, trial: u32) -> String {
    let alphas = trials
        .trials
        .get(&trial)
        .and_then(|t| t.alphas)
        .map(|[s, t, b]| format!(" (alpha steer {s:.2}, throttle {t:.2}, brake {b:.2})"))
        .unwrap_or_default();
    format!("{} starts{alphas}", trials.label(trial))
}

/// A coach event's line: a trial's start with its mode and alphas and its end with the
/// result and reason (from `trials`, fed up to this event), the zpd scores, the skill chosen,
/// the session's end. The same line for a recording told afterwards and a session shown live.
pub fn coach_event(e: &CoachEvent, trials: &TrialLog) -> (Level, String) {
    let trial = trials.trials.get(&e.trial);
    match CoachEventKind::from_code(e.kind) {
        Some(CoachEventKind::TrialStart) => (Level::Info, trial_start(trials, e.trial)),
        Some(CoachEventKind::TrialEnd) => {
            let result = trial.map(|t| t.result()).unwrap_or_default();
            (
                Level::Info,
                format!(
                    "trial {} ends: {result}, {} lane invasions",
                    e.trial + 1,
                    e.lane_invasions
                ),
            )
        }
        Some(CoachEventKind::ZpdScores) => {
            let how = zpd_source(e.from_skills == 1);
            (
                Level::Info,
                format!(
                    "zpd scores ({how}): steer {:.4}, throttle {:.4}, brake {:.4}",
                    e.zpd_steer, e.zpd_throttle, e.zpd_brake
                ),
            )
        }
        Some(CoachEventKind::SkillChosen) => (
            Level::Info,
            format!(
                "skill chosen for SkillSA: {} (the highest zpd score)",
                channel_name(e.skill)
            ),
        ),
        Some(CoachEventKind::SessionEnd) => (Level::Info, "session ends".to_string()),
        None => (Level::Debug, format!("coach event of kind {}", e.kind)),
    }
}

/// A sim event's line (`s`: the car's station then, when known); None for `trial-over`,
/// whose reason the coach's trial-end line tells.
pub fn sim_event(e: &SimEvent, s: Option<f64>) -> Option<(Level, String)> {
    let trial = e.trial + 1;
    Some(match SimEventKind::from_code(e.kind) {
        Some(SimEventKind::LaneInvasion) => {
            let at = s.map(|s| format!(", s = {s:.0} m")).unwrap_or_default();
            (Level::Warn, format!("lane invasion (trial {trial}{at})"))
        }
        Some(SimEventKind::OffTrackStart) => (Level::Warn, format!("off track (trial {trial})")),
        Some(SimEventKind::OffTrackEnd) => (Level::Info, format!("back on track (trial {trial})")),
        Some(SimEventKind::Reset) => (
            Level::Warn,
            format!("car put back on the lane (trial {trial})"),
        ),
        Some(SimEventKind::Lap) => (
            Level::Info,
            format!("lap completed in {:.2} s (trial {trial})", e.value),
        ),
        Some(SimEventKind::Recovered) => (
            Level::Warn,
            format!(
                "put back on the track where it left it after {:.1} s off it (trial {trial})",
                e.value
            ),
        ),
        Some(SimEventKind::TrialOver) => return None,
        None => (Level::Debug, format!("sim event of kind {}", e.kind)),
    })
}

/// What the coach said, as the log tells it.
pub fn said(text: &str) -> String {
    format!("coach says: \"{text}\"")
}

/// A process event's line.
pub fn system_event(e: &SystemEvent) -> (Level, String) {
    let who = process_name(e.process);
    match SystemEventKind::from_code(e.kind) {
        Some(SystemEventKind::ProcessStarted) => (Level::Debug, format!("{who} started")),
        Some(SystemEventKind::ProcessDied) => {
            (Level::Error, format!("{who} died (status {})", e.value))
        }
        Some(SystemEventKind::ProcessRestarted) => (
            Level::Warn,
            format!("{who} restarted ({} so far)", e.restarts),
        ),
        Some(SystemEventKind::ProcessFailed) => {
            (Level::Error, format!("{who} failed (status {})", e.value))
        }
        Some(SystemEventKind::TickGap) => (
            Level::Error,
            format!("{} ticks missing from tick {}", e.value, e.tick),
        ),
        Some(SystemEventKind::LoopStall) => (
            Level::Warn,
            format!("the sim's loop stalled for {} ms", e.value),
        ),
        None => (Level::Debug, format!("system event of kind {}", e.kind)),
    }
}

/// Every line of a recording, in tick order (stable: coach, sim, feedback, system within a
/// tick).
pub fn lines(recording: &Recording, trials: &TrialLog) -> Vec<Line> {
    let mut out = Vec::new();
    let mut push = |tick, level, text: String| out.push(Line { tick, level, text });
    for e in &recording.coach_events {
        let (level, text) = coach_event(e, trials);
        push(e.tick, level, text);
    }
    for e in &recording.sim_events {
        let s = recording.state_at(e.tick).map(|s| s.s);
        if let Some((level, text)) = sim_event(e, s) {
            push(e.tick, level, text);
        }
    }
    for f in &recording.feedback {
        push(f.tick, Level::Info, said(&unpack(&f.text)));
    }
    for e in &recording.system_events {
        let (level, text) = system_event(e);
        push(e.tick, level, text);
    }
    out.sort_by_key(|l| l.tick);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use bytemuck::Zeroable;
    use zcoach_schemas::codes::{EndReason, ModeCode};
    use zcoach_schemas::text::pack_lossy;
    use zcoach_schemas::{CoachCommand, CoachEvent, CoachFeedback, SimEvent, SimState};

    #[test]
    fn every_line_has_its_own_level_and_says_what_happened() {
        let mut r = Recording::default();
        let mut c = CoachCommand::zeroed();
        c.mode = ModeCode::StrongSa.code();
        c.stage = 2;
        c.alpha_steer = 0.8;
        r.commands.push(c);
        let mut start = CoachEvent::zeroed();
        start.kind = CoachEventKind::TrialStart.code();
        start.stage = 2;
        let mut end = start;
        end.kind = CoachEventKind::TrialEnd.code();
        end.tick = 40;
        end.progress = 0.25;
        end.lane_invasions = 2;
        let mut inv = SimEvent::zeroed();
        inv.kind = SimEventKind::LaneInvasion.code();
        inv.tick = 10;
        let mut state = SimState::zeroed();
        state.tick = 10;
        state.s = 123.0;
        r.states.push(state);
        let mut off = inv;
        off.kind = SimEventKind::OffTrackStart.code();
        off.tick = 20;
        let mut over = inv;
        over.kind = SimEventKind::TrialOver.code();
        over.reason = EndReason::TimeLimit.code();
        over.tick = 40;
        let mut f = CoachFeedback::zeroed();
        f.tick = 30;
        f.text = pack_lossy("brake earlier");
        let mut session_end = end;
        session_end.kind = CoachEventKind::SessionEnd.code();
        session_end.tick = 41;
        r.coach_events = vec![start, end, session_end];
        r.sim_events = vec![inv, off, over];
        r.feedback = vec![f];
        let trials = TrialLog::of(&r.commands, &r.coach_events, &r.sim_events);
        let l = lines(&r, &trials);
        let texts: Vec<(Level, &str)> = l.iter().map(|l| (l.level, l.text.as_str())).collect();
        assert_eq!(
            texts,
            vec![
                (
                    Level::Info,
                    "trial 1 · stage 2 · strong-sa starts (alpha steer 0.80, throttle 0.00, brake 0.00)"
                ),
                (Level::Warn, "lane invasion (trial 1, s = 123 m)"),
                (Level::Warn, "off track (trial 1)"),
                (Level::Info, "coach says: \"brake earlier\""),
                (
                    Level::Info,
                    "trial 1 ends: not finished: 25.0 % of the lap (time-limit), 2 lane invasions"
                ),
                // After a warning the next line is still INFO (each carries its own level).
                (Level::Info, "session ends"),
            ]
        );
    }
}
