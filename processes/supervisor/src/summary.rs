//! What the session did, told when it ends: per trial the stage, the mode and how it went
//! (lap time or how far the car got, lane invasions); the skill the coach chose for SkillSA
//! and the zpd scores it chose by; where the recording is and how to look at it. Built from
//! the coach's commands and events as they go by, so it is what the recording holds.

use std::collections::BTreeMap;
use std::fmt::Write;
use zcoach_schemas::codes::{ChannelCode, CoachEventKind, ModeCode};
use zcoach_schemas::{CoachCommand, CoachEvent};

/// One trial as the coach ran it.
#[derive(Debug, Clone, Default, PartialEq)]
struct Trial {
    stage: u8,
    mode: String,
    practice: bool,
    /// Lap time (s) when completed, and the progress and invasions at the end.
    lap_time: Option<f64>,
    progress: Option<f64>,
    invasions: u32,
}

#[derive(Debug, Default)]
pub struct Summary {
    trials: BTreeMap<u32, Trial>,
    /// zpd per channel (steer, throttle, brake), and whether eq. 3 made them (a skills file).
    zpd: Option<([f64; 3], bool)>,
    skill: Option<u8>,
}

fn mode_name(code: u8) -> String {
    ModeCode::from_code(code)
        .map(|m| m.name().to_string())
        .unwrap_or_else(|| format!("mode {code}"))
}

fn channel_name(code: u8) -> String {
    ChannelCode::from_code(code)
        .map(|c| c.name().to_string())
        .unwrap_or_else(|| "none".to_string())
}

impl Summary {
    pub fn command(&mut self, c: &CoachCommand) {
        if c.finished == 1 {
            return;
        }
        let t = self.trials.entry(c.trial).or_default();
        t.stage = c.stage;
        t.mode = mode_name(c.mode);
        if c.mode == ModeCode::SkillSa.code() {
            t.mode = format!("{} ({})", t.mode, channel_name(c.skill));
        }
        t.practice = c.practice == 1;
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
                self.zpd = Some((
                    [e.zpd_steer, e.zpd_throttle, e.zpd_brake],
                    e.from_skills == 1,
                ));
            }
            Some(CoachEventKind::SkillChosen) => self.skill = Some(e.skill),
            _ => {}
        }
    }

    /// The summary as lines for the terminal; `files` names the recording's files, `first`
    /// is the one to open.
    pub fn render(&self, files: &str, first: &str) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "session summary");
        let _ = writeln!(out, "  {:<6} {:<6} {:<22} result", "trial", "stage", "mode");
        for (n, t) in &self.trials {
            let result = match (t.lap_time, t.progress) {
                (Some(lap), _) => format!("lap {lap:.2} s"),
                (None, Some(p)) if t.practice => {
                    format!("practice, best {:.1} % of the lap", p * 100.0)
                }
                (None, Some(p)) => format!("not finished: {:.1} % of the lap", p * 100.0),
                (None, None) => "did not end".to_string(),
            };
            let invasions = match t.invasions {
                1 => "1 lane invasion".to_string(),
                n => format!("{n} lane invasions"),
            };
            let result = if t.progress.is_some() {
                format!("{result}, {invasions}")
            } else {
                result
            };
            let _ = writeln!(out, "  {:<6} {:<6} {:<22} {result}", n + 1, t.stage, t.mode);
        }
        match (self.skill, self.zpd) {
            (Some(skill), Some((z, from_skills))) => {
                let how = if from_skills {
                    "zpd of eq. 3 from the skills file"
                } else {
                    "the fallback without a skills file (where the student's commands depart most from the agent's)"
                };
                let _ = writeln!(
                    out,
                    "  skill for SkillSA: {} ({how}: steer {:.4}, throttle {:.4}, brake {:.4}; the highest is chosen)",
                    channel_name(skill),
                    z[0],
                    z[1],
                    z[2]
                );
            }
            (Some(skill), None) => {
                let _ = writeln!(out, "  skill for SkillSA: {}", channel_name(skill));
            }
            _ => {}
        }
        let _ = writeln!(out, "  recording: {files}");
        let _ = writeln!(out, "  look at it:   zcoach rerun {first} --spawn");
        let _ = write!(
            out,
            "  analyse it:   zcoach metrics {first}; zcoach fft {first}; zcoach mcap info {first}"
        );
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bytemuck::Zeroable;

    #[test]
    fn trials_skill_and_files_are_told() {
        let mut s = Summary::default();
        let mut c = CoachCommand::zeroed();
        c.stage = 1;
        c.mode = ModeCode::Baseline.code();
        s.command(&c);
        let mut e = CoachEvent::zeroed();
        e.kind = CoachEventKind::TrialEnd.code();
        e.stage = 1;
        e.completed = 1;
        e.lap_time = 104.2;
        e.progress = 1.0;
        e.lane_invasions = 5;
        s.event(&e);
        c.trial = 1;
        c.stage = 4;
        c.mode = ModeCode::SkillSa.code();
        c.skill = ChannelCode::Brake.code();
        c.practice = 1;
        s.command(&c);
        let mut z = CoachEvent::zeroed();
        z.kind = CoachEventKind::ZpdScores.code();
        (z.zpd_steer, z.zpd_throttle, z.zpd_brake) = (0.1, 0.2, 0.3);
        s.event(&z);
        z.kind = CoachEventKind::SkillChosen.code();
        z.skill = ChannelCode::Brake.code();
        s.event(&z);
        e.trial = 1;
        e.stage = 4;
        e.completed = 0;
        e.progress = 0.147;
        e.lane_invasions = 1;
        s.event(&e);
        let text = s.render("out/P-01-x.mcap (complete)", "out/P-01-x.mcap");
        assert!(
            text.contains("1      1      baseline               lap 104.20 s, 5 lane invasions"),
            "{text}"
        );
        assert!(
            text.contains("skill-sa (brake)")
                && text.contains("best 14.7 % of the lap, 1 lane invasion"),
            "{text}"
        );
        assert!(
            text.contains("skill for SkillSA: brake (the fallback"),
            "{text}"
        );
        assert!(text.contains("brake 0.3000"), "{text}");
        assert!(
            text.contains("zcoach rerun out/P-01-x.mcap --spawn"),
            "{text}"
        );
    }
}
