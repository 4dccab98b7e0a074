//! Each trial as the coach ran it, told by the coach's commands and events and the sim's
//! trial-over event: the stage, the mode (and the skill SkillSA leaves to the student), how
//! it ended and why, and the skill the coach chose with the zpd scores it chose by. One
//! reading for everything that tells a session back (the supervisor's summary, the rerun
//! view), fed message by message so that a live process and a file read the same way.

use std::collections::BTreeMap;
use zcoach_schemas::codes::{ChannelCode, CoachEventKind, EndReason, ModeCode, SimEventKind};
use zcoach_schemas::{CoachCommand, CoachEvent, SimEvent};

/// One trial.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trial {
    pub stage: u8,
    /// The mode's name; SkillSA names the channel left to the student, `skill-sa (brake)`.
    pub mode: String,
    /// The raw mode code (None until the trial's command is seen).
    pub mode_code: Option<u8>,
    pub practice: bool,
    /// The blend's alphas (steer, throttle, brake) the coach set for the trial.
    pub alphas: Option<[f64; 3]>,
    /// The lap time (s) when the lap was completed.
    pub lap_time: Option<f64>,
    /// Progress (0..1) and lane invasions at the end (None until the trial ended).
    pub progress: Option<f64>,
    pub invasions: u32,
    /// Why the sim ended the trial (its trial-over event).
    pub end_reason: Option<EndReason>,
    /// Times the car was put back on the track (`recover_off_track`).
    pub recoveries: u32,
    /// Earlier attempts the experimenter redid (set aside: this trial is the last attempt).
    pub redos: u32,
}

impl Trial {
    /// Whether the student drives alone (no assistance on any channel).
    pub fn assisted(&self) -> bool {
        !matches!(
            self.mode_code.and_then(ModeCode::from_code),
            Some(ModeCode::Baseline | ModeCode::SelfPractice) | None
        )
    }

    /// How the trial went, in words: `lap 104.20 s`, `not finished: 14.7 % of the lap
    /// (time-limit)`, `practice, best 30.0 % of the lap`, `did not end`.
    pub fn result(&self) -> String {
        let why = self
            .end_reason
            .filter(|r| *r != EndReason::LapComplete)
            .map(|r| format!(" ({})", r.name()))
            .unwrap_or_default();
        let how = match (self.lap_time, self.progress) {
            (Some(lap), _) => format!("lap {lap:.2} s"),
            (None, Some(p)) if self.practice => {
                format!("practice, best {:.1} % of the lap{why}", p * 100.0)
            }
            (None, Some(p)) => format!("not finished: {:.1} % of the lap{why}", p * 100.0),
            (None, None) => "did not end".to_string(),
        };
        let how = match self.recoveries {
            0 => how,
            1 => format!("{how}, put back on the track once"),
            n => format!("{how}, put back on the track {n} times"),
        };
        match self.redos {
            0 => how,
            1 => format!("{how} (redone once)"),
            n => format!("{how} (redone {n} times)"),
        }
    }
}

/// The zpd scores per channel (steer, throttle, brake), and whether eq. 3 made them (by
/// channel, or the paper's from a skills file) or the fallback did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZpdScores {
    pub scores: [f64; 3],
    pub from_skills: bool,
}

/// The trials of one session, keyed by the coach's trial number (0-based).
#[derive(Debug, Default, Clone)]
pub struct TrialLog {
    pub trials: BTreeMap<u32, Trial>,
    pub zpd: Option<ZpdScores>,
    /// The channel the coach chose for SkillSA.
    pub skill: Option<u8>,
}

/// How the coach made its zpd scores, in words.
pub fn zpd_source(from_skills: bool) -> &'static str {
    if from_skills {
        "zpd of eq. 3 (the study's score: by channel, or the paper's from a skills file)"
    } else {
        "the fallback of the paper's score without a skills file (where the student's commands depart most from the expert's)"
    }
}

/// A mode code's name (`mode 9` when unknown).
pub fn mode_name(code: u8) -> String {
    ModeCode::from_code(code)
        .map(|m| m.name().to_string())
        .unwrap_or_else(|| format!("mode {code}"))
}

/// A channel code's name (`none` for no channel).
pub fn channel_name(code: u8) -> String {
    ChannelCode::from_code(code)
        .map(|c| c.name().to_string())
        .unwrap_or_else(|| "none".to_string())
}

impl TrialLog {
    /// Every trial of a recording's messages.
    pub fn of(commands: &[CoachCommand], events: &[CoachEvent], sim: &[SimEvent]) -> Self {
        let mut log = TrialLog::default();
        commands.iter().for_each(|c| log.command(c));
        events.iter().for_each(|e| log.event(e));
        sim.iter().for_each(|e| log.sim_event(e));
        log
    }

    /// Marks the trials a recording's reader found redone (their earlier attempts set aside).
    pub fn with_redone(mut self, redone: &[crate::redone::RedoneAttempt]) -> Self {
        for a in redone {
            self.trials.entry(a.trial).or_default().redos += 1;
        }
        self
    }

