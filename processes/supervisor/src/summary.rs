//! What the session did, told when it ends: per trial the stage, the mode and how it went
//! (lap time or how far the car got, lane invasions); the skill the coach chose for SkillSA
//! and the zpd scores it chose by; where the recording is and how to look at it. Built from
//! the coach's commands and events as they go by, so it is what the recording holds.

use std::fmt::Write;
use zcoach_recording::trials::{TrialLog, ZpdScores, channel_name};

/// The summary as lines for the terminal; `files` names the recording's files, `first` is
/// the one to open.
pub fn render(log: &TrialLog, files: &str, first: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "session summary");
    let _ = writeln!(out, "  {:<6} {:<6} {:<22} result", "trial", "stage", "mode");
    for (n, t) in &log.trials {
        let result = t.result();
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
    match (log.skill, log.zpd) {
        (
            Some(skill),
            Some(ZpdScores {
                scores: z,
                from_skills,
            }),
        ) => {
            let how = zcoach_recording::trials::zpd_source(from_skills);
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

#[cfg(test)]
mod tests {
    use super::*;
    use bytemuck::Zeroable;
    use zcoach_schemas::codes::{ChannelCode, CoachEventKind, ModeCode};
    use zcoach_schemas::{CoachCommand, CoachEvent};

    #[test]
    fn trials_skill_and_files_are_told() {
        let mut s = TrialLog::default();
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
        let text = render(&s, "out/P-01-x.mcap (complete)", "out/P-01-x.mcap");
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