    pub fn command(&mut self, c: &CoachCommand) {
        if c.finished == 1 {
            return;
        }
        let t = self.trials.entry(c.trial).or_default();
        t.stage = c.stage;
        t.mode_code = Some(c.mode);
        t.mode = mode_name(c.mode);
        if c.mode == ModeCode::SkillSa.code() {
            t.mode = format!("{} ({})", t.mode, channel_name(c.skill));
        }
        t.practice = c.practice == 1;
        t.alphas = Some([c.alpha_steer, c.alpha_throttle, c.alpha_brake]);
    }

    pub fn event(&mut self, e: &CoachEvent) {
        match CoachEventKind::from_code(e.kind) {
            Some(CoachEventKind::TrialEnd) => {
                let t = self.trials.entry(e.trial).or_default();
                t.stage = e.stage;
                t.lap_time = (e.completed == 1).then_some(e.lap_time);
                t.progress = Some(e.progress);
                t.invasions = e.lane_invasions;
            }
            Some(CoachEventKind::ZpdScores) => {
                self.zpd = Some(ZpdScores {
                    scores: [e.zpd_steer, e.zpd_throttle, e.zpd_brake],
                    from_skills: e.from_skills == 1,
                });
            }
            Some(CoachEventKind::SkillChosen) => self.skill = Some(e.skill),
            _ => {}
        }
    }

    /// The sim's trial-over event says why a trial ended.
    pub fn sim_event(&mut self, e: &SimEvent) {
        match SimEventKind::from_code(e.kind) {
            Some(SimEventKind::TrialOver) => {
                let t = self.trials.entry(e.trial).or_default();
                match EndReason::from_code(e.reason) {
                    // What the attempt did is not the trial's: the redo's is.
                    Some(EndReason::Redone) => {
                        t.redos += 1;
                        t.recoveries = 0;
                        t.end_reason = None;
                    }
                    reason => t.end_reason = reason,
                }
            }
            Some(SimEventKind::Recovered) => {
                self.trials.entry(e.trial).or_default().recoveries += 1
            }
            _ => {}
        }
    }

    /// A trial's short label, legible where several trials end near each other:
    /// `trial 3 (strong-sa)`.
    pub fn short_label(&self, trial: u32) -> String {
        match self.trials.get(&trial) {
            Some(t) if !t.mode.is_empty() => format!("trial {} ({})", trial + 1, t.mode),
            _ => format!("trial {}", trial + 1),
        }
    }

    /// A trial's label: `trial 3 · stage 2 · strong-sa`.
    pub fn label(&self, trial: u32) -> String {
        match self.trials.get(&trial) {
            Some(t) if !t.mode.is_empty() => {
                format!("trial {} · stage {} · {}", trial + 1, t.stage, t.mode)
            }
            _ => format!("trial {}", trial + 1),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bytemuck::Zeroable;

    #[test]
    fn a_trial_is_told_by_its_command_its_end_and_the_sims_reason() {
        let mut c = CoachCommand::zeroed();
        c.trial = 2;
        c.stage = 4;
        c.mode = ModeCode::SkillSa.code();
        c.skill = ChannelCode::Brake.code();
        let mut e = CoachEvent::zeroed();
        e.kind = CoachEventKind::TrialEnd.code();
        e.trial = 2;
        e.stage = 4;
        e.progress = 0.147;
        let mut s = SimEvent::zeroed();
        s.kind = SimEventKind::TrialOver.code();
        s.trial = 2;
        s.reason = EndReason::TimeLimit.code();
        let log = TrialLog::of(&[c], &[e], &[s]);
        let t = &log.trials[&2];
        assert_eq!(t.mode, "skill-sa (brake)");
        assert!(t.assisted());
        assert_eq!(t.result(), "not finished: 14.7 % of the lap (time-limit)");
        let mut back = t.clone();
        back.recoveries = 2;
        assert_eq!(
            back.result(),
            "not finished: 14.7 % of the lap (time-limit), put back on the track 2 times"
        );
        assert_eq!(log.label(2), "trial 3 · stage 4 · skill-sa (brake)");
        assert_eq!(log.label(7), "trial 8");
        assert_eq!(log.short_label(2), "trial 3 (skill-sa (brake))");
        let mut redone = s;
        redone.reason = EndReason::Redone.code();
        let mut live = TrialLog::default();
        live.sim_event(&redone);
        live.sim_event(&s);
        assert_eq!(live.trials[&2].redos, 1);
        assert_eq!(live.trials[&2].end_reason, Some(EndReason::TimeLimit));
        back.recoveries = 0;
        back.redos = 1;
        assert_eq!(
            back.result(),
            "not finished: 14.7 % of the lap (time-limit) (redone once)"
        );
        c.mode = ModeCode::Baseline.code();
        let log = TrialLog::of(&[c], &[], &[]);
        assert!(!log.trials[&2].assisted());
        assert_eq!(log.trials[&2].result(), "did not end");
    }
}
